# Per-axis command from the axis servo (rate loop output) to the drive: the current
# commands of the two DC motors of the axis (spec 3.2.4.1, 3.2.7.1), after torque bias
# and current limit. Published on `<axis>/drive_command`.
#
# header.stamp: the time the command was computed.

uint8 AXIS_AZ = 0
uint8 AXIS_EL = 1

std_msgs/Header header
uint8 axis                       # AXIS_AZ or AXIS_EL
bool power_on                    # drive power applied to the amplifiers
bool brakes_released             # true: release the spring-set brakes (false: set them)
float64[2] motor_current_a       # [A] armature current command, motor 1 and motor 2
float64 rate_command_rad_s       # [rad/s] axis rate demanded of the rate loop (for analysis)
