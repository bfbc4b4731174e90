"""Every node of one or more antennas in one process, on one executor (composed layout).

ROS 2 composition for rclpy: each node is its own rclpy Node with its own name, namespace,
remappings and parameter files (its ``--ros-args``, exactly as a separate process would get
them), spun by one EventsExecutor (:func:`vla_common.spin.run_nodes`)::

    ros2 run vla_bringup antenna_container --antennas 8
    tools/vla-env python -m vla_bringup.container --antennas 2 --sim-time

The runner (``--layout per-antenna|one-process``) and the launch file (``layout:=...``)
start it with the nodes they planned (``--entries-json``, :func:`vla_bringup.graph.plan`,
grouped by :func:`vla_bringup.graph.process_groups`).
"""

import argparse
import importlib
import json
import sys
from typing import Callable, List, Optional, Sequence

from vla_common.spin import run_nodes

from vla_bringup.graph import container_entries


def _factory(node_class: str, args: Sequence[str]) -> Callable:
    module, name = node_class.split(':')
    cls = getattr(importlib.import_module(module), name)
    return lambda: cls(cli_args=list(args), use_global_arguments=False)


def factories(entries: Sequence[dict]) -> List[Callable]:
    """Return a node factory per entry (``{'node_class': 'mod:Class', 'args': [...]}``)."""
    return [_factory(e['node_class'], e['args']) for e in entries]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Build the planned nodes and spin them in this process until shutdown."""
    from vla_bringup import runner
    parser = argparse.ArgumentParser(prog='vla_bringup.container', description=__doc__.split(
        '\n')[0])
    runner.add_graph_arguments(parser)
    parser.add_argument('--entries-json', default='',
                        help='the planned nodes as JSON (what the runner passes)')
    argv = list(sys.argv[1:] if argv is None else argv)
    # ROS arguments of the process itself (if any) are rclpy's, not ours.
    ros = argv.index('--ros-args') if '--ros-args' in argv else len(argv)
    args = parser.parse_args(argv[:ros])
    if args.entries_json:
        entries = json.loads(args.entries_json)
    else:
        try:
            entries = container_entries(runner.plan_from_args(args))
        except ValueError as exc:
            print(f'antenna_container: {exc}', file=sys.stderr)
            return 2
    return run_nodes(factories(entries), ['container'] + argv[ros:])


if __name__ == '__main__':
    sys.exit(main())
