"""The controller's own plant models and the margin check of the implemented loop.

Pure core (python-control, numpy, scipy; no rclpy). The plant is the memo's axis mechanics
in three fidelities from their one home, ``vla_common.memo`` (rigid Eq. 1.16-1.20, flexible
Eq. 1.35-1.38 with f = 2 zeta sqrt(K_s J_a) of Eq. 1.44, geared Eq. 1.45-1.48), referred to
the axis (motor angle q_m = theta_1 / n, motor inertia n^2 J_m per motor), driven here by
the total motor current: inputs [i1 + i2 (A) through n K_T (Eq. 1.16), wind torque T_w
(N m)], outputs [tachometer rate (rad/s), encoder angle (rad)].

Sensor locations (defaults as the plant engineer's vla_plant.models places them): the
tachometer at the gear output (memo Eq. 1.45-1.48: "tachometer ... at the output of the gear
train"; ``tach='motor'`` puts it on the motor, memo Fig. 4.5), and the 17-bit encoder on the
axis shaft at the gear output (spec 3.2.6, "directly coupled to the shafts").
``encoder='antenna'`` feeds back the boresight angle instead: the memo's theta, the
non-collocated (and harder) case, reported beside the default. In the flexible model the
gear output and the motor side coincide (rigid gears).

The implemented loop is modelled exactly as the plant's drive and
:class:`vla_servo.axis_loop.AxisLoop` run it: plant discretised with ZOH at the drive's
integration step, the drive's proportional (or PI) analog rate loop evaluated at every step
(optionally with one step of delay), lifted to the position period (rate command held over
the period, position sampled once per period), and the Tustin compensator with the loop's
own coefficients.
"""

from dataclasses import dataclass, replace
import math
from typing import Dict, Iterable, List, Optional, Tuple
import warnings

import control
import numpy as np

from vla_common.units import RAD_TO_ARCSEC

from vla_common.memo import (FIDELITIES, FT_LB, GUST_BREAK_RAD_S, GUST_RMS_TORQUE_N_M,
                             axis_mechanics, compensation_constants,
                             with_gust, stationary_covariance)
from vla_servo.axis_loop import AxisLoopParams, compensator_coefficients

M_SPEC = 1.4              # spec 3.2.4.2.1: maximum closed-loop M
PM_TARGET_DEG = 45.0      # memo Section I: phase margin of 45 deg


def plant_matrices(p: AxisLoopParams, fidelity: str = 'rigid', tach: str = 'gear_output',
                   encoder: str = 'gear_output') -> Tuple[np.ndarray, ...]:
    """Return continuous (A, B, C) of the plant; B columns [i_total, T_w], C rows [tach, enc].

    Parameters
    ----------
    p : AxisLoopParams
        Axis parameters (SI).
    fidelity : {'rigid', 'flexible', 'geared'}
        Plant model (module docstring).
    tach : {'motor', 'gear_output'}
        Tachometer location (only differs for 'geared').
    encoder : {'gear_output', 'antenna'}
        Encoder location (only differs for the flexible models).
    """
    if fidelity not in FIDELITIES:
        raise ValueError(f'fidelity={fidelity!r} must be one of {FIDELITIES}')
    if tach not in ('motor', 'gear_output') or encoder not in ('antenna', 'gear_output'):
        raise ValueError(f"tach={tach!r} must be 'motor'|'gear_output', encoder={encoder!r} "
                         "'antenna'|'gear_output'")
    nkt = p.gear_ratio * p.torque_constant_n_m_a               # memo Eq. 1.16
    m = axis_mechanics(fidelity, p.axis_inertia_kg_m2, p.motor_side_inertia_kg_m2,
                       p.structure_stiffness_n_m_rad, p.structure_damper_n_m_s_rad,
                       p.gear_stiffness_n_m_rad)
    b = m.b * np.array([nkt, 1.0])                             # current drives the motors
    tach_row = m.shaft_rate_row if tach == 'gear_output' else m.unit_row(m.i_drive_rate)
    enc_row = m.unit_row(m.i_shaft if encoder == 'gear_output' else m.i_boresight)
    return m.a, b, np.vstack([tach_row, enc_row])


