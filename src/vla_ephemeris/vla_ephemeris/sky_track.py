"""The sky track of a source: apparent az/el with rates and accelerations, on a plan grid.

Pure core (no rclpy, no clock). :class:`SkyTrack` evaluates the sky direction of a HADEC
or RADEC_J2000 source at any times (memo Eq. 1.1-1.7 through vla_ephemeris.geometry, the
apparent place through pyerfa, refraction if enabled) and maps it onto the axes for a
branch (cable wrap, over the top: vla_ephemeris.wrap) through the pointing model.
"""

import math

import numpy as np

from .astrometry import ApparentPlace
from .geometry import AzElState, SIDEREAL_RATE_RAD_S, hadec_to_azel_state
from .pointing_model import NO_MODEL
from .source import FRAME_RADEC_J2000
from .wrap import unwrap_near


class SkyTrack:
    """Sky az/el (+ rates, accelerations) of a source, with a plan grid for unwrapping.

    Parameters
    ----------
    spec : SourceSpec
        HADEC or RADEC_J2000 source.
    params : TrackerParams
    t0_unix_s : float
        Start of the plan grid [s].
    span_s : float
        Length of the plan grid [s].
    model : PointingModel
        Applied to the axis angles (:meth:`on_branch`); may be replaced while tracking.
    """

    def __init__(self, spec, params, t0_unix_s, span_s, model=NO_MODEL):
        import erfa
        self.spec = spec
        self.model = model
        self.lat = params.site_lat_rad
        w = params.weather
        if w.pressure_hpa > 0.0:
            self.refa, self.refb = erfa.refco(w.pressure_hpa, w.temperature_c,
                                              w.relative_humidity, w.wavelength_um)
        else:
            self.refa = self.refb = 0.0
        self._place = None
        if spec.frame == FRAME_RADEC_J2000:
            self._place = ApparentPlace(spec.ra_rad, spec.dec_rad, t0_unix_s, params.site,
                                        params.weather, params.dut1_s)
        self.epoch = spec.epoch_unix_s if spec.epoch_unix_s > 0.0 else t0_unix_s
        n = int(math.ceil(span_s / params.plan_step_s)) + 1
        self.t = t0_unix_s + params.plan_step_s * np.arange(n)
        self.state = self.azel(self.t)
        self.az_unwrapped = np.unwrap(self.state.az_rad)

    def hadec(self, t):
        """Apparent topocentric HA, Dec [rad] and HA rate [rad/s] at times t [s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self._place is not None:
            return self._place.hadec(t)
        ha = self.spec.ha_rad + SIDEREAL_RATE_RAD_S * (t - self.epoch)
        return ha, np.full_like(t, self.spec.dec_rad), SIDEREAL_RATE_RAD_S

    def azel(self, t):
        """Sky AzElState at times t [s]; refraction applied to the elevation if enabled."""
        from .astrometry import refract
        ha, dec, rate = self.hadec(t)
        s = hadec_to_azel_state(ha, dec, self.lat, rate)
        if self.refa == 0.0 and self.refb == 0.0:
            return s
        el, d1, d2 = refract(s.el_rad, self.refa, self.refb)
        return AzElState(s.az_rad, el, s.az_rate_rad_s, s.el_rate_rad_s * d1,
                         s.az_accel_rad_s2, s.el_accel_rad_s2 * d1 + s.el_rate_rad_s ** 2 * d2)

    def unwrapped_az(self, t, az_rad):
        """The sky azimuth ``az_rad`` [rad] at times ``t`` unwrapped along the plan grid."""
        return unwrap_near(az_rad, np.interp(t, self.t, self.az_unwrapped))

    def axes(self, t, branch):
        """Axis (az, el) position, rate, acceleration arrays for ``branch`` at times t."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        s = self.azel(t)
        return self.on_branch(s, self.unwrapped_az(t, s.az_rad), branch)

    def on_branch(self, s, az_unwrapped, branch):
        """Encoder (az, el) (position, rate, acceleration) for the sky state ``s`` with its
        unwrapped azimuth, on ``branch``, through the pointing model."""
        az_ax, el_ax = branch.axes(az_unwrapped, s.el_rad)
        sgn = -1.0 if branch.over_the_top else 1.0
        az = (az_ax, s.az_rate_rad_s, s.az_accel_rad_s2)
        el = (el_ax, sgn * s.el_rate_rad_s, sgn * s.el_accel_rad_s2)
        if self.model.empty:
            return az, el
        return self.model.encoder_state(az, el)


def take_state(state, index):
    """An AzElState restricted to the samples ``index`` (a slice or index array)."""
    return AzElState(*(np.asarray(getattr(state, f))[index] for f in (
        'az_rad', 'el_rad', 'az_rate_rad_s', 'el_rate_rad_s', 'az_accel_rad_s2',
        'el_accel_rad_s2')))


def replace_slice(state, i0, i1):
    """An AzElState restricted to samples [i0, i1)."""
    return take_state(state, slice(i0, i1))
