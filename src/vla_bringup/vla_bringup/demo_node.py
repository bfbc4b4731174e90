"""The demo's operator: a client node that commands the graph and measures the tracking.

It does what an astronomer would do by hand: wait for standby, publish a source, switch
both axes to remote position, and watch. Tracking error is measured two ways: the servo's
own error (command minus encoder, AxisStatus.error_rad) and the true pointing error
(pointing command extrapolated with its rate, minus the plant's true boresight).
"""

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from vla_bringup.demo import summarise
from vla_bringup.qos import COMMAND, LATCHED, TELEMETRY
from vla_interfaces.msg import (AntennaStatus, AxisStatus, PlantTruth, PointingCommand,
                                Source, SourceStatus)
from vla_interfaces.srv import SetMode

SETTLE_S = 10.0  # after the ephemeris reports TRACKING, before errors count


def _stamp_s(stamp) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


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
        self.command = None
        self.collecting = False
        self.errors = {'az_servo_error': [], 'el_servo_error': [],
                       'az_true_error': [], 'el_true_error': []}
        self.source_pub = self.create_publisher(Source, 'source', COMMAND)
        self.mode_client = self.create_client(SetMode, 'set_mode')
        self.create_subscription(AntennaStatus, 'antenna_status', self._on_antenna, LATCHED)
        self.create_subscription(SourceStatus, 'source_status', self._on_source, LATCHED)
        self.create_subscription(PointingCommand, 'pointing_command', self._on_command, COMMAND)
        self.create_subscription(AxisStatus, 'az/servo_status',
                                 lambda m: self._on_axis('az', m), TELEMETRY)
        self.create_subscription(AxisStatus, 'el/servo_status',
                                 lambda m: self._on_axis('el', m), TELEMETRY)
        self.create_subscription(PlantTruth, 'plant/truth', self._on_truth, TELEMETRY)

    def _on_antenna(self, msg):
        self.antenna = msg

    def _on_source(self, msg):
        self.source_status = msg

    def _on_command(self, msg):
        self.command = msg

    def _on_axis(self, axis, msg):
        if self.collecting and msg.mode == AxisStatus.MODE_REMOTE_POSITION:
            self.errors[f'{axis}_servo_error'].append(msg.error_rad)

    def _on_truth(self, msg):
        if not self.collecting or self.command is None:
            return
        cur = self.command.current
        dt_s = _stamp_s(msg.header.stamp) - _stamp_s(cur.stamp)
        if abs(dt_s) > 0.5:
            return
        az_cmd = cur.az_rad + cur.az_rate_rad_s * dt_s + 0.5 * cur.az_accel_rad_s2 * dt_s ** 2
        el_cmd = cur.el_rad + cur.el_rate_rad_s * dt_s + 0.5 * cur.el_accel_rad_s2 * dt_s ** 2
        self.errors['az_true_error'].append(az_cmd - msg.az_boresight_rad)
        self.errors['el_true_error'].append(el_cmd - msg.el_boresight_rad)


def _wait(executor, predicate: Callable[[], bool], timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        executor.spin_once(timeout_sec=0.05)
    return predicate()


def run_client(graph, namespace: str, ha_rad: float, dec_rad: float, track_s: float,
               timeout_s: float) -> DemoResult:
    """Command the source, track it for ``track_s`` seconds and measure the errors."""
    rclpy.init()
    node = DemoOperator(namespace=namespace)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    log: List[str] = []

    def fail(why: str) -> DemoResult:
        dead = graph.dead()
        return DemoResult(False, f'demo: FAILED: {why}' + (f'; exited: {dead}' if dead else ''))

    try:
        standby = AxisStatus.MODE_STANDBY
        if not _wait(executor, lambda: node.antenna is not None and node.antenna.az_mode
                     == standby and node.antenna.el_mode == standby or graph.dead(), 60.0):
            return fail('both axes did not reach standby within 60 s')
        if graph.dead():
            return fail('a node exited during start-up')
        log.append('demo: both axes in standby')
        source = Source(name='worst-case-az (transit el 87.5 deg)', frame=Source.FRAME_HADEC,
                        ha_rad=ha_rad, dec_rad=dec_rad)
        source.header.stamp = node.get_clock().now().to_msg()
        node.source_pub.publish(source)
        if not _wait(executor, lambda: node.source_status is not None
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
        if not _wait(executor, future.done, 10.0) or not future.result().success:
            why = future.result().message if future.done() else 'no answer'
            return fail(f'set_mode remote position refused: {why}')
        log.append('demo: both axes in remote position')
        t0 = time.monotonic()
        if not _wait(executor, lambda: node.source_status.state == SourceStatus.STATE_TRACKING,
                     timeout_s):
            return fail(f'not tracking after {timeout_s:.0f} s (state '
                        f'{node.source_status.state}: {node.source_status.reason})')
        log.append(f'demo: on source after {time.monotonic() - t0:.1f} s; settling '
                   f'{SETTLE_S:.0f} s, then tracking {track_s:.0f} s')
        _wait(executor, lambda: False, SETTLE_S)
        node.collecting = True
        _wait(executor, lambda: bool(graph.dead()), track_s)
        node.collecting = False
        if graph.dead():
            return fail('a node exited while tracking')
        table = summarise(node.errors)
        lines = log + ['', 'Tracking error over the run (arcsec):',
                       f'  {"series":<16}{"n":>7}{"rms":>10}{"max":>10}']
        for key, row in table.items():
            lines.append(f'  {key:<16}{row["n"]:>7}{row["rms_arcsec"]:>10.2f}'
                         f'{row["max_arcsec"]:>10.2f}')
        lines.append('  servo_error: command minus encoder (17-bit, 9.9 arcsec quantum);'
                     ' true_error: command minus true boresight')
        ok = all(row['n'] > 0 for row in table.values())
        return DemoResult(ok, '\n'.join(lines), node.errors)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
