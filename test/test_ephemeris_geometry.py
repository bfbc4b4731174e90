"""Geometry (memo Eq. 1.2-1.7) against pyerfa and finite differences of pyerfa."""

import math

import erfa
import numpy as np
import pytest

from vla_ephemeris.geometry import (SIDEREAL_RATE_RAD_S, hadec_to_azel, hadec_to_azel_state,
                                    hour_angle_at_elevation, max_elevation_rad, memo_rates,
                                    worst_az_accel)

LAT = math.radians(34.0784)   # VLA


def wrap_diff(a, b):
    """a - b wrapped to (-pi, pi]."""
    return np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))


def grid():
    """HA x Dec grid including the pole, the zenith (dec = lat, H = 0), the meridian
    (H = 0, pi) and the horizon (dec such that E = 0 at some H)."""
    ha = np.concatenate([np.linspace(-math.pi, math.pi, 73), [0.0, 1e-7, -1e-7, math.pi]])
    # Dec at the horizon for H = 0: E = 0 when dec = lat - pi/2.
    dec = np.concatenate([np.linspace(-math.pi / 2, math.pi / 2, 37),
                          [LAT, LAT + 1e-6, LAT - 1e-6, LAT - math.pi / 2, math.pi / 2]])
    return np.meshgrid(ha, dec)


@pytest.mark.parametrize('lat_deg', [34.0784, 0.0, -45.0, 80.0], ids=lambda v: f'lat{v}')
def test_position_matches_erfa_hd2ae_on_grid(lat_deg):
    lat = math.radians(lat_deg)
    ha, dec = grid()
    az, el = hadec_to_azel(ha, dec, lat)
    az_ref, el_ref = erfa.hd2ae(ha, dec, lat)
    assert np.max(np.abs(el - el_ref)) < 1e-9
    # Azimuth is undefined at the zenith (cos E = 0): compare the on-sky separation.
    sep = np.abs(wrap_diff(az, az_ref)) * np.cos(el_ref)
    assert np.max(sep) < 1e-9
    assert np.all((az >= 0.0) & (az < 2 * math.pi))


def test_special_points_named():
    # Pole: E = lat, A = 0 (north). Zenith: E = 90 deg. Horizon: E = 0 at dec = lat - 90.
    az, el = hadec_to_azel(0.3, math.pi / 2, LAT)
    assert el == pytest.approx(LAT, abs=1e-12) and az == pytest.approx(0.0, abs=1e-12)
    _, el = hadec_to_azel(0.0, LAT, LAT)
    assert el == pytest.approx(math.pi / 2, abs=1e-12)
    az, el = hadec_to_azel(0.0, LAT - math.pi / 2, LAT)
    assert el == pytest.approx(0.0, abs=1e-12) and az == pytest.approx(math.pi, abs=1e-12)


def erfa_fd(ha, dec, lat, w, h=2.0):
    """Rates and accelerations by central differences of erfa.hd2ae in time (step h s)."""
    ts = np.array([-2, -1, 0, 1, 2]) * h
    a, e = erfa.hd2ae(ha[..., None] + w * ts, dec[..., None], lat)
    a = np.unwrap(a, axis=-1)
    d1 = lambda y: (8 * (y[..., 3] - y[..., 1]) - (y[..., 4] - y[..., 0])) / (12 * h)  # noqa
    d2 = lambda y: (y[..., 3] - 2 * y[..., 2] + y[..., 1]) / (h * h)  # noqa
    return d1(a), d1(e), d2(a), d2(e)