def plant_ss(p: AxisLoopParams, fidelity: str = 'rigid', **kw) -> control.StateSpace:
    """Return the continuous plant as a python-control StateSpace (see plant_matrices)."""
    a, b, c = plant_matrices(p, fidelity, **kw)
    return control.ss(a, b, c, np.zeros((2, 2)))


def compensator_tf(p: AxisLoopParams) -> control.TransferFunction:
    """Return the implemented discrete C(z) (Tustin sections of AxisLoop), dt = 50 Hz period."""
    c = compensator_coefficients(p)
    ci = control.tf([c.gi, c.gi], [1.0, -1.0], c.period_s)
    cf = control.tf([c.gf, c.gf], [1.0, -c.af], c.period_s)
    return ci + cf


def compensator_tf_continuous(p: AxisLoopParams) -> control.TransferFunction:
    """Return C(s) = Ka (tau1 s + 1)/(s (tau2 s + 1)) (memo Eq. 1.15 with the rate loop)."""
    tau1, tau2, ka = p.compensation
    return control.tf([ka * tau1, ka], [tau2, 1.0, 0.0])


def memo_open_loop(crossover_rad_s: float, lead_ratio: float = 2.5) -> control.TransferFunction:
    """Return memo Eq. 1.15 G(s) = Ka (tau1 s + 1)/(s^2 (tau2 s + 1)) (seed-reading.md)."""
    tau1, tau2, ka = compensation_constants(crossover_rad_s, lead_ratio)
    return control.tf([ka * tau1, ka], [tau2, 1.0, 0.0, 0.0])


def closed_rate_loop(p: AxisLoopParams, fidelity: str = 'rigid', delay_samples: int = 0,
                     plant: Optional[AxisLoopParams] = None, **kw) -> control.StateSpace:
    """Return the drive's closed rate loop w_cmd -> encoder angle at the drive step.

    The rate-loop gain is ``p``'s; the plant is ``plant``'s if given (a perturbed plant
    under the nominal electronics: the robustness sweep), else ``p``'s.

    As vla_plant runs it: the plant is ZOH-discretised at the integration step (exact for
    the held current), the analog rate loop is i = 2 K_r (w_cmd - tach + ki z), z+ = z + T
    (w_cmd - tach), evaluated at the start of each step; ``delay_samples`` (0 or 1) adds
    one step of delay between tach and applied current (a design check, not the plant).
    """
    a, b, c = plant_matrices(plant or p, fidelity, **kw)
    t = p.drive_step_s
    pd = control.c2d(control.ss(a, b[:, :1], c, np.zeros((2, 1))), t, method='zoh')
    ad, bd, ct, ce = pd.A, pd.B, pd.C[:1], pd.C[1:]
    n = ad.shape[0]
    k = 2.0 * p.rate_gain_a_per_rad_s
    ki = p.rate_loop_ki_per_s
    if delay_samples not in (0, 1):
        raise ValueError(f'delay_samples={delay_samples!r} must be 0 or 1')
    # States [x, z(, i_prev)]; input w_cmd; output encoder.
    if delay_samples == 0:
        acl = np.block([[ad - bd @ (k * ct), bd * (k * ki)],
                        [-t * ct, np.ones((1, 1))]])
        bcl = np.vstack([bd * k, [[t]]])
        ccl = np.hstack([ce, np.zeros((1, 1))])
    else:
        acl = np.block([[ad, np.zeros((n, 1)), bd],
                        [-t * ct, np.ones((1, 1)), np.zeros((1, 1))],
                        [-k * ct, np.full((1, 1), k * ki), np.zeros((1, 1))]])
        bcl = np.vstack([np.zeros((n, 1)), [[t]], [[k]]])
        ccl = np.hstack([ce, np.zeros((1, 2))])
    if ki == 0.0:
        # Drop the unused integrator state (it would be an uncontrollable pole at z = 1).
        keep = [i for i in range(acl.shape[0]) if i != n]
        acl, bcl, ccl = acl[np.ix_(keep, keep)], bcl[keep], ccl[:, keep]
    return control.ss(acl, bcl, ccl, np.zeros((1, 1)), dt=t)


