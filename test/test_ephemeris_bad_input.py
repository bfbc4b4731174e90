"""Bad input at the ephemeris edge (issue: safety, bad input): stamps are times, names
are required; each refusal says why and leaves the track in force unchanged."""

import math

import pytest
from builtin_interfaces.msg import Time
from vla_interfaces.msg import Source

from vla_ephemeris.ephemeris_node import spec_from_msg
from vla_ephemeris.tracker import FRAME_HADEC, SourceSpec, Tracker

T0 = 1.8e9
LAT = math.radians(34.0784)


def _msg(sec=0, nanosec=0, name='src'):
    m = Source(name=name, frame=FRAME_HADEC, ha_rad=-0.3, dec_rad=LAT)
    m.header.stamp = Time(sec=sec, nanosec=nanosec)
    return m


def test_only_the_zero_stamp_means_now():
    assert spec_from_msg(_msg(), T0).epoch_unix_s == T0
    assert spec_from_msg(_msg(sec=0, nanosec=5), T0).epoch_unix_s == pytest.approx(5e-9)
    assert spec_from_msg(_msg(sec=int(T0) - 60), T0).epoch_unix_s == T0 - 60


@pytest.mark.parametrize('sec,word', [
    (-2 ** 31, 'more than a day'),           # a far-future stamp wrapped into int32
    (-1, 'more than a day'),
    (int(T0) + 2 * 86400, 'more than a day'),
], ids=['wrapped', 'negative', 'two-days-ahead'])
def test_a_stamp_that_is_no_time_near_now_is_refused(sec, word):
    tracker = Tracker()
    good = tracker.set_source(spec_from_msg(_msg(), T0), T0, 0.5, 0.8)
    assert good.accepted
    st = tracker.set_source(spec_from_msg(_msg(sec=sec, name='bad'), T0), T0, 0.5, 0.8)
    assert not st.accepted and word in st.reason
    assert tracker.source_name == 'src'             # the track in force goes on


@pytest.mark.parametrize('name', ['', '   ', '\t'])
def test_a_source_needs_a_name(name):
    tracker = Tracker()
    st = tracker.set_source(SourceSpec(name, FRAME_HADEC, ha_rad=-0.3, dec_rad=LAT), T0,
                            0.5, 0.8)
    assert not st.accepted and 'needs a name' in st.reason


@pytest.mark.parametrize('name, word', [
    ('x' * 5_000_000, 'at most 64'), ('x' * 65, 'at most 64'),
    ('\x00\n\x1b[31mred', 'control characters'), ('3C286\n', 'control characters')])
def test_a_huge_or_unprintable_name_is_refused_and_shown_short(name, word):
    # review finding: a 5 MB name was taken (into every 20 Hz pointing command) and logged
    from vla_ephemeris.tracker import SOURCE_NAME_MAX_CHARS

    tracker = Tracker()
    assert tracker.set_source(spec_from_msg(_msg(), T0), T0, 0.5, 0.8).accepted
    st = tracker.set_source(SourceSpec(name, FRAME_HADEC, ha_rad=-0.3, dec_rad=LAT), T0,
                            0.5, 0.8)
    assert not st.accepted and word in st.reason
    assert len(st.name) <= SOURCE_NAME_MAX_CHARS and st.name.isprintable()
    assert len(st.reason) < 300
    assert tracker.source_name == 'src'             # the track in force goes on


@pytest.mark.parametrize('name', ['3C286', 'J1331+3030', 'PKS B1934-638', 'x' * 64, 'Sgr A*'])
def test_a_catalogue_name_is_taken_as_it_is(name):
    st = Tracker().set_source(SourceSpec(name, FRAME_HADEC, ha_rad=-0.3, dec_rad=LAT), T0,
                              0.5, 0.8)
    assert st.accepted and st.name == name
