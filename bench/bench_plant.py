"""Benchmark of the plant core: one step, one simulated hour, against python-control.

Run: tools/vla-env python bench/bench_plant.py   (finishes in well under 60 s)

Baseline in the same process: control.forced_response on the same linear model (the
ZOH-discretised axis model of models.py, both inputs) over the same number of 1 ms
samples, and scipy.signal.dlsim. Hours at the 1 ms step are extrapolated from 20 s runs
(the cost per step is constant; a full hour of forced_response alone takes ~35 s here);
an hour at a 10 ms internal step is run in full for the rigid model.
"""

import time

import control
import numpy as np
from scipy import signal

from vla_plant.models import build_model, zoh
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant, DriveInput

H = 1e-3


def time_plant(fidelity, sim_s, step_s=H):
    p = PlantParams.from_dict({'fidelity': fidelity, 'step_s': step_s})
    plant = AntennaPlant(p, seed=0, az0_rad=0.0, el0_rad=1.0)
    d = DriveInput(True, True, (2.0, -0.5))
    plant.set_drive('az', d)
    plant.set_drive('el', d)
    n = int(round(sim_s / step_s))
    t0 = time.perf_counter()
    for _ in range(n):
        plant.step(step_s)
    return time.perf_counter() - t0, n


def time_baseline(fidelity, n):
    p = PlantParams.from_dict({'fidelity': fidelity})
    m = build_model(p.az, fidelity)
    ad, bd = zoh(m.A, m.B, H)
    c = np.vstack([m.shaft_pos, m.shaft_vel])
    sysd = control.ss(ad, bd, c, np.zeros((2, 2)), H)
    u = np.random.default_rng(0).standard_normal((2, n))
    t = np.arange(n) * H
    t0 = time.perf_counter()
    control.forced_response(sysd, T=t, U=u)
    t_ctrl = time.perf_counter() - t0
    t0 = time.perf_counter()
    signal.dlsim((ad, bd, c, np.zeros((2, 2)), H), u.T, t=t)
    t_dlsim = time.perf_counter() - t0
    return t_ctrl, t_dlsim


def main():
    """Print per-step cost and one-hour cost, plant against python-control and dlsim."""
    n_hour = int(3600 / H)
    print('per 1 ms step; the plant steps both axes, the baselines one axis (ratio uses 2x)')
    print(f'{"fidelity":9s} {"plant_us":>9s} {"ctrl_us":>8s} {"dlsim_us":>8s} '
          f'{"plant/ctrl":>10s} {"plant/dlsim":>11s} {"plant_1h_s":>10s} {"ctrl_1h_s":>9s} '
          f'{"realtime_x":>10s}')
    for fid in ('rigid', 'flexible', 'geared'):
        t_p, n = time_plant(fid, 20.0)
        t_c, t_d = time_baseline(fid, n)
        ps, cs, ds = t_p / n, t_c / n, t_d / n
        print(f'{fid:9s} {ps * 1e6:9.1f} {cs * 1e6:8.2f} {ds * 1e6:8.2f} '
              f'{ps / (2 * cs):10.2f} {ps / (2 * ds):11.2f} {ps * n_hour:10.0f} '
              f'{2 * cs * n_hour:9.0f} {1.0 / (ps / H):10.1f}')
    print('(1 h columns extrapolated from 20 s runs: the cost per step is constant)')
    t10, n10 = time_plant('rigid', 3600.0, step_s=0.01)
    print(f'rigid, 10 ms internal step, one simulated hour run in full: {t10:.1f} s '
          f'({n10} steps, {t10 / n10 * 1e6:.1f} us/step, {3600 / t10:.0f}x real time)')


if __name__ == '__main__':
    main()
