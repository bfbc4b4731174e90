"""vla_plant.timebase: the live plant's physics on the steady clock, its stamps on the ROS
clock, and a step of the system clock."""

import pytest

from vla_plant.timebase import CLOCK_STEP_S, LiveTimebase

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
    assert tb.observe(STEADY0 + 2.0, ROS0 + 2.0 * (1 + 500e-6)) == 0.0
    assert tb.stamp_s(2.0) == pytest.approx(ROS0 + 2.0)


@pytest.mark.parametrize('step_s', [-5.0, -0.01, 0.01, 3600.0])
def test_a_step_of_the_system_clock_moves_the_stamps_and_not_the_physics(step_s):
    tb = LiveTimebase(STEADY0, ROS0)
    t = 10.0                                   # physics time now, and 10 s of steady time
    assert tb.observe(STEADY0 + t, ROS0 + t + step_s) == pytest.approx(step_s)
    assert tb.behind_s(STEADY0 + t, t) == 0.0  # nothing to catch up, nothing to skip
    assert tb.stamp_s(t) == pytest.approx(ROS0 + t + step_s)
    assert tb.stamp_s(t + 0.02) - tb.stamp_s(t) == pytest.approx(0.02, abs=1e-6)
    assert tb.observe(STEADY0 + t + 1.0, ROS0 + t + 1.0 + step_s) == 0.0   # once


def test_a_skipped_stall_moves_the_origin_and_the_stamps_with_it():
    tb = LiveTimebase(STEADY0, ROS0)
    tb.skip(1.5)
    assert tb.behind_s(STEADY0 + 2.0, 0.5) == 0.0
    assert tb.stamp_s(0.5) == pytest.approx(ROS0 + 2.0)


def test_bad_readings():
    with pytest.raises(ValueError, match='ros_s'):
        LiveTimebase(STEADY0, float('nan'))
    tb = LiveTimebase(STEADY0, ROS0)
    assert tb.observe(STEADY0, float('nan')) == 0.0 and tb.offset_s == ROS0 - STEADY0
    assert CLOCK_STEP_S < 0.02       # smaller than a sample period
