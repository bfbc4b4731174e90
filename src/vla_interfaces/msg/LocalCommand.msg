# Inputs from the local control unit (spec 3.2.2.1-3.2.2.2) on `local_command`.
# Rates are used in MODE_LOCAL_RATE, positions in MODE_LOCAL_POSITION.

std_msgs/Header header
float64 az_rate_rad_s            # [rad/s] |rate| <= 20 deg/min
float64 el_rate_rad_s            # [rad/s]
float64 az_rad                   # [rad] position command, within travel
float64 el_rad                   # [rad]