@pytest.mark.parametrize('lat_deg', [34.0784, -30.0], ids=lambda v: f'lat{v}')
def test_rates_and_accelerations_match_finite_differences(lat_deg):
    lat = math.radians(lat_deg)
    rng = np.random.default_rng(3)
    ha = rng.uniform(-math.pi, math.pi, 400)
    dec = rng.uniform(-math.pi / 2, math.pi / 2, 400)
    st = hadec_to_azel_state(ha, dec, lat)
    keep = np.cos(st.el_rad) > 0.05          # finite differences degrade near the zenith
    fd = erfa_fd(ha, dec, lat, SIDEREAL_RATE_RAD_S)
    ours = (st.az_rate_rad_s, st.el_rate_rad_s, st.az_accel_rad_s2, st.el_accel_rad_s2)
    scale = (SIDEREAL_RATE_RAD_S / 0.05, SIDEREAL_RATE_RAD_S,
             SIDEREAL_RATE_RAD_S ** 2 / 0.05 ** 2, SIDEREAL_RATE_RAD_S ** 2)
    for mine, ref, sc in zip(ours, fd, scale):
        assert np.max(np.abs(mine - ref)[keep]) < 1e-5 * sc


def test_closed_forms_of_memo_agree_in_erfa_sense():
    rng = np.random.default_rng(4)
    ha = rng.uniform(-math.pi, math.pi, 500)
    dec = rng.uniform(-1.4, 1.4, 500)
    az, el = erfa.hd2ae(ha, dec, LAT)
    keep = np.cos(el) > 0.02
    st = hadec_to_azel_state(ha, dec, LAT)
    memo = memo_rates(az, el, ha, dec, LAT)
    for mine, ref in zip((st.az_rate_rad_s, st.el_rate_rad_s, st.az_accel_rad_s2,
                          st.el_accel_rad_s2), memo):
        assert np.allclose(mine[keep], ref[keep], rtol=1e-9, atol=1e-18)


def test_near_zenith_rate_is_cos_dec_over_zenith_distance():
    # Hand derivation at transit: A' = H' cos d / sin(phi - d) (south of the zenith).
    for z_deg in (0.5, 2.5, 10.0):
        dec = LAT - math.radians(z_deg)
        st = hadec_to_azel_state(0.0, dec, LAT)
        assert st.az_rate_rad_s == pytest.approx(
            SIDEREAL_RATE_RAD_S * math.cos(dec) / math.sin(LAT - dec), rel=1e-12)


def test_culmination_and_set_hour_angle():
    dec = 0.2
    assert max_elevation_rad(dec, LAT) == pytest.approx(
        erfa.hd2ae(0.0, dec, LAT)[1], abs=1e-12)
    h = hour_angle_at_elevation(math.radians(5.0), dec, LAT)
    assert erfa.hd2ae(h, dec, LAT)[1] == pytest.approx(math.radians(5.0), abs=1e-12)


def test_worst_azimuth_acceleration_at_87p5_deg_against_erfa_differences():
    # Memo Eq. 1.26-1.27 takes 1.29e-6 rad/s^2 at E = 87.5 deg. The peak over a pass that
    # culminates at 87.5 deg south of the zenith at the VLA, recomputed independently from
    # second differences of erfa.hd2ae along the pass:
    dec = LAT - math.radians(2.5)
    ours, ha_peak = worst_az_accel(dec, LAT)
    ha = np.linspace(-0.1, 0.1, 4001)
    _, _, acc, _ = erfa_fd(ha, np.full_like(ha, dec), LAT, SIDEREAL_RATE_RAD_S, h=1.0)
    assert ours == pytest.approx(np.max(np.abs(acc)), rel=1e-5)
    assert round(np.max(np.abs(acc)), 9) == 1.281e-6     # the README's figure, from erfa
    # The peak is off the meridian (about 7 minutes either side), not at transit.
    assert 0.02 < abs(ha_peak) < 0.04
    # Documented disagreement: at 34.08 deg the peak is below the memo's 1.29e-6 (see the
    # report); the memo's number needs a slightly lower latitude for the same pass.
    assert ours < 1.29e-6
    ours_33, _ = worst_az_accel(math.radians(33.5 - 2.5), math.radians(33.5))
    assert ours_33 > 1.29e-6
