"""The supervisor's mode state machine, interlocks and command authority (spec 3.2.1-3.2.3).

Pure core (no rclpy, no clock: every call takes ``t_s``). Numbers follow AxisStatus.MODE_*,
AxisStatus.INTERLOCK_*, SetMode.REQUESTER_* / AXIS_* and AntennaStatus.AUTHORITY_*.

Rules (spec paragraph in brackets):

* Emergency off [3.2.1.1] is accepted from every state, from the local unit and remotely,
  whoever holds authority; it removes power and sets the brakes on both axes. It is left
  only by a power-off request (the reset), then power on as usual.
* Power on-off [3.2.1.2] is antenna-wide. Power on (a request for standby or pre-standby
  while powered off) enters pre-standby for the start-up hold [3.2.1.3].
* Pre-standby [3.2.1.3] is held while the start-up hold lasts or an interlock is present on
  the axis; it is left for standby automatically. Pre-standby cannot be requested.
  An interlock in standby or in an operating mode drops that axis back to pre-standby.
* Standby and the operating modes (local rate, local position, remote position) [3.2.2]:
  operating modes are entered from standby or directly from one another [3.2.3].
* Brakes are set and drive power is off in every non-operating mode [3.2.1].
* Command authority: the local control unit may take authority at any time; while it holds
  it every remote request except emergency off is refused with a reason, and axes in remote
  position drop to standby (the central computer's stream is no longer obeyed), and remote
  position cannot be selected by anyone. The central computer regains authority when the
  local unit releases it. Each requester has its own endpoints (the supervisor node's
  ``local/`` services for the local unit), so the requester is not self-declared.
* Limit override [3.2.1.4]: granted only while a limit of the axis is tripped; it masks the
  limit interlock only while the axis does not move further into that limit (the servo
  also clamps its rate command, see axis_loop); it is withdrawn when the limit clears, and
  an axis its withdrawal leaves blocked drops to pre-standby at once.

* Stow (vla_servo.stow drives it): the stow slew (MODE_STOW, an operating mode) is entered
  by the supervisor only; while a stow is in force every request but emergency off, power
  off and power on (the stow needs the drive) is refused with its reason
  (``stow_refusal``); without the central computer's
  heartbeat remote position is refused (``remote_refusal``) and held (``hold_remote``).

Every refused request returns a reason in words and changes no state.
"""

from collections import deque
from dataclasses import dataclass
import math
from typing import Dict, Optional, Sequence, Tuple

from vla_common.mount import SLEW_RATE_RAD_S, TRAVEL_RAD

from vla_servo.axis_loop import (ALL_MODES, MODE_EMERGENCY_OFF, MODE_LOCAL_POSITION,
                                 MODE_LOCAL_RATE, MODE_POWER_OFF, MODE_PRE_STANDBY,
                                 MODE_REMOTE_POSITION, MODE_STANDBY, MODE_STOW,
                                 OPERATING_MODES)

INTERLOCK_LIMIT_UPPER = 1
INTERLOCK_LIMIT_LOWER = 2
INTERLOCK_OVERSPEED = 4
INTERLOCK_OVERLOAD = 8
INTERLOCK_MOTOR_THERMAL = 16
INTERLOCK_STOW = 32
INTERLOCK_LIMIT_SWITCH_FAULT = 64
INTERLOCK_EMERGENCY_OFF = 128
INTERLOCK_SENSOR_STALE = 256
INTERLOCK_SERVO_STALE = 512
INTERLOCK_DRIVE_FEEDBACK = 1024
INTERLOCK_ENCODER_TACH = 2048
LIMIT_BITS = INTERLOCK_LIMIT_UPPER | INTERLOCK_LIMIT_LOWER
INTERLOCK_NAMES = {
    INTERLOCK_LIMIT_UPPER: 'upper limit', INTERLOCK_LIMIT_LOWER: 'lower limit',
    INTERLOCK_OVERSPEED: 'overspeed', INTERLOCK_OVERLOAD: 'overload',
    INTERLOCK_MOTOR_THERMAL: 'motor thermal overload', INTERLOCK_STOW: 'stow pin engaged',
    INTERLOCK_LIMIT_SWITCH_FAULT: 'redundant limit switches disagree',
    INTERLOCK_EMERGENCY_OFF: 'emergency off', INTERLOCK_SENSOR_STALE: 'sensor data stale',
    INTERLOCK_SERVO_STALE: 'servo not reporting',
    INTERLOCK_DRIVE_FEEDBACK: 'drive brake/power feedback disagrees with the mode',
    INTERLOCK_ENCODER_TACH: 'encoder and tachometer disagree',
}

