"""Reference shaping: every position reference of an axis within its rate and acceleration.

Pure core (no rclpy). The position loop follows its reference with rate and acceleration
feedforward; a reference that jumps (a local position step, a remote command far from the
antenna, recovery from a stale hold, re-entry into remote position after a stop or a
restart) would drive the motors to the current limit at hundreds of times the spec's
acceleration. :class:`ReferenceShaper` sits between the reference and the loop:

- while the reference moves within the limits (rate <= 20 deg/min, acceleration <= 15
  deg/min^2, spec 3.2.7.1; inside the soft limits with room to stop before them) and stays
  continuous from sample to sample, it passes through unchanged, value for value (the
  ephemeris' tracks are planned within these limits);
- otherwise it moves a shaped reference toward the target in (near) minimum time under the
  limits: the relative velocity follows the braking curve sqrt(2 A |e|), the acceleration is
  clipped to A, the rate to V, and before each soft limit the rate to the stopping speed
  sqrt(2 A d) (d: distance left), so the shaped reference stops at the soft limit and the
  loop holds position there; once it meets the target it passes through again;
- for a target at rest (local position), a shaper built with ``smoothing_samples`` N > 1
  puts out the moving average of its last N raw samples (the axis servo takes 1 s): the
  bang-bang profile's acceleration steps (0 to A, +A to -A in one sample) become ramps
  over N samples, which the lightly damped structural modes (zeta 0.02, 2.0 Hz az, 2.8 Hz
  el) ring at far less, and the position loop follows with less overshoot. A moving
  average of a trajectory within the rate and acceleration limits and the soft limits
  stays within them, and it ends on a target at rest. (A moving target would end lagging
  by its rate times (N - 1) dt / 2, so the remote position's shaper does not smooth.)
"""

from collections import deque
from dataclasses import dataclass
import math
from typing import Tuple

from vla_common.units import ARCSEC_RAD as ARCSEC


@dataclass(frozen=True)
class ShaperLimits:
    """The envelope of one axis' reference (SI units).

    Attributes
    ----------
    rate_rad_s : float
        [rad/s] V, spec 3.2.7.1: 20 deg/min.
    accel_rad_s2 : float
        [rad/s^2] A, spec 3.2.7.1: 15 deg/min^2.
    lower_rad, upper_rad : float
        [rad] soft limits: the shaped reference stays within them and can stop before them.
    smoothing_samples : int
        [-] moving-average length of a shaped move in loop samples (1: none).
    """

    rate_rad_s: float
    accel_rad_s2: float
    lower_rad: float
    upper_rad: float
    smoothing_samples: int = 1

    def __post_init__(self):
        """Refuse limits that make no envelope."""
        for name in ('rate_rad_s', 'accel_rad_s2'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f'{name}={v!r} must be finite and > 0')
        if not (math.isfinite(self.lower_rad) and math.isfinite(self.upper_rad)
                and self.lower_rad < self.upper_rad):
            raise ValueError(f'soft limits {self.lower_rad!r}..{self.upper_rad!r} rad must be '
                             'finite and ordered')
        if not (isinstance(self.smoothing_samples, int) and 1 <= self.smoothing_samples
                <= 1000):
            raise ValueError(f'smoothing_samples={self.smoothing_samples!r} must be an '
                             'integer in [1, 1000]')


