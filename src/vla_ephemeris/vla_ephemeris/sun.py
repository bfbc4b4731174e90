"""Sun avoidance: the Sun's place at the site, and how close a planned track comes to it.

Pure (pyerfa, numpy; no rclpy). :func:`sun_azel` gives the Sun's observed place;
:func:`sun_check` judges a planned track (TrackPlan) against a radius: the source itself
too close to the Sun now, or a slew that passes too close, is a refusal; a track that
enters the radius later is accepted with a warning. The VLA observes the Sun, so the
radius is 0 (off) unless the ephemeris parameter ``sun_avoidance_deg`` sets one.
"""

import math
from dataclasses import dataclass
from typing import Optional

import erfa
import numpy as np

from .astrometry import Site, unix_to_jd
from .wrap import sky_direction

SLEW_STEP_S = 2.0      # [s] slew sampling: 0.7 deg at 20 deg/min
TRACK_STEP_S = 60.0    # [s] track sampling: the sky moves 0.25 deg/min


def sun_azel(t_unix_s, site: Site = Site(), dut1_s: float = 0.0):
    """The Sun's observed azimuth (north 0, east +pi/2) and elevation [rad], unrefracted.

    The geocentric direction of the Sun is minus the Earth's heliocentric position
    (eraEpv00, at TT); annual aberration (eraAb) and the bias-precession-nutation matrix of
    eraApco13's context take it to CIRS, and eraAtioq to the observed place (Earth
    rotation, polar motion 0, diurnal aberration). No light deflection: eraAtciq's is
    singular for the Sun itself. Light time (20 arcsec) and parallax (9 arcsec) are left
    out, far below any avoidance radius.
    """
    t = np.atleast_1d(np.asarray(t_unix_s, dtype=float))
    u1, u2 = unix_to_jd(t)
    tai1, tai2 = erfa.utctai(u1, u2)
    tt1, tt2 = erfa.taitt(tai1, tai2)
    pvh, _ = erfa.epv00(tt1, tt2)
    p = -np.asarray(pvh['p'])
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    astrom, _ = erfa.apco13(u1, u2, dut1_s, site.lon_rad, site.lat_rad, site.height_m,
                            0.0, 0.0, 0.0, 10.0, 0.0, 1.0e6)
    ppr = erfa.ab(p, astrom['v'], astrom['em'], astrom['bm1'])
    pi = np.einsum('nij,nj->ni', astrom['bpn'], ppr)
    ri, di = erfa.c2s(pi)
    aob, zob, _, _, _ = erfa.atioq(ri, di, astrom)
    return aob, 0.5 * math.pi - zob


def separation_from_sun(t_unix_s, az_rad, el_rad, site: Site = Site(), dut1_s: float = 0.0):
    """Angle [rad] between the sky directions (az, el) [rad] and the Sun at ``t_unix_s``."""
    sun_az, sun_el = sun_azel(t_unix_s, site, dut1_s)
    return erfa.seps(np.asarray(az_rad, dtype=float), np.asarray(el_rad, dtype=float),
                     sun_az, sun_el)


def position_refusal(what: str, t_unix_s: float, az_rad: float, el_rad: float,
                     radius_rad: float, site: Site = Site(),
                     dut1_s: float = 0.0) -> Optional[str]:
    """The refusal of ``what`` at the sky direction (az, el) [rad] at ``t_unix_s`` if it is
    within ``radius_rad`` of the Sun, else None (``radius_rad`` <= 0: no check)."""
    if not radius_rad > 0.0:
        return None
    sep = float(separation_from_sun(t_unix_s, az_rad, el_rad, site, dut1_s)[0])
    if sep >= radius_rad:
        return None
    return (f'{what} is {math.degrees(sep):.1f} deg from the Sun '
            f'(sun_avoidance_deg {math.degrees(radius_rad):g})')


@dataclass(frozen=True)
class SunCheck:
    """A planned track against the Sun: ``refusal`` (words) or None; ``warning`` (words)
    for an accepted track that enters the radius later, or ''."""

    refusal: Optional[str] = None
    warning: str = ''


def sun_check(plan, t0_unix_s: float, radius_rad: float, horizon_s: float,
              site: Site = Site(), dut1_s: float = 0.0) -> SunCheck:
    """Judge ``plan`` (a TrackPlan, planned at ``t0_unix_s`` [s]) against the Sun.

    Refused: a fixed position within ``radius_rad`` of the Sun now, or a slew (to the first
    on-source instant) that passes within it. Warned: a track, or a fixed position held,
    that comes within it later, up to ``horizon_s`` [s] after ``t0_unix_s``. (A sky source
    within the radius now is refused before any plan: :func:`position_refusal`.)
    ``radius_rad`` <= 0: no check.
    """
    if not radius_rad > 0.0:
        return SunCheck()
    radius_deg = math.degrees(radius_rad)
    t_on = max(plan.t_acquired, t0_unix_s)
    if t_on > t0_unix_s:
        ts = np.append(np.arange(t0_unix_s, t_on, SLEW_STEP_S), t_on)
        az, el = sky_direction(*plan.evaluate(ts)[0])
        sep = separation_from_sun(ts, az, el, site, dut1_s)
        i = int(np.argmin(sep))
        if sep[i] < radius_rad:
            return SunCheck(refusal=f'the slew to it passes {math.degrees(sep[i]):.1f} deg '
                            f'from the Sun at +{ts[i] - t0_unix_s:.0f} s '
                            f'(sun_avoidance_deg {radius_deg:g})')
    elif plan.sky is None:
        az, el = sky_direction(*plan.evaluate(np.array([t0_unix_s]))[0])
        why = position_refusal('the position', t0_unix_s, float(az[0]), float(el[0]),
                               radius_rad, site, dut1_s)
        if why:
            return SunCheck(refusal=why)
    t_last = t0_unix_s + horizon_s if plan.sky is None else \
        min(plan.t_end, t0_unix_s + horizon_s)
    if t_last <= t_on:
        return SunCheck()
    ts = np.append(np.arange(t_on, t_last, TRACK_STEP_S), t_last)
    az, el = sky_direction(*plan.evaluate(ts)[0])
    inside = np.flatnonzero(separation_from_sun(ts, az, el, site, dut1_s) < radius_rad)
    if inside.size == 0:
        return SunCheck()
    return SunCheck(warning=f'the track comes within {radius_deg:g} deg of the Sun at '
                    f'+{(ts[inside[0]] - t0_unix_s) / 3600.0:.2f} h')
