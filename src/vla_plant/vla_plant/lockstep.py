"""One simulated clock for every plant of a domain: advance when all have answered.

Pure core (no rclpy, no clock): the sim_clock node passes the wall time in. Each tick of
simulated time t is published on /clock; every participating plant steps to t, publishes
its sensors, waits for its servos' drive commands stamped at t and answers "ready at t".
The clock moves to t + period when every participant has answered t, or when
``timeout_s`` of wall time has passed (a dead or frozen plant must not stop the others; the
late ones are reported), and, with ``max_real_time_factor`` > 0, no faster than that many
simulated seconds per wall second.
"""

import math
from typing import Dict, Iterable, List, Optional


class LockstepClock:
    """The lockstep clock's state (see the module docstring).

    Parameters
    ----------
    participants : iterable of str
        Names of the plants that answer each tick (fully qualified node names).
    period_s : float
        [s] simulated time per tick (the plants' sensor period).
    start_s : float
        [s] simulated time of the first tick (Unix epoch of the run).
    timeout_s : float
        [s] wall time to wait for late participants before advancing without them.
    max_real_time_factor : float
        Simulated s per wall s at most (0: as fast as the participants answer).
    """

    def __init__(self, participants: Iterable[str], period_s: float, start_s: float,
                 timeout_s: float = 5.0, max_real_time_factor: float = 0.0):
        """Build at ``start_s``; nothing published yet."""
        self.participants = tuple(participants)
        if not self.participants:
            raise ValueError('participants must name at least one plant')
        for name, v, lo in (('period_s', period_s, 1e-6), ('timeout_s', timeout_s, 0.0),
                            ('max_real_time_factor', max_real_time_factor, 0.0)):
            if not (math.isfinite(v) and v >= lo):
                raise ValueError(f'{name} = {v!r} must be finite and >= {lo}')
        if not math.isfinite(start_s):
            raise ValueError(f'start_s = {start_s!r} must be finite')
        self.period_s = float(period_s)
        self.timeout_s = float(timeout_s)
        self.max_real_time_factor = float(max_real_time_factor)
        self._start_s = float(start_s)
        self._k = 0
        self._answered: Dict[str, float] = {}
        self._published_wall: Optional[float] = None
        self._wall0: Optional[float] = None
        self.late: List[str] = []

    @property
    def t_s(self) -> float:
        """[s] the present tick's simulated time."""
        return self._start_s + self._k * self.period_s

    def published(self, wall_s: float) -> None:
        """Note that the present tick went out at ``wall_s`` [s]."""
        if self._wall0 is None:
            self._wall0 = wall_s
        if self._published_wall is None:
            self._published_wall = wall_s

    def answer(self, name: str, t_s: float) -> None:
        """Record that ``name`` is ready at ``t_s`` [s] (unknown names are ignored)."""
        if name in self.participants:
            self._answered[name] = max(t_s, self._answered.get(name, -math.inf))

    def missing(self) -> List[str]:
        """Participants that have not answered the present tick."""
        t = self.t_s - 1e-9
        return [n for n in self.participants if self._answered.get(n, -math.inf) < t]

    def due(self, wall_s: float) -> bool:
        """True when the clock may advance at ``wall_s`` [s] (all answered, or time-out)."""
        if self._published_wall is None:
            return False
        if self.max_real_time_factor > 0.0 and (
                (self._k + 1) * self.period_s
                > (wall_s - self._wall0) * self.max_real_time_factor):
            return False
        if not self.missing():
            return True
        return wall_s - self._published_wall >= self.timeout_s

    def advance(self) -> float:
        """Move to the next tick; return its simulated time [s] (``late``: who was missing)."""
        self.late = self.missing()
        self._k += 1
        self._published_wall = None
        return self.t_s
