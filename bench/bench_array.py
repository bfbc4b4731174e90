"""Eight antennas live in two subarrays tracking two sources (issue 12's done-means).

    tools/vla-env python bench/bench_array.py [--hold-s 180] [--antennas-per-process 4]

Starts the runner as a user would (``python -m vla_bringup.runner --antennas 8
--one-process --antennas-per-process 4 --array "A=/ea01,..,/ea04;B=/ea05,..,/ea08"``),
waits for every axis in standby, asks remote position of all eight, then commands one
sidereal source to each subarray through ``/array/set_source`` (HADEC near the zenith, so
the slews from the zenith stow are short), and measures:

- the per-antenna answers and the time from the command to the array controller's
  "every antenna on source" event, per subarray, against the baseline of the same run: the
  longest acquisition time the antennas' own plans predicted (SourceStatus
  acquisition_time_s on acceptance); the ratio is what the live graph and the controller's
  settling add to the plan;
- then, over ``--hold-s`` seconds: every drop out of remote position (antenna_status), every
  "off source" event of a subarray, and every trip of a plant's drive watchdog (the
  graph's logs, bench_graph.watchdog_trips).

Run on a quiet machine (2 cores here); prints one line per measurement.
"""

import argparse
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

NAMESPACES = [f'/ea{i:02d}' for i in range(1, 9)]
SUBARRAYS = {'A': NAMESPACES[:4], 'B': NAMESPACES[4:]}
# (hour angle [h], declination above the latitude [deg]) per subarray
SOURCES = {'A': (-0.05, 4.0), 'B': (0.05, 6.0)}
MODE_STANDBY, MODE_REMOTE_POSITION = 3, 6


def _runner(per_process, log_dir):
    spec = ';'.join(f'{k}=' + ','.join(v) for k, v in SUBARRAYS.items())
    cmd = [sys.executable, '-m', 'vla_bringup.runner', '--antennas', str(len(NAMESPACES)),
           '--one-process', '--antennas-per-process', str(per_process), '--array', spec,
           '--log-dir', str(log_dir)]
    return subprocess.Popen(cmd, stdout=open(Path(log_dir) / 'runner.out', 'w'),
                            stderr=subprocess.STDOUT, start_new_session=True)


