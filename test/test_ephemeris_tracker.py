"""Tracker: limit-safe trajectories (hypothesis), cable wrap, zenith keyhole, bad input."""

import math
from dataclasses import replace

import erfa
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from vla_ephemeris.geometry import SIDEREAL_RATE_RAD_S
from vla_ephemeris.tracker import (FRAME_AZEL, FRAME_HADEC, FRAME_RADEC_J2000, STATE_IDLE,
                                   STATE_KEYHOLE, STATE_SET, STATE_SLEWING, STATE_STOPPED,
                                   STATE_TRACKING, STATE_UNREACHABLE, SourceSpec, Tracker,
                                   TrackerParams)

DEG = math.pi / 180.0
T0 = 1.78e9
P = TrackerParams()
LAT = P.site_lat_rad


def sample_track(tr, t0, t1, dt):
    ts = np.arange(t0, t1, dt)
    cs = [tr.command(t) for t in ts]
    arr = np.array([[c.az_rad, c.el_rad, c.az_rate_rad_s, c.el_rate_rad_s, c.az_accel_rad_s2,
                     c.el_accel_rad_s2] for c in cs])
    return ts, arr


def assert_feasible(tr, ts, arr, dt):
    """Travel, velocity and acceleration limits, from the reported values and, independently,
    from differences of consecutive positions and rates (catches any jump)."""
    p = tr.params
    az, el, vaz, vel, aaz, ael = arr.T
    assert tr.limit_clips == 0
    assert np.all((az >= p.az_min_rad) & (az <= p.az_max_rad))
    assert np.all((el >= p.el_min_rad) & (el <= p.el_max_rad))
    assert np.max(np.abs(vaz)) <= p.az_v_max_rad_s * (1 + 1e-9)
    assert np.max(np.abs(vel)) <= p.el_v_max_rad_s * (1 + 1e-9)
    assert np.max(np.abs(aaz)) <= p.az_a_max_rad_s2 * (1 + 1e-9)
    assert np.max(np.abs(ael)) <= p.el_a_max_rad_s2 * (1 + 1e-9)
    tol_p = 1e-7      # [rad] joins at bisection tolerance (v * 1e-6 s)
    assert np.max(np.abs(np.diff(az))) <= p.az_v_max_rad_s * dt + tol_p
    assert np.max(np.abs(np.diff(el))) <= p.el_v_max_rad_s * dt + tol_p
    assert np.max(np.abs(np.diff(vaz))) <= p.az_a_max_rad_s2 * dt * (1 + 1e-6) + 1e-10
    assert np.max(np.abs(np.diff(vel))) <= p.el_a_max_rad_s2 * dt * (1 + 1e-6) + 1e-10


def sky_azel(spec, ts):
    """Independent sky position for HADEC sources: erfa.hd2ae."""
    ha = spec.ha_rad + SIDEREAL_RATE_RAD_S * (ts - spec.epoch_unix_s)
    return erfa.hd2ae(ha, spec.dec_rad, LAT)


# ---------------------------------------------------------------- property tests
sources = st.one_of(
    st.builds(lambda ha, dec, dur: SourceSpec('h', FRAME_HADEC, ha_rad=ha, dec_rad=dec,
                                              epoch_unix_s=T0, duration_s=dur),
              st.floats(-math.pi, math.pi), st.floats(-50 * DEG, 89.9 * DEG),
              st.sampled_from([0.0, 900.0, 3600.0, 7200.0])),
    st.builds(lambda ra, dec, dur: SourceSpec('r', FRAME_RADEC_J2000, ra_rad=ra, dec_rad=dec,
                                              duration_s=dur),
              st.floats(0.0, 2 * math.pi), st.floats(-50 * DEG, 89.9 * DEG),
              st.sampled_from([0.0, 3600.0])),
    st.builds(lambda az, el: SourceSpec('f', FRAME_AZEL, az_rad=az, el_rad=el),
              st.floats(-math.pi, 2 * math.pi), st.floats(5.2 * DEG, 124.8 * DEG)),
)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=sources, az0=st.floats(-269.0 * DEG, 269.0 * DEG),
       el0=st.floats(5.5 * DEG, 124.5 * DEG), refraction=st.booleans())
