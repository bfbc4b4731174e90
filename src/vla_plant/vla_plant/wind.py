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

from collections import deque
import math
from typing import Tuple

import numpy as np

from vla_plant import kernel


class GustTorque:
    """One axis' gust torque, seeded, started from its stationary distribution."""

    def __init__(self, rms_torque_n_m: float, break_rad_s: float, rng: np.random.Generator):
        """Create the process.

        Parameters
        ----------
        rms_torque_n_m : float
            rms gust torque beta [N m] (memo Eq. 2.17).
        break_rad_s : float
            Spectrum break frequency wg [rad/s] (memo Eq. 2.18).
        rng : numpy.random.Generator
            Source of the driving noise.
        """
        if not (math.isfinite(rms_torque_n_m) and rms_torque_n_m >= 0.0):
            raise ValueError(f'rms_torque_n_m {rms_torque_n_m!r} must be finite and >= 0')
        if not (math.isfinite(break_rad_s) and break_rad_s > 0.0):
            raise ValueError(f'break_rad_s {break_rad_s!r} must be finite and > 0')
        self.rms_torque_n_m = float(rms_torque_n_m)
        self.break_rad_s = float(break_rad_s)
        self._rng = rng
        self._dt = None
        self.value_n_m = (rms_torque_n_m * float(rng.standard_normal())
                          if rms_torque_n_m > 0 else 0.0)

    def coefficients(self, dt_s: float) -> Tuple[float, float]:
        """(a, b) of the exact update over ``dt_s`` [s]: a = exp(-wg dt), b = sqrt(1-a^2) beta."""
        a = math.exp(-self.break_rad_s * dt_s)
        return a, math.sqrt(1.0 - a ** 2) * self.rms_torque_n_m

    def fill(self, out: np.ndarray) -> None:
        """Draw the next ``len(out)`` N(0, 1) driving values into ``out`` (float64)."""
        if self.rms_torque_n_m > 0.0 and out.size:
            self._rng.standard_normal(out=out)

    def step(self, dt_s: float) -> float:
        """Advance by ``dt_s`` [s]; return the new gust torque [N m]."""
        if self.rms_torque_n_m == 0.0:
            return 0.0
        if dt_s != self._dt:
            self._a, self._b = self.coefficients(dt_s)
            self._dt = dt_s
        self.value_n_m = kernel.ou_step(self.value_n_m, self._a, self._b,
                                        float(self._rng.standard_normal()))
        return self.value_n_m


class Anemometer:
    """The antenna's anemometer: speed samples, their mean and highest value over a window.

    A sample is the speed the plant's wind model blows (:meth:`AntennaPlant.wind_speed_m_s`:
    V0 + V1 with V1 = gust torque / (2 C_w V0), memo Eq. 2.13); the mean speed and the gust
    are over the last ``mean_window_s`` (the gust: its highest sample, as a weather
    station's peak gust).
    """

    def __init__(self, mean_window_s: float):
        """Build with no sample."""
        if not (math.isfinite(mean_window_s) and mean_window_s > 0.0):
            raise ValueError(f'mean_window_s {mean_window_s!r} must be finite and > 0')
        self.mean_window_s = float(mean_window_s)
        self._samples: deque = deque()        # (t [s], speed [m/s])
        self._sum = 0.0

    def sample(self, t_s: float, speed_m_s: float) -> Tuple[float, float]:
        """Take a sample at ``t_s`` [s]; return (mean, gust) [m/s] over the window."""
        if not (math.isfinite(speed_m_s) and speed_m_s >= 0.0):
            raise ValueError(f'speed_m_s {speed_m_s!r} must be finite and >= 0')
        q = self._samples
        q.append((t_s, speed_m_s))
        self._sum += speed_m_s
        while q and t_s - q[0][0] >= self.mean_window_s:
            self._sum -= q.popleft()[1]
        if not q:                       # a window shorter than the sample period
            q.append((t_s, speed_m_s))
            self._sum = speed_m_s
        return max(0.0, self._sum / len(q)), max(v for _, v in q)