def lifted_rate_loop(p: AxisLoopParams, fidelity: str = 'rigid', delay_samples: int = 0,
                     plant: Optional[AxisLoopParams] = None, **kw) -> control.StateSpace:
    """Return the closed rate loop seen by the 50 Hz position loop (held input, decimated)."""
    r = closed_rate_loop(p, fidelity, delay_samples, plant, **kw)
    m = p.drive_steps_per_period
    a4 = np.linalg.matrix_power(r.A, m)
    b4 = sum(np.linalg.matrix_power(r.A, i) for i in range(m)) @ r.B
    return control.ss(a4, b4, r.C, r.D, dt=p.position_period_s)


def open_loop(p: AxisLoopParams, fidelity: str = 'rigid', delay_samples: int = 0,
              plant: Optional[AxisLoopParams] = None, **kw) -> control.StateSpace:
    """Return the implemented position open loop L(z) = C(z) P50(z), broken at the error
    (the controller of ``p``, on ``plant`` if given)."""
    return control.series(lifted_rate_loop(p, fidelity, delay_samples, plant, **kw),
                          control.ss(compensator_tf(p)))


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one loop (numbers as reported)."""

    fidelity: str
    stable: bool                 # closed loop stable
    gain_margin_db: float        # [dB] smallest (inf: none); may be a lower-gain margin
    phase_margin_deg: float      # [deg] at the gain crossover
    crossover_rad_s: float       # [rad/s] gain crossover
    peak_m: float                # [-] max |T(jw)| of the closed loop (spec: <= 1.4)
    peak_m_rad_s: float          # [rad/s] where the peak is


def _grid(loop, w_max: float) -> np.ndarray:
    """Frequency grid [rad/s]: dense log grid plus refinement at lightly damped poles.

    A lightly damped structural mode (zeta ~ 0.005) has a peak a few 1e-3 wide in relative
    frequency; a plain grid can step over it and miss a gain or phase crossing there.
    """
    w = list(np.logspace(-3, math.log10(w_max), 3000))
    dt = loop.dt if loop.dt else 0
    for pole in np.concatenate([control.poles(loop), control.zeros(loop)]):
        if dt:
            if abs(pole) < 1e-9:
                continue
            s = np.log(pole) / dt
        else:
            s = pole
        wn = abs(s)
        if 1e-3 < wn < w_max and abs(s.real) < 0.05 * wn:
            width = max(abs(s.real), 1e-6 * wn)
            w.extend(wn + width * np.linspace(-20.0, 20.0, 201))
    w = np.unique(np.clip(np.array(w), 1e-3, w_max))
    return w


def closed_loop_stable(loop) -> Tuple[bool, float]:
    """Whether the unity-feedback closed loop of ``loop`` is stable, and its spectral
    radius (discrete) or largest pole real part [1/s] (continuous)."""
    poles = control.poles(control.feedback(loop, 1))
    if loop.dt:
        worst = float(np.max(np.abs(poles)))
        return worst < 1.0, worst
    worst = float(np.max(np.real(poles)))
    return worst < 0.0, worst


def loop_margins(loop, fidelity: str = '') -> LoopMargins:
    """Return gain/phase margins, crossover and closed-loop peak M of an open loop.

    Works for continuous and discrete python-control systems. The margins come from
    python-control's stability_margins on the frequency response over :func:`_grid` (up to
    the Nyquist frequency for a discrete loop); with several gain crossings (a structural
    resonance above 0 dB) the smallest margins are returned. Stability is decided from the
    closed-loop poles, not from the margins.
    """
    dt = loop.dt if loop.dt else 0
    w_max = math.pi / dt * 0.999 if dt else 1.0e3
    w = _grid(loop, w_max)
    fr = control.frd(loop, w)
    with warnings.catch_warnings():
        warnings.filterwarnings('ignore', message='stability_margins')
        gm, pm, _, _, wgc, _ = control.stability_margins(fr)
    stable = closed_loop_stable(loop)[0]
    g = np.squeeze(fr.frdata)
    mag = np.abs(g / (1.0 + g))
    i = int(np.argmax(mag))
    gm_db = 20.0 * math.log10(gm) if gm and np.isfinite(gm) and gm > 0 else math.inf
    return LoopMargins(fidelity, stable, gm_db, float(pm), float(wgc), float(mag[i]),
                       float(w[i]))


def margins(p: AxisLoopParams, fidelity: str = 'rigid', delay_samples: int = 0,
            **kw) -> LoopMargins:
    """Return the margins of the implemented loop on one plant fidelity."""
    return loop_margins(open_loop(p, fidelity, delay_samples, **kw), fidelity)


def check_stable(p: AxisLoopParams, fidelities: Iterable[str] = FIDELITIES,
                 delay_samples: int = 0) -> None:
    """Refuse a loop that is unstable on any fidelity, from its closed-loop poles alone.

    The refusal of :func:`check_design` without its margins: about 20 ms against about
    1.5 s (python-control's margins on the dense frequency grid), so a servo can check a
    run-time change between two samples and leave the margins' warnings to a worker.

    Raises
    ------
    ValueError
        If the closed loop is unstable on any fidelity (the message gives its spectral
        radius).
    """
    for fid in fidelities:
        stable, radius = closed_loop_stable(open_loop(p, fid, delay_samples))
        if not stable:
            raise ValueError(
                f'{p.axis} loop (wc={p.crossover_rad_s} rad/s, tau_r={p.rate_loop_tau_s} s) '
                f'is unstable on the {fid} plant (closed-loop spectral radius '
                f'{radius:.4f}): refused')


def design_notes(p: AxisLoopParams, fidelities: Iterable[str] = FIDELITIES,
                 delay_samples: int = 0, min_phase_margin_deg: float = 30.0,
                 max_peak_m: float = M_SPEC) -> Tuple[Dict[str, LoopMargins], List[str]]:
    """The loop's margins on each fidelity and its notes (a weak margin, the geared plant
    with one train unloaded unstable), raising nothing and warning nothing: what
    :func:`check_design` checks, for a caller that must not touch the process' warnings
    state (a worker thread: ``warnings.catch_warnings`` is not thread-safe)."""
    out, notes = {}, []
    for fid in fidelities:
        m = margins(p, fid, delay_samples)
        out[fid] = m
        if m.stable and (m.phase_margin_deg < min_phase_margin_deg or m.peak_m > max_peak_m):
            notes.append(
                f'{p.axis} loop on the {fid} plant: PM {m.phase_margin_deg:.1f} deg '
                f'(want >= {min_phase_margin_deg}), M {m.peak_m:.2f} (spec <= {max_peak_m})')
    if 'geared' in fidelities:
        # Backlash: when the load exceeds the torque bias one gear train unloads and the
        # drive stiffness halves. A note only: the bias (spec 3.2.7.1) is what prevents it.
        one = replace(p, gear_stiffness_n_m_rad=p.gear_stiffness_n_m_rad / 2.0)
        m = margins(one, 'geared', delay_samples)
        out['geared_one_train'] = m
        if not m.stable:
            load = 2.0 * p.gear_ratio * p.torque_constant_n_m_a * p.torque_bias_a
            notes.append(
                f'{p.axis} loop is unstable on the geared plant with one gear train unloaded '
                f'(K_g/2): keep the net load torque below 2 n K_T bias = {load:.3g} N m')
    return out, notes


def check_design(p: AxisLoopParams, fidelities: Iterable[str] = FIDELITIES,
                 delay_samples: int = 0, min_phase_margin_deg: float = 30.0,
                 max_peak_m: float = M_SPEC) -> Dict[str, LoopMargins]:
    """Check the loop on each fidelity: refuse an unstable one, warn on a weak one.

    Raises
    ------
    ValueError
        If the closed loop is unstable on any fidelity (the message gives the numbers).

    Warns
    -----
    UserWarning
        Each of :func:`design_notes`' notes: a phase margin below ``min_phase_margin_deg``
        or M above ``max_peak_m`` (spec 3.2.4.2.1: M <= 1.4), the geared plant with one
        gear train unloaded unstable.
    """
    out, notes = design_notes(p, fidelities, delay_samples, min_phase_margin_deg,
                              max_peak_m)
    for fid, m in out.items():
        if fid in fidelities and not m.stable:
            raise ValueError(
                f'{p.axis} loop (wc={p.crossover_rad_s} rad/s, tau_r={p.rate_loop_tau_s} s) '
                f'is unstable on the {fid} plant (PM {m.phase_margin_deg:.1f} deg, '
                f'GM {m.gain_margin_db:.1f} dB): refused')
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=2)
    return out


@dataclass(frozen=True)
class WindResponse:
    """The implemented loop's steady response to the gusts (rms values)."""

    boresight_rad: float         # [rad] rms antenna-side angle
    current_a: float             # [A] rms total motor current
    torque_n_m: float            # [N m] rms drive torque at the axis, n K_T i


