"""Benchmark the ephemeris core against a pyerfa-only baseline (same process, same samples).

Run: tools/vla-env python bench/bench_ephemeris.py

* One command cycle = Tracker.command_and_lookahead(t, 1 s, 5) (what the node does at
  20 Hz: current + 5 look-ahead samples), for an RA/Dec J2000 source while tracking.
  Baselines: erfa.atco13 once per sample (6 calls, position only) and 3 per sample
  (position + rates by central differences, what a feedforward stream needs).
* Planning one track = Tracker.set_source for an RA/Dec source (until set; wrap, keyhole,
  slew). Baseline: one vectorised erfa.atco13 call over the same plan grid (positions only).
"""

import math
import time

import erfa
import numpy as np

from vla_ephemeris.astrometry import unix_to_jd
from vla_ephemeris.tracker import (FRAME_HADEC, FRAME_RADEC_J2000, SourceSpec, Tracker,
                                   TrackerParams)

T0 = 1.78e9


def best_of(fn, repeat=5, number=50):
    """Best mean time per call [s] over ``repeat`` runs of ``number`` calls."""
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t) / number)
    return best


def main():
    """Print per-cycle and per-plan costs and their ratios to the pyerfa baselines."""
    p = TrackerParams()
    site = p.site
    ra, dec = 3.5, 0.5
    spec = SourceSpec('bench', FRAME_RADEC_J2000, ra_rad=ra, dec_rad=dec)
    tr = Tracker(p)
    tr.set_source(spec, T0, 0.0, 0.5)
    t_track = tr._plan.t_acquired + 600.0
    k = [0]

    def cycle():
        k[0] += 1
        tr.command_and_lookahead(t_track + 0.05 * k[0], 1.0, 5)   # what the node calls

    def cycle_separate():
        k[0] += 1
        t = t_track + 0.05 * k[0]
        tr.command(t)
        tr.lookahead(t, 1.0, 5)

    def atco(t):
        u1, u2 = unix_to_jd(t)
        return erfa.atco13(ra, dec, 0.0, 0.0, 0.0, 0.0, u1, u2, 0.0, site.lon_rad,
                           site.lat_rad, site.height_m, 0.0, 0.0, 0.0, 10.0, 0.3, 1e6)

    def base6():
        k[0] += 1
        t = t_track + 0.05 * k[0]
        for i in range(6):
            atco(t + 0.2 * i)

    def base18():
        k[0] += 1
        t = t_track + 0.05 * k[0]
        for i in range(6):
            for d in (-0.5, 0.0, 0.5):
                atco(t + 0.2 * i + d)

    c_cycle = best_of(cycle)
    c_sep = best_of(cycle_separate)
    c_b6 = best_of(base6)
    c_b18 = best_of(base18)
    print('command cycle (current + 5 look-ahead, RA/Dec source, tracking)')
    print(f'  tracker            {c_cycle * 1e6:9.1f} us')
    print(f'  atco13 x6 (pos)    {c_b6 * 1e6:9.1f} us   ratio tracker/baseline '
          f'{c_cycle / c_b6:6.2f}')
    print(f'  atco13 x18 (+rate) {c_b18 * 1e6:9.1f} us   ratio tracker/baseline '
          f'{c_cycle / c_b18:6.2f}')
    print(f'  command()+lookahead() separately {c_sep * 1e6:9.1f} us   ratio to atco13 x6 '
          f'{c_sep / c_b6:6.2f}')
    print(f'  20 Hz budget used  {c_cycle * 20 * 100:9.3f} % of one core')

    trh = Tracker(p)
    trh.set_source(SourceSpec('h', FRAME_HADEC, ha_rad=-0.5, dec_rad=0.5, epoch_unix_s=T0),
                   T0, 0.0, 0.5)
    t_h = trh._plan.t_acquired + 600.0

    def cycle_h():
        k[0] += 1
        t = t_h + 0.05 * k[0]
        trh.command_and_lookahead(t, 1.0, 5)
    c_h = best_of(cycle_h)
    print(f'  HA/Dec source      {c_h * 1e6:9.1f} us   ratio to atco13 x6 {c_h / c_b6:6.2f}')

    def plan():
        k[0] += 1
        Tracker(p).set_source(spec, T0 + 3.0 * k[0], 0.0, 0.5)
    n_grid = int((p.rise_search_s + p.plan_horizon_s) / p.plan_step_s) + 1
    grid = T0 + p.plan_step_s * np.arange(n_grid)

    def plan_base():
        atco(grid)
    c_plan = best_of(plan, repeat=3, number=3)
    c_pb = best_of(plan_base, repeat=3, number=3)
    print(f'plan one track (RA/Dec until set, {n_grid} grid samples of '
          f'{p.plan_step_s:.0f} s)')
    print(f'  tracker            {c_plan * 1e3:9.2f} ms')
    print(f'  atco13 vectorised  {c_pb * 1e3:9.2f} ms   ratio tracker/baseline '
          f'{c_plan / c_pb:6.2f}')


if __name__ == '__main__':
    main()
