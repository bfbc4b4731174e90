"""ICRS (J2000) catalogue place to apparent topocentric hour angle and declination (pyerfa).

The chain is ERFA's own split of eraAtco13 (= eraApco13 + eraAtciq + eraAtioq):

* eraApco13 at nodes every 30 min gives the star-independent parameters (precession-nutation,
  aberration, light deflection, site) and eraAtciq the CIRS place (ri, di) of the source at
  each; (ri, di) are interpolated by a parabola through three nodes (error ~1e-10 rad).
* Per sample, eraAper13 sets the Earth rotation angle from UT1 (this replaces local sidereal
  time in the CIO-based chain: HA = ERA + longitude - ri) and eraAtioq gives the observed hour
  angle and declination with refraction switched off (refa = refb = 0).
* Refraction, when enabled (pressure > 0), is applied to the elevation by :func:`refract`,
  a copy of eraAtioq's A tan z + B tan^3 z model with its derivatives, so that the
  rates and accelerations stay analytic (geometry.py) and the position equals eraAtco13.

Time is UTC seconds since the Unix epoch (ROS time); JD(UTC) = 2440587.5 + t / 86400 and
UT1 = UTC + dut1 (default 0: UT1 ~ UTC, error < 0.9 s of time = 6.6e-5 rad in hour angle).
"""

from dataclasses import dataclass

import erfa
import numpy as np

from .geometry import SIDEREAL_RATE_RAD_S

UNIX_EPOCH_JD = 2440587.5  # [d] JD of 1970-01-01T00:00 UTC
DAY_S = 86400.0

# VLA site (NRAO): 34.0784 N, 107.6184 W, 2124 m above the ellipsoid.
VLA_LAT_DEG = 34.0784
VLA_LON_DEG = -107.6184
VLA_HEIGHT_M = 2124.0

# eraAtioq's guards on the refraction model (sin/cos of the elevation).
_CELMIN = 1e-6
_SELMIN = 0.05


@dataclass(frozen=True)
class Site:
    """Observatory position (WGS84); defaults: the VLA."""

    lon_rad: float = np.radians(VLA_LON_DEG)   # [rad] east positive (ERFA elong)
    lat_rad: float = np.radians(VLA_LAT_DEG)   # [rad] geodetic latitude (ERFA phi)
    height_m: float = VLA_HEIGHT_M             # [m] above the ellipsoid (ERFA hm)

    def __post_init__(self):
        """Validate ranges; raise ValueError naming the value."""
        if not (np.isfinite(self.lon_rad) and abs(self.lon_rad) <= np.pi):
            raise ValueError(f'site lon_rad={self.lon_rad} outside [-pi, pi]')
        if not (np.isfinite(self.lat_rad) and abs(self.lat_rad) < 0.5 * np.pi):
            raise ValueError(f'site lat_rad={self.lat_rad} outside (-pi/2, pi/2)')
        if not (np.isfinite(self.height_m) and -500.0 <= self.height_m <= 10000.0):
            raise ValueError(f'site height_m={self.height_m} outside [-500, 10000] m')


@dataclass(frozen=True)
class Weather:
    """Refraction inputs (ERFA eraApco13); pressure 0 switches refraction off."""

    pressure_hpa: float = 0.0         # [hPa] ERFA phpa; 0 = no refraction
    temperature_c: float = 10.0       # [deg C] ERFA tc
    relative_humidity: float = 0.3    # [0..1] ERFA rh
    wavelength_um: float = 1.0e6      # [um] ERFA wl; > 100 um selects the radio formula

    def __post_init__(self):
        """Validate ranges; raise ValueError naming the value."""
        checks = (('pressure_hpa', self.pressure_hpa, 0.0, 1200.0),
                  ('temperature_c', self.temperature_c, -60.0, 60.0),
                  ('relative_humidity', self.relative_humidity, 0.0, 1.0),
                  ('wavelength_um', self.wavelength_um, 0.1, 1e9))
        for name, v, lo, hi in checks:
            if not (np.isfinite(v) and lo <= v <= hi):
                raise ValueError(f'weather {name}={v} outside [{lo}, {hi}]')


