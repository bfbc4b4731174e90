"""Azimuth cable wrap and over-the-top branches (spec 3.2.1.4, 3.2.1.6, 3.2.7.4).

The azimuth axis travels -270..+270 deg, so most sky azimuths have two axis angles
(az and az - 2 pi, or az + 2 pi); the elevation axis travels +5..+125 deg, so a source above
55 deg elevation can also be reached over the top (el' = pi - el, az' = az + pi). A *branch*
is one such choice, fixed for a stretch of track; the axis azimuth is then the continuously
unwrapped sky azimuth plus the branch offset. This is explicit logic (house style 12), never
a modulo: commanded az = unwrapped sky az + pi * over_the_top + 2 pi * turns.
"""

from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class Branch:
    """One way of mapping a sky track onto the axes."""

    turns: int = 0              # cable wrap: az_axis = az_unwrapped + 2 pi turns (+ pi if ott)
    over_the_top: bool = False  # el_axis = pi - el, az_axis shifted by pi

    @property
    def az_offset_rad(self):
        """Azimuth offset [rad] added to the unwrapped sky azimuth."""
        return TWO_PI * self.turns + (np.pi if self.over_the_top else 0.0)

    def axes(self, az_unwrapped_rad, el_rad):
        """Axis angles [rad] for unwrapped sky azimuth and elevation [rad] (arrays ok)."""
        el = np.pi - el_rad if self.over_the_top else el_rad
        return az_unwrapped_rad + self.az_offset_rad, el


def sky_direction(az_axis_rad, el_axis_rad):
    """Sky (az, el) [rad] of axis angles, the inverse of :meth:`Branch.axes` up to whole
    turns: over the top (el > 90 deg) the dish looks at az + 180 deg, elevation 180 deg - el."""
    az = np.asarray(az_axis_rad, dtype=float)
    el = np.asarray(el_axis_rad, dtype=float)
    over = el > 0.5 * np.pi
    return np.where(over, az + np.pi, az), np.where(over, np.pi - el, el)


def unwrap_near(az_rad, ref_rad):
    """Return az_rad + 2 pi k nearest to ``ref_rad`` [rad] (the continuous unwrap).

    Parameters
    ----------
    az_rad : float or array
        Azimuth in any range [rad].
    ref_rad : float or array
        Reference (a nearby unwrapped value, e.g. the plan grid interpolated) [rad].
    """
    return az_rad + TWO_PI * np.round((ref_rad - az_rad) / TWO_PI)


def stop_point(p_rad, v_rad_s, a_max_rad_s2):
    """Where an axis at (p, v) stops when braking at a_max [rad]: p + v |v| / (2 a)."""
    return p_rad + v_rad_s * np.abs(v_rad_s) / (2.0 * a_max_rad_s2)


def candidate_branches(allow_over_the_top=True):
    """All branches worth trying: turns -2..1 (sky az starts in [0, 2 pi)), both el senses."""
    tops = (False, True) if allow_over_the_top else (False,)
    return [Branch(k, o) for o in tops for k in (0, -1, 1, -2)]
