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
- the drive enable of the interlock chain (:meth:`drive_enable`).
"""

import math
from typing import Dict, List, Optional, Sequence, Tuple

from vla_servo.modes import (AXES, DriveFeedbackCheck, EncoderTachCheck,
                             INTERLOCK_DRIVE_FEEDBACK, INTERLOCK_ENCODER_TACH,
                             INTERLOCK_SENSOR_STALE, InterlockMonitor, Lasting,
                             MODE_EMERGENCY_OFF, MODE_NAMES, MODE_POWER_OFF, ModeMachine,
                             ModeParams, OPERATING_MODES)

SERVO_TIMEOUT_S = 0.5    # [s] default: a drive command answering a sample older is no servo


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

    def __init__(self, params: ModeParams, servo_timeout_s: float, t_s: float):
        """Build powered as ``params.power_on_at_start`` says, with no sample seen."""
        if not (math.isfinite(servo_timeout_s) and servo_timeout_s > 0.0):
            raise ValueError(f'servo_timeout_s={servo_timeout_s!r} must be finite and > 0')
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

    def sample(self, axis: str, now_s: float, stamp_s: float, drive_command_stamp_s: float,
               tach_rate_rad_s: float, motor_current_a: Sequence[float],
               motor_overload: Sequence[bool], limit_upper: Sequence[bool],
               limit_lower: Sequence[bool], stow_pin_engaged: bool, encoder_rad: float,
               drive_power_on: bool, brake_set: Sequence[bool],
               servo_mode: Optional[int] = None) -> bool:
        """Take one axis sensor sample (stamped ``stamp_s``, received at ``now_s``); return
        True if the state changed. ``drive_command_stamp_s`` <= 0: no command yet.
        ``servo_mode``: the mode the servo's last command carried, as the drive reports it
        (None: not reported, not checked)."""
        self._last_sample[axis] = now_s
        self._quiet_ticks[axis] = 0
        alive = (drive_command_stamp_s > 0.0
                 and stamp_s - drive_command_stamp_s <= self.servo_timeout_s)
        self.servo_alive[axis] = alive and self._follows(axis, stamp_s, servo_mode)
        fb = self.feedback[axis]
        fb_bits = fb.update(stamp_s, self.machine.drive_enabled(axis), drive_power_on,
                            brake_set, self.servo_alive[axis])
        if fb_bits and not self.machine.interlocks(axis) & INTERLOCK_DRIVE_FEEDBACK:
            self.events.append(f'{axis} drive feedback: {fb.reason}')
        enc = self.encoder_check[axis]
        if self.machine.mode(axis) == MODE_POWER_OFF:
            enc.clear()                  # power off is the operator's reset of the latch
        enc_bits = enc.update(stamp_s, encoder_rad, tach_rate_rad_s)
        if enc_bits and not self.machine.interlocks(axis) & INTERLOCK_ENCODER_TACH:
            self.events.append(f'{axis} encoder check: {enc.reason}')
        self._bits[axis] = fb_bits | enc_bits | self.monitors[axis].update(
            now_s, tach_rate_rad_s, list(motor_current_a), list(motor_overload),
            list(limit_upper), list(limit_lower), stow_pin_engaged, encoder_rad)
        return self.machine.update(now_s, {axis: self._bits[axis]}, {axis: tach_rate_rad_s},
                                   dict(self.servo_alive))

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
        return self.machine.update(now_s, bits, None, dict(self.servo_alive))

    def drive_enable(self) -> Tuple[bool, bool, bool]:
        """(emergency off, az enabled, el enabled): the interlock chain to the drive."""
        m = self.machine
        return (m.mode('az') == MODE_EMERGENCY_OFF, m.drive_enabled('az'),
                m.drive_enabled('el'))

    def drain_events(self) -> List[str]:
        """Return and forget the events to log since the last call."""
        out, self.events = self.events, []
        return out