def wind_response(p: AxisLoopParams, fidelity: str = 'rigid',
                  gust_break_rad_s: float = GUST_BREAK_RAD_S,
                  gust_rms_torque_n_m: float = GUST_RMS_TORQUE_N_M) -> WindResponse:
    """Return the rms boresight error and drive effort from wind gusts (inf if unstable).

    Continuous-time model: plant of ``fidelity``, continuous proportional rate loop, C(s),
    and the gust torque as the OU process of memo Eq. 2.18 (variance beta^2, break wg),
    covariance from the Lyapunov equation (``vla_common.memo.stationary_covariance``).
    """
    a, b, c = plant_matrices(p, fidelity)
    tau1, tau2, ka = p.compensation
    k = 2.0 * p.rate_gain_a_per_rad_s
    n = a.shape[0]
    bi, bw = b[:, :1], b[:, 1:]
    ct, ce = c[:1], c[1:]
    # C(s) states: xi' = Ka e, xf' = (-xf + Ka (tau1 - tau2) e)/tau2, e = -theta_enc.
    # w_cmd = xi + xf ; i = k (w_cmd - tach).
    loop = np.zeros((n + 2, n + 2))
    loop[:n, :n] = a - k * bi @ ct
    loop[:n, n:n + 1] = k * bi
    loop[:n, n + 1:n + 2] = k * bi
    loop[n, :n] = -ka * ce
    loop[n + 1, :n] = -ka * (tau1 - tau2) / tau2 * ce
    loop[n + 1, n + 1] = -1.0 / tau2
    big, g = with_gust(loop, np.concatenate([bw[:, 0], [0.0, 0.0]]), gust_break_rad_s,
                       gust_rms_torque_n_m)
    cov = stationary_covariance(big, g)
    if cov is None:
        return WindResponse(math.inf, math.inf, math.inf)
    _, _, c_ant = plant_matrices(p, fidelity, encoder='antenna')
    sel = np.zeros((1, n + 3))
    sel[0, :n] = c_ant[1]
    cur = np.zeros((1, n + 3))
    cur[0, :n] = -k * ct[0]
    cur[0, n] = cur[0, n + 1] = k
    i_rms = float(math.sqrt((cur @ cov @ cur.T)[0, 0]))
    return WindResponse(float(math.sqrt((sel @ cov @ sel.T)[0, 0])), i_rms,
                        p.gear_ratio * p.torque_constant_n_m_a * i_rms)


