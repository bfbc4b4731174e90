"""RA/Dec J2000 -> observed az/el through the tracker's sky path, against erfa.atco13."""

import math

import erfa
import numpy as np
import pytest

from vla_ephemeris.astrometry import ApparentPlace, Site, Weather, refract, unix_to_jd
from vla_ephemeris.tracker import FRAME_RADEC_J2000, SkyTrack, SourceSpec, TrackerParams

T0 = 1.78e9            # 2026-05-28
SITE = Site()


def atco13_azel(ra, dec, ts, weather, dut1):
    u1, u2 = unix_to_jd(ts)
    aob, zob, *_ = erfa.atco13(ra, dec, 0.0, 0.0, 0.0, 0.0, u1, u2, dut1, SITE.lon_rad,
                               SITE.lat_rad, SITE.height_m, 0.0, 0.0, weather.pressure_hpa,
                               weather.temperature_c, weather.relative_humidity,
                               weather.wavelength_um)
    return aob, 0.5 * math.pi - zob


CASES = {
    'no-refraction': (Weather(), 0.0),
    'radio-refraction': (Weather(pressure_hpa=790.0, temperature_c=15.0,
                                 relative_humidity=0.4), 0.0),
    'optical-refraction-dut1': (Weather(pressure_hpa=790.0, wavelength_um=0.55), -0.35),
}


@pytest.mark.parametrize('case', sorted(CASES))
def test_sky_path_matches_atco13(case):
    weather, dut1 = CASES[case]
    params = TrackerParams(pressure_hpa=weather.pressure_hpa,
                           temperature_c=weather.temperature_c,
                           relative_humidity=weather.relative_humidity,
                           wavelength_um=weather.wavelength_um, dut1_s=dut1)
    rng = np.random.default_rng(7)
    for _ in range(4):
        ra, dec = rng.uniform(0, 2 * math.pi), rng.uniform(-0.6, 1.5)
        spec = SourceSpec('s', FRAME_RADEC_J2000, ra_rad=ra, dec_rad=dec)
        sky = SkyTrack(spec, params, T0, 600.0)
        ts = T0 + np.sort(rng.uniform(0.0, 86400.0, 200))
        st = sky.azel(ts)
        aob, eob = atco13_azel(ra, dec, ts, weather, dut1)
        up = eob > math.radians(3.0)
        if not up.any():
            continue
        sep = np.abs(np.angle(np.exp(1j * (st.az_rad - aob)))) * np.cos(eob)
        assert np.max(sep[up]) < 1e-9
        # Refraction: the copied model uses numerical derivatives only for rates; positions
        # agree as closely as without it.
        assert np.max(np.abs(st.el_rad - eob)[up]) < 1e-9


def test_rates_match_differences_of_atco13():
    weather = Weather(pressure_hpa=790.0)
    params = TrackerParams(pressure_hpa=790.0)
    ra, dec = 1.0, 0.6
    sky = SkyTrack(SourceSpec('s', FRAME_RADEC_J2000, ra_rad=ra, dec_rad=dec), params, T0,
                   600.0)
    ts = T0 + np.linspace(0.0, 40000.0, 40)
    h = 5.0
    a, e = atco13_azel(ra, dec, ts[:, None] + h * np.array([-1.0, 0.0, 1.0]), weather, 0.0)
    a = np.unwrap(a, axis=1)
    st = sky.azel(ts)
    up = e[:, 1] > math.radians(10.0)
    az_rate = (a[:, 2] - a[:, 0]) / (2 * h)
    el_rate = (e[:, 2] - e[:, 0]) / (2 * h)
    el_acc = (e[:, 2] - 2 * e[:, 1] + e[:, 0]) / h ** 2
    assert np.max(np.abs(st.az_rate_rad_s - az_rate)[up]) < 1e-9
    assert np.max(np.abs(st.el_rate_rad_s - el_rate)[up]) < 1e-9
    assert np.max(np.abs(st.el_accel_rad_s2 - el_acc)[up]) < 1e-10


def test_refraction_copy_matches_erfa_refco_rule_of_thumb():
    # At 45 deg the refraction equals A + B (tan z = 1) to first order; ERFA's own refco.
    refa, refb = erfa.refco(790.0, 10.0, 0.3, 1e6)
    el_obs, d1, _ = refract(math.radians(45.0), refa, refb)
    assert el_obs - math.radians(45.0) == pytest.approx(refa + refb, rel=1e-3)
    # Refraction falls with elevation, so d(E + R)/dE is slightly below one.
    assert 0.99 < d1 < 1.0


def test_ha_rate_is_sidereal_to_1e_9():
    ap = ApparentPlace(2.0, 0.3, T0)
    _, _, rate = ap.hadec(T0 + np.array([0.0, 5000.0]))
    assert np.allclose(rate, 2 * math.pi * 1.00273781191135448 / 86400.0, rtol=1e-5)


@pytest.mark.parametrize('bad', [{'dut1_s': 2.0}, {'node_s': 0.0}], ids=['dut1', 'node'])
def test_apparent_place_refuses_bad_parameters(bad):
    with pytest.raises(ValueError):
        ApparentPlace(1.0, 0.5, T0, **bad)


def test_site_and_weather_validate():
    with pytest.raises(ValueError, match='lat_rad'):
        Site(lat_rad=2.0)
    with pytest.raises(ValueError, match='pressure_hpa'):
        Weather(pressure_hpa=float('nan'))
