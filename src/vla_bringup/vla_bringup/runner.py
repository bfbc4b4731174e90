"""Start the antenna graph without ``ros2 launch``: the runner of a pip-only install.

Usage::

    tools/vla-env python -m vla_bringup.runner                 # whole graph, live time
    tools/vla-env python -m vla_bringup.runner --ns /ea01 --record out/bag1
    tools/vla-env python -m vla_bringup.runner --nodes plant,supervisor,az_servo,el_servo
    tools/vla-env python -m vla_bringup.runner --antennas 8 --layout per-antenna

Every node gets the same YAML parameter files as the launch file
(``vla_bringup/config/*.yaml``) and runs as its own process, exactly as ``ros2 run``
would start it; ``--layout per-antenna`` runs each antenna's nodes in one process on one
executor (:mod:`vla_bringup.container`), ``--layout one-process`` (or ``--one-process``)
every node of every antenna in one, the recorder always in its own
(:func:`vla_bringup.graph.process_groups`). SIGINT or
SIGTERM stops the children (SIGINT first, so they shut down cleanly and the recorder
flushes its bag), and the runner exits once all are gone.

As ``ros2 launch`` does by default, a process that exits is reported and the others keep
running, so a crashed node meets the graph's safety reactions (the plant's command
watchdog, the supervisor's servo and sensor checks, the drive's enable timeout) instead of
a shutdown; ``--respawn az_servo,plant`` (or ``all``) restarts those after
``--respawn-delay`` seconds, ``--on-exit shutdown`` stops the graph at the first exit.
The runner exits 1 if any process exited non-zero.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

from vla_bringup.graph import (DDS_TRANSPORTS, LAYOUTS, RECORDER, NodeLaunch,
                               antenna_namespaces, array_parameters, container_entries,
                               dds_environment, default_param_files, plan, process_groups,
                               select_nodes, sim_time_parameters)


def node_command(entry: NodeLaunch) -> List[str]:
    """Return the command line that runs ``entry`` as its own Python process."""
    code = ('import sys; from vla_common.entry import run; '
            f'sys.exit(run({entry.spec.entry_point!r}))')
    return [sys.executable, '-c', code] + list(entry.args)


def container_command(entries: Sequence[NodeLaunch]) -> List[str]:
    """Return the command line that runs all ``entries`` in one process (composed)."""
    code = ("import sys; from vla_common.entry import run; "
            "sys.exit(run('vla_bringup.container:main'))")
    payload = json.dumps(container_entries(entries))
    return [sys.executable, '-c', code, '--entries-json', payload]


class GraphProcesses:
    """Start, watch and stop the processes of a planned graph.

    Parameters
    ----------
    entries : sequence of NodeLaunch
        Nodes to run (:func:`vla_bringup.graph.plan`).
    log_dir : Path, optional
        If given, each process's output goes to ``<log_dir>/<label>.log`` instead of the
        runner's own stdout.
    layout : str
        One of :data:`vla_bringup.graph.LAYOUTS`: ``per-node`` (default), ``per-antenna``
        or ``one-process`` (:func:`vla_bringup.graph.process_groups`).
    dds_transport : str
        One of :data:`vla_bringup.graph.DDS_TRANSPORTS`: ``udp`` (default) or ``shm``, set
        in the children's environment (:func:`vla_bringup.graph.dds_environment`).
    antennas_per_process : int
        One-process layout: one container per this many antennas (0: one for all).
    """

    def __init__(self, entries: Sequence[NodeLaunch], log_dir: Optional[Path] = None,
                 layout: str = 'per-node', dds_transport: str = 'udp',
                 antennas_per_process: int = 0):
        self.entries = list(entries)
        self.log_dir = Path(log_dir) if log_dir else None
        self.groups = process_groups(self.entries, layout, antennas_per_process)
        dds_environment(dds_transport)           # ValueError now, not at the start
        self.dds_transport = dds_transport
        self.processes: Dict[str, subprocess.Popen] = {}
        self._logs = []

    def environment(self) -> Dict[str, str]:
        """The children's environment: this process' with the DDS transport's."""
        return {**os.environ, **dds_environment(self.dds_transport)}

    def commands(self) -> Dict[str, List[str]]:
        """Return ``{process label: command line}`` of the layout."""
        return {g.label: container_command(g.entries) if g.composed
                else node_command(g.entries[0]) for g in self.groups}

    def start(self) -> None:
        """Start every process."""
        if self.log_dir:
            self.log_dir.mkdir(parents=True, exist_ok=True)
        for label, cmd in self.commands().items():
            out = None
            if self.log_dir:
                out = open(self.log_dir / (label.strip('/').replace('/', '.') + '.log'), 'w')
                self._logs.append(out)
            # Own process group: a Ctrl-C in the terminal reaches the runner only, which
            # then stops the children in order.
            self.processes[label] = subprocess.Popen(
                cmd, stdout=out, stderr=subprocess.STDOUT if out else None,
                start_new_session=True, env=self.environment())

    def restart(self, label: str) -> str:
        """Start the process ``label`` again (it must have exited), with the same command
        and log file (appended); return what changed, in words ('' nothing).

        A recorder given a ``bag_path`` records on into ``<bag_path>_<k>`` (the next that
        does not exist): the cut bag is never overwritten, and the same path would be
        refused (review finding: a respawned recorder never recorded again)."""
        if self.processes[label].poll() is None:
            raise ValueError(f'{label} is still running')
        cmd, note = self.commands()[label], ''
        bag = next((e.params.get('bag_path') for e in self.entries
                    if e.label == label and e.spec.name == RECORDER.name), None)
        if bag:
            k = 1
            while Path(f'{bag}_{k}').exists():
                k += 1
            cmd = cmd + ['-p', f'bag_path:={bag}_{k}']
            note = (f'; recording on into {bag}_{k} (what it recorded before: {bag}, '
                    f'python -m vla_bringup.recorder reindex {bag} if it was killed)')
        out = None
        if self.log_dir:
            out = open(self.log_dir / (label.strip('/').replace('/', '.') + '.log'), 'a')
            self._logs.append(out)
        self.processes[label] = subprocess.Popen(
            cmd, stdout=out, stderr=subprocess.STDOUT if out else None,
            start_new_session=True, env=self.environment())
        return note

    def dead(self) -> Dict[str, int]:
        """Return ``{label: exit code}`` of the children that have exited."""
        return {name: p.returncode for name, p in self.processes.items()
                if p.poll() is not None}

    def stop(self, timeout_s: float = 8.0, last: Sequence[str] = (RECORDER.name,)
             ) -> Dict[str, int]:
        """Stop all children: SIGINT, then SIGTERM, then SIGKILL; return their exit codes.

        The processes whose label ends in a name of ``last`` (default: the recorder) are
        stopped after the others have gone, so that the recorder records the way down.
        """
        late = [n for n in self.processes if n.rsplit('/', 1)[-1] in last]
        early = [n for n in self.processes if n not in late]
        for group in (early, late):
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


