"""Time-optimal single-axis slews: closed forms, endpoints, limits, intercepts."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vla_ephemeris.slew import intercept, min_time, min_time_phases, rest_to_rest_time

V = 20.0 * math.pi / 180.0 / 60.0       # spec 3.2.7.1: 20 deg/min
A = 15.0 * math.pi / 180.0 / 3600.0     # spec 3.2.7.1: 15 deg/min^2


def integrate(phases, n=200):
    """Independent check: integrate the accelerations numerically (trapezoid on v)."""
    p, v = phases[0].p0_rad, phases[0].v0_rad_s
    vmax = abs(v)
    for ph in phases:
        dt = ph.duration_s / n
        for _ in range(n):
            p += v * dt + 0.5 * ph.a_rad_s2 * dt * dt
            v += ph.a_rad_s2 * dt
            vmax = max(vmax, abs(v))
    return p, v, vmax


@pytest.mark.parametrize('d_deg', [0.5, 13.0, 13.4, 90.0, 540.0], ids=lambda d: f'{d}deg')
def test_rest_to_rest_matches_hand_derivation(d_deg):
    # Hand derivation: triangle t = 2 sqrt(d/a) below d = v^2/a (13.33 deg), else
    # trapezoid t = d/v + v/a.
    d = math.radians(d_deg)
    hand = 2 * math.sqrt(d / A) if d <= V * V / A else d / V + V / A
    assert min_time(0.0, 0.0, d, 0.0, V, A) == pytest.approx(hand, rel=1e-12)
    assert min_time(1.0, 0.0, 1.0 - d, 0.0, V, A) == pytest.approx(hand, rel=1e-12)
    assert rest_to_rest_time(d, V, A) == pytest.approx(hand, rel=1e-12)


def test_full_travel_slew_takes_about_28_minutes():
    # 540 deg at 20 deg/min plus one 80 s acceleration ramp: 27 min + 80 s.
    assert rest_to_rest_time(math.radians(540.0), V, A) == pytest.approx(27 * 60 + 80, rel=1e-9)


@settings(max_examples=200, deadline=None)
@given(p0=st.floats(-4.7, 4.7), p1=st.floats(-4.7, 4.7), f0=st.floats(-1.0, 1.0),
       f1=st.floats(-1.0, 1.0))
def test_profile_reaches_the_end_state_within_limits(p0, p1, f0, f1):
    v0, v1 = f0 * V, f1 * V
    ph = min_time_phases(p0, v0, p1, v1, V, A)
    if not ph:
        assert p0 == pytest.approx(p1, abs=1e-12) and v0 == pytest.approx(v1, abs=1e-15)
        return
    p, v, vmax = integrate(ph)
    assert p == pytest.approx(p1, abs=1e-9)
    assert v == pytest.approx(v1, abs=1e-12)
    assert vmax <= V * (1 + 1e-9)
    assert all(abs(q.a_rad_s2) <= A * (1 + 1e-12) for q in ph)
    assert all(q.duration_s >= 0.0 for q in ph)


@settings(max_examples=40, deadline=None)
@given(d=st.floats(-3.0, 3.0), f0=st.floats(-1.0, 1.0), f1=st.floats(-1.0, 1.0))
def test_no_shorter_profile_exists(d, f0, f1):
    # Minimality, checked by brute force: no bang-bang-with-cruise profile on a grid of peak
    # velocities (and both first directions) reaches the end state sooner.
    v0, v1 = f0 * V, f1 * V
    t_opt = min_time(0.0, v0, d, v1, V, A)
    for vp in np.linspace(-V, V, 401):
        t1, t3 = abs(vp - v0) / A, abs(vp - v1) / A
        d13 = 0.5 * (v0 + vp) * t1 + 0.5 * (vp + v1) * t3
        if vp == 0.0:
            continue
        t2 = (d - d13) / vp
        if t2 >= 0.0:
            assert t1 + t2 + t3 >= t_opt - 1e-6


def test_intercept_a_constant_velocity_target():
    # Target x = 0.2 + w t. From rest at 0: the intercept time solves t_min = T (hand check:
    # the profile ends on the target with its velocity).
    w = 0.3 * V

    def target(t):
        return 0.2 + w * t, w
    tj, ph = intercept(0.0, 0.0, 0.0, target, 0.0, 1e4, V, A)
    assert sum(q.duration_s for q in ph) == pytest.approx(tj, abs=1e-5)
    p, v, _ = integrate(ph)
    assert p == pytest.approx(0.2 + w * tj, abs=1e-8)
    assert v == pytest.approx(w, abs=1e-12)


def test_intercept_waits_for_a_late_target_and_arrives_on_time():
    def target(t):
        return 0.05, 0.0
    tj, ph = intercept(0.0, 0.0, 0.0, target, 3600.0, 1e4, V, A)
    assert tj == 3600.0
    assert ph[-1].t1_s == pytest.approx(3600.0, abs=1e-5)
    assert ph[0].a_rad_s2 == 0.0 and ph[0].v0_rad_s == 0.0     # holds first


@pytest.mark.parametrize('bad', [(0.0, A), (V, -1.0), (float('nan'), A)],
                         ids=['v0', 'a-negative', 'v-nan'])
def test_limits_are_validated(bad):
    with pytest.raises(ValueError):
        min_time(0.0, 0.0, 1.0, 0.0, *bad)


@pytest.mark.parametrize('v0, d, v1, expected', [
    (-V, 0.0, -V, 0.0), (V, 0.0, V, 0.0), (0.0, 0.0, 0.0, 0.0),
    # the direct change, -V to -V/2 (d = -0.375 V^2 / A): one phase of V / (2 A)
    (-V, -0.375 * V * V / A, -0.5 * V, 0.5 * V / A),
    (V, 0.375 * V * V / A, 0.5 * V, 0.5 * V / A)])
def test_the_direct_velocity_change_is_its_own_minimum(v0, d, v1, expected):
    # found by the property test above: in place at -V it took 320 s (2 x 2V/A) for 0
    assert min_time(0.0, v0, d, v1, V, A) == pytest.approx(expected, abs=1e-9)
    phases = min_time_phases(0.0, v0, d, v1, V, A)
    assert len(phases) == (1 if expected else 0)
    if phases:
        p, v, _ = integrate(phases)
        assert p == pytest.approx(d, abs=1e-9) and v == pytest.approx(v1, abs=1e-12)
