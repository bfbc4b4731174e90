"""The ``foxglove_bridge`` node: the live graph in Foxglove, pip-only.

    tools/vla-env python -m vla_bringup.foxglove_bridge_node --ros-args -p port:=8765

then in Foxglove: *Open connection* -> *Foxglove WebSocket* -> ``ws://localhost:8765``, and
*Import layout* ``src/vla_bringup/config/foxglove_layout.json`` (README, "Live view").

Parameters (read-only):
  host (string), port (int)    where the WebSocket server listens (port 0: any free one)
  topics (string[])            topics to serve; [] or ['']: every discovered topic
  exclude_topics (string[])    never served (default /rosout, /parameter_events)
  discovery_period_s (double)  [s] how often the graph is searched for new topics

Every selected topic is subscribed raw (serialized CDR, never deserialised) and
forwarded unchanged, with its ``ros2msg`` definition as the channel's schema
(:class:`vla_bringup.foxglove_view.FoxgloveBridge`). Each antenna's ``joint_states``
(az, el) also become its links' frames on ``/tf``, and its robot description is served on
``<ns>/robot_description``, for the 3D panel.
"""

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, \
    ParameterType
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from vla_bringup import recorder as core
from vla_bringup.foxglove_view import FoxgloveBridge
from vla_bringup.recorder_node import import_message_class, matching_profile, new_topics
from vla_common.spin import run_node

JOINT_STATES = 'joint_states'
JOINT_STATES_TYPE = 'sensor_msgs/msg/JointState'
DESCRIPTION_PERIOD_S = 2.0      # the robot description again, for late subscribers


class FoxgloveBridgeNode(Node):
    """Serve the graph's topics over the Foxglove WebSocket protocol."""

    def __init__(self, **kwargs):
        """Declare the parameters, start the server, discover and subscribe."""
        super().__init__('foxglove_bridge', **kwargs)
        self.declare_parameter('host', '127.0.0.1', ParameterDescriptor(
            description='address the WebSocket server listens on', read_only=True))
        self.declare_parameter('port', 8765, ParameterDescriptor(
            description='[1] TCP port of the WebSocket server (0: any free port)',
            read_only=True, integer_range=[IntegerRange(from_value=0, to_value=65535)]))
        self.declare_parameter('topics', [''], ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING_ARRAY, read_only=True,
            description='topics to serve; empty list or [""]: every discovered topic'))
        self.declare_parameter('exclude_topics', list(core.DEFAULT_EXCLUDE),
                               ParameterDescriptor(type=ParameterType.PARAMETER_STRING_ARRAY,
                                                   read_only=True,
                                                   description='topics never served'))
        self.declare_parameter('discovery_period_s', 1.0, ParameterDescriptor(
            description='[s] period of the graph discovery', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.05, to_value=60.0)]))
        self._include = [self.resolve_topic_name(t)
                         for t in self.get_parameter('topics').value if t]
        self._exclude = [self.resolve_topic_name(t)
                         for t in self.get_parameter('exclude_topics').value if t]
        self.bridge = FoxgloveBridge(self.get_parameter('host').value,
                                     self.get_parameter('port').value)
        self._subs = {}
        self._antennas = {}             # namespace -> joint_states subscription
        self._refused = set()
        self.get_logger().info(f'Foxglove WebSocket server on ws://'
                               f'{self.get_parameter("host").value}:{self.bridge.port}')
        self.discover()
        steady = Clock(clock_type=ClockType.STEADY_TIME)     # also before a sim /clock
        self.create_timer(self.get_parameter('discovery_period_s').value, self.discover,
                          clock=steady)
        self.create_timer(DESCRIPTION_PERIOD_S, self._describe, clock=steady)

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def discover(self) -> None:
        """Serve every selected topic not yet served (called periodically)."""
        known = (lambda t, m: t in self._subs or (t, m) in self._refused)
        for topic, msgtype, infos in new_topics(self, self._include, self._exclude, known):
            reason = self.bridge.add_topic(topic, msgtype)
            if reason is None:
                try:
                    self._subscribe(topic, msgtype, infos)
                except Exception as exc:   # noqa: BLE001 - one bad topic must not stop it
                    reason = str(exc)
            if reason is not None:
                self._refused.add((topic, msgtype))
                self.get_logger().warning(f'not serving {topic} ({msgtype}): {reason}')
                continue
            if topic.rsplit('/', 1)[-1] == JOINT_STATES and msgtype == JOINT_STATES_TYPE:
                ns = topic.rsplit('/', 1)[0] or '/'
                self._antennas[ns] = self.create_subscription(
                    JointState, topic, lambda m, ns=ns: self._on_joints(ns, m), 10)
                self.bridge.robot_description(ns, self._now_ns())

    def _subscribe(self, topic, msgtype, infos) -> None:
        self._subs[topic] = self.create_subscription(
            import_message_class(msgtype), topic,
            lambda data, t=topic: self.bridge.forward(t, self._now_ns(), data),
            matching_profile(infos, 10), raw=True)

    def _on_joints(self, namespace: str, msg: JointState) -> None:
        pos = dict(zip(msg.name, msg.position))
        if 'azimuth' in pos and 'elevation' in pos:
            t_ns = msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec
            self.bridge.antenna(namespace, pos['azimuth'], pos['elevation'], t_ns)

    def _describe(self) -> None:
        for ns in self._antennas:
            self.bridge.robot_description(ns, self._now_ns())

    def destroy_node(self):
        """Stop the server, then the node."""
        self.bridge.close()
        return super().destroy_node()


def main(args=None):
    """Run the bridge (Jazzy idiom)."""
    return run_node(FoxgloveBridgeNode, args)


if __name__ == '__main__':
    main()