class ExitWatcher:
    """What the runner does when a child exits: report it once, respawn it if asked.

    Parameters
    ----------
    graph : GraphProcesses
    respawn : sequence of str
        Process labels or node names (the label's last part) to restart, or ``all``.
    delay_s : float
        [s] wait before a restart.
    """

    def __init__(self, graph: 'GraphProcesses', respawn: Sequence[str], delay_s: float):
        self.graph = graph
        self.respawn = set(respawn)
        self.delay_s = delay_s
        self.failed = False           # a process exited non-zero
        self._seen: Dict[str, float] = {}     # label: time its exit was seen
        self._gone = set()            # exited and not to be restarted

    def _respawns(self, label: str) -> bool:
        return 'all' in self.respawn or label in self.respawn \
            or label.rsplit('/', 1)[-1] in self.respawn

    def poll(self, now_s: float) -> List[str]:
        """Check the children at ``now_s`` [s]; return the report lines of this call."""
        lines = []
        for label, code in self.graph.dead().items():
            if label in self._gone:
                continue
            if label not in self._seen:
                self._seen[label] = now_s
                self.failed |= code != 0
                then = (f'; restarting in {self.delay_s:g} s' if self._respawns(label)
                        else '; the others keep running')
                lines.append(f'{label} exited with {code}{then}')
                if not self._respawns(label):
                    self._gone.add(label)
            elif now_s - self._seen[label] >= self.delay_s:
                note = self.graph.restart(label)
                del self._seen[label]
                lines.append(f'{label} restarted{note}')
        return lines

    def all_gone(self) -> bool:
        """True once every process has exited for good."""
        return self._gone == set(self.graph.processes)


