"""The central computer's heartbeat, defined once: its topic, QoS and period.

The array controller publishes std_msgs/Header on HEARTBEAT_TOPIC every
HEARTBEAT_PERIOD_S; each antenna's supervisor holds, then stows, without it
(vla_servo.stow: heartbeat_hold_s, heartbeat_stow_s).
"""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

HEARTBEAT_TOPIC = '/array/heartbeat'
HEARTBEAT_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.VOLATILE)
HEARTBEAT_PERIOD_S = 1.0      # [s]
