"""The main job of ``make demo``: the whole graph tracks a source, then a report.

Steps: start every node of the graph (the runner's :class:`GraphProcesses`) with the
recorder; wait for both axes to reach standby; command the memo's worst-case source
(transit at elevation 87.5 deg, memo Eq. 1.25-1.27, where the azimuth acceleration is
largest); switch both axes to remote position; track for ``--track-s`` seconds; print the
per-axis tracking error (rms and max, arcsec, from the servo's encoder error and from the
plant's true boresight); stop the graph (the recorder last, so the bag is complete) and
write the bag report. Exits non-zero when a step fails, and leaves no process running.
"""

import argparse
import math
import os
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from vla_bringup.graph import LAYOUTS, NODES, default_param_files, plan, sim_time_parameters
from vla_bringup.runner import GraphProcesses
from vla_common.units import RAD_TO_ARCSEC

SETTLE_S = 10.0  # [s] after the ephemeris reports TRACKING, before errors count
VLA_LATITUDE_RAD = math.radians(34.0784)


def worst_case_source(lat_rad: float = VLA_LATITUDE_RAD, transit_el_deg: float = 87.5,
                      ha0_h: float = -0.04):
    """Return (ha_rad, dec_rad, az_rad, el_rad) of the memo's worst-case azimuth source.

    The source transits at ``transit_el_deg`` north of the zenith (dec = lat + (90 - E));
    ``ha0_h`` hours before transit the demo starts tracking it.
    """
    import erfa
    dec_rad = lat_rad + math.radians(90.0 - transit_el_deg)
    ha_rad = ha0_h * math.pi / 12.0
    az_rad, el_rad = erfa.hd2ae(ha_rad, dec_rad, lat_rad)
    if az_rad > math.pi:
        az_rad -= 2.0 * math.pi
    return ha_rad, dec_rad, float(az_rad), float(el_rad)


def summarise(errors_rad: Dict[str, List[float]]) -> Dict[str, Dict[str, float]]:
    """Return rms, max |.| and sample count of each error series, in arcsec."""
    table = {}
    for key, values in errors_rad.items():
        arr = np.asarray(values, dtype=float) * RAD_TO_ARCSEC
        arr = arr[np.isfinite(arr)]
        table[key] = {
            'n': int(arr.size),
            'rms_arcsec': float(np.sqrt(np.mean(arr ** 2))) if arr.size else math.nan,
            'max_arcsec': float(np.max(np.abs(arr))) if arr.size else math.nan,
        }
    return table


def parse_args(argv: Optional[Sequence[str]] = None) -> argparse.Namespace:
    """Parse the demo's command line (every option has the embedded default)."""
    parser = argparse.ArgumentParser(prog='vla_bringup.demo', description=__doc__.split('\n')[0])
    parser.add_argument('--track-s', type=float, default=120.0, help='tracking time [s]')
    parser.add_argument('--out', type=Path, default=Path('out/demo'),
                        help='output directory (bag, logs, report)')
    parser.add_argument('--ns', default='/ea01', help='namespace of the antenna')
    parser.add_argument('--no-record', action='store_true', help='do not record a bag')
    parser.add_argument('--timeout-s', type=float, default=240.0,
                        help='give up acquiring after this long [s]')
    parser.add_argument('--live', action='store_true',
                        help='run on the wall clock instead of the plant\'s simulated clock')
    parser.add_argument('--layout', choices=LAYOUTS, default='one-process',
                        help='processes: every node of the antenna in one (composed, the '
                        'default), or one per node as ros2 run starts them')
    parser.add_argument('--controller', choices=('memo', 'lqg'), default='memo',
                        help="the servos' position law: the memo's lead-lag or the LQG "
                        '(vla_servo.lqg); the report gives both laws\' worst-case wind figures')
    parser.add_argument('--real-time-factor', type=float, default=3.0,
                        help='simulated s per wall s of the lockstep run (0: free-running; '
                        'measured here: 5.1 composed, 3.7 per node, with nothing else running)')
    return parser.parse_args(argv)


