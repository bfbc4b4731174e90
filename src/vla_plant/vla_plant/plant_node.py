"""ROS 2 node ``plant``: the thin adapter around :class:`vla_plant.plant.AntennaPlant`.

Subscribes ``az/drive_command``, ``el/drive_command`` (DriveCommand: rate command and
current feedforward, held by the drive's analog rate loop, which runs at every internal
step) and ``drive_enable`` (DriveEnable: the supervisor's interlock chain; an axis whose
enable is clear or older than ``enable_timeout_s`` has no drive power and its brakes set,
whatever its drive commands say); publishes ``az/sensors``, ``el/sensors`` (AxisSensors)
at ``publish_rate_hz`` (50 Hz, the position-loop rate), ``joint_states`` (names 'azimuth',
'elevation', true shaft angles and rates), ``plant/truth`` (PlantTruth), ``anemometer``
(Anemometer: the wind model's speed every ``anemometer_period_s``, with its mean and gust
over ``anemometer_window_s``) and, with ``sim_time: true``, ``/clock``. The stow-pin
actuators follow DriveEnable's ``az_stow_pin`` / ``el_stow_pin``; ``wind.mean_speed_m_s`` and
``wind.gust_speed_m_s`` set at run time change the wind the antenna feels (a wind ramp).

Live mode: a steady-clock timer steps the plant by the elapsed steady time, and ages its
drive commands on it; the messages are stamped on the ROS (system) clock at a fixed offset
from it, which follows a step of the system clock (``vla_plant.timebase``). Sim-time mode,
``clock_source: self`` (one antenna): the plant is the clock; it publishes /clock and the
sensors at t, waits until both drive commands stamped at or after t have arrived (or
``lockstep_timeout_s`` of wall time), then steps 1/publish_rate_hz. ``clock_source:
sim_clock`` (several antennas in one domain): the sim_clock node publishes /clock; on each
tick the plant steps to it, publishes the sensors, waits for both drive commands as above
and answers on ``/sim/ready`` (std_msgs/Header: stamp, frame_id = this node's name), so
every antenna of the domain steps on one clock. A drive command stream older than
``watchdog_timeout_s`` (in the plant's time base) makes that axis fail-safe: no power,
brakes set.
"""

import collections
import math
import time

from builtin_interfaces.msg import Time as TimeMsg
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.clock import Clock as RclClock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter as RclParameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from vla_common.spin import run_node
from vla_common.stamps import stamp_ns, stamp_s
from vla_interfaces.msg import Anemometer, AxisSensors, DriveCommand, DriveEnable, \
    PlantTruth

from vla_plant.drive_guard import (DriveGuard, ENABLE_TIMEOUT_S, RECENT_SAMPLES,
                                   WATCHDOG_TIMEOUT_S)
from vla_plant.faults import FAULT_KINDS, Fault, parse_faults
from vla_plant.params import PlantParams, RENAMED_PARAMS
from vla_plant.plant import AntennaPlant, DriveInput, SWITCH_MODES
from vla_plant.wind import Anemometer as AnemometerCore
from vla_plant.timebase import LiveTimebase
from vla_plant.qos import (CLOCK_QOS, COMMAND_QOS, READY_QOS, READY_TOPIC, SENSOR_QOS,
                           TELEMETRY_QOS)

AXES = ('az', 'el')
RUNTIME_PLANT_PARAMS = ('az.failed_motor', 'el.failed_motor', 'wind.mean_speed_m_s',
                        'wind.gust_speed_m_s')
CLOCK_SOURCES = ('self', 'sim_clock')
LIVE_CATCH_UP_S = 0.1      # [s] live time: the most simulated time one tick steps
LIVE_SKIP_S = 1.0          # [s] live time: a stall longer than this is skipped


