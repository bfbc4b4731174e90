"""The memo's parameter studies (Section IV, Figs. 4.1-4.7) recomputed.

``python -m vla_bringup.studies [-o OUTDIR] [--mc-runs N] [--mc-duration-s T]`` writes
fig_4_1.png ... fig_4_7.png, studies.csv (every computed point), studies.md (tables, the
memo's claims beside our numbers, the Monte Carlo points) into OUTDIR.

The analysis is in :mod:`vla_bringup.wind_analysis` (Lyapunov covariance of the
closed loop plus OU gust filter; the memo's I5, Eq. 3.9-3.11, as cross-check for the
rigid model). Nothing here reads a clock except the Monte Carlo wall-time figure.
"""

from __future__ import annotations

import argparse
import csv
import math
import pathlib
import sys
import time
from dataclasses import dataclass

import numpy as np

from vla_bringup import wind_analysis as wa
from vla_common.memo import FT_LB

WC_GRID = tuple(np.round(np.linspace(0.5, 3.0, 26), 3))
BUDGET_ARCSEC = 5.1            # spec 3.2.8: wind gusts, 3-sigma
FIG_4_3_FACTOR = 7.0           # memo Fig. 4.3: the spring raises the error "by 600 %"
# one motor's rotor inertia J_m [kg m^2] (the axis has two) of the table "wind error
# against J_m"
J_M_TABLE = (1e-3, 2e-3, 3e-3, 5e-3, 1e-2)


@dataclass(frozen=True)
class Study:
    """One figure: a model, a parameter varied over curves, error vs wc."""

    fig: str
    title: str
    model: str
    param: str                     # WindModelParams field varied per curve ('' = none)
    values: tuple                  # values of ``param`` (SI)
    label: str                     # legend format, receives the value in user units
    to_user: float = 1.0           # SI value * to_user = legend value
    extra: tuple = ()              # (field, value) applied to every point
    beta_scales_with_wg: bool = False   # Fig. 4.4: hold the low-frequency level fixed


STUDIES = (
    Study('4.2', 'Rigid model (Eq. 1.24): 3-sigma wind error vs crossover', 'rigid',
          'tau_m_s', (0.005, 0.01, 0.02, 0.05), 'tau_m = {:g} s'),
    Study('4.3', 'Flexible antenna (Eq. 1.35-1.38): 3-sigma wind error', 'flexible',
          'tau_m_s', (0.005, 0.01, 0.02, 0.05), 'tau_m = {:g} s'),
    Study('4.4', 'Gear-train model (Eq. 1.45-1.48), gust break wg varied, '
          'low-frequency level held', 'gear', 'gust_break_rad_s', (0.144, 0.36, 0.72),
          'wg = {:g} rad/s', beta_scales_with_wg=True),
    Study('4.5', 'Gear-train model: tachometer gain (tau_m = 0.005 s)', 'gear',
          'k_tach', (0.0, 0.5, 1.0, 2.0), 'k_tach = {:g}'),
    Study('4.6', 'Gear-train model: structural damping', 'gear',
          'structure_damping_ratio', (0.005, 0.01, 0.02, 0.05), 'zeta = {:g}'),
    Study('4.7', 'Gear-train model: gear-train stiffness', 'gear',
          'gear_stiffness_n_m_rad', tuple(v * FT_LB for v in (1e7, 3e7, 0.7e8, 1e8, 1e9, 1e10)),
          'K_g = {:.2g} ft-lb/rad', to_user=1.0 / FT_LB),
)


def study_points(study: Study, base: wa.WindModelParams,
                 wc_grid=WC_GRID) -> list[dict]:
    """Compute every (curve value, wc) point of ``study``; NaN where unstable.

    Parameters
    ----------
    study : Study
        The figure definition.
    base : WindModelParams
        Nominal parameters (SI).
    wc_grid : sequence of float
        Crossover frequencies [rad/s].
    """
    rows = []
    for value in study.values:
        changes = {'model': study.model, study.param: value, **dict(study.extra)}
        if study.beta_scales_with_wg:
            # Fig. 4.4 text: Phi(0) = beta^2/(pi wg) held constant -> beta^2 ~ wg
            changes['gust_rms_torque_n_m'] = base.gust_rms_torque_n_m * math.sqrt(
                value / base.gust_break_rad_s)
        for wc in wc_grid:
            p = base.replace(crossover_rad_s=float(wc), **changes)
            rows.append({'fig': study.fig, 'model': study.model, 'param': study.param,
                         'value_si': value, 'value_user': value * study.to_user,
                         'crossover_rad_s': float(wc),
                         'three_sigma_arcsec': wa.wind_three_sigma_arcsec(p)})
    return rows