def _new_run_dir(out: Path) -> Path:
    stamp = time.strftime('%Y%m%dT%H%M%S')
    run = out / stamp
    suffix = 1
    while run.exists():
        run = out / f'{stamp}-{suffix}'
        suffix += 1
    run.mkdir(parents=True)
    return run


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the demo; return 0 when the graph tracked the source and the report was written."""
    args = parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    run_dir = _new_run_dir(args.out)
    bag = run_dir / 'bag'
    ha_rad, dec_rad, az0_rad, el0_rad = worst_case_source()
    per_node = {
        # Start the antenna half a degree from the source so acquisition is short.
        'plant': {'az0_rad': az0_rad - math.radians(0.5),
                  'el0_rad': el0_rad - math.radians(0.5)},
        'az_servo': {'controller': args.controller},
        'el_servo': {'controller': args.controller},
    }
    overrides = {}
    if not args.live:
        # Lockstep: the plant steps when both servos have answered, so the loops see the
        # same samples however loaded the machine is (node-graph.md, Time).
        overrides, plant, _ = sim_time_parameters(args.real_time_factor, time.time(),
                                                  [args.ns])
        per_node['plant'].update(plant)
    recorder = None if args.no_record else {'bag_path': str(bag)}
    entries = plan(NODES, [args.ns], default_param_files(), overrides, per_node,
                   recorder=recorder)
    graph = GraphProcesses(entries, log_dir=run_dir / 'logs', layout=args.layout)
    print(f'demo: starting {len(entries)} nodes in {args.ns} ({args.layout}, '
          f'{"live" if args.live else f"sim time x{args.real_time_factor:g}"}); '
          f'logs in {run_dir / "logs"}', flush=True)
    graph.start()
    status = 1
    try:
        from vla_bringup.demo_node import run_client
        result = run_client(graph, args.ns, ha_rad, dec_rad, args.track_s, args.timeout_s,
                            sim_time=not args.live)
        status = 0 if result.ok else 1
        print(result.text, flush=True)
    finally:
        codes = graph.stop()
        bad = {n: c for n, c in codes.items() if c not in (0, -2, 130)}
        if bad:
            print(f'demo: nodes exited with {bad} (logs in {run_dir / "logs"})', flush=True)
    if status == 0 and not args.no_record:
        status = _write_report(bag, run_dir / 'report')
    if status == 0:
        print(_laws_text(args.controller), flush=True)
    return status


def _laws_text(controller: str) -> str:
    """Both position laws' wind error (analytic: flexible plant, worst-case gusts)."""
    from vla_common.units import RAD_TO_ARCSEC
    from vla_common.memo import FT_LB
    from vla_servo.axis_loop import AxisLoopParams
    from vla_servo.design import wind_response
    from vla_servo.lqg import design, figures
    lines = [f'Position law of this run: {controller}. Worst-case gusts on the flexible plant '
             '(3-sigma boresight, analytic; python -m vla_servo.lqg):']
    for axis in ('az', 'el'):
        p = AxisLoopParams.for_axis(axis, controller='lqg')
        memo, lq = wind_response(p, 'flexible'), figures(design(p))
        lines.append(f'  {axis}: memo {3 * memo.boresight_rad * RAD_TO_ARCSEC:5.1f} arcsec at '
                     f'{memo.torque_n_m / FT_LB:6.0f} ft-lb rms; lqg '
                     f'{lq.boresight_3sigma_arcsec:5.1f} arcsec at {lq.torque_rms_ft_lb:6.0f}')
    return '\n'.join(lines)


def _write_report(bag: Path, out: Path) -> int:
    """Write the bag report and print its error table (encoder and true pointing)."""
    import csv
    from vla_bringup.report import write_report
    markdown = write_report(bag, out, None, SETTLE_S, None)
    print('\nPointing error from the bag (arcsec; true = command minus true boresight):')
    print(f'  {"axis":<5}{"error":<9}{"n":>7}{"rms":>9}{"3-sigma":>9}{"max":>9}')
    with open(out / 'stats.csv', newline='') as f:
        for row in csv.DictReader(f):
            print(f'  {row["axis"]:<5}{row["kind"]:<9}{int(row["n"]):>7}'
                  f'{float(row["rms_arcsec"]):>9.2f}{float(row["three_sigma_arcsec"]):>9.2f}'
                  f'{float(row["max_abs_arcsec"]):>9.2f}')
    print(f'demo: bag {bag}\ndemo: report {markdown}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
