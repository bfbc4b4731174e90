"""QoS profiles of the plant's topics, defined once (project brief, house style 8)."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# commands (drive_command in): RELIABLE depth 10
COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
# high-rate sensors (AxisSensors out): RELIABLE depth 5 so rosbag and the servos agree
SENSOR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
# joint_states and plant/truth: RELIABLE depth 10
TELEMETRY_QOS = COMMAND_QOS
# /clock: RELIABLE depth 10 (rclpy's time source subscribes with a compatible profile)
CLOCK_QOS = COMMAND_QOS
# /sim/ready (std_msgs/Header): each plant's answer to a /clock tick of the sim_clock node
READY_TOPIC = '/sim/ready'
READY_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