def test_every_commanded_trajectory_is_inside_travel_velocity_and_acceleration(
        spec, az0, el0, refraction):
    tr = Tracker(replace(P, pressure_hpa=790.0 if refraction else 0.0))
    status = tr.set_source(spec, T0, az0, el0)
    if not status.accepted:
        assert status.reason
        assert tr.command(T0) is None          # nothing was planned
        return
    pl = tr._plan
    t_stop = min(pl.t_end, pl.t_rise + 4 * 3600.0) + 120.0
    dt = 4.0
    ts, arr = sample_track(tr, T0, max(t_stop, T0 + 1800.0), dt)
    assert_feasible(tr, ts, arr, dt)
    # While TRACKING, the command is the sky position (independent check for HADEC).
    if spec.frame == FRAME_HADEC and not refraction:
        states = np.array([tr.status(t).state for t in ts[::15]])
        on = states == STATE_TRACKING
        if on.any():
            a_ref, e_ref = sky_azel(spec, ts[::15][on])
            br = [tr.status(t).over_the_top for t in ts[::15][on]]
            az, el = arr[::15][on, 0], arr[::15][on, 1]
            el_sky = np.where(br, math.pi - el, el)
            az_sky = np.where(br, az - math.pi, az)
            assert np.max(np.abs(el_sky - e_ref)) < 1e-9
            sep = np.abs(np.angle(np.exp(1j * (az_sky - a_ref)))) * np.cos(e_ref)
            assert np.max(sep) < 1e-9


# ---------------------------------------------------------------- wrap choice
def transit_source(dec, ha0, duration):
    return SourceSpec('w', FRAME_HADEC, ha_rad=ha0, dec_rad=dec, epoch_unix_s=T0,
                      duration_s=duration)


def test_wrap_avoids_plus_270_when_the_near_wrap_would_run_into_it():
    # dec 20 deg from transit (sky az 180) to set (sky az 294 deg, hand: cos A = sin d /
    # cos phi): with turns 0 the axis would pass +270; the track needs turns -1 although the
    # antenna sits at +200 deg.
    spec = transit_source(20 * DEG, 0.0, 0.0)
    a_set, _ = erfa.hd2ae(math.acos(-math.tan(20 * DEG) * math.tan(LAT)), 20 * DEG, LAT)
    assert a_set > 270 * DEG                 # the precondition, from ERFA
    tr = Tracker(P)
    st0 = tr.set_source(spec, T0, 200 * DEG, 60 * DEG)
    assert st0.accepted and st0.az_wrap_turns == -1
    ts, arr = sample_track(tr, T0, tr._plan.t_end + 60, 10.0)
    assert_feasible(tr, ts, arr, 10.0)
    on = ts > tr._plan.t_acquired
    assert arr[on, 0].max() < -60 * DEG and arr[on, 0].min() >= -180 * DEG - 1e-6


def test_wrap_prefers_the_shorter_slew_when_both_fit():
    # Same source for 2 h only: sky az stays below 270, both wraps fit.
    spec = transit_source(20 * DEG, 0.0, 7200.0)
    a_end, _ = erfa.hd2ae(SIDEREAL_RATE_RAD_S * 7200.0, 20 * DEG, LAT)
    assert a_end < 265 * DEG
    near_plus = Tracker(P).set_source(spec, T0, 200 * DEG, 60 * DEG)
    near_minus = Tracker(P).set_source(spec, T0, -200 * DEG, 60 * DEG)
    assert (near_plus.az_wrap_turns, near_minus.az_wrap_turns) == (0, -1)
    assert near_plus.acquisition_time_s < 300.0 and near_minus.acquisition_time_s < 300.0


def test_wrap_near_minus_270_for_a_rising_source():
    # Rising in the east-north-east (sky az 65.6 deg at rise for dec 20): the -1 wrap would
    # start at -294 deg, outside travel; the antenna at -265 deg must go to turns 0.
    h_rise = -math.acos(-math.tan(20 * DEG) * math.tan(LAT))
    spec = transit_source(20 * DEG, h_rise + 0.1, 0.0)
    tr = Tracker(P)
    st0 = tr.set_source(spec, T0, -265 * DEG, 10 * DEG)
    assert st0.accepted and st0.az_wrap_turns == 0
    ts, arr = sample_track(tr, T0, tr._plan.t_end + 60, 10.0)
    assert_feasible(tr, ts, arr, 10.0)


def test_track_is_cut_short_of_the_limit_when_no_wrap_fits_and_unwinding_is_off():
    # Travel narrowed to -180..+180 deg: dec 20 deg from rise (sky az 65.6) to set (294.4)
    # fits no wrap (turns -1 starts at -294). Without unwinding the track stops short of
    # +180 and says so.
    p = replace(P, az_min_rad=-180 * DEG, az_max_rad=180 * DEG, allow_unwind=False)
    h_rise = -math.acos(-math.tan(20 * DEG) * math.tan(LAT))
    spec = transit_source(20 * DEG, h_rise + 0.05, 0.0)
    tr = Tracker(p)
    st0 = tr.set_source(spec, T0, 60 * DEG, 10 * DEG)
    assert st0.accepted and st0.az_wrap_turns == 0
    assert 'cut at the travel limit' in st0.reason
    ts, arr = sample_track(tr, T0, T0 + 43200.0, 10.0)
    assert_feasible(tr, ts, arr, 10.0)
    assert arr[:, 0].max() <= p.az_max_rad - p.limit_margin_rad + 1e-9
    # It ended before transit (sky az 180 deg at H = 0).
    assert tr._plan.t_end < T0 + (0.0 - h_rise - 0.05) / SIDEREAL_RATE_RAD_S


