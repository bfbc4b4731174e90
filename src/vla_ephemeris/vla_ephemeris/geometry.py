"""Equatorial to horizon geometry with analytic rates and accelerations (memo Eq. 1.2-1.7).

Conventions (ERFA, house style 11): azimuth from north through east, hour angle positive
west, all angles in radians, time derivatives per second.

The memo writes the tracking inputs as

    E  = asin(sin d sin phi + cos d cos phi cos H)                        (Eq. 1.2)
    E' = -H' cos d cos phi sin H / cos E                                  (Eq. 1.3)
    E" = -H' A' cos phi cos A                                             (Eq. 1.4)
    A  = acos((sin d - sin phi sin E) / (cos phi cos E))                  (Eq. 1.5)
    A' = -H' (sin phi - cos phi tan E cos A)                              (Eq. 1.6)
    A" = -H' cos phi (A' sin A tan E - E' sec^2 E cos A)                  (Eq. 1.7)

Eq. 1.5 gives A only in [0, pi] and Eq. 1.6-1.7 carry the opposite azimuth sense (the memo's
A grows westward). In the ERFA sense the exact equivalents are

    A' = +H' (sin phi - cos phi tan E cos A),    E' = H' cos phi sin A,
    E" = +H' A' cos phi cos A,
    A" = +H' cos phi (A' sin A tan E - E' sec^2 E cos A)

(constant H', d' = 0). :func:`memo_rates` evaluates these forms; :func:`hadec_to_azel_state`
uses the singularity-free unit-vector form below (equal to them wherever both are defined), so
that the pole, the zenith and the horizon need no special cases except the zenith itself,
where the azimuth is undefined (returned as 0, like erfa.hd2ae).
"""

from dataclasses import dataclass

import numpy as np

# Earth rotation angle rate, IAU 2000 (ERFA eraEra00): 2 pi * 1.00273781191135448 rad/day.
# The memo rounds the hour-angle rate to 15 deg/hr = 7.2722e-5 rad/s (0.27 % lower: that is
# the solar rate; the sidereal rate below is the one a star's hour angle follows).
SIDEREAL_RATE_RAD_S = 2.0 * np.pi * 1.00273781191135448 / 86400.0

# Below this squared horizontal projection of the unit vector the azimuth is undefined (the
# zenith); rates are then reported for r^2 = _R2_MIN so they stay finite (and huge).
_R2_MIN = 1e-30


@dataclass(frozen=True)
class AzElState:
    """Horizon position with first and second time derivatives (arrays or floats).

    Fields are azimuth [rad, 0..2pi, north 0 east +pi/2], elevation [rad], their rates
    [rad/s] and accelerations [rad/s^2].
    """

    az_rad: np.ndarray
    el_rad: np.ndarray
    az_rate_rad_s: np.ndarray
    el_rate_rad_s: np.ndarray
    az_accel_rad_s2: np.ndarray
    el_accel_rad_s2: np.ndarray


def _unit_vectors(ha_rad, dec_rad, lat_rad):
    """Return the (north, east, up) unit vector and its first two hour-angle derivatives."""
    sh, ch = np.sin(ha_rad), np.cos(ha_rad)
    sd, cd = np.sin(dec_rad), np.cos(dec_rad)
    sp, cp = np.sin(lat_rad), np.cos(lat_rad)
    x = sd * cp - cd * sp * ch          # north
    y = -cd * sh                        # east
    z = sd * sp + cd * cp * ch          # up (= sin E, memo Eq. 1.2)
    x_h = cd * sp * sh
    y_h = -cd * ch
    z_h = -cd * cp * sh
    x_hh = cd * sp * ch
    y_hh = cd * sh
    z_hh = -cd * cp * ch
    return (x, y, z), (x_h, y_h, z_h), (x_hh, y_hh, z_hh)


def hadec_to_azel(ha_rad, dec_rad, lat_rad):
    """Convert hour angle and declination to azimuth and elevation (memo Eq. 1.2, 1.5).

    Parameters
    ----------
    ha_rad : float or array
        Hour angle [rad], positive west.
    dec_rad : float or array
        Declination [rad].
    lat_rad : float
        Station latitude [rad].

    Returns
    -------
    az_rad, el_rad : float or array
        Azimuth in [0, 2 pi) [rad], north 0 east +pi/2, and elevation [rad].
    """
    (x, y, z), _, _ = _unit_vectors(ha_rad, dec_rad, lat_rad)
    r = np.hypot(x, y)
    az = np.where(r > 0.0, np.arctan2(y, x), 0.0)
    az = np.where(az < 0.0, az + 2.0 * np.pi, az)
    # -tiny + 2 pi rounds to 2 pi: keep the documented range [0, 2 pi).
    az = np.where(az >= 2.0 * np.pi, 0.0, az)
    return az, np.arctan2(z, r)


