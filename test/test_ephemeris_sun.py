"""Sun avoidance (vla_ephemeris.sun, issue 12 item 4): the Sun's place against an
independent formula, and the tracker's refusals and warnings around it."""

import datetime
import math

import erfa
import numpy as np
import pytest

from vla_ephemeris.astrometry import Site
from vla_ephemeris.sun import separation_from_sun, sun_azel
from vla_ephemeris.tracker import FRAME_AZEL, FRAME_HADEC, SourceSpec, Tracker, TrackerParams
from vla_ephemeris.wrap import Branch, sky_direction

DEG = math.pi / 180.0
# 2026-03-20 16:00 UTC: the Sun at the VLA near az 116 deg, el 33 deg (morning, south-east)
T0 = datetime.datetime(2026, 3, 20, 16, 0, tzinfo=datetime.timezone.utc).timestamp()


def almanac_sun_azel(t_unix_s, lat_rad, lon_rad):
    """The Astronomical Almanac's low-precision Sun (0.01 deg, 1950-2050): apparent RA/Dec
    of date from the mean longitude and anomaly, to az/el through GMST (independent of
    ERFA's ephemeris and frames)."""
    n = t_unix_s / 86400.0 + 2440587.5 - 2451545.0
    mean_lon = math.radians((280.460 + 0.9856474 * n) % 360.0)
    anomaly = math.radians((357.528 + 0.9856003 * n) % 360.0)
    ecl_lon = mean_lon + math.radians(1.915 * math.sin(anomaly) + 0.020 * math.sin(2 * anomaly))
    eps = math.radians(23.439 - 4e-7 * n)
    ra = math.atan2(math.cos(eps) * math.sin(ecl_lon), math.cos(ecl_lon))
    dec = math.asin(math.sin(eps) * math.sin(ecl_lon))
    gmst = math.radians(((18.697374558 + 24.06570982441908 * n) % 24.0) * 15.0)
    ha = gmst + lon_rad - ra
    el = math.asin(math.sin(lat_rad) * math.sin(dec)
                   + math.cos(lat_rad) * math.cos(dec) * math.cos(ha))
    az = math.atan2(-math.cos(dec) * math.sin(ha), math.sin(dec) * math.cos(lat_rad)
                    - math.cos(dec) * math.sin(lat_rad) * math.cos(ha))
    return az % (2 * math.pi), el


@pytest.mark.parametrize('t_unix_s', [T0, T0 + 5 * 3600.0, 1.8e9, 1.70e9 + 123456.0])
def test_the_sun_is_where_the_almanac_puts_it(t_unix_s):
    site = Site()
    az, el = sun_azel(t_unix_s, site)
    az_ref, el_ref = almanac_sun_azel(t_unix_s, site.lat_rad, site.lon_rad)
    # 0.01 deg almanac accuracy + the 9 arcsec solar parallax the almanac's place omits
    assert math.degrees(float(erfa.seps(az[0], el[0], az_ref, el_ref))) < 0.02