def test_rise_to_set_through_the_south_needs_an_unwind_with_north_centred_travel():
    # With az 0 = north and travel -270..+270, a source rising north of east (sky az 65.6)
    # and setting north of west (294.4) fits neither wrap: the tracker follows turns 0 to
    # near +270, unwinds 360 deg at 20 deg/min (UNREACHABLE, off source) and re-acquires on
    # turns -1 - all inside travel.
    h_rise = -math.acos(-math.tan(20 * DEG) * math.tan(LAT))
    spec = transit_source(20 * DEG, h_rise + 0.05, 0.0)
    tr = Tracker(P)
    st0 = tr.set_source(spec, T0, 60 * DEG, 10 * DEG)
    assert st0.accepted and 'unwind' in st0.reason
    (g0, g1, kind), = tr._plan.gaps
    assert kind == 'unwind'
    ts, arr = sample_track(tr, T0, tr._plan.t_end + 60.0, 5.0)
    assert_feasible(tr, ts, arr, 5.0)
    states = np.array([tr.status(t).state for t in ts[::12]])
    assert STATE_UNREACHABLE in states and states[-1] == STATE_SET
    # The unwind moves ~360 deg: at least 18 min at 20 deg/min.
    off = np.count_nonzero(states[ts[::12] > g0 - 1] == STATE_UNREACHABLE) * 60.0
    assert off >= 18 * 60.0
    # The same track fits without an unwind when the travel is centred on south (-90..450).
    tr2 = Tracker(replace(P, az_min_rad=-90 * DEG, az_max_rad=450 * DEG))
    st2 = tr2.set_source(spec, T0, 60 * DEG, 10 * DEG)
    assert st2.accepted and not tr2._plan.gaps


# ---------------------------------------------------------------- keyhole
def fd_keyhole_window(dec, fraction):
    """Independent: where |dA/dt| from erfa.hd2ae differences exceeds fraction * v_max."""
    h = np.linspace(-0.2, 0.2, 40001)
    a, _ = erfa.hd2ae(h, dec, LAT)
    rate = np.gradient(np.unwrap(a), h) * SIDEREAL_RATE_RAD_S
    bad = np.abs(rate) > fraction * P.az_v_max_rad_s
    return h[bad].min(), h[bad].max()


@pytest.mark.parametrize('side', [-1.0, 1.0], ids=['south-of-zenith', 'north-of-zenith'])
def test_keyhole_at_vla_latitude_is_reported_and_crossed_within_limits(side):
    dec = LAT + side * 0.5 * DEG
    spec = SourceSpec('k', FRAME_HADEC, ha_rad=-0.15, dec_rad=dec, epoch_unix_s=T0,
                      duration_s=0.0)
    tr = Tracker(P)
    st0 = tr.set_source(spec, T0, 90 * DEG, 80 * DEG)
    assert st0.accepted
    h0, h1 = fd_keyhole_window(dec, P.keyhole_fraction)
    t_in = T0 + (h0 + 0.15) / SIDEREAL_RATE_RAD_S
    t_out = T0 + (h1 + 0.15) / SIDEREAL_RATE_RAD_S
    # The reported window contains the independently computed one (grid dilation <= 2 steps).
    assert T0 + st0.keyhole_start_s <= t_in + 1.0
    assert T0 + st0.keyhole_end_s >= t_out - 1.0
    assert st0.keyhole_end_s - st0.keyhole_start_s < (t_out - t_in) + 4 * P.plan_step_s
    assert tr.status(0.5 * (t_in + t_out)).state == STATE_KEYHOLE
    ts, arr = sample_track(tr, T0, T0 + 9000.0, 2.0)
    assert_feasible(tr, ts, arr, 2.0)
    states = [tr.status(t).state for t in ts[::50]]
    assert STATE_TRACKING in states[states.index(STATE_KEYHOLE):]   # re-acquired after


