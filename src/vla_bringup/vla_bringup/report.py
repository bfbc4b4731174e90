"""``python -m vla_bringup.report BAG [-o OUTDIR]``: the pointing-error report of a bag.

Reads a rosbag2 directory (MCAP or sqlite3; from the recorder node or ``ros2 bag
record``) and writes into OUTDIR (default ``<BAG>_report``): report.md, time plots
``time_az.png`` / ``time_el.png`` (command and position, errors, motor current, mode),
``spectrum.png`` (error amplitude spectral density) and ``stats.csv``. The analysis is in
:mod:`vla_bringup.bag_report`.
"""

from __future__ import annotations

import argparse
import csv
import math
import pathlib
import sys
import time

import numpy as np

from vla_bringup import bag_report as br

MODE_NAMES = ('EMERGENCY_OFF', 'POWER_OFF', 'PRE_STANDBY', 'STANDBY', 'LOCAL_RATE',
              'LOCAL_POSITION', 'REMOTE_POSITION', 'STOW')


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def plot_axis(run: br.RunData, res: br.AxisAnalysis, axis: str, t0: float,
              path: pathlib.Path) -> None:
    """Four stacked time plots of one axis (command/position, error, current, mode)."""
    plt = _plt()
    fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    st = run.status[axis]
    deg = 180.0 / math.pi
    if len(run.command):
        ax[0].plot(run.command['t'] - t0, run.command[f'{axis}_rad'] * deg, label='command')
    if len(st):
        ax[0].plot(st['t'] - t0, st['position_rad'] * deg, label='position (servo)', lw=0.8)
    if len(run.truth):
        ax[0].plot(run.truth['t'] - t0, run.truth[f'{axis}_rad'] * deg, ':',
                   label='true boresight')
    ax[0].set_ylabel(f'{axis} [deg]')
    if len(st):
        ax[1].plot(st['t'] - t0, br.wrap_pi(st['error_rad']) * br.RAD_TO_ARCSEC,
                   lw=0.7, label='encoder error')
    if res.t_true_s.size:
        ax[1].plot(res.t_true_s - t0, res.true_error_rad * br.RAD_TO_ARCSEC, lw=0.7,
                   label='true error (tracking samples)')
    ax[1].set_ylabel('error ["]')
    sen = run.sensors[axis]
    src = sen if len(sen) else st
    if len(src):
        ax[2].plot(src['t'] - t0, src['current1_a'], lw=0.7, label='motor 1')
        ax[2].plot(src['t'] - t0, src['current2_a'], lw=0.7, label='motor 2')
    ax[2].set_ylabel('current [A]')
    if len(st):
        ax[3].step(st['t'] - t0, st['mode'], where='post')
    ax[3].set_yticks(range(len(MODE_NAMES)), MODE_NAMES, fontsize=6)
    ax[3].set_ylabel('mode')
    ax[3].set_xlabel(f't - {t0:.3f} [s]')
    for a in ax:
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    fig.suptitle(f'{run.namespace} {axis}', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_spectrum(run: br.RunData, results: dict, path: pathlib.Path,
                  settle_s: float = 0.0) -> bool:
    """Error ASD of both axes (encoder and true); False if no series was long enough."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    drawn = False
    for axis in br.AXES:
        st = run.status[axis]
        if len(st):
            mask = br.analysis_mask(st['t'], run, axis, settle_s)
            f, a = br.error_spectrum(st['t'][mask], br.wrap_pi(st['error_rad'])[mask])
            if f.size > 1:
                ax.loglog(f[1:], a[1:], lw=0.8, label=f'{axis} encoder error')
                drawn = True
        r = results[axis]
        f, a = br.error_spectrum(r.t_true_s, r.true_error_rad)
        if f.size > 1:
            ax.loglog(f[1:], a[1:], lw=0.8, label=f'{axis} true error')
            drawn = True
    ax.set_xlabel('frequency [Hz]')
    ax.set_ylabel('ASD [arcsec/sqrt(Hz)]')
    ax.grid(True, which='both', alpha=0.3)
    if drawn:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return drawn


def write_report(bag: pathlib.Path, outdir: pathlib.Path, namespace=None, settle_s=0.0,
                 progress=None) -> pathlib.Path:
    """Read ``bag``, write the report files into ``outdir``; return report.md's path."""
    t_start = time.perf_counter()
    run = br.read_run(bag, namespace, progress)
    results = br.analyse(run, settle_s)
    outdir.mkdir(parents=True, exist_ok=True)
    starts = [s['t'][0] for s in (*run.status.values(), run.command, run.truth) if len(s)]
    t0 = min(starts) if starts else 0.0
    for axis in br.AXES:
        plot_axis(run, results[axis], axis, t0, outdir / f'time_{axis}.png')
    has_spec = plot_spectrum(run, results, outdir / 'spectrum.png', settle_s)
    try:
        from vla_bringup import wind_analysis as wa
        wind = wa.wind_three_sigma_arcsec(wa.WindModelParams())
    except Exception:   # noqa: BLE001 - the model column is optional
        wind = None
    with open(outdir / 'stats.csv', 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(['axis', 'kind', 'n', 'mean_arcsec', 'rms_arcsec', 'three_sigma_arcsec',
                    'max_abs_arcsec'])
        for axis in br.AXES:
            for kind in ('encoder', 'true'):
                s = getattr(results[axis], kind)
                w.writerow([axis, kind, s.n, s.mean_arcsec, s.rms_arcsec,
                            s.three_sigma_arcsec, s.max_abs_arcsec])
    lines = [f'# Pointing report: {bag}', '',
             f'Namespace `{run.namespace}`, {run.message_count} messages read; statistics '
             'over samples with the axis following the pointing command (remote position, '
             'its reference the command as given) and the source tracking'
             + (f', {settle_s:g} s after acquisition' if settle_s else '') + '.',
             'Error sign: command minus measured. 3-sigma = 3 x std about the mean.', '',
             '## Error statistics [arcsec]', '',
             '| axis | error | n | mean | rms | 3-sigma | max abs |',
             '|---|---|---|---|---|---|---|']
    for axis in br.AXES:
        for kind, label in (('encoder', 'encoder (AxisStatus.error_rad)'),
                            ('true', 'true (command - PlantTruth boresight)')):
            s = getattr(results[axis], kind)
            lines.append(f'| {axis} | {label} | {s.n} | {s.mean_arcsec:.3f} | '
                         f'{s.rms_arcsec:.3f} | {s.three_sigma_arcsec:.3f} | '
                         f'{s.max_abs_arcsec:.3f} |')
    for axis in br.AXES:
        if results[axis].encoder.n == 0 and results[axis].true.n == 0:
            st, src = run.status[axis], run.source_state
            modes = sorted({MODE_NAMES[int(m)] for m in st['mode']
                            if 0 <= m < len(MODE_NAMES)}) if len(st) else []
            states = sorted({int(v) for v in src['state']}) if len(src) else []
            lines += ['', f'**{axis}: no sample counted.** Servo modes seen: '
                      f'{modes or "none"}; SourceStatus states seen: {states or "none"} '
                      f'(counted: following the command in remote position while state '
                      f'{br.STATE_TRACKING} = TRACKING).']
    lines += ['', '## Error budget (spec Section V 3.2.8, 3-sigma arcsec)', '',
              '| item | spec az | spec el | measured az | measured el |',
              '|---|---|---|---|---|']
    lines += ['| ' + ' | '.join(r) + ' |' for r in br.budget_rows(results, wind)]
    lines += ['', 'The wind row "(model)" is the analytic 3-sigma of the rigid model '
              '(memo Eq. 1.24, wc 1.7 rad/s, wg 0.36 rad/s, beta 26,400 ft-lb; '
              'vla_bringup.wind_analysis), not a measurement.', '',
              '## Plots', '', '![az](time_az.png)', '', '![el](time_el.png)', '']
    if has_spec:
        lines += ['![spectrum](spectrum.png)', '']
    lines.append(f'_Report written in {time.perf_counter() - t_start:.2f} s._')
    md = outdir / 'report.md'
    md.write_text('\n'.join(lines) + '\n')
    return md


def _progress(done: int, total: int) -> None:
    pct = 100.0 * done / total if total else 100.0
    print(f'\rreading bag: {done}/{total} messages ({pct:.0f}%)', end='', file=sys.stderr)
    if done >= total:
        print(file=sys.stderr)


def main(argv=None) -> int:
    """Command line entry point (vla_bringup.report:main)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag', help='rosbag2 directory (MCAP or sqlite3)')
    parser.add_argument('-o', '--outdir', help='output directory (default <bag>_report)')
    parser.add_argument('--namespace', help="graph namespace such as /ea01 (default: first)")
    parser.add_argument('--settle-s', type=float, default=10.0,
                        help='[s] skip this long after each acquisition (default 10 s, '
                        'the demo settle time)')
    args = parser.parse_args(argv)
    bag = pathlib.Path(args.bag)
    if not bag.exists():
        parser.error(f'{bag}: no such bag')
    if not (math.isfinite(args.settle_s) and args.settle_s >= 0.0):
        parser.error('--settle-s must be finite and >= 0')
    outdir = pathlib.Path(args.outdir) if args.outdir else bag.with_name(bag.name + '_report')
    from rosbags.highlevel import AnyReaderError
    try:
        md = write_report(bag, outdir, args.namespace, args.settle_s, _progress)
    except AnyReaderError as exc:
        # a bag cut with its metadata.yaml still there (review finding: a traceback)
        print(f'report: cannot read {bag}: {str(exc).rstrip(".")}. If its bag file was cut '
              'after its metadata.yaml was written, move metadata.yaml aside and run '
              f'python -m vla_bringup.recorder reindex {bag}', file=sys.stderr)
        return 2
    print(f'report written: {md}')
    return 0


if __name__ == '__main__':
    np.seterr(invalid='ignore')
    sys.exit(main())
