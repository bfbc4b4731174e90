"""A state-space (LQG) position loop about the drive's analog rate loop (issue 14 item 2).

Pure core (numpy, scipy; no rclpy). The controller the servo runs when ``controller`` is
'lqg' in :class:`vla_servo.axis_loop.AxisLoopParams`; the memo's lead-lag loop stays the
default.

The design model is the axis as the drive and the position loop see it:

* the memo's flexible axis (:func:`vla_servo.design.plant_matrices` 'flexible', memo Eq.
  1.35-1.38) driven by the total motor current, with two disturbance torques on the
  antenna: the gust, the first-order Markov process of memo Eq. 2.18 (break wg, rms beta),
  and a slowly wandering bias (a random walk: the mean wind, which the spec's gust model
  leaves out, memo Eq. 2.11);
* the drive's analog rate loop (spec 3.2.4.1) closed at the drive step h, as vla_plant runs
  it: the current held over each step is 2 K_r (w_cmd - w_tach) (plus the acceleration
  feedforward, which the deviation model leaves out);
* lifted to the position period T: the rate command held over the period, the sensors read
  once per sample.

The measurements at sample k are the encoder, the tachometer and the rate the motor
currents tell: the drive's current over the step before the sample is 2 K_r (w_cmd,k-1 -
w_tach(t_k - h)), so w_tach(t_k - h) = w_cmd,k-1 - i_k / (2 K_r), which the model gives
exactly as c_t A_h^-1 (x_k - B_h u_k-1) (A_h, B_h: one drive step of the closed rate loop).
The noise variances are the encoder quantum q^2/12 (17 bits), the tachometer's and twice
the current sense noise over (2 K_r)^2.

The controller: a Kalman filter (the filtered estimate, no computation delay, as the
batch exchanges) of the shaft, structure and both torques; an integrator of the estimated
boresight deviation (so that a steady torque or a modelling error leaves no steady
boresight error); and the discrete LQR of boresight^2 + w_I x_I^2 + rho (i_mean / i_ref)^2
on [shaft, structure, gust, x_I], i_mean the mean current over the period and i_ref the
rated current of both motors. The bias torque is not fed back: the integrator removes its
effect (its estimate keeps the boresight estimate unbiased). The loop works in deviations
from the commanded trajectory; the rate and acceleration feedforward of AxisLoop carry the
trajectory itself, so the type-2 tracking is the memo loop's.

Solved in scaled units (angles arcsec, torques in units of beta, currents in units of
i_ref): in SI the Riccati equations span many decades.
"""

from dataclasses import dataclass, replace
from functools import lru_cache
import math
from typing import List, Optional, Tuple

import numpy as np
from scipy.linalg import expm, solve_discrete_are, solve_discrete_lyapunov

from vla_common.memo import FIDELITIES, FT_LB, GUST_BREAK_RAD_S, GUST_RMS_TORQUE_N_M
from vla_common.units import RAD_TO_ARCSEC
from vla_servo.axis_loop import AxisLoopParams
from vla_servo.design import ROBUSTNESS_CASES, perturbed_plant, plant_matrices, wind_response
from vla_servo.h2_bound import LOOP_RATE_SENSORS, bound_at_torque

STATES = ('q_m', 'w_m', 'theta', 'w', 'T_gust', 'T_bias')
BIAS_DRIFT_PER_S = 0.01    # [beta^2/s] the bias' random-walk intensity: it wanders by one
#                            beta in about 100 s (slow against the gusts' 1/wg = 2.8 s)
ENGAGE_BIAS_SPREAD = 10.0  # [beta] the bias torque's spread on engaging: the mean wind of
#                            the 20/30 mph preset is 6.7 beta (vla_plant WindParams)
ENCODER_BITS = 17          # spec 3.2.6
# the sensors' noise as vla_plant's AxisParams has it (tach_noise_rad_s, current_noise_a;
# test_servo_lqg checks they agree): what the closed-loop figures are computed with
SENSOR_TACH_NOISE_RAD_S = 2.0e-6
SENSOR_CURRENT_NOISE_A = 0.01