NOTES_KEPT = 50                # transitions kept until the caller drains them
REQUESTER_REMOTE = 0
REQUESTER_LOCAL = 1
AUTHORITY_REMOTE = 0
AUTHORITY_LOCAL = 1
AXIS_AZ = 0
AXIS_EL = 1
AXIS_BOTH = 2
AXES = ('az', 'el')
MODE_NAMES = {
    MODE_EMERGENCY_OFF: 'emergency off', MODE_POWER_OFF: 'power off',
    MODE_PRE_STANDBY: 'pre-standby', MODE_STANDBY: 'standby',
    MODE_LOCAL_RATE: 'local rate', MODE_LOCAL_POSITION: 'local position',
    MODE_REMOTE_POSITION: 'remote position', MODE_STOW: 'stow',
}
REQUESTER_NAMES = {REQUESTER_REMOTE: 'central computer', REQUESTER_LOCAL: 'local control unit'}


def interlock_text(bits: int) -> str:
    """Return the interlock bits in words ('none' when clear)."""
    names = [name for bit, name in INTERLOCK_NAMES.items() if bits & bit]
    return ', '.join(names) if names else 'none'


@dataclass(frozen=True)
class ModeParams:
    """Parameters of the mode machine and the interlock monitor (SI)."""

    startup_hold_s: float = 2.0        # [s] pre-standby start-up hold, spec 3.2.1.3
    power_on_at_start: bool = True     # power on when the supervisor starts (brief)
    override_creep_rad_s: float = 1.0e-5  # [rad/s] rate into a limit that ends the override
    overspeed_rad_s: float = 1.25 * SLEW_RATE_RAD_S  # [rad/s] 125 % of 20 deg/min, spec
    #                                    3.2.7.1 (drive interlock)
    overload_current_a: float = 24.0   # [A] per motor: at the 200 % current limit
    overload_time_s: float = 0.5       # [s] 200 % allowed 0.5 s, spec 3.2.7.1.1
    sensor_timeout_s: float = 0.1      # [s] no sensor message -> INTERLOCK_SENSOR_STALE
    feedback_grace_s: float = 0.5      # [s] brake/power feedback may lag the mode this long
    # Travel of the encoder check, a second line behind the limit switches (spec 3.2.1.4,
    # 3.2.1.6): an encoder beyond a limit by more than the margin trips that limit even when
    # both switches of the pair have failed, and says the switches are faulty.
    az_lower_limit_rad: float = TRAVEL_RAD['az'][0]   # [rad] (vla_common.mount)
    az_upper_limit_rad: float = TRAVEL_RAD['az'][1]   # [rad]
    el_lower_limit_rad: float = TRAVEL_RAD['el'][0]   # [rad]
    el_upper_limit_rad: float = TRAVEL_RAD['el'][1]   # [rad]
    travel_check_margin_rad: float = 0.02 * math.pi / 180.0  # [rad] ~7 encoder counts
    # The two switches of a redundant pair never trip at the same angle (the plant spreads
    # them by its limit_switch_spread_rad, 0.01 deg): within this band about a limit they
    # may disagree; outside it (or without a position) a disagreement lasting
    # switch_disagree_s is the switch-fault interlock.
    switch_window_rad: float = 0.015 * math.pi / 180.0   # [rad]
    switch_disagree_s: float = 0.5                        # [s]
    # The encoder's travel over a window against the tachometer's integral over it: a
    # stuck, jumping or noisy encoder, or a lost tachometer, disagrees by more than the
    # tolerance (plus a fraction of the travel, the tach's scale error); latched until the
    # axis is powered off. Healthy, the two agree within one count (9.9 arcsec, measured
    # on the flexible plant in the worst-case wind); the tolerance is 3.6 counts.
    encoder_check_window_s: float = 0.5                          # [s]
    encoder_check_tolerance_rad: float = 0.01 * math.pi / 180.0  # [rad] 36 arcsec
    encoder_check_fraction: float = 0.05                         # [1]

    def __post_init__(self):
        """Validate; raise ValueError naming the value and its valid range."""
        for name in ('startup_hold_s', 'override_creep_rad_s', 'overspeed_rad_s',
                     'overload_current_a', 'overload_time_s', 'sensor_timeout_s',
                     'feedback_grace_s', 'switch_window_rad', 'switch_disagree_s',
                     'encoder_check_window_s', 'encoder_check_tolerance_rad',
                     'encoder_check_fraction'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0) or (name != 'startup_hold_s' and v == 0):
                raise ValueError(f'{name}={v!r} must be finite and > 0 (startup_hold_s >= 0)')


