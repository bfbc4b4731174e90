"""Units at the user's edge, defined once: the code and the wire use radians and m/s."""

import math

ARCSEC_RAD = math.pi / 180.0 / 3600.0      # [rad] one arcsecond
RAD_TO_ARCSEC = 1.0 / ARCSEC_RAD           # [arcsec] per radian (206,264.8)
MPH_M_S = 0.44704                          # [m/s] one mile per hour (the spec's wind speeds)
