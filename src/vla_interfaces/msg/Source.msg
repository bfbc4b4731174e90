# A source for the antenna to point at, published by an astronomer or the array's
# central computer on `source` (or sent with the `set_source` service).
#
# header.stamp: the epoch at which an hour angle (FRAME_HADEC) holds; zero means "now"
# (the time of receipt). Ignored for the other frames.
# Angles are radians. Azimuth is measured from north through east (ERFA convention,
# not REP 103 yaw); hour angle is positive west.

uint8 FRAME_HADEC = 0        # hour angle + declination (the memo's form, Eq. 1.2-1.7)
uint8 FRAME_RADEC_J2000 = 1  # right ascension + declination, ICRS/J2000 catalogue place
uint8 FRAME_AZEL = 2         # fixed azimuth + elevation

std_msgs/Header header
string name                  # travels with the source into every status message
uint8 frame                  # one of FRAME_*
float64 ha_rad               # [rad] hour angle at header.stamp, positive west (FRAME_HADEC)
float64 ra_rad               # [rad] right ascension J2000 (FRAME_RADEC_J2000)
float64 dec_rad              # [rad] declination, [-pi/2, pi/2] (FRAME_HADEC, FRAME_RADEC_J2000)
float64 az_rad               # [rad] azimuth, north 0, east +pi/2 (FRAME_AZEL)
float64 el_rad               # [rad] elevation above the horizon (FRAME_AZEL)
float64 duration_s           # [s] requested track length; 0 = until the source sets
