"""The memo's axis: its numbers and its equations, written once (pure numpy/scipy).

VLA Antenna Memorandum No. 3 and the specification give one axis model in three fidelities
and one compensation rule. Every model of the axis builds on this module: the plant core
(``vla_plant.models``: torque in, the drive's own step), the servo design
(``vla_servo.design``: motor current in, the implemented rate loop), the memo's wind analysis
(``vla_bringup.wind_analysis``: the memo's voltage-driven motor with its back-emf damping) and
the studies. Each of them adds only what its own inputs and sensors are.

The mechanics, all referred to the axis (gear output; a motor angle theta_1 = n q), inputs
[T_d, T_w]: T_d the torque on the drive body (the motors through the gears, and friction,
brakes, hard stops), T_w the wind torque on the antenna:

- ``rigid`` (Eq. 1.16-1.20): x = [theta, omega]; J theta'' = T_d + T_w,
  J = J_a + J_M (Eq. 1.17), J_M = 2 n^2 J_m both motors at the axis.
- ``flexible`` (Fig. 1.4-1.5, Eq. 1.35-1.38 with seed-reading's dots): x = [q, q', theta,
  omega]; J_M q'' = T_d - T_c, J_a theta'' = T_w + T_c, T_c = K_s (q - theta)
  + f (q' - omega), f = 2 zeta sqrt(K_s J_a) (Eq. 1.44).
- ``geared`` (Eq. 1.45-1.48): x = [q, q', theta_2, theta, omega]; J_M q'' = T_d
  - K_g (q - theta_2); the massless gear-output node theta_2 (Eq. 1.48)
  K_g (q - theta_2) = K_s (theta_2 - theta) + f (theta_2' - omega); J_a theta'' = T_w
  + K_g (q - theta_2) (Eq. 1.47). Row 2 of A is theta_2', the gear-output rate.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Dict, Tuple

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

FT_LB = 1.3558179483          # [N m] per ft-lb, and [kg m^2] per slug ft^2

# memo Eq. 1.43 (Rohr, azimuth): J_a = 1.8e6 slug ft^2, K_s = 2.84e8 ft-lb/rad. The memo
# gives no elevation structure: 1.2e6 slug ft^2 and 3.6e8 ft-lb/rad are CHOSEN (the brief).
AXIS_INERTIA_KG_M2: Dict[str, float] = {'az': 1.8e6 * FT_LB, 'el': 1.2e6 * FT_LB}
STRUCTURE_STIFFNESS_N_M_RAD: Dict[str, float] = {'az': 2.84e8 * FT_LB, 'el': 3.6e8 * FT_LB}
STRUCTURE_DAMPING_RATIO = 0.02               # [-] zeta, memo Eq. 1.44
GEAR_RATIO = 31500.0                         # [-] n, memo Eq. 1.43 (spec 3.2.7.1.2: 31,000)
GEAR_STIFFNESS_N_M_RAD = 1.0e9 * FT_LB       # [N m/rad] K_g, memo Eq. 1.45-1.48
MOTORS_PER_AXIS = 2                          # spec 3.2.4.1: dual motors
# The memo never gives the motor inertia; every wind figure depends on it (README): the
# brief's 0.005 kg m^2 per motor, rotor and pinion.
MOTOR_INERTIA_KG_M2 = 0.005                  # [kg m^2] J_m per motor
# The worst-case gust torque (memo Eq. 2.14-2.18, spec 3.2.8): an OU process of rms beta
# 26,400 ft-lb and break wg 0.36 rad/s.
GUST_RMS_TORQUE_N_M = 26400.0 * FT_LB
GUST_BREAK_RAD_S = 0.36
MEMO_CROSSOVER_RAD_S = 1.7                   # [rad/s] wc, memo Fig. 1.3
MEMO_LEAD_RATIO = 2.5                        # [-] tau1 wc, memo Eq. 1.30-1.31

FIDELITIES = ('rigid', 'flexible', 'geared')


def structure_damper_n_m_s_rad(stiffness_n_m_rad: float, inertia_kg_m2: float,
                               damping_ratio: float) -> float:
    """The structure's damper f = 2 zeta sqrt(K_s J_a) [N m s/rad] (memo Eq. 1.44)."""
    return 2.0 * damping_ratio * math.sqrt(stiffness_n_m_rad * inertia_kg_m2)