def test_over_the_top_looks_the_other_way():
    az, el = sky_direction([0.2, 0.2], [60 * DEG, 120 * DEG])
    assert az[0] == pytest.approx(0.2) and el[0] == pytest.approx(60 * DEG)
    assert az[1] == pytest.approx(0.2 + math.pi) and el[1] == pytest.approx(60 * DEG)
    # the inverse of the branch mapping, up to whole turns
    for branch in (Branch(0, False), Branch(-1, True), Branch(1, True)):
        axes = branch.axes(1.0, 70 * DEG)
        sky_az, sky_el = sky_direction(*axes)
        assert math.remainder(float(sky_az) - 1.0, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
        assert float(sky_el) == pytest.approx(70 * DEG)


def _sun_hadec(t_unix_s):
    az, el = sun_azel(t_unix_s)
    ha, dec = erfa.ae2hd(az[0], el[0], Site().lat_rad)
    return float(ha), float(dec)


def _tracker(radius_deg):
    return Tracker(TrackerParams(sun_avoidance_rad=radius_deg * DEG))


def test_a_source_5_deg_from_the_sun_is_refused_with_its_reason():
    ha, dec = _sun_hadec(T0)
    spec = SourceSpec(name='near_sun', frame=FRAME_HADEC, ha_rad=ha, dec_rad=dec + 5 * DEG,
                      epoch_unix_s=T0)
    tracker = _tracker(10.0)
    st = tracker.set_source(spec, T0, 200 * DEG, 40 * DEG)
    assert not st.accepted
    assert 'the source is 5.0 deg from the Sun (sun_avoidance_deg 10)' in st.reason
    assert tracker.source_name == ''                   # nothing else changed
    # off (0, the default) the same source is tracked; 12 deg away it is tracked at 10
    assert _tracker(0.0).set_source(spec, T0, 200 * DEG, 40 * DEG).accepted
    far = SourceSpec(name='clear', frame=FRAME_HADEC, ha_rad=ha, dec_rad=dec + 12 * DEG,
                     epoch_unix_s=T0)
    # from a start beside it, on the wrap the 12 h track takes (it sets beyond az +270 deg,
    # so the planner follows it on the negative wrap); a slew from the south-west, or a
    # turn of the wrap from +104 deg, would cross the Sun: refused too
    az, el = erfa.hd2ae(ha, dec + 12 * DEG, Site().lat_rad)
    st = _tracker(10.0).set_source(far, T0, float(az) - 2 * math.pi, float(el) + 3 * DEG)
    assert st.accepted, st.reason
    assert 'the slew to it passes' in _tracker(10.0).set_source(
        far, T0, 200 * DEG, 40 * DEG).reason


def test_a_source_setting_with_the_sun_is_refused_for_the_sun():
    # finding (this stop's CI, run at 16:50 local): beside the setting Sun, the source sets
    # too, and the planner's "cannot acquire the source before it sets" came first; the
    # source is now judged against the Sun before any plan, whatever the time of day
    t = T0
    while not (math.degrees(float(sun_azel(t)[1][0])) < 3.0 and sun_azel(t)[0][0] > math.pi):
        t += 300.0
    ha, dec = _sun_hadec(t)
    spec = SourceSpec(name='setting', frame=FRAME_HADEC, ha_rad=ha, dec_rad=dec - 5 * DEG,
                      epoch_unix_s=t)
    st = _tracker(10.0).set_source(spec, t, 250 * DEG, 10 * DEG)
    assert not st.accepted
    assert 'the source is 5.0 deg from the Sun (sun_avoidance_deg 10)' in st.reason, st.reason


def test_a_slew_across_the_sun_is_refused_and_the_track_in_force_stays():
    sun_az, sun_el = (float(x[0]) for x in sun_azel(T0))
    tracker = _tracker(10.0)
    first = SourceSpec(name='first', frame=FRAME_AZEL, az_rad=sun_az - 40 * DEG, el_rad=sun_el)
    assert tracker.set_source(first, T0, sun_az - 40 * DEG, sun_el).accepted
    across = SourceSpec(name='across', frame=FRAME_AZEL, az_rad=sun_az + 40 * DEG,
                        el_rad=sun_el)
    st = tracker.set_source(across, T0 + 1.0, sun_az - 40 * DEG, sun_el)
    assert not st.accepted and 'the slew to it passes' in st.reason, st.reason
    assert tracker.source_name == 'first'
    # where the slew passes closest is where the refusal says: about 0 deg, about 2 min in
    seconds = float(st.reason.split('at +')[1].split(' s')[0])
    assert 60.0 < seconds < 240.0
    assert _tracker(0.0).set_source(across, T0, sun_az - 40 * DEG, sun_el).accepted


def test_a_fixed_position_the_sun_will_reach_is_accepted_with_a_warning():
    # the Sun's place one hour on: clear of it now (about 14 deg), inside 10 deg later
    az1, el1 = (float(x[0]) for x in sun_azel(T0 + 3600.0))
    assert separation_from_sun(T0, az1, el1)[0] > 12 * DEG
    spec = SourceSpec(name='sun_path', frame=FRAME_AZEL, az_rad=az1, el_rad=el1)
    st = _tracker(10.0).set_source(spec, T0, az1, el1)
    assert st.accepted
    hours = float(st.reason.split('within 10 deg of the Sun at +')[1].split(' h')[0])
    assert 0.1 < hours < 1.0
    # the warning stays in the status of the track
    tracker = _tracker(10.0)
    tracker.set_source(spec, T0, az1, el1)
    assert 'of the Sun at +' in tracker.status(T0 + 60.0).reason


def test_the_sun_radius_is_validated():
    with pytest.raises(ValueError, match='sun_avoidance_rad'):
        TrackerParams(sun_avoidance_rad=-0.1)
    with pytest.raises(ValueError, match='sun_avoidance_rad'):
        TrackerParams(sun_avoidance_rad=float('nan'))
    assert np.isfinite(TrackerParams().sun_avoidance_rad)


def test_the_horizon_mask_interpolates_in_azimuth_around_north():
    from vla_ephemeris.horizon import HorizonMask
    mask = HorizonMask.from_degrees([10.0, 20.0, 90.0, 10.0, 350.0, 30.0])
    el = np.degrees(mask.elevation(np.radians([10.0, 50.0, 90.0, 220.0, 350.0, 0.0, -10.0])))
    # linear between 90 (10 deg) and 350 (30 deg): 220 is half way; around north from 350
    # (30) to 10 (20) deg: 0 deg is half way, -10 deg is 350
    assert el == pytest.approx([20.0, 15.0, 10.0, 20.0, 30.0, 25.0, 30.0])
    assert HorizonMask.from_degrees([0.0, 0.0]).points == ()
    for bad in ([10.0], [10.0, 5.0, 5.0, 5.0], [400.0, 5.0], [10.0, 95.0], [10.0, math.nan]):
        with pytest.raises(ValueError, match='horizon mask'):
            HorizonMask.from_degrees(bad)


def test_a_source_is_up_only_above_the_horizon_mask():
    from vla_ephemeris.horizon import HorizonMask
    # a source rising in the east at dec +12 deg: with a 30 deg wall in the east half of the
    # sky the track starts later, where the source clears it
    spec = SourceSpec(name='riser', frame=FRAME_HADEC, ha_rad=-80 * DEG, dec_rad=12 * DEG,
                      epoch_unix_s=T0)
    start = (100 * DEG - 2 * math.pi, 10 * DEG)
    free_tracker = Tracker(TrackerParams())
    free = free_tracker.set_source(spec, T0, *start)
    walled = TrackerParams(horizon_mask=HorizonMask.from_degrees(
        [0.0, 0.0, 1.0, 30.0, 179.0, 30.0, 180.0, 0.0]))
    tracker = Tracker(walled)
    st = tracker.set_source(spec, T0, *start)
    assert free.accepted and st.accepted, (free.reason, st.reason)
    t_up = tracker._plan.t_rise
    sky = tracker._plan.sky.azel(np.array([t_up - 60.0, t_up]))
    assert math.degrees(sky.el_rad[1]) >= 30.0 - 0.1 > math.degrees(sky.el_rad[0])
    assert t_up > free_tracker._plan.t_rise + 600.0
    # a fixed position under the wall is refused, one above it accepted
    low = SourceSpec(name='low', frame=FRAME_AZEL, az_rad=90 * DEG, el_rad=20 * DEG)
    st = Tracker(walled).set_source(low, T0, *start)
    assert not st.accepted and 'below the horizon mask (30.00 deg at az 90.0 deg)' in st.reason
    high = SourceSpec(name='high', frame=FRAME_AZEL, az_rad=270 * DEG, el_rad=20 * DEG)
    assert Tracker(walled).set_source(high, T0, *start).accepted
    # a source that never clears the mask is refused, and the reason names the mask
    never = SourceSpec(name='never', frame=FRAME_HADEC, ha_rad=0.0, dec_rad=12 * DEG,
                       epoch_unix_s=T0)
    everywhere = TrackerParams(horizon_mask=HorizonMask.from_degrees([0.0, 70.0]))
    st = Tracker(everywhere).set_source(never, T0, *start)
    assert not st.accepted and 'horizon mask' in st.reason, st.reason
