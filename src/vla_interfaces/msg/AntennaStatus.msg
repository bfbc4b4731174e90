# Antenna-level status from the supervisor, latched (TRANSIENT_LOCAL, depth 1) on
# `antenna_status`, republished on every change and at 1 Hz.
#
# header.stamp: the time of the last change.

uint8 AUTHORITY_REMOTE = 0       # the central computer commands (default)
uint8 AUTHORITY_LOCAL = 1        # the local control unit holds command authority

std_msgs/Header header
uint8 az_mode                    # AxisStatus.MODE_*
uint8 el_mode
uint32 az_interlocks             # AxisStatus.INTERLOCK_* bits
uint32 el_interlocks
bool az_brakes_set
bool el_brakes_set
bool az_override
bool el_override
bool power_on
uint8 authority                  # AUTHORITY_*
string message                   # last transition or refusal, in words
# The axes as the supervisor last sensed them (the central computer's low-rate read-back,
# so the ephemeris plans a slew from where the antenna is without taking every sample).
builtin_interfaces/Time position_stamp   # sample time of the four values below (0: none yet)
float64 az_position_rad          # [rad] azimuth encoder angle (NaN: none yet)
float64 el_position_rad          # [rad] elevation encoder angle (NaN: none yet)
float64 az_rate_rad_s            # [rad/s] azimuth tachometer
float64 el_rate_rad_s            # [rad/s] elevation tachometer
