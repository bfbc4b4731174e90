"""Benchmark of the batch simulation: simulated seconds per CPU second, compile times.

Run: tools/vla-env python bench/bench_batch.py   (about a minute; prints a table)

Cases (flexible plant, worst-case wind, the memo's worst azimuth source, 50 Hz loop):

- ``reference``: the closed loop written plainly, call by call as the nodes make them
  (Tracker.command and status at every 20 Hz sample, sensors()/truth() dataclasses,
  DriveInput, AntennaPlant.step), on today's cores; the baseline in the same run.
- ``run_tracking``: vla_bringup.batch.run_tracking (compiled plant kernel through
  AntennaPlant.exchange, command stream precomputed by Tracker.samples); its one-off
  planning (Tracker.set_source + samples) and its loop are also timed apart.
- ``servo cores``: the AxisServo calls of that run replayed alone (their share of the loop:
  the ceiling of the batch while they are pure Python); ``supervisor core`` likewise for
  the Supervisor calls (the reference loop has none).
- ``run_many``: N Monte Carlo seeds in lockstep (PlantBank.exchange, one kernel call per
  loop sample for all antennas), serial and prange; antenna-seconds per CPU second.
- ``plant bank``: the plant side alone, PlantBank.exchange for N antennas with held
  inputs (what the loop could do with a compiled servo as well).

Times are CPU times (time.process_time: all threads of this process), best of a few
repeats: the machine is shared. The first line calibrates the interpreter (ns per
iteration of a plain Python loop) so numbers can be compared between machines.

Compile times run in subprocesses with a fresh NUMBA_CACHE_DIR: ``cold`` compiles every
kernel the batch uses, ``cached`` loads them from that cache.
"""

import math
import os
import subprocess
import sys
import tempfile
import time

from interpreter import ns_per_loop
from vla_bringup import batch as B
from vla_ephemeris.tracker import FRAME_HADEC, STATE_TRACKING, SourceSpec, Tracker
from vla_plant.params import PlantParams, WindParams
from vla_plant.plant import AntennaPlant, DriveInput, PlantBank
from vla_servo.axis_loop import AxisLoop, AxisLoopParams, drive_saturation
from vla_servo.axis_servo import AxisServo
from vla_servo.modes import ModeParams
from vla_servo.reference import CommandReference
from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor

LAT = math.radians(34.0784)
T0 = 1.8e9
SOURCE = SourceSpec(name='wc', frame=FRAME_HADEC, ha_rad=-0.04 * math.pi / 12,
                    dec_rad=LAT + math.radians(2.5), epoch_unix_s=T0)
PLANT = PlantParams(fidelity='flexible', wind=WindParams(preset='worst_case'))
SIM_S = 60.0

FIRST_USE = '''
import time
t0, w0 = time.process_time(), time.perf_counter()
import math
from vla_bringup.batch import BatchConfig, run_many, run_tracking
from vla_ephemeris.tracker import FRAME_HADEC, SourceSpec
src = SourceSpec(name='wc', frame=FRAME_HADEC, ha_rad=-0.04 * math.pi / 12,
                 dec_rad=math.radians(34.0784 + 2.5), epoch_unix_s=1.8e9)
t1, w1 = time.process_time(), time.perf_counter()
run_tracking(BatchConfig(src, 1.8e9, 0.1))
t2, w2 = time.process_time(), time.perf_counter()
run_many([BatchConfig(src, 1.8e9, 0.1, seed=s) for s in range(2)])
t3, w3 = time.process_time(), time.perf_counter()
run_many([BatchConfig(src, 1.8e9, 0.1, seed=s) for s in range(2)], parallel=True)
t4, w4 = time.process_time(), time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3, w4 - w0)
'''


def best(f, repeats=3):
    """Smallest CPU time of ``repeats`` calls of ``f`` [s]."""
    out = math.inf
    for _ in range(repeats):
        t0 = time.process_time()
        f()
        out = min(out, time.process_time() - t0)
    return out


