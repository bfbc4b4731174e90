"""The demo's operator: a client node that commands the graph and measures the tracking.

It does what an astronomer would do by hand: wait for standby, publish a source, switch
both axes to remote position, and watch the servos' own error (command minus measured position,
AxisStatus.error_rad) while tracking. The true pointing error (command minus the plant's
true boresight) is the bag report's business (vla_bringup.bag_report).
"""

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from vla_bringup.demo import SETTLE_S, summarise
from vla_bringup.qos import COMMAND, LATCHED, TELEMETRY
from vla_common.spin import interval_clock, subscribed_by
from vla_interfaces.msg import AntennaStatus, AxisStatus, Source, SourceStatus
from vla_interfaces.srv import SetMode


@dataclass
class DemoResult:
    """What the demo measured; ``text`` is the printed report."""

    ok: bool
    text: str
    errors_rad: Dict[str, List[float]] = field(default_factory=dict)


class DemoOperator(Node):
    """Subscribe to the graph's status topics and keep what the demo needs."""

    def __init__(self, **kwargs):
        super().__init__('demo_operator', **kwargs)
        self.antenna = None
        self.source_status = None
        self.collecting = False
        self.dropped = ''            # why an axis left remote position while tracking
        self.errors = {'az_servo_error': [], 'el_servo_error': []}
        # per axis: its last servo status following the command (the plan's TRACKING does
        # not mean the axis is there: AxisStatus.following_command)
        self.on_command = {'az': False, 'el': False}
        self.servo_mode = {'az': None, 'el': None}   # each servo's last reported mode
        self.source_pub = self.create_publisher(Source, 'source', COMMAND)
        self.mode_client = self.create_client(SetMode, 'set_mode')
        self.create_subscription(AntennaStatus, 'antenna_status', self._on_antenna, LATCHED)
        self.create_subscription(SourceStatus, 'source_status', self._on_source, LATCHED)
        self.create_subscription(SourceStatus, 'source_rejected', self._on_source, COMMAND)
        self.create_subscription(AxisStatus, 'az/servo_status',
                                 lambda m: self._on_axis('az', m), TELEMETRY)
        self.create_subscription(AxisStatus, 'el/servo_status',
                                 lambda m: self._on_axis('el', m), TELEMETRY)

    def _on_antenna(self, msg):
        self.antenna = msg
        remote = AxisStatus.MODE_REMOTE_POSITION
        if self.collecting and (msg.az_mode != remote or msg.el_mode != remote):
            self.dropped = self.dropped or msg.message or 'mode changed'

    def _on_source(self, msg):
        self.source_status = msg

    def _on_axis(self, axis, msg):
        self.on_command[axis] = msg.following_command
        self.servo_mode[axis] = msg.mode
        if self.collecting and msg.mode == AxisStatus.MODE_REMOTE_POSITION:
            self.errors[f'{axis}_servo_error'].append(msg.error_rad)


def standing_by(antenna, servo_modes: Dict[str, int]) -> bool:
    """The graph is ready for an operating mode: the supervisor's ``antenna`` (its last
    AntennaStatus, or None) and both servos (``servo_modes``: each one's last AxisStatus
    mode, or None) in standby. A servo that has not heard the supervisor yet would not
    follow the next mode asked, which the supervisor drops to pre-standby after 0.5 s
    (seen in CI: a servo's antenna_status subscription matched late)."""
    standby = AxisStatus.MODE_STANDBY
    return (antenna is not None and antenna.az_mode == standby
            and antenna.el_mode == standby
            and all(servo_modes.get(a) == standby for a in ('az', 'el')))


def spin_until(executor, predicate: Callable[[], bool], timeout_s: float) -> bool:
    """Spin ``executor`` until ``predicate()`` is true or ``timeout_s`` [s] of wall time pass.

    Returns the last value of the predicate. Shared with the ROS tests (test/conftest.py).
    """
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        executor.spin_once(timeout_sec=0.02)
    return predicate()


def _wait_clock(executor, node: Node, duration_s: float, graph) -> None:
    """Spin until ``duration_s`` passed on the graph's time (the node's clock in sim time,
    the steady clock live: a step of the system clock is no time tracked), or a node
    exits."""
    clock = interval_clock(node)
    end_ns = clock.now().nanoseconds + int(duration_s * 1e9)
    # A stalled clock must not hang the demo: give up after 20x the duration of wall time.
    spin_until(executor, lambda: clock.now().nanoseconds >= end_ns or bool(graph.dead()),
               20.0 * duration_s + 10.0)