def test_keyhole_over_the_top_shortens_the_outage():
    # A 1.5 h track around transit 0.4 deg south of the zenith: the over-the-top switch keeps
    # the whole post-window track above 55 deg (el' <= 125 deg) and re-acquires much sooner
    # than the same-wrap ~180 deg azimuth swing.
    dec = LAT - 0.4 * DEG
    spec = SourceSpec('k', FRAME_HADEC, ha_rad=-0.1, dec_rad=dec, epoch_unix_s=T0,
                      duration_s=5400.0)
    outage = {}
    for ott in (True, False):
        tr = Tracker(replace(P, allow_over_the_top=ott))
        st0 = tr.set_source(spec, T0, 180 * DEG, 85 * DEG)
        assert st0.accepted
        ts, arr = sample_track(tr, T0, T0 + 5600.0, 2.0)
        assert_feasible(tr, ts, arr, 2.0)
        states = np.array([tr.status(t).state for t in ts[::5]])
        outage[ott] = np.count_nonzero(states == STATE_KEYHOLE) * 10.0
        if ott:
            assert tr.status(T0 + 5000.0).over_the_top
            assert arr[-100, 1] > 90 * DEG
    assert outage[True] < 0.5 * outage[False]


def test_no_keyhole_three_degrees_from_the_zenith():
    for side in (-1.0, 1.0):
        spec = SourceSpec('n', FRAME_HADEC, ha_rad=-0.2, dec_rad=LAT + side * 3 * DEG,
                          epoch_unix_s=T0)
        st0 = Tracker(P).set_source(spec, T0, 90 * DEG, 80 * DEG)
        assert st0.accepted and math.isnan(st0.keyhole_start_s)


# ---------------------------------------------------------------- states
def test_below_horizon_source_waits_then_tracks_until_set():
    # Hour angle 9 h (below the horizon for dec 0): UNREACHABLE until rise, then track.
    spec = SourceSpec('b', FRAME_HADEC, ha_rad=9 * 15 * DEG, dec_rad=0.0, epoch_unix_s=T0)
    tr = Tracker(P)
    st0 = tr.set_source(spec, T0, 0.0, 30 * DEG)
    assert st0.accepted and st0.state == STATE_UNREACHABLE
    t_rise = tr._plan.t_rise
    # Independent rise time: dec 0 rises at H = -acos(sin 5 deg / cos phi) (hand, Eq. 1.2).
    h_rise = -math.acos((math.sin(P.el_min_rad + P.limit_margin_rad)) / math.cos(LAT))
    t_hand = T0 + ((h_rise - 9 * 15 * DEG) % (2 * math.pi)) / SIDEREAL_RATE_RAD_S
    assert abs(t_rise - t_hand) <= P.plan_step_s
    assert tr.status(t_rise + 1800.0).state == STATE_TRACKING
    assert tr.status(tr._plan.t_end + 10.0).state == STATE_SET
    assert tr.status(t_rise - 10.0).time_to_set_s > 0.0


def test_fixed_azel_slews_then_stops():
    tr = Tracker(P)
    st0 = tr.set_source(SourceSpec('p', FRAME_AZEL, az_rad=1.0, el_rad=1.0), T0, 0.0, 0.5)
    assert st0.state == STATE_SLEWING
    t = T0 + st0.acquisition_time_s + 1.0
    c = tr.command(t)
    assert (c.az_rad, c.el_rad, c.az_rate_rad_s) == pytest.approx((1.0, 1.0, 0.0), abs=1e-12)
    assert tr.status(t).state == STATE_STOPPED


# ---------------------------------------------------------------- bad input
GOOD = SourceSpec('good', FRAME_HADEC, ha_rad=-0.5, dec_rad=0.3, epoch_unix_s=T0)
BAD = {
    'dec-above-90': replace(GOOD, name='x', dec_rad=1.6),
    'dec-below-90': replace(GOOD, name='x', dec_rad=-1.6),
    'ha-nan': replace(GOOD, name='x', ha_rad=float('nan')),
    'ra-inf': replace(GOOD, name='x', frame=FRAME_RADEC_J2000, ra_rad=float('inf')),
    'duration-inf': replace(GOOD, name='x', duration_s=float('inf')),
    'duration-negative': replace(GOOD, name='x', duration_s=-1.0),
    'unknown-frame': replace(GOOD, name='x', frame=7),
    'never-rises': replace(GOOD, name='x', dec_rad=-60 * DEG),
    'never-rises-radec': replace(GOOD, name='x', frame=FRAME_RADEC_J2000, dec_rad=-61 * DEG),
    'azel-below-limit': SourceSpec('x', FRAME_AZEL, az_rad=0.0, el_rad=2 * DEG),
    'azel-beyond-125': SourceSpec('x', FRAME_AZEL, az_rad=0.0, el_rad=130 * DEG),
}


