"""Run nodes in the Jazzy idiom, with the shutdown cases every node of the graph shares.

    def main(args=None):
        return run_node(EphemerisNode, args)

The executor is rclpy's EventsExecutor (about half the CPU per message of the default
SingleThreadedExecutor, measured in bench/bench_graph.py); ``VLA_EXECUTOR=single`` in the
environment selects the standard SingleThreadedExecutor instead. :func:`run_nodes` spins
several nodes (of one antenna or of several) in one process on one executor: the composed
layout of the runner and the launch file.
"""

import os
from typing import Callable, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

EXECUTOR_ENV = 'VLA_EXECUTOR'
EXECUTORS = ('events', 'single')


def executor_kind() -> str:
    """Return the executor chosen by ``$VLA_EXECUTOR`` ('events', the default, or 'single').

    Raises
    ------
    ValueError
        On any other value, naming the choices.
    """
    kind = os.environ.get(EXECUTOR_ENV, 'events').strip().lower() or 'events'
    if kind not in EXECUTORS:
        raise ValueError(f'{EXECUTOR_ENV}={kind!r} is not one of {EXECUTORS}')
    return kind


def make_executor(kind: Optional[str] = None, context=None):
    """Build the executor of ``kind`` (default :func:`executor_kind`) for ``context``."""
    kind = kind or executor_kind()
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


def run_nodes(factories: Sequence[Callable[[], Node]],
              args: Optional[Sequence[str]] = None) -> int:
    """Init rclpy, build every node with its factory, spin them on one executor; return 0.

    Ctrl-C and an external shutdown end the spin quietly. A SIGINT/SIGTERM that shuts the
    context down while the executor takes a message surfaces in Jazzy as a RuntimeError from
    rclpy: that is a clean exit too when the context is already down; any other error is
    raised. The nodes are destroyed and the context shut down in every case.
    """
    rclpy.init(args=args)
    nodes = []
    executor = None
    try:
        executor = make_executor()
        for factory in factories:
            nodes.append(factory())
            executor.add_node(nodes[-1])
        # spin_once in a Python loop, not spin(): the wheel's EventsExecutor.spin() runs no
        # timer and holds off SIGINT (measured here); the loop also lets Python's signal
        # handling run between events.
        context = nodes[0].context if nodes else None
        while rclpy.ok(context=context):
            executor.spin_once(timeout_sec=0.25)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():
            raise
    finally:
        for node in nodes:
            if executor is not None:
                executor.remove_node(node)
            node.destroy_node()
        if executor is not None:
            executor.shutdown()
        rclpy.try_shutdown()
    return 0


def run_node(factory: Callable[[], Node], args: Optional[Sequence[str]] = None) -> int:
    """Run one node (see :func:`run_nodes`): what every node's ``main()`` calls."""
    return run_nodes([factory], args)