@dataclass(frozen=True)
class LiftedAxis:
    """The rate-loop-closed axis over one position period (SI): x_k+1 = A x_k + B u_k + w,
    y_k = C x_k + v (y: encoder, tach, the current's rate with its known part removed)."""

    a: np.ndarray
    b: np.ndarray
    q: np.ndarray                 # process-noise covariance over the period
    c: np.ndarray                 # [encoder, tach, current's rate] rows
    r: np.ndarray                 # measurement-noise covariance
    c_boresight: np.ndarray       # antenna angle row
    current_rows: Tuple[Tuple[np.ndarray, float], ...]   # per drive step j: i_j = c x + d u
    current_offset: float         # [-] y_cur = w_tach(t_k - h) + current_offset u_k-1
    kr2: float                    # [A/(rad/s)] 2 K_r, total current per rate error
    period_s: float


def lifted_axis(p: AxisLoopParams, fidelity: str = 'flexible',
                gust_break_rad_s: float = GUST_BREAK_RAD_S,
                gust_rms_torque_n_m: float = GUST_RMS_TORQUE_N_M, bias: bool = True,
                tach_noise_rad_s: Optional[float] = None,
                current_noise_a: Optional[float] = None) -> LiftedAxis:
    """The axis of ``p`` (plant ``fidelity``) with its drive's rate loop closed at the drive
    step, the gust (and, with ``bias``, the bias torque) appended, lifted to the position
    period (module docstring). The sensor noise is ``p``'s filter noise unless given."""
    if p.rate_loop_ki_per_s != 0.0:
        raise ValueError(f'rate_loop_ki_per_s={p.rate_loop_ki_per_s!r}: the LQG design '
                         'models the proportional rate loop only (0)')
    a0, b0, c0 = plant_matrices(p, fidelity)
    _, _, c_ant = plant_matrices(p, fidelity, encoder='antenna')
    n0 = a0.shape[0]
    nd = 2 if bias else 1
    n = n0 + nd
    a = np.zeros((n, n))
    a[:n0, :n0] = a0
    for j in range(nd):
        a[:n0, n0 + j] = b0[:, 1]      # both torques act on the antenna
    a[n0, n0] = -gust_break_rad_s
    b_i = np.zeros((n, 1))
    b_i[:n0, 0] = b0[:, 0]
    w = np.zeros((n, n))
    w[n0, n0] = 2.0 * gust_break_rad_s * gust_rms_torque_n_m ** 2           # memo Eq. 2.18
    if bias:
        w[n0 + 1, n0 + 1] = BIAS_DRIFT_PER_S * gust_rms_torque_n_m ** 2
    h = p.drive_step_s
    m = p.drive_steps_per_period
    zoh = expm(np.block([[a, b_i], [np.zeros((1, n + 1))]]) * h)
    a_h, b_h = zoh[:n, :n], zoh[:n, n:]
    van = expm(np.block([[-a, w], [np.zeros((n, n)), a.T]]) * h)
    q_h = a_h @ van[:n, n:]
    q_h = 0.5 * (q_h + q_h.T)
    kr2 = p.motors * p.rate_gain_a_per_rad_s
    c_t = np.zeros((1, n))
    c_t[0, :n0] = c0[0]
    a1 = a_h - kr2 * b_h @ c_t          # one drive step of the closed rate loop
    b1 = kr2 * b_h
    powers = [np.eye(n)]
    for _ in range(m):
        powers.append(a1 @ powers[-1])
    s = [np.zeros((n, 1))]
    qs = np.zeros((n, n))
    for j in range(m):
        s.append(s[-1] + powers[j] @ b1)
        qs = qs + powers[j] @ q_h @ powers[j].T
    c_e = np.zeros((1, n))
    c_e[0, :n0] = c0[1]
    c_cur = c_t @ np.linalg.inv(a1)
    c = np.vstack([c_e, c_t, c_cur])
    q_enc = 2.0 * math.pi / 2 ** ENCODER_BITS
    tach = p.lqg_tach_noise_rad_s if tach_noise_rad_s is None else tach_noise_rad_s
    cur = p.lqg_current_noise_a if current_noise_a is None else current_noise_a
    r = np.diag([q_enc ** 2 / 12.0, tach ** 2, p.motors * (cur / kr2) ** 2])
    rows = tuple((-kr2 * c_t @ powers[j], float(kr2 * (1.0 - (c_t @ s[j])[0, 0])))
                 for j in range(m))
    cb = np.zeros((1, n))
    cb[0, :n0] = c_ant[1]
    return LiftedAxis(powers[m], s[m], qs, c, r, cb, rows,
                      float((c_t @ np.linalg.inv(a1) @ b1)[0, 0]), kr2, p.position_period_s)