def live_catch_up(behind_s: float, step_s: float, first_tick: bool = False):
    """(internal steps to take now, seconds to skip) for a live tick ``behind_s`` [s]
    behind the wall clock (internal step ``step_s`` [s]).

    A stall up to LIVE_SKIP_S is simulated, LIVE_CATCH_UP_S a tick, so the world keeps the
    stamps' time: what integrates over the stamps (the supervisor's encoder check against
    the tachometer) never sees the stamps move while the world stood still. A longer stall,
    or the start-up before the first tick, is skipped but for one tick's worth (its stamps
    jump; the gap restarts those checks).
    """
    skip = 0.0
    if behind_s > (LIVE_CATCH_UP_S if first_tick else LIVE_SKIP_S):
        skip = behind_s - LIVE_CATCH_UP_S
        behind_s = LIVE_CATCH_UP_S
    return int(min(behind_s, LIVE_CATCH_UP_S) / step_s + 1e-9), skip


def to_time_msg(t_s: float) -> TimeMsg:
    """Convert seconds [s] to builtin_interfaces/Time."""
    sec = math.floor(t_s)
    nsec = int(round((t_s - sec) * 1e9))
    if nsec >= 1_000_000_000:
        sec, nsec = sec + 1, nsec - 1_000_000_000
    return TimeMsg(sec=int(sec), nanosec=nsec)


def sensors_to_msg(r, axis: str, stamp: TimeMsg, drive_command_stamp_s: float,
                   servo_mode: int) -> AxisSensors:
    """The AxisSensors message of one reading (``vla_plant.plant.AxisSensorReading``),
    with the stamp of the drive command it answers (NaN: none yet) and the mode it
    carried: what the plant node publishes and the batch writes into its bag."""
    m = AxisSensors()
    m.header.stamp = stamp
    m.header.frame_id = axis
    m.axis = r.axis
    m.encoder_counts = r.encoder_counts
    m.encoder_angle_rad = r.encoder_angle_rad
    m.encoder_overlap_bits = r.encoder_overlap_bits
    m.tach_rate_rad_s = r.tach_rate_rad_s
    m.motor_current_a = list(r.motor_current_a)
    m.motor_temperature_k = list(r.motor_temperature_k)
    m.motor_overload = list(r.motor_overload)
    m.brake_set = list(r.brake_set)
    m.drive_power_on = r.drive_power_on
    m.current_limited = r.current_limited
    m.limit_upper = list(r.limit_upper)
    m.limit_lower = list(r.limit_lower)
    m.stow_pin_engaged = r.stow_pin_engaged
    if math.isfinite(drive_command_stamp_s):
        m.drive_command_stamp = to_time_msg(drive_command_stamp_s)
    m.servo_mode = servo_mode
    return m


TRUTH_FIELDS = ('az_axis_rad', 'el_axis_rad', 'az_boresight_rad', 'el_boresight_rad',
                'az_rate_rad_s', 'el_rate_rad_s', 'az_accel_rad_s2', 'el_accel_rad_s2',
                'az_wind_torque_n_m', 'el_wind_torque_n_m', 'az_sky_rad', 'el_sky_rad')


def truth_to_msg(tr, stamp: TimeMsg) -> PlantTruth:
    """The PlantTruth message of a ``vla_plant.plant.PlantTruthState``."""
    pt = PlantTruth()
    pt.header.stamp = stamp
    for name in TRUTH_FIELDS:
        setattr(pt, name, float(getattr(tr, name)))
    return pt


def parse_switch_faults(text: str):
    """Parse ``'az.upper.0:stuck_open, el.lower.1:stuck_closed'`` into tuples.

    Raises
    ------
    ValueError
        With the offending entry.
    """
    out = []
    for item in filter(None, (s.strip() for s in text.split(','))):
        try:
            where, mode = item.split(':')
            axis, side, index = where.split('.')
            index = int(index)
        except ValueError:
            raise ValueError(f'switch fault {item!r} is not axis.side.index:mode') from None
        if axis not in AXES or side not in ('upper', 'lower') or index not in (0, 1) \
                or mode not in SWITCH_MODES:
            raise ValueError(f'switch fault {item!r}: axis az|el, side upper|lower, index '
                             f'0|1, mode {"|".join(SWITCH_MODES)}')
        out.append((axis, side, index, mode))
    return out


