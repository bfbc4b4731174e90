"""The live view (issue 11): a WebSocket client speaking the Foxglove protocol connects to
the bridge node, sees the graph's channels advertised with their schemas, subscribes and
decodes the servo's pointing errors; the antenna's frames and robot description are
served; the layout in the repository names only topics the graph has."""

import json
import pathlib
import struct
import threading
import time

from conftest import spin_until
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from vla_interfaces.msg import AxisStatus

from vla_bringup.foxglove_bridge_node import FoxgloveBridgeNode

TOP = pathlib.Path(__file__).resolve().parents[1]


class Client(threading.Thread):
    """A Foxglove WebSocket client: records advertisements and binary messages."""

    def __init__(self, port):
        import websocket
        super().__init__(daemon=True)
        self.ws = websocket.create_connection(f'ws://127.0.0.1:{port}', timeout=10,
                                              subprotocols=['foxglove.sdk.v1'])
        self.channels = {}          # topic -> advertised channel
        self.messages = {}          # subscription id -> [payload]
        self.running = True
        self.start()

    def run(self):
        import websocket
        while self.running:
            try:
                op, data = self.ws.recv_data()
            except (websocket.WebSocketException, OSError):
                return
            if op == websocket.ABNF.OPCODE_TEXT:
                msg = json.loads(data)
                if msg.get('op') == 'advertise':
                    for ch in msg['channels']:
                        self.channels[ch['topic']] = ch
            elif op == websocket.ABNF.OPCODE_BINARY and data[0] == 0x01:
                sub_id, _ = struct.unpack_from('<IQ', data, 1)
                self.messages.setdefault(sub_id, []).append(bytes(data[13:]))

    def subscribe(self, sub_id, topic):
        self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': sub_id, 'channelId': self.channels[topic]['id']}]}))

    def close(self):
        self.running = False
        self.ws.close()


def test_a_client_sees_the_channels_and_decodes_the_pointing_errors(ros_context):
    ex = SingleThreadedExecutor(context=ros_context)
    peer = Node('az_servo', namespace='ea07', context=ros_context)
    bridge = FoxgloveBridgeNode(context=ros_context, parameter_overrides=[
        Parameter('port', value=0), Parameter('discovery_period_s', value=0.1)])
    ex.add_node(peer)
    ex.add_node(bridge)
    client = None
    try:
        status = peer.create_publisher(AxisStatus, 'az/servo_status', 10)
        joints = peer.create_publisher(JointState, 'joint_states', 10)
        assert spin_until(ex, lambda: status.get_subscription_count() > 0
                          and joints.get_subscription_count() > 1, 10.0)
        client = Client(bridge.bridge.port)
        wanted = ('/ea07/az/servo_status', '/ea07/joint_states', '/tf',
                  '/ea07/robot_description')
        assert spin_until(ex, lambda: all(t in client.channels for t in wanted), 10.0), \
            sorted(client.channels)
        ch = client.channels['/ea07/az/servo_status']
        assert (ch['encoding'], ch['schemaName'], ch['schemaEncoding']) == (
            'cdr', 'vla_interfaces/msg/AxisStatus', 'ros2msg')
        assert 'float64 error_rad' in ch['schema']
        assert client.channels['/tf']['schemaName'] == 'foxglove.FrameTransforms'
        client.subscribe(1, '/ea07/az/servo_status')
        client.subscribe(2, '/ea07/robot_description')
        client.subscribe(3, '/tf')
        time.sleep(0.2)
        errors = [1e-6 * k for k in range(1, 6)]
        for e in errors:
            status.publish(AxisStatus(error_rad=e))
            ex.spin_once(timeout_sec=0.05)

        def joints_and_errors_seen():
            joints.publish(JointState(name=['azimuth', 'elevation'], position=[0.5, 0.7]))
            return len(client.messages.get(1, [])) >= len(errors) and 3 in client.messages
        assert spin_until(ex, joints_and_errors_seen, 10.0)
        got = [deserialize_message(p, AxisStatus).error_rad for p in client.messages[1]]
        assert got == errors
        assert spin_until(ex, lambda: 2 in client.messages, 5.0)     # every 2 s
        from std_msgs.msg import String
        urdf = deserialize_message(client.messages[2][-1], String).data
        assert '<joint name="azimuth"' in urdf and 'ea07/dish_link' in urdf
    finally:
        if client is not None:
            client.close()
        ex.shutdown()
        peer.destroy_node()
        bridge.destroy_node()


def test_the_layout_names_the_graphs_topics():
    layout = json.loads((TOP / 'src/vla_bringup/config/foxglove_layout.json').read_text())
    text = json.dumps(layout['configById'])
    topics = {'/ea01/az/servo_status', '/ea01/el/servo_status', '/ea01/antenna_status',
              '/ea01/plant/truth', '/ea01/gree/reading', '/ea01/az/sensors',
              '/ea01/el/sensors', '/tf', '/ea01/robot_description'}
    named = {t for t in topics if t in text}
    assert named == topics, topics - named
    # every panel placed in the layout tree is configured
    placed = set()

    def walk(node):
        if isinstance(node, str):
            placed.add(node)
        else:
            walk(node['first'])
            walk(node['second'])
    walk(layout['layout'])
    assert placed == set(layout['configById'])
