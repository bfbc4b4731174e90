"""QoS profiles of vla_gree (defined once, per the house style)."""

from rclpy.qos import QoSProfile, ReliabilityPolicy

#: plant/truth subscription and gree/reading publication (RELIABLE 10, node-graph table)
TRUTH = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
READING = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
