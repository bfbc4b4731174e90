# Antenna-level status from the supervisor, latched (TRANSIENT_LOCAL, depth 1) on
# `antenna_status`, republished on every change and at 1 Hz.
#
# header.stamp: the time of the last change.

uint8 AUTHORITY_REMOTE = 0       # the central computer commands (default)
uint8 AUTHORITY_LOCAL = 1        # the local control unit holds command authority
uint8 STOW_NONE = 0              # not stowing
uint8 STOW_SLEWING = 1           # stow commanded: axes slewing to their stow positions
uint8 STOW_STOWED = 2            # stow pins in, brakes set
uint8 STOW_CAUSE_WIND = 1        # stow_causes bits
uint8 STOW_CAUSE_CONTACT = 2
uint8 STOW_CAUSE_OPERATOR = 4
uint8 STOW_CAUSE_FOUND = 8       # a stow pin found in when the supervisor started
uint8 CONTACT_UNARMED = 0        # no heartbeat heard yet (the contact check arms on the first)
uint8 CONTACT_OK = 1
uint8 CONTACT_HOLD = 2           # no heartbeat for heartbeat_hold_s: remote position held
uint8 CONTACT_LOST = 3           # no heartbeat for heartbeat_stow_s: stowed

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
# Stow (wind, lost contact, an operator) and what it watches.
uint8 stow_state                 # STOW_*
uint8 stow_causes                # STOW_CAUSE_* bits of the stow in force (0: none)
string stow_reason               # why it stows, in words ('' when not stowing)
bool stow_release_allowed        # a release (set_stow false) would be taken now
float64 az_stow_rad              # [rad] where a stow takes each axis (NaN: it sets its
float64 el_stow_rad              #       brakes where it stands)
float64 wind_mean_m_s            # [m/s] the anemometer's last mean speed (NaN: none yet)
float64 wind_gust_m_s            # [m/s] its last gust speed
uint8 contact                    # CONTACT_*
float64 heartbeat_age_s          # [s] since the central computer's last heartbeat (inf: none)
