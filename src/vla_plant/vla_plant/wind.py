"""Wind gust torque: an Ornstein-Uhlenbeck process discretised exactly (memo Eq. 2.18).

The two-sided spectrum (beta^2/pi) wg/(w^2 + wg^2) of memo Eq. 2.18 is that of the
first-order Markov process T' = -wg T + noise with autocorrelation beta^2 exp(-wg |tau|)
(memo Eq. 2.14). Over a step dt its exact discretisation is
x[k+1] = a x[k] + sqrt(1 - a^2) beta w[k], a = exp(-wg dt), w ~ N(0, 1): the variance
stays beta^2 and the lag-k correlation is a^k for any dt.

The update is :func:`vla_plant.kernel.ou_step`, the one the compiled plant step runs; the
plant takes the draws w[k] of its axis in blocks (:meth:`GustTorque.fill`) from the same
Generator, in the same order, so its gust is the one :meth:`GustTorque.step` would give.
"""

import math
from typing import Tuple

import numpy as np

from vla_plant import kernel


class GustTorque:
    """One axis' gust torque, seeded, started from its stationary distribution."""

    def __init__(self, beta_n_m: float, break_rad_s: float, rng: np.random.Generator):
        """Create the process.

        Parameters
        ----------
        beta_n_m : float
            rms gust torque beta [N m] (memo Eq. 2.17).
        break_rad_s : float
            Spectrum break frequency wg [rad/s] (memo Eq. 2.18).
        rng : numpy.random.Generator
            Source of the driving noise.
        """
        if not (math.isfinite(beta_n_m) and beta_n_m >= 0.0):
            raise ValueError(f'beta_n_m {beta_n_m!r} must be finite and >= 0')
        if not (math.isfinite(break_rad_s) and break_rad_s > 0.0):
            raise ValueError(f'break_rad_s {break_rad_s!r} must be finite and > 0')
        self.beta_n_m = float(beta_n_m)
        self.break_rad_s = float(break_rad_s)
        self._rng = rng
        self._dt = None
        self.value_n_m = beta_n_m * float(rng.standard_normal()) if beta_n_m > 0 else 0.0

    def coefficients(self, dt_s: float) -> Tuple[float, float]:
        """(a, b) of the exact update over ``dt_s`` [s]: a = exp(-wg dt), b = sqrt(1-a^2) beta."""
        a = math.exp(-self.break_rad_s * dt_s)
        return a, math.sqrt(1.0 - a ** 2) * self.beta_n_m

    def fill(self, out: np.ndarray) -> None:
        """Draw the next ``len(out)`` N(0, 1) driving values into ``out`` (float64)."""
        if self.beta_n_m > 0.0 and out.size:
            self._rng.standard_normal(out=out)

    def step(self, dt_s: float) -> float:
        """Advance by ``dt_s`` [s]; return the new gust torque [N m]."""
        if self.beta_n_m == 0.0:
            return 0.0
        if dt_s != self._dt:
            self._a, self._b = self.coefficients(dt_s)
            self._dt = dt_s
        self.value_n_m = kernel.ou_step(self.value_n_m, self._a, self._b,
                                        float(self._rng.standard_normal()))
        return self.value_n_m
