"""The supervisor's per-sample decisions: the pure core the supervisor node, the fuzz and
the batch run (no rclpy; every input carries its time).

:class:`Supervisor` owns the mode machine (``ModeMachine``: modes, authority, overrides),
the interlock monitors of both axes (``InterlockMonitor``) and their drive-feedback checks
(``DriveFeedbackCheck``), and decides from each axis sensor sample:

- whether the axis servo is alive: the drive's sample stamp against the stamp of the sample
  its last drive command answered (``AxisSensors.drive_command_stamp``), both from the
  drive, so a descheduled supervisor cannot misjudge a live servo;
- the interlock bits (limits, switch faults, overspeed, overload, thermal, stow, drive
  feedback against the mode in force) and the sensor-stale interlock when samples stop;
- the drive enable of the interlock chain (:meth:`drive_enable`);
- the stow (vla_servo.stow: wind from :meth:`anemometer`, contact from :meth:`heartbeat`,
  an operator's :meth:`request_stow`) and its pin commands (:meth:`stow_pins`).
"""

import math
from typing import Dict, List, Optional, Sequence, Tuple

from vla_common.stamps import sample_interval

from vla_servo.axis_loop import AxisLoopParams
from vla_servo.modes import (AUTHORITY_LOCAL, AXES, DriveFeedbackCheck, EncoderTachCheck,
                             INTERLOCK_DRIVE_FEEDBACK, INTERLOCK_ENCODER_TACH,
                             INTERLOCK_SENSOR_STALE, InterlockMonitor, Lasting,
                             MODE_EMERGENCY_OFF, MODE_NAMES, MODE_POWER_OFF, ModeMachine,
                             ModeParams, OPERATING_MODES, REQUESTER_NAMES, REQUESTER_REMOTE,
                             Decision)
from vla_servo.stow import CAUSE_OPERATOR, PIN_WITHDRAW, StowCore, StowParams

SERVO_TIMEOUT_S = 0.5    # [s] default: a drive command answering a sample older is no servo
SENSOR_PERIOD_S = AxisLoopParams.position_period_s   # [s] the drive's sensor samples


