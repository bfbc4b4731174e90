"""ROS 2 node `ephemeris`: sources in, a limit-safe pointing command stream out.

Thin adapter around :class:`vla_ephemeris.tracker.Tracker` (the core does all the work):

* subscribes ``source`` (vla_interfaces/Source) and serves ``set_source`` (SetSource);
* subscribes ``antenna_status`` (the supervisor's latched status, 1 Hz and on change) for
  the present position a slew starts from: its last sensed encoder angles, extrapolated at
  the sensed rates (no 50 Hz sensor stream for a value used only when planning); when an
  axis begins to follow the stream (remote position under remote authority), the source
  in force is re-planned from where that axis stands (``Tracker.restart``): a slew planned
  while the antenna sat in standby would otherwise run ahead of it;
* publishes ``pointing_command`` (PointingCommand: current + look-ahead) at ``rate_hz``;
  ``source_status`` (SourceStatus, TRANSIENT_LOCAL): the track in force, at start (idle),
  for every accepted source and on state changes, so a late joiner always reads what is
  tracked; ``source_rejected`` (SourceStatus, an event: reliable, volatile) for every
  refused source, with the reason (also the ``set_source`` response), the track in force
  unchanged;
* applies the pointing model (``vla_ephemeris.pointing_model``) of the file named by the
  ``pointing_model_file`` parameter to every command; setting the parameter (or calling
  ``reload_pointing_model``, std_srvs/Trigger, after the file changed) loads it at run
  time; a file that does not load is refused with the reason and the model in force stays.
  ``source_status`` names the model's version and terms.

Time is the node clock (wall or /clock with use_sim_time), in Unix seconds.
"""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
import math
import threading

from builtin_interfaces.msg import Time
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.node import Node
from vla_common.mount import SLEW_ACCEL_RAD_S2, SLEW_RATE_RAD_S, TRAVEL_RAD
from vla_common.spin import interval_clock, run_node
from vla_common.stamps import stamp_s
from vla_common.units import ARCSEC_RAD as _ARCSEC
from vla_interfaces.msg import (AntennaStatus, AxisStatus, PointingCommand, PointingSample,
                                Source, SourceStatus)
from std_srvs.srv import Trigger
from vla_interfaces.srv import SetSource

from . import qos
from .horizon import HorizonMask
from .planner import travel_limits
from .pointing_model import NO_MODEL, PointingModel
from .source import SourceSpec
from .tracker import (ON_SOURCE_STATES, OnSourceWatch, Tracker, TrackerParams, hold_axes,
                      shown_name)

_DEG = math.pi / 180.0
# antenna_status comes at 1 Hz: a read-back older than 3 periods is not the present position
POSITION_MAX_AGE_S = 3.0
# A re-plan for axes that began to follow starts this far ahead (the last plan's time on
# this node's clock, in sim time too, times the factor, within the bounds [s]): it is in
# force by then, so the held axes set out on it from rest instead of chasing it. At least
# the time a servo's reference takes to settle on the hold after the brakes release (the
# axis lurches in a gust, and the shaper starts from its rate: 0.9-1.1 s in the demo).
RESTART_LATENCY_FACTOR = 1.2
RESTART_LATENCY_MIN_S = 1.2
RESTART_LATENCY_MAX_S = 10.0
RESTART_TRIES = 3           # planned again while a plan came in force after its start
# why a source is refused before any antenna position came (callers may wait and retry)
NO_POSITION_REASON = 'no antenna position yet (antenna_status)'