def wind_sigma_rad(p: AxisLoopParams, fidelity: str = 'rigid',
                   gust_break_rad_s: float = GUST_BREAK_RAD_S,
                   gust_rms_torque_n_m: float = GUST_RMS_TORQUE_N_M) -> float:
    """Return the rms boresight (antenna-side) angle error from wind gusts [rad]
    (:func:`wind_response`)."""
    return wind_response(p, fidelity, gust_break_rad_s, gust_rms_torque_n_m).boresight_rad


# The plant perturbations of the robustness sweep (issue 14 item 4): (name, fidelity,
# {field: factor}) or {field: value} for the damping; the controller stays nominal.
ROBUSTNESS_CASES = (
    ('nominal', 'flexible', {}),
    ('K_s -30 %', 'flexible', {'structure_stiffness_n_m_rad': 0.7}),
    ('K_s +30 %', 'flexible', {'structure_stiffness_n_m_rad': 1.3}),
    ('zeta 0.01', 'flexible', {'structure_damping_ratio': None}),
    ('zeta 0.05', 'flexible', {'structure_damping_ratio': None}),
    ('J_m -50 %', 'flexible', {'motor_inertia_kg_m2': 0.5}),
    ('J_m +50 %', 'flexible', {'motor_inertia_kg_m2': 1.5}),
    ('geared', 'geared', {}),
    ('geared, one train unloaded', 'geared', {'gear_stiffness_n_m_rad': 0.5}),
)