@dataclass(frozen=True)
class Decision:
    """Answer to a request: success and the reason in words."""

    success: bool
    message: str


class Lasting:
    """Whether a condition has held for a time: it restarts whenever the condition clears
    (an overload, a switch disagreement, a feedback mismatch must last to count)."""

    def __init__(self):
        """Build with the condition not seen."""
        self.since: Optional[float] = None

    def held(self, t_s: float, condition: bool, duration_s: float) -> bool:
        """Return True if ``condition`` has been true from ``duration_s`` [s] ago to
        ``t_s`` [s] in every call."""
        if not condition:
            self.since = None
            return False
        if self.since is None:
            self.since = t_s
        return t_s - self.since >= duration_s


class InterlockMonitor:
    """Raw interlock bits of one axis from its sensor readings (spec 3.2.1.4-3.2.1.6).

    Limit switches are fail-safe: either switch of a redundant pair tripped counts as the
    limit tripped, and a disagreement between the two is itself an interlock (3.2.3.1)
    outside the band where the pair's spread lets them disagree, once it lasts
    ``switch_disagree_s``.
    """

    def __init__(self, params: ModeParams, axis: Optional[str] = None):
        """Build with no history; ``axis`` ('az'/'el') enables the encoder travel check."""
        if axis not in (None, 'az', 'el'):
            raise ValueError(f'axis={axis!r} must be az, el or None')
        self.params = params
        self._travel = None if axis is None else (
            getattr(params, f'{axis}_lower_limit_rad'), getattr(params, f'{axis}_upper_limit_rad'))
        self._overload = Lasting()
        self._disagree = Lasting()
        self._last_t: Optional[float] = None
        self.thermal_reported = False

    def update(self, t_s: float, tach_rate_rad_s: float, motor_current_a: Sequence[float],
               motor_overload: Sequence[bool], limit_upper: Sequence[bool],
               limit_lower: Sequence[bool], stow_pin_engaged: bool,
               position_rad: float = math.nan) -> int:
        """Return the raw interlock bits for one sensor sample at ``t_s`` [s].

        Parameters
        ----------
        tach_rate_rad_s : float
            [rad/s] axis rate (non-finite counts as overspeed: fail safe).
        motor_current_a : sequence of 2 float
            [A] measured motor currents.
        motor_overload, limit_upper, limit_lower : sequences of 2 bool
            Thermal switches and redundant limit switches (True = tripped).
        stow_pin_engaged : bool
        position_rad : float
            [rad] encoder angle, for the travel check (NaN: no check this sample).
        """
        p = self.params
        bits = 0
        up, low = list(limit_upper), list(limit_lower)
        if self._travel is not None and math.isfinite(position_rad):
            lo, hi = self._travel
            if position_rad > hi + p.travel_check_margin_rad and not all(up):
                bits |= INTERLOCK_LIMIT_UPPER | INTERLOCK_LIMIT_SWITCH_FAULT
            if position_rad < lo - p.travel_check_margin_rad and not all(low):
                bits |= INTERLOCK_LIMIT_LOWER | INTERLOCK_LIMIT_SWITCH_FAULT
        if any(up):
            bits |= INTERLOCK_LIMIT_UPPER
        if any(low):
            bits |= INTERLOCK_LIMIT_LOWER
        if any(up) and any(low):
            bits |= INTERLOCK_LIMIT_SWITCH_FAULT       # both ends at once: never real
        # between the two angles of a pair (the band about a limit) they may disagree
        near = self._travel is not None and math.isfinite(position_rad) and min(
            abs(position_rad - self._travel[0]),
            abs(position_rad - self._travel[1])) <= p.switch_window_rad
        disagree = (up[0] != up[1] or low[0] != low[1]) and not near
        if self._disagree.held(t_s, disagree, p.switch_disagree_s):
            bits |= INTERLOCK_LIMIT_SWITCH_FAULT
        if not math.isfinite(tach_rate_rad_s) or abs(tach_rate_rad_s) > p.overspeed_rad_s:
            bits |= INTERLOCK_OVERSPEED
        high = any((not math.isfinite(i)) or abs(i) >= p.overload_current_a
                   for i in motor_current_a)
        if self._overload.held(t_s, high, p.overload_time_s):
            bits |= INTERLOCK_OVERLOAD
        if any(motor_overload):
            bits |= INTERLOCK_MOTOR_THERMAL
        self.thermal_reported = any(motor_overload)
        if stow_pin_engaged:
            bits |= INTERLOCK_STOW
        self._last_t = t_s
        return bits