class PlantNode(Node):
    """The physical antenna as a ROS node (see the module docstring)."""

    def __init__(self, **kwargs):
        """Declare parameters, build the core, then pubs, subs and the one timer."""
        super().__init__('plant', **kwargs)
        nominal = PlantParams().to_dict()
        for name, default in nominal.items():
            unit, src, rng = PlantParams.describe(name)
            self._declare(name, default, f'[{unit}] {src}', rng,
                          read_only=name not in RUNTIME_PLANT_PARAMS)
        self._declare('seed', 0, '[1] seed of wind and sensor noise', (0, 2 ** 31 - 1))
        self._declare('az0_rad', 0.0, '[rad] initial azimuth', (-5.0, 5.0))
        self._declare('el0_rad', math.pi / 2.0, '[rad] initial elevation', (0.0, 2.5))
        self._declare('sim_time', False, 'step in lockstep on simulated time (see clock_source)',
                      None)
        self._declare('clock_source', 'self', "sim time: 'self' (this plant publishes /clock; "
                      "one antenna) or 'sim_clock' (follow the /clock of the sim_clock node and "
                      "answer on /sim/ready; several antennas in one domain)", None)
        self._declare('sim_start_unix_s', 1.7e9, '[s] UTC epoch of sim time 0', (0.0, 4e9))
        self._declare('publish_rate_hz', 50.0, '[Hz] AxisSensors and drive-command exchange rate '
                      '(the position loop)', (1.0, 1000.0))
        self._declare('truth_divider', 1, '[1] truth/joint_states every Nth sensor sample',
                      (1, 1000))
        self._declare('watchdog_timeout_s', WATCHDOG_TIMEOUT_S,
                      '[s] drive-command age that sets the brakes (fail-safe)', (0.001, 10.0),
                      read_only=False)
        self._declare('enable_timeout_s', ENABLE_TIMEOUT_S,
                      "[s] age of the supervisor's drive_enable that removes drive power and "
                      'sets the brakes (a silent supervisor)', (0.05, 10.0))
        self._declare('lockstep_timeout_s', 0.05,
                      '[s] wall time to wait for drive commands in sim time', (0.0, 10.0),
                      read_only=False)
        self._declare('max_real_time_factor', 0.0,
                      '[1] sim time: at most this many simulated seconds per wall second '
                      '(0: as fast as the servos answer)', (0.0, 1000.0), read_only=False)
        self._declare('anemometer_period_s', 1.0, '[s] anemometer sample period', (0.05, 60.0))
        self._declare('anemometer_window_s', 60.0, '[s] anemometer mean and gust window',
                      (0.05, 3600.0))
        self._declare('az.stow_pin_inserted', False, 'azimuth stow pin (spec 3.2.7.5)', None,
                      read_only=False)
        self._declare('el.stow_pin_inserted', False, 'elevation stow pin (spec 3.2.7.5)',
                      None, read_only=False)
        self._declare('switch_faults', '', "injected limit-switch faults, e.g. "
                      "'az.upper.0:stuck_open,el.lower.1:stuck_closed'", None, read_only=False)
        kinds = '; '.join(f'{part}: {k.text}' for part, k in FAULT_KINDS.items())
        self._declare('faults', '', 'injected hardware faults, axis.part:mode[:value], e.g. '
                      "'az.encoder:stuck,el.tach:lost' (the whole set in force; '' clears "
                      f'them). {kinds}', None, read_only=False)
        self._refuse_renamed()
        gp = self.get_parameter
        self._params = PlantParams.from_dict(
            {n: gp(n).value for n in nominal})   # ValueError here stops the node: bad config
        self._plant = AntennaPlant(self._params, seed=gp('seed').value,
                                   az0_rad=gp('az0_rad').value, el0_rad=gp('el0_rad').value)
        for axis in AXES:
            if gp(f'{axis}.stow_pin_inserted').value:
                ok, why = self._plant.set_stow_pin(axis, True)
                if not ok:
                    self.get_logger().error(why)
        for fault in parse_switch_faults(gp('switch_faults').value):
            self._plant.set_switch_fault(*fault)
        self._set_faults(parse_faults(gp('faults').value))
        self._sim = gp('sim_time').value
        self._clock_source = gp('clock_source').value
        if self._clock_source not in CLOCK_SOURCES:
            raise ValueError(f'clock_source {self._clock_source!r} not one of {CLOCK_SOURCES}')
        self._follower = self._sim and self._clock_source == 'sim_clock'
        self._t0 = gp('sim_start_unix_s').value
        self._period = 1.0 / gp('publish_rate_hz').value
        self._divider = gp('truth_divider').value
        self._guard = DriveGuard(gp('watchdog_timeout_s').value, gp('enable_timeout_s').value)
        self._lockstep_s = gp('lockstep_timeout_s').value
        self._max_rtf = gp('max_real_time_factor').value
        self._last_stamp = {a: -math.inf for a in AXES}     # command stamp [s]
        # live: the stamp offset (vla_plant.timebase) of each recent sample out, so that the
        # stamp a sample carries back (drive_command_stamp) is on the present timeline
        # after a step of the system clock (else, one step forward past the supervisor's
        # servo timeout, the servo looked dead on the first sample after it)
        self._sample_offsets = collections.deque(maxlen=RECENT_SAMPLES)
        self._answer_offset = {a: 0.0 for a in AXES}
        self._servo_mode = {a: AxisSensors.SERVO_MODE_NONE for a in AXES}  # its servo_mode
        self._ticks = 0
        self._anemometer = AnemometerCore(gp('anemometer_window_s').value)
        self._anemometer_period = gp('anemometer_period_s').value
        self._anemometer_next = -math.inf
        self._pin_refusal = {a: '' for a in AXES}
        self.add_on_set_parameters_callback(self._on_set)
        # the speeds the preset blows, so that `ros2 param get` reads them (no change)
        self.set_parameters([RclParameter(name, value=float(v)) for name, v in zip(
            ('wind.mean_speed_m_s', 'wind.gust_speed_m_s'), self._plant.wind_speeds)])

        self._pub_sensors = {a: self.create_publisher(AxisSensors, f'{a}/sensors', SENSOR_QOS)
                             for a in AXES}
        self._pub_joints = self.create_publisher(JointState, 'joint_states', TELEMETRY_QOS)
        self._pub_truth = self.create_publisher(PlantTruth, 'plant/truth', TELEMETRY_QOS)
        self._pub_wind = self.create_publisher(Anemometer, 'anemometer', TELEMETRY_QOS)
        self._pub_clock = (self.create_publisher(Clock, '/clock', CLOCK_QOS)
                           if self._sim and not self._follower else None)
        for axis in AXES:
            self.create_subscription(DriveCommand, f'{axis}/drive_command',
                                     lambda msg, a=axis: self._on_drive(a, msg), COMMAND_QOS)
        self.create_subscription(DriveEnable, 'drive_enable', self._on_enable, COMMAND_QOS)
        if self._follower:
            self._await_t = None          # sensor stamp awaiting both drive commands [s]
            self._pub_ready = self.create_publisher(Header, READY_TOPIC, READY_QOS)
            self.create_subscription(Clock, '/clock', self._on_clock, CLOCK_QOS)
            self.create_timer(0.005, self._on_follow_timeout,
                              clock=RclClock(clock_type=ClockType.STEADY_TIME))
        elif self._sim:
            if self.get_parameter('use_sim_time').value:
                self.get_logger().warning('sim_time: the plant is the clock; it ignores '
                                          'use_sim_time and runs its loop on wall time')
            self._wait_since = self._wall_t0 = time.monotonic()
            self._publish()
            # the plant publishes /clock, so its own loop must run on a steady clock
            self.create_timer(min(0.001, self._period), self._on_sim_tick,
                              clock=RclClock(clock_type=ClockType.STEADY_TIME))
        else:
            self._timebase = LiveTimebase(time.monotonic(), self._ros_now_s())
            # physics on the steady clock: a step of the system clock moves the stamps only
            self.create_timer(self._period, self._on_live_tick,
                              clock=RclClock(clock_type=ClockType.STEADY_TIME))

    # -- helpers -------------------------------------------------------------------------
    def _declare(self, name, default, text, rng, read_only=True):
        d = ParameterDescriptor(description=text, read_only=read_only)
        # a one-sided range (e.g. [1, inf]) is declared too: rcl checks it as it is
        if rng is not None and isinstance(default, float) and any(map(math.isfinite, rng)):
            d.floating_point_range = [FloatingPointRange(
                from_value=float(rng[0]), to_value=float(rng[1]), step=0.0)]
        elif rng is not None and isinstance(default, int) and not isinstance(default, bool):
            d.integer_range = [IntegerRange(from_value=int(rng[0]), to_value=int(rng[1]),
                                            step=1)]
        self.declare_parameter(name, default, d)

    def _refuse_renamed(self):
        # rclpy ignores an override of a parameter never declared: a config written with
        # a name since renamed would run the nominal value without a word
        for old, new in RENAMED_PARAMS.items():
            self.declare_parameter(old, None, ParameterDescriptor(dynamic_typing=True))
            given = self.get_parameter(old).type_ != RclParameter.Type.NOT_SET
            self.undeclare_parameter(old)
            if given:
                raise ValueError(f'plant parameter {old!r} was renamed {new!r}')

    def _now_s(self) -> float:
        """The plant's time base: sim time, or live the steady clock (the drive's ages)."""
        if self._sim:
            return self._t0 + self._plant.time_s
        return time.monotonic()

    def _ros_now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_set(self, params):
        """Validate and apply run-time changes; a refusal says why."""
        speeds = dict(zip(('wind.mean_speed_m_s', 'wind.gust_speed_m_s'),
                          self._plant.wind_speeds))
        for prm in params:
            try:
                if prm.name in speeds:
                    speeds[prm.name] = float(prm.value)
                elif prm.name in RUNTIME_PLANT_PARAMS:
                    self._plant.set_failed_motor(prm.name[:2], int(prm.value))
                elif prm.name.endswith('.stow_pin_inserted'):
                    ok, why = self._plant.set_stow_pin(prm.name[:2], bool(prm.value))
                    if not ok:
                        return SetParametersResult(successful=False, reason=why)
                elif prm.name == 'switch_faults':
                    faults = parse_switch_faults(prm.value)
                    for axis in AXES:
                        for side in ('upper', 'lower'):
                            for k in (0, 1):
                                self._plant.set_switch_fault(axis, side, k, 'ok')
                    for fault in faults:
                        self._plant.set_switch_fault(*fault)
                elif prm.name == 'faults':
                    self._set_faults(parse_faults(prm.value))
                elif prm.name == 'watchdog_timeout_s':
                    self._guard.watchdog_timeout_s = float(prm.value)
                elif prm.name == 'lockstep_timeout_s':
                    self._lockstep_s = float(prm.value)
                elif prm.name == 'max_real_time_factor':
                    self._max_rtf = float(prm.value)
            except (ValueError, TypeError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        if tuple(speeds.values()) != self._plant.wind_speeds:
            try:        # both speeds of one request at once (a gust below the mean is refused)
                self._plant.set_wind_speeds(*speeds.values())
            except ValueError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            self.get_logger().info('wind now %.1f m/s gusting to %.1f m/s'
                                   % tuple(speeds.values()))
        return SetParametersResult(successful=True)

    def _set_faults(self, faults) -> None:
        """Make ``faults`` the set in force: every other part back to ok."""
        named = {(f.axis, f.part) for f in faults}
        for axis in AXES:
            for part in FAULT_KINDS:
                if (axis, part) not in named:
                    self._plant.set_fault(Fault(axis, part, 'ok'))
        for fault in faults:
            self._plant.set_fault(fault)
            self.get_logger().warning(f'fault injected: {fault.text()}')

    def _on_drive(self, axis: str, msg: DriveCommand) -> None:
        """Drive command in: validate, hold it in the core, feed the watchdog."""
        want = DriveCommand.AXIS_AZ if axis == 'az' else DriveCommand.AXIS_EL
        try:
            if msg.axis != want:
                raise ValueError(f'axis field {msg.axis} on {axis}/drive_command')
            drive = DriveInput(bool(msg.power_on), bool(msg.brakes_released),
                               rate_command_rad_s=float(msg.rate_command_rad_s),
                               current_feedforward_a=float(msg.current_feedforward_a))
        except ValueError as exc:
            self.get_logger().warning(f'refused {axis} drive command: {exc}',
                                      throttle_duration_sec=1.0)
            return
        self._plant.set_drive(axis, drive)
        self._guard.command(axis, self._now_s(), stamp_ns(msg.header.stamp))
        self._last_stamp[axis] = stamp_s(msg.header.stamp)
        self._answer_offset[axis] = self._offset_when(stamp_ns(msg.header.stamp))
        self._servo_mode[axis] = int(msg.servo_mode)
        if self._follower:
            self._check_ready()
        elif self._sim:
            # step as soon as the handshake completes, not on the next timer tick
            self._on_sim_tick()

    def _on_enable(self, msg: DriveEnable) -> None:
        """The supervisor's interlock chain: applied at once (the next internal step)."""
        self._guard.enable(self._now_s(), msg.emergency_off, msg.az_enabled, msg.el_enabled,
                           time.monotonic() if self._sim else None)
        self._watchdog(self._now_s())
        for axis, insert in (('az', msg.az_stow_pin), ('el', msg.el_stow_pin)):
            ok, why = self._plant.command_stow_pin(axis, insert)
            if why and why != self._pin_refusal[axis]:
                (self.get_logger().info if ok else self.get_logger().warning)(
                    f'{axis} stow pin: {why}')
            self._pin_refusal[axis] = why

    def _watchdog(self, now_s: float) -> None:
        for event in self._guard.apply(self._plant, now_s,
                                       time.monotonic() if self._sim else None):
            self.get_logger().error(event, throttle_duration_sec=5.0)

    # -- loops ---------------------------------------------------------------------------
    def _on_live_tick(self) -> None:
        tb = self._timebase
        before = time.monotonic()
        ros = self._ros_now_s()
        now = self._now_s()
        step = tb.observe(before, ros, now)
        if step:
            self.get_logger().warning(f'system clock stepped {step:+.3f} s: the stamps follow '
                                      'it, the antenna does not', throttle_duration_sec=1.0)
        # whole internal steps only (no remainder step, so no re-discretisation); the
        # plant follows the steady clock, with a bounded catch-up after a stall
        h = self._params.step_s
        behind = tb.behind_s(now, self._plant.time_s)
        n, skipped = live_catch_up(behind, h, first_tick=not self._ticks)
        # a stalled process (seen: the hypervisor taking the vCPU for 100 ms; FastDDS
        # blocking publish() ~1 s when a peer is killed)
        if self._ticks and skipped:
            self.get_logger().warning(
                f'plant loop stalled {behind:.2f} s: {skipped:.2f} s of simulated time '
                'skipped', throttle_duration_sec=5.0)
        elif self._ticks and behind > LIVE_CATCH_UP_S:
            self.get_logger().warning(
                f'plant loop stalled {behind:.2f} s: simulated over the next ticks',
                throttle_duration_sec=5.0)
        tb.skip(skipped)
        self._watchdog(now)
        if n > 0:
            self._plant.step(n * h)
        # stamped with the time of the state (on the step grid), not the tick's wall time:
        # sample intervals are then whole steps, which the GREE's cached discretisations need
        self._publish(tb.stamp_s(self._plant.time_s))

    def _on_sim_tick(self) -> None:
        t = self._t0 + self._plant.time_s
        if self._max_rtf > 0.0 and (
                self._plant.time_s >= (time.monotonic() - self._wall_t0) * self._max_rtf):
            # Paced: the nodes outside the lockstep (supervisor, ephemeris, GREE, recorder)
            # run on the same machine and must keep up with simulated time.
            return
        ready = all(self._last_stamp[a] >= t - 1e-9 for a in AXES)
        if not ready and time.monotonic() - self._wait_since < self._lockstep_s:
            return
        self._watchdog(t)
        self._plant.step(self._period)
        self._wait_since = time.monotonic()
        self._publish()

    # -- following the sim_clock node ---------------------------------------------------
    def _on_clock(self, msg: Clock) -> None:
        """Step to the new simulated time, publish the sensors, then await the servos."""
        t = stamp_s(msg.clock)
        if self._ticks == 0:
            self._t0 = t - self._plant.time_s      # the clock sets the epoch
            self._publish()
            self._await(t)
            return
        h = self._params.step_s
        n = int(round((t - self._now_s()) / h))
        if n <= 0:
            if self._await_t is None:
                self._send_ready(self._now_s())   # a repeated tick: answer it again
            return
        self._watchdog(self._now_s())
        self._plant.step(n * h)
        if self._now_s() + 1e-9 >= self._t0 + self._ticks * self._period:
            self._publish()
            self._await(self._now_s())
        else:
            self._send_ready(self._now_s())

    def _await(self, t: float) -> None:
        self._await_t = t
        self._wait_since = time.monotonic()
        self._check_ready()

    def _check_ready(self) -> None:
        t = self._await_t
        if t is None:
            return
        if all(self._last_stamp[a] >= t - 1e-9 for a in AXES) or (
                time.monotonic() - self._wait_since >= self._lockstep_s):
            self._await_t = None
            self._send_ready(t)

    def _on_follow_timeout(self) -> None:
        self._check_ready()

    def _send_ready(self, t: float) -> None:
        self._pub_ready.publish(Header(stamp=to_time_msg(t),
                                       frame_id=self.get_fully_qualified_name()))

    def _offset_s(self) -> float:
        """The stamps' offset from the plant's time base [s] (0 in sim time)."""
        return 0.0 if self._sim else self._timebase.offset_s

    def _offset_when(self, answered_ns: int) -> float:
        """The stamps' offset when the sample stamped ``answered_ns`` went out (the present
        one for a stamp never published: a hand-made command)."""
        for stamp, offset in reversed(self._sample_offsets):
            if stamp == answered_ns:
                return offset
        return self._offset_s()

    def _publish(self, now_s: float = None) -> None:
        """Publish /clock (sim), both AxisSensors and, every Nth tick, truth and joints,
        stamped ``now_s`` [s] (default: the present state's stamp)."""
        if now_s is None:
            now_s = (self._t0 + self._plant.time_s if self._sim
                     else self._timebase.stamp_s(self._plant.time_s))
        t = now_s
        stamp = to_time_msg(t)
        offset = self._offset_s()
        self._sample_offsets.append((stamp_ns(stamp), offset))
        if self._pub_clock is not None:
            self._pub_clock.publish(Clock(clock=stamp))
        drive_torque = {}
        for axis in AXES:
            r = self._plant.sensors(axis)
            drive_torque[axis] = (self._params.axis(axis).torque_per_amp_n_m_a
                                  * sum(r.motor_current_a))
            self._pub_sensors[axis].publish(sensors_to_msg(
                r, axis, stamp, self._last_stamp[axis] + (offset - self._answer_offset[axis]),
                self._servo_mode[axis]))
        self._guard.published(stamp_ns(stamp))
        self._ticks += 1
        # the anemometer samples the antenna's time (a step of the stamps' clock neither
        # silences it nor crowds its window)
        if self._plant.time_s >= self._anemometer_next:
            self._anemometer_next = self._plant.time_s + self._anemometer_period
            speed = self._plant.wind_speed_m_s()
            mean, gust = self._anemometer.sample(self._plant.time_s, speed)
            self._pub_wind.publish(Anemometer(
                header=Header(stamp=stamp), speed_m_s=speed, mean_speed_m_s=mean,
                gust_speed_m_s=gust, mean_window_s=self._anemometer.mean_window_s))
        if (self._ticks - 1) % self._divider:
            return
        tr = self._plant.truth()
        self._pub_truth.publish(truth_to_msg(tr, stamp))
        js = JointState()
        js.header.stamp = stamp
        js.name = ['azimuth', 'elevation']
        js.position = [tr.az_axis_rad, tr.el_axis_rad]
        js.velocity = [self._plant.shaft_rate_rad_s('az'), self._plant.shaft_rate_rad_s('el')]
        # Drive torque at the axis [N m] from the measured motor currents. Never left empty:
        # rclpy pads an empty trailing float64[] so that rosbags' CDR size check fails.
        js.effort = [drive_torque['az'], drive_torque['el']]
        self._pub_joints.publish(js)


def main(args=None):
    """Run the plant node (Jazzy idiom)."""
    return run_node(PlantNode, args)


if __name__ == '__main__':
    main()
