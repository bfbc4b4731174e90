"""Sun avoidance (vla_ephemeris.sun, issue 12 item 4): the Sun's place against an
independent formula, and the tracker's refusals and warnings around it."""

import datetime
import math

import erfa
import numpy as np
import pytest

from vla_ephemeris.astrometry import Site
from vla_ephemeris.sun import separation_from_sun, sky_direction, sun_azel
from vla_ephemeris.tracker import FRAME_AZEL, FRAME_HADEC, SourceSpec, Tracker, TrackerParams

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
