"""The mount's geometry: where the beam of the plant's reflector points on the sky.

Pure core (no rclpy). The servo loop knows shaft angles; the sky sees the beam. Between
them sit the mount's geometric errors (``MountParams``, named as TPOINT names them, all
zero by default): encoder index offsets and eccentricities, an azimuth axis tilted north
or west, an elevation axis not perpendicular to it, a beam not perpendicular to the
elevation axis (collimation) and tube flexure. :func:`sky_pointing` builds the beam as
rotations of a unit vector, exactly, so the errors combine as they do on a real mount;
the ephemeris' pointing model (``vla_ephemeris.pointing_model``) holds their first-order
forms, and ``test/test_pointing_model.py`` checks one against the other term by term.

The frame: x north, y east, z up; azimuth from north through east, elevation above the
horizon. The chain from the encoder readings (A_enc, E_enc) to the beam:

1. encoders: the true rotations a, e satisfy A_enc = a - IA + ACES sin a + ACEC cos a and
   E_enc = e + IE + ECES sin e (solved by fixed-point iteration);
2. the beam at elevation zero points forward, turned sideways by CA; the elevation axis
   is horizontal and square to forward, tilted out of the horizontal by NPAE; the beam
   turns about it by e plus the flexure TF cos e;
3. the azimuth platform turns all that about its axis by a;
4. the azimuth axis is tilted from the zenith toward north by AN and toward west by AW.
"""

import math
from typing import Tuple

import numpy as np

from vla_plant.params import MountParams


def _rotation(k, angle: float) -> np.ndarray:
    """Rodrigues: the matrix that turns vectors about the unit axis ``k`` by ``angle``
    [rad], right-handed in the (x, y, z) numbers."""
    k = np.asarray(k, dtype=float)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * (kx @ kx)


def encoder_to_axis(az_enc_rad, el_enc_rad, m: MountParams, iterations: int = 4):
    """The true axis rotations (a, e) [rad] at the encoder readings (step 1 above)."""
    a = a_enc = np.asarray(az_enc_rad, dtype=float) + m.ia_rad
    e = e_enc = np.asarray(el_enc_rad, dtype=float) - m.ie_rad
    for _ in range(iterations):      # the eccentricities are < 1e-2 rad: contraction
        a = a_enc - m.aces_rad * np.sin(a) - m.acec_rad * np.cos(a)
        e = e_enc - m.eces_rad * np.sin(e)
    return a, e


class MountGeometry:
    """The beam's sky direction for the mount ``m`` (steps 2-4 of the module docstring,
    with their constant rotations built once).

    The elevation turn about the axis k of the beam b0 is P + Q cos t + S sin t (Rodrigues,
    P = k (k . b0), Q = b0 - P, S = k x b0); the azimuth turn and the tilt follow.
    """

    def __init__(self, m: MountParams):
        """Build the constant vectors and the tilt for ``m``."""
        self.m = m
        n, c = m.npae_rad, m.ca_rad
        b0 = np.array([math.cos(c), math.sin(c), 0.0])          # turned sideways by CA
        k = np.array([0.0, -math.cos(n), math.sin(n)])           # tilted by NPAE
        self._p = k * float(k @ b0)
        self._q = b0 - self._p
        self._s = np.cross(k, b0)
        # azimuth axis toward west (about x) by AW, then toward north (about y) by AN
        to_north = _rotation((0.0, 1.0, 0.0), -m.an_rad)
        to_west = _rotation((1.0, 0.0, 0.0), -m.aw_rad)
        self._tilt = to_north @ to_west

    def sky(self, az_enc_rad, el_enc_rad) -> Tuple[np.ndarray, np.ndarray]:
        """(az in (-pi, pi], el) [rad] of the beam at the encoder angles (scalars or
        arrays; over the top, el > pi/2, allowed)."""
        m = self.m
        a, e = encoder_to_axis(az_enc_rad, el_enc_rad, m)
        t = e + m.tf_rad * np.cos(e)
        ct, st = np.cos(t), np.sin(t)
        x, y, z = (self._p[i] + self._q[i] * ct + self._s[i] * st for i in range(3))
        ca, sa = np.cos(a), np.sin(a)
        x, y = x * ca - y * sa, x * sa + y * ca            # azimuth: north toward east
        r = self._tilt
        bx = r[0, 0] * x + r[0, 1] * y + r[0, 2] * z
        by = r[1, 0] * x + r[1, 1] * y + r[1, 2] * z
        bz = r[2, 0] * x + r[2, 1] * y + r[2, 2] * z
        return np.arctan2(by, bx), np.arcsin(np.clip(bz, -1.0, 1.0))


def sky_pointing(az_axis_rad, el_axis_rad, m: MountParams) -> Tuple[np.ndarray, np.ndarray]:
    """The sky direction (az in (-pi, pi], el) [rad] of the beam with the axes at the
    encoder angles given (:class:`MountGeometry` built for this one call)."""
    return MountGeometry(m).sky(az_axis_rad, el_axis_rad)
