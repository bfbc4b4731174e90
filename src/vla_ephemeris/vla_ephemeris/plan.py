"""A planned track: what each axis does when, and what the status reports of it.

Pure core (no rclpy, no clock). A :class:`TrackPlan` holds, per axis, a time-ordered list
of pieces: constant-acceleration phases (slews, stops, holds: vla_ephemeris.slew.Phase)
and :class:`FollowPiece` stretches where the axis follows the sky track on a branch. The
planner (vla_ephemeris.planner) builds it; :meth:`TrackPlan.evaluate` gives the commanded
state at any times; the tracker reports its records (branches, keyhole windows, gaps).
"""

import math
from dataclasses import dataclass, field
from typing import List, NamedTuple, Optional, Tuple

import numpy as np

from .sky_track import take_state
from .slew import Phase
from .source import SourceSpec
from .wrap import Branch, stop_point


@dataclass(frozen=True)
class TravelLimits:
    """The envelope a plan stays in: travel with its margin, rate and acceleration limits
    per axis (SI: rad, rad/s, rad/s^2)."""

    az_lo: float
    az_hi: float
    el_lo: float
    el_hi: float
    az_v_max: float
    el_v_max: float
    az_a_max: float
    el_a_max: float

    def travel(self, axis: int) -> Tuple[float, float]:
        """(lower, upper) [rad] of ``axis`` (0 az, 1 el)."""
        return (self.az_lo, self.az_hi) if axis == 0 else (self.el_lo, self.el_hi)

    def rate_accel(self, axis: int) -> Tuple[float, float]:
        """(v_max [rad/s], a_max [rad/s^2]) of ``axis`` (0 az, 1 el)."""
        return (self.az_v_max, self.az_a_max) if axis == 0 else (self.el_v_max, self.el_a_max)


@dataclass(frozen=True)
class FollowPiece:
    """A stretch where the axis follows the sky track on a branch."""

    t0_s: float
    t1_s: float
    branch: Branch
    axis: int        # 0 az, 1 el


class SegmentBranch(NamedTuple):
    """The branch a followed segment of the track is on (for the status)."""

    t0_s: float      # [s] first sample of the segment
    t1_s: float      # [s] last sample
    branch: Branch
    turns: int       # SourceSpec azimuth turns: commanded az = sky az + 2 pi turns (+ pi)


class KeyholeWindow(NamedTuple):
    """A stretch of the track the axes cannot follow (zenith keyhole) [s]."""

    t0_s: float
    t1_s: float


class Gap(NamedTuple):
    """Off source between two followed segments."""

    t_end_s: float    # [s] the earlier segment's last sample
    t_start_s: float  # [s] the later segment's first sample
    kind: str         # 'keyhole' or 'unwind' (the cable wrap, at the az travel limit)


@dataclass
class TrackPlan:
    """A planned track (see the module docstring)."""

    spec: SourceSpec
    sky: object                       # SkyTrack, or None for a fixed position
    pieces: list                      # [az pieces, el pieces], each sorted by t0_s
    t_rise: float                     # [s] the track may start (sky above the limit)
    t_acquired: float                 # [s] both axes on the first segment (or at rest)
    t_end: float                      # [s] last followed instant
    windows: List[KeyholeWindow] = field(default_factory=list)
    branches: List[SegmentBranch] = field(default_factory=list)
    note: str = ''
    gaps: List[Gap] = field(default_factory=list)
    is_stop: bool = False             # a stop (brake to rest, hold): no source to re-plan
    starts: list = field(default_factory=list)    # per axis: np.array of piece start times

    def __post_init__(self):
        """Index the pieces by start time."""
        self.starts = [np.array([q.t0_s for q in ax]) for ax in self.pieces]

    def piece(self, axis: int, t: float):
        """The piece of ``axis`` in force at ``t`` [s]."""
        i = int(np.searchsorted(self.starts[axis], t, side='right')) - 1
        return self.pieces[axis][max(i, 0)]

    def segment_branch(self, t: float) -> Optional[SegmentBranch]:
        """The branch of the segment in force at ``t`` [s] (the last one after the track;
        None without any)."""
        found = None
        for seg in self.branches:
            found = seg
            if t <= seg.t1_s:
                break
        return found

    def evaluate(self, ts: np.ndarray) -> np.ndarray:
        """The planned (position, rate, acceleration) x (az, el) at the times ``ts`` [s]:
        an array (3, 2, len(ts)), one sky evaluation for all of them. Before or after a
        phase the axis holds its end (rate and acceleration 0)."""
        out = np.zeros((3, 2, ts.size))
        idx = []
        need = np.zeros(ts.size, dtype=bool)
        for ax in (0, 1):
            i = np.maximum(np.searchsorted(self.starts[ax], ts, side='right') - 1, 0)
            idx.append(i)
            for j in np.unique(i):
                if isinstance(self.pieces[ax][j], FollowPiece):
                    need |= i == j
        sky = {}
        if need.any():
            tt = ts[need]
            s = self.sky.azel(tt)
            sky = {'s': s, 'az': self.sky.unwrapped_az(tt, s.az_rad),
                   'pos': np.cumsum(need) - 1}
        for ax in (0, 1):
            i = idx[ax]
            for j in np.unique(i):
                m = i == j
                q = self.pieces[ax][j]
                if isinstance(q, FollowPiece):
                    k = sky['pos'][m]
                    out[:, ax, m] = self.sky.on_branch(take_state(sky['s'], k), sky['az'][k],
                                                       q.branch)[ax]
                else:
                    tq = ts[m]
                    p, v, a = q.state(np.clip(tq, q.t0_s, q.t1_s))
                    outside = (tq < q.t0_s) | (tq > q.t1_s)   # hold before/after a piece
                    out[:, ax, m] = (p, np.where(outside, 0.0, v), np.where(outside, 0.0, a))
        return out


def stop_pieces(t_s: float, p_rad: float, v_rad_s: float, a_max_rad_s2: float) -> list:
    """Brake from (p, v) at ``t_s`` at full deceleration, then hold: the pieces."""
    out = []
    if v_rad_s != 0.0:
        dur = abs(v_rad_s) / a_max_rad_s2
        out.append(Phase(t_s, dur, p_rad, v_rad_s, -math.copysign(a_max_rad_s2, v_rad_s)))
        p_rad, t_s = float(stop_point(p_rad, v_rad_s, a_max_rad_s2)), t_s + dur
    out.append(Phase(t_s, math.inf, p_rad, 0.0, 0.0))
    return out
