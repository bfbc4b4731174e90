"""Axis servo node (az_servo / el_servo): thin ROS adapter around vla_servo.axis_servo.

Subscribes ``<axis>/sensors`` (runs one position-loop sample per message, 50 Hz),
``pointing_command``, ``local/command`` (the local control unit's), ``antenna_status``
and, for el with ``position_source`` gree or blend, ``gree/reading``; publishes
``<axis>/drive_command`` (a rate command and current feedforward for the drive's analog
rate loop) and ``<axis>/servo_status``, both every sample, and its own ``/diagnostics``
status once per second of sample time. The mode comes from the supervisor's latched
antenna_status; until one arrives the axis stays powered off with the brakes set.
"""

from dataclasses import fields, replace
import math
import threading
import warnings

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
import rclpy
from rclpy.node import Node
from vla_common.spin import interval_clock, run_node
from vla_common.stamps import stamp_s
from vla_interfaces.msg import (AntennaStatus, AxisSensors, AxisStatus, DriveCommand,
                                GreeReading, LocalCommand, PointingCommand)

from vla_servo import qos
from vla_servo.axis_loop import AxisLoopParams, MODE_REMOTE_POSITION
from vla_servo.axis_servo import TIMEOUT_RANGES_S, AxisServo, AxisServoConfig
from vla_servo.diagnostics import diagnostic_hardware_id

# name: (description with unit, min, max); all from AxisLoopParams (see its comments).
_FLOAT_PARAMS = {
    'crossover_rad_s': ('position-loop crossover wc [rad/s], memo Eq. 1.28-1.32', 0.05, 10.0),
    'lead_ratio': ('lead ratio r = tau1 wc [-], memo Eq. 1.30-1.31 use 2.5', 1.01, 20.0),
    'rate_loop_tau_s': ("the drive's closed rate-loop time constant tau_r [s] (design model)",
                        0.001, 1.0),
    'rate_loop_ki_per_s': ("the drive's rate-loop PI integral rate [1/s] (design model)",
                           0.0, 1000.0),
    'drive_step_s': ("the plant's drive integration step [s] (design model)", 1e-5, 0.01),
    'position_period_s': ('position-loop sample period [s]: the encoder sample period '
                          '(50 Hz)', 0.001, 0.2),
    'gear_ratio': ('gear ratio n [-], memo Eq. 1.43', 1000.0, 100000.0),
    'torque_constant_n_m_a': ('motor torque constant K_T [N m/A]', 0.01, 10.0),
    'motor_inertia_kg_m2': ('rotor+pinion inertia J_m per motor [kg m^2]', 1e-6, 1.0),
    'axis_inertia_kg_m2': ('antenna inertia J_a [kg m^2], memo Eq. 1.43', 1e4, 1e8),
    'structure_stiffness_n_m_rad': ('structure stiffness K_s [N m/rad]', 1e6, 1e11),
    'structure_damping_ratio': ('structure damping ratio zeta [-], memo Eq. 1.44', 0.0, 1.0),
    'gear_stiffness_n_m_rad': ('gear-train stiffness K_g [N m/rad]', 1e6, 1e12),
    'rated_current_a': ('rated motor current [A]', 0.1, 1000.0),
    'current_limit_a': ('motor current limit [A], spec 3.2.7.1.1 200 %', 0.1, 1000.0),
    'torque_bias_a': ('anti-backlash torque bias current [A]', 0.0, 1000.0),
    'rate_limit_rad_s': ('axis rate limit [rad/s], 20 deg/min', 1e-5, 0.1),
    'local_rate_accel_rad_s2': ('local-rate slew limit [rad/s^2]', 1e-7, 1.0),
    'ff_rate_gain': ('commanded-rate feedforward gain [-]', 0.0, 1.0),
    'ff_accel_gain': ('commanded-acceleration feedforward gain [-]', 0.0, 1.0),
    'lower_limit_rad': ('lower travel limit [rad]', -10.0, 10.0),
    'upper_limit_rad': ('upper travel limit [rad]', -10.0, 10.0),
    'soft_limit_margin_rad': ('soft limit: the shaped reference stops this far inside the '
                              'travel limits [rad]', 0.0, 0.1),
    'reference_smoothing_s': ('moving average of a shaped move [s] (0: none)', 0.0, 10.0),
    'lqg_torque_weight': ('LQG: weight rho of the mean current (units of the rated current '
                          'of both motors) against the boresight [arcsec^2]', 1e-6, 1e12),
    'lqg_rate_weight': ('LQG: weight of the rate-command deviation [s^2]', 0.0, 1e9),
    'lqg_rate_step_weight': ('LQG: weight of the rate command\'s step per sample [s^2]',
                             0.0, 1e9),
    'lqg_integral_weight': ('LQG: weight of the boresight integral [1/s^2]', 1e-6, 1e6),
    'lqg_performance_break_rad_s': ('LQG: low-pass break of the weighed boresight [rad/s]',
                                    1e-3, 1e4),
    'lqg_tach_noise_rad_s': ("LQG filter: the tachometer's noise rms per sample [rad/s]",
                             1e-12, 1.0),
    'lqg_current_noise_a': ('LQG filter: noise on each motor current [A] (above the '
                            "sensor's: it covers the rate loop's transient)", 1e-9, 1e3),
    'lqg_handover_s': ("LQG: the memo's law commands this long after engaging or a "
                       'backlash crossing [s]', 0.0, 600.0),
}
_LQG = tuple(name for name in _FLOAT_PARAMS if name.startswith('lqg_'))
_RUNTIME = ('crossover_rad_s', 'lead_ratio', 'ff_rate_gain', 'ff_accel_gain', 'rate_loop_tau_s',
            'controller') + _LQG


