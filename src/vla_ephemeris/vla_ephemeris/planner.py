"""Source -> a limit-safe plan of both axes (the steps of vla_ephemeris.tracker's pipeline).

Pure core (no rclpy, no clock: every call takes the time). :func:`plan_sky` samples the sky
track on the plan grid, finds the first visible stretch, splits it at the zenith keyholes
(vla_ephemeris.keyhole), chooses each segment's branch (vla_ephemeris.branch_search) and
builds each axis' pieces: a time-optimal intercept of each segment (vla_ephemeris.slew),
the follow, and after the last one a stop at full deceleration and a hold.
:func:`plan_fixed` moves to a fixed az/el and holds.
"""

import math
from typing import Optional, Tuple

import numpy as np

from .branch_search import choose_branches
from .keyhole import infeasible_mask, runs
from .plan import FollowPiece, Gap, KeyholeWindow, SegmentBranch, TrackPlan, TravelLimits, \
    stop_pieces
from .sky_track import SkyTrack, replace_slice
from .slew import Phase, intercept, min_time_phases
from .wrap import Branch, candidate_branches


def travel_limits(params) -> TravelLimits:
    """The envelope of a plan from TrackerParams: travel ``limit_margin_rad`` inside the
    limits, the drive's rates and accelerations."""
    m = params.limit_margin_rad
    return TravelLimits(params.az_min_rad + m, params.az_max_rad - m,
                        params.el_min_rad + m, params.el_max_rad - m,
                        params.az_v_max_rad_s, params.el_v_max_rad_s,
                        params.az_a_max_rad_s2, params.el_a_max_rad_s2)


def stop_plan(spec, t_s: float, command, limits: TravelLimits) -> TrackPlan:
    """Brake both axes to rest from the present ``command`` (a PointingSample), then hold."""
    pieces = [stop_pieces(t_s, command.az_rad, command.az_rate_rad_s, limits.az_a_max),
              stop_pieces(t_s, command.el_rad, command.el_rate_rad_s, limits.el_a_max)]
    return TrackPlan(spec, None, pieces, t_s, t_s, t_s, note='stopped', is_stop=True)


def plan_fixed(spec, t0: float, start, limits: TravelLimits, model) -> TrackPlan:
    """Move to the fixed az/el of ``spec`` (the pointing model applied, inside travel) on
    the cable wrap nearest the present azimuth, then hold."""
    lim = limits
    az_sky = math.fmod(spec.az_rad, 2 * math.pi)
    ott = spec.el_rad > 0.5 * math.pi
    cands = [az_sky + 2 * math.pi * k for k in range(-2, 3)]
    cands = [a for a in cands if lim.az_lo <= a <= lim.az_hi]
    az_t = min(cands, key=lambda a: abs(a - start[0][0]))
    k = int(round((az_t - az_sky) / (2 * math.pi)))
    # the pointing model on the axis angles, kept inside travel
    d_az, d_el = model.offsets(az_t, spec.el_rad)
    az_t = min(lim.az_hi, max(lim.az_lo, az_t + float(d_az)))
    el_t = min(lim.el_hi, max(lim.el_lo, spec.el_rad + float(d_el)))
    pieces, t_arr = [], t0
    for ax, target in ((0, az_t), (1, el_t)):
        v_max, a_max = lim.rate_accel(ax)
        (p, v) = start[ax]
        ph = min_time_phases(p, v, target, 0.0, v_max, a_max, t0)
        t_arr = max(t_arr, ph[-1].t1_s if ph else t0)
        pieces.append(ph + [Phase(ph[-1].t1_s if ph else t0, math.inf, target, 0.0, 0.0)])
    b = Branch(k, ott)
    return TrackPlan(spec, None, pieces, t0, t_arr, t_arr,
                     branches=[SegmentBranch(t0, math.inf, b, k)])


