"""Benchmark the GREE emulator: accuracy against a tight DOP853 reference, and speed.

Accuracy (same model every way: Eq. 4 two-DOF dynamics, PID of Eq. 12, Dahl friction,
jitter 0.01 rad @ 20 Hz plus the vibration stand-in, noise off, drive unclipped): the
emulator's exponential integrator (the default) and its former fixed-step RK4, against
``solve_ivp`` DOP853 at rtol 1e-11 on the same right-hand side with the Dahl friction as an
ODE state (Eq. 8 in differential form).  Each further solve_ivp method is run at the
loosest rtol (from a ladder) that reaches the RK4 (100 us) error.

Speed: emulated seconds per CPU second (time.process_time: this process only, so other
load on the shared machine changes it less than wall time would) in the bench scenario and
in the emulator's DEFAULT configuration (noise on, 28 V drive: it clips on the noise most
of the time), stepped at the node's 20 ms, for both integrators in the same run (both run
compiled numba kernels, kernels.py; the former pure-Python exponential path is gone: it
made 6 to 10 emulated s per CPU s in the default configuration on this machine).  The
measurement starts after a 0.3 s sleep: process_time counts every thread, and OpenBLAS's
threads spin for a while after the constructor's expm/eig calls.

First call: the compile (empty numba cache) and the cache load, in fresh processes with
NUMBA_CACHE_DIR set to a temporary directory (import, construction incl. the kernels'
compile or load, first 20 ms step; CPU s of the child).

Run: tools/vla-env python bench/bench_gree.py     (single core, about a minute;
     --quick skips the solve_ivp ladder)
"""

import dataclasses
import os
import subprocess
import sys
import tempfile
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
RK4 = dict(integrator='rk4', dt_internal_s=100e-6)


def params(**kw):
    """Report scenario (Sec. IV) without noise, drive unclipped; integrator fields ``kw``."""
    return dataclasses.replace(
        GreeParams(), motor=MotorParams(v_max_v=300.0),
        accel=AccelerometerParams(noise_rms_rad=0.0, drift_3sigma_rad=0.0),
        disturbance=DisturbanceParams(jitter_amplitude_rad=0.01), **kw)


def _settle(wall_s=0.3):
    """Sleep: OpenBLAS's threads stop spinning (process_time would count them)."""
    time.sleep(wall_s)


def run_emulator(p, dt_out=DT_OUT, t_end=T_END):
    """Return (times, theta1, CPU seconds) stepping ``p`` at ``dt_out`` [s] to ``t_end``."""
    emu = GreeEmulator(p, seed=3)
    emu.reset(EL)
    _settle()
    n = int(round(t_end / dt_out))
    th = np.empty(n)
    t0 = time.process_time()
    for k in range(n):
        th[k] = emu.step(dt_out, EL, 0.0, 0.0).rotor_angle_rad
    return dt_out * np.arange(1, n + 1), th, time.process_time() - t0


def make_rhs():
    """solve_ivp right-hand side over [theta1, w1, theta2, w2, z, i, T_friction]."""
    emu = GreeEmulator(params(**RK4), seed=3)      # same seed: same vibration phases
    fp = emu.p.friction
    fast = emu._fast_rhs          # the emulator's own compiled-constant right-hand side

    def rhs(t, x):
        je, jr, ja = emu.jitter.at(t)
        vx, vy = emu.vibration.at(t)
        d = fast(x[:6], EL + je, jr, ja, vx, vy, x[6], 0.0, 0.0, 0.0)[0]
        return [*d, DahlFriction.rate(fp, x[6], jr - x[1])]
    return rhs


def run_ivp(method, rtol, t_end=T_END, dt_out=DT_OUT):
    """Return (theta1 at the output times, CPU seconds, nfev)."""
    rhs = make_rhs()
    t_eval = dt_out * np.arange(1, int(round(t_end / dt_out)) + 1)
    t0 = time.process_time()
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(7), method=method, rtol=rtol,
                    atol=rtol * 1e-5, t_eval=t_eval)
    cpu = time.process_time() - t0
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[0], cpu, sol.nfev


def default_speed(integrator_kw, t_end=10.0, seed=1):
    """Emulated s per CPU s in the default configuration (noise on), 20 ms steps."""
    p = dataclasses.replace(GreeParams(), **integrator_kw)
    emu = GreeEmulator(p, seed=seed)
    emu.reset(EL)
    for _ in range(5):                      # warm-up (caches)
        emu.step(0.02, EL, 0.0, 0.0)
    _settle()
    n = int(round(t_end / 0.02))
    sat = 0.0
    t0 = time.process_time()
    for _ in range(n):
        sat += emu.step(0.02, EL, 0.0, 0.0).saturated_fraction
    return t_end / (time.process_time() - t0), sat / n


