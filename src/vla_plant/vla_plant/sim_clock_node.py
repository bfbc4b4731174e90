"""ROS 2 node ``sim_clock``: the one simulated clock of a domain's plants.

Publishes ``/clock`` one tick at a time and moves on when every plant named in ``plants``
has answered the tick on ``/sim/ready`` (std_msgs/Header: stamp = the tick, frame_id = the
plant's fully qualified name), or after ``lockstep_timeout_s`` of wall time (the late
plants are logged). The plants run with ``sim_time: true, clock_source: sim_clock``. The
logic is :class:`vla_plant.lockstep.LockstepClock`.
"""

import time

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.clock import Clock as RclClock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
from vla_common.spin import run_node
from vla_common.stamps import stamp_s

from vla_plant.lockstep import LockstepClock
from vla_plant.plant_node import to_time_msg
from vla_plant.qos import CLOCK_QOS, READY_QOS, READY_TOPIC


def _range(lo, hi):
    return [FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)]


class SimClockNode(Node):
    """The lockstep clock as a ROS node (see the module docstring)."""

    def __init__(self, **kwargs):
        """Declare parameters, build the core, then the publisher, subscription, timer."""
        super().__init__('sim_clock', **kwargs)
        self.declare_parameter('plants', ['/plant'], ParameterDescriptor(
            description='fully qualified names of the plants that answer every tick, e.g. '
            "['/ea01/plant', '/ea02/plant']", read_only=True))
        self.declare_parameter('period_s', 0.02, ParameterDescriptor(
            description='[s] simulated time per tick (the plants\' sensor period, 50 Hz)',
            read_only=True, floating_point_range=_range(1e-4, 1.0)))
        self.declare_parameter('sim_start_unix_s', 1.7e9, ParameterDescriptor(
            description='[s] UTC epoch of the first tick', read_only=True,
            floating_point_range=_range(0.0, 4e9)))
        self.declare_parameter('lockstep_timeout_s', 5.0, ParameterDescriptor(
            description='[s] wall time to wait for a late plant before moving on without it',
            read_only=True, floating_point_range=_range(0.0, 60.0)))
        self.declare_parameter('max_real_time_factor', 0.0, ParameterDescriptor(
            description='[1] at most this many simulated s per wall s (0: as fast as the '
            'plants answer)', read_only=True, floating_point_range=_range(0.0, 1000.0)))
        gp = self.get_parameter
        self.core = LockstepClock(gp('plants').value, gp('period_s').value,
                                  gp('sim_start_unix_s').value,
                                  gp('lockstep_timeout_s').value,
                                  gp('max_real_time_factor').value)
        self._pub = self.create_publisher(Clock, '/clock', CLOCK_QOS)
        self.create_subscription(Header, READY_TOPIC, self._on_ready, READY_QOS)
        self._last_send = None
        # /clock is this node's output: its own loop runs on a steady clock
        self.create_timer(0.001, self._on_timer,
                          clock=RclClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'sim_clock: {len(self.core.participants)} plant(s), '
                               f'{self.core.period_s * 1e3:.0f} ms ticks')

    def _send(self) -> None:
        now = time.monotonic()
        self._pub.publish(Clock(clock=to_time_msg(self.core.t_s)))
        self.core.published(now)
        self._last_send = now

    def _on_ready(self, msg: Header) -> None:
        self.core.answer(msg.frame_id, stamp_s(msg.stamp))
        self._tick()

    def _on_timer(self) -> None:
        if self._last_send is None:
            self._send()
            return
        if time.monotonic() - self._last_send > 0.5 and self.core.missing():
            # a plant that started after the tick went out (volatile /clock) gets it again
            self._pub.publish(Clock(clock=to_time_msg(self.core.t_s)))
            self._last_send = time.monotonic()
        self._tick()

    def _tick(self) -> None:
        if self._last_send is None or not self.core.due(time.monotonic()):
            return
        self.core.advance()
        if self.core.late:
            self.get_logger().warning(
                f'moved on without {self.core.late} after {self.core.timeout_s:.1f} s',
                throttle_duration_sec=5.0)
        self._send()


def main(args=None):
    """Run the sim_clock node."""
    return run_node(SimClockNode, args)
