"""Analytic wind-gust pointing error of the memo's servo models (pure core, no rclpy).

The memo (VLA Antenna Memorandum No. 3, Sections I-IV) predicts the wind-gust error of
three linear axis models:

* ``rigid``: antenna, gear train and motor as one inertia J (memo Eq. 1.17-1.24).
* ``flexible``: a spring K_s and damper f between the motor (referred through the gears)
  and the antenna inertia J_a (memo Eq. 1.35-1.38, Fig. 1.4-1.5).
* ``gear``: the flexible model plus the gear-train spring K_g between motor and a
  massless gear-output node, and an optional tachometer at the gear output
  (memo Eq. 1.45-1.48, Fig. 1.6-1.7).

All models are built here as state space from the physical equations (seed-reading.md:
the printed coefficient lists Eq. 1.40-1.41 are partly garbled and are not used). The
wind torque is an Ornstein-Uhlenbeck process with rms ``beta`` and break ``wg``
(memo Eq. 2.14-2.18: autocorrelation beta^2 exp(-wg |tau|)); its shaping filter is
appended to the closed loop and the stationary covariance comes from a Lyapunov
equation. For the rigid model the memo's closed form I5 (Eq. 3.9-3.11) is implemented
as printed, as a cross-check.

Compensation (memo Eq. 1.15 read as in seed-reading.md, Eq. 1.30-1.32):
G(s) = Ka (tau1 s + 1) / (s^2 (tau2 s + 1)), tau1 = 2.5/wc, tau2 = 1/(tau1 wc^2),
Ka = 2.5/tau1^2; the compensator G1 carries a zero at 1/tau_m cancelling the motor pole.

Modelling decisions (stated once, used everywhere):

* tau_m is, by default (``tau_m_inertia='total'``), the memo's Eq. 1.22 motor time
  constant of the whole axis, tau_m = J R_a/(K_v K_T n^2) with J = J_a + 2 n^2 J_m. The
  back-emf damping at the motor shaft is then b = K_T K_v/R_a = J/(n^2 tau_m), and the
  compensator zero sits at 1/tau_m in every model, so the flexible and gear models reduce
  exactly to Eq. 1.24 as K_s, K_g -> infinity. The memo defines tau_m a second time, for
  the spring models, with the motors alone (Eq. 1.42, tau_m = J_m R_a/(K_T K_v):
  ``tau_m_inertia='motor'``, b = 2 J_m/tau_m for the two motors); with the nominal
  inertias the two differ by the factor J/(2 n^2 J_m) = 1.25, and the studies report both.
* The tachometer gain ``k_tach`` is dimensionless: the tachometer voltage is
  k_tach n K_v times the gear-output rate, so k_tach = 1 doubles the back-emf damping
  (the memo does not print its tachometer gain or Fig. 1.7).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control
import numpy as np
from scipy import linalg

from vla_common import memo
from vla_common.units import RAD_TO_ARCSEC

MODELS = ('rigid', 'flexible', 'gear')
TAU_M_INERTIAS = ('total', 'motor')   # memo Eq. 1.22, Eq. 1.42
MECHANICS = dict(zip(MODELS, memo.FIDELITIES))   # the memo module's names of the models


@dataclass(frozen=True)
class WindModelParams(memo.AxisQuantities):
    """Parameters of one axis model and of the gust torque (SI; memo values converted).

    Raises
    ------
    ValueError
        If a value is not finite or outside its physical range, naming it.
    """

    model: str = 'rigid'                 # one of MODELS (memo Fig. 1.2 / 1.5 / 1.7)
    crossover_rad_s: float = memo.MEMO_CROSSOVER_RAD_S    # [rad/s] crossover (memo Eq. 1.28-1.32)
    tau_m_s: float = 0.005               # [s] motor time constant (memo Eq. 1.22, or
    #                                      Eq. 1.42: tau_m_inertia)
    axis_inertia_kg_m2: float = memo.AXIS_INERTIA_KG_M2['az']   # [kg m^2] J_a (Eq. 1.43)
    motor_inertia_kg_m2: float = memo.MOTOR_INERTIA_KG_M2  # [kg m^2] J_m of one motor's
    #                                      rotor+pinion (brief); the axis has two
    gear_ratio: float = memo.GEAR_RATIO  # [-] n (memo Eq. 1.43)
    structure_stiffness_n_m_rad: float = memo.STRUCTURE_STIFFNESS_N_M_RAD['az']   # [N m/rad]
    #                                      K_s, the antenna spring (Eq. 1.43)
    structure_damping_ratio: float = memo.STRUCTURE_DAMPING_RATIO   # [-] zeta, f = 2 zeta
    #                                      sqrt(K_s J_a) (memo Eq. 1.44)
    gear_stiffness_n_m_rad: float = memo.GEAR_STIFFNESS_N_M_RAD   # [N m/rad] K_g, the gear
    #                                      train (Eq. 1.45-1.48)
    k_tach: float = 0.0                  # [-] tachometer gain, see module docstring
    gust_break_rad_s: float = memo.GUST_BREAK_RAD_S   # [rad/s] wg, gust break (spec 3.2.8)
    gust_rms_torque_n_m: float = memo.GUST_RMS_TORQUE_N_M   # [N m] beta, rms (spec 3.2.8)
    tau_m_inertia: str = 'total'         # the inertia in tau_m: 'total' J (Eq. 1.22) or
    #                                      'motor' J_m alone (Eq. 1.42); module docstring
    motor_zero: bool = True              # compensator zero at 1/tau_m (memo Fig. 1.2 G1);
    #                                      False: C(s) = Ka (tau1 s+1)/(s (tau2 s+1)), the
    #                                      vla_servo rate-loop design (tau_m = tau_r)

    def __post_init__(self):
        """Validate every field."""
        if self.model not in MODELS:
            raise ValueError(f'model={self.model!r}: must be one of {MODELS}')
        positive = ('crossover_rad_s', 'tau_m_s', 'axis_inertia_kg_m2', 'motor_inertia_kg_m2',
                    'gear_ratio', 'structure_stiffness_n_m_rad', 'structure_damping_ratio',
                    'gear_stiffness_n_m_rad', 'gust_break_rad_s', 'gust_rms_torque_n_m')
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'{name}={value!r}: must be finite and > 0')
        if self.tau_m_inertia not in TAU_M_INERTIAS:
            raise ValueError(f'tau_m_inertia={self.tau_m_inertia!r}: must be one of '
                             f'{TAU_M_INERTIAS}')
        if not isinstance(self.motor_zero, bool):
            raise ValueError(f'motor_zero={self.motor_zero!r}: must be a bool')
        if not (math.isfinite(self.k_tach) and self.k_tach >= 0.0):
            raise ValueError(f'k_tach={self.k_tach!r}: must be finite and >= 0')

    def replace(self, **changes) -> 'WindModelParams':
        """Return a copy with ``changes`` applied (validated)."""
        return dataclasses.replace(self, **changes)

    @property
    def backemf_damping(self) -> float:
        """Motor-shaft damping b = K_T K_v/R_a [N m s/rad]: J/(n^2 tau_m) (Eq. 1.22) or
        J_m/tau_m (Eq. 1.42, J_m of both motors), as ``tau_m_inertia`` says."""
        if self.tau_m_inertia == 'motor':
            return self.motors * self.motor_inertia_kg_m2 / self.tau_m_s
        return self.rigid_inertia_kg_m2 / (self.gear_ratio ** 2 * self.tau_m_s)


def compensator(crossover_rad_s: float) -> tuple[float, float, float]:
    """Return (tau1_s, tau2_s, ka_s2) for crossover ``crossover_rad_s`` [rad/s] (Eq. 1.30-1.32).

    Parameters
    ----------
    crossover_rad_s : float
        Crossover frequency [rad/s].
    """
    return memo.compensation_constants(crossover_rad_s)


def _require_eq_1_22(p: WindModelParams) -> None:
    """Eq. 1.24 and its I5 integral are written with Eq. 1.22's tau_m (the whole axis's J)."""
    if p.tau_m_inertia != 'total':
        raise ValueError(f'tau_m_inertia={p.tau_m_inertia!r}: Eq. 1.24 and its I5 closed '
                         "form are written with Eq. 1.22's tau_m ('total')")


def rigid_tf(p: WindModelParams) -> control.TransferFunction:
    """theta/T_w of the rigid model, memo Eq. 1.24 as printed [rad/(N m)].

    Parameters
    ----------
    p : WindModelParams
        Model parameters; J = J_a + 2 n^2 J_m [kg m^2], tau_m [s] (Eq. 1.22's, with J),
        wc [rad/s].
    """
    _require_eq_1_22(p)
    tau1, tau2, ka = compensator(p.crossover_rad_s)
    tm = p.tau_m_s
    j = p.rigid_inertia_kg_m2
    num = [1.0 / (tau2 * j) * tau2, 1.0 / (tau2 * j), 0.0]
    den = [1.0, 1.0 / tau2 + 1.0 / tm, (1.0 / tau2) * (1.0 / tm + ka * tau1),
           ka / tau2 * (tau1 + tm) / tm, ka / (tm * tau2)]
    return control.tf(num, den)


def _compensator_ss(p: WindModelParams) -> control.StateSpace:
    """C(s) = Ka (tau1 s + 1)(tau_m s + 1)/(s (tau2 s + 1)) (memo Fig. 1.2 G1 / (n K_v)).

    Without ``motor_zero`` the (tau_m s + 1) factor is left out.
    """
    tau1, tau2, ka = compensator(p.crossover_rad_s)
    tm = p.tau_m_s
    num = ka * np.polymul([tau1, 1.0], [tm, 1.0] if p.motor_zero else [1.0])
    return control.tf2ss(control.tf(num, [tau2, 1.0, 0.0]))


def _plant_ss(p: WindModelParams) -> control.StateSpace:
    """Open-loop drive + structure from the physical equations.

    Inputs [T_w (N m), v (N m, motor torque demand from the controller)]; outputs
    [theta (rad), tachometer rate at the gear output (rad/s)]. The back-emf damping
    -b theta1' of Eq. 1.18/1.35 is inside the plant.
    """
    n = p.gear_ratio
    m = memo.axis_mechanics(MECHANICS[p.model], p.axis_inertia_kg_m2,
                            p.motor_side_inertia_kg_m2, p.structure_stiffness_n_m_rad,
                            p.structure_damper_n_m_s_rad, p.gear_stiffness_n_m_rad)
    # the back-emf damping of Eq. 1.18/1.35 on the drive body: n^2 b at the axis
    a = m.a.copy()
    a[:, m.i_drive_rate] -= n * n * p.backemf_damping * m.b[:, 0]
    # inputs [T_w, v]: the motors' torque v reaches the axis as n v
    bm = np.column_stack([m.b[:, 1], n * m.b[:, 0]])
    # the gear-output rate; the flexible model has no tachometer (memo Fig. 1.5): its row
    # is the antenna rate
    rate = m.unit_row(m.i_boresight_rate) if p.model == 'flexible' else m.shaft_rate_row
    c = np.vstack([m.unit_row(m.i_boresight), rate])
    return control.ss(a, bm, c, np.zeros((2, 2)))


def closed_loop_ss(p: WindModelParams) -> control.StateSpace:
    """Closed loop from T_w [N m] to theta [rad] (SISO state space).

    The controller is v = -b n (C(s) theta + k_tach theta2'), i.e. the armature
    voltage e_a = -n K_v (C(s) theta + k_tach theta2') of memo Fig. 1.2/1.7 times K_T/R_a.

    Parameters
    ----------
    p : WindModelParams
        Model parameters.
    """
    plant = _plant_ss(p)
    comp = _compensator_ss(p)
    gain = p.backemf_damping * p.gear_ratio
    nc = comp.nstates
    # controller: inputs [theta, tach], outputs [0 (onto T_w), v]
    ak, bk = comp.A, np.hstack([comp.B, np.zeros((nc, 1))])
    ck = np.vstack([np.zeros((1, nc)), gain * comp.C])
    dk = np.array([[0.0, 0.0], [gain * comp.D[0, 0], gain * p.k_tach]])
    ctrl = control.ss(ak, bk, ck, dk)
    loop = control.feedback(plant, ctrl, sign=-1)
    return control.ss(loop.A, loop.B[:, [0]], loop.C[[0], :], loop.D[[0], [0]])


def is_stable(p: WindModelParams) -> bool:
    """Return True when every closed-loop pole has a negative real part."""
    return bool(np.all(np.real(np.linalg.eigvals(closed_loop_ss(p).A)) < 0.0))


def augmented_ou(sys: control.StateSpace, gust_break_rad_s: float, gust_rms_torque_n_m: float):
    """Append the OU gust filter to ``sys`` (input T_w); return (A, G, C).

    T_w' = -wg T_w + sqrt(2 wg) beta w, w unit-intensity white noise, so that
    E[T_w(t) T_w(t+tau)] = beta^2 exp(-wg |tau|) (memo Eq. 2.14, 2.18).
    """
    n = sys.nstates
    a, g = memo.with_gust(sys.A, sys.B[:, 0], gust_break_rad_s, gust_rms_torque_n_m)
    c = np.zeros((1, n + 1))
    c[0, :n] = sys.C[0, :]
    return a, g, c


def wind_variance_lyapunov(p: WindModelParams) -> float:
    """Stationary variance of theta under the gust torque [rad^2] (Lyapunov).

    Solves A P + P A^T + G G^T = 0 for the closed loop plus OU filter. Returns NaN
    when the closed loop is unstable.

    Parameters
    ----------
    p : WindModelParams
        Model and wind parameters.
    """
    # solve with beta = 1 (the system is linear) to keep the numbers well scaled
    a, g, c = augmented_ou(closed_loop_ss(p), p.gust_break_rad_s, 1.0)
    cov = memo.stationary_covariance(a, g)
    if cov is None:
        return float('nan')
    return float((c @ cov @ c.T)[0, 0]) * p.gust_rms_torque_n_m ** 2


def wind_variance_frequency(p: WindModelParams, n_points: int = 200001) -> float:
    """Variance of theta by integrating |H(jw)|^2 S_T(w) on a log grid [rad^2].

    S_T(w) = 2 beta^2 wg/(w^2 + wg^2) (two-sided in rad/s, integral beta^2 * 2 pi),
    var = (1/pi) int_0^inf |H|^2 S_T dw (memo Eq. 3.1-3.3). A third, independent check.
    """
    w = np.logspace(-6, 5, n_points)
    h = closed_loop_ss(p)(1j * w)
    h = np.asarray(h).reshape(-1)
    wg = p.gust_break_rad_s
    s_t = 2.0 * p.gust_rms_torque_n_m ** 2 * wg / (w ** 2 + wg ** 2)
    return float(np.trapezoid(np.abs(h) ** 2 * s_t, w) / math.pi)


def i5_closed_form(c: list[float], d: list[float]) -> float:
    """The memo's I5 integral (Eq. 3.9-3.10), exactly as printed.

    I5 = (1/2 pi j) int c(s) c(-s) / (d(s) d(-s)) ds along the imaginary axis with
    c(s) = c4 s^4 + ... + c0 and d(s) = d5 s^5 + ... + d0.

    Parameters
    ----------
    c : list of float
        [c0, c1, c2, c3, c4], ascending powers.
    d : list of float
        [d0, d1, d2, d3, d4, d5], ascending powers (d(s) Hurwitz).
    """
    c0, c1, c2, c3, c4 = c
    d0, d1, d2, d3, d4, d5 = d
    m1 = -d0 * d3 + d1 * d2
    m2 = -d0 * d5 + d1 * d4
    m0 = (d3 * m1 - d1 * m2) / d5
    m3 = (d2 * m2 - d4 * m1) / d0
    m4 = (d2 * m3 - d4 * m2) / d0
    delta5 = d0 * (d1 * m4 - d3 * m3 + d5 * m2)
    return (c4 ** 2 * m0 + (c3 ** 2 - 2 * c2 * c4) * m1
            + (c2 ** 2 - 2 * c1 * c3 + 2 * c0 * c4) * m2
            + (c1 ** 2 - 2 * c0 * c2) * m3 + c0 ** 2 * m4) / (2.0 * delta5)


def rigid_i5_coefficients(p: WindModelParams) -> tuple[list[float], list[float]]:
    """(c, d) of memo Eq. 3.6-3.8 (rigid model times the OU pole), ascending powers."""
    tau1, tau2, ka = compensator(p.crossover_rad_s)
    tm, wg = p.tau_m_s, p.gust_break_rad_s
    c = [0.0, 1.0, tau2, 0.0, 0.0]
    d = [wg * ka / (tm * tau2),
         wg * ka / tau2 * (tau1 + tm) / tm + ka / (tm * tau2),
         wg / tau2 * (1.0 / tm + ka * tau1) + ka / tau2 * (tau1 + tm) / tm,
         (1.0 / tau2 + 1.0 / tm) * wg + (1.0 / tau2) * (1.0 / tm + ka * tau1),
         1.0 / tau2 + 1.0 / tm + wg,
         1.0]
    return c, d


def rigid_wind_variance_i5(p: WindModelParams) -> float:
    """Rigid-model wind variance by the memo's closed form, Eq. 3.11 [rad^2].

    e^2 = 2 beta^2 wg I5 / (tau2^2 J^2).
    """
    if p.model != 'rigid' or not p.motor_zero:
        raise ValueError(f'model={p.model!r}, motor_zero={p.motor_zero}: the I5 closed form '
                         'is for the rigid model of Eq. 1.24')
    _require_eq_1_22(p)
    _, tau2, _ = compensator(p.crossover_rad_s)
    c, d = rigid_i5_coefficients(p)
    return 2.0 * p.gust_rms_torque_n_m ** 2 * p.gust_break_rad_s * i5_closed_form(c, d) / (
        tau2 ** 2 * p.rigid_inertia_kg_m2 ** 2)


def three_sigma_arcsec(variance_rad2: float) -> float:
    """3 sqrt(variance) converted to arcsec (the memo's 3-sigma, Section IV)."""
    return 3.0 * math.sqrt(variance_rad2) * RAD_TO_ARCSEC


def wind_three_sigma_arcsec(p: WindModelParams) -> float:
    """3-sigma wind-gust pointing error of model ``p`` [arcsec] (Lyapunov; NaN: unstable)."""
    var = wind_variance_lyapunov(p)
    return float('nan') if not math.isfinite(var) else three_sigma_arcsec(var)


def servo_stiffness(p: WindModelParams, w_rad_s: np.ndarray) -> np.ndarray:
    """Servo stiffness |T_w/theta (jw)| [N m/rad] at frequencies ``w_rad_s`` [rad/s].

    The reciprocal of H_n of memo Eq. 3.3 (Fig. 4.1 uses the rigid model, Eq. 1.24).
    """
    h = np.asarray(closed_loop_ss(p)(1j * np.asarray(w_rad_s, dtype=float))).reshape(-1)
    return 1.0 / np.abs(h)


# ---------------------------------------------------------------- Monte Carlo


def discretize_exact(a: np.ndarray, g: np.ndarray, dt_s: float):
    """Exact discretisation of x' = A x + G w (unit white w) over ``dt_s`` [s].

    Returns (Ad, Qd) with Ad = exp(A dt) and Qd = int_0^dt e^{A t} G G^T e^{A^T t} dt
    (Van Loan's method).
    """
    n = a.shape[0]
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n] = -a
    m[:n, n:] = g @ g.T
    m[n:, n:] = a.T
    e = linalg.expm(m * dt_s)
    ad = e[n:, n:].T
    qd = ad @ e[:n, n:]
    return ad, 0.5 * (qd + qd.T)


def _scaled_model(p: WindModelParams):
    """Closed loop + OU filter with every state scaled to unit stationary std.

    The raw states span ~15 decades (gust torque ~1e4 N m, angles ~1e-5 rad); without
    this similarity transform the square root of the discrete noise covariance loses the
    small states to rounding (a few % variance bias). Returns (A, G, C, P) in the scaled
    coordinates (P has a unit diagonal).
    """
    sys = closed_loop_ss(p)
    a, g, c = augmented_ou(sys, p.gust_break_rad_s, p.gust_rms_torque_n_m)
    cov = memo.stationary_covariance(a, g)
    if cov is None:
        raise ValueError(f'the {p.model} loop at wc = {p.crossover_rad_s} rad/s is unstable: '
                         'it has no stationary wind error to simulate')
    sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    sd = np.where(sd > 0.0, sd, 1.0)
    a_s = a * sd[None, :] / sd[:, None]
    return a_s, g / sd[:, None], c * sd[None, :], cov / np.outer(sd, sd)


def _psd_sqrt(m: np.ndarray) -> np.ndarray:
    """L with L L^T = m for a (numerically rank-deficient) covariance matrix."""
    w, v = np.linalg.eigh(0.5 * (m + m.T))
    return v * np.sqrt(np.clip(w, 0.0, None))


@dataclass(frozen=True)
class MonteCarloResult:
    """Result of a batch of independent stationary runs."""

    variance_rad2: float          # [rad^2] pooled sample variance of theta
    analytic_variance_rad2: float  # [rad^2] Lyapunov value of the same model
    rel_std: float                # [-] predicted relative std of variance_rad2
    n_runs: int
    duration_s: float             # [s] simulated length of each run
    wall_s: float                 # [s] wall time of the batch loop (set by the caller)


def simulate_batch(p: WindModelParams, dt_s: float, n_steps: int, n_runs: int,
                   rng: np.random.Generator) -> np.ndarray:
    """Simulate ``n_runs`` independent closed loops with OU wind; return theta samples.

    The closed loop of ``p`` plus the OU filter is discretised exactly (Van Loan) and
    started from its stationary covariance, so every sample is stationary. The runs
    are the columns of one matrix (a vectorised batch loop).

    Parameters
    ----------
    p : WindModelParams
        Model and wind parameters.
    dt_s : float
        Sample interval [s].
    n_steps, n_runs : int
        Samples per run, number of runs.
    rng : numpy.random.Generator
        Seeded generator.

    Returns
    -------
    numpy.ndarray
        theta [rad], shape (n_steps, n_runs).
    """
    a, g, c, cov = _scaled_model(p)
    ad, qd = discretize_exact(a, g, dt_s)
    lq = _psd_sqrt(qd)
    l0 = _psd_sqrt(cov)
    x = l0 @ rng.standard_normal((a.shape[0], n_runs))
    out = np.empty((n_steps, n_runs))
    cr = c[0]
    for k in range(n_steps):
        out[k] = cr @ x
        x = ad @ x + lq @ rng.standard_normal((a.shape[0], n_runs))
    return out


def variance_relative_std(p: WindModelParams, dt_s: float, n_steps: int, n_runs: int) -> float:
    """Predicted relative std of the pooled sample variance of theta.

    For a zero-mean stationary Gaussian sequence with autocorrelation rho_k, the
    sample mean of x^2 over N samples has variance (2 sigma^4/N) sum_k rho_k^2
    (k from -inf to inf). With rho_k = C Ad^k P C^T / sigma^2 the sum is
    C (I - Ad (x) Ad)^-1 applied to P C^T (x) P C^T: the tolerance follows from the run
    length measured in correlation times, not from a guess.
    """
    a, g, c, cov = _scaled_model(p)
    ad, _ = discretize_exact(a, g, dt_s)
    pc = cov @ c.T
    var = float((c @ pc)[0, 0])
    n = a.shape[0]
    kron_sum = np.linalg.solve(np.eye(n * n) - np.kron(ad, ad), np.kron(pc, pc))
    s0 = float((np.kron(c, c) @ kron_sum)[0, 0])           # sum_{k>=0} R_k^2
    sum_rho2 = (2.0 * s0 - var ** 2) / var ** 2    # k from -inf to inf
    return math.sqrt(2.0 * sum_rho2 / (n_steps * n_runs))


def monte_carlo(p: WindModelParams, duration_s: float, n_runs: int, dt_s: float,
                seed: int) -> MonteCarloResult:
    """Run :func:`simulate_batch` and compare with the Lyapunov variance.

    Parameters
    ----------
    p : WindModelParams
        Model and wind parameters.
    duration_s : float
        Simulated length of each run [s].
    n_runs : int
        Independent runs.
    dt_s : float
        Sample interval [s].
    seed : int
        numpy default_rng seed.
    """
    n_steps = int(round(duration_s / dt_s))
    theta = simulate_batch(p, dt_s, n_steps, n_runs, np.random.default_rng(seed))
    return MonteCarloResult(
        variance_rad2=float(np.mean(theta ** 2)),
        analytic_variance_rad2=wind_variance_lyapunov(p),
        rel_std=variance_relative_std(p, dt_s, n_steps, n_runs),
        n_runs=n_runs, duration_s=n_steps * dt_s, wall_s=float('nan'))
