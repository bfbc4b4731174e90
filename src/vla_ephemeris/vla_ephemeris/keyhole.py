"""Zenith keyhole: where a sky track needs more than the drive gives (spec 3.2.7.1).

Near the zenith the azimuth rate A' = H' (sin phi - cos phi tan E cos A) (memo Eq. 1.6,
ERFA sense) grows like H' cos d / z for a pass at zenith distance z; with the spec's
20 deg/min the rate limit alone is exceeded for z below about
cos(d) * 7.29e-5 / 5.82e-3 rad = 0.59 deg at the VLA latitude, and the 15 deg/min^2 limit
on A" (Eq. 1.7) for z below about 0.33 deg. The track is declared infeasible wherever a rate
or acceleration exceeds ``fraction`` of its limit (headroom for the servo), dilated by one
plan step so that a window is never missed between samples.
"""

import numpy as np


def infeasible_mask(state, az_v_max, el_v_max, az_a_max, el_a_max, fraction=0.9):
    """Boolean mask of plan samples whose rates/accelerations exceed fraction x limits.

    Parameters
    ----------
    state : AzElState
        Sky rates [rad/s] and accelerations [rad/s^2] on the plan grid (arrays).
    az_v_max, el_v_max : float
        Velocity limits [rad/s].
    az_a_max, el_a_max : float
        Acceleration limits [rad/s^2].
    fraction : float
        Usable fraction of each limit while following a track (0 < fraction <= 1).
    """
    bad = ((np.abs(state.az_rate_rad_s) > fraction * az_v_max)
           | (np.abs(state.el_rate_rad_s) > fraction * el_v_max)
           | (np.abs(state.az_accel_rad_s2) > fraction * az_a_max)
           | (np.abs(state.el_accel_rad_s2) > fraction * el_a_max)
           | ~np.isfinite(state.az_rate_rad_s))
    grown = bad.copy()
    grown[1:] |= bad[:-1]
    grown[:-1] |= bad[1:]
    return grown


def runs(mask):
    """(start, stop) index pairs of the True runs of a boolean array (stop exclusive)."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    d = np.diff(m.astype(int))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))
