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

from vla_plant.params import AxisParams

# spec 3.2.7.1.1 duty cycle
Q_RATED = 1.0                       # 100% continuous
Q_150 = 1.5 ** 2                    # 150% heating per unit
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
    """Thermal state of the two motors of one axis (spec 3.2.7.1.1, 3.2.4.1.3)."""

    def __init__(self, p: AxisParams, load: float = 0.0):
        """Create the model; ``load`` is the initial per-unit heat (1.0 = rated steady)."""
        self._p = p
        self.slow_trip, self.fast_trip, self.repeat_trip = thresholds(p)
        self.reset(load)

    def reset(self, load: float = 0.0) -> None:
        """Set both motors to the steady state of per-unit heating ``load`` [1]."""
        if not math.isfinite(load) or load < 0.0:
            raise ValueError(f'load {load!r} must be finite and >= 0')
        self.slow = [load, load]
        self.fast = [load, load]
        self.repeat = [0.0, 0.0]
        self._dt = None

    def _coeffs(self, dt_s: float):
        if self._dt != dt_s:
            p = self._p
            self._c = (1.0 - math.exp(-dt_s / p.thermal_time_constant_s),
                       1.0 - math.exp(-dt_s / p.hotspot_time_constant_s),
                       math.exp(-dt_s / p.repeat_time_constant_s))
            self._dt = dt_s
        return self._c

    def step(self, current_a: Sequence[float], dt_s: float) -> None:
        """Advance by ``dt_s`` [s] with the motor currents ``current_a`` [A] held."""
        cs, cf, dr = self._coeffs(dt_s)
        ir = self._p.rated_current_a
        for k in (0, 1):
            q = (current_a[k] / ir) ** 2
            # exact first-order response to a held input
            self.slow[k] += (q - self.slow[k]) * cs
            self.fast[k] += (q - self.fast[k]) * cf
            excess = q - Q_150
            # exact for a held input: leaky integrator x' = u - x/tau_r
            tr = self._p.repeat_time_constant_s
            self.repeat[k] = self.repeat[k] * dr + max(excess, 0.0) * tr * (1.0 - dr)

    def overload(self) -> Tuple[bool, bool]:
        """Per-motor overload signal (any heat state above its duty-cycle threshold)."""
        return tuple(self.slow[k] > self.slow_trip or self.fast[k] > self.fast_trip
                     or self.repeat[k] > self.repeat_trip for k in (0, 1))

    def temperature_k(self) -> Tuple[float, float]:
        """Winding temperatures [K]: ambient + rated rise x (0.9 slow + 0.1 hot spot)."""
        p = self._p
        return tuple(p.ambient_temperature_k + p.rated_temperature_rise_k
                     * (0.9 * self.slow[k] + 0.1 * self.fast[k]) for k in (0, 1))
