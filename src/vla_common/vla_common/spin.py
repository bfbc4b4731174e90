"""Run nodes in the Jazzy idiom, with the shutdown cases every node of the graph shares.

    def main(args=None):
        return run_node(EphemerisNode, args)

The executor is rclpy's EventsExecutor (about half the CPU per message of the default
SingleThreadedExecutor, measured in bench/bench_graph.py); ``VLA_EXECUTOR=single`` in the
environment selects the standard SingleThreadedExecutor instead. :func:`run_nodes` spins
several nodes (of one antenna or of several) in one process on one executor: the composed
layout of the runner and the launch file.
"""

import gc
import os
from typing import Callable, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.task import Future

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


def spin_slice(executor, duration_s: float) -> None:
    """Serve the executor's events for ``duration_s`` [s] of wall time, then return.

    The EventsExecutor serves them all inside one C++ call; the SingleThreadedExecutor
    serves one (its ``spin_once``).
    """
    if isinstance(executor, SingleThreadedExecutor):
        executor.spin_once(timeout_sec=duration_s)
    else:
        executor.spin_until_future_complete(Future(), timeout_sec=duration_s)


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
        # A Python loop of bounded spins, not spin(): the wheel's EventsExecutor.spin() runs
        # no timer and holds off SIGINT (measured here); returning every 0.25 s lets Python's
        # signal handling run. Each spin waits on a future that never completes, so it
        # serves every event of the 0.25 s inside C++: 27 % less CPU per message than one
        # spin_once per event (measured here, 500 Hz AxisSensors, both sides).
        # The start-up heap (numpy, scipy, numba, control, the models) never becomes
        # garbage: freeze it so the collector stops rescanning it (seen as the top entry of
        # a composed antenna's profile).
        gc.collect()
        gc.freeze()
        context = nodes[0].context if nodes else None
        while rclpy.ok(context=context):
            spin_slice(executor, 0.25)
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