def main(argv=None):
    """Run the measurement; 0 when both subarrays came on source."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--hold-s', type=float, default=180.0)
    parser.add_argument('--antennas-per-process', type=int, default=4)
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(40 + os.getpid() % 50))
    import rclpy
    from std_msgs.msg import String
    from vla_bringup.demo import VLA_LATITUDE_RAD
    from vla_ephemeris import qos
    from vla_ephemeris.geometry import hadec_to_azel
    from vla_interfaces.msg import AntennaStatus, Source, SourceStatus
    from vla_interfaces.srv import SetMode, SetSubarraySource
    from bench_graph import watchdog_trips

    log_dir = Path(tempfile.mkdtemp(prefix='bench_array_'))
    runner = _runner(args.antennas_per_process, log_dir)
    rclpy.init()
    node = rclpy.create_node('bench_array_operator')
    events, status, drops, watching = [], {}, [], [False]
    planned = {}     # namespace -> predicted acquisition [s] after the command (plan)

    def on_source_status(ns, m):
        if watching[0] and ns not in planned and m.accepted and m.name.startswith('src'):
            planned[ns] = time.monotonic() - t_command + m.acquisition_time_s

    def on_status(ns, m):
        prev = status.get(ns)
        if prev is not None and watching[0]:
            for a in ('az', 'el'):
                if getattr(prev, f'{a}_mode') == MODE_REMOTE_POSITION != getattr(m, f'{a}_mode'):
                    drops.append((time.monotonic(), ns, a, m.message))
        status[ns] = m

    node.create_subscription(String, '/array/events',
                             lambda m: events.append((time.monotonic(), m.data)), qos.COMMAND)
    for ns in NAMESPACES:
        node.create_subscription(AntennaStatus, f'{ns}/antenna_status',
                                 lambda m, ns=ns: on_status(ns, m), qos.LATCHED)
        node.create_subscription(SourceStatus, f'{ns}/source_status',
                                 lambda m, ns=ns: on_source_status(ns, m), qos.LATCHED)
    modes = {ns: node.create_client(SetMode, f'{ns}/set_mode') for ns in NAMESPACES}
    set_source = node.create_client(SetSubarraySource, '/array/set_source')

    def spin(pred, timeout_s):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and not pred():
            rclpy.spin_once(node, timeout_sec=0.05)
        return pred()

    ok = False
    try:
        if not spin(lambda: set_source.service_is_ready() and len(status) == len(NAMESPACES)
                    and all(s.az_mode == s.el_mode == MODE_STANDBY for s in status.values()),
                    300.0):
            seen = {ns: (s.az_mode, s.el_mode) for ns, s in status.items()}
            print(f'not all in standby (az, el modes): {seen}')
            return 1
        futures = [modes[ns].call_async(SetMode.Request(
            axis=SetMode.Request.AXIS_BOTH, mode=MODE_REMOTE_POSITION,
            requester=SetMode.Request.REQUESTER_REMOTE)) for ns in NAMESPACES]
        spin(lambda: all(f.done() for f in futures), 20.0)
        print('remote position:', sum(f.done() and f.result().success for f in futures),
              f'of {len(NAMESPACES)} accepted', flush=True)
        t_command = time.monotonic()
        watching[0] = True
        for name, (ha_h, ddec_deg) in SOURCES.items():
            src = Source(name=f'src{name}', frame=Source.FRAME_HADEC, ha_rad=ha_h * math.pi / 12,
                         dec_rad=VLA_LATITUDE_RAD + math.radians(ddec_deg))
            az, el = hadec_to_azel(src.ha_rad, src.dec_rad, VLA_LATITUDE_RAD)
            f = set_source.call_async(SetSubarraySource.Request(subarray=name, source=src))
            spin(f.done, 20.0)
            r = f.result()
            print(f'subarray {name}: {src.name} at az {math.degrees(az):.1f} el '
                  f'{math.degrees(el):.1f} deg: success {r.success}, '
                  f'{sum(r.accepted)} of {len(r.accepted)} accepted {r.message}', flush=True)

        def on_source(name):
            return [t for t, e in events if f'subarray {name}: every antenna on source' in e]
        if not spin(lambda: all(on_source(n) for n in SUBARRAYS), 400.0):
            print('not every subarray on source within 400 s:', [e for _, e in events][-4:])
            return 1
        for name, members in SUBARRAYS.items():
            took = on_source(name)[0] - t_command
            known = [planned[ns] for ns in members if ns in planned]
            plan = max(known) if len(known) == len(members) else math.nan
            print(f'subarray {name}: every antenna on source {took:.1f} s after the command; '
                  f'planned acquisition {plan:.1f} s; ratio {took / plan:.3f}', flush=True)
        t_hold, wall_hold = time.monotonic(), time.time()
        spin(lambda: False, args.hold_s)
        off = [e for t, e in events if 'off source' in e and t > t_hold]
        held = [d for d in drops if d[0] > t_hold]
        trips = watchdog_trips(log_dir, wall_hold, time.time())
        print(f'held {args.hold_s:.0f} s: {len(held)} drops out of remote position '
              f'{held[:3]}; {len(off)} off-source events {off[:2]}; {trips} drive-watchdog '
              f'trips (logs: {log_dir})', flush=True)
        ok = True
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        os.killpg(runner.pid, signal.SIGINT)
        try:
            runner.wait(timeout=30.0)
        except subprocess.TimeoutExpired:
            os.killpg(runner.pid, signal.SIGKILL)
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
