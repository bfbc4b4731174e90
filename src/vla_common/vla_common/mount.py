"""The mount's limits from the specification: one home for the travel of each axis and the
slew rate and acceleration, which the planner, the servos, the supervisor and the emulated
drive default to (each keeps its own margin inside or beyond them)."""

import math

_DEG = math.pi / 180.0

# [rad] (lower, upper) travel limit switches: spec 3.2.1.4 (azimuth, +-270 deg of cable
# wrap, 0 = north) and 3.2.1.6 (elevation, +5 to +125 deg: over the top)
TRAVEL_RAD = {'az': (-270.0 * _DEG, 270.0 * _DEG), 'el': (5.0 * _DEG, 125.0 * _DEG)}
SLEW_RATE_RAD_S = 20.0 * _DEG / 60.0        # [rad/s] spec 3.2.7.1: 20 deg/min
SLEW_ACCEL_RAD_S2 = 15.0 * _DEG / 3600.0    # [rad/s^2] spec 3.2.7.1: 15 deg/min^2
