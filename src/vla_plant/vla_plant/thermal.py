"""Motor thermal model and overload signal following the duty cycle of spec 3.2.7.1.1.

Each motor carries three normalised first-order heat states driven by the per-unit
heating q = (i / I_rated)^2 (so each settles at 1.0 at rated current):

- ``slow`` (winding/frame, time constant tau_s): trips when the 150% duty cycle
  "2 minutes out of every 20 after 18 minutes at rated" is exceeded. The threshold is the
  peak of that cycle's periodic steady state, so the 150% period trips at 120 s.
- ``fast`` (winding hot spot, tau_f < 0.93 s): trips after 0.5 s at 200% from rated,
  but not at 150% continuous (its steady value 2.25 stays under the threshold).
- ``repeat`` (overload-relay memory, tau_r): integrates the heating above 150%
  (q - 2.25 when positive) and leaks; a second 0.5 s 200% pulse trips it if it starts
  less than 60 s after the first ("not oftener than once every minute").

A single time constant cannot meet both the 2-minute and the 0.5-second rules (a
200% pulse would need ~48 s to heat as much as 2 min at 150% does), hence the three
states. The overload signal only indicates (spec 3.2.4.1.3); it does not cut current.
"""

import math
from typing import Sequence, Tuple

import numpy as np

from vla_plant import kernel
from vla_plant.params import AxisParams

# spec 3.2.7.1.1 duty cycle
Q_RATED = 1.0                       # 100% continuous
Q_150 = kernel.Q_150                # 150% heating per unit (1.5^2)
Q_200 = 2.0 ** 2                    # 200% heating per unit
T_150_S = 120.0                     # 2 minutes at 150%
T_CYCLE_S = 1200.0                  # every 20 minutes
T_200_S = 0.5                       # 200% for 0.5 s
T_REPEAT_S = 60.0                   # not oftener than once a minute


def thresholds(p: AxisParams) -> Tuple[float, float, float]:
    """Return the (slow, fast, repeat) trip thresholds implied by the duty cycle.

    Parameters
    ----------
    p : AxisParams
        Time constants ``thermal_time_constant_s``, ``hotspot_time_constant_s``,
        ``repeat_time_constant_s`` [s].
    """
    # slow: periodic steady state of 120 s at 2.25 then 1080 s at 1.0; the peak th1 obeys
    # th1 = q1 + (th0 - q1) a1, th0 = q0 + (th1 - q0) a2 (exact first-order solution).
    a1 = math.exp(-T_150_S / p.thermal_time_constant_s)
    a2 = math.exp(-(T_CYCLE_S - T_150_S) / p.thermal_time_constant_s)
    slow = (Q_150 * (1.0 - a1) + Q_RATED * a1 * (1.0 - a2)) / (1.0 - a1 * a2)
    # fast: from rated steady state, 0.5 s at 200% reaches exactly the threshold.
    fast = Q_RATED + (Q_200 - Q_RATED) * (1.0 - math.exp(-T_200_S / p.hotspot_time_constant_s))
    # repeat: one pulse deposits E1; a second pulse started 60 s later peaks at
    # E1 (1 + exp(-60/tau_r)), which is the threshold.
    tr = p.repeat_time_constant_s
    e1 = (Q_200 - Q_150) * tr * (1.0 - math.exp(-T_200_S / tr))
    repeat = e1 * (1.0 + math.exp(-T_REPEAT_S / tr))
    return slow, fast, repeat


class MotorThermal:
    """Thermal state of the two motors of one axis (spec 3.2.7.1.1, 3.2.4.1.3).

    The six heat states live in a float64 array, [slow0, slow1, fast0, fast1, repeat0,
    repeat1]; in the plant it is a view into the axis state that the compiled plant step
    advances with the same :func:`vla_plant.kernel.thermal_step` as :meth:`step`.
    """

    def __init__(self, p: AxisParams, load: float = 0.0, state: np.ndarray = None):
        """Create the model; ``load`` is the initial per-unit heat (1.0 = rated steady).

        ``state`` (optional): a float64 array of 6 to hold the heat states in.
        """
        self._p = p
        self.slow_trip, self.fast_trip, self.repeat_trip = thresholds(p)
        self._th = np.zeros(6) if state is None else state
        self.reset(load)

    @property
    def slow(self) -> np.ndarray:
        """Per-unit slow (winding/frame) heat of motors 1 and 2 (a view)."""
        return self._th[0:2]

    @property
    def fast(self) -> np.ndarray:
        """Per-unit hot-spot heat of motors 1 and 2 (a view)."""
        return self._th[2:4]

    @property
    def repeat(self) -> np.ndarray:
        """Overload-relay memory of motors 1 and 2 (a view)."""
        return self._th[4:6]

    def bind(self, state: np.ndarray) -> None:
        """Hold the heat states in ``state`` (float64, 6) from now on, keeping their values."""
        state[:] = self._th
        self._th = state

    def reset(self, load: float = 0.0) -> None:
        """Set both motors to the steady state of per-unit heating ``load`` [1]."""
        if not math.isfinite(load) or load < 0.0:
            raise ValueError(f'load {load!r} must be finite and >= 0')
        self._th[:] = (load, load, load, load, 0.0, 0.0)
        self._dt = None

    def coefficients(self, dt_s: float) -> Tuple[float, float, float]:
        """(1 - exp(-dt/tau_s), 1 - exp(-dt/tau_f), exp(-dt/tau_r)) of a step ``dt_s``."""
        p = self._p
        return (1.0 - math.exp(-dt_s / p.thermal_time_constant_s),
                1.0 - math.exp(-dt_s / p.hotspot_time_constant_s),
                math.exp(-dt_s / p.repeat_time_constant_s))

    def step(self, current_a: Sequence[float], dt_s: float) -> None:
        """Advance by ``dt_s`` [s] with the motor currents ``current_a`` [A] held."""
        if self._dt != dt_s:
            self._c = self.coefficients(dt_s)
            self._dt = dt_s
        cs, cf, dr = self._c
        p = self._p
        kernel.thermal_step(self._th, cs, cf, dr, p.repeat_time_constant_s,
                            p.rated_current_a, float(current_a[0]), float(current_a[1]))

    def overload(self) -> Tuple[bool, bool]:
        """Per-motor overload signal (any heat state above its duty-cycle threshold)."""
        trips = (self.slow_trip, self.fast_trip, self.repeat_trip)
        return (kernel.thermal_overload(self._th, 0, *trips),
                kernel.thermal_overload(self._th, 1, *trips))

    def temperature_k(self) -> Tuple[float, float]:
        """Winding temperatures [K]: ambient + rated rise x (0.9 slow + 0.1 hot spot)."""
        p = self._p
        return (kernel.thermal_temperature(self._th, 0, p.ambient_temperature_k,
                                           p.rated_temperature_rise_k),
                kernel.thermal_temperature(self._th, 1, p.ambient_temperature_k,
                                           p.rated_temperature_rise_k))
