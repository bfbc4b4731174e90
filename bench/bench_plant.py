"""Benchmark of the plant core: one step, one simulated hour, against python-control.

Run: tools/vla-env python bench/bench_plant.py   (finishes in well under 60 s)

Baseline in the same process: control.forced_response on the same linear model (the
ZOH-discretised axis model of models.py, both inputs) over the same number of 1 ms
samples, and scipy.signal.dlsim. The plant (its compiled kernel, vla_plant.kernel) is
timed two ways: ``step_us``, one ``step(1 ms)`` call per internal step (the Python call
dominates), and ``kernel_us``, per internal step inside ``step(1 s)`` calls (the kernel
itself, both axes, with the drive's rate loop, friction, backlash, thermal and gust).
Hours at the 1 ms step are extrapolated from 20 s runs (the cost per step is constant; a
full hour of forced_response alone takes ~35 s here); an hour at the 1 ms step is run in
full for the flexible model, in 1 s calls.
"""

import time

import control
import numpy as np
from scipy import signal

from vla_plant.models import build_model, zoh
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant, DriveInput

H = 1e-3


def time_plant(fidelity, sim_s, call_s=H):
    """CPU time [s] of ``sim_s`` in ``step(call_s)`` calls, and the internal steps."""
    p = PlantParams.from_dict({'fidelity': fidelity})
    plant = AntennaPlant(p, seed=0, az0_rad=0.0, el0_rad=1.0)
    d = DriveInput(True, True, rate_command_rad_s=1e-4, current_feedforward_a=0.5)
    plant.set_drive('az', d)
    plant.set_drive('el', d)
    plant.step(call_s)
    calls = int(round(sim_s / call_s))
    t0 = time.process_time()
    for _ in range(calls):
        plant.step(call_s)
    return time.process_time() - t0, int(round(sim_s / H))


def time_baseline(fidelity, n):
    p = PlantParams.from_dict({'fidelity': fidelity})
    m = build_model(p.az, fidelity)
    ad, bd = zoh(m.A, m.B, H)
    c = np.vstack([m.shaft_pos, m.shaft_vel])
    sysd = control.ss(ad, bd, c, np.zeros((2, 2)), H)
    u = np.random.default_rng(0).standard_normal((2, n))
    t = np.arange(n) * H
    t0 = time.process_time()
    control.forced_response(sysd, T=t, U=u)
    t_ctrl = time.process_time() - t0
    t0 = time.process_time()
    signal.dlsim((ad, bd, c, np.zeros((2, 2)), H), u.T, t=t)
    t_dlsim = time.process_time() - t0
    return t_ctrl, t_dlsim


def main():
    """Print per-step cost and one-hour cost, plant against python-control and dlsim."""
    n_hour = int(3600 / H)
    print('per 1 ms step (CPU time); the plant steps both axes, the baselines one axis '
          '(ratios use 2x)')
    print(f'{"fidelity":9s} {"step_us":>8s} {"kernel_us":>9s} {"ctrl_us":>8s} {"dlsim_us":>8s} '
          f'{"kernel/ctrl":>11s} {"kernel/dlsim":>12s} {"kernel_1h_s":>11s} {"ctrl_1h_s":>9s} '
          f'{"realtime_x":>10s}')
    for fid in ('rigid', 'flexible', 'geared'):
        t_s, n_s = time_plant(fid, 4.0)
        t_k, n = time_plant(fid, 20.0, call_s=1.0)
        t_c, t_d = time_baseline(fid, n)
        ss, ks, cs, ds = t_s / n_s, t_k / n, t_c / n, t_d / n
        print(f'{fid:9s} {ss * 1e6:8.2f} {ks * 1e6:9.3f} {cs * 1e6:8.2f} {ds * 1e6:8.2f} '
              f'{ks / (2 * cs):11.3f} {ks / (2 * ds):12.3f} {ks * n_hour:11.1f} '
              f'{2 * cs * n_hour:9.0f} {1.0 / (ks / H):10.0f}')
    print('(1 h columns extrapolated from 20 s runs: the cost per step is constant)')
    t_h, n_h = time_plant('flexible', 3600.0, call_s=1.0)
    print(f'flexible, 1 ms internal step, one simulated hour run in full (1 s calls): '
          f'{t_h:.2f} s ({n_h} steps, {t_h / n_h * 1e6:.3f} us/step, {3600 / t_h:.0f}x real '
          'time)')


if __name__ == '__main__':
    main()
