"""One axis servo's per-sample decisions: the pure core the servo node and the batch run.

No rclpy, no clock of its own: every input carries its time. :class:`AxisServo` holds what
an axis servo decides on each encoder sample (spec 3.2.1-3.2.4):

- the mode in force: the supervisor's latest word (``set_mode``); with no word for
  ``antenna_status_timeout_s`` an operating axis sets its brakes (nobody enforces the
  interlocks);
- the reference: the remote pointing stream (``CommandReference``: interpolated, held when
  stale) in remote position; the local control unit's rate or position (``local``) in the
  local modes, each for this axis only; the supervisor's stow position in the stow slew
  (``MODE_STOW``, shaped as a local position move; vla_servo.stow);
- the range checks of every command (travel, rate, acceleration, finite values), each
  refusal returned with its reason and nothing changed;
- the measured position: the encoder interpolated between counts by the tachometer
  (``EncoderInterpolator``), then encoder, GREE or blend (``PositionBlender``);
- the shaping of every position reference into the spec's rate and acceleration
  (``ReferenceShaper``: local position steps, remote commands far from the antenna,
  recovery from a hold, re-entry after any stop or restart; a stop and a position hold at
  the soft limits), tracks passing through unchanged; local position moves also smoothed
  over ``reference_smoothing_s`` (their own shaper, ``local_shaper``);
- the position loop (``AxisLoop``, its travel limits judged on the raw encoder), and the
  safe state (brakes set, no current) for a sample whose measurements the loop refuses;
- a drive that does not follow an operating mode (its power off or a brake set: the
  interlock chain, an overspeed trip, a brake that fails to release): the loop and the
  shaper are held disengaged, with zero rate, so that when the drive comes back the axis
  starts from rest and is shaped onto the plan instead of jumping to a wound-up
  integrator.

The node converts messages into these calls and the result back into messages.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple, Optional

from vla_common.stamps import sample_interval

from vla_servo.axis_loop import (AxisLoop, AxisLoopOutput, AxisLoopParams,
                                 MODE_LOCAL_POSITION, MODE_LOCAL_RATE, MODE_POWER_OFF,
                                 MODE_PRE_STANDBY, MODE_REMOTE_POSITION, MODE_STOW,
                                 OPERATING_MODES, POSITION_MODES, drive_saturation)
from vla_servo.reference import CommandReference, EncoderInterpolator, PositionBlender
from vla_servo.shaper import ReferenceShaper, ShaperLimits


def shaper_limits(p: AxisLoopParams, smoothed: bool = False) -> ShaperLimits:
    """The reference envelope of an axis: its rate and acceleration limits (spec 3.2.7.1)
    and the soft limits ``soft_limit_margin_rad`` inside the limit switches; ``smoothed``
    (local position's shaper): a move's moving average over ``reference_smoothing_s``."""
    n = max(1, round(p.reference_smoothing_s / p.position_period_s)) if smoothed else 1
    return ShaperLimits(p.rate_limit_rad_s, p.local_rate_accel_rad_s2,
                        p.lower_limit_rad + p.soft_limit_margin_rad,
                        p.upper_limit_rad - p.soft_limit_margin_rad, n)


# [s] each guard's timeout, (least, most): a longer one let a stale remote stream be
# extrapolated, a local rate command run, an operating axis go on without its supervisor,
# that much longer (at the 20 deg/min slew limit 2 s is 0.67 deg; 60 s was taken at run
# time, and one local rate command moved the axis 15 deg: review finding)
TIMEOUT_RANGES_S = {'command_timeout_s': (0.05, 2.0), 'local_command_timeout_s': (0.05, 2.0),
                    'antenna_status_timeout_s': (1.5, 10.0)}


def _check_timeout(name: str, value: float) -> None:
    lo, hi = TIMEOUT_RANGES_S[name]
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ValueError(f'{name}={value!r} must be in [{lo}, {hi}] s')


@dataclass(frozen=True)
class AxisServoConfig:
    """Timeouts and the position source of one axis servo (node parameters of the same name).

    Attributes
    ----------
    command_timeout_s : float
        [s] a remote command older than this (by its stamp) is stale: hold position.
    local_command_timeout_s : float
        [s] a local rate command older than this (by receipt) counts as zero.
    antenna_status_timeout_s : float
        [s] no word from the supervisor for this long: an operating axis sets its brakes.
    position_source : str
        Elevation position: 'encoder', 'gree' or 'blend' (``PositionBlender.SOURCES``).
    blend_tau_s : float
        [s] GREE blend time constant.
    encoder_bits : int
        Encoder resolution, spec 3.2.6: 17 bits.
    encoder_interpolation : bool
        Interpolate the encoder between counts by the tachometer (``EncoderInterpolator``);
        False feeds the loop the raw counts, as the memo's loop.
    """

    command_timeout_s: float = 0.5
    local_command_timeout_s: float = 1.0
    antenna_status_timeout_s: float = 3.0
    position_source: str = 'encoder'
    blend_tau_s: float = 10.0
    encoder_bits: int = 17
    encoder_interpolation: bool = True

    def __post_init__(self):
        """Refuse a timeout outside ``TIMEOUT_RANGES_S``, a non-positive or non-finite
        blend time and an encoder of fewer than 8 or more than 32 bits (the source is
        checked by the blender)."""
        if not (isinstance(self.encoder_bits, int) and 8 <= self.encoder_bits <= 32):
            raise ValueError(f'encoder_bits={self.encoder_bits!r} must be an integer in [8, 32]')
        for name in TIMEOUT_RANGES_S:
            _check_timeout(name, getattr(self, name))
        if not (math.isfinite(self.blend_tau_s) and self.blend_tau_s > 0.0):
            raise ValueError(f'blend_tau_s={self.blend_tau_s!r} must be finite and > 0')


class AxisServoOutput(NamedTuple):
    """What one sample decided (a NamedTuple: one per sample, cheap to build).

    Attributes
    ----------
    mode : int
        Mode the loop ran in (PRE_STANDBY when the supervisor is silent).
    reference_rad : float
        [rad] position reference after shaping (NaN in local rate, the non-operating
        modes and while the drive does not follow).
    position_rad : float
        [rad] measured position the loop used (encoder, GREE or blend).
    stale : bool
        Remote position without a fresh command: holding position.
    loop : AxisLoopOutput
        The drive input (rate command, current feedforward, power, brakes) and loop flags.
    fault : str
        Why the sample ran in the safe state or the mode was overruled ('' if neither).
    """

    mode: int
    reference_rad: float
    position_rad: float
    stale: bool
    loop: AxisLoopOutput
    fault: str


def command_out_of_range(p: AxisLoopParams, pos: float, rate: float, acc: float) -> str:
    """Return why a remote pointing sample is refused ('' if acceptable)."""
    if not all(map(math.isfinite, (pos, rate, acc))):
        return f'pointing command {(pos, rate, acc)!r} has a non-finite value'
    if not p.lower_limit_rad <= pos <= p.upper_limit_rad:
        return (f'position {pos:.6f} rad outside the travel {p.lower_limit_rad:.4f}..'
                f'{p.upper_limit_rad:.4f} rad')
    if abs(rate) > 1.05 * p.rate_limit_rad_s:
        return f'rate {rate:.4e} rad/s above the drive limit {p.rate_limit_rad_s:.4e} rad/s'
    # The ephemeris plans within 15 deg/min^2; ten times that is no trajectory of its.
    if abs(acc) > 10.0 * p.local_rate_accel_rad_s2:
        return (f'acceleration {acc:.3e} rad/s^2 above 10 x the planning limit '
                f'{p.local_rate_accel_rad_s2:.3e} rad/s^2')
    return ''


def trains_loaded(p: AxisLoopParams, motor_current_a) -> bool:
    """Both gear trains on their flanks: with the torque bias (spec 3.2.7.1) motor 1
    pushes positive and motor 2 negative (currents demand/2 +- bias); a demand beyond
    twice the bias reverses one, and its train crosses the backlash."""
    return p.torque_bias_a <= 0.0 or motor_current_a[0] >= 0.0 >= motor_current_a[1]


class AxisServo:
    """Every per-sample decision of one axis servo (see the module docstring).

    Parameters
    ----------
    params : AxisLoopParams
        The position loop's design.
    config : AxisServoConfig
        Timeouts and position source.
    axis : str
        'az' or 'el' (named in the refusal reasons).
    """

    def __init__(self, params: AxisLoopParams, config: AxisServoConfig = AxisServoConfig(),
                 axis: str = 'az'):
        """Build powered off with the brakes set, with no command and no supervisor word."""
        self.axis = axis
        self.params = params
        self.config = config
        self.loop = AxisLoop(params)
        self.shaper = ReferenceShaper(shaper_limits(params))     # remote position
        self.local_shaper = ReferenceShaper(shaper_limits(params, smoothed=True))
        self.reference = CommandReference(config.command_timeout_s)
        self.blender = PositionBlender(config.position_source, config.blend_tau_s)
        self.interpolator = (EncoderInterpolator(2.0 * math.pi / (1 << config.encoder_bits))
                             if config.encoder_interpolation else None)
        self.mode = MODE_POWER_OFF
        self.override = False
        self._supervisor_t = -math.inf    # receipt time of the supervisor's last word [s]
        self._local_rate: Optional[tuple] = None    # (receipt t [s], rate [rad/s])
        self._local_target: Optional[float] = None  # [rad] local position target
        self._local_hold: Optional[float] = None    # [rad] position held in local position
        self._stow_rad = math.nan                   # [rad] the stow target (NaN: hold)
        self._t_prev: Optional[float] = None     # the last sample's stamp and receipt [s]
        self._now_prev: Optional[float] = None

    # ---- inputs -------------------------------------------------------------------------
    def set_mode(self, mode: int, override: bool, now_s: float,
                 stow_rad: float = math.nan) -> None:
        """Take the supervisor's mode for this axis, received at ``now_s`` [s], and where
        its stow slew goes (``stow_rad`` [rad], used in MODE_STOW; NaN or outside the
        travel: the stow holds where the axis is).

        A mode change forgets every hold and local command (a command given for the old
        mode is no command for the new one) and re-engages the reference shaper from the
        axis.
        """
        p = self.params
        self._stow_rad = (float(stow_rad) if math.isfinite(stow_rad)
                          and p.lower_limit_rad <= stow_rad <= p.upper_limit_rad else math.nan)
        if mode != self.mode:
            self._reset_shapers()        # the new mode's reference starts from the axis
            self.reference.clear_hold()
            self._local_rate = None
            self._local_target = None
            self._local_hold = None
        self.mode = int(mode)
        self.override = bool(override)
        self._supervisor_t = now_s

    def pointing(self, t_s: float, position_rad: float, rate_rad_s: float,
                 accel_rad_s2: float) -> str:
        """Take a remote pointing sample valid at ``t_s``; return why refused ('' if taken)."""
        why = command_out_of_range(self.params, position_rad, rate_rad_s, accel_rad_s2)
        if why:
            return f'{self.axis} pointing command refused: {why}'
        try:
            self.reference.set(t_s, position_rad, rate_rad_s, accel_rad_s2)
        except ValueError as exc:
            return f'{self.axis} pointing command refused: {exc}'
        return ''

    def local_stamp_refusal(self, age_s: float) -> str:
        """Why a local command ``age_s`` [s] old by its stamp (negative: stamped ahead) is
        refused ('' if taken): one older, or further ahead, than
        ``local_command_timeout_s`` is a delayed or replayed command, or from a clock far
        off. NaN (no stamp) is taken."""
        timeout = self.config.local_command_timeout_s
        if math.isnan(age_s) or abs(age_s) <= timeout:
            return ''
        return (f'{self.axis} local command refused: stamped {age_s:+.2f} s from now (its '
                f'age must be within +-{timeout:g} s, local_command_timeout_s)')

    def local_rate(self, now_s: float, rate_rad_s: float) -> str:
        """Take a local rate command for this axis (used in local rate); return the refusal."""
        p = self.params
        if not (math.isfinite(rate_rad_s) and abs(rate_rad_s) <= p.rate_limit_rad_s * (1 + 1e-9)):
            return (f'{self.axis} local rate {rate_rad_s!r} rad/s refused: |rate| must be <= '
                    f'{p.rate_limit_rad_s:.4e} rad/s (20 deg/min)')
        self._local_rate = (now_s, float(rate_rad_s))
        return ''

    def local_position(self, position_rad: float) -> str:
        """Take a local position target for this axis (used in local position)."""
        p = self.params
        if not (math.isfinite(position_rad)
                and p.lower_limit_rad <= position_rad <= p.upper_limit_rad):
            return (f'{self.axis} local position {position_rad!r} rad refused: outside the '
                    f'travel {p.lower_limit_rad:.4f}..{p.upper_limit_rad:.4f} rad')
        self._local_target = float(position_rad)
        return ''

    def gree(self, t_s: float, elevation_rad: float, nulled: bool) -> None:
        """Take a GREE reading at ``t_s`` [s] (``nulled``: the instrument is nulled)."""
        self.blender.set_gree(t_s, elevation_rad, nulled)

    def retune(self, params: AxisLoopParams) -> None:
        """Use a new loop design; it re-engages bumplessly at the next sample."""
        self.params = params
        old, self.loop = self.loop, AxisLoop(params)
        self.loop.take_over(old)
        self.shaper = ReferenceShaper(shaper_limits(params))
        self.local_shaper = ReferenceShaper(shaper_limits(params, smoothed=True))

    def _reset_shapers(self) -> None:
        self.shaper.reset()
        self.local_shaper.reset()

    def follows_command(self, r: AxisServoOutput) -> bool:
        """Whether the sample ``r`` follows the remote pointing command as given: remote
        position, a fresh command, the reference not shaped toward it (nor held at a
        stale command's stopping point), the drive engaged (a reference: NaN when not).
        The plan's TRACKING alone is not on source: an axis that set out late catches up
        with it after the plan says so (AxisStatus.following_command)."""
        return bool(r.mode == MODE_REMOTE_POSITION and not r.stale and not self.shaper.shaping
                    and math.isfinite(r.reference_rad))

    @property
    def shaping(self) -> bool:
        """True while the position reference is shaped (it differs from the target)."""
        return self.shaper.shaping or self.local_shaper.shaping

    def set_command_timeout(self, timeout_s: float) -> None:
        """Change the remote command's stale timeout [s] (within ``TIMEOUT_RANGES_S``)."""
        _check_timeout('command_timeout_s', timeout_s)
        self.reference.timeout_s = float(timeout_s)

    # ---- the sample ---------------------------------------------------------------------
    def step(self, t_s: float, now_s: float, encoder_rad: float, tach_rate_rad_s: float,
             limit_upper: bool, limit_lower: bool, current_limited: bool,
             motor_current_a, drive_ready: bool = True) -> AxisServoOutput:
        """Run one position-loop sample stamped ``t_s`` [s], received at ``now_s`` [s].

        ``encoder_rad``, ``tach_rate_rad_s``, the limit switches (any of the pair tripped),
        the drive's current-limit flag and its two motor currents [A] are the drive's
        sensor sample; ``drive_ready``: its power on and both brakes released. Never
        raises on bad measurements: the sample then runs powered off with the brakes set
        and ``fault`` says why.
        """
        p = self.params
        # the stamps step with the plant's system clock; the time between samples does not
        dt = (p.position_period_s if self._t_prev is None else
              sample_interval(t_s - self._t_prev, now_s - self._now_prev, p.position_period_s))
        self._t_prev, self._now_prev = t_s, now_s
        if not math.isfinite(encoder_rad):
            pos = math.nan
            if self.interpolator is not None:
                self.interpolator.reset()
        else:
            shaft = (self.interpolator.position(encoder_rad, tach_rate_rad_s, dt)
                     if self.interpolator is not None else encoder_rad)
            pos = self.blender.position(t_s, shaft, dt)
        mode, fault = self.mode, ''
        silent_s = now_s - self._supervisor_t
        if mode in OPERATING_MODES and silent_s > self.config.antenna_status_timeout_s:
            fault = (f'{self.axis}: no antenna_status for {silent_s:.1f} s '
                     f'(> {self.config.antenna_status_timeout_s:.1f} s): brakes set until '
                     'the supervisor is back')
            mode = MODE_PRE_STANDBY
        ref, rate, acc, stale = math.nan, 0.0, 0.0, False
        if mode == MODE_REMOTE_POSITION:
            # a stream that goes stale is held where the axis can stop, not where it was
            r = self.reference.at(t_s, self.shaper.stopping_point(pos, tach_rate_rad_s)
                                  if math.isfinite(pos) else pos)
            ref, rate, acc, stale = r.position_rad, r.rate_rad_s, r.accel_rad_s2, r.stale
        elif mode == MODE_LOCAL_RATE:
            lr = self._local_rate
            fresh = lr is not None and now_s - lr[0] <= self.config.local_command_timeout_s
            rate = lr[1] if fresh else 0.0
        elif mode == MODE_STOW:
            if self._local_hold is None and math.isfinite(pos):
                self._local_hold = pos    # no stow position: hold where it is
            ref = self._stow_rad if math.isfinite(self._stow_rad) else (
                self._local_hold if self._local_hold is not None else math.nan)
        elif mode == MODE_LOCAL_POSITION:
            if self._local_target is not None:
                self._local_hold = self._local_target
            elif self._local_hold is None and math.isfinite(pos):
                self._local_hold = pos    # entering local position: hold where it is
            ref = self._local_hold if self._local_hold is not None else math.nan
        measured = math.isfinite(tach_rate_rad_s) and (
            mode not in POSITION_MODES or math.isfinite(pos))
        if mode in OPERATING_MODES and not drive_ready and measured:
            # the drive does not follow: hold the loop disengaged (module docstring), ask
            # for the operating state so that the drive can come back (a bad measurement
            # takes the safe state below instead: review finding, it asked for the brakes
            # released on a NaN encoder)
            self._reset_shapers()
            self.loop.reset()
            error = ref - pos if mode in POSITION_MODES else math.nan
            out = AxisLoopOutput(0.0, 0.0, error, bool(current_limited), True, True)
            # no reference while disengaged (NaN, as in local rate)
            return AxisServoOutput(mode, math.nan, pos, stale, out, fault)
        if mode in POSITION_MODES and math.isfinite(ref) and math.isfinite(pos) \
                and math.isfinite(tach_rate_rad_s):
            shaper = self.shaper if mode == MODE_REMOTE_POSITION else self.local_shaper
            # (the stow slew is shaped as a local position move: smoothed, 20 deg/min)
            ref, rate, acc = shaper.step(ref, rate, acc, dt, pos, tach_rate_rad_s)
        else:
            self._reset_shapers()    # out of the position modes: re-engage from the axis
        try:
            out = self.loop.step(mode, ref, rate, acc, pos, tach_rate_rad_s, dt,
                                 limit_upper=limit_upper, limit_lower=limit_lower,
                                 drive_saturation=drive_saturation(current_limited,
                                                                   motor_current_a),
                                 encoder_rad=encoder_rad,
                                 motor_current_a=sum(motor_current_a),
                                 trains_loaded=trains_loaded(p, motor_current_a))
        except ValueError as exc:
            # Bad measurement: safe state (brakes, no current) for this sample, say why.
            fault = f'{self.axis} loop sample refused: {exc}; brakes set'
            self.loop.reset()
            out = self.loop.step(MODE_POWER_OFF, 0.0, 0.0, 0.0, 0.0, 0.0, dt)
        return AxisServoOutput(mode, ref, pos, stale, out, fault)