def _scale(n0: int, nd: int, gust_rms_torque_n_m: float) -> np.ndarray:
    return np.diag([RAD_TO_ARCSEC] * n0 + [1.0 / gust_rms_torque_n_m] * nd)


@dataclass(frozen=True)
class LqgDesign:
    """The controller of one axis in scaled units (arcsec, arcsec/s, beta; module
    docstring): estimate x (STATES), controller states e = [z_f, x_I] (the low-passed
    boresight estimate [arcsec] and its integral [arcsec s]), command u [arcsec/s]:
    u = -k x_f - k_e e;  e+ = E e + F theta_f."""

    params: AxisLoopParams
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    k: np.ndarray                 # (1, 6) state-feedback gain on the filtered estimate
    k_e: np.ndarray               # (1, 2) gain on the controller states
    k_u: float                    # gain on the held command u_k-1
    e_a: np.ndarray               # (2, 2) E
    e_b: np.ndarray               # (2,) F
    m: np.ndarray                 # (6, 3) filter update gain (steady state)
    q: np.ndarray                 # process-noise covariance over a period
    r: np.ndarray                 # measurement-noise covariance
    p_engage: np.ndarray          # the predicted covariance the filter starts from
    c_boresight: np.ndarray
    current_offset: float
    kr2: float
    period_s: float


@lru_cache(maxsize=32)
def design(p: AxisLoopParams, gust_break_rad_s: float = GUST_BREAK_RAD_S,
           gust_rms_torque_n_m: float = GUST_RMS_TORQUE_N_M) -> LqgDesign:
    """The LQG controller of ``p`` for the worst-case gusts; cached (the parameters are
    frozen).

    The regulator weighs the boresight through a first-order low pass (break
    ``lqg_performance_break_rad_s``): the gusts' power lies below it, and a regulator that
    does not chase the boresight at the structural mode leaves the loop's gain there low,
    which is what keeps it stable when K_s, the damping or J_m differ from the model.
    """
    rho, w_int = p.lqg_torque_weight, p.lqg_integral_weight
    model = lifted_axis(p, 'flexible', gust_break_rad_s, gust_rms_torque_n_m)
    sc = _scale(4, 2, gust_rms_torque_n_m)
    inv = np.linalg.inv(sc)
    i_ref = p.motors * p.rated_current_a
    a = sc @ model.a @ inv
    b = sc @ model.b / RAD_TO_ARCSEC
    cb = model.c_boresight @ inv * RAD_TO_ARCSEC
    t = model.period_s
    alpha = math.exp(-p.lqg_performance_break_rad_s * t)
    e_a = np.array([[alpha, 0.0], [t, 1.0]])
    e_b = np.array([1.0 - alpha, 0.0])
    # the regulator on [q_m, w_m, theta, w, T_gust, z_f, x_I] (the bias is uncontrollable)
    nc = 5
    ac = np.zeros((nc + 3, nc + 3))
    ac[:nc, :nc] = a[:nc, :nc]
    ac[nc:nc + 2, :nc] = np.outer(e_b, cb[0, :nc])
    ac[nc:nc + 2, nc:nc + 2] = e_a
    bc = np.vstack([b[:nc], [[0.0], [0.0], [1.0]]])     # u_prev+ = u
    ci = np.mean([row @ inv for row, _ in model.current_rows], axis=0) / i_ref
    di = float(np.mean([d for _, d in model.current_rows])) / RAD_TO_ARCSEC / i_ref
    ci = np.hstack([ci[:, :nc], [[0.0, 0.0, 0.0]]])
    q = rho * ci.T @ ci
    q[nc, nc] += 1.0
    q[nc + 1, nc + 1] += w_int
    w_du = p.lqg_rate_step_weight          # on (u - u_prev)^2
    q[nc + 2, nc + 2] += w_du
    r = np.array([[rho * di * di + w_du + p.lqg_rate_weight]])
    cross = rho * ci.T * di
    cross[nc + 2, 0] -= w_du
    pc = solve_discrete_are(ac, bc, q, r, s=cross)
    kc = np.linalg.solve(r + bc.T @ pc @ bc, bc.T @ pc @ ac + cross.T)
    k = np.zeros((1, 6))
    k[0, :nc] = kc[0, :nc]
    c = model.c @ inv * RAD_TO_ARCSEC
    rs = model.r * RAD_TO_ARCSEC ** 2
    qd = sc @ model.q @ sc.T
    pp = solve_discrete_are(a.T, c.T, qd, rs)
    gain = pp @ c.T @ np.linalg.inv(c @ pp @ c.T + rs)
    # On engaging, the torques on the antenna are unknown (the brakes held them): the
    # filter starts from the steady covariance plus their spread, each with the deflection
    # it holds in static equilibrium (theta - q_m = T / K_s), and its gain converges from
    # there (a time-varying filter)
    defl = gust_rms_torque_n_m / p.structure_stiffness_n_m_rad * RAD_TO_ARCSEC  # ["/beta]
    p0 = pp.copy()
    for index, spread in ((4, 1.0), (5, ENGAGE_BIAS_SPREAD)):
        v = np.zeros(6)
        v[2], v[index] = defl, 1.0
        p0 += spread ** 2 * np.outer(v, v)
    return LqgDesign(p, a, b, c, k, kc[:, nc:nc + 2], float(kc[0, nc + 2]), e_a, e_b, gain,
                     qd, rs, p0, cb, model.current_offset, model.kr2, t)


