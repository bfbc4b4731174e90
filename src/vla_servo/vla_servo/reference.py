"""Reference handling for one axis: command interpolation, stale hold, encoder
interpolation, position blending.

Pure core (no rclpy, no clock). The 20 Hz pointing command carries position, rate and
acceleration at its stamp; the 200 Hz loop evaluates the second-order Taylor polynomial at
its own sample time (spec 3.2.2.3 sampled-data input; memo Eq. 1.8 gives why the rate and
acceleration matter: a type-2 loop's error is C2 r'' = r''/Ka).
"""

from dataclasses import dataclass
import math
from typing import Optional


@dataclass(frozen=True)
class ReferenceSample:
    """Reference at one loop sample."""

    position_rad: float        # [rad]
    rate_rad_s: float          # [rad/s]
    accel_rad_s2: float        # [rad/s^2]
    stale: bool                # no fresh command: holding position


class CommandReference:
    """Interpolate the remote command stream; hold position when it goes stale.

    Parameters
    ----------
    timeout_s : float
        [s] a command older than this (by its stamp, against the loop time) is stale.
    """

    def __init__(self, timeout_s: float = 0.5):
        """Build with no command (stale until the first one)."""
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f'timeout_s={timeout_s!r} must be finite and > 0')
        self.timeout_s = timeout_s
        self._cmd = None
        self._hold: Optional[float] = None

    def set(self, t_s: float, position_rad: float, rate_rad_s: float,
            accel_rad_s2: float) -> None:
        """Store the command valid at ``t_s`` [s]; ValueError (nothing stored) if non-finite."""
        vals = (t_s, position_rad, rate_rad_s, accel_rad_s2)
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f'pointing command {vals!r} has a non-finite value: ignored')
        self._cmd = tuple(float(v) for v in vals)

    def clear_hold(self) -> None:
        """Forget the hold position (call on entering the mode)."""
        self._hold = None

    def at(self, t_s: float, measured_rad: float) -> ReferenceSample:
        """Return the reference at loop time ``t_s`` [s].

        A command is fresh while ``|t_s - stamp| <= timeout_s``: one stamped further in the
        future (a clock mismatch between nodes) is as stale as an old one, since
        extrapolating it back in time would command anywhere. When stale, the axis holds
        ``measured_rad`` of the first stale sample where it is finite (AxisServo gives the
        point where the axis can stop).
        """
        if self._cmd is not None:
            t0, x0, v0, a0 = self._cmd
            dt = t_s - t0
            if abs(dt) <= self.timeout_s:
                self._hold = None
                return ReferenceSample(x0 + v0 * dt + 0.5 * a0 * dt * dt, v0 + a0 * dt,
                                       a0, False)
        if self._hold is None and math.isfinite(measured_rad):
            self._hold = measured_rad
        hold = self._hold if self._hold is not None else math.nan
        return ReferenceSample(hold, 0.0, 0.0, True)


class PositionBlender:
    """Measured elevation from encoder, GREE, or a complementary blend of both.

    ``blend``: position = encoder + low-pass(GREE - encoder) with time constant ``tau_s``,
    so the fast loop sees the encoder and the low-frequency truth comes from the GREE.
    Without a valid GREE reading (older than ``timeout_s``) 'gree' falls back to the encoder
    and 'blend' keeps its last correction.
    """

    SOURCES = ('encoder', 'gree', 'blend')

    def __init__(self, source: str = 'encoder', tau_s: float = 10.0, timeout_s: float = 1.0):
        """Build; ValueError on an unknown source or a non-positive time."""
        if source not in self.SOURCES:
            raise ValueError(f'position_source={source!r} must be one of {self.SOURCES}')
        if not (tau_s > 0.0 and timeout_s > 0.0):
            raise ValueError(f'tau_s={tau_s!r} and timeout_s={timeout_s!r} must be > 0')
        self.source = source
        self.tau_s = tau_s
        self.timeout_s = timeout_s
        self._gree = None
        self._corr: Optional[float] = None
        self.gree_minus_encoder_rad = math.nan

    def set_gree(self, t_s: float, elevation_rad: float, valid: bool) -> None:
        """Store a GREE reading at ``t_s`` [s] (``valid``: status nulled)."""
        if valid and math.isfinite(elevation_rad):
            self._gree = (t_s, float(elevation_rad))

    def position(self, t_s: float, encoder_rad: float, dt_s: float) -> float:
        """Return the position for the loop [rad] at ``t_s``; ``dt_s`` [s] since last call."""
        g = self._gree
        fresh = g is not None and t_s - g[0] <= self.timeout_s
        self.gree_minus_encoder_rad = (g[1] - encoder_rad) if fresh else math.nan
        if self.source == 'encoder' or (self.source == 'gree' and not fresh):
            return encoder_rad
        if self.source == 'gree':
            return g[1]
        if fresh:
            d = g[1] - encoder_rad
            if self._corr is None:
                self._corr = d
            else:
                self._corr += (d - self._corr) * min(1.0, dt_s / self.tau_s)
        return encoder_rad + (self._corr or 0.0)


