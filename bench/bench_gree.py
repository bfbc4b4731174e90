"""Benchmark the GREE emulator: emulated seconds per wall second vs scipy solve_ivp.

Same model both ways (Eq. 4 two-DOF dynamics, PID of Eq. 12, Dahl friction, jitter
0.01 rad @ 20 Hz plus the vibration stand-in, noise off, drive unclipped): the emulator's
fixed RK4 with exact Dahl splitting, and ``solve_ivp`` on the same right-hand side with the
Dahl friction as an ODE state (Eq. 8 in differential form).  A DOP853 run at rtol 1e-11 is
the reference; the emulator's error against it sets "the same accuracy", and each
solve_ivp method is run at the loosest rtol (from a ladder) that reaches that error.

Speeds are CPU seconds of this process (time.process_time: one core, insensitive to other
load on the shared machine); "wall" in the output means that CPU time.

Run: tools/vla-env python bench/bench_gree.py     (single core, < 60 s)
"""

import dataclasses
import time

import numpy as np
from scipy.integrate import solve_ivp

from vla_gree.emulator import GreeEmulator
from vla_gree.friction import DahlFriction
from vla_gree.params import (AccelerometerParams, DisturbanceParams, GreeParams, MDEG_RAD,
                             MotorParams)

EL = 0.785
T_END = 0.3
DT_OUT = 1e-3


def params(h):
    """Report scenario (Sec. IV) without noise, drive unclipped, RK4 step ``h`` [s]."""
    return dataclasses.replace(
        GreeParams(), dt_internal_s=h, motor=MotorParams(v_max_v=300.0),
        accel=AccelerometerParams(noise_rms_rad=0.0, drift_3sigma_rad=0.0),
        disturbance=DisturbanceParams(jitter_amplitude_rad=0.01))


def run_emulator(h):
    """Return (times, theta1, wall seconds)."""
    emu = GreeEmulator(params(h), seed=3)
    emu.reset(EL)
    n = int(round(T_END / DT_OUT))
    th = np.empty(n)
    t0 = time.process_time()
    for k in range(n):
        th[k] = emu.step(DT_OUT, EL, 0.0, 0.0).rotor_angle_rad
    return DT_OUT * np.arange(1, n + 1), th, time.process_time() - t0


def make_rhs():
    """solve_ivp right-hand side over [theta1, w1, theta2, w2, z, i, T_friction]."""
    emu = GreeEmulator(params(1e-4), seed=3)      # same seed: same vibration phases
    fp = emu.p.friction
    fast = emu._fast_rhs          # the emulator's own compiled-constant right-hand side

    def rhs(t, x):
        je, jr, ja = emu.jitter.at(t)
        vx, vy = emu.vibration.at(t)
        d = fast(x[:6], EL + je, jr, ja, vx, vy, x[6], 0.0, 0.0, 0.0)[0]
        return [*d, DahlFriction.rate(fp, x[6], jr - x[1])]
    return rhs


def run_ivp(method, rtol):
    """Return (theta1 at the output times, wall seconds, nfev)."""
    rhs = make_rhs()
    t_eval = DT_OUT * np.arange(1, int(round(T_END / DT_OUT)) + 1)
    t0 = time.process_time()
    sol = solve_ivp(rhs, (0.0, T_END), np.zeros(7), method=method, rtol=rtol,
                    atol=rtol * 1e-5, t_eval=t_eval)
    wall = time.process_time() - t0
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[0], wall, sol.nfev


def main():
    """Print accuracies, speeds and ratios."""
    ref, wall_ref, nfev_ref = run_ivp('DOP853', 1e-11)
    scale = np.max(np.abs(ref))
    print(f'reference DOP853 rtol 1e-11: {wall_ref:.2f} s wall, nfev {nfev_ref}, '
          f'max |theta1| {scale / MDEG_RAD:.4f} mdeg')
    results = {}
    for h in (100e-6, 50e-6):
        _, th, wall = run_emulator(h)
        err = np.max(np.abs(th - ref))
        results[h] = (err, T_END / wall)
        print(f'emulator RK4 h = {h * 1e6:.0f} us: max err {err / MDEG_RAD:.2e} mdeg '
              f'({err / scale:.2e} rel), {T_END / wall:.3f} emulated s per wall s')
    err_emu, speed_emu = results[100e-6]
    for method in ('RK45', 'LSODA', 'Radau'):
        for rtol in (3e-2, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
            try:
                th, wall, nfev = run_ivp(method, rtol)
            except RuntimeError as exc:
                print(f'{method} rtol {rtol:g}: failed ({exc})')
                continue
            err = np.max(np.abs(th - ref))
            if err <= err_emu or wall > 40.0:
                speed = T_END / wall
                print(f'{method} rtol {rtol:g}: max err {err / MDEG_RAD:.2e} mdeg, '
                      f'{speed:.3f} emulated s per wall s, nfev {nfev}; '
                      f'emulator(100 us) / {method} speed ratio = {speed_emu / speed:.2f}')
                break
        else:
            print(f'{method}: never reached the emulator accuracy in the rtol ladder')
    print(f'real-time factor of the emulator at 100 us: {speed_emu:.2f} '
          f'(>= 1 needed for the live node)')


if __name__ == '__main__':
    main()