def hadec_to_azel_state(ha_rad, dec_rad, lat_rad, ha_rate_rad_s=SIDEREAL_RATE_RAD_S):
    """Azimuth, elevation and their analytic rates and accelerations (memo Eq. 1.2-1.7).

    The hour angle is taken to advance at the constant ``ha_rate_rad_s`` and the declination
    to be constant, as in the memo. With p(H) the (north, east, up) unit vector,
    A = atan2(p_e, p_n), E = asin(p_u), and the derivatives follow by the chain rule:
    A_H = (x y' - y x') / r^2, E_H = z' / r (r = cos E), and their derivatives.

    Parameters
    ----------
    ha_rad : float or array
        Hour angle [rad], positive west.
    dec_rad : float or array
        Declination [rad].
    lat_rad : float
        Station latitude [rad].
    ha_rate_rad_s : float
        Hour-angle rate [rad/s]; default the sidereal rate.

    Returns
    -------
    AzElState
        Position [rad], rates [rad/s] and accelerations [rad/s^2].
    """
    (x, y, z), (x1, y1, z1), (x2, y2, z2) = _unit_vectors(ha_rad, dec_rad, lat_rad)
    r2 = x * x + y * y
    r2s = np.maximum(r2, _R2_MIN)
    r = np.sqrt(r2s)
    az, el = hadec_to_azel(ha_rad, dec_rad, lat_rad)
    num = x * y1 - y * x1
    a_h = num / r2s
    # d(num)/dH = x y'' - y x'' (the x' y' terms cancel); d(r^2)/dH = 2 (x x' + y y').
    a_hh = ((x * y2 - y * x2) * r2s - num * 2.0 * (x * x1 + y * y1)) / (r2s * r2s)
    # E = asin z: E_H = z' / r, E_HH = z'' / r + z z'^2 / r^3 (r = sqrt(1 - z^2)).
    e_h = z1 / r
    e_hh = z2 / r + z * z1 * z1 / (r * r2s)
    w = ha_rate_rad_s
    return AzElState(az, el, w * a_h, w * e_h, w * w * a_hh, w * w * e_hh)


def memo_rates(az_rad, el_rad, ha_rad, dec_rad, lat_rad, ha_rate_rad_s=SIDEREAL_RATE_RAD_S):
    """Rates and accelerations by the memo's Eq. 1.3, 1.4, 1.6, 1.7 in the ERFA azimuth sense.

    Kept as an independent closed form to cross-check :func:`hadec_to_azel_state`; singular
    at the zenith and undefined at E = +-90 deg.

    Parameters
    ----------
    az_rad, el_rad : float or array
        Azimuth and elevation [rad] (from Eq. 1.2 and 1.5 or erfa.hd2ae).
    ha_rad, dec_rad : float or array
        Hour angle and declination [rad].
    lat_rad : float
        Station latitude [rad].
    ha_rate_rad_s : float
        Hour-angle rate [rad/s].

    Returns
    -------
    tuple
        (az_rate [rad/s], el_rate [rad/s], az_accel [rad/s^2], el_accel [rad/s^2]).
    """
    w = ha_rate_rad_s
    cp, sp = np.cos(lat_rad), np.sin(lat_rad)
    el_rate = -w * np.cos(dec_rad) * cp * np.sin(ha_rad) / np.cos(el_rad)        # Eq. 1.3
    az_rate = w * (sp - cp * np.tan(el_rad) * np.cos(az_rad))                      # Eq. 1.6
    el_accel = w * az_rate * cp * np.cos(az_rad)                                   # Eq. 1.4
    az_accel = w * cp * (az_rate * np.sin(az_rad) * np.tan(el_rad)
                         - el_rate * np.cos(az_rad) / np.cos(el_rad) ** 2)         # Eq. 1.7
    return az_rate, el_rate, az_accel, el_accel


def max_elevation_rad(dec_rad, lat_rad):
    """Elevation at upper culmination [rad]: pi/2 - |lat - dec| (memo Eq. 1.2 at H = 0)."""
    return 0.5 * np.pi - abs(lat_rad - dec_rad)


def hour_angle_at_elevation(el_rad, dec_rad, lat_rad):
    """Hour angle [rad, 0..pi] at which a source reaches elevation ``el_rad`` (setting side).

    Inverts memo Eq. 1.2: cos H = (sin E - sin d sin phi) / (cos d cos phi). Returns 0 when
    the source never reaches that elevation (always below) and pi when it never goes below
    it (circumpolar above ``el_rad``).
    """
    den = np.cos(dec_rad) * np.cos(lat_rad)
    if den <= 0.0:
        return 0.0 if np.sin(dec_rad) * np.sin(lat_rad) < np.sin(el_rad) else np.pi
    c = (np.sin(el_rad) - np.sin(dec_rad) * np.sin(lat_rad)) / den
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def worst_az_accel(dec_rad, lat_rad, ha_rate_rad_s=SIDEREAL_RATE_RAD_S, n=20001):
    """Largest |A"| [rad/s^2] over one pass, and the hour angle [rad] where it occurs.

    A dense scan of :func:`hadec_to_azel_state` over |H| <= 0.2 rad (near-zenith passes peak
    within a few minutes of transit); used to check the memo's
    1.29e-6 rad/s^2 claim (memo Eq. 1.26-1.27).

    Seed disagreement (numbers from this function): for a pass culminating at E = 87.5 deg
    at the VLA latitude 34.0784 deg, the peak |A"| is 1.2806e-6 rad/s^2 south of the zenith
    (dec = 31.58 deg, at H = -+0.0300 rad = 6.9 min from transit) and 1.2071e-6 north of it
    (dec = 36.58 deg); with the memo's 15 deg/hr instead of the sidereal rate, 1.2736e-6.
    The memo's 1.29e-6 is reproduced by the south pass at latitude 33.75 deg (sidereal rate)
    or 33.50 deg (15 deg/hr), H = 0.0299 rad: a "southwestern site" slightly south of the VLA.
    """
    ha = np.linspace(-0.2, 0.2, n)
    acc = np.abs(hadec_to_azel_state(ha, dec_rad, lat_rad, ha_rate_rad_s).az_accel_rad_s2)
    i = int(np.argmax(acc))
    return float(acc[i]), float(ha[i])
