# Per-axis servo status, published by the axis servo on `<axis>/servo_status`.
# Mode and interlock constants are the project's single definition of them.
#
# header.stamp: the time of the loop cycle that produced it.

uint8 AXIS_AZ = 0
uint8 AXIS_EL = 1

# Modes of spec 3.2 (non-operating 0-3, operating 4-6), and the stow slew (7, operating)
uint8 MODE_EMERGENCY_OFF = 0
uint8 MODE_POWER_OFF = 1
uint8 MODE_PRE_STANDBY = 2
uint8 MODE_STANDBY = 3
uint8 MODE_LOCAL_RATE = 4
uint8 MODE_LOCAL_POSITION = 5
uint8 MODE_REMOTE_POSITION = 6
uint8 MODE_STOW = 7               # operating: the supervisor slews the axis to its stow position

# Interlock bits (spec 3.2.1.4-3.2.1.6)
uint32 INTERLOCK_LIMIT_UPPER = 1        # az +270 deg / el +125 deg limit
uint32 INTERLOCK_LIMIT_LOWER = 2        # az -270 deg / el +5 deg limit
uint32 INTERLOCK_OVERSPEED = 4
uint32 INTERLOCK_OVERLOAD = 8           # current limit sustained / drive overload
uint32 INTERLOCK_MOTOR_THERMAL = 16
uint32 INTERLOCK_STOW = 32              # stow pin engaged
uint32 INTERLOCK_LIMIT_SWITCH_FAULT = 64  # redundant limit switches disagree
uint32 INTERLOCK_EMERGENCY_OFF = 128
uint32 INTERLOCK_SENSOR_STALE = 256     # no encoder/tach data within the timeout
uint32 INTERLOCK_SERVO_STALE = 512      # the axis servo is not reporting (no servo_status)
uint32 INTERLOCK_DRIVE_FEEDBACK = 1024  # brake/power feedback disagrees with the mode
uint32 INTERLOCK_ENCODER_TACH = 2048    # encoder and tachometer disagree (latched to power off)

# Where the position loop takes its measured position from
uint8 POSITION_SOURCE_ENCODER = 0
uint8 POSITION_SOURCE_GREE = 1
uint8 POSITION_SOURCE_BLEND = 2

std_msgs/Header header
uint8 axis
uint8 mode                       # one of MODE_*
uint32 interlocks                # OR of INTERLOCK_* bits
uint8 position_source            # one of POSITION_SOURCE_*
float64 command_rad              # [rad] position command in use
float64 position_rad             # [rad] measured position used by the loop
float64 error_rad                # [rad] tracking error, command minus measured
float64 rate_command_rad_s       # [rad/s] rate loop input
float64 rate_rad_s               # [rad/s] measured (tachometer)
float64[2] motor_current_a       # [A] measured motor currents (from the drive)
bool current_limited             # the drive reports its current limit active (anti-windup engaged)
bool brakes_set
bool command_stale               # no remote command within the timeout: holding position
bool override_active             # limit override granted (drive away from the limit only)
float64 gree_minus_encoder_rad   # [rad] GREE elevation minus encoder (el only; NaN: no GREE)
bool following_command           # remote position, and the reference is the pointing command as
                                 # given: fresh, not shaped toward it (catching up with a slew or
                                 # a step, braking to a stop on a stale one), the drive engaged
