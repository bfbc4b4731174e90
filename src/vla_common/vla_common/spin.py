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
import signal
import threading
from typing import Callable, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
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


def spin_slice(executor, duration_s: float, until: Optional[Future] = None) -> None:
    """Serve the executor's events for ``duration_s`` [s] of wall time, then return (or
    as soon as ``until`` completes).

    The EventsExecutor serves them all inside one C++ call (whose timeout is only checked
    when its queue runs empty: a saturated node returns when ``until`` completes); the
    SingleThreadedExecutor serves one (its ``spin_once``).
    """
    if isinstance(executor, SingleThreadedExecutor):
        executor.spin_once(timeout_sec=duration_s)
    else:
        executor.spin_until_future_complete(until or Future(), timeout_sec=duration_s)


def run_nodes(factories: Sequence[Callable[[], Node]],
              args: Optional[Sequence[str]] = None) -> int:
    """Init rclpy, build every node with its factory, spin them on one executor; return 0.

    SIGINT and SIGTERM (Ctrl-C, ``ros2 launch``, the runner) end the spin as soon as the
    callback running then returns, then the nodes are destroyed and the context shut down:
    no callback ever runs on a context that is already down. rclpy's own signal handlers
    are not installed for that reason (in the main thread): they shut the context down at
    once, so a callback running at that moment failed on its next publish ("publisher's
    context is invalid") or, chained to Python's handler, raised KeyboardInterrupt inside
    the callback; the EventsExecutor logged either as FATAL (in 10 of 31, then 4 of 17
    graph stops measured with bench/bench_stops.py). A
    signal that arrives while the nodes are being built (the numba kernels compile then)
    ends the process as soon as they are. An external shutdown ends the spin quietly; a
    RuntimeError once the context is down is a clean exit too; any other error is raised.
    """
    stop = Future()         # completed by SIGINT / SIGTERM: ends the spin slice at once

    def on_signal(signum, frame):
        if not stop.done():
            stop.set_result(signum)

    main = threading.current_thread() is threading.main_thread()
    previous = {}
    if main:
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, on_signal)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO if main else None)
    nodes = []
    executor = None
    try:
        executor = make_executor()
        for factory in factories:
            nodes.append(factory())
            executor.add_node(nodes[-1])
        # A Python loop of bounded spins, not spin(): the wheel's EventsExecutor.spin() runs
        # no timer and holds off SIGINT (measured here); returning every 0.25 s lets the
        # loop see a signal. Each spin waits on a future that never completes, so it
        # serves every event of the 0.25 s inside C++: 27 % less CPU per message than one
        # spin_once per event (measured here, 500 Hz AxisSensors, both sides).
        # The start-up heap (numpy, scipy, numba, control, the models) never becomes
        # garbage: freeze it so the collector stops rescanning it (seen as the top entry of
        # a composed antenna's profile).
        gc.collect()
        gc.freeze()
        context = nodes[0].context if nodes else None
        while rclpy.ok(context=context) and not stop.done():
            spin_slice(executor, 0.25, stop)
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
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0


def run_node(factory: Callable[[], Node], args: Optional[Sequence[str]] = None) -> int:
    """Run one node (see :func:`run_nodes`): what every node's ``main()`` calls."""
    return run_nodes([factory], args)
