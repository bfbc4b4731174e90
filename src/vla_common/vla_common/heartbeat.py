"""The central computer's heartbeat, defined once: its topic, QoS and period.

The array controller publishes std_msgs/Header on HEARTBEAT_TOPIC every
HEARTBEAT_PERIOD_S, its fully qualified node name in ``frame_id``; each antenna's
supervisor takes only its central computer's (``heartbeat_sender``), and holds, then stows,
without it (vla_servo.stow: heartbeat_hold_s, heartbeat_stow_s).
"""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

HEARTBEAT_TOPIC = '/array/heartbeat'
HEARTBEAT_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.VOLATILE)
HEARTBEAT_PERIOD_S = 1.0      # [s]
# the array controller as it runs (vla_bringup.graph: node array_controller, global
# namespace); another node's beats (a second controller started for a test, a stale one)
# must not keep an antenna in contact whose central computer is gone
HEARTBEAT_SENDER = '/array_controller'
