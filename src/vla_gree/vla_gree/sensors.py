"""GREE sensors: accelerometer (rebalance loop, noise, bias drift), optical encoder, calibration.

Accelerometer (report Sec. II-III, Table 2): a torque-balanced pendulous mass.  Its
rebalance torque tau2 (Eq. 4) holds the pendulum to the case with a critically damped
second-order response at p1 = p2 = 2 pi 2000 rad/s; the output is SF times the sensed tilt.
Noise (Sec. II): 0.32 mdeg rms in a 250 Hz bandwidth, emulated as white noise through a
critically damped second-order low pass w^2/(s + w)^2 whose noise-equivalent bandwidth
w/8 [Hz] is 250 Hz (w = 2000 rad/s), so the noise has a finite derivative for the PID's D
term.  Bias drift (Fig. 4b): a first-order Gauss-Markov process with stationary sigma =
drift_3sigma_rad / 3 (default 0.8613 mdeg / 3) and a chosen correlation time (1 day):
after removing a linear trend over 27 days its expected 3 sigma is the report's 0.8 mdeg
(test_gree_noise.py computes the exact expectation).
"""

import functools
import math

import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov

from vla_gree.kernels import gauss_markov
from vla_gree.params import AccelerometerParams, EncoderParams, MassParams


def rebalance_gains(mass: MassParams, accel: AccelerometerParams):
    """Rebalance-loop stiffness [N m/rad] and damping [N m s/rad].

    Critically damped at p1 for the relative pendulum-rotor motion, whose inertia is the
    reduced J1 J2 / (J1 + J2) (Eq. 4a-4b with the small coupling m12 neglected).
    """
    mu = mass.j1_kg_m2 * mass.j2_kg_m2 / (mass.j1_kg_m2 + mass.j2_kg_m2)
    p1 = accel.p1_rad_s
    return mu * p1 * p1, 2.0 * mu * p1


class AccelNoise:
    """Shaped white noise n, n' [rad, rad/s], exact discretisation at a fixed step."""

    def __init__(self, accel: AccelerometerParams, dt_s: float, rng: np.random.Generator):
        """Discretise with Van Loan's method for step ``dt_s`` [s]; start stationary."""
        self.rng = rng
        self.sigma = sigma = accel.noise_rms_rad
        w = 8.0 * accel.noise_bandwidth_hz          # ENBW of w^2/(s+w)^2 is w/8 Hz
        self.omega_rad_s = w
        self._a = np.array([[0.0, 1.0], [-w * w, -2.0 * w]])
        b = np.array([[0.0], [w * w]])
        q = 4.0 * sigma * sigma / w                 # white intensity: var(n) = q w / 4
        self._qc = q * (b @ b.T)
        self._discrete_for = functools.lru_cache(maxsize=256)(self._compute_discrete)
        self.dt_s = dt_s
        self.phi, self.chol_q = self._discrete(dt_s)
        self.p_stat = solve_continuous_lyapunov(self._a, -self._qc)
        self.x = _chol(self.p_stat) @ rng.standard_normal(2) if sigma > 0 else np.zeros(2)

    def _discrete(self, dt_s):
        """(Phi, chol(Qd)) for step ``dt_s`` [s] (Van Loan), cached per step."""
        return self._discrete_for(round(dt_s, 12))

    def _compute_discrete(self, dt_s):
        m = np.zeros((4, 4))
        m[:2, :2] = -self._a
        m[:2, 2:] = self._qc
        m[2:, 2:] = self._a.T
        e = expm(m * dt_s)
        phi = np.ascontiguousarray(e[2:, 2:].T)
        return phi, _chol(phi @ e[:2, 2:])

    def innovations(self, n: int, dt_s: float = None):
        """(Phi, chol(Qd), z) for ``n`` steps of ``dt_s`` [s]: z (n, 2) standard normals.

        The next n states are x_{k+1} = Phi x_k + chol(Qd) z_k (kernels.gauss_markov, which
        :meth:`draw` and the exponential integrator's kernel run); z drawn from the
        generator (zeros, none drawn, when the noise is off).
        """
        phi, chol_q = self._discrete(self.dt_s if dt_s is None else dt_s)
        return phi, chol_q, self.normals(n)

    def normals(self, n: int) -> np.ndarray:
        """(n, 2) standard normals z of :meth:`innovations` (zeros, none drawn, if off)."""
        if self.sigma == 0.0:
            return np.zeros((n, 2))
        return self.rng.standard_normal((n, 2))

    def draw(self, n: int, dt_s: float = None) -> np.ndarray:
        """Advance ``n`` steps of ``dt_s`` [s] (default: the constructor's step).

        Returns an (n, 2) array of the states (n [rad], n' [rad/s]) at the step starts.
        """
        if self.sigma == 0.0:
            return np.zeros((n, 2))
        phi, chol_q, z = self.innovations(n, dt_s)
        states = np.empty((n + 1, 2))
        gauss_markov(phi, chol_q, self.x, z, states)
        self.x = states[n].copy()
        return states[:n]


class BiasDrift:
    """Gauss-Markov accelerometer bias [rad] plus an optional linear trend (Fig. 4b)."""

    def __init__(self, accel: AccelerometerParams, rng: np.random.Generator):
        """Start from the stationary distribution."""
        self.rng = rng
        self.sigma = accel.drift_3sigma_rad / 3.0
        self.tau_s = accel.drift_corr_time_s
        self.trend = accel.drift_trend_rad_s
        self.markov = self.sigma * float(rng.standard_normal())
        self.t_s = 0.0

    @property
    def bias_rad(self) -> float:
        """Present bias [rad]."""
        return self.markov + self.trend * self.t_s

    def advance(self, dt_s: float) -> float:
        """Exact Gauss-Markov update over ``dt_s`` [s]; return the bias [rad]."""
        a = math.exp(-dt_s / self.tau_s)
        self.markov = a * self.markov + self.sigma * math.sqrt(1.0 - a * a) * float(
            self.rng.standard_normal())
        self.t_s += dt_s
        return self.bias_rad


def quantise(angle_rad: float, quantum_rad: float) -> float:
    """Optical encoder count rounding [rad]; ``quantum_rad`` 0 passes through."""
    if quantum_rad <= 0.0:
        return angle_rad
    return quantum_rad * math.floor(angle_rad / quantum_rad + 0.5)


class Calibration:
    """Calibration matrix GREE -> reflector boresight (report Sec. II, Fig. 6).

    In the planar model the matrix is the rotation by the mounting offset; it is applied to
    the unit gravity direction measured in GREE axes and the boresight elevation is read
    back with atan2 (so the result is wrapped, and a general 2x2 matrix could be used).
    """

    def __init__(self, encoder: EncoderParams):
        """Build the rotation from ``calibration_offset_rad``."""
        c = math.cos(encoder.calibration_offset_rad)
        s = math.sin(encoder.calibration_offset_rad)
        self.matrix = ((c, s), (-s, c))            # rotates by -offset

    def gree_to_boresight(self, el_gree_rad: float) -> float:
        """Boresight elevation [rad] from the GREE's own elevation [rad]."""
        x, y = math.cos(el_gree_rad), math.sin(el_gree_rad)
        (a, b), (c, d) = self.matrix
        return math.atan2(c * x + d * y, a * x + b * y)


def _chol(m: np.ndarray) -> np.ndarray:
    """Cholesky factor that tolerates a singular (e.g. zero) covariance."""
    w, v = np.linalg.eigh(0.5 * (m + m.T))
    return v @ np.diag(np.sqrt(np.clip(w, 0.0, None)))
