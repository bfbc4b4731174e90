"""Benchmark of the report and of the batch wind simulation.

    tools/vla-env python bench/bench_report.py [--seconds 150]

1. Writes a synthetic bag with the graph's topic mix and rates (plant sensors and drive
   commands 200 Hz per axis, servo status 50 Hz per axis, plant truth 200 Hz, pointing
   command 20 Hz with 10 look-ahead samples) and reports the time per million messages
   of (a) plain rosbags AnyReader reading + deserialising every message, (b) the same
   for the report's topics only, (c) bag_report.read_run + analyse, (d) the whole
   report command (plots and page). Ratios are against (b), the same work without the
   report's bookkeeping.
2. The Monte Carlo batch loop of wind_analysis (rigid model, exact discretisation):
   simulated seconds per wall second, for 1 and for 32 parallel runs.
"""

import argparse
import math
import pathlib
import tempfile
import time

import numpy as np

from vla_bringup import bag_report as br
from vla_bringup import recorder as core
from vla_bringup import report
from vla_bringup import wind_analysis as wa


def write_bag(path: pathlib.Path, seconds: float) -> int:
    """Write the synthetic bag; return its message count."""
    from builtin_interfaces.msg import Time
    from rclpy.serialization import serialize_message
    from vla_interfaces.msg import (AxisSensors, AxisStatus, DriveCommand, PlantTruth,
                                    PointingCommand, PointingSample, SourceStatus)

    rng = np.random.default_rng(0)
    bag = core.BagRecorder(path, core.make_typestore())
    topics = {'/ea01/az/sensors': 'AxisSensors', '/ea01/el/sensors': 'AxisSensors',
              '/ea01/az/drive_command': 'DriveCommand',
              '/ea01/el/drive_command': 'DriveCommand',
              '/ea01/az/servo_status': 'AxisStatus', '/ea01/el/servo_status': 'AxisStatus',
              '/ea01/plant/truth': 'PlantTruth', '/ea01/pointing_command': 'PointingCommand',
              '/ea01/source_status': 'SourceStatus'}
    for t, typ in topics.items():
        bag.add_topic(t, f'vla_interfaces/msg/{typ}')
    t0 = 1_800_000_000

    def stamp(k, rate):
        ns = int(k * 1e9 / rate)
        return Time(sec=t0 + ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def put(topic, msg, st):
        bag.write(topic, (st.sec * 1_000_000_000 + st.nanosec), serialize_message(msg))

    st = SourceStatus(state=SourceStatus.STATE_TRACKING)
    st.header.stamp = stamp(0, 1)
    put('/ea01/source_status', st, st.header.stamp)
    n200 = int(seconds * 200)
    for k in range(n200):
        s = stamp(k, 200)
        e = rng.normal(0.0, 1e-5, 4)
        for axis in ('az', 'el'):
            m = AxisSensors(encoder_angle_rad=0.5 + e[0], motor_current_a=[1.0, -1.0])
            m.header.stamp = s
            put(f'/ea01/{axis}/sensors', m, s)
            d = DriveCommand(motor_current_a=[1.0, -1.0])
            d.header.stamp = s
            put(f'/ea01/{axis}/drive_command', d, s)
            if k % 4 == 0:
                a = AxisStatus(mode=6, error_rad=e[1], position_rad=0.5)
                a.header.stamp = s
                put(f'/ea01/{axis}/servo_status', a, s)
        tr = PlantTruth(az_boresight_rad=0.5 + e[2], el_boresight_rad=0.8 + e[3])
        tr.header.stamp = s
        put('/ea01/plant/truth', tr, s)
        if k % 10 == 0:
            pc = PointingCommand(source_name='bench')
            pc.current = PointingSample(stamp=s, az_rad=0.5, el_rad=0.8)
            pc.lookahead = [PointingSample(stamp=s, az_rad=0.5, el_rad=0.8)] * 10
            put('/ea01/pointing_command', pc, s)
    bag.close()
    return bag.message_count


def plain_read(path: pathlib.Path, only_report_topics: bool) -> int:
    """Baseline: rosbags AnyReader reading and deserialising."""
    from rosbags.highlevel import AnyReader
    n = 0
    with AnyReader([path], default_typestore=core.make_typestore()) as reader:
        conns = [c for c in reader.connections
                 if not only_report_topics or br.classify_topic(c.topic)]
        for c, _, raw in reader.messages(connections=conns):
            reader.deserialize(raw, c.msgtype)
            n += 1
    return n


def timed(fn, *args):
    t = time.perf_counter()
    out = fn(*args)
    return time.perf_counter() - t, out


def main():
    """Run both benchmarks and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=150.0,
                        help='simulated length of the synthetic bag [s]')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = pathlib.Path(tmp) / 'bag'
        t_write, n = timed(write_bag, bag, args.seconds)
        print(f'synthetic bag: {n} messages ({args.seconds:g} s of graph traffic), '
              f'written in {t_write:.2f} s ({t_write / n * 1e6:.1f} s per million)')
        t_all, _ = timed(plain_read, bag, False)
        t_sel, n_sel = timed(plain_read, bag, True)
        t_core, run = timed(br.read_run, bag)
        t_an, _ = timed(br.analyse, run, 0.0)
        t_rep, _ = timed(report.write_report, bag, pathlib.Path(tmp) / 'out')
        per = 1e6 / n
        print(f'(a) rosbags read+deserialise all topics: {t_all * per:7.1f} s per million '
              'bag messages')
        print(f'(b) rosbags read+deserialise report topics ({n_sel}): '
              f'{t_sel * per:7.1f} s per million bag messages')
        print(f'(c) bag_report.read_run + analyse:      {(t_core + t_an) * per:7.1f} s per '
              f'million  ratio vs (b) {(t_core + t_an) / t_sel:.2f}')
        print(f'(d) whole report (plots, page):          {t_rep * per:7.1f} s per million  '
              f'ratio vs (b) {t_rep / t_sel:.2f}')
        # recorder throughput: BagRecorder.write of pre-serialized bytes (what the node does)
        from rclpy.serialization import serialize_message
        from vla_interfaces.msg import AxisSensors
        rec = core.BagRecorder(pathlib.Path(tmp) / 'bag2', core.make_typestore())
        rec.add_topic('/az/sensors', 'vla_interfaces/msg/AxisSensors')
        raw = serialize_message(AxisSensors())
        t_w, _ = timed(lambda: [rec.write('/az/sensors', k, raw) for k in range(100000)])
        rec.close()
        print(f'recorder core write: {1e5 / t_w:.3g} messages/s '
              f'(graph traffic ~1,100 messages/s per antenna)')
    p = wa.WindModelParams()
    from vla_bringup import studies
    cores = studies.cores_monte_carlo(1.7, duration_s=30.0, settle_s=5.0)
    if cores is not None:
        print(f'batch loop through vla_plant + vla_servo cores (1 ms plant step, 200 Hz '
              f'servo): {cores["sim_s_per_s"]:.3g} simulated s per wall s')
    for n_runs in (1, 32):
        duration = 600.0
        t_mc, r = timed(wa.monte_carlo, p, duration, n_runs, 0.02, 3)
        print(f'Monte Carlo batch loop, rigid model, dt 0.02 s, {n_runs} run(s) x '
              f'{duration:g} s: {n_runs * duration / t_mc:.3g} simulated s per wall s '
              f'(3-sigma {wa.three_sigma_arcsec(r.variance_rad2):.3f}" vs analytic '
              f'{wa.three_sigma_arcsec(r.analytic_variance_rad2):.3f}", predicted rel. std '
              f'of the variance {r.rel_std:.3f})')
    t_l, _ = timed(lambda: [wa.wind_variance_lyapunov(p.replace(crossover_rad_s=w))
                            for w in np.linspace(0.5, 3, 100)])
    t_i, _ = timed(lambda: [wa.rigid_wind_variance_i5(p.replace(crossover_rad_s=w))
                            for w in np.linspace(0.5, 3, 100)])
    print(f'analytic point: Lyapunov {t_l * 10:.2f} ms, memo I5 {t_i * 10:.3f} ms '
          f'(ratio {t_l / t_i:.0f})')
    assert math.isfinite(t_l)


if __name__ == '__main__':
    main()