_CHILD = """
import time
t0 = time.process_time()
from vla_gree.emulator import GreeEmulator
from vla_gree.params import GreeParams
t1 = time.process_time()
emu = GreeEmulator(GreeParams(), seed=0)
emu.reset(0.785)
t2 = time.process_time()
emu.step(0.02, 0.785, 0.0, 0.0)
print(t1 - t0, t2 - t1, time.process_time() - t2)
"""


def first_call_times():
    """Print the child's CPU s to import, construct (kernels compiled or loaded), first step."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ('cold (empty numba cache)', 'warm (cached)'):
            out = subprocess.run([sys.executable, '-c', _CHILD], env=env, check=True,
                                 capture_output=True, text=True).stdout
            imp, con, first = (float(v) for v in out.split())
            print(f'first call, {label}: import {imp:.2f} CPU s, construction {con:.2f} '
                  f'(kernels compiled or loaded), first 20 ms step {first * 1e3:.1f} ms')


def main():
    """Print accuracies, speeds and ratios."""
    quick = '--quick' in sys.argv
    ref, cpu_ref, nfev_ref = run_ivp('DOP853', 1e-11)
    scale = np.max(np.abs(ref))
    print(f'reference DOP853 rtol 1e-11: {cpu_ref:.2f} CPU s, nfev {nfev_ref}, '
          f'max |theta1| {scale / MDEG_RAD:.4f} mdeg')
    cases = [('rk4', RK4), ('rk4', dict(integrator='rk4', dt_internal_s=50e-6))]
    for h in (1e-3, 5e-3, 20e-3):
        for ds in (100e-6, 200e-6):
            cases.append(('exponential', dict(dt_internal_s=h, dt_sample_s=ds)))
    errors = {}
    for name, kw in cases:
        _, th, cpu = run_emulator(params(**kw))
        err = np.max(np.abs(th - ref))
        errors[tuple(kw.items())] = err
        print(f'{name:11s} ' + ', '.join(f'{k} {v:g}' for k, v in kw.items() if k != 'integrator')
              + f': max err {err / MDEG_RAD:.2e} mdeg ({err / scale:.2e} rel), '
              f'{T_END / cpu:.2f} emulated s per CPU s (1 ms steps)')
    err_rk4 = errors[tuple(RK4.items())]
    default = GreeParams()
    new_kw = dict(dt_internal_s=default.dt_internal_s, dt_sample_s=default.dt_sample_s)
    _, th, _ = run_emulator(params(**new_kw))
    err_new = np.max(np.abs(th - ref))
    print(f'default exponential ({default.dt_internal_s:g} s, samples {default.dt_sample_s:g} s)'
          f': max err {err_new / MDEG_RAD:.2e} mdeg vs RK4 100 us {err_rk4 / MDEG_RAD:.2e} mdeg '
          f'({"meets" if err_new <= err_rk4 else "MISSES"} the RK4 accuracy)')
    # speed at the node's 20 ms step: bench scenario (unclipped) and default configuration
    t_long = 10.0
    sp = {}
    for name, kw in (('rk4', RK4), ('exponential', new_kw)):
        _, _, cpu = run_emulator(params(**kw), dt_out=0.02, t_end=t_long)
        sp[name, 'bench'] = t_long / cpu
        sp[name, 'default'], sat = default_speed(kw)
        print(f'{name:11s} 20 ms steps: {sp[name, "bench"]:.1f} emulated s per CPU s '
              f'(bench scenario, unclipped), {sp[name, "default"]:.1f} (default config, noise '
              f'on, drive clipped {100 * sat:.0f} % of the time: '
              f'{0.02e6 / sp[name, "default"]:.0f} CPU us per call)')
    for case in ('bench', 'default'):
        print(f'speed ratio exponential / rk4 ({case}): '
              f'{sp["exponential", case] / sp["rk4", case]:.1f}')
    print(f'default configuration: {sp["exponential", "default"]:.0f} x real time (goal 50: '
          f'{"met" if sp["exponential", "default"] >= 50.0 else "MISSED"}; not measured '
          f'here: the former pure-Python exponential path made 6 to 10)')
    first_call_times()
    if quick:
        return
    for method in ('RK45', 'LSODA', 'Radau'):
        for rtol in (3e-2, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
            try:
                th, cpu, nfev = run_ivp(method, rtol)
            except RuntimeError as exc:
                print(f'{method} rtol {rtol:g}: failed ({exc})')
                continue
            err = np.max(np.abs(th - ref))
            if err <= err_rk4 or cpu > 40.0:
                print(f'{method} rtol {rtol:g}: max err {err / MDEG_RAD:.2e} mdeg, '
                      f'{T_END / cpu:.3f} emulated s per CPU s, nfev {nfev}')
                break
        else:
            print(f'{method}: never reached the RK4 accuracy in the rtol ladder')


if __name__ == '__main__':
    main()
