"""The live plant's two clocks: its physics on the steady clock, its stamps on the ROS clock.

Pure core (no rclpy). The emulated antenna moves whatever the host's clock says, so the
live plant steps its physics by the steady (monotonic) clock and ages the drive's commands
on it too; only the stamps of what it publishes are on the ROS clock (the system clock),
which every other node compares them with. Between the two runs a fixed offset, so the
stamps stay on the internal-step grid (whole steps apart, what the GREE's cached
discretisations need). A change of the offset by more than ``CLOCK_STEP_S`` is a step of
the system clock (NTP or PTP setting it): the offset follows it, so the stamps step as the
clock did, and the physics does not. Before this the plant stepped its physics by the
system clock: a step back froze the antenna for the step's length (its stamps repeated, the
drive watchdog tripped on the answers to them), a step forward skipped physics.
"""

import math

# [s] the two clocks drifting apart slowly (NTP slews at most 500 ppm, 1 ms in 2 s) move the
# offset in steps of this much; more at once is a step of the system clock
CLOCK_STEP_S = 0.002
# [s] the ROS clock is judged only when read between two steady reads this close: a thread
# switch, a collection or the hypervisor between the reads is no step of the clock
READ_WINDOW_S = 0.0005


class LiveTimebase:
    """Physics time on the steady clock, mapped to stamps on the ROS clock.

    Parameters
    ----------
    steady_s, ros_s : float
        [s] the two clocks read together at physics time 0.
    """

    def __init__(self, steady_s: float, ros_s: float):
        """Start with physics time 0 at ``steady_s`` and the offset between the clocks."""
        for name, v in (('steady_s', steady_s), ('ros_s', ros_s)):
            if not math.isfinite(v):
                raise ValueError(f'{name} = {v!r}: must be finite')
        self.origin_steady_s = float(steady_s)
        self.offset_s = float(ros_s) - float(steady_s)

    def behind_s(self, steady_s: float, physics_s: float) -> float:
        """How far physics time ``physics_s`` [s] lags the steady clock's ``steady_s``."""
        return steady_s - self.origin_steady_s - physics_s

    def skip(self, seconds: float) -> None:
        """Physics skipped ``seconds`` [s] of steady time (a long stall): move the origin."""
        self.origin_steady_s += seconds

    def observe(self, steady_before_s: float, ros_s: float, steady_after_s: float) -> float:
        """Compare the ROS clock ``ros_s`` with the steady clock read just before and just
        after it [s]; on a change of their offset beyond ``CLOCK_STEP_S`` follow it and
        return it [s] (0.0 otherwise, or when the steady reads are more than
        ``READ_WINDOW_S`` apart: the reading is not judged)."""
        if not 0.0 <= steady_after_s - steady_before_s <= READ_WINDOW_S:
            return 0.0
        change = (ros_s - 0.5 * (steady_before_s + steady_after_s)) - self.offset_s
        if not math.isfinite(change) or abs(change) <= CLOCK_STEP_S:
            return 0.0
        self.offset_s += change
        return change

    def stamp_s(self, physics_s: float) -> float:
        """The ROS-clock stamp [s] of the state at physics time ``physics_s`` [s]."""
        # the constant first, as the stamps were before (ROS origin + physics time)
        return (self.origin_steady_s + self.offset_s) + physics_s
