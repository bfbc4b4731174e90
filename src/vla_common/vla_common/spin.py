"""Run nodes in the Jazzy idiom, with the shutdown cases every node of the graph shares.

    def main(args=None):
        return run_node(EphemerisNode, args)

The executor is rclpy's EventsExecutor (about half the CPU per message of the default
SingleThreadedExecutor, measured in bench/bench_graph.py); ``VLA_EXECUTOR=single`` in the
environment selects the standard SingleThreadedExecutor instead. :func:`run_nodes` spins
several nodes (of one antenna or of several) in one process on one executor: the composed
layout of the runner and the launch file, where one /clock subscription sets every node's
sim-time clock (:func:`share_sim_clock`).
"""

import functools
import gc
import os
import re
import signal
import sys
import threading
from typing import Callable, Optional, Sequence

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterValueException, ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

EXECUTOR_ENV = 'VLA_EXECUTOR'
# rclpy's text of a declared parameter's refusal: value, reason, name
_RCLPY_INVALID = re.compile(r'Invalid parameter value \((.*)\) for parameter\. '
                            r'Reason: (.*): ([^:]+)$', re.S)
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
    """Serve the executor's events for ``duration_s`` [s] of wall time, then return (or as
    soon as ``until`` completes).

    The EventsExecutor serves them all inside one C++ call (whose timeout is only checked
    when its queue runs empty: a saturated node returns when ``until`` completes); the
    SingleThreadedExecutor serves one (its ``spin_once``).
    """
    if isinstance(executor, SingleThreadedExecutor):
        executor.spin_once(timeout_sec=duration_s)
    else:
        executor.spin_until_future_complete(until or Future(), timeout_sec=duration_s)


def share_sim_clock(node: Node, owner: Optional[Node]) -> Optional[Node]:
    """Drive ``node``'s sim-time clock from ``owner``'s /clock subscription; return the owner.

    rclpy gives every node with ``use_sim_time`` its own /clock subscription, so in one
    process of N such nodes each /clock message is delivered, taken and deserialised N
    times (one antenna composed: 6, at 11x sim time about 580 messages a wall second).
    The first sim-time node of the process becomes the owner; each later one has its clock
    attached to the owner's TimeSource and its own subscription removed, so one delivery
    sets every clock. A node that does not use sim time is left alone (and so is every
    node if rclpy's TimeSource is not where this expects it). A run-time change of
    ``use_sim_time`` on the owner applies to every clock it drives.
    """
    source = getattr(node, '_time_source', None)      # rclpy's (no public handle)
    if source is None or not source.ros_time_is_active:
        return owner
    if owner is None:
        return node
    source.detach_node()                  # destroys the node's own /clock subscription
    owner._time_source.attach_clock(node.get_clock())
    return owner


def interval_clock(node: Node) -> Clock:
    """The clock on which ``node`` measures how long things last: its own clock in sim
    time, else the steady (monotonic) clock.

    On the ROS clock a step of the system clock (NTP or PTP setting it) is elapsed time:
    a step forward meets every hold at once (a wind resume hold, a contact timeout) and a
    step back stalls the node's timers and holds, and keeps a lost contact young, for its
    length. Stamps stay on the ROS clock; only durations move to this one. Chosen when
    called, by ``use_sim_time`` then; a later change of ``use_sim_time`` on ``node`` is
    refused with the reason (its timers and holds would stay on the clock chosen).
    """
    sim = bool(node.get_parameter('use_sim_time').value)

    def fixed(params):
        for p in params:
            if p.name == 'use_sim_time' and bool(p.value) != sim:
                return SetParametersResult(
                    successful=False, reason=f'use_sim_time is {sim} from the start of '
                    f'{node.get_name()}: its timers and holds run on that clock (restart the '
                    'node to change it)')
        return SetParametersResult(successful=True)
    node.add_on_set_parameters_callback(fixed)
    return node.get_clock() if sim else _steady_clock()


@functools.cache
def _steady_clock() -> Clock:
    """One steady Clock for the process: the EventsExecutor keeps a clock manager (and a
    thread) per clock that has timers, so the nodes of a composed antenna share this one."""
    return Clock(clock_type=ClockType.STEADY_TIME)


def subscribed_by(node: Node, publisher, node_name: str) -> bool:
    """Whether discovery has matched ``publisher`` (of ``node``) with a subscription of a
    node named ``node_name`` (in any namespace). A message published once before that is
    lost to it. A count of matched subscriptions alone does not tell (a recorder subscribes
    to every topic), nor the graph alone (it can list a subscription before its match):
    both must agree."""
    infos = node.get_subscriptions_info_by_topic(publisher.topic_name)
    return (any(i.node_name == node_name for i in infos)
            and publisher.get_subscription_count() >= len(infos))


def start_error_text(exc: BaseException) -> str:
    """One line saying why a node refused to start on its parameters."""
    text = str(exc)
    found = _RCLPY_INVALID.match(text)
    if isinstance(exc, InvalidParameterValueException) and found:
        value, reason, name = found.groups()
        return f'parameter {name} = {value} refused: {reason}'
    return text


def run_nodes(factories: Sequence[Callable[[], Node]],
              args: Optional[Sequence[str]] = None) -> int:
    """Init rclpy, build every node with its factory, spin them on one executor; return 0.

    Signals (SIGINT: Ctrl-C, ``ros2 launch``; SIGTERM: the runner, launch's escalation):
    rclpy's own handlers are not installed in the main thread. While the nodes are being
    built (imports, numba compiles: seconds) a signal raises KeyboardInterrupt at once, as
    Python's default does, so a stop during the start never waits for the build. Once they
    spin, a signal only completes a future that ends the spin slice as soon as the callback
    running then returns; then the nodes are destroyed and the context shut down. So no
    callback ever runs on a context that is down, and no KeyboardInterrupt surfaces inside
    one: rclpy's handler shut the context down at once, and the EventsExecutor logged the
    callback's failure FATAL or let a pybind11 "Unable to convert call argument" escape
    (exit 1; seen in CI). An external shutdown ends the spin quietly; a RuntimeError once
    the context is down is a clean exit too; any other error is raised. The nodes are
    destroyed and the context shut down in every case.

    A node that refuses its parameters at start (a value outside its range, a file that
    does not load: ValueError, OSError or an rclpy ParameterException from its constructor)
    ends the process with one line on stderr naming the parameter, its value and the
    reason, and exit code 2 (SystemExit), not a traceback.
    """
    main = threading.current_thread() is threading.main_thread()
    stop = Future()             # completed by SIGINT / SIGTERM once the nodes spin

    def abort(signum, frame):
        raise KeyboardInterrupt

    def note(signum, frame):
        if not stop.done():
            stop.set_result(signum)

    previous = {}
    if main:
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, abort)
    nodes = []
    executor = None
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO if main else None)
        executor = make_executor()
        clock_owner = None
        for factory in factories:
            try:
                nodes.append(factory())
            except (ValueError, OSError, ParameterException) as exc:
                name = getattr(factory, '__name__', 'node')
                print(f'{name}: not started: {start_error_text(exc)}', file=sys.stderr)
                raise SystemExit(2) from None     # console script or python -m alike
            clock_owner = share_sim_clock(nodes[-1], clock_owner)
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
        for sig in previous:
            signal.signal(sig, note)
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