class DriveFeedbackCheck:
    """One axis' drive feedback (power, both brakes) against the mode in force.

    In a non-operating mode the drive must be unpowered with both brakes set; in an
    operating mode both brakes must be released. A mismatch that lasts ``feedback_grace_s``
    (the brakes' actuation and the drive_enable round trip) is INTERLOCK_DRIVE_FEEDBACK: a
    drive powered against the interlock chain, a brake that fails to set or to release.
    """

    def __init__(self, params: ModeParams):
        """Build with no mismatch seen."""
        self.params = params
        self._mismatch = Lasting()
        self.reason = ''

    def update(self, t_s: float, enabled: bool, drive_power_on: bool,
               brake_set: Sequence[bool], servo_alive: bool = True) -> int:
        """Return INTERLOCK_DRIVE_FEEDBACK or 0 for a sample at ``t_s`` [s]; ``reason``
        says what disagrees. Without a live servo nothing releases the brakes of an
        operating axis (the drive's watchdog sets them): that is the servo-stale
        interlock's case, not a feedback fault."""
        if enabled:
            why = '' if not any(brake_set) or not servo_alive else \
                'brake set in an operating mode'
        elif drive_power_on:
            why = 'drive powered in a non-operating mode'
        else:
            why = '' if all(brake_set) else 'brake released in a non-operating mode'
        if not self._mismatch.held(t_s, bool(why), self.params.feedback_grace_s):
            if not why:
                self.reason = ''
            return 0
        self.reason = why
        return INTERLOCK_DRIVE_FEEDBACK


class EncoderTachCheck:
    """One axis' encoder against its tachometer (``ModeParams.encoder_check_*``).

    Over the last ``encoder_check_window_s`` the encoder's travel must equal the tach
    rate's integral within ``encoder_check_tolerance_rad`` + ``encoder_check_fraction`` of
    it; a sample that breaks this latches INTERLOCK_ENCODER_TACH until :meth:`clear` (the
    supervisor clears it when the axis is powered off): a stuck encoder does not look
    healthy again because the axis stopped. A gap longer than the window, or a non-finite
    tach, restarts the window (the sensor-stale and overspeed interlocks cover those). A
    non-finite encoder is the encoder failed: latched at once (nothing else judges the
    axis without its position; the servo, refusing the sample, set the brakes and asked
    for them released again at every other sample).
    """

    def __init__(self, params: ModeParams):
        """Build with an empty window and no fault."""
        self.params = params
        self._window: deque = deque()      # (t [s], encoder [rad], tach integral [rad])
        self._integral = 0.0
        self._last: Optional[Tuple[float, float]] = None     # (t, tach) of the last sample
        self.reason = ''

    def clear(self) -> None:
        """Forget the latched fault and the window."""
        self.reason = ''
        self._window.clear()
        self._last = None

    def update(self, t_s: float, encoder_rad: float, tach_rate_rad_s: float) -> int:
        """Return INTERLOCK_ENCODER_TACH (latched) or 0 for a sample at ``t_s`` [s]."""
        if self.reason:
            return INTERLOCK_ENCODER_TACH
        p = self.params
        window_s = p.encoder_check_window_s
        if self._last is not None and not 0.0 < t_s - self._last[0] <= window_s:
            self._window.clear()          # a gap: this sample starts a new window
            self._last = None
        if not math.isfinite(encoder_rad):
            self.reason = f'encoder reading {encoder_rad!r}: no position'
            return INTERLOCK_ENCODER_TACH
        if not math.isfinite(tach_rate_rad_s):
            self._window.clear()
            self._last = None
            return 0
        if self._last is not None:
            t0, w0 = self._last
            self._integral += 0.5 * (w0 + tach_rate_rad_s) * (t_s - t0)
        self._last = (t_s, tach_rate_rad_s)
        win = self._window
        win.append((t_s, encoder_rad, self._integral))
        while len(win) >= 2 and t_s - win[1][0] >= window_s:
            win.popleft()
        t_old, enc_old, int_old = win[0]
        if t_s - t_old < window_s:
            return 0
        travel = encoder_rad - enc_old
        integral = self._integral - int_old
        allowed = p.encoder_check_tolerance_rad + p.encoder_check_fraction * abs(integral)
        if abs(travel - integral) <= allowed:
            return 0
        self.reason = (f'encoder moved {math.degrees(travel):+.3f} deg in '
                       f'{t_s - t_old:.2f} s, the tachometer {math.degrees(integral):+.3f} '
                       f'deg (allowed {math.degrees(allowed):.3f})')
        return INTERLOCK_ENCODER_TACH