@dataclass(frozen=True)
class RobustnessRow:
    """One perturbed plant under the nominal controller: margins and balanced disk margin
    (NaN where the closed loop is unstable)."""

    case: str
    plant: AxisLoopParams
    margins: LoopMargins
    disk_margin: float           # [-] alpha of the balanced (skew 0) disk, 1/||(S - T)/2||
    disk_gain_margin: float      # [-] the disk's gain factor (1 + a/2)/(1 - a/2)
    disk_phase_margin_deg: float  # [deg] the disk's phase margin


def perturbed_plant(p: AxisLoopParams, case: str) -> Tuple[str, AxisLoopParams]:
    """The fidelity and plant of the ROBUSTNESS_CASES entry ``case`` around ``p``."""
    for name, fidelity, change in ROBUSTNESS_CASES:
        if name == case:
            kw = {}
            for field, factor in change.items():
                if field == 'structure_damping_ratio':
                    kw[field] = float(name.split()[-1])
                else:
                    kw[field] = getattr(p, field) * factor
            return fidelity, replace(p, **kw)
    raise ValueError(f'robustness case {case!r}: one of '
                     f'{", ".join(c[0] for c in ROBUSTNESS_CASES)}')


def robustness_sweep(p: AxisLoopParams, delay_samples: int = 0) -> List[RobustnessRow]:
    """The nominal controller of ``p`` on every plant of :data:`ROBUSTNESS_CASES`.

    The rate-loop gain and C(z) are designed for ``p``; each case perturbs the plant only
    (closed_rate_loop's ``plant``). The disk margin is python-control's balanced disk
    margin over the loop's frequency grid (:func:`_grid`).
    """
    rows = []
    for case, _, _ in ROBUSTNESS_CASES:
        fidelity, plant = perturbed_plant(p, case)
        loop = open_loop(p, fidelity, delay_samples, plant)
        m = loop_margins(loop, fidelity)
        dm = dgm = dpm = math.nan
        if m.stable:
            w = _grid(loop, math.pi / loop.dt * 0.999)
            dm, dgm, dpm = (float(x) for x in control.disk_margins(loop, w, skew=0.0))
            dgm = 10.0 ** (dgm / 20.0)       # python-control gives it in dB
        rows.append(RobustnessRow(case, plant, m, dm, dgm, dpm))
    return rows


def robustness_text(axis: str, rows: List[RobustnessRow]) -> str:
    """The sweep as a table."""
    lines = [f'{axis}: nominal controller on perturbed plants (flexible unless geared)']
    for r in rows:
        disk = (f'disk margin {r.disk_margin:.3f} (gain x{r.disk_gain_margin:.2f}, phase '
                f'{r.disk_phase_margin_deg:.1f} deg)' if r.margins.stable else 'disk n/a')
        lines.append(f'  {r.case:28s} {margins_text(r.margins)}; {disk}')
    return '\n'.join(lines)