def add_graph_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options that choose the graph (shared by the runner and the container)."""
    parser.add_argument('--ns', default='', help='namespace of the antenna, e.g. /ea01 '
                        '(one antenna)')
    parser.add_argument('--antennas', type=int, default=1,
                        help='number of antennas, namespaces /ea01 .. /eaNN')
    parser.add_argument('--nodes', default='',
                        help='comma-separated subset of nodes (default: the whole graph)')
    parser.add_argument('--params', action='append', default=[], type=Path,
                        help='extra parameter YAML applied after the defaults (repeatable)')
    parser.add_argument('--sim-time', action='store_true',
                        help='simulated time in lockstep (one clock for all antennas)')
    parser.add_argument('--real-time-factor', type=float, default=1.0,
                        help='with --sim-time: simulated s per wall s (0: as fast as the '
                        'servos answer)')
    parser.add_argument('--array', nargs='?', const='', default=None, metavar='SUBARRAYS',
                        help='also start the array controller; SUBARRAYS as '
                        '"A=/ea01,/ea02;B=/ea03" (default: every antenna in subarray all)')


def plan_from_args(args: argparse.Namespace, per_node: Optional[Dict[str, dict]] = None,
                   recorder: Optional[Dict[str, object]] = None) -> List[NodeLaunch]:
    """Plan the graph the options describe (ValueError on a bad node name or count)."""
    specs = select_nodes([n for n in args.nodes.split(',') if n])
    namespaces = antenna_namespaces(args.antennas, args.ns)
    overrides, per_node, clock = {}, dict(per_node or {}), None
    if args.sim_time:
        overrides, plant, clock = sim_time_parameters(args.real_time_factor, time.time(),
                                                      namespaces)
        per_node['plant'] = {**plant, **per_node.get('plant', {})}
        if not any(spec.name == 'plant' for spec in specs):
            clock = None
    array = None if getattr(args, 'array', None) is None else \
        array_parameters(namespaces, args.array)
    return plan(specs, namespaces, default_param_files() + list(args.params), overrides,
                per_node, clock, recorder, array)


def parse_args(argv: Optional[Sequence[str]] = None) -> argparse.Namespace:
    """Parse the runner's command line."""
    parser = argparse.ArgumentParser(
        prog='vla_bringup.runner', description='Start the VLA antenna node graph.')
    add_graph_arguments(parser)
    parser.add_argument('--layout', choices=LAYOUTS, default='per-node',
                        help='processes: one per node (as ros2 run), one per antenna, or '
                        'one for all (each container: one executor)')
    parser.add_argument('--one-process', action='store_const', const='one-process',
                        dest='layout', help='same as --layout one-process')
    parser.add_argument('--antennas-per-process', type=int, default=0, metavar='M',
                        help='with --one-process: one container per M antennas, so each '
                        'executor has a core (0, the default: one for all)')
    parser.add_argument('--dds-transport', choices=DDS_TRANSPORTS, default='udp',
                        help='udp (default): no shared memory, so a killed node cannot '
                        'stall its peers; shm: FastDDS\' default')
    parser.add_argument('--record', type=Path, default=None,
                        help='also run the recorder into this (new) bag directory')
    parser.add_argument('--log-dir', type=Path, default=None,
                        help='write each process\'s output to <dir>/<label>.log')
    parser.add_argument('--on-exit', choices=('continue', 'shutdown'), default='continue',
                        help='when a process exits: keep the others running (default, as '
                        'ros2 launch) or stop the graph')
    parser.add_argument('--respawn', default='',
                        help="comma-separated node names or process labels to restart when "
                        "they exit, or 'all'")
    parser.add_argument('--respawn-delay', type=float, default=2.0,
                        help='seconds to wait before a restart')
    parser.add_argument('--duration', type=float, default=0.0,
                        help='stop after this many seconds (0: run until Ctrl-C)')
    return parser.parse_args(argv)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the graph until SIGINT/SIGTERM (or ``--duration``); return the exit status."""
    args = parse_args(argv)
    if args.record is not None and args.record.exists():
        print(f'runner: bag {args.record} exists; refusing to overwrite it', file=sys.stderr)
        return 2
    recorder = None if args.record is None else {'bag_path': str(args.record)}
    try:
        entries = plan_from_args(args, recorder=recorder)
        graph = GraphProcesses(entries, args.log_dir, args.layout, args.dds_transport,
                               args.antennas_per_process)
    except ValueError as exc:
        print(f'runner: {exc}', file=sys.stderr)
        return 2

    stop_requested = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop_requested.append(signum))
    graph.start()
    print(f'runner: started {len(entries)} nodes in {len(graph.processes)} process(es): '
          f'{", ".join(e.label for e in entries)}', flush=True)
    started = time.monotonic()
    watcher = ExitWatcher(graph, [n for n in args.respawn.split(',') if n],
                          args.respawn_delay)
    while not stop_requested:
        exits = watcher.poll(time.monotonic())
        for line in exits:
            print(f'runner: {line}', file=sys.stderr, flush=True)
        if exits and args.on_exit == 'shutdown':
            print('runner: --on-exit shutdown: stopping the graph', file=sys.stderr)
            break
        if watcher.all_gone():
            print('runner: every process has exited', file=sys.stderr)
            break
        if args.duration and time.monotonic() - started >= args.duration:
            break
        time.sleep(0.2)
    status = 1 if watcher.failed else 0
    # The recorder stops last so it still receives what the others publish on the way down.
    codes = graph.stop()
    print(f'runner: stopped ({codes})', flush=True)
    return status


if __name__ == '__main__':
    sys.exit(main())
