# The plant's true state, for analysis only (servos never subscribe). On `plant/truth`.
#
# header.stamp: the simulation time of the state.

std_msgs/Header header
float64 az_axis_rad              # [rad] azimuth shaft angle at the encoder
float64 el_axis_rad              # [rad] elevation shaft angle at the encoder
float64 az_boresight_rad         # [rad] azimuth of the reflector boresight (incl. structure)
float64 el_boresight_rad         # [rad] elevation of the reflector boresight (incl. structure)
float64 az_rate_rad_s            # [rad/s] boresight rates and accelerations
float64 el_rate_rad_s
float64 az_accel_rad_s2          # [rad/s^2]
float64 el_accel_rad_s2
float64 az_wind_torque_n_m       # [N m] wind torque on the axis (mean + gust)
float64 el_wind_torque_n_m
float64 az_sky_rad               # [rad] where the beam points on the sky: the boresight through
float64 el_sky_rad               # [rad] the mount's geometric errors (az in (-pi, pi])
