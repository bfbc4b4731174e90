"""vla_plant.timebase: the live plant's physics on the steady clock, its stamps on the ROS
clock, and a step of the system clock."""

import pytest

from vla_plant.timebase import CLOCK_STEP_S, LiveTimebase, READ_WINDOW_S

STEADY0, ROS0 = 1000.0, 1.7e9


def test_stamps_are_the_ros_clock_at_the_physics_time_on_the_step_grid():
    tb = LiveTimebase(STEADY0, ROS0)
    assert tb.behind_s(STEADY0 + 0.25, 0.2) == pytest.approx(0.05)
    # whole 1 ms steps apart, to well under a microsecond
    stamps = [tb.stamp_s(k * 0.02) for k in range(1000)]
    assert stamps[0] == ROS0
    assert all(abs((b - a) - 0.02) < 1e-6 for a, b in zip(stamps, stamps[1:]))


def test_a_slow_drift_between_the_clocks_moves_nothing():
    tb = LiveTimebase(STEADY0, ROS0)
    # 500 ppm (NTP's largest slew) for 2 s: 1 ms, under CLOCK_STEP_S
    assert tb.observe(STEADY0 + 2.0, ROS0 + 2.0 * (1 + 500e-6), STEADY0 + 2.0) == 0.0
    assert tb.stamp_s(2.0) == pytest.approx(ROS0 + 2.0)


@pytest.mark.parametrize('step_s', [-5.0, -0.01, 0.01, 3600.0])
def test_a_step_of_the_system_clock_moves_the_stamps_and_not_the_physics(step_s):
    tb = LiveTimebase(STEADY0, ROS0)
    t = 10.0                                   # physics time now, and 10 s of steady time
    assert tb.observe(STEADY0 + t, ROS0 + t + step_s, STEADY0 + t) == pytest.approx(step_s)
    assert tb.behind_s(STEADY0 + t, t) == 0.0  # nothing to catch up, nothing to skip
    assert tb.stamp_s(t) == pytest.approx(ROS0 + t + step_s)
    assert tb.stamp_s(t + 0.02) - tb.stamp_s(t) == pytest.approx(0.02, abs=1e-6)
    later = STEADY0 + t + 1.0
    assert tb.observe(later, ROS0 + t + 1.0 + step_s, later) == 0.0   # once


def test_a_skipped_stall_moves_the_origin_and_the_stamps_with_it():
    tb = LiveTimebase(STEADY0, ROS0)
    tb.skip(1.5)
    assert tb.behind_s(STEADY0 + 2.0, 0.5) == 0.0
    assert tb.stamp_s(0.5) == pytest.approx(ROS0 + 2.0)


def test_bad_readings():
    with pytest.raises(ValueError, match='ros_s'):
        LiveTimebase(STEADY0, float('nan'))
    tb = LiveTimebase(STEADY0, ROS0)
    assert tb.observe(STEADY0, float('nan'), STEADY0) == 0.0 and tb.offset_s == ROS0 - STEADY0
    assert CLOCK_STEP_S < 0.02       # smaller than a sample period


def test_a_delay_between_the_reads_is_no_step():
    # review finding: a thread switch of 5 ms between the steady and the ROS read moved the
    # offset by 5 ms and back on the next tick (stamps 25 and 15 ms apart, two warnings)
    tb = LiveTimebase(STEADY0, ROS0)
    t = 10.0
    # the ROS clock read 5 ms after the first steady read, the second steady read after it
    assert tb.observe(STEADY0 + t, ROS0 + t + 0.005, STEADY0 + t + 0.0051) == 0.0
    assert tb.offset_s == ROS0 - STEADY0
    # read within the window, the reading is judged against the window's middle
    half = 0.4 * READ_WINDOW_S
    assert tb.observe(STEADY0 + t, ROS0 + t + half, STEADY0 + t + 2 * half) == 0.0
    assert tb.observe(STEADY0 + t, ROS0 + t - 1.0 + half,
                      STEADY0 + t + 2 * half) == pytest.approx(-1.0)