@pytest.mark.parametrize('case', sorted(BAD))
def test_bad_input_is_rejected_and_the_track_goes_on(case):
    tr = Tracker(P)
    assert tr.set_source(GOOD, T0, 0.0, 0.5).accepted
    before = [tr.command(T0 + k) for k in (10.0, 600.0, 3000.0)]
    st0 = tr.set_source(BAD[case], T0 + 5.0, 0.0, 0.5)
    assert not st0.accepted
    assert st0.name == 'x' and len(st0.reason) > 10
    assert tr.source_name == 'good'
    assert [tr.command(T0 + k) for k in (10.0, 600.0, 3000.0)] == before


def test_idle_tracker_commands_nothing():
    tr = Tracker(P)
    assert tr.command(T0) is None and tr.lookahead(T0, 1.0, 5) == []
    assert tr.status(T0).state == STATE_IDLE
    st0 = tr.set_source(BAD['never-rises'], T0, 0.0, 0.5)
    assert not st0.accepted and tr.command(T0) is None


@pytest.mark.parametrize('field,value', [('az_v_max_rad_s', 0.0), ('el_min_rad', -0.1),
                                         ('keyhole_fraction', 1.5),
                                         ('az_max_rad', float('nan'))],
                         ids=['vmax-zero', 'el-min-negative', 'fraction', 'nan'])
def test_params_validate(field, value):
    with pytest.raises(ValueError, match=field):
        replace(P, **{field: value})


def test_new_source_while_tracking_continues_smoothly():
    tr = Tracker(P)
    tr.set_source(GOOD, T0, 0.0, 0.5)
    t1 = T0 + 3000.0
    c = tr.command(t1)
    tr.set_source(replace(GOOD, name='next', ha_rad=0.2, dec_rad=-0.1), t1, c.az_rad,
                  c.el_rad)
    ts, arr = sample_track(tr, t1, t1 + 3000.0, 2.0)
    assert_feasible(tr, ts, arr, 2.0)


def test_lookahead_is_the_command_at_later_times():
    tr = Tracker(P)
    tr.set_source(GOOD, T0, 0.0, 0.5)
    la = tr.lookahead(T0 + 2000.0, 1.0, 4)
    assert [s.t_unix_s for s in la] == pytest.approx(T0 + 2000.0 + np.array([.25, .5, .75, 1]))
    assert la[-1] == tr.command(T0 + 2001.0)


def test_status_fields_name_travels():
    tr = Tracker(P)
    st0 = tr.set_source(GOOD, T0, 0.0, 0.5)
    assert st0.name == 'good' and st0.accepted
    assert math.isfinite(st0.time_to_set_s) and st0.acquisition_time_s > 0.0
    assert tr.status(T0 + 5000.0).name == 'good'
    assert STATE_UNREACHABLE != STATE_KEYHOLE     # enumerations stay distinct


@pytest.mark.parametrize('field,value', [('ha_rad', 100.0), ('ra_rad', 1e300),
                                         ('az_rad', -7.0), ('epoch_unix_s', 1e15)],
                         ids=['ha-degrees', 'ra-huge', 'az-beyond-turn', 'epoch-far'])
def test_absurd_source_values_are_rejected_with_a_reason(field, value):
    frame = {'ha_rad': FRAME_HADEC, 'ra_rad': FRAME_RADEC_J2000, 'az_rad': FRAME_AZEL,
             'epoch_unix_s': FRAME_HADEC}[field]
    tr = Tracker(TrackerParams())
    t0 = 1.8e9
    ok = tr.set_source(SourceSpec(name='ok', frame=FRAME_AZEL, az_rad=1.0, el_rad=0.8),
                       t0, 1.0, 0.8)
    assert ok.accepted
    before = tr.command(t0 + 1.0)
    kwargs = {'name': 'bad', 'frame': frame, 'dec_rad': 0.5, 'el_rad': 0.8, field: value}
    st = tr.set_source(SourceSpec(**kwargs), t0, 1.0, 0.8)
    assert not st.accepted and field in st.reason
    assert tr.source_name == 'ok' and tr.command(t0 + 1.0) == before


# ---------------------------------------------------------------- restart
# The antenna at rest at (0, 0.5) rad in standby while its slew was planned and ran on
# without it; it follows from T0 + WAIT_S (CI, the demo's test: 432 arcsec off 10 s after
# the planned acquisition). A: the planning acceleration, spec 3.2.7.1.
WAIT_S = 5.0
A = P.az_a_max_rad_s2


