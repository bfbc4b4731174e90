"""QoS profiles of the bringup tools, matching the publishers of the graph."""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

COMMAND = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
TELEMETRY = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