def drive_command_msg(stamp, axis_id: int, r) -> DriveCommand:
    """The DriveCommand of one servo sample (``AxisServoOutput``): what the servo node
    publishes and the batch writes into its bag."""
    out = r.loop
    d = DriveCommand()
    d.header.stamp = stamp
    d.axis = axis_id
    d.power_on = bool(out.power_on)
    d.brakes_released = bool(out.brakes_released)
    d.rate_command_rad_s = float(out.rate_command_rad_s)
    d.current_feedforward_a = float(out.current_feedforward_a)
    d.servo_mode = int(r.mode)      # the drive echoes it; the supervisor checks it
    return d


_POSITION_SOURCES = {'encoder': AxisStatus.POSITION_SOURCE_ENCODER,
                     'gree': AxisStatus.POSITION_SOURCE_GREE,
                     'blend': AxisStatus.POSITION_SOURCE_BLEND}


def axis_status_msg(stamp, axis: str, r, tach_rate_rad_s: float, motor_current_a,
                    core: AxisServo) -> AxisStatus:
    """The AxisStatus of one servo sample ``r`` of ``core`` with the sample's tach rate
    and motor currents."""
    out = r.loop
    s = AxisStatus()
    s.header.stamp = stamp
    s.axis = AxisStatus.AXIS_AZ if axis == 'az' else AxisStatus.AXIS_EL
    s.mode = int(r.mode)
    s.interlocks = 0     # the supervisor owns interlocks; see antenna_status
    s.position_source = _POSITION_SOURCES[core.blender.source]
    s.command_rad = float(r.reference_rad)
    s.position_rad = float(r.position_rad)
    s.error_rad = float(out.error_rad)
    s.rate_command_rad_s = float(out.rate_command_rad_s)
    s.rate_rad_s = float(tach_rate_rad_s)
    s.motor_current_a = [float(motor_current_a[0]), float(motor_current_a[1])]
    s.current_limited = bool(out.current_limited)
    s.brakes_set = not out.brakes_released
    s.command_stale = bool(r.stale)
    s.override_active = bool(core.override)
    s.gree_minus_encoder_rad = float(core.blender.gree_minus_encoder_rad)
    s.following_command = core.follows_command(r)
    return s


