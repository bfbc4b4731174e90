# One sample of a pointing trajectory in the antenna's own axis angles (cable wrap and
# over-the-top already applied: these are the angles the servos must reach).

builtin_interfaces/Time stamp  # time at which the sample applies
float64 az_rad                 # [rad] azimuth axis angle, north 0, east +pi/2, unwrapped
float64 el_rad                 # [rad] elevation axis angle
float64 az_rate_rad_s          # [rad/s]
float64 el_rate_rad_s          # [rad/s]
float64 az_accel_rad_s2        # [rad/s^2]
float64 el_accel_rad_s2        # [rad/s^2]