@dataclass(frozen=True)
class LqgFigures:
    """The closed loop's steady response to the gusts (3-sigma boresight, rms torque)."""

    stable: bool
    boresight_3sigma_arcsec: float
    torque_rms_ft_lb: float
    spectral_radius: float


def figures(d: LqgDesign, fidelity: str = 'flexible',
            plant: Optional[AxisLoopParams] = None,
            gust_rms_torque_n_m: float = GUST_RMS_TORQUE_N_M,
            gust_break_rad_s: float = GUST_BREAK_RAD_S,
            tach_noise_rad_s: float = SENSOR_TACH_NOISE_RAD_S,
            current_noise_a: float = SENSOR_CURRENT_NOISE_A) -> LqgFigures:
    """The steady closed loop of the controller ``d`` (its steady filter gain) on
    ``plant`` (default its own) of ``fidelity`` in the gusts (no bias), with the sensors'
    noise, from the discrete Lyapunov equation of [true state, predicted estimate,
    controller states, held command]; the rms current averages the drive steps' currents.

    The true plant is lifted at the drive step of ``d``'s parameters, with the
    controller's rate-loop gain (a perturbed plant under the nominal electronics).
    """
    pn = d.params
    pt = plant or pn
    true = lifted_axis(replace(pt, rate_loop_tau_s=pn.rate_loop_tau_s * (
        pt.rigid_inertia_kg_m2 / pn.rigid_inertia_kg_m2)), fidelity, gust_break_rad_s,
        gust_rms_torque_n_m, bias=False, tach_noise_rad_s=tach_noise_rad_s,
        current_noise_a=current_noise_a)
    nt = true.a.shape[0]
    sc = _scale(nt - 1, 1, gust_rms_torque_n_m)
    inv = np.linalg.inv(sc)
    at, bt = sc @ true.a @ inv, sc @ true.b / RAD_TO_ARCSEC
    ct = true.c @ inv * RAD_TO_ARCSEC
    cbt = true.c_boresight @ inv * RAD_TO_ARCSEC
    qt = sc @ true.q @ sc.T
    rs = true.r * RAD_TO_ARCSEC ** 2
    n = d.a.shape[0]
    eye = np.eye(n)
    mg, k, ke = d.m, d.k, d.k_e
    # the controller adds its own offset times u_k-1 to the current's rate; the truth
    # subtracts the true plant's (equal on the nominal plant)
    e3 = (-mg[:, 2] * (true.current_offset - d.current_offset))[:, None]
    fx, fp, fv = mg @ ct, eye - mg @ d.c, mg
    # u = -k x_f - k_e e, x_f = fx x + fp x_p + e3 u_prev + fv v
    ux, up, ue, uu, uv = -k @ fx, -k @ fp, -ke, -k @ e3 - d.k_u, -k @ fv
    cb = d.c_boresight
    eb = d.e_b[:, None]
    z = np.zeros
    big = np.block([
        [at + bt @ ux, bt @ up, bt @ ue, bt @ uu],
        [d.a @ fx + d.b @ ux, d.a @ fp + d.b @ up, d.b @ ue, d.a @ e3 + d.b @ uu],
        [eb @ cb @ fx, eb @ cb @ fp, d.e_a, eb @ cb @ e3],
        [ux, up, ue, uu]])
    nv = ct.shape[0]
    g = np.block([[np.eye(nt), bt @ uv],
                  [z((n, nt)), d.a @ fv + d.b @ uv],
                  [z((2, nt)), eb @ cb @ fv],
                  [z((1, nt)), uv]])
    noise = np.block([[qt, z((nt, nv))], [z((nv, nt)), rs]])
    radius = float(max(abs(np.linalg.eigvals(big))))
    if radius >= 1.0:
        return LqgFigures(False, math.inf, math.inf, radius)
    cov = solve_discrete_lyapunov(big, g @ noise @ g.T)
    var_b = float((cbt @ cov[:nt, :nt] @ cbt.T)[0, 0])
    sel_u = np.hstack([ux, up, ue, uu])
    var_i: List[float] = []
    for row, dj in true.current_rows:
        rj = np.hstack([row @ inv, z((1, n + 3))]) + dj / RAD_TO_ARCSEC * sel_u
        var_i.append(float((rj @ cov @ rj.T)[0, 0])
                     + (dj / RAD_TO_ARCSEC) ** 2 * float((uv @ rs @ uv.T)[0, 0]))
    nkt = pn.gear_ratio * pn.torque_constant_n_m_a
    return LqgFigures(True, 3.0 * math.sqrt(var_b),
                      nkt * math.sqrt(float(np.mean(var_i))) / FT_LB, radius)