def margins_text(m: LoopMargins) -> str:
    """The margins of a loop in words; n/a where the closed loop is unstable (a margin or
    a peak of an unstable loop means nothing)."""
    if not m.stable:
        return 'stable False: PM n/a, GM n/a, M n/a (the closed loop is unstable)'
    return (f'stable True  PM {m.phase_margin_deg:6.1f} deg GM {m.gain_margin_db:5.1f} dB '
            f'wc {m.crossover_rad_s:6.3f} rad/s M {m.peak_m:.3f} at {m.peak_m_rad_s:.2f} rad/s')


def report(axes: Tuple[str, ...] = ('az', 'el'), crossover_rad_s: float = 1.7,
           lead_ratio: float = 2.5) -> str:
    """Return a text report of margins, M and wind error for both axes (all fidelities)."""
    lines = []
    for r in sorted({2.5, lead_ratio, 2.75, 3.0}):
        mm = loop_margins(memo_open_loop(crossover_rad_s, r), 'memo Eq. 1.15')
        lines.append(f'memo Eq. 1.15 wc={crossover_rad_s} r={r}: PM '
                     f'{mm.phase_margin_deg:.1f} deg at {mm.crossover_rad_s:.3f} rad/s, M '
                     f'{mm.peak_m:.3f} at {mm.peak_m_rad_s:.2f} rad/s')
    arcsec = RAD_TO_ARCSEC
    for axis in axes:
        p = AxisLoopParams.for_axis(axis, crossover_rad_s=crossover_rad_s,
                                    lead_ratio=lead_ratio)
        tau1, tau2, ka = p.compensation
        lines.append(f'{axis}: tau1 {tau1:.4f} s tau2 {tau2:.4f} s Ka {ka:.4f} s^-2, '
                     f'J {p.rigid_inertia_kg_m2:.4e} kg m^2, K_r {p.rate_gain_a_per_rad_s:.4e} '
                     f'A/(rad/s) per motor')
        for tau_r in (0.005, 0.0075, 0.01, 0.02):
            q = replace(p, rate_loop_tau_s=tau_r)
            lc = control.series(control.tf([1.0], [tau_r, 1.0, 0.0]),
                                compensator_tf_continuous(q))
            m = loop_margins(lc, 'continuous')
            lines.append(f'  tau_r {tau_r}: continuous C(s)/(s(tau_r s+1)) PM '
                         f'{m.phase_margin_deg:.1f} deg M {m.peak_m:.3f}')
            for delay, enc in ((0, 'gear_output'), (1, 'gear_output'), (0, 'antenna')):
                for fid in FIDELITIES:
                    if enc == 'antenna' and fid == 'rigid':
                        continue
                    m = margins(q, fid, delay, encoder=enc)
                    lines.append(f'    {fid:8s} delay {delay} enc {enc:11s}: '
                                 + margins_text(m))
            one = replace(q, gear_stiffness_n_m_rad=q.gear_stiffness_n_m_rad / 2.0)
            lines.append('    geared, one train unloaded (K_g/2): '
                         + margins_text(margins(one, 'geared', 0)))
            for fid in FIDELITIES:
                s = wind_sigma_rad(q, fid)
                lines.append(f'    wind 3-sigma {fid:8s} (boresight, wg {GUST_BREAK_RAD_S:g}, '
                             f'beta {GUST_RMS_TORQUE_N_M / FT_LB:.0f} ft-lb): '
                             f'{3 * s * arcsec:.2f} arcsec')
    return '\n'.join(lines)


if __name__ == '__main__':
    print(report())
    for ax in ('az', 'el'):
        print(robustness_text(ax, robustness_sweep(AxisLoopParams.for_axis(ax))))
