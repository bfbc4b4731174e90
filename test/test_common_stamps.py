"""The time between two samples of a stream stamped on another clock
(vla_common.stamps.sample_interval), against a table."""

import pytest

from vla_common.stamps import STAMP_AHEAD_TOLERANCE_S, sample_interval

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