def check_design(p: AxisLoopParams) -> dict:
    """Check the LQG of ``p`` on each plant fidelity, as the memo's loop is checked
    (``design.check_stable``): refuse one unstable on any; return the figures by fidelity.

    Raises
    ------
    ValueError
        If the closed loop is unstable on a fidelity (the message names it and gives the
        spectral radius). A warning only, as before, let a run-time change make the
        antenna oscillate on the rigid or geared plant (review finding).
    """
    d = design(p)
    out = {fid: figures(d, fid) for fid in FIDELITIES}
    bad = [f'the {fid} plant{" (its design model)" if fid == "flexible" else ""} (spectral '
           f'radius {f.spectral_radius:.3f})' for fid, f in out.items() if not f.stable]
    if bad:
        raise ValueError(f'{p.axis} LQG is unstable on {" and ".join(bad)}: refused')
    return out


def report(axes=('az', 'el')) -> str:
    """The LQG of each axis beside the memo's loop and the bound at the same torque, and
    on every plant of the robustness sweep."""
    lines = []
    for axis in axes:
        p = AxisLoopParams.for_axis(axis, controller='lqg')
        d = design(p)
        f = figures(d)
        memo = wind_response(p, 'flexible')
        bound = bound_at_torque(p, f.torque_rms_ft_lb)
        bound50 = bound_at_torque(p, f.torque_rms_ft_lb, LOOP_RATE_SENSORS, sampled=True)
        lines.append(
            f'{axis}: LQG {f.boresight_3sigma_arcsec:.1f} arcsec 3-sigma at '
            f'{f.torque_rms_ft_lb:.0f} ft-lb rms (flexible, worst-case gusts); memo loop '
            f'{3 * memo.boresight_rad * RAD_TO_ARCSEC:.1f} at {memo.torque_n_m / FT_LB:.0f}; '
            f'the bound at the LQG\'s torque {bound.boresight_3sigma_arcsec:.1f} '
            f'(sampled at 50 Hz {bound50.boresight_3sigma_arcsec:.1f})')
        for case, _, _ in ROBUSTNESS_CASES + (('rigid', 'rigid', {}),):
            fid, plant = ('rigid', p) if case == 'rigid' else perturbed_plant(p, case)
            g = figures(d, fid, plant)
            lines.append(f'  {case:28s} ' + (
                f'stable, {g.boresight_3sigma_arcsec:6.1f} arcsec at '
                f'{g.torque_rms_ft_lb:7.0f} ft-lb' if g.stable else
                f'unstable (spectral radius {g.spectral_radius:.3f})'))
    return '\n'.join(lines)