# name: (default, unit/description, lo, hi, read_only). *_deg are user-edge inputs
# converted once to radians for the core. The mount's travel, rates and margin are
# read-only: a run-time change could only plan past what the servos take (review finding:
# el_min_rad 0 and 1 rad/s were taken, and a source at el 1 deg reported slewing while
# the servos refused its samples).
_FLOAT_PARAMS = {
    'site_lat_deg': (34.0784, '[deg] geodetic latitude, north positive (VLA)', -89.9, 89.9,
                     True),
    'site_lon_deg': (-107.6184, '[deg] longitude, east positive (VLA: 107.6184 W)', -180.0,
                     180.0, True),
    'site_height_m': (2124.0, '[m] height above the WGS84 ellipsoid (VLA)', -500.0, 10000.0,
                      True),
    'dut1_s': (0.0, '[s] UT1 - UTC (IERS); 0 = UT1 ~ UTC', -1.0, 1.0, False),
    'pressure_hpa': (0.0, '[hPa] site pressure for refraction; 0 = refraction off', 0.0,
                     1200.0, False),
    'temperature_c': (10.0, '[deg C] site temperature for refraction', -60.0, 60.0, False),
    'relative_humidity': (0.3, '[1] relative humidity 0..1 for refraction', 0.0, 1.0, False),
    'wavelength_um': (1.0e6, '[um] observing wavelength; > 100 um = radio refraction', 0.1,
                      1.0e9, False),
    'az_min_rad': (TRAVEL_RAD['az'][0], '[rad] azimuth travel lower limit, az 0 = north (spec '
                   '3.2.1.4)', -2 * math.pi, math.pi, True),
    'az_max_rad': (TRAVEL_RAD['az'][1], '[rad] azimuth travel upper limit (spec 3.2.1.4)', 0.0,
                   3 * math.pi, True),
    'el_min_rad': (TRAVEL_RAD['el'][0], '[rad] elevation travel lower limit (spec 3.2.1.6)', 0.0,
                   0.5 * math.pi, True),
    'el_max_rad': (TRAVEL_RAD['el'][1], '[rad] elevation travel upper limit (spec 3.2.1.6)',
                   0.5 * math.pi, math.pi, True),
    'limit_margin_rad': (0.1 * _DEG, '[rad] commands stay this far inside travel', 0.0, 0.1,
                         True),
    'az_v_max_rad_s': (SLEW_RATE_RAD_S, '[rad/s] azimuth velocity limit (spec 3.2.7.1: '
                       '20 deg/min)', 1e-6, 1.0, True),
    'el_v_max_rad_s': (SLEW_RATE_RAD_S, '[rad/s] elevation velocity limit (spec 3.2.7.1)',
                       1e-6, 1.0, True),
    'az_a_max_rad_s2': (SLEW_ACCEL_RAD_S2, '[rad/s^2] azimuth acceleration limit (spec '
                        '3.2.7.1: 15 deg/min^2)', 1e-7, 1.0, True),
    'el_a_max_rad_s2': (SLEW_ACCEL_RAD_S2, '[rad/s^2] elevation acceleration limit (spec '
                        '3.2.7.1)', 1e-7, 1.0, True),
    'keyhole_fraction': (0.9, '[1] share of the rate/acceleration limits a followed track '
                         'may use; beyond it is the zenith keyhole', 0.1, 1.0, False),
    'plan_step_s': (5.0, '[s] plan grid step', 0.1, 60.0, False),
    'plan_horizon_s': (43200.0, '[s] longest track planned at once', 60.0, 604800.0, False),
    'rise_search_s': (86400.0, '[s] how far ahead to look for the source to rise', 0.0,
                      604800.0, False),
    'replan_tolerance_rad': (0.5 * _DEG, '[rad] a new source starts from the present command '
                             'if the encoders are within this of it', 0.0, 0.5, False),
    'on_source_tolerance_rad': (30.0 * _ARCSEC, '[rad] source_status on_source: both '
                                'encoders within this of the command (and the plan '
                                'tracking, both axes following)', 1e-6, 0.01, False),
    'sun_avoidance_deg': (0.0, '[deg] refuse a source or a slew within this angle of the '
                          'Sun, warn of a track that enters it; 0 = off (the VLA observes the '
                          'Sun)', 0.0, 45.0, False),
    'rate_hz': (20.0, '[Hz] pointing_command publication rate', 0.1, 200.0, True),
    'lookahead_s': (1.0, '[s] span of the look-ahead samples', 0.0, 60.0, False),
}
_CORE_FROM_NODE = ('dut1_s', 'pressure_hpa', 'temperature_c', 'relative_humidity',
                   'wavelength_um', 'az_min_rad', 'az_max_rad', 'el_min_rad', 'el_max_rad',
                   'limit_margin_rad', 'az_v_max_rad_s', 'el_v_max_rad_s', 'az_a_max_rad_s2',
                   'el_a_max_rad_s2', 'keyhole_fraction', 'plan_step_s', 'plan_horizon_s',
                   'rise_search_s', 'replan_tolerance_rad', 'on_source_tolerance_rad')


