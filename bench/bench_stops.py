"""Stop the whole graph N times with SIGINT, as ``ros2 launch`` does on Ctrl-C, and count the
stops in which every process exits 0 within launch's 5 s grace.

    ROS_DOMAIN_ID=58 ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \\
        tools/vla-env python bench/bench_stops.py --runs 50

Each run starts every node (one process per node, the recorder too), waits for both axes
to stand by, commands a source and remote position, waits a random 0-5 s (so the stop falls
in different phases: planning, slewing, recording), sends SIGINT to every process at once
and times each exit. ``--during-start`` sends it instead a random 0-4 s after the start
(imports, the numba kernels' compilation, discovery). A process still running after 5 s,
or exiting non-zero, fails the run; the harness then stops what is left (SIGTERM,
SIGKILL) and goes on.
"""

import argparse
import os
import random
import signal
import sys
import tempfile
import time
from pathlib import Path

GRACE_S = 5.0              # launch's sigterm_timeout default


def _command(ex, status, set_mode, set_source, rng) -> None:
    """Wait for standby, command a source and remote position, wait 0-5 s."""
    from vla_bringup.demo_node import spin_until
    from vla_interfaces.msg import AxisStatus, Source
    from vla_interfaces.srv import SetMode, SetSource
    spin_until(ex, lambda: status and status[-1].az_mode == AxisStatus.MODE_STANDBY
               and status[-1].el_mode == AxisStatus.MODE_STANDBY
               and set_source.service_is_ready(), 60.0)
    set_source.call_async(SetSource.Request(source=Source(
        name='stop test', frame=Source.FRAME_AZEL, az_rad=0.5, el_rad=0.9)))
    set_mode.call_async(SetMode.Request(axis=2, mode=AxisStatus.MODE_REMOTE_POSITION))
    spin_until(ex, lambda: False, rng.uniform(0.0, 5.0))


def one_run(k: int, log_root: Path, rng: random.Random, during_start: bool = False) -> tuple:
    """Start, command, stop; return (ok, {label: (exit code, seconds after SIGINT)})."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from vla_bringup import graph
    from vla_bringup.runner import GraphProcesses
    from vla_interfaces.msg import AntennaStatus
    from vla_interfaces.srv import SetMode, SetSource
    from vla_servo import qos

    ns = f'/stops{os.getpid() % 1000}x{k}'
    specs = graph.select_nodes()
    entries = graph.plan(specs, [ns], graph.default_param_files(),
                         recorder={'bag_path': str(log_root / f'bag{k}')})
    procs = GraphProcesses(entries, log_dir=log_root / f'run{k}')
    context = Context()
    rclpy.init(context=context)
    probe = Node('stops_probe', namespace=ns, context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(probe)
    status = []
    probe.create_subscription(AntennaStatus, 'antenna_status', status.append, qos.LATCHED)
    set_mode = probe.create_client(SetMode, 'set_mode')
    set_source = probe.create_client(SetSource, 'set_source')

    result = {}
    try:
        procs.start()
        if during_start:
            from vla_bringup.demo_node import spin_until
            spin_until(ex, lambda: False, rng.uniform(0.0, 4.0))
        else:
            _command(ex, status, set_mode, set_source, rng)
        t0 = time.monotonic()
        for p in procs.processes.values():
            try:
                os.killpg(p.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
        pending = dict(procs.processes)
        while pending and time.monotonic() - t0 < GRACE_S:
            for label, p in list(pending.items()):
                if p.poll() is not None:
                    result[label] = (p.returncode, time.monotonic() - t0)
                    del pending[label]
            time.sleep(0.02)
        for label in pending:
            result[label] = (None, GRACE_S)
    finally:
        procs.stop(timeout_s=1.0)
        ex.shutdown()
        probe.destroy_node()
        context.try_shutdown()
    ok = all(code == 0 for code, _ in result.values())
    return ok, result


def main(argv=None) -> int:
    """Run the stops; print each failure and the count."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--runs', type=int, default=50)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--during-start', action='store_true',
                    help='SIGINT 0-4 s after the start instead of after a command')
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    log_root = Path(tempfile.mkdtemp(prefix='bench-stops-'))
    good = 0
    slowest = 0.0
    for k in range(args.runs):
        ok, result = one_run(k, log_root, rng, args.during_start)
        good += ok
        slowest = max([slowest] + [t for _, t in result.values()])
        line = ', '.join(f'{label.rsplit("/", 1)[-1]} {code} in {t:.2f} s'
                         for label, (code, t) in sorted(result.items()))
        print(f'run {k + 1}: {"ok  " if ok else "FAIL"} {line}', flush=True)
    print(f'{good} of {args.runs} stops with every process exiting 0 within {GRACE_S:.0f} s '
          f'of SIGINT; slowest exit {slowest:.2f} s (logs in {log_root})')
    return 0 if good == args.runs else 1


if __name__ == '__main__':
    sys.exit(main())
