"""Benchmark the live graph: K antennas, both process layouts, CPU and message rates.

For each layout (one process per node, one per antenna, all in one; graph.process_groups)
and K = 1, 2, 4, 8
... antennas (namespaces /ea01 ..), start the graphs (vla_bringup.graph.plan, the runner's
GraphProcesses), give every antenna a source and both axes remote position, then measure
for ``--measure-s`` seconds:

- CPU-s per wall-s of all graph processes (utime + stime from /proc, children included);
- (``--record``: the recorder too, recording every topic of every antenna;)
- per antenna: az/sensors rate and the p99 inter-arrival at this monitor, the
  pointing_command rate, and every drop out of remote position from the command to the
  end of the measurement (an axis leaving it: one per transition, antenna_status), and
  every trip of a plant's drive watchdog in that time (brakes set: the servo's commands
  late; counted from the graph's logs);
- the hypervisor's CPU steal in that time, and how often it took a vCPU away for 50 ms or
  more (``StealWatch``: whatever ran there stood still);

and print one table and the largest K that holds (rates within 5 % of nominal, p99 at
most twice the sensor period, no drop, no watchdog trip). The baseline in the same run is
one antenna, one process per node, with rclpy's SingleThreadedExecutor
(``VLA_EXECUTOR=single``) over FastDDS' shared memory: the CPU column's ratio is against
it. ``--dds udp,shm`` runs the cases on both DDS transports
(vla_bringup.graph.dds_environment; default udp).
``--sim-k`` also runs K antennas in lockstep simulated time free-running (no pacing) and
reports simulated s per wall s and drops.

Run on a quiet machine (the monitor shares the cores with the graph):

    tools/vla-env python bench/bench_graph.py                       # K = 1, 2, 4, 8
    tools/vla-env python bench/bench_graph.py --k 8 --measure-s 600 --layouts per-antenna
    tools/vla-env python bench/bench_graph.py --k 8 --layouts one-process/4   # 2 containers

A layout ``one-process/M`` runs one container per M antennas (the runner's
``--one-process --antennas-per-process M``).
"""

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from interpreter import ns_per_loop
from vla_bringup.graph import LAYOUTS     # per-node, per-antenna, one-process

SENSOR_HZ = 50.0      # plant publish_rate_hz (plant.yaml)
POINTING_HZ = 20.0    # ephemeris rate_hz (ephemeris.yaml)