def test_a_slew_planned_in_standby_restarts_where_the_antenna_stands():
    tr = Tracker(P)
    first = tr.set_source(GOOD, T0, 0.0, 0.5)
    assert first.state == STATE_SLEWING
    t1 = T0 + WAIT_S
    gone = tr.command(t1)
    # the old plan has run ahead of the standing antenna: about A WAIT_S^2 / 2, A WAIT_S
    assert abs(gone.az_rate_rad_s) + abs(gone.el_rate_rad_s) > 0.5 * A * WAIT_S
    st = tr.restart(t1, 0.0, 0.5, 0.0, 0.0, (True, True))
    assert st.accepted and st.state == STATE_SLEWING
    c = tr.command(t1)
    assert (c.az_rad, c.el_rad, c.az_rate_rad_s, c.el_rate_rad_s) == pytest.approx(
        (0.0, 0.5, 0.0, 0.0), abs=1e-9)
    # acquired later than first planned, not earlier than the delay allows
    assert t1 + st.acquisition_time_s >= T0 + first.acquisition_time_s
    ts, arr = sample_track(tr, t1, t1 + st.acquisition_time_s + 60.0, 0.5)
    assert_feasible(tr, ts, arr, 0.5)
    assert tr.status(t1 + st.acquisition_time_s + 1.0).state == STATE_TRACKING


@pytest.mark.parametrize('wait_s', [WAIT_S, 120.0])
def test_restart_keeps_an_axis_that_followed_on_its_command(wait_s):
    tr = Tracker(P)
    tr.set_source(GOOD, T0, 0.0, 0.5)
    t1 = T0 + wait_s
    before = tr.command(t1)
    # 120 s: the standing el axis is beyond replan_tolerance_rad of its command
    assert (abs(before.el_rad - 0.5) > P.replan_tolerance_rad) == (wait_s > WAIT_S)
    # az followed the stream all along (on its command within its tracking error: 3
    # arcsec, 1 arcsec/s); el stood still
    arcsec = DEG / 3600.0
    st = tr.restart(t1, before.az_rad + 3.0 * arcsec, 0.5, before.az_rate_rad_s + arcsec,
                    0.0, (False, True))
    assert st.accepted
    after = tr.command(t1)
    assert (after.az_rad, after.az_rate_rad_s) == pytest.approx(
        (before.az_rad, before.az_rate_rad_s), abs=1e-9)
    assert (after.el_rad, after.el_rate_rad_s) == pytest.approx((0.5, 0.0), abs=1e-9)
    ts, arr = sample_track(tr, t1, t1 + 300.0, 0.5)
    assert_feasible(tr, ts, arr, 0.5)


def test_restart_ends_a_track_of_given_duration_when_it_would_have_ended():
    tr = Tracker(P)
    tr.set_source(replace(GOOD, duration_s=900.0), T0, 0.0, 0.5)
    t_end = tr._plan.t_end
    assert t_end == pytest.approx(T0 + 900.0, abs=P.plan_step_s)
    tr.restart(T0 + 100.0, 0.0, 0.5, 0.0, 0.0, (True, True))
    assert tr._plan.t_end == pytest.approx(t_end, abs=P.plan_step_s)
    assert tr.status(t_end + P.plan_step_s + 1.0).state == STATE_SET


def test_restart_leaves_a_stop_an_ended_track_and_idle_alone():
    tr = Tracker(P)
    assert tr.restart(T0, 0.0, 0.5, 0.0, 0.0, (True, True)) is None      # idle
    tr.set_source(replace(GOOD, duration_s=600.0), T0, 0.0, 0.5)
    assert tr.restart(T0 + 10.0, 0.0, 0.5, 0.0, 0.0, (False, False)) is None
    t_end = tr._plan.t_end
    held = tr.command(t_end + 10.0)
    assert tr.restart(t_end + 10.0, 0.0, 0.5, 0.0, 0.0, (True, True)) is None
    assert tr.command(t_end + 10.0) == held
    tr.set_source(GOOD, T0, 0.0, 0.5)
    tr.stop(T0 + 100.0)
    stopped = tr.command(T0 + 400.0)
    # a stop brakes from the command and holds: never a slew to the stop spec's (0, 0)
    assert tr.restart(T0 + 200.0, 1.0, 1.0, 0.0, 0.0, (True, True)) is None
    assert tr.command(T0 + 400.0) == stopped