class Supervisor:
    """Modes, interlocks and the drive enable of both axes (module docstring).

    Parameters
    ----------
    params : ModeParams
    servo_timeout_s : float
        [s] a drive whose last command answered a sample older than this (by the drive's
        own stamps) has no live servo.
    t_s : float
        [s] start time (the start-up hold runs from it).
    """

    def __init__(self, params: ModeParams, servo_timeout_s: float, t_s: float,
                 stow_params: StowParams = StowParams()):
        """Build powered as ``params.power_on_at_start`` says, with no sample seen."""
        if not (math.isfinite(servo_timeout_s) and servo_timeout_s > 0.0):
            raise ValueError(f'servo_timeout_s={servo_timeout_s!r} must be finite and > 0')
        for a in AXES:      # the servo holds where it is for a target past the travel
            x = stow_params.stow_rad(a)
            lo, hi = (getattr(params, f'{a}_lower_limit_rad'),
                      getattr(params, f'{a}_upper_limit_rad'))
            if math.isfinite(x) and not lo <= x <= hi:
                raise ValueError(
                    f'{a}_stow_rad={x!r} ({math.degrees(x):.2f} deg) is outside the {a} travel '
                    f'[{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg: a stow there never '
                    'ends (NaN: brake where it stands)')
        self.params = params
        self.servo_timeout_s = servo_timeout_s
        self.machine = ModeMachine(params, t_s)
        self.monitors = {a: InterlockMonitor(params, a) for a in AXES}
        self.feedback = {a: DriveFeedbackCheck(params) for a in AXES}
        self.encoder_check = {a: EncoderTachCheck(params) for a in AXES}
        self.servo_alive = {a: False for a in AXES}
        self._last_sample: Dict[str, Optional[float]] = {a: None for a in AXES}
        self._bits = {a: INTERLOCK_SENSOR_STALE for a in AXES}
        self._quiet_ticks = {a: 0 for a in AXES}
        self._not_following = {a: Lasting() for a in AXES}
        self.events: List[str] = []      # what to log (errors), drained by the caller
        self.stow = StowCore(stow_params)
        self._sensed = {a: (math.nan, math.nan) for a in AXES}   # (encoder, tach)
        # per axis (stamp, receipt, sample time) of the last sample: the sample time runs by
        # the stamps' intervals but not across a step of their clock (sample_interval)
        self._timeline: Dict[str, Optional[Tuple[float, float, float]]] = {
            a: None for a in AXES}

    def sample(self, axis: str, now_s: float, stamp_s: float, drive_command_stamp_s: float,
               tach_rate_rad_s: float, motor_current_a: Sequence[float],
               motor_overload: Sequence[bool], limit_upper: Sequence[bool],
               limit_lower: Sequence[bool], stow_pin_engaged: bool, encoder_rad: float,
               drive_power_on: bool, brake_set: Sequence[bool],
               servo_mode: Optional[int] = None) -> bool:
        """Take one axis sensor sample (stamped ``stamp_s``, received at ``now_s``); return
        True if the state changed. ``drive_command_stamp_s`` <= 0: no command yet.
        ``servo_mode``: the mode the servo's last command carried, as the drive reports it
        (None: not reported, not checked).

        The checks that time the drive's own samples (the drive feedback's and the servo's
        grace, the encoder against the tach) run on the sample time: the stamps'
        intervals, except across a step of the plant's system clock (``sample_interval``:
        forward, a short mismatch lasted the step, a tach integral spanned it; back, a
        fault hid for its length)."""
        last = self._timeline[axis]
        t_sample = stamp_s if last is None else last[2] + sample_interval(
            stamp_s - last[0], now_s - last[1], SENSOR_PERIOD_S)
        self._timeline[axis] = (stamp_s, now_s, t_sample)
        self._last_sample[axis] = now_s
        self._quiet_ticks[axis] = 0
        self._sensed[axis] = (encoder_rad, tach_rate_rad_s)
        self.stow.sensed(axis, bool(stow_pin_engaged))
        alive = (drive_command_stamp_s > 0.0
                 and stamp_s - drive_command_stamp_s <= self.servo_timeout_s)
        self.servo_alive[axis] = alive and self._follows(axis, t_sample, servo_mode)
        fb = self.feedback[axis]
        fb_bits = fb.update(t_sample, self.machine.drive_enabled(axis), drive_power_on,
                            brake_set, self.servo_alive[axis])
        if fb_bits and not self.machine.interlocks(axis) & INTERLOCK_DRIVE_FEEDBACK:
            self.events.append(f'{axis} drive feedback: {fb.reason}')
        enc = self.encoder_check[axis]
        if self.machine.mode(axis) == MODE_POWER_OFF:
            enc.clear()                  # power off is the operator's reset of the latch
        enc_bits = enc.update(t_sample, encoder_rad, tach_rate_rad_s)
        if enc_bits and not self.machine.interlocks(axis) & INTERLOCK_ENCODER_TACH:
            self.events.append(f'{axis} encoder check: {enc.reason}')
        self._bits[axis] = fb_bits | enc_bits | self.monitors[axis].update(
            now_s, tach_rate_rad_s, list(motor_current_a), list(motor_overload),
            list(limit_upper), list(limit_lower), stow_pin_engaged, encoder_rad)
        changed = self.machine.update(now_s, {axis: self._bits[axis]},
                                      {axis: tach_rate_rad_s}, dict(self.servo_alive))
        return self._stow_update(now_s) or changed

    def _stow_update(self, now_s: float) -> bool:
        """Run the stow after a machine update; return True if it changed anything."""
        st = self.stow
        if not (st.stowing or st.wind.too_high or st.contact.last_s is not None
                or PIN_WITHDRAW in st.pins.values()):
            return False                 # the common case: nothing to judge
        before = (self.machine.snapshot(), st.state, dict(st.pins), tuple(st.causes))
        st.update(self.machine, now_s, {a: v[0] for a, v in self._sensed.items()},
                  {a: v[1] for a, v in self._sensed.items()})
        return (self.machine.snapshot(), st.state, dict(st.pins), tuple(st.causes)) != before

    def anemometer(self, now_s: float, mean_m_s: float, gust_m_s: float) -> Decision:
        """Take an anemometer reading (mean and gust speed [m/s]) at ``now_s`` [s]."""
        why = self.stow.wind.reading(now_s, mean_m_s, gust_m_s)
        if why:
            return Decision(False, why)
        self._stow_update(now_s)
        return Decision(True, self.stow.wind.describe())

    def heartbeat(self, now_s: float) -> None:
        """The central computer's heartbeat, received at ``now_s`` [s]."""
        self.stow.contact.heartbeat(now_s)
        self._stow_update(now_s)

    def request_stow(self, stow: bool, requester: int, now_s: float,
                     release_only_causes: int = 0) -> Decision:
        """Stow now (refused to the central computer while the local control unit holds
        authority: a stow moves the antenna), or release a stow (refused, with the reason,
        while its cause lasts, or when the stow has a cause outside
        ``release_only_causes``, CAUSE_BITS, 0: any). The wind stow acts whoever holds
        authority."""
        st, who = self.stow, REQUESTER_NAMES.get(requester)
        if stow:
            if who is None:
                return Decision(False, f'unknown requester {requester!r}: 0 remote, 1 local')
            if requester == REQUESTER_REMOTE and self.machine.authority == AUTHORITY_LOCAL:
                # review finding: the central computer's stow slewed an antenna the local
                # unit held (every other remote request is refused then)
                return Decision(False, 'stow refused: the local control unit holds command '
                                       'authority (the wind stow still acts)')
            started = st.stow(CAUSE_OPERATOR, f'stow requested by the {who}')
            self._stow_update(now_s)
            return Decision(True, 'stowing' if started else f'already stowing: {st.reason}')
        why = st.release_refusal(now_s, requester, self.machine.authority,
                                 release_only_causes)
        if why:
            return Decision(False, f'release refused: {why}')
        reason = st.reason
        st.release(now_s)
        self.machine.end_stow()
        self.machine.message = f'stow released by the {who} (was: {reason})'
        self._stow_update(now_s)
        return Decision(True, self.machine.message)

    def stow_pins(self) -> Tuple[int, int]:
        """(az, el) stow-pin commands, PIN_* (DriveEnable.az_stow_pin, el_stow_pin)."""
        return self.stow.pins['az'], self.stow.pins['el']

    def _follows(self, axis: str, t_s: float, servo_mode: Optional[int]) -> bool:
        """Whether the servo executes the operating mode in force, or has lagged it for
        less than ``feedback_grace_s`` (the antenna_status -> drive command -> sensors
        round trip). A servo that does not follow is no servo for that mode: the axis
        drops as for a silent one, and the event says which mode it executes."""
        mode = self.machine.mode(axis)
        lagging = (servo_mode is not None and mode in OPERATING_MODES
                   and servo_mode != mode)
        if not self._not_following[axis].held(t_s, lagging, self.params.feedback_grace_s):
            return True
        if self.servo_alive[axis]:
            self.events.append(f'{axis} servo executes {MODE_NAMES.get(servo_mode, servo_mode)}'
                               f', not {MODE_NAMES[mode]}, for more than '
                               f'{self.params.feedback_grace_s:.2f} s')
        return False

    def tick(self, now_s: float) -> bool:
        """The periodic check (20 Hz): sensor-stale interlock for an axis whose samples
        stopped; return True if the state changed."""
        bits = {}
        for a in AXES:
            last = self._last_sample[a]
            if last is None or now_s - last > self.params.sensor_timeout_s:
                # Stale only if no sample arrived for two ticks in a row: after a node is
                # descheduled its timer can run before the queued samples are taken.
                self._quiet_ticks[a] += 1
                if last is None or self._quiet_ticks[a] >= 2:
                    bits[a] = self._bits[a] | INTERLOCK_SENSOR_STALE
        changed = self.machine.update(now_s, bits, None, dict(self.servo_alive))
        return self._stow_update(now_s) or changed

    def drive_enable(self) -> Tuple[bool, bool, bool]:
        """(emergency off, az enabled, el enabled): the interlock chain to the drive."""
        m = self.machine
        return (m.mode('az') == MODE_EMERGENCY_OFF, m.drive_enabled('az'),
                m.drive_enabled('el'))

    def drain_notes(self) -> List[str]:
        """Return and forget the transitions to log (the machine's and the stow's)."""
        out = self.machine.notes + self.stow.notes
        self.machine.notes, self.stow.notes = [], []
        return out

    def drain_events(self) -> List[str]:
        """Return and forget the events to log since the last call."""
        out, self.events = self.events, []
        return out
