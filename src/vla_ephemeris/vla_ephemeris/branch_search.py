"""The branch of each followed segment of a track (cable wrap, over the top).

Pure core (no rclpy, no clock). A track's followable segments (between zenith keyholes)
each need a branch (vla_ephemeris.wrap) that keeps the whole segment, and the stop after
it, inside travel. :func:`choose_branches` takes the first segment's branch as given and
picks the later ones greedily by the shortest slew from the end of the previous segment
(switching over the top through a keyhole turns the ~180 deg azimuth swing into a small
move); a segment no branch holds inside travel is split where the axis can still stop (a
cable-wrap unwind) or cut.
"""

from typing import List, NamedTuple, Tuple

import numpy as np

from .plan import TravelLimits
from .slew import rest_to_rest_time
from .wrap import Branch, candidate_branches, stop_point


class BranchChoice(NamedTuple):
    """A branch for each segment, and what the choice costs and covers."""

    segments: List[Tuple[int, int]]   # plan-grid index ranges [i0, i1), split at limits
    branches: List[Branch]            # one per segment
    ends: List[str]                   # what ends segment i: 'keyhole' or 'unwind'
    notes: List[str]                  # what was cut, in words
    cost_s: float                     # total rest-to-rest slew time (acquisition + moves)
    covered: int                      # plan-grid samples followed


def safe_length(az, el, vaz, vel, limits: TravelLimits) -> int:
    """Largest m: samples [0, m) inside travel and the stop after sample m-1 inside."""
    lim = limits
    inside = (az >= lim.az_lo) & (az <= lim.az_hi) & (el >= lim.el_lo) & (el <= lim.el_hi)
    bad = np.flatnonzero(~inside)
    m = int(bad[0]) if bad.size else len(az)
    sa = stop_point(az[:m], vaz[:m], lim.az_a_max)
    se = stop_point(el[:m], vel[:m], lim.el_a_max)
    ok = (sa >= lim.az_lo) & (sa <= lim.az_hi) & (se >= lim.el_lo) & (se <= lim.el_hi)
    good = np.flatnonzero(ok)
    return int(good[-1]) + 1 if good.size else 0


def choose_branches(sky, segs, start, first: Branch, limits: TravelLimits,
                    params) -> BranchChoice:
    """Greedy branch choice per segment after ``first``; split at travel limits.

    ``sky``: the SkyTrack (its plan grid); ``segs``: followable index ranges; ``start``:
    ((az, az rate), (el, el rate)) now; ``params``: TrackerParams (over the top, unwind,
    plan step).
    """
    p = params
    st = sky.state
    chosen, kinds, notes = [], [], []   # kinds[i]: what ends segment i
    prev = (start[0][0], start[1][0])
    total, si = 0.0, 0
    while si < len(segs):
        a, b = segs[si]
        best = None
        for br in ([first] if si == 0 else candidate_branches(p.allow_over_the_top)):
            az_ax, el_ax = br.axes(sky.az_unwrapped[a:b], st.el_rad[a:b])
            sgn = -1.0 if br.over_the_top else 1.0
            m = safe_length(az_ax, el_ax, st.az_rate_rad_s[a:b], sgn * st.el_rate_rad_s[a:b],
                            limits)
            cost = max(rest_to_rest_time(az_ax[0] - prev[0], *limits.rate_accel(0)),
                       rest_to_rest_time(el_ax[0] - prev[1], *limits.rate_accel(1)))
            key = (-int(m == b - a), -m, cost)
            if best is None or key < best[0]:
                best = (key, br, m, az_ax, el_ax, cost)
        key, br, m, az_ax, el_ax, cost = best
        if m < 2:
            segs = segs[:si]
            notes.append('next segment unreachable in travel')
            break
        if m < b - a:
            if p.allow_unwind and len(segs) < 12 and b - (a + m) >= 2:
                segs[si] = (a, a + m)
                segs.insert(si + 1, (a + m, b))
                kinds.insert(si, 'unwind')
            else:
                segs[si] = (a, a + m)
                segs = segs[:si + 1]
                notes.append(f'track cut at the travel limit after '
                             f'{m * p.plan_step_s:.0f} s of this segment')
        elif len(kinds) < si + 1:
            kinds.append('keyhole')
        chosen.append(br)
        total += cost
        prev = (az_ax[m - 1], el_ax[m - 1])
        si += 1
    covered = sum(b - a for a, b in segs[:len(chosen)])
    return BranchChoice(segs[:len(chosen)], chosen, kinds, notes, total, covered)
