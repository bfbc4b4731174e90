"""Supervisor node: thin ROS adapter around vla_servo.supervisor (spec 3.2.1-3.2.3).

Subscribes az/sensors, el/sensors (interlocks evaluated on every message; a servo is alive
while the drive reports its commands: AxisSensors.drive_command_stamp within
``servo_timeout_s`` of the sample); services set_mode, set_override, command_authority
(the central computer's) and local/set_mode, local/set_override, local/command_authority
(the local control unit's); publishes drive_enable (DriveEnable, the interlock chain to the
drive: on every change and at 10 Hz; the plant removes drive power and sets the brakes of
an axis not enabled, or when it stops hearing it), antenna_status (latched, on every change
and at 1 Hz, with the last sensed axis positions and rates for the ephemeris' planning,
and the stow's state, the wind and the contact) and /diagnostics (1 Hz, mode and
interlocks per axis; each servo publishes its own).

The stow (vla_servo.stow): subscribes ``anemometer`` (the plant's Anemometer) and the
central computer's heartbeat (std_msgs/Header on ``heartbeat_topic``, /array/heartbeat, from
``heartbeat_sender``: its frame_id, /array_controller; '' takes any sender's);
services ``set_stow`` and ``local/set_stow`` (SetStow); the pin commands go out on
drive_enable.
"""

import math

from dataclasses import fields

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from std_msgs.msg import Header
from vla_common.heartbeat import HEARTBEAT_QOS, HEARTBEAT_SENDER, HEARTBEAT_TOPIC
from vla_common.spin import interval_clock, run_node
from vla_common.stamps import stamp_s
from vla_interfaces.msg import Anemometer, AntennaStatus, AxisSensors, DriveEnable
from vla_interfaces.srv import CommandAuthority, SetMode, SetOverride, SetStow

from vla_servo import qos
from vla_servo.diagnostics import diagnostic_hardware_id, diagnostic_level
from vla_servo.modes import (AXES, Decision, INTERLOCK_MOTOR_THERMAL, MODE_EMERGENCY_OFF,
                             MODE_NAMES, ModeParams, REQUESTER_LOCAL, REQUESTER_NAMES,
                             REQUESTER_REMOTE, interlock_text)
from vla_servo.stow import STOW_NAMES, StowParams
from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor

_FLOATS = {
    'startup_hold_s': ('pre-standby start-up hold [s], spec 3.2.1.3', 0.0, 600.0),
    'override_creep_rad_s': ('rate into a limit that revokes the override [rad/s]',
                             1e-7, 1e-2),
    'overspeed_rad_s': ('drive interlock: overspeed threshold [rad/s]', 1e-4, 0.1),
    'overload_current_a': ('drive interlock: overload current per motor [A]', 0.1, 1000.0),
    'overload_time_s': ('drive interlock: time at overload current [s]', 0.01, 600.0),
    'sensor_timeout_s': ('no sensor message for this long [s]: sensor-stale interlock',
                         0.01, 10.0),
    'az_lower_limit_rad': ('encoder travel check: azimuth lower limit [rad]', -7.0, 0.0),
    'az_upper_limit_rad': ('encoder travel check: azimuth upper limit [rad]', 0.0, 7.0),
    'el_lower_limit_rad': ('encoder travel check: elevation lower limit [rad]', -0.5, 1.6),
    'el_upper_limit_rad': ('encoder travel check: elevation upper limit [rad]', 1.5, 3.2),
    'travel_check_margin_rad': ('encoder beyond a limit by more than this [rad]: limit '
                                'interlock and switch fault', 1e-5, 0.1),
    'switch_window_rad': ('band about a limit where the two switches of a pair may '
                          'disagree (their spread) [rad]', 0.0, 0.01),
    'switch_disagree_s': ('a disagreement of a switch pair outside that band lasting this '
                          'long [s]: switch-fault interlock', 0.0, 10.0),
    'feedback_grace_s': ('brake/power feedback may disagree with the mode this long [s] '
                         'before the drive-feedback interlock', 0.05, 10.0),
    'encoder_check_window_s': ('encoder travel compared with the tachometer integral over '
                               'this window [s]', 0.05, 10.0),
    'encoder_check_tolerance_rad': ('encoder/tach disagreement allowed over the window '
                                    '[rad], plus encoder_check_fraction of the travel',
                                    1e-5, 0.1),
    'encoder_check_fraction': ('share of the travel the tachometer may be off [1]',
                               0.001, 1.0),
}
_STOW_TEXT = {
    'wind_stow_mean_m_s': 'stow when the mean wind exceeds this [m/s] (spec 3.2.7.1: 20 mph)',
    'wind_stow_gust_m_s': 'stow when the gust exceeds this [m/s] (spec 3.2.7.1: 30 mph)',
    'wind_resume_mean_m_s': 'a wind stow may be released once the mean stays below this '
                            '[m/s] ...',
    'wind_resume_gust_m_s': '... and the gust below this [m/s] ...',
    'wind_resume_hold_s': '... for this long [s]',
    'wind_holdoff_s': 'a stow threshold exceeded this long [s] stows',
    'wind_timeout_s': 'an anemometer reading older than this [s] is no reading',
    'heartbeat_hold_s': "T1: no central-computer heartbeat this long [s] holds remote "
                        'position (0: no contact check; armed by the first heartbeat)',
    'heartbeat_stow_s': 'T2: no heartbeat this long [s] stows',
    'az_stow_rad': 'azimuth stow position [rad] (NaN: it brakes where it stands)',
    'el_stow_rad': 'elevation stow position [rad] (spec 3.2.7.5: the zenith)',
    'pin_window_rad': 'a stow pin is commanded in within this of the stow position [rad] ...',
    'pin_rate_rad_s': '... slower than this [rad/s] ...',
    'pin_settle_s': '... for this long [s]',
}
ENABLE_PERIOD_TICKS = 2      # drive_enable every 2nd 20 Hz tick: 10 Hz, 3 per plant timeout
_SERVO_TIMEOUT = ('no drive command taken by the drive for this long [s] (the sample stamp '
                  'minus AxisSensors.drive_command_stamp): the axis may not operate',
                  0.05, 60.0)