class ServoNode(Node):
    """One axis servo; ``axis`` parameter chooses az or el (node name az_servo/el_servo)."""

    def __init__(self, axis: str = None, **kwargs):
        """Declare parameters, build the core, then pubs/subs (house style order)."""
        axis_name = axis or 'az'
        super().__init__(kwargs.pop('node_name', f'{axis_name}_servo'), **kwargs)
        self.declare_parameter('axis', axis_name, ParameterDescriptor(
            description="axis served: 'az' or 'el'", read_only=True))
        self.axis = self.get_parameter('axis').value
        if self.axis not in ('az', 'el'):
            raise ValueError(f"axis={self.axis!r} must be 'az' or 'el'")
        nominal = AxisLoopParams.for_axis(self.axis)
        for name, (desc, lo, hi) in _FLOAT_PARAMS.items():
            self.declare_parameter(name, float(getattr(nominal, name)), ParameterDescriptor(
                description=desc, read_only=name not in _RUNTIME,
                floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)]))
        self.declare_parameter('controller', nominal.controller, ParameterDescriptor(
            description="position law: 'memo' (the memo's lead-lag, Eq. 1.15) or 'lqg' "
            '(vla_servo.lqg); switched at run time bumplessly'))
        self.declare_parameter('discretisation', nominal.discretisation, ParameterDescriptor(
            description="C(s)->C(z): 'tustin_prewarp' or 'tustin'", read_only=True))
        self.declare_parameter('position_source', 'encoder', ParameterDescriptor(
            description="el position: 'encoder', 'gree' or 'blend'", read_only=True))
        self.declare_parameter('blend_tau_s', 10.0, ParameterDescriptor(
            description='GREE blend time constant [s]', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=1e4)]))
        self.declare_parameter('encoder_bits', 17, ParameterDescriptor(
            description='shaft encoder resolution [bits], spec 3.2.6', read_only=True,
            integer_range=[IntegerRange(from_value=8, to_value=32, step=1)]))
        self.declare_parameter('encoder_interpolation', True, ParameterDescriptor(
            description='interpolate the encoder between counts by the tachometer '
            '(true | false; false: the raw counts, as the memo)', read_only=True))
        for name, text, read_only in (
                ('command_timeout_s', 'remote command older than this [s] is stale: hold '
                 'position', False),
                ('local_command_timeout_s', 'local rate command older than this [s] counts '
                 'as zero', False),
                ('antenna_status_timeout_s', 'no antenna_status (1 Hz + on change) for this '
                 'long [s]: the supervisor is gone, brakes set', True)):
            lo, hi = TIMEOUT_RANGES_S[name]
            self.declare_parameter(name, getattr(AxisServoConfig, name), ParameterDescriptor(
                description=text, read_only=read_only,
                floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)]))

        self.params = self._params_from_ros()
        self._check(self.params)
        self._interval_clock = interval_clock(self)
        self.core = AxisServo(self.params, AxisServoConfig(**{
            name: self.get_parameter(name).value for name in (
                'command_timeout_s', 'local_command_timeout_s', 'antenna_status_timeout_s',
                'position_source', 'blend_tau_s', 'encoder_bits',
                'encoder_interpolation')}), self.axis)
        self._local_axis = LocalCommand.AXIS_AZ if self.axis == 'az' else LocalCommand.AXIS_EL
        self.cycle_times = []         # sensor stamps of processed samples (bench)
        self.add_on_set_parameters_callback(self._on_set)

        a = self.axis
        self.pub_drive = self.create_publisher(DriveCommand, f'{a}/drive_command', qos.COMMAND)
        self.pub_status = self.create_publisher(AxisStatus, f'{a}/servo_status', qos.STATUS)
        self.create_subscription(AxisSensors, f'{a}/sensors', self._on_sensors, qos.SENSORS)
        self.create_subscription(PointingCommand, 'pointing_command', self._on_pointing,
                                 qos.COMMAND)
        self.create_subscription(LocalCommand, 'local/command', self._on_local, qos.COMMAND)
        self.create_subscription(AntennaStatus, 'antenna_status', self._on_antenna,
                                 qos.LATCHED)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.STATUS)
        self._diag_s = -math.inf      # sample time of the last diagnostics [s]
        if a == 'el' and self.core.blender.source != 'encoder':
            # only a GREE-based position takes the readings (position_source is read-only)
            self.create_subscription(GreeReading, 'gree/reading', self._on_gree, qos.COMMAND)

    # ---- parameters -----------------------------------------------------------------
    def _params_from_ros(self, overrides=None) -> AxisLoopParams:
        d = {f.name: self.get_parameter(f.name).value for f in fields(AxisLoopParams)
             if self.has_parameter(f.name)}
        d.update(overrides or {})
        return AxisLoopParams.from_dict(d)

    def _check(self, p: AxisLoopParams, memo: bool = True, at_start: bool = True) -> None:
        """Refuse ``p`` (ValueError) if its loop is unstable; log the design's notes.

        ``memo`` false: the memo loop's design is unchanged, only the LQG's is checked
        (about 10 ms). At start the memo's whole check runs here (its margins on the dense
        frequency grid take about 1.5 s). At run time only its stability is decided here,
        from the closed-loop poles (about 20 ms): 1.5 s without a sample answered would trip
        the supervisor's servo-silent interlock. Its margins are then computed by a worker
        thread, which logs their warnings.
        """
        # python-control and scipy take seconds to import: here, inside the node's start-up
        # (where a SIGINT ends the node cleanly), not at module import.
        from vla_servo.design import check_design, check_stable, design_notes
        margins = {}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter('always')
            if memo and at_start:
                margins = check_design(p)     # raises ValueError if unstable: node refuses
            elif memo:
                check_stable(p)
            if p.controller == 'lqg':
                # the memo's loop commands during the hand-over: both are checked
                from vla_servo.lqg import check_design as check_lqg
                check_lqg(p)
        self._log_design_notes([str(w.message) for w in caught], margins)
        if memo and not at_start:
            threading.Thread(target=self._margins_worker, args=(p, design_notes),
                             name='design margins', daemon=True).start()

    def _margins_worker(self, p: AxisLoopParams, design_notes) -> None:
        # design_notes, not check_design: warnings.catch_warnings is not thread-safe
        margins, notes = design_notes(p)
        try:
            self._log_design_notes(notes, margins)
        except Exception:   # noqa: BLE001 - the node may be gone by now
            pass

    def _log_design_notes(self, notes, margins) -> None:
        # the design's notes once, in one line; the margins belong in the design report
        if notes:
            self.get_logger().warning(
                f'{len(notes)} design note(s): ' + ' | '.join(notes)
                + ' (margins: python -m vla_servo.design)')
        for fid, m in margins.items():
            self.get_logger().debug(
                f'{fid}: PM {m.phase_margin_deg:.1f} deg, GM {m.gain_margin_db:.1f} dB, '
                f'wc {m.crossover_rad_s:.3f} rad/s, M {m.peak_m:.3f}')

    def _on_set(self, params) -> SetParametersResult:
        changes = {p.name: p.value for p in params if p.name in _RUNTIME}
        try:
            new = replace(self.params, **{k: v if k == 'controller' else float(v)
                                          for k, v in changes.items()})
            if changes:
                self._check(new, memo=any(k != 'controller' and not k.startswith('lqg_')
                                          for k in changes), at_start=False)
        except (ValueError, TypeError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if changes:
            self.params = new
            self.core.retune(new)         # re-engages bumplessly at the next sample
        for p in params:
            if p.name == 'command_timeout_s':
                self.core.set_command_timeout(float(p.value))
            elif p.name == 'local_command_timeout_s':
                self.core.config = replace(self.core.config,
                                           local_command_timeout_s=float(p.value))
        return SetParametersResult(successful=True)

    # ---- inputs ---------------------------------------------------------------------
    def _now_s(self) -> float:
        """[s] receipt times (the supervisor's silence, a local command's age), on the
        steady clock live (vla_common.spin.interval_clock); the loop runs on the stamps."""
        return self._interval_clock.now().nanoseconds * 1e-9

    def _on_antenna(self, msg: AntennaStatus) -> None:
        az = self.axis == 'az'
        self.core.set_mode(msg.az_mode if az else msg.el_mode,
                           msg.az_override if az else msg.el_override, self._now_s(),
                           msg.az_stow_rad if az else msg.el_stow_rad)

    def _on_pointing(self, msg: PointingCommand) -> None:
        c = msg.current
        t = stamp_s(c.stamp)
        if t == 0.0:
            t = stamp_s(msg.header.stamp)
        why = self.core.pointing(t, *((c.az_rad, c.az_rate_rad_s, c.az_accel_rad_s2)
                                      if self.axis == 'az' else
                                      (c.el_rad, c.el_rate_rad_s, c.el_accel_rad_s2)))
        if why:
            self.get_logger().warning(why, throttle_duration_sec=5.0)

    def _on_local(self, msg: LocalCommand) -> None:
        if msg.axis not in (LocalCommand.AXIS_AZ, LocalCommand.AXIS_EL):
            why = f'local command refused: axis {msg.axis} is not AXIS_AZ (1) or AXIS_EL (2)'
        elif msg.axis != self._local_axis:
            return                   # the other axis' command
        else:
            stamp = stamp_s(msg.header.stamp)     # 0: unstamped (taken as now)
            age = math.nan if stamp == 0.0 else self.get_clock().now().nanoseconds * 1e-9 - stamp
            why = self.core.local_stamp_refusal(age) or self._take_local(msg)
        if why:
            self.get_logger().warning(why, throttle_duration_sec=1.0)

    def _take_local(self, msg: LocalCommand) -> str:
        if msg.command == LocalCommand.COMMAND_RATE:
            return self.core.local_rate(self._now_s(), msg.rate_rad_s)
        if msg.command == LocalCommand.COMMAND_POSITION:
            return self.core.local_position(msg.position_rad)
        return (f'{self.axis} local command refused: command {msg.command} is not '
                'COMMAND_RATE (1) or COMMAND_POSITION (2)')

    def _on_gree(self, msg: GreeReading) -> None:
        t = stamp_s(msg.header.stamp)
        self.core.gree(t, msg.elevation_rad, msg.status == GreeReading.STATUS_NULLED)

    # ---- the loop -------------------------------------------------------------------
    def _on_sensors(self, msg: AxisSensors) -> None:
        t = stamp_s(msg.header.stamp)
        r = self.core.step(t, self._now_s(), msg.encoder_angle_rad, msg.tach_rate_rad_s,
                           any(msg.limit_upper), any(msg.limit_lower), msg.current_limited,
                           msg.motor_current_a,
                           msg.drive_power_on and not any(msg.brake_set))
        if r.fault:
            self.get_logger().error(r.fault, throttle_duration_sec=5.0)
        self.cycle_times.append(t)
        if len(self.cycle_times) > 100000:
            del self.cycle_times[:50000]
        self.pub_drive.publish(drive_command_msg(msg.header.stamp, msg.axis, r))
        self._publish_status(msg, r)

    def _publish_status(self, msg: AxisSensors, r) -> None:
        s = axis_status_msg(msg.header.stamp, self.axis, r, msg.tach_rate_rad_s,
                            msg.motor_current_a, self.core)
        self.pub_status.publish(s)
        t = stamp_s(s.header.stamp)
        if t - self._diag_s >= 1.0 or t < self._diag_s:
            self._diag_s = t
            self._publish_diagnostics(s)

    def _publish_diagnostics(self, s: AxisStatus) -> None:
        st = DiagnosticStatus(name=f'{self.get_fully_qualified_name()}: {self.axis} servo',
                              hardware_id=diagnostic_hardware_id(self.get_namespace(),
                                                                 self.axis))
        remote = s.mode == MODE_REMOTE_POSITION
        st.level = DiagnosticStatus.WARN if remote and s.command_stale else DiagnosticStatus.OK
        st.message = ('remote command stale: holding position' if remote and s.command_stale
                      else 'ok')
        vals = {'mode': str(s.mode), 'error_rad': f'{s.error_rad:.3e}',
                'command_stale': str(bool(s.command_stale)),
                'current_limited': str(bool(s.current_limited)),
                'position_source': self.core.blender.source,
                'reference_shaped': str(self.core.shaping)}
        st.values = [KeyValue(key=k, value=v) for k, v in vals.items()]
        self.pub_diag.publish(DiagnosticArray(header=s.header, status=[st]))


def _servo_for_axis() -> 'ServoNode':
    # The node name depends on the axis: read it from the overrides with a probe node.
    probe = rclpy.create_node('_axis_probe', automatically_declare_parameters_from_overrides=True)
    axis = probe.get_parameter('axis').value if probe.has_parameter('axis') else 'az'
    probe.destroy_node()
    return ServoNode(axis=axis)


def main(args=None):
    """Run one axis servo (``--ros-args -p axis:=el`` for elevation)."""
    return run_node(_servo_for_axis, args)