def test_restart_brings_a_fixed_position_back_after_the_antenna_was_moved():
    tr = Tracker(P)
    st0 = tr.set_source(SourceSpec('p', FRAME_AZEL, az_rad=1.0, el_rad=1.0), T0, 0.0, 0.5)
    t1 = T0 + st0.acquisition_time_s + 100.0
    assert tr.status(t1).state == STATE_STOPPED
    st = tr.restart(t1, 0.9, 1.0, 0.0, 0.0, (True, False))   # moved in local, back remote
    assert st.accepted and st.state == STATE_SLEWING
    assert tr.command(t1).az_rad == pytest.approx(0.9, abs=1e-9)
    # 0.1 rad from rest to rest at A and V: the time of the triangle or trapezoid profile
    v, d = P.az_v_max_rad_s, 0.1
    t_move = 2 * math.sqrt(d / A) if d < v * v / A else d / v + v / A
    assert st.acquisition_time_s == pytest.approx(t_move, rel=0.02)
    c = tr.command(t1 + t_move + 1.0)
    assert (c.az_rad, c.el_rad) == pytest.approx((1.0, 1.0), abs=1e-9)


def _assert_on_the_sky(tr, spec, ts):
    """The commands at ``ts`` are the sky position of ``spec`` (erfa, over the top undone)."""
    a_ref, e_ref = sky_azel(spec, ts)
    for t, a, e in zip(ts, a_ref, e_ref):
        st, c = tr.status(t), tr.command(t)
        assert st.state == STATE_TRACKING
        el = math.pi - c.el_rad if st.over_the_top else c.el_rad
        az = c.az_rad - math.pi if st.over_the_top else c.az_rad
        assert el == pytest.approx(e, abs=1e-9)
        assert abs(np.angle(np.exp(1j * (az - a)))) * math.cos(e) < 1e-9


def test_a_restart_days_after_the_source_keeps_its_sky_position():
    # review finding: the spec's epoch more than a day old refused the re-plan, and the
    # old plan ran on ahead of the antenna
    tr = Tracker(replace(P, plan_horizon_s=3 * 86400.0))
    spec = SourceSpec('circumpolar', FRAME_HADEC, ha_rad=2.0, dec_rad=80 * DEG,
                      epoch_unix_s=T0)
    assert tr.set_source(spec, T0, 0.0, 0.5).accepted
    t1 = T0 + 1.2 * 86400.0
    st = tr.restart(t1, 0.0, 0.5, 0.0, 0.0, (True, True))
    assert st.accepted, st.reason
    t_on = t1 + st.acquisition_time_s
    _assert_on_the_sky(tr, spec, t_on + np.array([1.0, 600.0, 7200.0]))


def test_a_restart_keeps_a_source_given_without_epoch_where_it_was():
    tr = Tracker(P)
    spec = replace(GOOD, epoch_unix_s=0.0)          # the hour angle at set_source (T0)
    assert tr.set_source(spec, T0, 0.0, 0.5).accepted
    st = tr.restart(T0 + 100.0, 0.0, 0.5, 0.0, 0.0, (True, True))
    assert st.accepted
    t_on = T0 + 100.0 + st.acquisition_time_s
    _assert_on_the_sky(tr, replace(spec, epoch_unix_s=T0), t_on + np.array([1.0, 900.0]))


def test_a_restart_in_the_last_minute_of_a_pass_leaves_the_track_alone():
    # review finding: it planned the next day's pass (plan_sky skips a pass under 60 s)
    dec = 0.3
    # hour angle of the setting at the elevation limit (Eq. 1.2 by hand), 10 min ahead
    h_set = math.acos((math.sin(P.el_min_rad + P.limit_margin_rad) - math.sin(LAT)
                       * math.sin(dec)) / (math.cos(LAT) * math.cos(dec)))
    spec = SourceSpec('setting', FRAME_HADEC, ha_rad=h_set - 600.0 * SIDEREAL_RATE_RAD_S,
                      dec_rad=dec, epoch_unix_s=T0)
    tr = Tracker(P)
    assert tr.set_source(spec, T0, 0.0, 0.5).accepted
    t_end = tr._plan.t_end
    assert t_end - T0 == pytest.approx(600.0, abs=2 * P.plan_step_s)
    t1 = t_end - 45.0
    held = [tr.command(t) for t in (t1, t_end + 10.0)]
    st = tr.restart(t1, 0.0, 0.5, 0.0, 0.0, (True, True))
    assert not st.accepted and 'pass ends' in st.reason
    assert tr._plan.t_end == t_end
    assert [tr.command(t) for t in (t1, t_end + 10.0)] == held