def reference_loop(config):
    """The closed loop call by call as the nodes make them (see the module docstring)."""
    dt = 1.0 / config.rate_hz
    n = int(round(config.duration_s * config.rate_hz))
    every = max(1, int(round(config.rate_hz / config.pointing_hz)))
    tracker = Tracker()
    az0, el0 = B.source_position(config.source, config.start_unix_s, tracker.params)
    tracker.set_source(config.source, config.start_unix_s, az0, el0)
    plant = AntennaPlant(config.plant, seed=config.seed, az0_rad=az0, el0_rad=el0)
    loops = {a: AxisLoop(AxisLoopParams.for_axis(a)) for a in B.AXES}
    refs = {a: CommandReference() for a in B.AXES}
    acquired = None
    for k in range(n):
        t_s = k * dt
        t_unix = config.start_unix_s + t_s
        if k % every == 0:
            cmd = tracker.command(t_unix)
            for a in B.AXES:
                refs[a].set(t_s, getattr(cmd, f'{a}_rad'), getattr(cmd, f'{a}_rate_rad_s'),
                            getattr(cmd, f'{a}_accel_rad_s2'))
            if acquired is None and tracker.status(t_unix).state == STATE_TRACKING:
                acquired = t_s
        drives = {}
        for a in B.AXES:
            s = plant.sensors(a)
            r = refs[a].at(t_s, s.encoder_angle_rad)
            o = loops[a].step(config.mode, r.position_rad, r.rate_rad_s, r.accel_rad_s2,
                              s.encoder_angle_rad, s.tach_rate_rad_s, dt,
                              limit_upper=any(s.limit_upper), limit_lower=any(s.limit_lower),
                              drive_saturation=drive_saturation(s.current_limited,
                                                                s.motor_current_a))
            drives[a] = DriveInput(o.power_on, o.brakes_released,
                                   rate_command_rad_s=o.rate_command_rad_s,
                                   current_feedforward_a=o.current_feedforward_a)
        plant.truth()
        plant.step(dt, az=drives['az'], el=drives['el'])
    return acquired


class _Recorder:
    """Wraps the servo objects of a run and records every call for the replay."""

    def __init__(self, calls, obj, name):
        self._calls, self._obj, self._name = calls, obj, name

    def __getattr__(self, method):
        target = getattr(self._obj, method)

        def call(*args, **kwargs):
            self._calls.append((self._name, method, args, kwargs))
            return target(*args, **kwargs)
        return call


def _record(calls, obj, name, methods):
    """Record the calls of ``obj``'s ``methods`` (instance attributes shadow them)."""
    for method in methods:
        def call(*args, _method=method, _bound=getattr(obj, method), **kwargs):
            calls.append((name, _method, args, kwargs))
            return _bound(*args, **kwargs)
        setattr(obj, method, call)


def servo_share(config):
    """(loop CPU s, replayed servo-core CPU s, replayed supervisor-core CPU s) of one
    run_tracking loop."""
    dt, n = B._loop_shape(config)
    stream = B._command_stream(config, None, n)
    calls, sup_calls = [], []
    run = B._Run(config, stream)
    run.servos = {a: _Recorder(calls, run.servos[a], a) for a in B.AXES}
    _record(sup_calls, run.supervisor, 'sup', ('sample', 'tick', 'drive_enable'))
    _record(sup_calls, run.supervisor.machine, 'machine', ('request_mode',))
    run.tick = run._make_tick()
    readings = run.plant.readings()
    for k in range(n):
        readings = run.plant.exchange(dt, *run.tick(k, readings))

    def loop_only():
        r = B._Run(config, stream)
        tick, exchange, rd = r.tick, r.plant.exchange, r.plant.readings()
        for k in range(n):
            rd = exchange(dt, *tick(k, rd))

    def replay():
        objs = {a: AxisServo(AxisLoopParams.for_axis(a), axis=a) for a in B.AXES}
        prepared = [(getattr(objs[o], m), a, k) for o, m, a, k in calls]
        t0 = time.process_time()
        for f, a, k in prepared:
            f(*a, **k)
        return time.process_time() - t0

    def replay_supervisor():
        sup = Supervisor(ModeParams(startup_hold_s=0.0), SERVO_TIMEOUT_S, 0.0)
        objs = {'sup': sup, 'machine': sup.machine}
        prepared = [(getattr(objs[o], m), a, k) for o, m, a, k in sup_calls]
        t0 = time.process_time()
        for f, a, k in prepared:
            f(*a, **k)
        return time.process_time() - t0
    return (best(loop_only), min(replay() for _ in range(3)),
            min(replay_supervisor() for _ in range(3)))


def compile_times():
    """(cold, cached) first-use CPU times [s] of import, run_tracking, run_many serial and
    prange, plus the wall time of the whole cold / cached process."""
    env = dict(os.environ)
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env['NUMBA_CACHE_DIR'] = cache
        for _ in range(2):
            r = subprocess.run([sys.executable, '-c', FIRST_USE], env=env, check=True,
                               capture_output=True, text=True)
            out.append([float(v) for v in r.stdout.split()])
    return out