class LqgLaw:
    """The controller of :func:`design` at run time, one call of each per position-loop
    sample: :meth:`observe` (the filter), :meth:`command` (the regulator, while the law
    is in command) and :meth:`applied` (the command the drive holds).

    Inputs are deviations from the commanded trajectory in SI (encoder minus command,
    tach minus commanded rate, the current's rate minus commanded rate); commands are
    rate-command deviations [rad/s]. The filter runs whoever commands, on the command
    the drive actually holds (after the rate limit and the limit clamp), so a clipped or
    another law's command winds nothing up.
    """

    def __init__(self, d: LqgDesign):
        """Build disengaged."""
        self.design = d
        self._k = d.k[0]
        self._ke = d.k_e[0]
        self.reset()

    def reset(self) -> None:
        """Disengage: the next :meth:`observe` starts the filter from its measurement."""
        self._xp = None               # predicted estimate (scaled)
        self._xf = None               # filtered estimate
        self._p = self.design.p_engage      # predicted covariance
        self._pf = None
        self._steady = False          # the gain has converged to the steady one
        self._samples = 0
        self._e = None                # [z_f arcsec, x_I arcsec s] while in command
        self._u_prev = 0.0            # [arcsec/s] the held command deviation

    def release(self) -> None:
        """Stop commanding (another law takes over); the filter goes on, and the next
        :meth:`command` is bumpless again."""
        self._e = None

    @property
    def in_command(self) -> bool:
        """The regulator has commanded since the last reset."""
        return self._e is not None

    def observe(self, encoder_dev_rad: float, tach_dev_rad_s: float,
                current_rate_dev_rad_s: float, u_held_rad_s: float,
                current_valid: bool = True) -> None:
        """Filter one sample. ``u_held_rad_s`` is the deviation the drive held over the
        last period; after a reset the estimate starts at the measured shaft (antenna
        on the shaft, no torque) with the engaging covariance (:func:`design`).
        ``current_valid`` false: the drive is outside the model (a gear train crossing
        its backlash), the current's rate is left out of this sample."""
        d = self.design
        y = np.array([encoder_dev_rad, tach_dev_rad_s, current_rate_dev_rad_s]) \
            * RAD_TO_ARCSEC
        if self._xp is None:
            self._xp = np.array([y[0], y[1], y[0], y[1], 0.0, 0.0])
        self._u_prev = u_held_rad_s * RAD_TO_ARCSEC
        y[2] += d.current_offset * self._u_prev
        if self._steady and current_valid:
            self._xf = self._xp + d.m @ (y - d.c @ self._xp)
            return
        rows = slice(None) if current_valid else slice(0, 2)
        c, y = d.c[rows], y[rows]
        pc = self._p @ c.T
        gain = np.linalg.solve(c @ pc + d.r[rows, rows], pc.T).T
        self._xf = self._xp + gain @ (y - c @ self._xp)
        self._pf = self._p - gain @ pc.T
        self._samples += 1
        if current_valid and self._samples % 50 == 0:
            # converged: the steady gain from here (a matrix-vector product per sample)
            self._steady = bool(np.max(np.abs(gain - d.m)) <= 1e-4 * np.max(np.abs(d.m)))

    def command(self, u_bumpless_rad_s: float, hold_integral: bool = False) -> float:
        """The regulator's command deviation [rad/s] for the sample just observed. Its
        first call after a reset sets the integral so that the command is
        ``u_bumpless_rad_s`` (bumpless transfer). ``hold_integral``: the command
        saturates the way the error pushes (anti-windup)."""
        d = self.design
        xf = self._xf
        theta = float(d.c_boresight[0] @ xf)
        if self._e is None:
            x_int = -(u_bumpless_rad_s * RAD_TO_ARCSEC + float(self._k @ xf)
                      + self._ke[0] * theta + d.k_u * self._u_prev) / self._ke[1]
            self._e = np.array([theta, x_int])
        u = -float(self._k @ xf) - float(self._ke @ self._e) - d.k_u * self._u_prev
        x_int = self._e[1]
        self._e = d.e_a @ self._e + d.e_b * theta
        if hold_integral:
            self._e[1] = x_int
        return u / RAD_TO_ARCSEC

    def applied(self, u_rad_s: float) -> None:
        """The command deviation the drive holds until the next sample [rad/s]: predict."""
        d = self.design
        self._u_prev = u_rad_s * RAD_TO_ARCSEC
        self._xp = d.a @ self._xf + d.b[:, 0] * self._u_prev
        if self._steady:
            return
        p = d.a @ self._pf @ d.a.T + d.q
        self._p = 0.5 * (p + p.T)


if __name__ == '__main__':
    print(report())