def _ticks_of_tree(root_pids):
    """Return utime + stime [clock ticks] of the processes in the trees of ``root_pids``."""
    parent, ticks = {}, {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat') as f:
                fields = f.read().rsplit(')', 1)[1].split()
        except OSError:
            continue
        pid = int(entry)
        parent[pid] = int(fields[1])
        # utime, stime, cutime, cstime: fields 14-17 of stat, 12-15 after the name
        ticks[pid] = sum(int(v) for v in fields[11:15])
    total, todo, seen = 0, list(root_pids), set()
    while todo:
        pid = todo.pop()
        if pid in seen:
            continue
        seen.add(pid)
        total += ticks.get(pid, 0)
        todo.extend(c for c, p in parent.items() if p == pid)
    return total


class StealWatch:
    """The hypervisor's CPU steal while it runs (a thread reading /proc/stat every 20 ms).

    ``steal_per_wall``: CPU-s per wall-s the VM's vCPUs were taken away; ``stops``: how
    often one vCPU was taken for at least ``stop_s`` at once (whatever ran on it stood
    still that long: measured here, 100 ms at a time).
    """

    def __init__(self, stop_s=0.05, period_s=0.02):
        import threading
        self.stop_s, self.period_s = stop_s, period_s
        self.hz = os.sysconf('SC_CLK_TCK')
        self.total = self.stops = 0
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    @staticmethod
    def _read():
        with open('/proc/stat') as f:
            return [int(line.split()[8]) for line in f if line.startswith('cpu')
                    and line[3].isdigit()]

    def _run(self):
        prev = self._read()
        while not self._done.wait(self.period_s):
            cur = self._read()
            for a, b in zip(prev, cur):
                d = b - a
                self.total += d
                self.stops += d >= self.stop_s * self.hz
            prev = cur

    def __enter__(self):
        self._t0 = time.monotonic()
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._done.set()
        self._thread.join()
        self.steal_per_wall = self.total / self.hz / (time.monotonic() - self._t0)


def cpu_seconds(processes):
    """CPU seconds used so far by the graph's processes and their children."""
    return _ticks_of_tree([p.pid for p in processes.values()]) / os.sysconf('SC_CLK_TCK')


class Monitor:
    """A client node per run: commands the antennas and records what the bench measures."""

    def __init__(self, namespaces):
        import rclpy
        from rclpy.node import Node
        from vla_interfaces.msg import (AntennaStatus, AxisSensors, PointingCommand, Source,
                                        SourceStatus)
        from vla_interfaces.srv import SetMode

        from vla_bringup.qos import COMMAND, LATCHED, TELEMETRY
        from vla_common.spin import make_executor, subscribed_by
        from rosgraph_msgs.msg import Clock
        self.rclpy = rclpy
        rclpy.init()
        self.node = Node('bench_monitor')
        self.executor = make_executor('events')
        self.executor.add_node(self.node)
        self.namespaces = list(namespaces)
        self.arrivals = {ns: [] for ns in namespaces}
        self.pointing = {ns: 0 for ns in namespaces}
        self.antenna = {ns: None for ns in namespaces}
        self.source = {ns: None for ns in namespaces}
        self.drops = {ns: [] for ns in namespaces}
        self.sim_time_s = None
        self.counting = False
        self.watching = False
        self.source_pub, self.mode_client = {}, {}
        for ns in namespaces:
            n = self.node
            n.create_subscription(AxisSensors, f'{ns}/az/sensors',
                                  lambda m, ns=ns: self._on_sensors(ns), TELEMETRY)
            n.create_subscription(PointingCommand, f'{ns}/pointing_command',
                                  lambda m, ns=ns: self._on_pointing(ns), COMMAND)
            n.create_subscription(AntennaStatus, f'{ns}/antenna_status',
                                  lambda m, ns=ns: self._on_antenna(ns, m), LATCHED)
            n.create_subscription(SourceStatus, f'{ns}/source_status',
                                  lambda m, ns=ns: self.source.__setitem__(ns, m), LATCHED)
            self.source_pub[ns] = n.create_publisher(Source, f'{ns}/source', COMMAND)
            self.mode_client[ns] = n.create_client(SetMode, f'{ns}/set_mode')
        self.node.create_subscription(Clock, '/clock', self._on_clock, 10)
        self._types = (AxisSensors, Source, SourceStatus, SetMode)
        self._subscribed_by = subscribed_by

    def _on_sensors(self, ns):
        if self.counting:
            self.arrivals[ns].append(time.monotonic())

    def _on_pointing(self, ns):
        if self.counting:
            self.pointing[ns] += 1

    def _on_antenna(self, ns, m):
        # a drop: an axis leaving remote position once it was commanded there, until the
        # measurement ends (one per transition, with the supervisor's reason)
        remote = 6
        prev = self.antenna[ns]
        if self.watching and prev is not None:
            for axis in ('az', 'el'):
                if getattr(prev, f'{axis}_mode') == remote != getattr(m, f'{axis}_mode'):
                    self.drops[ns].append(f'{ns} {axis}: {m.message}')
        self.antenna[ns] = m

    def _on_clock(self, m):
        self.sim_time_s = m.clock.sec + 1e-9 * m.clock.nanosec

    def spin_until(self, predicate, timeout_s):
        """Spin until ``predicate()`` or ``timeout_s`` of wall time; return its value."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return predicate()

    def spin_for(self, duration_s):
        """Spin for ``duration_s`` of wall time."""
        self.spin_until(lambda: False, duration_s)

    def all_in(self, mode):
        """True when both axes of every antenna are in ``mode``."""
        return all(a is not None and a.az_mode == mode and a.el_mode == mode
                   for a in self.antenna.values())

    def command(self, ha_rad, dec_rad, timeout_s):
        """Give every antenna the source and remote position; return '' or why not."""
        _, Source, SourceStatus, SetMode = self._types
        # a source published before discovery has matched the ephemeris' subscription is
        # lost (seen: the container busy compiling at start-up), so wait for the match
        if not self.spin_until(lambda: all(self._subscribed_by(self.node, p, 'ephemeris')
                                           for p in self.source_pub.values()), timeout_s):
            return 'no ephemeris subscribed to the source topic'
        for ns in self.namespaces:
            self.source_pub[ns].publish(Source(name='bench', frame=Source.FRAME_HADEC,
                                               ha_rad=ha_rad, dec_rad=dec_rad))
        futures = {}
        for ns in self.namespaces:
            if not self.mode_client[ns].wait_for_service(timeout_sec=10.0):
                return f'{ns}: no set_mode service'
            futures[ns] = self.mode_client[ns].call_async(SetMode.Request(
                axis=SetMode.Request.AXIS_BOTH, mode=6,
                requester=SetMode.Request.REQUESTER_REMOTE))
        if not self.spin_until(lambda: all(f.done() for f in futures.values()), timeout_s):
            return 'set_mode not answered'
        refused = {ns: f.result().message for ns, f in futures.items()
                   if not f.result().success}
        if refused:
            return f'set_mode refused: {refused}'
        self.watching = True
        tracking = SourceStatus.STATE_TRACKING
        if not self.spin_until(lambda: all(s is not None and s.state == tracking
                                           for s in self.source.values()), timeout_s):
            return 'not all antennas tracking'
        return ''

    def close(self):
        """Destroy the node and shut rclpy down."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def _source():
    from vla_bringup.demo import worst_case_source
    return worst_case_source()


def run_case(layout, k, measure_s, sim=False, executor='events', log_root=None, record=False,
             dds='udp'):
    """Run one case (``dds``: the graph's DDS transport); return its measurements."""
    from vla_bringup.graph import NODES, antenna_namespaces, default_param_files, plan
    from vla_bringup.graph import sim_time_parameters
    from vla_bringup.runner import GraphProcesses
    namespaces = antenna_namespaces(k)
    ha, dec, az0, el0 = _source()
    per_node = {'plant': {'az0_rad': az0 - math.radians(0.2),
                          'el0_rad': el0 - math.radians(0.2)}}
    overrides, clock = {}, None
    if sim:
        overrides, plant, clock = sim_time_parameters(0.0, time.time(), namespaces)
        per_node['plant'].update(plant)
    log_dir = Path(tempfile.mkdtemp(prefix=f"bench_{layout.replace('/', '-')}_{k}_",
                                    dir=log_root))
    recorder = {'bag_path': str(log_dir / 'bag')} if record else None
    entries = plan(NODES, namespaces, default_param_files(), overrides, per_node, clock,
                   recorder)
    os.environ['VLA_EXECUTOR'] = executor
    row = {'layout': layout, 'k': k, 'executor': executor, 'sim': sim, 'why': '',
           'record': record, 'dds': dds}
    name, _, per_process = layout.partition('/')     # one-process/4: 4 antennas a process
    try:
        graph = GraphProcesses(entries, log_dir, name, dds, int(per_process or 0))
    except ValueError as exc:
        row['why'] = str(exc)
        return row
    graph.start()
    os.environ['VLA_EXECUTOR'] = 'events'
    mon = Monitor(namespaces)
    try:
        if not mon.spin_until(lambda: mon.all_in(3) or graph.dead(), 60.0 + 20.0 * k):
            row['why'] = f'not all in standby (dead: {graph.dead()})'
            return row
        t_command = time.time()
        why = mon.command(ha, dec, 60.0 + 10.0 * k)
        if why:
            row['why'] = why
            return row
        mon.spin_for(2.0)
        mon.counting = True
        each0 = {n: cpu_seconds({n: p}) for n, p in graph.processes.items()}
        cpu0, wall0, sim0 = cpu_seconds(graph.processes), time.monotonic(), mon.sim_time_s
        with StealWatch() as steal:
            mon.spin_for(measure_s)
        cpu1, wall1, sim1 = cpu_seconds(graph.processes), time.monotonic(), mon.sim_time_s
        each1 = {n: cpu_seconds({n: p}) for n, p in graph.processes.items()}
        mon.counting = False
        mon.watching = False
        row['brakes'] = watchdog_trips(log_dir, t_command, time.time())
        row['steal'] = (steal.steal_per_wall, steal.stops)
        wall = wall1 - wall0
        row['cpu_per_wall'] = (cpu1 - cpu0) / wall
        # per node (summed over antennas): where the CPU goes
        per_node = {}
        for n in each1:
            role = n.rsplit('/', 1)[-1]
            per_node[role] = per_node.get(role, 0.0) + (each1[n] - each0[n]) / wall
        row['per_node'] = per_node
        row['dead'] = graph.dead()
        if sim:
            row['sim_per_wall'] = (sim1 - sim0) / wall if sim0 and sim1 else math.nan
        rates, p99s, prates = [], [], []
        for ns in namespaces:
            t = np.array(mon.arrivals[ns])
            rates.append((len(t) - 1) / (t[-1] - t[0]) if len(t) > 2 else 0.0)
            p99s.append(float(np.percentile(np.diff(t), 99)) if len(t) > 2 else math.inf)
            prates.append(mon.pointing[ns] / wall)
        row['sensor_hz_min'] = min(rates)
        row['p99_ms_max'] = 1e3 * max(p99s)
        row['pointing_hz_min'] = min(prates)
        row['drops'] = sum(len(v) for v in mon.drops.values())
        row['drop_text'] = [d for v in mon.drops.values() for d in v][:3]
        return row
    finally:
        mon.close()
        codes = graph.stop()
        row['exit_codes'] = sorted(set(codes.values()))


def watchdog_trips(log_dir, t0_s, t1_s):
    """The plant drive watchdog's trips (brakes set: an axis' drive commands late) logged
    by the graph's processes between the wall times ``t0_s`` and ``t1_s`` [s]."""
    from vla_plant.drive_guard import COMMANDS_LOST_TEXT
    n = 0
    for path in Path(log_dir).glob('*.log'):
        for line in path.read_text(errors='replace').splitlines():
            if COMMANDS_LOST_TEXT in line:
                try:
                    stamp = float(line.split('] [', 2)[1].split(']')[0])
                except (IndexError, ValueError):
                    continue
                n += t0_s <= stamp <= t1_s
    return n


def holds(row, sim=False):
    """True when the case held: rates, p99, no drop and no drive-watchdog trip (sim: no
    drop)."""
    if row.get('why') or 'cpu_per_wall' not in row or row.get('dead'):
        return False
    if sim:
        return row['drops'] == 0
    rate_ok = (row['sensor_hz_min'] >= 0.95 * SENSOR_HZ
               and row['pointing_hz_min'] >= 0.95 * POINTING_HZ)
    return bool(rate_ok and row['p99_ms_max'] <= 2.0e3 / SENSOR_HZ and row['drops'] == 0
                and row.get('brakes', 0) == 0)


def fmt(row, baseline_cpu):
    """One table line."""
    if 'cpu_per_wall' not in row:
        return (f"{row['layout']:<12}{row['k']:>3} {row['executor']:<7}{row['dds']:<4}"
                f" FAILED: {row['why']}")
    ratio = row['cpu_per_wall'] / baseline_cpu if baseline_cpu else math.nan
    text = (f"{row['layout'] + ('+rec' if row.get('record') else ''):<12}{row['k']:>3} "
            f"{row['executor']:<7}{row['dds']:<4}"
            f"{row['cpu_per_wall']:>8.3f}{row['cpu_per_wall'] / row['k']:>9.3f}{ratio:>8.2f}"
            f"{row['sensor_hz_min']:>9.1f}{row['p99_ms_max']:>8.1f}"
            f"{row['pointing_hz_min']:>8.1f}{row['drops']:>6}{row.get('brakes', 0):>7}"
            f"{row['steal'][0]:>7.3f}{row['steal'][1]:>6}")
    if row.get('sim'):
        text += f"   sim/wall {row['sim_per_wall']:.2f}"
    text += '   holds' if holds(row, row.get('sim')) else '   FAILS'
    if row['drops']:
        text += f"  {row['drop_text']}"
    if row.get('per_node') and len(row['per_node']) > 1:
        text += '\n' + ' ' * 16 + 'per node: ' + ', '.join(
            f'{n} {v / row["k"]:.3f}' for n, v in sorted(row['per_node'].items(),
                                                         key=lambda kv: -kv[1]))
    return text


def main(argv=None):
    """Run the cases, print the table and the largest K that holds per layout."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--k', default='1,2,4,8', help='antenna counts, comma separated')
    parser.add_argument('--layouts', default=','.join(LAYOUTS))
    parser.add_argument('--measure-s', type=float, default=30.0)
    parser.add_argument('--sim-k', default='1,2', help='antenna counts in sim time ('' none)')
    parser.add_argument('--sim-layouts', default='per-node',
                        help='layouts of the sim-time cases, comma separated')
    parser.add_argument('--no-baseline', action='store_true')
    parser.add_argument('--record', action='store_true',
                        help='also run the recorder (every topic of every antenna)')
    parser.add_argument('--dds', default='udp',
                        help="the graph's DDS transports to run, comma separated (udp, shm); "
                        'the baseline runs on shm, FastDDS\' default')
    parser.add_argument('--stop-on-fail', action='store_true',
                        help='per layout, stop at the first K that does not hold')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(40 + os.getpid() % 50))
    rows = []
    speed_before = ns_per_loop()
    print(f'interpreter before: {speed_before:.0f} ns per plain Python loop iteration',
          flush=True)
    header = (f"{'layout':<12}{'K':>3} {'exec':<7}{'dds':<4}{'CPU/s':>8}{'per ant':>9}{'ratio':>8}"
              f"{'sens Hz':>9}{'p99 ms':>8}{'pnt Hz':>8}{'drops':>6}{'brakes':>7}"
              f"{'steal':>7}{'stops':>6}")
    baseline = math.nan
    if not args.no_baseline:
        row = run_case('per-node', 1, args.measure_s, executor='single', record=args.record,
                       dds='shm')
        rows.append(row)
        baseline = row.get('cpu_per_wall', math.nan)
        print(header + '\n' + fmt(row, baseline), flush=True)
    best = {}
    transports = [x for x in args.dds.split(',') if x]
    for dds in transports:
        for layout in [x for x in args.layouts.split(',') if x]:
            for k in [int(x) for x in args.k.split(',') if x]:
                row = run_case(layout, k, args.measure_s, record=args.record, dds=dds)
                rows.append(row)
                print(fmt(row, baseline), flush=True)
                if holds(row):
                    best[(layout, dds)] = k
                elif args.stop_on_fail:
                    break
    for layout in [x for x in args.sim_layouts.split(',') if x]:
        for k in [int(x) for x in args.sim_k.split(',') if x]:
            row = run_case(layout, k, args.measure_s, sim=True, record=args.record,
                           dds=transports[0] if transports else 'udp')
            rows.append(row)
            print(fmt(row, baseline), flush=True)
    print('\n' + header)
    for row in rows:
        print(fmt(row, baseline))
    for (layout, dds), k in best.items():
        print(f'largest K that holds, {layout}, {dds}: {k}')
    print(f'(baseline: per-node, K=1, SingleThreadedExecutor, {baseline:.3f} CPU-s/s; ratio = '
          'CPU / baseline; sensor rate and p99 inter-arrival of az/sensors at the monitor; '
          'steal: CPU-s/s the hypervisor took from the vCPUs, stops: times it took one for '
          '50 ms or more)')
    print(f'interpreter: {speed_before:.0f} ns per plain Python loop iteration before the '
          f'cases, {ns_per_loop():.0f} after (this machine drifts: compare runs at one speed)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
