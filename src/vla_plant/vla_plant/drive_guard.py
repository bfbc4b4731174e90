"""The drive's own watchdogs: its commands and the supervisor's enable, judged by their age.

Pure core (no rclpy): the plant node and the safety fuzz run it. An axis whose drive
commands are older than ``watchdog_timeout_s`` while a sensor sample it was given has gone
unanswered is fail-safe (``AntennaPlant.set_command_lost``); an axis the supervisor's
interlock chain does not enable, or whose enable is older than ``enable_timeout_s``, has its
drive power removed and the brakes set (``AntennaPlant.set_drive_inhibit``), whatever its
commands say.

The command watchdog counts in the drive's exchange cycles, as a fieldbus drive's does: the
servo answers each sensor sample with a command stamped with that sample
(DriveCommand.header.stamp), and it is late only once a later sample is out as well. A
silent servo trips it ``watchdog_timeout_s`` after its last command, as a plain age would;
a drive that itself stood still (the emulating process stopped: measured here, the
hypervisor takes a vCPU away for 100 ms at a time) gave its servo nothing to answer, and
blames it for nothing when it resumes.
"""

import collections
import math
from typing import List, Optional

AXES = ('az', 'el')
WATCHDOG_TIMEOUT_S = 0.1     # [s] default drive-command age that makes an axis fail-safe
ENABLE_TIMEOUT_S = 0.3       # [s] default enable age: a silent supervisor (3 x its 10 Hz)
RECENT_SAMPLES = 64           # samples out remembered across a backward step (1.3 s at 50 Hz)
# the words of the drive watchdog's trip (the log line tools such as bench_graph count)
COMMANDS_LOST_TEXT = 'drive commands older than'


class DriveGuard:
    """Ages of the drive commands and of the enable, applied to an ``AntennaPlant``.

    Parameters
    ----------
    watchdog_timeout_s : float
        [s] drive-command age that makes an axis fail-safe.
    enable_timeout_s : float
        [s] enable age that removes drive power (a silent supervisor).
    """

    def __init__(self, watchdog_timeout_s: float = WATCHDOG_TIMEOUT_S,
                 enable_timeout_s: float = ENABLE_TIMEOUT_S):
        """Build with no command and no enable heard (every axis inhibited)."""
        self.watchdog_timeout_s = watchdog_timeout_s
        self.enable_timeout_s = enable_timeout_s
        self._command_t = {a: -math.inf for a in AXES}
        self._answered = {a: None for a in AXES}   # stamp of the newest sample answered
        self._out = (None, None)                   # stamps of the two newest samples out
        self._recent = collections.deque(maxlen=RECENT_SAMPLES)   # stamps of samples out
        self._pre_step = frozenset()    # samples out before a backward step of the clock
        self._enable: Optional[tuple] = None    # (t [s], wall [s] or None, eoff, az, el)

    def published(self, stamp_ns: int) -> None:
        """A sensor sample of both axes went out, stamped ``stamp_ns`` [ns] (the stamp its
        answer carries back)."""
        stamp, newest = int(stamp_ns), self._out[1]
        if newest is not None and stamp < newest:
            # the clock stepped back: answers to the samples before the step say nothing
            # of the ones after it (else none of these would count as unanswered), and a
            # late or stuck answer to one of them is no sign of life (it is stamped ahead
            # of every sample out, as a commander on another clock is)
            self._answered = {a: None for a in AXES}
            self._pre_step = frozenset(self._recent)
            self._recent.clear()
            self._out = (None, stamp)
        else:
            self._out = (newest, stamp)
        self._recent.append(stamp)

    def command(self, axis: str, t_s: float, answers_ns: Optional[int] = None) -> None:
        """A drive command for ``axis`` arrived at ``t_s`` [s] (plant time), answering the
        sample stamped ``answers_ns`` [ns] (None: the newest sample out, for callers that
        step in lockstep).

        An answer to a sample out newer than the last one answered is credited to it and
        restarts the command age. A stamp later than every sample out (a commander on
        another clock, or stamping the present time) restarts the age but answers no
        sample; a repeat of a stamp already answered (a stuck servo: its sign of life does
        not advance) does neither, nor does, after a backward step of the clock, an answer
        to a sample out before the step. Before any sample is out the arrival is all there
        is to judge.
        """
        newest = self._out[1]
        a = newest if answers_ns is None or newest is None else int(answers_ns)
        if newest is None or a > newest:
            if a not in self._pre_step:
                self._command_t[axis] = t_s
            return
        if self._answered[axis] is None or a > self._answered[axis]:
            self._answered[axis] = a
            self._command_t[axis] = t_s

    def _unanswered(self, axis: str) -> bool:
        """Whether a sample older than the newest one out has no answer (or no sample
        has ever been answered)."""
        before, answered = self._out[0], self._answered[axis]
        return answered is None or (before is not None and answered < before)

    def enable(self, t_s: float, emergency_off: bool, az_enabled: bool, el_enabled: bool,
               wall_s: Optional[float] = None) -> None:
        """The supervisor's enable arrived at ``t_s`` [s] (plant time; ``wall_s``: the wall
        clock then, in sim time)."""
        self._enable = (t_s, wall_s, bool(emergency_off), bool(az_enabled), bool(el_enabled))

    def enable_fresh(self, now_s: float, wall_s: Optional[float] = None) -> bool:
        """Whether the last enable is recent. In sim time (``wall_s`` given) the supervisor
        runs outside the lockstep: its enable is stale only when old in simulated and in
        wall time (a dead supervisor is both; one a little behind a fast simulation is
        not)."""
        e = self._enable
        if e is None:
            return False
        if now_s - e[0] <= self.enable_timeout_s:
            return True
        return wall_s is not None and e[1] is not None and \
            wall_s - e[1] <= self.enable_timeout_s

    def apply(self, plant, now_s: float, wall_s: Optional[float] = None) -> List[str]:
        """Set the plant's inhibit and command-lost inputs for ``now_s`` [s]; return what
        newly tripped, in words (a silent supervisor first: an error, not a warning)."""
        events = []
        fresh = self.enable_fresh(now_s, wall_s)
        e = self._enable
        for i, axis in enumerate(AXES):
            # a command later than now: the clock stepped back; its age starts now
            self._command_t[axis] = min(self._command_t[axis], now_s)
            enabled = fresh and not e[2] and e[3 + i]
            if not fresh and e is not None and not plant.drive_inhibited(axis):
                events.append(f'{axis}: no drive_enable from the supervisor for more than '
                              f'{self.enable_timeout_s:.2f} s: drive power off, brakes set')
            plant.set_drive_inhibit(axis, not enabled)
            lost = (now_s - self._command_t[axis] > self.watchdog_timeout_s
                    and self._unanswered(axis))
            if lost and not plant.command_lost(axis):
                events.append(f'{axis} {COMMANDS_LOST_TEXT} '
                              f'{self.watchdog_timeout_s:.3f} s: brakes set')
            plant.set_command_lost(axis, lost)
        return events