class SupervisorNode(Node):
    """Modes, interlocks, overrides and command authority of both axes."""

    def __init__(self, **kwargs):
        """Declare parameters, build the core, then pubs/subs/services and one timer."""
        super().__init__(kwargs.pop('node_name', 'supervisor'), **kwargs)
        nominal = ModeParams()
        for name, (desc, lo, hi) in _FLOATS.items():
            self.declare_parameter(name, float(getattr(nominal, name)), ParameterDescriptor(
                description=desc, read_only=True,
                floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)]))
        self.declare_parameter('power_on_at_start', True, ParameterDescriptor(
            description='power on (pre-standby, then standby) when the supervisor starts',
            read_only=True))
        self.declare_parameter('servo_timeout_s', SERVO_TIMEOUT_S, ParameterDescriptor(
            description=_SERVO_TIMEOUT[0], read_only=True,
            floating_point_range=[FloatingPointRange(from_value=_SERVO_TIMEOUT[1],
                                                     to_value=_SERVO_TIMEOUT[2])]))
        self.declare_parameter('status_period_s', 1.0, ParameterDescriptor(
            description='antenna_status and /diagnostics republish period [s]',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=60.0)]))
        stow_nominal = StowParams()
        for f in fields(StowParams):
            self.declare_parameter(f.name, float(getattr(stow_nominal, f.name)),
                                   ParameterDescriptor(description=_STOW_TEXT[f.name],
                                                       read_only=True))
        self.declare_parameter('heartbeat_topic', HEARTBEAT_TOPIC, ParameterDescriptor(
            description="the central computer's heartbeat (std_msgs/Header)", read_only=True))
        self.declare_parameter('heartbeat_sender', HEARTBEAT_SENDER, ParameterDescriptor(
            description="the heartbeat's frame_id taken (the central computer's array "
                        "controller); '' takes any sender's", read_only=True))
        self._beat_sender = self.get_parameter('heartbeat_sender').value
        kw = {n: self.get_parameter(n).value for n in _FLOATS}
        kw['power_on_at_start'] = self.get_parameter('power_on_at_start').value
        self.mparams = ModeParams(**kw)
        self.stow_params = StowParams(**{f.name: float(self.get_parameter(f.name).value)
                                         for f in fields(StowParams)})
        # holds, timeouts and hold-offs on the steady clock live (vla_common.spin.interval_clock)
        self._interval_clock = interval_clock(self)
        self._clock_pending = False
        self.core = Supervisor(self.mparams, self.get_parameter('servo_timeout_s').value,
                               self._now(), self.stow_params)
        self.machine = self.core.machine
        self._clock_pending = self._now() <= 0.0     # sim time before its first /clock
        self._sensed = {a: None for a in AXES}        # (stamp msg, encoder, tach) read-back
        self._ticks = 0
        self._enable_sent = None
        self._snap = None
        self._last_pub = -math.inf
        self._period = self.get_parameter('status_period_s').value

        self.pub_enable = self.create_publisher(DriveEnable, 'drive_enable', qos.COMMAND)
        self.pub_status = self.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos.STATUS)
        for a in AXES:
            self.create_subscription(AxisSensors, f'{a}/sensors',
                                     lambda m, a=a: self._on_sensors(a, m), qos.SENSORS)
        self.create_subscription(Anemometer, 'anemometer', self._on_anemometer, qos.STATUS)
        self.create_subscription(Header, self.get_parameter('heartbeat_topic').value,
                                 self._on_heartbeat, HEARTBEAT_QOS)
        # One set of endpoints per requester (spec 3.2.2-3.2.3), so the requester is the
        # endpoint, not a field anyone fills: a DDS permission layer can enforce them.
        for prefix, requester in (('', REQUESTER_REMOTE), ('local/', REQUESTER_LOCAL)):
            self.create_service(SetMode, f'{prefix}set_mode',
                                lambda q, r, who=requester: self._on_set_mode(q, r, who))
            self.create_service(SetOverride, f'{prefix}set_override',
                                lambda q, r, who=requester: self._on_set_override(q, r, who))
            self.create_service(CommandAuthority, f'{prefix}command_authority',
                                lambda q, r, who=requester: self._on_authority(q, r, who))
            self.create_service(SetStow, f'{prefix}set_stow',
                                lambda q, r, who=requester: self._on_stow(q, r, who))
        self.create_timer(0.05, self._on_timer, clock=self._interval_clock)
        self.get_logger().info(self.machine.message)
        self._publish(force=True)

    def _now(self) -> float:
        """[s] the core's time: receipt times and holds (not stamps). The first time after
        sim time started, the start-up hold is started again from it."""
        t = self._interval_clock.now().nanoseconds * 1e-9
        if self._clock_pending and t > 0.0:
            self._clock_pending = False
            self.machine.clock_started(t)
        return t

    # ---- inputs ---------------------------------------------------------------------
    def _on_sensors(self, axis: str, m: AxisSensors) -> None:
        t = self._now()
        self._sensed[axis] = (m.header.stamp, m.encoder_angle_rad, m.tach_rate_rad_s)
        self.core.sample(axis, t, stamp_s(m.header.stamp), stamp_s(m.drive_command_stamp),
                         m.tach_rate_rad_s, m.motor_current_a, m.motor_overload,
                         m.limit_upper, m.limit_lower, m.stow_pin_engaged,
                         m.encoder_angle_rad, m.drive_power_on, m.brake_set,
                         servo_mode=(None if m.servo_mode == AxisSensors.SERVO_MODE_NONE
                                     else int(m.servo_mode)))
        self._after_update()

    def _on_anemometer(self, m: Anemometer) -> None:
        d = self.core.anemometer(self._now(), m.mean_speed_m_s, m.gust_speed_m_s)
        if not d.success:
            self.get_logger().warning(d.message, throttle_duration_sec=10.0)
        self._after_update()

    def _on_heartbeat(self, m: Header) -> None:
        if self._beat_sender and m.frame_id != self._beat_sender:
            self.get_logger().warning(
                f'heartbeat from {m.frame_id[:64]!r} ignored: the central computer '
                f'is {self._beat_sender!r} (heartbeat_sender)', throttle_duration_sec=10.0)
            return
        self.core.heartbeat(self._now())
        self._after_update()

    def _on_timer(self) -> None:
        t = self._now()
        self.core.tick(t)
        self._after_update()
        self._ticks += 1
        if self._ticks % ENABLE_PERIOD_TICKS == 0:
            self._publish_enable(force=True)
        if t - self._last_pub >= self._period:
            self._publish(force=True)

    def _after_update(self) -> None:
        for event in self.core.drain_events():
            self.get_logger().error(event)
        notes = self.core.drain_notes()
        if notes:
            self.get_logger().info('; '.join(notes))
        self._publish()

    # ---- services -------------------------------------------------------------------
    def _wrong_endpoint(self, req, endpoint_requester: int) -> str:
        """Why a request's requester field disagrees with its endpoint ('' if it agrees)."""
        if req.requester == endpoint_requester:
            return ''
        if req.requester not in REQUESTER_NAMES:
            return (f'unknown requester {req.requester}: 0 (the central computer, on the '
                    'un-prefixed services) or 1 (the local control unit, on local/)')
        where = 'local/' if req.requester == REQUESTER_LOCAL else 'the un-prefixed '
        return (f'requester {req.requester} on the endpoint of the '
                f'{REQUESTER_NAMES[endpoint_requester]}: the '
                f'{REQUESTER_NAMES[req.requester]} uses {where}services')

    def _on_set_mode(self, req, resp, requester):
        why = '' if req.mode == MODE_EMERGENCY_OFF else self._wrong_endpoint(req, requester)
        if why:
            d = Decision(False, why)
        else:     # emergency off: from anyone, anywhere (the machine never refuses it)
            d = self.machine.request_mode(req.axis, req.mode, requester, self._now())
        resp.success, resp.message = d.success, d.message
        resp.az_mode, resp.el_mode = self.machine.mode('az'), self.machine.mode('el')
        self._log(d)
        self._publish()
        return resp

    def _on_set_override(self, req, resp, requester):
        why = self._wrong_endpoint(req, requester)
        d = Decision(False, why) if why else self.machine.request_override(
            req.axis, req.enable, requester, self._now())
        resp.success, resp.message = d.success, d.message
        self._log(d)
        self._publish()
        return resp

    def _on_authority(self, req, resp, requester):
        why = self._wrong_endpoint(req, requester)
        d = Decision(False, why) if why else self.machine.request_authority(
            requester, req.take, self._now())
        resp.success, resp.message = d.success, d.message
        resp.authority = self.machine.authority
        self._log(d)
        self._publish()
        return resp

    def _on_stow(self, req, resp, requester):
        d = self.core.request_stow(bool(req.stow), requester, self._now(),
                                   int(req.release_only_causes))
        resp.success, resp.message = d.success, d.message
        resp.stow_state = self.core.stow.state
        self._log(d)
        self._after_update()
        return resp

    def _log(self, d) -> None:
        if d.success:
            self.get_logger().info(d.message)
        else:
            self.get_logger().warning(f'refused: {d.message}')

    # ---- outputs --------------------------------------------------------------------
    def _publish_enable(self, force: bool = False) -> None:
        e = self.core.drive_enable() + self.core.stow_pins()
        if not force and e == self._enable_sent:
            return
        self._enable_sent = e
        msg = DriveEnable(emergency_off=e[0], az_enabled=e[1], el_enabled=e[2],
                          az_stow_pin=e[3], el_stow_pin=e[4])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_enable.publish(msg)

    def _publish(self, force: bool = False) -> None:
        self._publish_enable()          # a mode change reaches the drive first
        st = self.core.stow
        now = self._now()
        snap = (self.machine.snapshot(), st.state, st.cause_bits, st.contact.state(now),
                st.release_refusal(now, REQUESTER_REMOTE, self.machine.authority) == '')
        if not force and snap == self._snap:
            return
        changed = snap != self._snap
        self._snap = snap
        mc = self.machine
        s = AntennaStatus()
        s.header.stamp = self.get_clock().now().to_msg()
        s.az_mode, s.el_mode = mc.mode('az'), mc.mode('el')
        s.az_interlocks, s.el_interlocks = mc.interlocks('az'), mc.interlocks('el')
        s.az_brakes_set, s.el_brakes_set = mc.brakes_set('az'), mc.brakes_set('el')
        s.az_override, s.el_override = mc.override('az'), mc.override('el')
        s.power_on = mc.power_on
        s.authority = mc.authority
        s.message = mc.message
        az, el = self._sensed['az'], self._sensed['el']
        if az is not None and el is not None:
            s.position_stamp = az[0] if stamp_s(az[0]) <= stamp_s(el[0]) else el[0]
            s.az_position_rad, s.az_rate_rad_s = az[1], az[2]
            s.el_position_rad, s.el_rate_rad_s = el[1], el[2]
        else:
            s.az_position_rad = s.el_position_rad = math.nan
        s.stow_state, s.stow_causes, s.stow_reason = st.state, st.cause_bits, st.reason
        s.contact = snap[3]
        s.stow_release_allowed = snap[4]
        s.az_stow_rad, s.el_stow_rad = st.params.az_stow_rad, st.params.el_stow_rad
        s.wind_mean_m_s, s.wind_gust_m_s = st.wind.mean_m_s, st.wind.gust_m_s
        s.heartbeat_age_s = st.contact.age_s(now)
        self.pub_status.publish(s)
        self._last_pub = self._now()
        if force or changed:
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        mc = self.machine
        for a in AXES:
            st = DiagnosticStatus()
            st.name = f'{self.get_fully_qualified_name()}: {a} axis'
            st.hardware_id = diagnostic_hardware_id(self.get_namespace(), a)
            bits = mc.interlocks(a)
            thermal = bool(bits & INTERLOCK_MOTOR_THERMAL)
            st.level = bytes([diagnostic_level(mc.mode(a), bits)])
            text = f'{MODE_NAMES[mc.mode(a)]}; interlocks: {interlock_text(bits)}'
            if thermal:
                text += '; MOTOR THERMAL OVERLOAD (spec 3.2.4.1.3)'
            st.message = text
            vals = {'mode': str(mc.mode(a)), 'interlocks': str(bits),
                    'override': str(mc.override(a)), 'brakes_set': str(mc.brakes_set(a)),
                    'thermal_overload': str(thermal),
                    'servo_alive': str(self.core.servo_alive[a]),
                    'drive_feedback': self.core.feedback[a].reason or 'ok',
                    'stow': STOW_NAMES[self.core.stow.state],
                    'stow_reason': self.core.stow.reason or 'none'}
            st.values = [KeyValue(key=k, value=v) for k, v in vals.items()]
            arr.status.append(st)
        self.pub_diag.publish(arr)


def main(args=None):
    """Run the supervisor."""
    return run_node(SupervisorNode, args)