def test_on_source_watch_judges_every_reading_against_the_tolerance():
    from vla_ephemeris.tracker import OnSourceWatch
    tol = math.radians(30.0 / 3600.0)
    w = OnSourceWatch(tol)
    plan, other = object(), object()
    cmd = (1.0, 0.5)
    assert not w.on_source(plan) and not w.on_source(None)
    # (planned, following, d_az, d_el) -> on source
    table = [((True, True, 0.9, -0.9), True), ((True, True, 1.1, 0.0), False),
             ((True, True, 0.0, -1.1), False), ((False, True, 0.0, 0.0), False),
             ((True, False, 0.0, 0.0), False), ((True, True, math.nan, 0.0), False),
             ((True, True, 0.0, 0.0), True)]
    before = False
    for (planned, following, d_az, d_el), on in table:
        changed = w.observe(plan, planned, following, cmd,
                            (cmd[0] + d_az * tol, cmd[1] + d_el * tol))
        assert w.on_source(plan) is on and changed == (on != before)
        before = on
    # a new plan starts off source until a reading under it is judged
    assert w.on_source(plan) and not w.on_source(other)
    assert w.observe(other, True, True, cmd, cmd) is True      # other was off: now on
    assert w.on_source(other) and not w.on_source(plan)
    assert not w.observe(None, True, True, cmd, cmd) and not w.on_source(None)
    w.observe(plan, True, True, cmd, cmd)
    w.reset()                   # the commands changed (a pointing model): judge again
    assert not w.on_source(plan)
    for bad in (0.0, -tol, math.nan, math.inf):
        with pytest.raises(ValueError):
            OnSourceWatch(bad)


def test_planned_on_source_follows_the_plan_and_a_new_plan_is_a_new_key():
    tr = Tracker()
    t0 = 1.8e9
    assert tr.plan_key is None and not tr.planned_on_source(t0)
    st = tr.set_source(SourceSpec(name='park', frame=FRAME_AZEL, az_rad=0.2, el_rad=0.8),
                       t0, 0.1, 0.7)
    assert st.accepted
    first = tr.plan_key
    assert not tr.planned_on_source(t0 + 1.0)            # still slewing there
    assert tr.planned_on_source(t0 + st.acquisition_time_s + 1.0)    # holding it
    tr.set_source(SourceSpec(name='park2', frame=FRAME_AZEL, az_rad=0.2, el_rad=0.9), t0,
                  0.1, 0.7)
    assert tr.plan_key is not first


def test_hold_axes_puts_the_named_axes_at_rest_and_leaves_the_other():
    from vla_ephemeris.tracker import PointingSample, hold_axes
    s = PointingSample(5.0, 1.0, 0.5, 1e-3, -2e-3, 1e-5, -1e-5)
    assert hold_axes(s, (None, None)) == s
    assert hold_axes(s, (0.9, None)) == PointingSample(5.0, 0.9, 0.5, 0.0, -2e-3, 0.0, -1e-5)
    assert hold_axes(s, (None, 0.4)) == PointingSample(5.0, 1.0, 0.4, 1e-3, 0.0, 1e-5, 0.0)
    assert hold_axes(s, (0.9, 0.4)) == PointingSample(5.0, 0.9, 0.4, 0.0, 0.0, 0.0, 0.0)


def test_a_plan_that_starts_ahead_is_slewing_before_it_not_waiting_for_a_rise():
    tr = Tracker()
    lat = tr.params.site_lat_rad
    up = SourceSpec('up', FRAME_HADEC, ha_rad=-0.3, dec_rad=lat, epoch_unix_s=T0)
    st = tr.set_source(up, T0 + 2.0, 0.0, 0.9)      # planned from 2 s ahead
    assert st.accepted
    early = tr.status(T0)
    assert early.state == STATE_SLEWING and 'rise' not in early.reason
    # a source that is down is waiting for its rise, whenever its plan starts
    down = SourceSpec('down', FRAME_HADEC, ha_rad=math.pi, dec_rad=-0.2, epoch_unix_s=T0)
    st = tr.set_source(down, T0 + 2.0, 0.0, 0.9)
    assert st.accepted and tr.status(T0 + 3.0).state == STATE_UNREACHABLE
    assert 'waiting for rise' in tr.status(T0 + 3.0).reason


def test_a_status_moved_later_moves_its_relative_times():
    from vla_ephemeris.tracker import TrackStatus
    st = TrackStatus(100.0, acquisition_time_s=3.0, time_to_set_s=50.0, keyhole_start_s=20.0,
                     keyhole_end_s=30.0)
    m = st.moved_to(105.0)
    assert (m.stamp_unix_s, m.acquisition_time_s, m.time_to_set_s, m.keyhole_start_s,
            m.keyhole_end_s) == (105.0, 0.0, 45.0, 15.0, 25.0)
    assert math.isinf(TrackStatus(0.0).moved_to(1.0).time_to_set_s)
    assert math.isnan(TrackStatus(0.0).moved_to(1.0).keyhole_start_s)
    with pytest.raises(ValueError):
        st.moved_to(99.0)
