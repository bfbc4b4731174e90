# Per-axis command from the axis servo's digital position loop to the drive section, at
# the position-loop rate (spec 3.2.4.2). The drive holds the analog rate loop (spec
# 3.2.4.1: tachometers, rate-loop amplifiers, torque bias, current limit) and closes it
# about this rate command until the next one. Published on `<axis>/drive_command`.
#
# header.stamp: the sample time of the sensor reading the command answers.

uint8 AXIS_AZ = 0
uint8 AXIS_EL = 1

std_msgs/Header header
uint8 axis                       # AXIS_AZ or AXIS_EL
bool power_on                    # drive power applied to the amplifiers
bool brakes_released             # true: release the spring-set brakes (false: set them)
float64 rate_command_rad_s       # [rad/s] axis rate demanded of the rate loop, + = increasing angle
float64 current_feedforward_a    # [A] total current of both motors added to the rate-loop
#                                  output (acceleration feedforward J a / (n K_T))
uint8 SERVO_MODE_NONE = 255
uint8 servo_mode 255             # AxisStatus.MODE_* the servo executes with this command