def main():
    """Print the table (see the module docstring)."""
    print(f'interpreter: {ns_per_loop():.0f} ns per plain Python loop iteration')
    cfg = B.BatchConfig(SOURCE, T0, SIM_S, plant=PLANT)
    B.run_tracking(B.BatchConfig(SOURCE, T0, 1.0, plant=PLANT))      # warm (cache)
    print(f'\nrun_tracking, flexible plant, worst-case wind, {SIM_S:.0f} s simulated '
          '(sim s per CPU s, best of 3)')
    t_ref = best(lambda: reference_loop(cfg), 2)
    t_new = best(lambda: B.run_tracking(cfg))
    dt, n = B._loop_shape(cfg)
    t_plan = best(lambda: B._command_stream(cfg, None, n))
    t_loop, t_servo, t_sup = servo_share(cfg)
    print(f'  reference (plain node-style loop)  {t_ref:7.3f} CPU s  {SIM_S / t_ref:8.0f}x')
    print(f'  run_tracking                       {t_new:7.3f} CPU s  {SIM_S / t_new:8.0f}x')
    print(f'    planning + command stream        {t_plan:7.3f} CPU s  (Tracker.set_source '
          'and samples, once a run)')
    print(f'    loop                             {t_loop:7.3f} CPU s  {SIM_S / t_loop:8.0f}x  '
          f'({t_loop / n * 1e6:.1f} us per 20 ms sample)')
    print(f'    servo cores in it (replayed)     {t_servo:7.3f} CPU s  {SIM_S / t_servo:8.0f}x  '
          f'({t_servo / t_loop:.0%} of the loop: AxisServo.step, .pointing, .set_mode)')
    print(f'    supervisor core in it (replayed) {t_sup:7.3f} CPU s  {SIM_S / t_sup:8.0f}x  '
          f'({t_sup / t_loop:.0%} of the loop: Supervisor.sample, .tick, .drive_enable)')
    print('  (the reference loop has no supervisor; run_tracking runs the supervisor core)')

    n_mc, mc_s = 16, 20.0
    cfgs = [B.BatchConfig(SOURCE, T0, mc_s, plant=PLANT, seed=s) for s in range(n_mc)]
    B.run_many(cfgs[:2], parallel=True)                                 # warm (cache)
    print(f'\nMonte Carlo, {n_mc} seeds x {mc_s:.0f} s (antenna-s per CPU s)')
    t_single = best(lambda: [B.run_tracking(c) for c in cfgs], 1)
    t_many = best(lambda: B.run_many(cfgs), 2)
    t_par = best(lambda: B.run_many(cfgs, parallel=True), 2)
    for name, t in (('run_tracking x N', t_single), ('run_many', t_many),
                    ('run_many parallel (prange)', t_par)):
        print(f'  {name:33s}  {t:7.3f} CPU s  {n_mc * mc_s / t:8.0f}')

    n_bank, bank_s = 64, 20.0
    plants = [AntennaPlant(PLANT, seed=s, az0_rad=0.1, el0_rad=1.0) for s in range(n_bank)]
    steps = int(bank_s / 0.02)
    drives = [((True, True, 1e-4, 0.5), (True, True, -1e-4, 0.5))] * n_bank
    print(f'\nplant side alone, {n_bank} antennas x {bank_s:.0f} s, held drive inputs '
          '(antenna-s per CPU s)')
    for parallel in (False, True):
        bank = PlantBank(plants, parallel=parallel)
        bank.exchange(0.02, drives)
        t = best(lambda: [bank.exchange(0.02, drives) for _ in range(steps)], 2)
        print(f'  PlantBank.exchange{" (prange)" if parallel else "":10s}       {t:7.3f} CPU s'
              f'  {n_bank * bank_s / t:8.0f}')
    one = plants[0]
    t = best(lambda: [one.exchange(0.02, *drives[0]) for _ in range(steps)], 2)
    print(f'  AntennaPlant.exchange, 1 antenna   {t:7.3f} CPU s  {bank_s / t:8.0f}')

    print('\nfirst use in a fresh process (CPU s): import, run_tracking, run_many, '
          'run_many prange; wall of the whole process')
    for name, v in zip(('cold (compile)', 'cached'), compile_times()):
        print(f'  {name:15s} import {v[0]:5.2f}  run_tracking {v[1]:5.2f}  run_many {v[2]:5.2f}'
              f'  prange {v[3]:5.2f}   wall {v[4]:5.2f} s')


if __name__ == '__main__':
    main()
