"""The live view's core (no rclpy): the graph's messages to Foxglove, and the dish in 3D.

:class:`FoxgloveBridge` serves a Foxglove WebSocket server (``foxglove-sdk``) with one
channel per ROS topic it is given: the serialized CDR bytes go out unchanged, described
by the ``ros2msg`` definition that the recorder writes into bags (``recorder.ensure_type``
/ ``generate_msgdef``: one home for message definitions), so Foxglove decodes them as it
decodes a bag. For each antenna it also serves what the 3D panel needs to draw the dish:
``<ns>/robot_description`` (std_msgs/String: :func:`antenna_urdf`, a robot description
of the two joints) and the frames of its links on ``/tf`` (``foxglove.FrameTransforms``,
:func:`antenna_frames`) from the antenna's ``joint_states``.
"""

import math
from typing import Dict, Optional

from vla_bringup import recorder

URDF_MSGTYPE = 'std_msgs/msg/String'


def _frame(namespace: str, link: str) -> str:
    return f'{namespace.strip("/")}/{link}' if namespace.strip('/') else link


def antenna_urdf(namespace: str) -> str:
    """The antenna as a robot description: a pedestal, the azimuth joint (about z, up),
    the yoke, the elevation joint (about y: positive raises the dish) and the dish (a
    25 m reflector). Link names carry the antenna's namespace."""
    base, yoke, dish = (_frame(namespace, n) for n in ('base_link', 'yoke_link', 'dish_link'))
    return f'''<?xml version="1.0"?>
<robot name="{namespace.strip('/') or 'antenna'}">
  <link name="{base}">
    <visual><origin xyz="0 0 4" rpy="0 0 0"/>
      <geometry><cylinder radius="2.5" length="8"/></geometry></visual>
  </link>
  <link name="{yoke}">
    <visual><origin xyz="0 0 2" rpy="0 0 0"/>
      <geometry><box size="3 10 4"/></geometry></visual>
  </link>
  <link name="{dish}">
    <visual><origin xyz="1.5 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="12.5" length="0.6"/></geometry></visual>
    <visual><origin xyz="9 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.5" length="15"/></geometry></visual>
  </link>
  <joint name="azimuth" type="revolute">
    <parent link="{base}"/><child link="{yoke}"/>
    <origin xyz="0 0 8" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-4.712389" upper="4.712389" effort="0" velocity="0.00582"/>
  </joint>
  <joint name="elevation" type="revolute">
    <parent link="{yoke}"/><child link="{dish}"/>
    <origin xyz="0 0 4" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0.0872665" upper="2.1816616" effort="0" velocity="0.00582"/>
  </joint>
</robot>
'''


def antenna_frames(namespace: str, az_rad: float, el_rad: float, t_ns: int):
    """``foxglove.messages.FrameTransforms`` of the antenna's links at the axis angles.

    The frames are ROS's: x north (the pedestal's reference), y west, z up. Azimuth turns
    from north through east, a negative turn about z; elevation raises the dish's x axis
    toward z, a negative turn about y (the URDF's axes say the same).
    """
    from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, Timestamp, \
        Vector3
    stamp = Timestamp(t_ns // 10 ** 9, t_ns % 10 ** 9)
    base, yoke, dish = (_frame(namespace, n) for n in ('base_link', 'yoke_link', 'dish_link'))
    ha, he = 0.5 * az_rad, 0.5 * el_rad
    return FrameTransforms(transforms=[
        FrameTransform(timestamp=stamp, parent_frame_id=base, child_frame_id=yoke,
                       translation=Vector3(x=0.0, y=0.0, z=8.0),
                       rotation=Quaternion(x=0.0, y=0.0, z=-math.sin(ha), w=math.cos(ha))),
        FrameTransform(timestamp=stamp, parent_frame_id=yoke, child_frame_id=dish,
                       translation=Vector3(x=0.0, y=0.0, z=4.0),
                       rotation=Quaternion(x=0.0, y=-math.sin(he), z=0.0, w=math.cos(he))),
    ])


class FoxgloveBridge:
    """A Foxglove WebSocket server and its channels (module docstring).

    Parameters
    ----------
    host, port : str, int
        Where the server listens (port 0: any free port; :attr:`port` tells which).
    """

    def __init__(self, host: str = '127.0.0.1', port: int = 8765):
        """Start the server."""
        import foxglove
        from foxglove.channels import FrameTransformsChannel
        self._fg = foxglove
        self.typestore = recorder.make_typestore()
        self.server = foxglove.start_server(name='vla-pointing', host=host, port=port)
        self.port = self.server.port
        self.channels: Dict[str, object] = {}
        self._tf = FrameTransformsChannel('/tf')

    def add_topic(self, topic: str, msgtype: str) -> Optional[str]:
        """Advertise ``topic``; None when served (or already), else the reason in words."""
        if topic in self.channels:
            return None
        reason = recorder.ensure_type(self.typestore, msgtype)
        if reason is not None:
            return reason
        text, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
        schema = self._fg.Schema(name=msgtype, encoding='ros2msg', data=text.encode())
        self.channels[topic] = self._fg.Channel(topic, schema=schema, message_encoding='cdr')
        return None

    def forward(self, topic: str, t_ns: int, data: bytes) -> None:
        """Send one serialized (CDR) message of an advertised ``topic``."""
        self.channels[topic].log(bytes(data), log_time=int(t_ns))

    def antenna(self, namespace: str, az_rad: float, el_rad: float, t_ns: int) -> None:
        """The antenna of ``namespace`` at these axis angles: its frames on /tf."""
        self._tf.log(antenna_frames(namespace, az_rad, el_rad, t_ns), log_time=int(t_ns))

    def robot_description(self, namespace: str, t_ns: int) -> None:
        """Send the antenna's robot description on ``<ns>/robot_description``."""
        topic = f'{namespace.rstrip("/")}/robot_description'
        self.add_topic(topic, URDF_MSGTYPE)
        msg = self.typestore.types[URDF_MSGTYPE](data=antenna_urdf(namespace))
        self.forward(topic, t_ns, self.typestore.serialize_cdr(msg, URDF_MSGTYPE))

    def close(self) -> None:
        """Stop the server."""
        self.server.stop()