def run_client(graph, namespace: str, ha_rad: float, dec_rad: float, track_s: float,
               timeout_s: float, sim_time: bool = False) -> DemoResult:
    """Command the source, track it for ``track_s`` seconds and measure the errors.

    Durations (settling, tracking) are on the node's clock: simulated time when
    ``sim_time``; the time-outs that guard against a stuck graph are wall time.
    """
    rclpy.init()
    node = DemoOperator(namespace=namespace, parameter_overrides=[
        Parameter('use_sim_time', Parameter.Type.BOOL, sim_time)])
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    log: List[str] = []

    def fail(why: str) -> DemoResult:
        dead = graph.dead()
        return DemoResult(False, f'demo: FAILED: {why}' + (f'; exited: {dead}' if dead else ''))

    try:
        # the source is published once: wait until discovery has matched the ephemeris'
        # subscription too, or it is lost
        ready = (lambda: standing_by(node.antenna, node.servo_mode)
                 and subscribed_by(node, node.source_pub, 'ephemeris'))
        if not spin_until(executor, lambda: ready() or graph.dead(), 60.0):
            return fail('both axes did not reach standby (or no ephemeris subscribed to '
                        'the source) within 60 s')
        if graph.dead():
            return fail('a node exited during start-up')
        log.append('demo: both axes in standby')
        source = Source(name='worst-case-az (transit el 87.5 deg)', frame=Source.FRAME_HADEC,
                        ha_rad=ha_rad, dec_rad=dec_rad)
        source.header.stamp = node.get_clock().now().to_msg()
        node.source_pub.publish(source)
        if not spin_until(executor, lambda: node.source_status is not None
                          and node.source_status.name == source.name, 15.0):
            return fail('no source_status for the commanded source')
        if not node.source_status.accepted:
            return fail(f'source rejected: {node.source_status.reason}')
        log.append(f'demo: source accepted: {source.name}, HA {math.degrees(ha_rad) / 15:.3f} h,'
                   f' Dec {math.degrees(dec_rad):.4f} deg')
        if not node.mode_client.wait_for_service(timeout_sec=10.0):
            return fail('set_mode service not available')
        request = SetMode.Request(axis=SetMode.Request.AXIS_BOTH,
                                  mode=AxisStatus.MODE_REMOTE_POSITION,
                                  requester=SetMode.Request.REQUESTER_REMOTE)
        future = node.mode_client.call_async(request)
        if not spin_until(executor, future.done, 10.0) or not future.result().success:
            why = future.result().message if future.done() else 'no answer'
            return fail(f'set_mode remote position refused: {why}')
        log.append('demo: both axes in remote position')
        t0 = time.monotonic()
        tracking = SourceStatus.STATE_TRACKING
        # on source: the plan tracking, both servos on the stream (not shaping toward it)
        # and the ephemeris' measured on_source (the encoders within its tolerance)
        if not spin_until(executor, lambda: node.source_status.state == tracking
                          and node.source_status.on_source
                          and all(node.on_command.values()), timeout_s):
            return fail(f'not on source after {timeout_s:.0f} s (state '
                        f'{node.source_status.state}: {node.source_status.reason}; '
                        f'on_source {node.source_status.on_source}; on the command: '
                        f'{node.on_command})')
        log.append(f'demo: on source after {time.monotonic() - t0:.1f} s; settling '
                   f'{SETTLE_S:.0f} s, then tracking {track_s:.0f} s')
        _wait_clock(executor, node, SETTLE_S, graph)
        node.collecting = True
        wall0 = time.monotonic()
        _wait_clock(executor, node, track_s, graph)
        node.collecting = False
        log.append(f'demo: tracked {track_s:.0f} s of graph time in '
                   f'{time.monotonic() - wall0:.0f} s of wall time')
        if graph.dead():
            return fail('a node exited while tracking')
        if node.dropped:
            return fail(f'an axis left remote position while tracking: {node.dropped}')
        table = summarise(node.errors)
        lines = log + ['', 'Tracking error over the run (arcsec):',
                       f'  {"series":<16}{"n":>7}{"rms":>10}{"max":>10}']
        for key, row in table.items():
            lines.append(f'  {key:<16}{row["n"]:>7}{row["rms_arcsec"]:>10.2f}'
                         f'{row["max_arcsec"]:>10.2f}')
        lines.append('  servo_error: command minus the 17-bit encoder interpolated by the tach')
        ok = all(row['n'] > 0 for row in table.values())
        return DemoResult(ok, '\n'.join(lines), node.errors)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