def _axes_of(axis: int) -> Tuple[str, ...]:
    return {AXIS_AZ: ('az',), AXIS_EL: ('el',), AXIS_BOTH: AXES}[axis]


class ModeMachine:
    """Modes of both axes, interlocks, limit overrides and command authority."""

    def __init__(self, params: ModeParams = ModeParams(), t_s: float = 0.0):
        """Start powered off, or powered on in pre-standby (``power_on_at_start``)."""
        self.params = params
        self._mode = {'az': MODE_POWER_OFF, 'el': MODE_POWER_OFF}
        self._raw = {'az': 0, 'el': 0}
        self._override = {'az': False, 'el': False}
        self._rate = {'az': 0.0, 'el': 0.0}
        # [rad] an overridden axis' travel further into its limit since the grant (the
        # tach integrated at each update): a creep slower than override_creep_rad_s ends the
        # override once past travel_check_margin_rad (review finding: 0.93 deg past the
        # switch in 30 min at 0.9e-5 rad/s)
        self._override_travel = {'az': 0.0, 'el': 0.0}
        self._rate_t: Dict[str, Optional[float]] = {'az': None, 'el': None}
        self._servo_ok = {'az': True, 'el': True}
        self.notes = []            # what changed since the caller last drained it, in words
        self.power_on = False
        self.authority = AUTHORITY_REMOTE
        self._hold_until = -math.inf
        self.message = 'power off'
        self.stow_refusal = ''     # why every mode request is refused ('' none): a stow
        self.remote_refusal = ''   # why remote position is refused ('' none): no heartbeat
        if params.power_on_at_start:
            self._power_on(t_s)

    # ---- state ----------------------------------------------------------------------
    def mode(self, axis: str) -> int:
        """Return the MODE_* of 'az' or 'el'."""
        return self._mode[axis]

    @property
    def modes(self) -> Dict[str, int]:
        """Return {'az': MODE_*, 'el': MODE_*}."""
        return dict(self._mode)

    def override(self, axis: str) -> bool:
        """Return whether the limit override is granted on the axis."""
        return self._override[axis]

    def raw_interlocks(self, axis: str) -> int:
        """Return the interlock bits last measured on the axis (before the override mask)."""
        bits = self._raw[axis]
        if self._mode[axis] == MODE_EMERGENCY_OFF:
            bits |= INTERLOCK_EMERGENCY_OFF
        if not self._servo_ok[axis]:
            bits |= INTERLOCK_SERVO_STALE
        return bits

    def interlocks(self, axis: str) -> int:
        """Return the effective interlock bits (limit masked by a valid override)."""
        bits = self.raw_interlocks(axis)
        if self._override[axis] and not self._into_limit(axis):
            bits &= ~LIMIT_BITS
        return bits

    def brakes_set(self, axis: str) -> bool:
        """Brakes are set in every non-operating mode (spec 3.2.1)."""
        return self._mode[axis] not in OPERATING_MODES

    def drive_enabled(self, axis: str) -> bool:
        """The interlock chain lets the drive power ``axis``: an operating mode only."""
        return self._mode[axis] in OPERATING_MODES

    def snapshot(self) -> tuple:
        """Return a hashable snapshot of the whole state (to detect changes)."""
        return (tuple(self._mode.values()), tuple(self.interlocks(a) for a in AXES),
                tuple(self._override.values()), self.power_on, self.authority,
                tuple(self._servo_ok.values()))

    def servo_ok(self, axis: str) -> bool:
        """Return whether the axis servo is reporting (last update())."""
        return self._servo_ok[axis]

    def _blocked(self, axis: str) -> str:
        """Return why the axis may not operate ('' if it may): interlocks, servo silent."""
        eff = self.interlocks(axis) & ~INTERLOCK_SERVO_STALE
        if eff:
            return f'interlock {interlock_text(eff)}'
        if not self._servo_ok[axis]:
            return f'the {axis} servo is not reporting'
        return ''

    def _drop_if_blocked(self, axis: str) -> str:
        """Drop ``axis`` from standby or an operating mode to pre-standby if it may not
        operate (an interlock, a silent servo); return that in words ('' if not)."""
        m, why = self._mode[axis], self._blocked(axis)
        if (m == MODE_STANDBY or m in OPERATING_MODES) and why:
            self._mode[axis] = MODE_PRE_STANDBY
            return f'{axis} {MODE_NAMES[m]} -> pre-standby: {why}'
        return ''

    def _into_limit(self, axis: str) -> bool:
        creep = self.params.override_creep_rad_s
        raw = self._raw[axis]
        w = self._rate[axis]
        return bool((raw & INTERLOCK_LIMIT_UPPER and w > creep)
                    or (raw & INTERLOCK_LIMIT_LOWER and w < -creep)
                    or self._override_travel[axis] > self.params.travel_check_margin_rad)

    def _integrate_into_limit(self, axis: str, t_s: float, rate: float) -> None:
        """Add this update's travel further into the tripped limit (overridden axes)."""
        last, self._rate_t[axis] = self._rate_t[axis], t_s
        raw = self._raw[axis]
        if not self._override[axis] or last is None or not t_s > last:
            return
        into = rate if raw & INTERLOCK_LIMIT_UPPER else (
            -rate if raw & INTERLOCK_LIMIT_LOWER else 0.0)
        self._override_travel[axis] += into * (t_s - last)

    # ---- transitions ----------------------------------------------------------------
    def _power_on(self, t_s: float) -> None:
        self.power_on = True
        self._hold_until = t_s + self.params.startup_hold_s
        for a in AXES:
            self._mode[a] = MODE_PRE_STANDBY
        self.message = (f'power on: pre-standby for the {self.params.startup_hold_s:g} s '
                        'start-up hold')

    def clock_started(self, t_s: float) -> None:
        """The clock this machine runs on started at ``t_s`` [s] after the machine was
        built (sim time: the first /clock): a start-up hold in force runs from there (from
        the build, at time 0, it was over at once)."""
        if self.power_on and math.isfinite(self._hold_until):
            self._hold_until = t_s + self.params.startup_hold_s

    def _refuse(self, why: str) -> Decision:
        return Decision(False, why)

    def request_mode(self, axis: int, mode: int, requester: int, t_s: float) -> Decision:
        """Request ``mode`` (MODE_*) for ``axis`` (AXIS_AZ/EL/BOTH) by ``requester``.

        Returns
        -------
        Decision
            success and the reason in words; on refusal nothing changes.
        """
        if mode == MODE_EMERGENCY_OFF:
            # Antenna-wide and from anyone: never refused for a malformed axis or requester.
            who = REQUESTER_NAMES.get(requester, 'requester %r' % (requester,))
            for a in AXES:
                self._mode[a] = MODE_EMERGENCY_OFF
                self._override[a] = False
            self.power_on = False
            self.message = f'emergency off by the {who}: power removed, brakes set'
            return Decision(True, self.message)
        if axis not in (AXIS_AZ, AXIS_EL, AXIS_BOTH):
            return self._refuse(f'unknown axis {axis!r}: use 0 (az), 1 (el) or 2 (both)')
        if mode not in ALL_MODES:
            return self._refuse(f'unknown mode {mode!r}: valid modes are 0..7 '
                                f'({", ".join(MODE_NAMES.values())})')
        if mode == MODE_STOW:
            return self._refuse('stow is requested with set_stow, not set_mode')
        if requester not in REQUESTER_NAMES:
            return self._refuse(f'unknown requester {requester!r}: 0 remote, 1 local')
        who = REQUESTER_NAMES[requester]
        name = MODE_NAMES[mode]
        if requester == REQUESTER_REMOTE and self.authority == AUTHORITY_LOCAL:
            return self._refuse(f'{name} refused: the local control unit holds command '
                                'authority (only emergency off is accepted remotely)')
        if mode == MODE_REMOTE_POSITION and self.authority == AUTHORITY_LOCAL:
            # Remote position follows the central computer's pointing: not while the local
            # unit holds command authority (spec 3.2.2.3, 3.2.3).
            return self._refuse('remote position refused: the local control unit holds '
                                'command authority; release it to the central computer '
                                'first')
        axes = _axes_of(axis)
        modes = [self._mode[a] for a in axes]
        if mode == MODE_POWER_OFF:
            was_emergency = MODE_EMERGENCY_OFF in self._mode.values()
            for a in AXES:
                self._mode[a] = MODE_POWER_OFF
                self._override[a] = False
            self.power_on = False
            self.message = (f'emergency off reset by the {who}: power off' if was_emergency
                            else f'power off by the {who} (both axes)')
            return Decision(True, self.message)
        if MODE_EMERGENCY_OFF in self._mode.values():
            return self._refuse(f'{name} refused: emergency off is active; reset it with a '
                                'power-off request first')
        powering_on = mode in (MODE_PRE_STANDBY, MODE_STANDBY) and not self.power_on
        if self.stow_refusal and not powering_on:
            # power on is taken: the stow needs the drive to finish (review finding: an
            # emergency off in a wind stow left the axis where it stopped, powered off,
            # until the wind had been down 10 min)
            return self._refuse(f'{name} refused: {self.stow_refusal}; release the stow '
                                'with set_stow first')
        if mode == MODE_REMOTE_POSITION and self.remote_refusal:
            return self._refuse(f'remote position refused: {self.remote_refusal}')
        if powering_on:
            self._power_on(t_s)
            self.message = f'{self.message} (power on by the {who}, both axes)'
            return Decision(True, self.message)
        if mode == MODE_PRE_STANDBY:
            return self._refuse('pre-standby is entered by the supervisor (power on or an '
                                'interlock), it cannot be requested')
        if not self.power_on:
            return self._refuse(f'{name} refused: power is off; request standby to power on')
        for a, m in zip(axes, modes):
            if m == MODE_PRE_STANDBY:
                left = self._hold_until - t_s
                why = self._blocked(a) or f'start-up hold, {max(left, 0.0):.1f} s left'
                return self._refuse(f'{name} refused: {a} is in pre-standby ({why})')
        if mode == MODE_STANDBY:
            for a in axes:
                self._mode[a] = MODE_STANDBY
            self.message = f'{"/".join(axes)} standby by the {who}'
            return Decision(True, self.message)
        # Operating modes: from standby or directly from another operating mode (3.2.3).
        for a in axes:
            if self._blocked(a):
                return self._refuse(f'{name} refused: {a}: {self._blocked(a)}')
        for a in axes:
            self._mode[a] = mode
        self.message = f'{"/".join(axes)} {name} by the {who}'
        return Decision(True, self.message)

    def request_authority(self, requester: int, take: bool, t_s: float) -> Decision:
        """Take or release command authority (CommandAuthority.srv semantics)."""
        if requester not in REQUESTER_NAMES:
            return self._refuse(f'unknown requester {requester!r}: 0 remote, 1 local')
        if requester == REQUESTER_LOCAL:
            if take:
                if self.authority == AUTHORITY_LOCAL:
                    return Decision(True, 'the local control unit already holds authority')
                self.authority = AUTHORITY_LOCAL
                dropped = [a for a in AXES if self._mode[a] == MODE_REMOTE_POSITION]
                for a in dropped:
                    self._mode[a] = MODE_STANDBY
                self.message = 'local control unit took command authority' + (
                    f'; {"/".join(dropped)} remote position -> standby' if dropped else '')
                return Decision(True, self.message)
            if self.authority == AUTHORITY_REMOTE:
                return Decision(True, 'authority is already with the central computer')
            self.authority = AUTHORITY_REMOTE
            self.message = 'local control unit released authority to the central computer'
            return Decision(True, self.message)
        if self.authority == AUTHORITY_LOCAL:
            return self._refuse('the local control unit holds command authority; it must '
                                'release it before the central computer can take it')
        return Decision(True, 'the central computer holds authority' if take else
                        'the central computer holds authority; only the local control '
                        'unit can take it')

    def request_override(self, axis: int, enable: bool, requester: int,
                         t_s: float) -> Decision:
        """Grant or withdraw the limit override of one axis (spec 3.2.1.4)."""
        if axis not in (AXIS_AZ, AXIS_EL):
            return self._refuse(f'unknown axis {axis!r}: override is per axis, 0 az or 1 el')
        if requester not in REQUESTER_NAMES:
            return self._refuse(f'unknown requester {requester!r}: 0 remote, 1 local')
        if requester == REQUESTER_REMOTE and self.authority == AUTHORITY_LOCAL:
            return self._refuse('override refused: the local control unit holds authority')
        a = AXES[axis]
        if not enable:
            self._override[a] = False
            self.message = f'{a} limit override withdrawn'
            # at once, not at the next sample (review finding: the drive stayed enabled on
            # a tripped limit until then)
            dropped = self._drop_if_blocked(a)
            if dropped:
                self.message += f'; {dropped}'
            return Decision(True, self.message)
        if self._mode[a] == MODE_EMERGENCY_OFF or not self.power_on:
            return self._refuse(f'override refused: {a} is in {MODE_NAMES[self._mode[a]]}')
        if not self._raw[a] & LIMIT_BITS:
            return self._refuse(f'override refused: no {a} limit is tripped')
        if self._raw[a] & INTERLOCK_LIMIT_SWITCH_FAULT:
            return self._refuse(f'override refused: the {a} limit switches disagree '
                                '(fault); inspect them first')
        self._override[a] = True
        self._override_travel[a] = 0.0
        side = 'upper' if self._raw[a] & INTERLOCK_LIMIT_UPPER else 'lower'
        self.message = (f'{a} limit override granted: motion away from the {side} limit '
                        'only')
        return Decision(True, self.message)

    def stow_axis(self, axis: str, slew: bool) -> None:
        """The stow's word for ``axis`` (vla_servo.stow): ``slew`` -- into MODE_STOW from
        standby or an operating mode, unless blocked; else -- out of any operating mode to
        standby (the brakes hold it where it stands)."""
        m = self._mode[axis]
        if slew and m != MODE_STOW and (m == MODE_STANDBY or m in OPERATING_MODES) \
                and not self._blocked(axis):
            self._mode[axis] = MODE_STOW
            self._note(f'{axis} {MODE_NAMES[m]} -> stow slew')
        elif not slew and m in OPERATING_MODES:
            self._mode[axis] = MODE_STANDBY
            self._note(f'{axis} {MODE_NAMES[m]} -> standby: stow, brakes set where it stands')

    def end_stow(self) -> None:
        """The stow released: an axis still in its stow slew stops in standby."""
        self.stow_refusal = ''
        for a in AXES:
            if self._mode[a] == MODE_STOW:
                self._mode[a] = MODE_STANDBY
                self._note(f'{a} stow slew -> standby: stow released')

    def hold_remote(self, why: str) -> None:
        """Drop every axis in remote position to standby (brakes set): ``why``."""
        for a in AXES:
            if self._mode[a] == MODE_REMOTE_POSITION:
                self._mode[a] = MODE_STANDBY
                self._note(f'{a} remote position -> standby: {why}')

    def _note(self, text: str) -> None:
        self.notes.append(text)
        self.message = text

    def update(self, t_s: float, interlocks: Dict[str, int],
               rates_rad_s: Optional[Dict[str, float]] = None,
               servo_ok: Optional[Dict[str, bool]] = None) -> bool:
        """Apply measured interlock bits and axis rates; return True if the state changed.

        Parameters
        ----------
        t_s : float
            [s] present time.
        interlocks : dict
            {'az': bits, 'el': bits} raw bits (InterlockMonitor), missing axes unchanged.
        rates_rad_s : dict, optional
            {'az': rate, 'el': rate} [rad/s] (to check that an override moves away).
        servo_ok : dict, optional
            {'az': bool, 'el': bool}: the axis servo is reporting. A silent servo keeps the
            axis in pre-standby (a start-up transient, spec 3.2.1.3) and drops an operating
            axis back there, like an interlock.
        """
        before = self.snapshot()
        for a, bits in interlocks.items():
            self._raw[a] = int(bits) & ~INTERLOCK_EMERGENCY_OFF
        for a, w in (rates_rad_s or {}).items():
            if math.isfinite(w):
                self._rate[a] = float(w)
                self._integrate_into_limit(a, t_s, float(w))
        for a, ok in (servo_ok or {}).items():
            self._servo_ok[a] = bool(ok)
        notes = []
        for a in AXES:
            if self._override[a] and not self._raw[a] & LIMIT_BITS:
                self._override[a] = False
                notes.append(f'{a} out of the limit: override withdrawn')
            elif self._override[a] and self._into_limit(a):
                # The override permits motion away from the limit only (spec 3.2.1.4).
                self._override[a] = False
                notes.append(f'{a} override revoked: moving further into the limit at '
                             f'{self._rate[a]:.2e} rad/s, '
                             f'{math.degrees(self._override_travel[a]):.3f} deg since '
                             'the grant')
            if self._mode[a] == MODE_PRE_STANDBY:
                if not self._blocked(a) and t_s >= self._hold_until:
                    self._mode[a] = MODE_STANDBY
                    notes.append(f'{a} standby (interlocks clear)')
            else:
                dropped = self._drop_if_blocked(a)
                if dropped:
                    notes.append(dropped)
        self.notes += notes
        del self.notes[:-NOTES_KEPT]       # undrained (the batch, the fuzz): the latest only
        if notes:
            self.message = '; '.join(notes)
        return self.snapshot() != before