class EncoderInterpolator:
    """The shaft angle between the encoder's counts, from the tachometer on the same shaft.

    The 17-bit encoder (spec 3.2.6) reports the count nearest the shaft angle, so the angle
    lies within q/2 of the reading (q = 2 pi / 2^bits, 9.9 arcsec). Fed straight to the
    loop, each count is a 9.9 arcsec step, and while the axis moves at a multiple of q per
    loop sample (50 counts/s, 495 arcsec/s at 50 Hz) the sampled quantisation error beats
    slowly: the loop follows it, and the boresight's acceleration in 1 s means reached 1.9x
    the 15 deg/min^2 of spec 3.2.7.1 in a 10 deg move (1.07x with a 24-bit encoder).

    The estimate integrates the tach rate (trapezoid) and is pulled back into the reading's
    cell [e - q/2, e + q/2] at no more than :attr:`SYNC_RATE_RAD_S`, never farther than q
    from the reading. The rate limit makes the first count change after rest (where the
    true angle in its cell is unknown, up to q/2 off) a slow correction instead of a step.
    The tach and the encoder sit on the same shaft in every plant (vla_plant.models), so
    between counts the two agree to the tach noise.
    """

    # [rad/s] 0.4 arcsec/s: an initial q/2 offset is absorbed within about 12 s of motion,
    # and the loop's response to the correction stays a few percent of 15 deg/min^2
    # (measured, test_shaper: 1e-5 rad/s gave 1.12x in a 30 deg move, 2e-6 1.07x)
    SYNC_RATE_RAD_S = 2.0e-6

    def __init__(self, quantum_rad: float):
        """Build for an encoder quantum [rad] (> 0); the first sample starts at the reading."""
        if not (math.isfinite(quantum_rad) and quantum_rad > 0.0):
            raise ValueError(f'quantum_rad={quantum_rad!r} must be finite and > 0')
        self.quantum_rad = quantum_rad
        self.reset()

    def reset(self) -> None:
        """Start again at the next reading."""
        self._x = math.nan
        self._tach = 0.0

    def position(self, encoder_rad: float, tach_rate_rad_s: float, dt_s: float) -> float:
        """Return the interpolated shaft angle [rad] for this sample, ``dt_s`` [s] after the
        last. A non-finite tach, or a reading that jumps by more than two counts beyond
        the tach's motion (an encoder fault the supervisor judges), restarts at the
        reading."""
        q = self.quantum_rad
        x = self._x
        if not (math.isfinite(tach_rate_rad_s) and math.isfinite(x)):
            self._x = encoder_rad if math.isfinite(tach_rate_rad_s) else math.nan
            self._tach = tach_rate_rad_s if math.isfinite(tach_rate_rad_s) else 0.0
            return encoder_rad
        x += 0.5 * (self._tach + tach_rate_rad_s) * dt_s
        self._tach = tach_rate_rad_s
        if abs(x - encoder_rad) > 2.0 * q:
            self._x = encoder_rad
            return encoder_rad
        step = self.SYNC_RATE_RAD_S * dt_s
        x += max(-step, min(step, min(encoder_rad + 0.5 * q, max(encoder_rad - 0.5 * q, x)) - x))
        x = min(encoder_rad + q, max(encoder_rad - q, x))
        self._x = x
        return x