def stiffness_curves(base: wa.WindModelParams, wcs=(0.5, 1.0, 1.7, 3.0),
                     w=np.logspace(-2, 2, 400)):
    """Fig. 4.1: rigid-model stiffness |T_w/theta| [N m/rad] per crossover [rad/s]."""
    return w, {wc: wa.servo_stiffness(base.replace(model='rigid', crossover_rad_s=wc), w)
               for wc in wcs}


def _plot_study(study: Study, rows: list[dict], path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for value in study.values:
        pts = [r for r in rows if r['value_si'] == value]
        ax.plot([r['crossover_rad_s'] for r in pts], [r['three_sigma_arcsec'] for r in pts],
                marker='.', label=study.label.format(value * study.to_user))
    ax.axhline(BUDGET_ARCSEC, color='k', ls=':', lw=1,
               label=f'spec 3.2.8 budget {BUDGET_ARCSEC:g}"')
    ax.set_yscale('log')
    ax.set_xlabel('crossover frequency wc [rad/s]')
    ax.set_ylabel('3-sigma wind error [arcsec]')
    ax.set_title(f'Fig. {study.fig}: {study.title}', fontsize=9)
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_stiffness(w, curves, path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for wc, k in curves.items():
        ax.loglog(w, k / FT_LB, label=f'wc = {wc:g} rad/s')
    ax.set_xlabel('frequency [rad/s]')
    ax.set_ylabel('servo stiffness |T_w/theta| [ft-lb/rad]')
    ax.set_title('Fig. 4.1: servo stiffness, rigid model (Eq. 1.24)', fontsize=9)
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _rigid(p: wa.WindModelParams) -> float:
    return wa.wind_three_sigma_arcsec(p.replace(model='rigid'))


def _spring_factor(p: wa.WindModelParams, crossover_rad_s: float = 1.5) -> float:
    """Flexible over rigid 3-sigma wind error at ``crossover_rad_s`` (memo Fig. 4.3's +600 %)."""
    q = p.replace(crossover_rad_s=crossover_rad_s)
    return wa.wind_three_sigma_arcsec(q.replace(model='flexible')) / _rigid(q)


def implied_motor_inertia(base: wa.WindModelParams) -> tuple[float, float]:
    """The J_m [kg m^2] (per motor; the memo gives none) that each of the memo's two
    claims implies: the rigid loop exactly at the 5.1 arcsec budget at wc = 1.7, and the
    spring's factor 7 (+600 %) at wc = 1.5 (roots in J_m, brentq on log J_m), with tau_m
    read as Eq. 1.22 (with J_m alone, Eq. 1.42, a light motor has no back-emf damping)."""
    from scipy.optimize import brentq
    base = base.replace(tau_m_inertia='total')

    def root(f):
        return math.exp(brentq(lambda x: f(base.replace(motor_inertia_kg_m2=math.exp(x))),
                               math.log(1e-5), math.log(1.0), xtol=1e-12))
    return (root(lambda p: _rigid(p) - BUDGET_ARCSEC),
            root(lambda p: _spring_factor(p) - FIG_4_3_FACTOR))


def motor_inertia_rows(base: wa.WindModelParams, values=J_M_TABLE) -> list[dict]:
    """The 3-sigma wind error of each model against J_m (per motor) at the base wc."""
    rows = []
    for j in values:
        row = {'motor_inertia_kg_m2': j}
        for m in wa.MODELS:
            row[m] = wa.wind_three_sigma_arcsec(base.replace(model=m, motor_inertia_kg_m2=j))
        rows.append(row)
    return rows


def memo_claims(base: wa.WindModelParams) -> list[tuple[str, str, str]]:
    """The memo's numerical claims beside this model's numbers: (claim, ours, verdict),
    every verdict computed from the numbers beside it."""
    out = []
    nominal = {m: wa.wind_three_sigma_arcsec(base.replace(model=m)) for m in wa.MODELS}
    # the memo's J of Eq. 1.17 may have been the antenna alone: rigid model with J ~ J_a
    ja_only = wa.wind_three_sigma_arcsec(base.replace(model='rigid', motor_inertia_kg_m2=1e-9))
    within = [m for m in wa.MODELS if nominal[m] <= BUDGET_ARCSEC]
    out.append((
        f'Spec 3.2.8: wind gusts {BUDGET_ARCSEC:g} arcsec 3-sigma (wc = 1.7, wg = 0.36, '
        'beta = 26,400 ft-lb)',
        'rigid {:.2f}, flexible {:.1f}, gear {:.1f} arcsec; rigid with J = J_a only '
        '{:.2f}'.format(nominal['rigid'], nominal['flexible'], nominal['gear'], ja_only),
        ('within the budget: ' + ', '.join(within) + ' (J = J_a + 2 n^2 J_m)'
         + ('' if ja_only <= BUDGET_ARCSEC else '; not with J = J_a alone'))
        if within else 'no model is within the budget'))
    factor = _spring_factor(base)
    half = _spring_factor(base.replace(motor_inertia_kg_m2=base.motor_inertia_kg_m2 / 2))
    r15 = base.replace(crossover_rad_s=1.5)
    out.append((
        'Fig. 4.3: antenna spring and damping raise the error by 600% at wc = 1.5 '
        f'(factor {FIG_4_3_FACTOR:g})',
        'factor {:.1f} ({:.1f}/{:.2f}); with half the motor inertia factor {:.1f}'.format(
            factor, wa.wind_three_sigma_arcsec(r15.replace(model='flexible')), _rigid(r15),
            half),
        ('agrees (within 30 %)' if abs(factor / FIG_4_3_FACTOR - 1.0) <= 0.3 else
         f'disagrees: {factor / FIG_4_3_FACTOR:.1f}x the memo\'s factor')
        + ('; it depends on J_m, which the memo omits' if abs(half / factor - 1.0) > 0.2
           else '')))
    j_budget, j_factor = implied_motor_inertia(base)
    spread = max(j_budget, j_factor) / min(j_budget, j_factor)
    out.append((
        'J_m of each of the two motors (the memo gives none; every wind figure depends on it)',
        'the {:g} arcsec budget implies {:.2e} kg m^2, the factor {:g} of Fig. 4.3 '
        '{:.2e}; this model: {:.2e}'.format(
            BUDGET_ARCSEC, j_budget, FIG_4_3_FACTOR, j_factor, base.motor_inertia_kg_m2),
        f'the two claims imply motors {spread:.1f}x apart' if spread > 1.2
        else 'the two claims agree on J_m (within 20 %)'))
    readings = {r: {m: wa.wind_three_sigma_arcsec(base.replace(model=m, tau_m_inertia=r))
                    for m in wa.MODELS} for r in wa.TAU_M_INERTIAS}
    eq122, eq142 = readings['total'], readings['motor']
    unstable = [m for m in wa.MODELS
                if not (math.isfinite(eq122[m]) and math.isfinite(eq142[m]))]
    change = max((abs(eq142[m] / eq122[m] - 1.0) for m in wa.MODELS if m not in unstable),
                 default=0.0)
    out.append((
        'tau_m, defined twice: with J (Eq. 1.22) and with J_m alone (Eq. 1.42), '
        f'{base.tau_m_s:g} s',
        'rigid {:.2f}/{:.2f}, flexible {:.1f}/{:.1f}, gear {:.1f}/{:.1f} arcsec '
        '(Eq. 1.22/1.42)'.format(*(v for m in wa.MODELS for v in (eq122[m], eq142[m]))),
        (f'unstable with one reading: {", ".join(unstable)}; ' if unstable else '')
        + (f'the reading changes the error by up to {100 * change:.0f} %' if change > 0.05
           else 'either reading gives the same error (within 5 %)')))
    kg_ref = wa.wind_three_sigma_arcsec(base.replace(model='gear', gear_stiffness_n_m_rad=1e13))
    kg07 = wa.wind_three_sigma_arcsec(base.replace(model='gear',
                                                   gear_stiffness_n_m_rad=0.7e8 * FT_LB))
    kg1e9 = nominal['gear']
    out.append((
        'Fig. 4.7: K_g unimportant if >= 0.7e8 ft-lb/rad',
        'gear model at wc = 1.7: K_g = 0.7e8: {:.1f}, 1e9: {:.1f}, rigid gears: {:.1f} '
        'arcsec'.format(kg07, kg1e9, kg_ref),
        ('disagrees: the loop is unstable at K_g = 0.7e8 for wc >= 1 rad/s'
         if not math.isfinite(kg07) else
         'disagrees' if not (kg07 < 1.2 * kg_ref) else 'agrees (within 20%)')))
    tach = [wa.wind_three_sigma_arcsec(base.replace(model='gear', k_tach=k))
            for k in (0.0, 1.0)]
    gain = 1.0 - tach[1] / tach[0]
    out.append((
        'Fig. 4.5: a tachometer is not justified for stiffening with a good motor',
        'gear model at wc = 1.7: k_tach 0: {:.1f}, k_tach 1: {:.1f} arcsec'.format(*tach),
        (f'disagrees: the tach lowers the error by {100 * gain:.0f} %' if gain > 0.2 else
         f'agrees: the tach changes the error by {100 * gain:+.0f} %')
        + ' (k_tach as defined in vla_bringup.wind_analysis)'))
    z = [wa.wind_three_sigma_arcsec(base.replace(model='gear', structure_damping_ratio=v))
         for v in (0.01, 0.02, 0.05)]
    out.append((
        'Fig. 4.6: error essentially independent of the damping factor',
        'gear model at wc = 1.7: zeta 0.01/0.02/0.05: {:.1f}/{:.1f}/{:.1f} arcsec'.format(*z),
        'disagrees: the structural resonance dominates' if z[0] > 1.3 * z[2]
        else 'agrees'))
    return out


def monte_carlo_points(base: wa.WindModelParams, wcs=(1.0, 1.7, 3.0), duration_s=600.0,
                       n_runs=32, dt_s=0.02, seed=1) -> list[wa.MonteCarloResult]:
    """Monte Carlo of the rigid loop at a few crossovers (see wind_analysis.monte_carlo)."""
    results = []
    for i, wc in enumerate(wcs):
        t0 = time.perf_counter()
        r = wa.monte_carlo(base.replace(model='rigid', crossover_rad_s=wc), duration_s, n_runs,
                           dt_s, seed + i)
        results.append(wa.MonteCarloResult(**{**r.__dict__,
                                              'wall_s': time.perf_counter() - t0}))
    return results


def cores_monte_carlo(crossover_rad_s: float = 1.7, duration_s: float = 200.0,
                      settle_s: float = 20.0, seed: int = 1) -> dict | None:
    """Wind error through the vla_plant and vla_servo cores (batch loop, no ROS).

    The plant runs at rigid fidelity with its non-linear and sensor effects switched
    off (no friction, no backlash, 32-bit encoder, no tach/current noise) and the
    worst-case gust; the azimuth AxisLoop holds a fixed position in MODE_REMOTE_POSITION.
    Its analytic counterpart is the rigid model with tau_m = the servo's rate-loop
    tau_r and no compensator zero at 1/tau_m (that is the vla_servo design, a continuous
    approximation of its 200 Hz rate / 50 Hz position loops).

    Returns None when the cores are not importable; else a dict with
    ``three_sigma_arcsec``, ``analytic_arcsec``, ``var_ratio`` (MC / analytic variance),
    ``rel_std`` (predicted std of that ratio from the run length) and ``sim_s_per_s``.

    Parameters
    ----------
    crossover_rad_s : float
        Servo crossover [rad/s].
    duration_s, settle_s : float
        Simulated length and start-up part left out [s].
    seed : int
        Plant seed (wind stream).
    """
    import dataclasses
    try:
        from vla_plant.params import PlantParams
        from vla_plant.plant import AntennaPlant, DriveInput
        from vla_servo.axis_loop import MODE_REMOTE_POSITION, AxisLoop, AxisLoopParams
    except ImportError:
        return None
    pp = PlantParams()
    az = dataclasses.replace(pp.az, breakout_torque_n_m=0.0, coulomb_torque_n_m=0.0,
                             backlash_rad=0.0, encoder_bits=32, tach_noise_rad_s=0.0,
                             current_noise_a=0.0)
    pp = dataclasses.replace(pp, az=az, fidelity='rigid')
    hold_rad = 0.3
    plant = AntennaPlant(pp, seed=seed, az0_rad=hold_rad, el0_rad=1.0)
    lp = AxisLoopParams.for_axis('az', crossover_rad_s=crossover_rad_s)
    loop = AxisLoop(lp)
    dt = lp.position_period_s
    n = int(round(duration_s / dt))
    n0 = int(round(settle_s / dt))
    err = np.empty(n)
    t0 = time.perf_counter()
    for k in range(n):
        s = plant.sensors('az')
        out = loop.step(MODE_REMOTE_POSITION, hold_rad, 0.0, 0.0, s.encoder_angle_rad,
                        s.tach_rate_rad_s, dt)
        plant.step(dt, az=DriveInput(out.power_on, out.brakes_released,
                                     rate_command_rad_s=out.rate_command_rad_s,
                                     current_feedforward_a=out.current_feedforward_a))
        err[k] = hold_rad - plant.truth().az_boresight_rad
    wall = time.perf_counter() - t0
    wind = pp.wind.resolved()
    p = wa.WindModelParams(model='rigid', crossover_rad_s=crossover_rad_s,
                           tau_m_s=lp.rate_loop_tau_s, motor_zero=False,
                           axis_inertia_kg_m2=az.axis_inertia_kg_m2,
                           motor_inertia_kg_m2=az.motor_inertia_kg_m2, gear_ratio=az.gear_ratio,
                           gust_break_rad_s=wind.gust_break_rad_s,
                           gust_rms_torque_n_m=wind.gust_rms_torque_n_m)
    var_an = wa.wind_variance_lyapunov(p)
    e = err[n0:]
    var_mc = float(np.mean((e - e.mean()) ** 2))
    return {'three_sigma_arcsec': wa.three_sigma_arcsec(var_mc),
            'analytic_arcsec': wa.three_sigma_arcsec(var_an),
            'var_ratio': var_mc / var_an,
            'rel_std': wa.variance_relative_std(p, dt, n - n0, 1),
            'sim_s_per_s': duration_s / wall, 'crossover_rad_s': crossover_rad_s,
            'duration_s': duration_s - settle_s, 'tau_r_s': lp.rate_loop_tau_s}


def write_outputs(outdir: pathlib.Path, base: wa.WindModelParams, mc_runs: int,
                  mc_duration_s: float, progress=print, cores_runs: int = 0,
                  cores_duration_s: float = 200.0) -> pathlib.Path:
    """Compute every study, write plots, CSV and Markdown; return the Markdown path."""
    outdir.mkdir(parents=True, exist_ok=True)
    w, curves = stiffness_curves(base)
    _plot_stiffness(w, curves, outdir / 'fig_4_1.png')
    rows = []
    for study in STUDIES:
        progress(f'Fig. {study.fig} ...')
        pts = study_points(study, base)
        _plot_study(study, pts, outdir / f'fig_{study.fig.replace(".", "_")}.png')
        rows.extend(pts)
    with open(outdir / 'studies.csv', 'w', newline='') as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    mc = monte_carlo_points(base, duration_s=mc_duration_s, n_runs=mc_runs) if mc_runs else []
    lines = ['# Wind-gust parameter studies (memo Section IV)', '',
             'Lyapunov covariance of the closed loop + OU gust filter; rigid model '
             'cross-checked with the memo I5 (Eq. 3.9-3.11). NaN: closed loop unstable.', '',
             '## Fig. 4.1: minimum servo stiffness (rigid model)', '',
             '| wc [rad/s] | min stiffness [ft-lb/rad] | at [rad/s] |', '|---|---|---|']
    for wc, k in curves.items():
        i = int(np.argmin(k))
        lines.append(f'| {wc:g} | {k[i] / FT_LB:.3g} | {w[i]:.3g} |')
    table_wcs = (0.5, 1.0, 1.5, 1.7, 2.0, 2.5, 3.0)
    for study in STUDIES:
        lines += ['', f'## Fig. {study.fig}: {study.title}', '',
                  '| curve | ' + ' | '.join(f'wc={v:g}' for v in table_wcs) + ' |',
                  '|---' * (len(table_wcs) + 1) + '|']
        for value in study.values:
            cells = []
            for wc in table_wcs:
                pt = [r for r in rows if r['fig'] == study.fig and r['value_si'] == value
                      and abs(r['crossover_rad_s'] - wc) < 1e-9]
                cells.append(f'{pt[0]["three_sigma_arcsec"]:.3g}' if pt else '-')
            lines.append(f'| {study.label.format(value * study.to_user)} | '
                         + ' | '.join(cells) + ' |')
    lines += ['', "## The memo's claims", '', '| memo | this model | verdict |',
              '|---|---|---|']
    lines += [f'| {a} | {b} | {c} |' for a, b, c in memo_claims(base)]
    lines += ['', f'## Wind error against J_m (per motor), wc = {base.crossover_rad_s:g}', '',
              '| J_m [kg m^2] | ' + ' | '.join(wa.MODELS) + ' |',
              '|---' * (len(wa.MODELS) + 1) + '|']
    lines += ['| {:.1e} | '.format(r['motor_inertia_kg_m2'])
              + ' | '.join(f'{r[m]:.3g}' for m in wa.MODELS) + ' |'
              for r in motor_inertia_rows(base)]
    if mc:
        lines += ['', '## Monte Carlo (rigid loop, exact discretisation, OU wind)', '',
                  '| wc | MC 3-sigma ["] | analytic ["] | rel. diff of variance | '
                  'predicted rel. std | runs x length [s] | sim s per wall s |',
                  '|---|---|---|---|---|---|---|']
        for wc, r in zip((1.0, 1.7, 3.0), mc):
            lines.append('| {:g} | {:.3f} | {:.3f} | {:+.3f} | {:.3f} | {} x {:g} | '
                         '{:.3g} |'.format(
                             wc, wa.three_sigma_arcsec(r.variance_rad2),
                             wa.three_sigma_arcsec(r.analytic_variance_rad2),
                             r.variance_rad2 / r.analytic_variance_rad2 - 1.0, r.rel_std,
                             r.n_runs, r.duration_s, r.n_runs * r.duration_s / r.wall_s))
    if cores_runs:
        progress('Monte Carlo through the vla_plant / vla_servo cores ...')
        cores = [cores_monte_carlo(wc, duration_s=cores_duration_s, seed=i + 1)
                 for i, wc in enumerate((1.0, 1.7, 3.0)[:cores_runs])]
        cores = [c for c in cores if c is not None]
        if cores:
            lines += ['', '## Monte Carlo through the plant and servo cores (azimuth hold)',
                      '', 'Rigid plant without friction/backlash/quantisation, worst-case '
                      'gust; analytic: rigid model, tau_m = tau_r, no zero at 1/tau_m.', '',
                      '| wc | cores 3-sigma ["] | analytic ["] | variance ratio | '
                      'predicted rel. std | length [s] | sim s per wall s |',
                      '|---|---|---|---|---|---|---|']
            for c in cores:
                lines.append('| {crossover_rad_s:g} | {three_sigma_arcsec:.3f} | '
                             '{analytic_arcsec:.3f} | {var_ratio:.3f} | {rel_std:.3f} | '
                             '{duration_s:g} | {sim_s_per_s:.3g} |'.format(**c))
    md = outdir / 'studies.md'
    md.write_text('\n'.join(lines) + '\n')
    return md


def main(argv=None) -> int:
    """Command line entry point (vla_bringup.studies:main)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('-o', '--outdir', default='studies_out', help='output directory')
    parser.add_argument('--mc-runs', type=int, default=32,
                        help='Monte Carlo runs per point (0: none)')
    parser.add_argument('--mc-duration-s', type=float, default=600.0,
                        help='simulated seconds per Monte Carlo run')
    parser.add_argument('--cores-points', type=int, default=3, choices=range(4),
                        help='Monte Carlo points through the plant/servo cores (0-3)')
    parser.add_argument('--cores-duration-s', type=float, default=200.0,
                        help='simulated seconds per cores point (about 36 per wall s)')
    args = parser.parse_args(argv)
    if args.mc_runs < 0 or not (math.isfinite(args.mc_duration_s) and args.mc_duration_s > 0):
        parser.error('--mc-runs must be >= 0 and --mc-duration-s finite and > 0')
    md = write_outputs(pathlib.Path(args.outdir), wa.WindModelParams(), args.mc_runs,
                       args.mc_duration_s, progress=lambda s: print(s, file=sys.stderr),
                       cores_runs=args.cores_points,
                       cores_duration_s=args.cores_duration_s)
    print(f'studies written: {md}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
