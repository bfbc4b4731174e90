"""Start the antenna graph without ``ros2 launch``: the runner of a pip-only install.

Usage::

    tools/vla-env python -m vla_bringup.runner                 # whole graph, live time
    tools/vla-env python -m vla_bringup.runner --ns /ea01 --record out/bag1
    tools/vla-env python -m vla_bringup.runner --nodes plant,supervisor,az_servo,el_servo

Every node gets the same YAML parameter files as the launch file
(``vla_bringup/config/*.yaml``) and runs as its own process, exactly as ``ros2 run``
would start it. SIGINT or SIGTERM stops the children (SIGINT first, so they shut down
cleanly and the recorder flushes its bag), and the runner exits once all are gone.
"""

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

from vla_bringup.graph import (RECORDER, NodeSpec, default_param_files, ros_args,
                               select_nodes, sim_time_parameters)


def node_command(spec: NodeSpec, namespace: str, param_files: Sequence[Path],
                 overrides: Optional[Dict[str, object]] = None) -> List[str]:
    """Return the command line that runs ``spec`` as its own Python process."""
    module, function = spec.entry_point.split(':')
    code = f'import sys; from {module} import {function} as m; sys.exit(m())'
    return [sys.executable, '-c', code] + ros_args(spec, namespace, param_files, overrides)


class GraphProcesses:
    """Start, watch and stop the processes of a graph.

    Parameters
    ----------
    specs : sequence of NodeSpec
        Nodes to run.
    namespace : str
        Namespace of the antenna graph.
    param_files : sequence of Path
        Parameter YAML files given to every node.
    overrides : dict, optional
        Parameters set on every node after the files (e.g. ``{'use_sim_time': True}``).
    log_dir : Path, optional
        If given, each node's output goes to ``<log_dir>/<node>.log`` instead of the
        runner's own stdout.
    """

    def __init__(self, specs: Sequence[NodeSpec], namespace: str = '',
                 param_files: Sequence[Path] = (), overrides: Optional[dict] = None,
                 log_dir: Optional[Path] = None):
        self.specs = list(specs)
        self.namespace = namespace
        self.param_files = list(param_files)
        self.overrides = dict(overrides or {})
        self.log_dir = Path(log_dir) if log_dir else None
        self.processes: Dict[str, subprocess.Popen] = {}
        self._logs = []

    def start(self, spec_overrides: Optional[Dict[str, dict]] = None) -> None:
        """Start every node (per-node extra parameters in ``spec_overrides``)."""
        if self.log_dir:
            self.log_dir.mkdir(parents=True, exist_ok=True)
        for spec in self.specs:
            params = {**self.overrides, **(spec_overrides or {}).get(spec.name, {})}
            cmd = node_command(spec, self.namespace, self.param_files, params)
            out = None
            if self.log_dir:
                out = open(self.log_dir / f'{spec.name}.log', 'w')
                self._logs.append(out)
            # Own process group: a Ctrl-C in the terminal reaches the runner only, which
            # then stops the children in order.
            self.processes[spec.name] = subprocess.Popen(
                cmd, stdout=out, stderr=subprocess.STDOUT if out else None,
                start_new_session=True)

    def dead(self) -> Dict[str, int]:
        """Return ``{node: exit code}`` of the children that have exited."""
        return {name: p.returncode for name, p in self.processes.items()
                if p.poll() is not None}

    def stop(self, timeout_s: float = 8.0, first: Sequence[str] = ()) -> Dict[str, int]:
        """Stop all children: SIGINT, then SIGTERM, then SIGKILL; return their exit codes.

        The nodes named in ``first`` are stopped (together) and waited for before the
        rest, e.g. everything but the recorder, so that it records the way down.
        """
        first = [n for n in first if n in self.processes]
        rest = [n for n in self.processes if n not in first]
        for group in (first, rest):
            self._signal_and_wait(group, timeout_s)
        for log in self._logs:
            log.close()
        return {name: p.returncode for name, p in self.processes.items()}

    def _signal_and_wait(self, names: Sequence[str], timeout_s: float) -> None:
        for sig, wait_s in ((signal.SIGINT, timeout_s), (signal.SIGTERM, 3.0),
                            (signal.SIGKILL, 2.0)):
            alive = [n for n in names if self.processes[n].poll() is None]
            if not alive:
                return
            for name in alive:
                try:
                    os.killpg(self.processes[name].pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait_s
            while time.monotonic() < deadline and any(
                    self.processes[n].poll() is None for n in alive):
                time.sleep(0.05)


def parse_args(argv: Optional[Sequence[str]] = None) -> argparse.Namespace:
    """Parse the runner's command line."""
    parser = argparse.ArgumentParser(
        prog='vla_bringup.runner', description='Start the VLA antenna node graph.')
    parser.add_argument('--ns', default='', help='namespace of the antenna, e.g. /ea01')
    parser.add_argument('--nodes', default='',
                        help='comma-separated subset of nodes (default: the whole graph)')
    parser.add_argument('--params', action='append', default=[], type=Path,
                        help='extra parameter YAML applied after the defaults (repeatable)')
    parser.add_argument('--sim-time', action='store_true',
                        help='simulated time: the plant publishes /clock, nodes use it')
    parser.add_argument('--real-time-factor', type=float, default=1.0,
                        help='with --sim-time: simulated s per wall s (0: as fast as the '
                        'servos answer)')
    parser.add_argument('--record', type=Path, default=None,
                        help='also run the recorder into this (new) bag directory')
    parser.add_argument('--log-dir', type=Path, default=None,
                        help='write each node\'s output to <dir>/<node>.log')
    parser.add_argument('--duration', type=float, default=0.0,
                        help='stop after this many seconds (0: run until Ctrl-C)')
    return parser.parse_args(argv)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the graph until SIGINT/SIGTERM (or ``--duration``); return the exit status."""
    args = parse_args(argv)
    try:
        specs = select_nodes([n for n in args.nodes.split(',') if n])
    except ValueError as exc:
        print(f'runner: {exc}', file=sys.stderr)
        return 2
    if args.record is not None:
        if args.record.exists():
            print(f'runner: bag {args.record} exists; refusing to overwrite it',
                  file=sys.stderr)
            return 2
        specs.append(RECORDER)
    param_files = default_param_files() + list(args.params)
    overrides, per_node = {}, {}
    if args.sim_time:
        overrides, per_node['plant'] = sim_time_parameters(args.real_time_factor, time.time())
    if args.record is not None:
        per_node['recorder'] = {'bag_path': str(args.record)}
    graph = GraphProcesses(specs, args.ns, param_files, overrides, args.log_dir)

    stop_requested = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop_requested.append(signum))
    graph.start(per_node)
    print(f'runner: started {", ".join(s.name for s in specs)}'
          f'{" in " + args.ns if args.ns else ""}', flush=True)
    started = time.monotonic()
    status = 0
    while not stop_requested:
        dead = graph.dead()
        if dead:
            print(f'runner: node(s) exited: {dead}; stopping the graph', file=sys.stderr)
            status = 1
            break
        if args.duration and time.monotonic() - started >= args.duration:
            break
        time.sleep(0.2)
    # The recorder stops last so it still receives what the others publish on the way down.
    codes = graph.stop(first=[s.name for s in specs if s.name != RECORDER.name])
    print(f'runner: stopped ({codes})', flush=True)
    return status


if __name__ == '__main__':
    sys.exit(main())
