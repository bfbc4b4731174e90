# The gravity-referenced elevation encoder's reading (GREE report), on `gree/reading`.
#
# header.stamp: the sample time.

uint8 STATUS_NULLED = 0          # accelerometer nulled: elevation valid
uint8 STATUS_SLEWING = 1         # null error above threshold: elevation lagging
uint8 STATUS_SATURATED = 2       # motor torque saturated: reading not valid
uint8 STATUS_FAULT = 3           # no input / instrument fault

std_msgs/Header header
uint8 status                     # one of STATUS_*
float64 elevation_rad            # [rad] reflector boresight elevation (calibration applied)
float64 shaft_angle_rad          # [rad] optical encoder shaft angle (raw)
float64 null_error_rad           # [rad] accelerometer pendulum angle from null
float64 motor_torque_n_m         # [N m] GREE motor torque