def unix_to_jd(t_unix_s, offset_s=0.0):
    """Two-part Julian date of Unix time ``t_unix_s`` + ``offset_s`` [s] (UTC or UT1)."""
    return UNIX_EPOCH_JD, (np.asarray(t_unix_s, dtype=float) + offset_s) / DAY_S


def refract(el_rad, refa, refb):
    """Refracted elevation with first and second derivatives (eraAtioq's model).

    eraAtioq: with r = cos E (>= 1e-6), z = sin E (>= 0.05), tz = r / z,
    del = (A + B tz^2) tz / (1 + (A + 3 B tz^2) / z^2), and the observed vector is the
    unrefracted one turned up by del in the vertical plane (azimuth unchanged).

    Parameters
    ----------
    el_rad : float or array
        Unrefracted (topocentric) elevation [rad].
    refa, refb : float
        ERFA refraction constants A, B [rad].

    Returns
    -------
    el_obs_rad, d1, d2 : float or array
        Observed elevation [rad], d E_obs/dE [1], d^2 E_obs/dE^2 [1/rad].
    """
    def observed(e):
        ce, se = np.cos(e), np.sin(e)
        r = np.maximum(ce, _CELMIN)
        z = np.maximum(se, _SELMIN)
        tz = r / z
        w = refb * tz * tz
        dlt = (refa + w) * tz / (1.0 + (refa + 3.0 * w) / (z * z))
        # eraAtioq turns the vector with cos(del) ~ 1 - del^2/2, sin(del) ~ del (its error,
        # ~del^3/6 = 5e-9 rad at 3 deg, is reproduced so that positions equal eraAtco13).
        cosdel = 1.0 - 0.5 * dlt * dlt
        f = cosdel - dlt * z / r
        return np.arctan2(cosdel * se + dlt * r, ce * f)

    el = np.asarray(el_rad, dtype=float)
    h = 1e-5  # [rad] central differences of a smooth closed form (errors ~ h^2 del''')
    e0, ep, em = observed(el), observed(el + h), observed(el - h)
    return e0, (ep - em) / (2.0 * h), (ep - 2.0 * e0 + em) / (h * h)