def tracker_params_from(values):
    """Build TrackerParams from a dict of this node's parameter values (degrees converted)."""
    kw = {k: float(values[k]) for k in _CORE_FROM_NODE}
    return TrackerParams(site_lat_rad=float(values['site_lat_deg']) * _DEG,
                         site_lon_rad=float(values['site_lon_deg']) * _DEG,
                         site_height_m=float(values['site_height_m']),
                         allow_over_the_top=bool(values['allow_over_the_top']),
                         allow_unwind=bool(values['allow_unwind']),
                         sun_avoidance_rad=float(values['sun_avoidance_deg']) * _DEG,
                         horizon_mask=HorizonMask.from_degrees(values['horizon_mask_deg']),
                         **kw)


def spec_from_msg(msg, t_now_s):
    """SourceSpec from a vla_interfaces/Source; the zero stamp (sec 0, nanosec 0) means the
    time of receipt. Any other stamp is a time, validated as one by the tracker: a negative
    one (an int32 seconds field that wrapped) or one more than a day away is refused, not
    taken as now."""
    st = msg.header.stamp
    zero = st.sec == 0 and st.nanosec == 0
    return SourceSpec(name=msg.name, frame=int(msg.frame), ha_rad=msg.ha_rad,
                      ra_rad=msg.ra_rad, dec_rad=msg.dec_rad, az_rad=msg.az_rad,
                      el_rad=msg.el_rad,
                      epoch_unix_s=t_now_s if zero else stamp_s(st),
                      duration_s=msg.duration_s)


def load_pointing_model(path):
    """The model of the file ``path`` ('' = none); ValueError names the parameter and why
    the file does not load."""
    if not path:
        return NO_MODEL
    try:
        return PointingModel.load(path)
    except OSError as exc:
        raise ValueError(f'pointing_model_file = {path!r}: {exc.strerror or exc}') from None
    except ValueError as exc:
        raise ValueError(f'pointing_model_file = {exc}') from None


def _stamp(t_s):
    sec = math.floor(t_s)
    return Time(sec=int(sec), nanosec=min(int(round((t_s - sec) * 1e9)), 999999999))


def status_to_msg(st):
    """SourceStatus message from a tracker TrackStatus."""
    m = SourceStatus()
    m.header.stamp = _stamp(st.stamp_unix_s)
    m.name = st.name
    m.accepted = bool(st.accepted)
    m.reason = st.reason
    m.state = int(st.state)
    m.az_wrap_turns = int(max(-128, min(127, st.az_wrap_turns)))
    m.over_the_top = bool(st.over_the_top)
    m.acquisition_time_s = float(st.acquisition_time_s)
    m.time_to_set_s = float(st.time_to_set_s)
    m.keyhole_start_s = float(st.keyhole_start_s)
    m.keyhole_end_s = float(st.keyhole_end_s)
    m.pointing_model = st.pointing_model
    m.pointing_terms = [n for n, _ in st.pointing_terms_rad]
    m.pointing_terms_rad = [float(v) for _, v in st.pointing_terms_rad]
    m.on_source = bool(st.on_source)
    return m


def sample_to_msg(s):
    """PointingSample message from a tracker PointingSample."""
    return PointingSample(stamp=_stamp(s.t_unix_s), az_rad=s.az_rad, el_rad=s.el_rad,
                          az_rate_rad_s=s.az_rate_rad_s, el_rate_rad_s=s.el_rate_rad_s,
                          az_accel_rad_s2=s.az_accel_rad_s2, el_accel_rad_s2=s.el_accel_rad_s2)


def pointing_command_msg(t_s, source_name, current, lookahead=()):
    """PointingCommand at ``t_s`` from tracker PointingSamples (the one in force, then
    the look-ahead): what the ephemeris publishes and the batch writes into its bag."""
    msg = PointingCommand()
    msg.header.stamp = _stamp(t_s)
    msg.source_name = source_name
    msg.current = sample_to_msg(current)
    msg.lookahead = [sample_to_msg(s) for s in lookahead]
    return msg