class ReferenceShaper:
    """Shape one axis' position reference into its envelope (module docstring).

    Parameters
    ----------
    limits : ShaperLimits
    """

    # A target this close to the measured state at engagement is taken as it is (one
    # encoder count, 9.9 arcsec, and a rate the axis reaches in a few samples).
    ENTRY_SNAP_RAD = 10.0 * ARCSEC
    ENTRY_SNAP_RAD_S = 4.0 * ARCSEC
    # Continuity of a passing-through target from sample to sample (the command stream's
    # re-anchoring moves it by about 0.02 arcsec).
    TOLERANCE_RAD = 0.5 * ARCSEC
    # A target passes through while its sample-to-sample acceleration stays within this
    # multiple of A: the 20 Hz command stream, re-anchored where the plan's acceleration
    # reverses from +A to -A, steps the rate by up to 2 A x 50 ms, i.e. 5 A over one 20 ms
    # loop sample (seen: 2.47 A in the batch's acquisition); a jump is hundreds of A.
    ACCEL_SLACK = 6.0

    def __init__(self, limits: ShaperLimits):
        """Build disengaged."""
        self.limits = limits
        self.reset()

    def reset(self) -> None:
        """Disengage: the next :meth:`step` starts from the measured state."""
        self._x = math.nan
        self._v = 0.0
        self.engaged = False
        # True while the (raw) profile differs from the target; a smoothed output follows
        # it (N - 1) dt / 2 later
        self.shaping = False
        self._history = deque(maxlen=self.limits.smoothing_samples)  # last N raw (x, v, a)

    def stopping_point(self, measured_rad: float, measured_rate_rad_s: float) -> float:
        """[rad] where the reference comes to rest if it brakes at A from now (from the
        shaped state when engaged, else the measured one), inside the soft limits: the
        place to hold when the command stream stops."""
        x, v = (self._x, self._v) if self.engaged and math.isfinite(self._x) else \
            (measured_rad, measured_rate_rad_s)
        if not (math.isfinite(x) and math.isfinite(v)):
            return math.nan
        lim = self.limits
        stop = x + v * abs(v) / (2.0 * lim.accel_rad_s2)
        return max(lim.lower_rad, min(lim.upper_rad, stop))

    def _in_envelope(self, x: float, v: float, a: float) -> bool:
        lim = self.limits
        big_a = lim.accel_rad_s2 * (1.0 + 1e-6)
        if not (abs(v) <= lim.rate_rad_s * (1.0 + 1e-6) and abs(a) <= big_a
                and lim.lower_rad <= x <= lim.upper_rad):
            return False
        room = lim.upper_rad - x if v > 0.0 else x - lim.lower_rad
        return v * v <= 2.0 * big_a * room * 1.05

    def step(self, target_rad: float, target_rate_rad_s: float, target_accel_rad_s2: float,
             dt_s: float, measured_rad: float, measured_rate_rad_s: float
             ) -> Tuple[float, float, float]:
        """Return the shaped (position [rad], rate [rad/s], acceleration [rad/s^2]) at this
        sample, ``dt_s`` [s] after the previous one, for the target given.

        ``measured_rad`` / ``measured_rate_rad_s`` (encoder, tachometer) are the start of
        the shaped reference when it engages (bumpless).
        """
        n = self.limits.smoothing_samples
        if n == 1:
            return self._raw_step(target_rad, target_rate_rad_s, target_accel_rad_s2, dt_s,
                                  measured_rad, measured_rate_rad_s)
        if target_rate_rad_s != 0.0 or target_accel_rad_s2 != 0.0:
            raise ValueError('a smoothing shaper takes targets at rest (local position), got '
                             f'rate {target_rate_rad_s!r}, acceleration {target_accel_rad_s2!r}')
        # The average lags the raw profile by (N - 1) dt / 2: engaging, the raw profile
        # starts that far ahead on the axis' line, so that the average starts on the axis
        # at its rate (bumpless).
        lead_s = 0.5 * (n - 1) * dt_s
        engaging = not self.engaged
        x, v, a = self._raw_step(target_rad, 0.0, 0.0, dt_s,
                                 measured_rad + measured_rate_rad_s * lead_s,
                                 measured_rate_rad_s)
        h = self._history
        if engaging:
            h.clear()
            h.extend((x - v * dt_s * (n - 1 - k), v, 0.0) for k in range(n - 1))
        h.append((x, v, a))
        xs = [e[0] for e in h]
        if max(xs) == min(xs):
            return x, v, a              # at rest on the target or a soft limit: exactly there
        lim = self.limits
        xo = min(lim.upper_rad, max(lim.lower_rad, math.fsum(xs) / n))
        return xo, math.fsum(e[1] for e in h) / n, math.fsum(e[2] for e in h) / n

    def _raw_step(self, target_rad: float, target_rate_rad_s: float,
                  target_accel_rad_s2: float, dt_s: float, measured_rad: float,
                  measured_rate_rad_s: float) -> Tuple[float, float, float]:
        """:meth:`step` before the smoothing."""
        lim = self.limits
        big_a, big_v = lim.accel_rad_s2, lim.rate_rad_s
        xt, vt, at = target_rad, target_rate_rad_s, target_accel_rad_s2
        if not self.engaged:
            self.engaged = True
            if (abs(xt - measured_rad) <= self.ENTRY_SNAP_RAD
                    and abs(vt - measured_rate_rad_s) <= self.ENTRY_SNAP_RAD_S
                    and self._in_envelope(xt, vt, at)):
                return self._through(xt, vt, at)
            self._x = measured_rad
            self._v = max(-big_v, min(big_v, measured_rate_rad_s))
            self.shaping = True
            return self._x, self._v, 0.0
        x, v = self._x, self._v
        # 1. continuous with the last output and inside the envelope: pass through (a
        # shaped reference meets its target only within A itself)
        a_match = (vt - v) / dt_s
        if self.shaping:
            # meeting the target: within A, and a position step the loop sees as at most
            # A of acceleration
            slack, tol = 1.0 + 1e-6, 0.5 * big_a * dt_s * dt_s
        else:
            slack, tol = self.ACCEL_SLACK, self.TOLERANCE_RAD
        if (abs(a_match) <= big_a * slack and self._in_envelope(xt, vt, at)
                and abs(x + v * dt_s + 0.5 * a_match * dt_s * dt_s - xt) <= tol):
            return self._through(xt, vt, at)
        # 2. shape: the target clipped into the soft limits, then the braking curve
        xt_c = max(lim.lower_rad, min(lim.upper_rad, xt))
        vt_c = vt if xt_c == xt else 0.0
        at_c = at if xt_c == xt else 0.0
        e = x + v * dt_s - xt_c
        # the braking curve with the relative deceleration left (A plus the target's own
        # acceleration toward the shaped reference): closing on a target that itself
        # decelerates at A leaves none, so the reference then matches the target's rate and
        # closes the gap once the target stops accelerating away (no overshoot)
        closing = -math.copysign(1.0, e)
        a_brake = min(2.0 * big_a, max(big_a + closing * at_c, 0.0))
        de_wanted = -math.copysign(min(math.sqrt(2.0 * a_brake * abs(e)), abs(e) / dt_s), e)
        v_wanted = max(-big_v, min(big_v, vt_c + de_wanted))
        a = max(-big_a, min(big_a, (v_wanted - v) / dt_s))
        vn = v + a * dt_s
        # stopping speed before each soft limit (a smooth function of the position)
        vn = min(vn, math.sqrt(2.0 * big_a * max(lim.upper_rad - x, 0.0)))
        vn = max(vn, -math.sqrt(2.0 * big_a * max(x - lim.lower_rad, 0.0)))
        xn = min(lim.upper_rad, max(lim.lower_rad, x + 0.5 * (v + vn) * dt_s))
        if xn in (lim.lower_rad, lim.upper_rad):
            vn = 0.0
        a = (vn - v) / dt_s
        self._x, self._v = xn, vn
        self.shaping = True
        return xn, vn, a

    def _through(self, x: float, v: float, a: float) -> Tuple[float, float, float]:
        self._x, self._v = x, v
        self.shaping = False
        return x, v, a