class AxisQuantities:
    """The derived quantities of one axis, from its parameters' one name per quantity.

    A mixin of the plant's ``AxisParams``, the servo's ``AxisLoopParams`` and the wind
    analysis' ``WindModelParams``, which all name the memo's quantities alike:
    ``axis_inertia_kg_m2`` J_a, ``structure_stiffness_n_m_rad`` K_s,
    ``structure_damping_ratio`` zeta, ``gear_ratio`` n, ``gear_stiffness_n_m_rad`` K_g,
    ``motor_inertia_kg_m2`` J_m of one motor, ``torque_constant_n_m_a`` K_T of one motor
    (and ``motors``, a field where it can change, else the memo's two).
    """

    motors = MOTORS_PER_AXIS

    @property
    def motor_side_inertia_kg_m2(self) -> float:
        """The rotors referred to the axis, motors n^2 J_m [kg m^2] (memo Eq. 1.37)."""
        return self.motors * self.gear_ratio ** 2 * self.motor_inertia_kg_m2

    @property
    def rigid_inertia_kg_m2(self) -> float:
        """J = J_a + motors n^2 J_m at the axis [kg m^2] (memo Eq. 1.17)."""
        return self.axis_inertia_kg_m2 + self.motor_side_inertia_kg_m2

    @property
    def structure_damper_n_m_s_rad(self) -> float:
        """The structure's damper f = 2 zeta sqrt(K_s J_a) [N m s/rad] (memo Eq. 1.44)."""
        return structure_damper_n_m_s_rad(self.structure_stiffness_n_m_rad,
                                          self.axis_inertia_kg_m2,
                                          self.structure_damping_ratio)


class DriveQuantities(AxisQuantities):
    """:class:`AxisQuantities` and the drive's rate loop (spec 3.2.4.1), for the plant's
    ``AxisParams`` and the servo's ``AxisLoopParams``, which also name the closed rate
    loop's time constant ``rate_loop_tau_s`` tau_r."""

    @property
    def rate_gain_a_per_rad_s(self) -> float:
        """Rate-loop amplifier gain per motor K_r [A/(rad/s)], tau_r = J/(motors n K_T K_r):
        with the rigid plant the closed rate loop is 1/(tau_r s + 1) (memo Eq. 1.18-1.22
        written as a current-source loop)."""
        return self.rigid_inertia_kg_m2 / (self.motors * self.gear_ratio *
                                           self.torque_constant_n_m_a * self.rate_loop_tau_s)


def compensation_constants(crossover_rad_s: float,
                           lead_ratio: float = MEMO_LEAD_RATIO) -> Tuple[float, float, float]:
    """Return (tau1_s, tau2_s, ka_per_s2) of the memo's compensation for a crossover.

    memo Eq. 1.30 tau1 = 2.5/wc, Eq. 1.32 tau2 = 1/(tau1 wc^2), Eq. 1.31 Ka = 2.5/tau1^2
    (read as in seed-reading.md; Eq. 1.28 wc = 1/sqrt(tau1 tau2) holds by construction).
    ``lead_ratio`` r generalises the memo's 2.5 (tau1 wc = r, tau2 wc = 1/r, Ka = wc^2/r);
    |G(j wc)| = 1 for every r, and the phase margin of Eq. 1.15 is atan(r) - atan(1/r).

    Parameters
    ----------
    crossover_rad_s : float
        Open-loop crossover frequency wc [rad/s], > 0.
    lead_ratio : float
        r = tau1 wc [-], > 1 (memo: 2.5).
    """
    if not (math.isfinite(crossover_rad_s) and crossover_rad_s > 0.0):
        raise ValueError(f'crossover_rad_s={crossover_rad_s!r} must be finite and > 0')
    if not (math.isfinite(lead_ratio) and lead_ratio > 1.0):
        raise ValueError(f'lead_ratio={lead_ratio!r} must be finite and > 1')
    tau1 = lead_ratio / crossover_rad_s
    tau2 = 1.0 / (tau1 * crossover_rad_s ** 2)
    ka = lead_ratio / tau1 ** 2
    return tau1, tau2, ka


@dataclass(frozen=True)
class AxisMechanics:
    """The continuous mechanics of one axis (module docstring), inputs [T_d, T_w]."""

    fidelity: str
    a: np.ndarray            # state matrix
    b: np.ndarray            # input matrix, columns [T_d, T_w] [N m]
    i_drive: int             # the drive body's angle (q; theta in the rigid model)
    i_drive_rate: int        # its rate
    i_shaft: int             # the shaft at the gear output, where encoder and tach sit
    i_boresight: int         # the antenna angle theta
    i_boresight_rate: int    # its rate

    @property
    def n(self) -> int:
        """Number of states."""
        return self.a.shape[0]

    def unit_row(self, i: int) -> np.ndarray:
        """The output row reading state ``i``."""
        return np.eye(self.n)[i]

    @property
    def shaft_rate_row(self) -> np.ndarray:
        """The output row of the gear-output rate (a state, or theta_2' in the geared
        model)."""
        if self.fidelity == 'geared':
            return self.a[self.i_shaft].copy()
        return self.unit_row(self.i_drive_rate)