class EphemerisNode(Node):
    """The central computer's pointing for one antenna."""

    def __init__(self, **kwargs):
        super().__init__('ephemeris', **kwargs)
        for name, (default, desc, lo, hi, ro) in _FLOAT_PARAMS.items():
            self.declare_parameter(name, float(default), ParameterDescriptor(
                description=desc, read_only=ro, floating_point_range=[
                    FloatingPointRange(from_value=float(lo), to_value=float(hi))]))
        self.declare_parameter('lookahead_n', 5, ParameterDescriptor(
            description='[1] number of look-ahead samples per command',
            integer_range=[IntegerRange(from_value=0, to_value=100)]))
        self.declare_parameter('allow_over_the_top', True, ParameterDescriptor(
            description='[bool] use elevations beyond 90 deg (travel to el_max_rad)'))
        self.declare_parameter('allow_unwind', True, ParameterDescriptor(
            description='[bool] unwind the cable wrap (360 deg slew) when a track needs it'))
        # [0, 0], not []: ROS takes an empty list for a byte array
        self.declare_parameter('horizon_mask_deg', [0.0, 0.0], ParameterDescriptor(
            description='[deg] horizon mask: az, el pairs at increasing az in [0, 360), '
                        'linear between them; a source is up only above it, a fixed '
                        'position below it is refused; [0, 0] = none'))
        self.declare_parameter('pointing_model_file', '', ParameterDescriptor(
            description="[path] pointing model (YAML: version, terms_arcsec); '' = none. "
                        'Set it, or call reload_pointing_model, to load it at run time'))
        # a model that does not load stops the start: pointing without it would be off by
        # the model's terms while looking right
        model = load_pointing_model(self.get_parameter('pointing_model_file').value)
        self.tracker = Tracker(tracker_params_from(self._values()), model)
        if not model.empty:
            self.get_logger().info(f'pointing model {model.describe()}')
        # Planning takes about a third of a second of CPU: sources from the topic are
        # planned on a worker thread, newest first (a source superseded before its turn is
        # dropped, and said so), so a burst never stalls the 20 Hz pointing stream; the
        # service plans in its callback, since its caller waits for the answer.
        self._plan_lock = threading.Lock()        # one set_source at a time
        self._pending_lock = threading.Lock()
        self._pending = None                      # newest Source not yet planned
        self._planner_busy = False
        self._planner = ThreadPoolExecutor(max_workers=1,
                                           thread_name_prefix='ephemeris_planner')
        self.add_on_set_parameters_callback(self._on_set)
        self._sensed = None           # (stamp s, az, el, az rate, el rate) read-back
        self._local_authority = False  # the supervisor says the local unit holds command
        self._following = (False, False)  # (az, el) in remote position, remote authority
        self._restart_axes = (False, False)   # axes that began to follow, not yet re-planned
        self._hold = (None, None)     # (az, el) [rad] streamed at rest until that re-plan
        self._plan_latency_s = 0.0    # [s] of this node's clock the last plan took
        self._last_state = None
        self._watch = OnSourceWatch(self.tracker.params.on_source_tolerance_rad)
        self.cmd_pub = self.create_publisher(PointingCommand, 'pointing_command', qos.COMMAND)
        self.status_pub = self.create_publisher(SourceStatus, 'source_status', qos.LATCHED)
        self.rejected_pub = self.create_publisher(SourceStatus, 'source_rejected', qos.COMMAND)
        self._clips_reported = 0
        self.create_subscription(Source, 'source', self._on_source, qos.COMMAND)
        # The present position only matters when a slew is planned: the supervisor's
        # latched antenna_status carries it (1 Hz and on change), not every sensor sample.
        self.create_subscription(AntennaStatus, 'antenna_status', self._on_antenna,
                                 qos.LATCHED)
        self.create_service(SetSource, 'set_source', self._on_set_source)
        self.create_service(Trigger, 'reload_pointing_model', self._on_reload_model)
        period = 1.0 / self.get_parameter('rate_hz').value
        # ticks on the steady clock live (interval_clock), each commanding for the ROS time
        # now: a step of the system clock back stalled a ROS-clock timer for its length
        self.timer = self.create_timer(period, self._on_timer, clock=interval_clock(self))
        # the first (idle) status at the first time there is: in sim time before the first
        # /clock it was stamped 0
        self._first_status = True
        self._publish_first_status()

    # -- parameters
    def _values(self, overrides=None):
        names = list(_FLOAT_PARAMS) + ['lookahead_n', 'allow_over_the_top', 'allow_unwind',
                                       'horizon_mask_deg']
        vals = {n: self.get_parameter(n).value for n in names}
        vals.update(overrides or {})
        return vals

    def _on_set(self, params):
        over = {p.name: p.value for p in params}
        model = None
        try:
            new = tracker_params_from(self._values(over))
            if 'pointing_model_file' in over:
                model = load_pointing_model(over['pointing_model_file'])
        except (ValueError, TypeError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.tracker.update_params(new)   # applies to the next source
        self._watch.tolerance_rad = new.on_source_tolerance_rad    # to the next reading
        if model is not None:
            self._apply_model(model)
        return SetParametersResult(successful=True)

    def _apply_model(self, model):
        t = self._now_s()
        with self._plan_lock:
            self.tracker.set_pointing_model(model, t)
            self._watch.reset()       # the commands step by the model's change: judge again
            st = self.tracker.status(t)
        self.get_logger().info(f'pointing model now {model.describe()}')
        self._publish_status(st)

    def _on_reload_model(self, request, response):
        path = self.get_parameter('pointing_model_file').value
        try:
            model = load_pointing_model(path)
        except ValueError as exc:
            response.success, response.message = False, f'model unchanged: {exc}'
            self.get_logger().error(f'reload_pointing_model: {response.message}')
            return response
        self._apply_model(model)
        response.success, response.message = True, model.describe()
        return response

    # -- inputs
    def _now_s(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_antenna(self, msg):
        local = msg.authority == AntennaStatus.AUTHORITY_LOCAL
        if local != self._local_authority:
            self._local_authority = local
            if local:
                self.get_logger().warning(
                    'the local control unit holds command authority: the antenna does not '
                    'follow this pointing stream until it releases it')
            else:
                self.get_logger().info('command authority back with the central computer')
        t = stamp_s(msg.position_stamp)
        vals = (msg.az_position_rad, msg.el_position_rad, msg.az_rate_rad_s, msg.el_rate_rad_s)
        if t > 0.0 and all(map(math.isfinite, vals)):
            self._sensed = (t,) + vals
        following = tuple(not local and mode == AxisStatus.MODE_REMOTE_POSITION
                          for mode in (msg.az_mode, msg.el_mode))
        newly = tuple(now and not before for now, before in zip(following, self._following))
        self._following = following
        # (an axis that begins to follow is re-planned first: the next read-back judges)
        judged = t > 0.0 and not any(newly)
        if judged and self._observe(t, msg.az_position_rad, msg.el_position_rad, following):
            self._publish_status(self.tracker.status(self._now_s()))
        if any(newly):
            # merged while waiting, as sources are: a flapping mode queues one re-plan
            lim = travel_limits(self.tracker.params)
            at = (msg.az_position_rad, msg.el_position_rad)
            with self._pending_lock:
                queued = any(self._restart_axes)
                self._restart_axes = tuple(a or b for a, b in zip(self._restart_axes, newly))
                # until its re-plan an axis is held where it stands (inside the travel the
                # commands keep), not sent after the old plan
                self._hold = tuple(
                    min(max(x, lim.travel(i)[0]), lim.travel(i)[1])
                    if n and math.isfinite(x) else h
                    for i, (n, h, x) in enumerate(zip(newly, self._hold, at)))
            if not queued:
                self._planner.submit(self._restart)

    def _observe(self, t_s, az_rad, el_rad, following):
        """Judge the read-back stamped ``t_s`` against the command then (OnSourceWatch);
        return True if on_source changed."""
        key = self.tracker.plan_key
        c = self.tracker.command(t_s) if key is not None else None
        command = (c.az_rad, c.el_rad) if c is not None else (math.nan, math.nan)
        return self._watch.observe(key, key is not None and self.tracker.planned_on_source(t_s),
                                   all(following), command, (az_rad, el_rad))

    def _status_msg(self, st):
        """SourceStatus of ``st`` with the measured on_source of the plan in force."""
        return status_to_msg(replace(st, on_source=st.state in ON_SOURCE_STATES
                                     and self._watch.on_source(self.tracker.plan_key)))

    def _restart(self):
        """Worker thread: re-plan the source in force for the axes that began to follow
        the stream, from where they stand (``Tracker.restart``).

        From the switch until this re-plan is in force the timer streams those axes at
        rest where they stood (``hold_axes``), and the re-plan starts from there, at rest,
        a moment ahead of now (``RESTART_LATENCY_*``: the time the last plan took), so it
        is in force before the axes set out on it; one that came in force later is
        planned again, further ahead. Started at the switch instead, the axes chased a
        plan already under way at the shaper's own acceleration and could not catch it
        before it braked (the demo: 224-855 arcsec behind at the planned acquisition,
        on source 6-13 s after the plan said tracking; now within the next read-back).
        The cost is the wait: a source moving fast in azimuth is acquired later by about
        twice that (sim time multiplies it by the real-time factor).
        """
        with self._pending_lock:
            newly, self._restart_axes = self._restart_axes, (False, False)
            hold = self._hold
        axes = ' and '.join(a for a, n in zip(('az', 'el'), newly) if n)
        try:
            with self._plan_lock:     # now and the position once the lock is held
                t = self._now_s()
                position, sensed = self._position(t), self._sensed
                if position is None:
                    if self.tracker.source_name:
                        self.get_logger().warning(
                            f'{axes} began to follow the pointing stream, but the antenna '
                            f'position is unknown: {self.tracker.source_name!r} not '
                            're-planned')
                    return
                # Ahead only while no other axis follows the old plan: a new plan starting
                # ahead commands its start (at rest) until then, which would stop that axis.
                others = any(f and not n for f, n in zip(self._following, newly))
                accepted = None
                for tries in range(1, RESTART_TRIES + 1):
                    lead = 0.0 if others else min(max(
                        RESTART_LATENCY_FACTOR * self._plan_latency_s, RESTART_LATENCY_MIN_S),
                        RESTART_LATENCY_MAX_S)
                    t_start = t + lead
                    # a held axis starts at rest where it is held; the others from where
                    # they will be at the start
                    moved = self._position(t_start) or position
                    start = [(h, 0.0) if n and h is not None else (x, w)
                             for n, h, x, w in zip(newly, hold, moved, sensed[3:])]
                    st = self.tracker.restart(t_start, start[0][0], start[1][0],
                                              start[0][1], start[1][1], newly)
                    now = self._now_s()
                    self._plan_latency_s = now - t
                    if st is not None and st.accepted:
                        accepted = st
                    if st is None or not st.accepted or now <= t_start or not lead:
                        break
                    t = now           # in force after its start: plan again, further ahead
                how = (f'{tries} plans, ' if tries > 1 else '') + (
                    f'setting out {t_start - now:+.2f} s from now')
                if accepted is not None:    # a plan is in force: its status now
                    st = self.tracker.status(self._now_s())
        except Exception as exc:    # the worker never dies silently
            self.get_logger().error(f're-planning for {axes} failed: {exc}')
            return
        finally:
            with self._pending_lock:     # released, unless a later switch queued another
                self._hold = tuple(None if n and not q else h for n, q, h in zip(
                    newly, self._restart_axes, self._hold))
        if st is None:
            return
        if st.accepted:
            self.get_logger().info(f'{axes} began to follow the pointing stream: {st.name!r} '
                                   f're-planned from where the antenna stands ({how}; '
                                   f'{st.reason})')
            self._publish_status(st)
            self._last_state = st.state
        else:
            self.get_logger().warning(f'{axes} began to follow the pointing stream; '
                                      f'{st.name!r} not re-planned ({st.reason}): the track '
                                      'goes on as planned')

    def _position(self, t_s):
        """Present (az, el) [rad] from the read-back, extrapolated at its rate, or None."""
        if self._sensed is None:
            return None
        t0, az, el, az_rate, el_rate = self._sensed
        age = t_s - t0
        if not -1.0 <= age <= POSITION_MAX_AGE_S:
            return None
        return az + az_rate * age, el + el_rate * age

    def _handle(self, msg):
        t = self._now_s()
        try:
            spec = spec_from_msg(msg, t)
            if t <= 0.0:
                return replace(self.tracker.status(t), name=shown_name(spec.name),
                               accepted=False, reason='clock not started (use_sim_time '
                               'without /clock yet)')
            position = self._position(t)
            if position is None:
                cmd = self.tracker.command(t)
                if cmd is None:
                    st = self.tracker.status(t)
                    st = replace(st, name=shown_name(spec.name), accepted=False,
                                 reason=NO_POSITION_REASON)
                    return st
                az, el = cmd.az_rad, cmd.el_rad
            else:
                az, el = position
            with self._plan_lock:
                t_plan = self._now_s()
                st = self.tracker.set_source(spec, t, az, el)
                self._plan_latency_s = self._now_s() - t_plan
        except Exception as exc:   # a callback never crashes the executor
            st = replace(self.tracker.status(t), name=shown_name(getattr(msg, 'name', '')),
                         accepted=False, reason=f'internal error: {exc}')
        if st.accepted:
            self.get_logger().info(f'source {st.name!r} accepted: {st.reason}')
            self._publish_status(st)
            self._last_state = st.state
        else:
            self.get_logger().warning(f'source {st.name!r} rejected: {st.reason}')
            self.rejected_pub.publish(self._status_msg(st))
        return st

    def _on_source(self, msg):
        with self._pending_lock:
            dropped, self._pending = self._pending, msg
            start = not self._planner_busy
            self._planner_busy = True
        if dropped is not None:
            self.get_logger().warning(f'source {dropped.name!r} superseded by {msg.name!r} '
                                      'before it was planned: ignored')
        if start:
            self._planner.submit(self._plan_pending)

    def _plan_pending(self):
        """Worker thread: plan the newest pending source until none is left."""
        while True:
            with self._pending_lock:
                msg, self._pending = self._pending, None
                if msg is None:
                    self._planner_busy = False
                    return
            try:
                self._handle(msg)
            except Exception as exc:    # the worker never dies silently
                self.get_logger().error(f'planning {msg.name!r} failed: {exc}')

    def destroy_node(self):
        """Stop the planner (a plan in progress finishes) and destroy the node."""
        self._planner.shutdown(wait=True, cancel_futures=True)
        return super().destroy_node()

    def _on_set_source(self, request, response):
        st = self._handle(request.source)
        response.success = bool(st.accepted)
        response.message = st.reason
        response.status = self._status_msg(st)
        return response

    # -- the 20 Hz loop
    def _publish_first_status(self):
        t = self._now_s()
        if self._first_status and t > 0.0:
            self._publish_status(self.tracker.status(t))

    def _publish_status(self, st):
        """source_status of the TrackStatus ``st`` (latched)."""
        self._first_status = False
        self.status_pub.publish(self._status_msg(st))

    def _on_timer(self):
        t = self._now_s()
        if t <= 0.0:      # sim time not started yet
            return
        self._publish_first_status()
        try:
            n = self.get_parameter('lookahead_n').value
            span = self.get_parameter('lookahead_s').value
            # the hold first: the worker installs a re-plan before it releases the hold,
            # so a released hold always goes with the new plan
            hold = self._hold
            cur, ahead = self.tracker.command_and_lookahead(t, span, n)
            if cur is None:
                return
            if hold != (None, None):
                cur, ahead = hold_axes(cur, hold), [hold_axes(s, hold) for s in ahead]
            self.cmd_pub.publish(pointing_command_msg(t, self.tracker.source_name, cur, ahead))
            if self.tracker.limit_clips > self._clips_reported:
                self.get_logger().error(
                    f'{self.tracker.limit_clips - self._clips_reported} command samples '
                    'outside travel clipped (the plan left travel: a planner fault)')
                self._clips_reported = self.tracker.limit_clips
            st = self.tracker.status(t)
            if st.state != self._last_state:
                self._last_state = st.state
                self._publish_status(st)
        except Exception as exc:   # never crash the executor; keep the last command stream
            self.get_logger().error(f'command cycle failed: {exc}', throttle_duration_sec=5.0)


def main(args=None):
    """Run the ephemeris node (Jazzy idiom)."""
    return run_node(EphemerisNode, args)


if __name__ == '__main__':
    main()
