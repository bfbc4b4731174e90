# What the drive and encoder sections of one axis measure, published by the plant on
# `<axis>/sensors`. The servos see only this (and the GREE), never the true state.
#
# header.stamp: the sample time of the measurements. Published at the position-loop
# rate (50 Hz): the drive's rate loop runs inside the plant.

uint8 AXIS_AZ = 0
uint8 AXIS_EL = 1

std_msgs/Header header
uint8 axis                       # AXIS_AZ or AXIS_EL
uint32 encoder_counts            # 17-bit absolute encoder word (0 .. 131071)
float64 encoder_angle_rad        # [rad] axis angle decoded from the counts and overlap bits
uint8 encoder_overlap_bits       # monitor/overlap bits (az: turn of the +-270 deg wrap)
float64 tach_rate_rad_s          # [rad/s] tachometer, referred to the axis
float64[2] motor_current_a       # [A] measured armature current, motor 1 and motor 2
float64[2] motor_temperature_k   # [K] winding temperature, motor 1 and motor 2
bool[2] motor_overload           # thermal overload signal per motor (spec 3.2.4.1.3)
bool[2] brake_set                # per-motor brake state (true: set, holding)
bool drive_power_on              # power present at the amplifiers
bool current_limited             # the drive's current limit is clipping a motor (spec 3.2.7.1.1)
# The stamp of the last drive command this axis' drive took (the sensor sample that command
# answered; after a step of the system clock, moved by the step onto the present stamps);
# zero: none yet. The supervisor judges the servo alive on it (no servo_status
# subscription): sample stamp - drive_command_stamp > its servo_timeout_s = servo silent.
builtin_interfaces/Time drive_command_stamp
# The servo_mode of the last drive command the drive took (SERVO_MODE_NONE before any):
# the supervisor checks that the servo follows the mode it commanded.
uint8 SERVO_MODE_NONE = 255
uint8 servo_mode 255
# Redundant limit switches (spec 3.2.1.4, 3.2.3.1), true = tripped. "upper" is
# az +270 deg / el +125 deg, "lower" is az -270 deg / el +5 deg.
bool[2] limit_upper
bool[2] limit_lower
bool stow_pin_engaged            # stow lock inserted (az reference / el zenith)