class ApparentPlace:
    """Apparent topocentric HA/Dec of an ICRS (J2000) source at any time.

    The CIRS place from eraApco13 + eraAtciq is evaluated at nodes every ``node_s`` seconds
    (cached) and interpolated by a parabola through three consecutive nodes. The CIRS place
    carries the diurnal aberration (eraApco13 puts the site velocity into the aberration), a
    1.5e-6 rad daily term, so the nodes must be dense: with 1800 s spacing the interpolation
    error is ~1e-10 rad (checked against eraAtco13 in test_ephemeris_astrometry.py).

    Parameters
    ----------
    ra_rad, dec_rad : float
        ICRS right ascension and declination [rad] (J2000 catalogue place).
    t_ref_unix_s : float
        Reference time of the node grid [s, Unix UTC].
    site : Site
        Observatory position.
    weather : Weather
        Refraction inputs.
    dut1_s : float
        UT1 - UTC [s].
    node_s : float
        Node spacing [s].
    """

    def __init__(self, ra_rad, dec_rad, t_ref_unix_s, site=Site(), weather=Weather(),
                 dut1_s=0.0, node_s=1800.0):
        if not (np.isfinite(dut1_s) and abs(dut1_s) <= 1.0):
            raise ValueError(f'dut1_s={dut1_s} outside [-1, 1] s')
        if not (np.isfinite(node_s) and 1.0 <= node_s <= 7200.0):
            raise ValueError(f'node_s={node_s} outside [1, 7200] s')
        self.ra_rad = float(ra_rad)
        self.dec_rad = float(dec_rad)
        self.site = site
        self.weather = weather
        self.dut1_s = float(dut1_s)
        self.node_s = float(node_s)
        self._t_ref = float(t_ref_unix_s)
        self._nodes = {}
        w = weather
        u1, u2 = unix_to_jd(self._t_ref)
        astrom, _ = erfa.apco13(u1, u2, self.dut1_s, site.lon_rad, site.lat_rad,
                                site.height_m, 0.0, 0.0, w.pressure_hpa, w.temperature_c,
                                w.relative_humidity, w.wavelength_um)
        a = np.atleast_1d(astrom)[0].copy()
        self.refa = float(a['refa'])   # [rad] refraction constant A (0: refraction off)
        self.refb = float(a['refb'])   # [rad] refraction constant B
        # atioq needs only the site terms and the ERA (set per sample by aper13); refraction
        # is applied by refract() so that its derivatives are known.
        a['refa'] = 0.0
        a['refb'] = 0.0
        self._astrom = a

    def _node_values(self, idx):
        lo, hi = int(idx.min()), int(idx.max())
        missing = [j for j in range(lo, hi + 1) if j not in self._nodes]
        if missing:
            if len(self._nodes) > 512:
                self._nodes.clear()
                missing = list(range(lo, hi + 1))
            ts = self._t_ref + np.array(missing, dtype=float) * self.node_s
            u1, u2 = unix_to_jd(ts)
            astrom, _ = erfa.apco13(u1, u2, self.dut1_s, self.site.lon_rad, self.site.lat_rad,
                                    self.site.height_m, 0.0, 0.0, 0.0, 10.0, 0.0, 1.0e6)
            ri, di = erfa.atciq(self.ra_rad, self.dec_rad, 0.0, 0.0, 0.0, 0.0, astrom)
            for j, r, d in zip(missing, ri, di):
                self._nodes[j] = (float(r), float(d))
        table = np.array([self._nodes[j] for j in range(lo, hi + 1)])
        return table[idx - lo, 0], table[idx - lo, 1]

    def cirs(self, t_unix_s):
        """CIRS place (ri, di) [rad] and the rates of ri, di [rad/s] at ``t_unix_s``."""
        t = np.atleast_1d(np.asarray(t_unix_s, dtype=float))
        u = (t - self._t_ref) / self.node_s
        k = 2 * np.floor(u / 2.0).astype(int)      # first node of the 3-node segment
        x = u - k                                  # 0..2 inside the segment
        idx = np.stack([k, k + 1, k + 2])
        r, d = self._node_values(idx)
        r = np.unwrap(r, axis=0)
        # Lagrange parabola through nodes at x = 0, 1, 2 and its derivative.
        l0, l1, l2 = 0.5 * (x - 1) * (x - 2), -x * (x - 2), 0.5 * x * (x - 1)
        m0, m1, m2 = x - 1.5, -2.0 * x + 2.0, x - 0.5
        ri = l0 * r[0] + l1 * r[1] + l2 * r[2]
        di = l0 * d[0] + l1 * d[1] + l2 * d[2]
        ri_rate = (m0 * r[0] + m1 * r[1] + m2 * r[2]) / self.node_s
        di_rate = (m0 * d[0] + m1 * d[1] + m2 * d[2]) / self.node_s
        return ri, di, ri_rate, di_rate

    def hadec(self, t_unix_s):
        """Topocentric apparent (unrefracted) HA and Dec [rad] and the HA rate [rad/s].

        Parameters
        ----------
        t_unix_s : float or array
            Times [s, Unix UTC].

        Returns
        -------
        ha_rad, dec_rad, ha_rate_rad_s : array
            HA positive west, Dec, and dHA/dt = ERA rate - d(ri)/dt.
        """
        t = np.atleast_1d(np.asarray(t_unix_s, dtype=float))
        ri, di, ri_rate, _ = self.cirs(t)
        u1, u2 = unix_to_jd(t, self.dut1_s)
        astrom = erfa.aper13(u1, u2, self._astrom)
        _, _, hob, dob, _ = erfa.atioq(ri, di, astrom)
        return hob, dob, SIDEREAL_RATE_RAD_S - ri_rate
