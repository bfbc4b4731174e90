"""The time between two samples of a stream stamped on another clock
(vla_common.stamps.sample_interval), and a report's sampling time on the receiver's time
line (sampled_on_receipt_timeline), against tables."""

import math

import pytest

from vla_common.stamps import (STAMP_AHEAD_TOLERANCE_S, sample_interval,
                               sampled_on_receipt_timeline)

P = 0.02
TOL = STAMP_AHEAD_TOLERANCE_S


@pytest.mark.parametrize('stamp_dt, receipt_dt, expected', [
    (P, P, P),                       # steady
    (P, 0.0001, P),                  # a backlog taken at once: the stamps tell
    (2 * P, 0.0001, 2 * P),          # ... with a sample lost between (within the tolerance)
    (4 * P, 0.0001, P),              # ... three lost: taken for a step (one period)
    (P, 0.15, P),                    # the receiver stalled
    (0.12, 0.12, 0.12),              # the sender stalled and caught up
    (P + 2.0, P, P),                 # the stamps' clock stepped 2 s forward
    (P + 0.13, P, P),                # ntpd's smallest step
    (P + TOL, P, P + TOL),           # at the tolerance: kept
    (P - 30.0, P, P),                # stepped back
    (0.0, P, P),                     # a repeated stamp
])
def test_the_stamps_interval_unless_their_clock_stepped(stamp_dt, receipt_dt, expected):
    assert sample_interval(stamp_dt, receipt_dt, P) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize('stamp, ros_now, receipt, expected', [
    (1000.0, 1000.2, 50.0, 49.8),          # 0.2 s old at its receipt
    (1000.0, 1060.0, 50.0, -10.0),         # a backlog taken a minute late: a minute old
    (1000.3, 1000.2, 50.0, 50.0),          # a stamp a little ahead: at the receipt
    (1000.0, 900.2, 50.0, 50.0),           # the clock stepped back past it: at the receipt
    (0.0, 1000.2, 50.0, math.nan),         # unset
])
def test_a_report_is_as_old_at_its_receipt_as_its_stamp_says(stamp, ros_now, receipt, expected):
    got = sampled_on_receipt_timeline(stamp, ros_now, receipt)
    assert got == pytest.approx(expected, abs=1e-9, nan_ok=True)
