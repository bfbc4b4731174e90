"""Message stamps as seconds: one conversion for every node, the time between two samples
of a stream stamped on another clock (``sample_interval``), and a report's sampling time
on the receiver's own time line (``sampled_on_receipt_timeline``)."""

import math


def stamp_s(stamp) -> float:
    """[s] of a builtin_interfaces/Time (``header.stamp``)."""
    return stamp.sec + 1e-9 * stamp.nanosec


def stamp_ns(stamp) -> int:
    """[ns] of a builtin_interfaces/Time, exact (for comparing stamps with each other)."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


# [s] how far a sensor stream's stamps may run ahead of their receipts between two samples:
# latency varies (a sample delayed, the next on time, or one lost between them); a step of
# the stamps' clock forward (NTP or PTP setting the system clock: ntpd steps at 128 ms) is
# more
STAMP_AHEAD_TOLERANCE_S = 0.05


def sample_interval(stamp_dt_s: float, receipt_dt_s: float, nominal_s: float,
                    tolerance_s: float = STAMP_AHEAD_TOLERANCE_S) -> float:
    """[s] the time between two samples of a stream stamped on another node's clock: the
    stamps' interval ``stamp_dt_s``, unless it is not positive (their clock stepped back) or
    runs ahead of the receipts' interval ``receipt_dt_s`` (on the receiver's steady clock)
    by more than ``tolerance_s`` (it stepped forward): then ``nominal_s``, the stream's
    period. A stamp interval behind the receipts' (a gap, a stalled sender) is kept.

    The sender's stamps follow its system clock, which NTP or PTP may set; the time between
    two samples did not change with it. A loop or a check timed by the raw interval took a
    step as elapsed time: a servo sample integrating the step (the reference lurching by
    rate x step), a tach integral over the step against 20 ms of encoder travel."""
    if not stamp_dt_s > 0.0 or stamp_dt_s > receipt_dt_s + tolerance_s:
        return nominal_s
    return stamp_dt_s


def sampled_on_receipt_timeline(stamped_s: float, ros_now_s: float, receipt_s: float) -> float:
    """[s] when a report stamped ``stamped_s`` on the ROS clock was sampled, on the time line
    of its receipt ``receipt_s`` (the receiver's steady clock live): its age at receipt
    (``ros_now_s`` minus the stamp) before the receipt. A stamp ahead of ``ros_now_s``
    (another host's clock a little ahead) counts as the receipt; NaN for an unset (zero)
    stamp.

    A report's age is judged once, at its receipt, so a later step of the system clock is
    no age (a step forward made every report stale at once, a step back made them "heard
    in the future"), while a backlog taken late (a stalled receiver) is as old as its
    stamps say."""
    if not stamped_s > 0.0:
        return math.nan
    return receipt_s - max(ros_now_s - stamped_s, 0.0)