def axis_mechanics(fidelity: str, antenna_inertia_kg_m2: float,
                   motor_side_inertia_kg_m2: float, stiffness_n_m_rad: float,
                   damper_n_m_s_rad: float, gear_stiffness_n_m_rad: float) -> AxisMechanics:
    """Build the axis mechanics of ``fidelity`` (module docstring; memo Eq. 1.16-1.20,
    1.35-1.38, 1.45-1.48). Inertias [kg m^2] and stiffnesses [N m/rad] at the axis;
    ``motor_side_inertia_kg_m2`` J_M = 2 n^2 J_m.

    Raises
    ------
    ValueError
        For an unknown fidelity, no motor inertia with a spring, or no damper in the
        geared model (its massless node is first order through f).
    """
    ja, jm, ks, f = (antenna_inertia_kg_m2, motor_side_inertia_kg_m2, stiffness_n_m_rad,
                     damper_n_m_s_rad)
    if fidelity == 'rigid':
        j = ja + jm                                               # Eq. 1.17
        a = np.array([[0.0, 1.0], [0.0, 0.0]])
        b = np.array([[0.0, 0.0], [1.0 / j, 1.0 / j]])
        return AxisMechanics(fidelity, a, b, 0, 1, 0, 0, 1)
    if fidelity not in FIDELITIES:
        raise ValueError(f'fidelity {fidelity!r} not one of {", ".join(FIDELITIES)}')
    if not jm > 0.0:
        raise ValueError('the motor inertia must be > 0 for the flexible and geared models')
    if fidelity == 'flexible':
        a = np.array([[0.0, 1.0, 0.0, 0.0],                       # Eq. 1.37-1.38
                      [-ks / jm, -f / jm, ks / jm, f / jm],
                      [0.0, 0.0, 0.0, 1.0],
                      [ks / ja, f / ja, -ks / ja, -f / ja]])
        b = np.array([[0.0, 0.0], [1.0 / jm, 0.0], [0.0, 0.0], [0.0, 1.0 / ja]])
        return AxisMechanics(fidelity, a, b, 0, 1, 0, 2, 3)
    if not f > 0.0:
        raise ValueError('the structure damping must be > 0 for the geared model '
                         '(the gear-output node of Eq. 1.48 is first order through f)')
    kg = gear_stiffness_n_m_rad
    a = np.array([[0.0, 1.0, 0.0, 0.0, 0.0],                      # Eq. 1.46-1.48
                  [-kg / jm, 0.0, kg / jm, 0.0, 0.0],
                  [kg / f, 0.0, -(kg + ks) / f, ks / f, 1.0],
                  [0.0, 0.0, 0.0, 0.0, 1.0],
                  [kg / ja, 0.0, -kg / ja, 0.0, 0.0]])
    b = np.array([[0.0, 0.0], [1.0 / jm, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0 / ja]])
    return AxisMechanics(fidelity, a, b, 0, 1, 2, 3, 4)


def with_gust(a: np.ndarray, b_wind: np.ndarray, gust_break_rad_s: float,
              gust_rms_torque_n_m: float) -> Tuple[np.ndarray, np.ndarray]:
    """Append the gust torque's shaping filter to x' = A x + b_wind T_w; return (A, G).

    T_w' = -wg T_w + sqrt(2 wg) beta w, w unit-intensity white noise, so that
    E[T_w(t) T_w(t+tau)] = beta^2 exp(-wg |tau|) (memo Eq. 2.14, 2.18). The gust is the
    last state.
    """
    n = a.shape[0]
    big = np.zeros((n + 1, n + 1))
    big[:n, :n] = a
    big[:n, n] = np.asarray(b_wind, dtype=float).reshape(-1)
    big[n, n] = -gust_break_rad_s
    g = np.zeros((n + 1, 1))
    g[n, 0] = math.sqrt(2.0 * gust_break_rad_s) * gust_rms_torque_n_m
    return big, g


def stationary_covariance(a: np.ndarray, g: np.ndarray):
    """The stationary covariance P of x' = A x + G w (unit white w): A P + P A' + G G' = 0.

    Returns None when A is not Hurwitz (no stationary state).
    """
    if np.max(np.real(np.linalg.eigvals(a))) >= 0.0:
        return None
    return solve_continuous_lyapunov(a, -g @ g.T)