def plan_sky(spec, t0: float, start, params, limits: TravelLimits,
             model) -> Tuple[Optional[TrackPlan], Optional[str]]:
    """Plan a HADEC or RADEC_J2000 source from ``start`` ((az, rate), (el, rate)) at ``t0``
    [s]: (plan, None), or (None, the reason in words)."""
    p = params
    span = p.rise_search_s + p.plan_horizon_s
    sky = SkyTrack(spec, p, t0, span, model)
    st = sky.state
    # up: above the elevation travel and the horizon mask (a sky elevation over the sky
    # azimuth; the state is the sky place, before any over-the-top branch)
    vis = st.el_rad >= np.maximum(limits.el_lo, p.horizon_mask.elevation(st.az_rad))
    # A pass shorter than a minute (setting right now) is skipped for the next rise.
    vis_runs = [r for r in runs(vis) if r[1] - r[0] >= max(2, 60.0 / p.plan_step_s)]
    if not vis_runs:
        masked = f' and the horizon mask ({p.horizon_mask.describe()} deg)' \
            if p.horizon_mask.points else ''
        return None, (f'does not rise above {math.degrees(limits.el_lo):.2f} deg{masked} '
                      f'within {p.rise_search_s / 3600.0:.1f} h')
    i0, i1 = vis_runs[0]
    if i0 * p.plan_step_s > p.rise_search_s:
        return None, f'does not rise within {p.rise_search_s / 3600.0:.1f} h'
    note = ''
    n_max = int(p.plan_horizon_s / p.plan_step_s) + 1
    if spec.duration_s > 0.0:
        n_max = min(n_max, int(math.ceil(spec.duration_s / p.plan_step_s)) + 1)
    elif i1 - i0 > n_max:
        note = (('circumpolar: ' if i1 == len(vis) else '')
                + f'track planned for plan_horizon_s = {p.plan_horizon_s / 3600.0:.1f} h')
    i1 = min(i1, i0 + n_max)
    bad = infeasible_mask(replace_slice(st, i0, i1), p.az_v_max_rad_s, p.el_v_max_rad_s,
                          p.az_a_max_rad_s2, p.el_a_max_rad_s2, p.keyhole_fraction)
    segs = [(a + i0, b + i0) for a, b in runs(~bad) if b - a >= 2]
    windows = [KeyholeWindow(float(sky.t[a + i0 - 1 if a + i0 > 0 else a + i0]),
                             float(sky.t[min(b + i0, len(sky.t) - 1)])) for a, b in runs(bad)]
    if not segs:
        return None, 'the whole track lies inside the zenith keyhole'
    # Branches: each first-segment branch is followed by greedy choices for the later
    # segments; keep the plan that covers most of the track, then the least slewing in
    # total (acquisition + transitions), so a cheap first slew cannot force a costly
    # keyhole swing later.
    options = []
    for skip in range(min(len(segs), 3)):       # also: acquire after a keyhole
        for first in candidate_branches(p.allow_over_the_top):
            choice = choose_branches(sky, list(segs[skip:]), start, first, limits, p)
            if choice.branches:
                options.append(((-choice.covered, choice.cost_s), len(options), choice))
    options.sort()
    built = None
    for _, _, choice in options:
        segs, chosen, kinds, notes = (choice.segments, choice.branches, choice.ends,
                                      choice.notes)
        # Pieces per axis; cut the plan at a segment whose transition fails.
        while segs:
            built = build_pieces(sky, segs, chosen, t0, start, limits, p.plan_step_s)
            if built is not None:
                break
            segs, chosen = segs[:-1], chosen[:-1]
            notes = notes + ['a transition left travel: track cut']
        if built is not None:
            break
    if built is None:
        return None, 'cannot acquire the source before it sets or the track ends'
    if notes:
        note = '; '.join(([note] if note else []) + notes)
    pieces, t_acq = built
    t_rise = float(sky.t[i0])
    t_end = float(sky.t[segs[-1][1] - 1])
    windows = [w for w in windows if w.t0_s < t_end]
    gaps = []
    for i in range(len(segs) - 1):
        kind = kinds[i] if i < len(kinds) else 'keyhole'
        gaps.append(Gap(float(sky.t[segs[i][1] - 1]), float(sky.t[segs[i + 1][0]]), kind))
        if kind == 'keyhole':
            how = ('over the top' if chosen[i + 1].over_the_top != chosen[i].over_the_top
                   else 'at the maximum rate, same wrap')
            note = (note + '; ' if note else '') + f'keyhole crossed {how}'
        else:
            note = (note + '; ' if note else '') + (
                f'cable-wrap unwind at +{gaps[-1].t_end_s - t0:.0f} s (az travel limit)')
    brs = []
    for (a, b), br in zip(segs, chosen):
        # SourceStatus: commanded az = sky az (0..2 pi) + 2 pi turns (+ pi over the top).
        az_ax = br.axes(sky.az_unwrapped[a], 0.0)[0]
        k = int(round((az_ax - (math.pi if br.over_the_top else 0.0) - st.az_rad[a])
                      / (2 * math.pi)))
        brs.append(SegmentBranch(float(sky.t[a]), float(sky.t[b - 1]), br, k))
    return TrackPlan(spec, sky, pieces, t_rise, t_acq, t_end, windows, brs, note,
                     gaps=gaps), None


def build_pieces(sky, segs, chosen, t0, start, limits: TravelLimits, step_s: float):
    """Each axis' pieces for the segments on their branches: ([az, el] pieces, the time
    both are on the first segment), or None when a transition leaves travel."""
    pieces = [[], []]
    t_acq = t0
    for ax in (0, 1):
        v_max, a_max = limits.rate_accel(ax)
        (p, v), t_dep = start[ax], t0
        for si, ((a, b), br) in enumerate(zip(segs, chosen)):
            ts, te = float(sky.t[a]), float(sky.t[b - 1])

            def target(t, br=br):
                pva = sky.axes(t, br)[ax]
                return float(pva[0][0]), float(pva[1][0])
            res = intercept(p, v, t_dep, target, ts, te, v_max, a_max, step_s)
            if res is None:
                return None
            tj, phases = res
            if si > 0 and not phases_inside(phases, *limits.travel(ax)):
                return None
            if si == 0:
                t_acq = max(t_acq, tj)
            pieces[ax] += phases
            pieces[ax].append(FollowPiece(tj, te, br, ax))
            p, v = target(te)
            t_dep = te
        pieces[ax] += stop_pieces(t_dep, p, v, a_max)
    return pieces, t_acq


def phases_inside(phases, lo: float, hi: float) -> bool:
    """True if every phase stays within [lo, hi] [rad] (33 samples each)."""
    for ph in phases:
        tt = np.linspace(ph.t0_s, ph.t1_s, 33)
        pos = ph.state(tt)[0]
        if pos.min() < lo - 1e-9 or pos.max() > hi + 1e-9:
            return False
    return True
