"""Batch simulation: the graph's pure cores in one loop, without ROS, much faster than real time.

The loop wires the same objects the nodes wrap, in the order the node graph runs them:

    ephemeris Tracker --(pointing_hz)--> AxisServo (rate_hz, per axis: the servo node's
        core: command checks, CommandReference, the digital position loop AxisLoop)
        --> drive input (rate command, current feedforward)
        --> AntennaPlant.exchange(1/rate_hz) (the drive's analog rate loop at every internal
        step) --> AxisSensorReading --> AxisServo

so an hour of tracking, a Monte Carlo study or a regression of the closed loop runs the code
that runs on the antenna. The supervisor core (``Supervisor``: the mode machine, the
interlocks, the drive enable) judges every sensor sample as the supervisor node does; it
is asked for ``BatchConfig.mode`` (remote position by default) by the central computer as
soon as both axes stand by (no start-up hold), its word reaches the servos when it changes
and once a second (antenna_status), and its drive enable reaches the plant's interlock
chain through the plant node's ``DriveGuard``. Fault scenarios (scenario.py) run the same
cores through ``harness.AntennaCores``, which can also kill, freeze and cut them.

Speed (bench/bench_batch.py): the plant's internal steps run in its compiled kernel
(vla_plant.kernel, numba), the same one the plant node runs; one loop sample costs one
kernel call, ``AntennaPlant.exchange`` (hold both drive inputs, step, read both axes'
sensors: the numbers of set_drive + step + sensors); the 20 Hz command stream is evaluated
once up front by ``Tracker.samples`` (the vectorised form of ``Tracker.command``, equal to
it value for value). :func:`run_many` runs many antennas or Monte Carlo seeds in lockstep
with one ``PlantBank.exchange`` kernel call per loop sample for all plants and one
tracker plan per distinct source, start and offset.
"""

import math
from dataclasses import dataclass, field, replace
from typing import Dict, List, Optional, Sequence

import numpy as np

from vla_ephemeris.pointing_model import NO_MODEL, PointingModel
from vla_ephemeris.sky_track import SkyTrack
from vla_ephemeris.source import FRAME_AZEL, SourceSpec
from vla_ephemeris.tracker import OnSourceWatch, STATE_TRACKING, Tracker, TrackerParams
from vla_plant.kernel import R_ANGLE, R_BRAKE, R_CUR0, R_CUR1, R_LIMITED, R_LOW0, R_LOW1, \
    R_OVL0, R_OVL1, R_POWER, R_STOW, R_TACH, R_UP0, R_UP1
from vla_plant.drive_guard import DriveGuard
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant, PlantBank
from vla_servo.axis_loop import MODE_REMOTE_POSITION, MODE_STANDBY, AxisLoopParams
from vla_servo.axis_servo import AxisServo
from vla_servo.modes import AXIS_BOTH, REQUESTER_REMOTE, ModeParams
from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor

AXES = ('az', 'el')


@dataclass(frozen=True)
class BatchConfig:
    """What to simulate.

    Attributes
    ----------
    source : SourceSpec
        The source to track (any frame the ephemeris accepts).
    start_unix_s : float
        [s] UTC time of the first sample (the ephemeris' clock).
    duration_s : float
        [s] simulated time.
    rate_hz : float
        [Hz] position-loop / sensor rate (the plant publishes sensors at this rate).
    pointing_hz : float
        [Hz] rate of the ephemeris command stream.
    seed : int
        Seed of the plant's wind and sensor noise.
    plant : PlantParams
        Plant model (fidelity, wind preset, ...).
    loops : dict
        Per-axis AxisLoopParams; nominal ``AxisLoopParams.for_axis`` when absent.
    start_offset_rad : tuple
        (az, el) [rad] initial antenna position minus the source's sky position at the
        start (the antenna starts at rest there and acquires the moving source).
    mode : int
        Mode the central computer asks of both axes (remote position or standby).
    record_every : int
        Keep every n-th loop sample in the result.
    """

    source: SourceSpec
    start_unix_s: float
    duration_s: float
    rate_hz: float = 50.0
    pointing_hz: float = 20.0
    seed: int = 0
    plant: PlantParams = field(default_factory=PlantParams)
    loops: Dict[str, AxisLoopParams] = field(default_factory=dict)
    start_offset_rad: tuple = (0.0, 0.0)
    mode: int = MODE_REMOTE_POSITION
    record_every: int = 1

    def __post_init__(self):
        """Refuse rates and durations that make no loop."""
        for name in ('duration_s', 'rate_hz', 'pointing_hz'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'{name} = {value!r} must be finite and > 0')
        if self.pointing_hz > self.rate_hz:
            raise ValueError(f'pointing_hz = {self.pointing_hz} must not exceed rate_hz = '
                             f'{self.rate_hz}')
        if self.record_every < 1:
            raise ValueError(f'record_every = {self.record_every} must be >= 1')
        if self.mode not in (MODE_REMOTE_POSITION, MODE_STANDBY):
            raise ValueError(f'mode = {self.mode} must be remote position ({MODE_REMOTE_POSITION})'
                             f' or standby ({MODE_STANDBY}): the batch has no local unit')


@dataclass
class BatchResult:
    """Recorded series (every ``record_every``-th loop sample); angles in rad, SI units."""

    t_s: np.ndarray
    command_rad: Dict[str, np.ndarray]
    encoder_rad: Dict[str, np.ndarray]
    boresight_rad: Dict[str, np.ndarray]
    servo_error_rad: Dict[str, np.ndarray]
    true_error_rad: Dict[str, np.ndarray]
    motor_current_a: Dict[str, np.ndarray]
    wind_torque_n_m: Dict[str, np.ndarray]
    acquired_s: Optional[float]

    def stats_arcsec(self, after_s: float = 0.0) -> Dict[str, Dict[str, float]]:
        """Return mean, rms, 3-sigma and max |.| of the true and servo errors [arcsec]."""
        keep = self.t_s >= after_s
        out = {}
        for kind, series in (('true', self.true_error_rad), ('servo', self.servo_error_rad)):
            for axis in AXES:
                e = np.degrees(series[axis][keep]) * 3600.0
                out[f'{axis}_{kind}'] = {
                    'mean': float(np.mean(e)), 'rms': float(np.sqrt(np.mean(e ** 2))),
                    'three_sigma': float(3.0 * np.std(e)), 'max': float(np.max(np.abs(e)))}
        return out


def source_position(source: SourceSpec, t_unix_s: float, params: TrackerParams):
    """Return the sky (az, el) [rad] of ``source`` at ``t_unix_s``, az in (-pi, pi]."""
    if source.frame == FRAME_AZEL:
        return source.az_rad, source.el_rad
    state = SkyTrack(source, params, t_unix_s, 1.0).azel(t_unix_s)
    az = float(np.atleast_1d(state.az_rad)[0])
    return math.atan2(math.sin(az), math.cos(az)), float(np.atleast_1d(state.el_rad)[0])


@dataclass
class _Stream:
    """The ephemeris side of a run: start position, command samples, acquisition time."""

    az0_rad: float
    el0_rad: float
    commands: list              # PointingSample j, valid from t = j / pointing_hz
    acquired_s: Optional[float]
    statuses: list = field(default_factory=list)   # TrackStatus at the start, on source
    deliver: Dict[int, int] = field(default_factory=dict)   # loop sample k -> command j
    on_source_tolerance_rad: float = TrackerParams().on_source_tolerance_rad
    # read-back sample k -> (the plan on source then, the command then: PointingSample)
    read_backs: Dict[int, tuple] = field(default_factory=dict)


def delivery_samples(n_steps: int, rate_hz: float, pointing_hz: float) -> Dict[int, int]:
    """Loop sample k -> the index j of the pointing command it takes first: command j
    is stamped j / pointing_hz (the ephemeris' own 20 Hz timer) and reaches the servos at
    the first loop sample at or after it (every 2nd or 3rd 50 Hz sample, as live)."""
    out = {}
    j = 0
    while True:
        k = math.ceil(j * rate_hz / pointing_hz - 1e-9)
        if k >= n_steps:
            return out
        out[k] = j
        j += 1


def _command_stream(config: BatchConfig, tracker_params: Optional[TrackerParams],
                    n_steps: int, pointing_model: PointingModel = NO_MODEL) -> _Stream:
    """Plan the track and evaluate the whole 20 Hz command stream in one call."""
    tracker = Tracker(tracker_params or TrackerParams(), pointing_model)
    az0, el0 = source_position(config.source, config.start_unix_s, tracker.params)
    az0 += config.start_offset_rad[0]
    el0 += config.start_offset_rad[1]
    status = tracker.set_source(config.source, config.start_unix_s, az0, el0)
    if not status.accepted:
        raise ValueError(f'source {config.source.name!r} rejected: {status.reason}')
    # the ephemeris' command times j / pointing_hz, delivered at the samples after them
    deliver = delivery_samples(n_steps, config.rate_hz, config.pointing_hz)
    ks = sorted(deliver)
    t_unix = [config.start_unix_s + deliver[k] / config.pointing_hz for k in ks]
    commands = tracker.samples(np.array(t_unix)) if t_unix else []
    # acquisition: the first pointing sample the tracker reports TRACKING. No sample before
    # the tracker's planned acquisition (both axes on the first followed segment) can be,
    # so the search starts one sample before it instead of polling from the start.
    acquired_s = None
    hint = tracker.status(config.start_unix_s).acquisition_time_s
    j0 = 0
    if math.isfinite(hint):
        j0 = max(0, int(hint * config.pointing_hz) - 1)
    statuses = [status]
    for j in range(j0, len(t_unix)):
        st = tracker.status(t_unix[j])
        if st.state == STATE_TRACKING:
            acquired_s = deliver[ks[j]] / config.pointing_hz
            statuses.append(st)
            break
    # what the ephemeris judges on_source against at each once-a-second read-back: the
    # plan's state (keyholes, unwinds and the end of the track are off source whatever the
    # encoders say) and the command at the read-back's stamp
    reads = list(range(0, n_steps, read_back_every(config)))
    t_reads = [config.start_unix_s + k / config.rate_hz for k in reads]
    read_backs = {k: (tracker.planned_on_source(t), c) for k, t, c in zip(
        reads, t_reads, tracker.samples(np.array(t_reads)) if reads else [])}
    return _Stream(az0, el0, commands, acquired_s, statuses, deliver,
                   tracker.params.on_source_tolerance_rad, read_backs)


def read_back_every(config: BatchConfig) -> int:
    """Loop samples between the supervisor's word to the servos and its read-back to the
    ephemeris (antenna_status: once a second)."""
    return max(1, int(round(config.rate_hz)))


class _Run:
    """One antenna of a batch: plant, supervisor, axis servos, the recording."""

    def __init__(self, config: BatchConfig, stream: _Stream, bag=None):
        self.config = config
        self.stream = stream
        self.bag = bag                  # a vla_bringup.batch_bag.BatchBag, or None
        self.plant = AntennaPlant(config.plant, seed=config.seed, az0_rad=stream.az0_rad,
                                  el0_rad=stream.el0_rad)
        self.supervisor = Supervisor(ModeParams(startup_hold_s=0.0), SERVO_TIMEOUT_S, 0.0)
        self.guard = DriveGuard()
        self.servos = {a: AxisServo(config.loops.get(a) or AxisLoopParams.for_axis(a),
                                    axis=a) for a in AXES}
        self.rows: List[tuple] = []
        self.tick = self._make_tick()

    def _make_tick(self):
        """The loop body of sample k, as a closure over locals.

        ``tick(k, readings)`` takes both axes' sensor readings at sample k (plant
        ``readings()`` rows), runs the supervisor core on them, then both AxisServo cores
        (the servo nodes' code), applies the drive's watchdogs, records, and returns the
        two drive inputs for ``AntennaPlant.exchange``.
        """
        config = self.config
        dt_s = 1.0 / config.rate_hz
        deliver = self.stream.deliver
        pointing_hz = config.pointing_hz
        record_every = config.record_every
        mode = config.mode
        commands = self.stream.commands
        truth = self.plant.truth_values
        servo_az, servo_el = self.servos['az'], self.servos['el']
        sup, guard, plant = self.supervisor, self.guard, self.plant
        machine = sup.machine
        sup_sample, sup_tick = sup.sample, sup.tick
        # the supervisor's word (antenna_status: on a change and once a second)
        word_every = read_back_every(config)
        words = (servo_az.set_mode, servo_el.set_mode)
        asked = [False]
        point_az, point_el = servo_az.pointing, servo_el.pointing
        step_az, step_el = servo_az.step, servo_el.step
        append = self.rows.append
        i_angle, i_tach, i_cur0, i_cur1, i_limited = R_ANGLE, R_TACH, R_CUR0, R_CUR1, R_LIMITED
        i_up0, i_up1, i_low0, i_low1 = R_UP0, R_UP1, R_LOW0, R_LOW1
        i_power, i_brake, i_stow, i_ovl0, i_ovl1 = R_POWER, R_BRAKE, R_STOW, R_OVL0, R_OVL1
        bag = self.bag
        pending = list(self.stream.statuses)      # source statuses still to write
        # on_source as the ephemeris measures it (OnSourceWatch), at the supervisor's
        # once-a-second read-back: the encoders against the command at its stamp
        watch = OnSourceWatch(self.stream.on_source_tolerance_rad)
        read_backs = self.stream.read_backs
        written = [None]

        def judge(a, s, t_s):
            brake = s[i_brake] != 0.0
            return sup_sample(a, t_s, t_s, t_s - dt_s, s[i_tach], (s[i_cur0], s[i_cur1]),
                              (s[i_ovl0] != 0.0, s[i_ovl1] != 0.0),
                              (s[i_up0] != 0.0, s[i_up1] != 0.0),
                              (s[i_low0] != 0.0, s[i_low1] != 0.0), s[i_stow] != 0.0,
                              s[i_angle], s[i_power] != 0.0, (brake, brake))

        def axis(s, step, t_s):
            enc = s[i_angle]
            cur = (s[i_cur0], s[i_cur1])
            r = step(t_s, t_s, enc, s[i_tach], s[i_up0] != 0.0 or s[i_up1] != 0.0,
                     s[i_low0] != 0.0 or s[i_low1] != 0.0, s[i_limited] != 0.0, cur,
                     s[i_power] != 0.0 and s[i_brake] == 0.0)
            out = r.loop
            return ((out.power_on, out.brakes_released, out.rate_command_rad_s,
                     out.current_feedforward_a),
                    (r.reference_rad, enc, out.error_rad, cur[0] + cur[1]), r)

        def tick(k, readings):
            t_s = k * dt_s
            changed = judge('az', readings[0], t_s)
            changed |= judge('el', readings[1], t_s)
            changed |= sup_tick(t_s)
            if not asked[0] and machine.mode('az') == machine.mode('el') == MODE_STANDBY:
                if mode != MODE_STANDBY:
                    machine.request_mode(AXIS_BOTH, mode, REQUESTER_REMOTE, t_s)
                asked[0] = changed = True
            guard.enable(t_s, *sup.drive_enable())
            if changed or k % word_every == 0:
                words[0](machine.mode('az'), machine.override('az'), t_s)
                words[1](machine.mode('el'), machine.override('el'), t_s)
            j = deliver.get(k)
            if j is not None:
                cmd = commands[j]
                t_cmd = j / pointing_hz          # the command's own stamp
                point_az(t_cmd, cmd.az_rad, cmd.az_rate_rad_s, cmd.az_accel_rad_s2)
                point_el(t_cmd, cmd.el_rad, cmd.el_rate_rad_s, cmd.el_accel_rad_s2)
                if bag is not None:
                    bag.pointing(config.start_unix_s + t_cmd, config.source.name, cmd)
            guard.published(round(t_s * 1e9))    # the sample both servos answer
            drive_az, rec_az, r_az = axis(readings[0], step_az, t_s)
            drive_el, rec_el, r_el = axis(readings[1], step_el, t_s)
            guard.command('az', t_s)
            guard.command('el', t_s)
            guard.apply(plant, t_s)
            if k % record_every == 0:
                tv = truth()
                append((t_s, tv[3], tv[4], tv[9], tv[10]) + rec_az + rec_el)
            if bag is not None:
                bag.sample(t_s, readings, (r_az, r_el), (servo_az, servo_el),
                           plant.truth())
                while pending and pending[0].stamp_unix_s <= config.start_unix_s + t_s:
                    written[0] = pending.pop(0)
                    bag.source_status(written[0])
                read_back = read_backs.get(k)
                if read_back is not None:
                    planned, c = read_back
                    following = (machine.mode('az') == machine.mode('el')
                                 == MODE_REMOTE_POSITION)
                    if watch.observe(self.stream, planned, following, (c.az_rad, c.el_rad),
                                     (readings[0][i_angle], readings[1][i_angle])):
                        written[0] = replace(written[0].moved_to(config.start_unix_s + t_s),
                                             on_source=watch.on_source(self.stream))
                        bag.source_status(written[0])
            return drive_az, drive_el

        return tick

    def result(self) -> BatchResult:
        """The recorded series."""
        cols = np.array(self.rows, dtype=float).reshape(-1, 13).T
        t = cols[0]
        out = {name: {} for name in ('command', 'encoder', 'boresight', 'servo_error',
                                     'true_error', 'current', 'wind')}
        for i, a in enumerate(AXES):
            cmd, enc, err, cur = cols[5 + 4 * i:9 + 4 * i]
            out['command'][a] = cmd
            out['encoder'][a] = enc
            out['boresight'][a] = cols[1 + i]
            out['servo_error'][a] = err
            out['true_error'][a] = cmd - cols[1 + i]
            out['current'][a] = cur
            out['wind'][a] = cols[3 + i]
        return BatchResult(t, out['command'], out['encoder'], out['boresight'],
                           out['servo_error'], out['true_error'], out['current'],
                           out['wind'], self.stream.acquired_s)


def _loop_shape(config: BatchConfig):
    dt_s = 1.0 / config.rate_hz
    n_steps = int(round(config.duration_s * config.rate_hz))
    return dt_s, n_steps


def run_tracking(config: BatchConfig, tracker_params: Optional[TrackerParams] = None,
                 pointing_model: PointingModel = NO_MODEL, bag_path=None,
                 namespace: str = '/ea01') -> BatchResult:
    """Simulate the closed loop tracking ``config.source``; return the recorded series.

    ``pointing_model``: the ephemeris' pointing model (vla_ephemeris.pointing_model).
    ``bag_path``: also write the run as the live graph's bag, in ``namespace``
    (vla_bringup.batch_bag; the path must not exist).

    Raises
    ------
    ValueError
        If the ephemeris rejects the source (its reason is the message).
    """
    dt_s, n_steps = _loop_shape(config)
    stream = _command_stream(config, tracker_params, n_steps, pointing_model)
    bag = None
    if bag_path is not None:
        from vla_bringup.batch_bag import BatchBag     # rclpy messages: only for a bag
        bag = BatchBag(bag_path, namespace, config.start_unix_s)
    run = _Run(config, stream, bag)
    tick = run.tick
    exchange = run.plant.exchange
    readings = run.plant.readings()
    try:
        for k in range(n_steps):
            drive_az, drive_el = tick(k, readings)
            readings = exchange(dt_s, drive_az, drive_el)
    finally:
        if bag is not None:
            bag.close()
    return run.result()


def run_many(configs: Sequence[BatchConfig], tracker_params: Optional[TrackerParams] = None,
             parallel: bool = False, pointing_model: PointingModel = NO_MODEL
             ) -> List[BatchResult]:
    """Simulate many antennas or Monte Carlo runs in lockstep; results as ``run_tracking``.

    Every run has its own plant, loops and references, exactly as in
    :func:`run_tracking` (the same seeds give the same results); the plants are advanced
    together by one ``PlantBank`` kernel call per loop sample (``parallel``: numba threads
    over the antennas), and runs with the same source, start time and start offset share
    one tracker plan and command stream.

    Raises
    ------
    ValueError
        If the configs differ in ``rate_hz``, ``duration_s`` or the plant's ``step_s`` (the
        lockstep needs one loop), or the ephemeris rejects a source.
    """
    configs = list(configs)
    if not configs:
        return []
    shape = _loop_shape(configs[0])
    h = configs[0].plant.step_s
    for c in configs[1:]:
        if c.rate_hz != configs[0].rate_hz or _loop_shape(c)[1] != shape[1] or \
                c.plant.step_s != h:
            raise ValueError('run_many needs one rate_hz, duration_s and plant step_s '
                             'for all configs')
    dt_s, n_steps = shape
    streams: Dict[tuple, _Stream] = {}
    runs = []
    for c in configs:
        key = (c.source, c.start_unix_s, tuple(c.start_offset_rad), c.pointing_hz)
        if key not in streams:
            streams[key] = _command_stream(c, tracker_params, n_steps, pointing_model)
        runs.append(_Run(c, streams[key]))
    bank = PlantBank([r.plant for r in runs], parallel=parallel)
    ticks = [r.tick for r in runs]
    exchange = bank.exchange
    readings = bank.readings().tolist()
    for k in range(n_steps):
        drives = [tick(k, s) for tick, s in zip(ticks, readings)]
        readings = exchange(dt_s, drives).tolist()
    return [r.result() for r in runs]


def parse_args(argv=None):
    """The batch's command line (``python -m vla_bringup.batch``)."""
    import argparse
    from vla_plant.params import FIDELITIES, WIND_PRESETS
    from vla_servo.axis_loop import CONTROLLERS
    parser = argparse.ArgumentParser(
        prog='vla_bringup.batch', description='Track an hour-angle/declination source '
        'with the graph\'s cores, without ROS; print the true boresight error per axis.')
    parser.add_argument('--fidelity', choices=FIDELITIES, default='flexible')
    parser.add_argument('--wind', choices=[w for w in WIND_PRESETS if w != 'custom'],
                        default='worst_case')
    parser.add_argument('--controller', choices=CONTROLLERS, default='memo',
                        help='the servos\' position law')
    parser.add_argument('--duration-s', type=float, default=600.0)
    parser.add_argument('--seed', type=int, default=1, help='wind and sensor noise')
    parser.add_argument('--ha-h', type=float, default=-1.9,
                        help='hour angle at the start [h], positive west')
    parser.add_argument('--dec-deg', type=float, default=20.0, help='declination [deg]')
    parser.add_argument('--start-unix-s', type=float, default=1.8e9, help='UTC start [s]')
    parser.add_argument('--settle-s', type=float, default=20.0,
                        help='the statistics start this long after acquisition [s]')
    parser.add_argument('--bag', default=None,
                        help='also write the run as the live graph\'s MCAP bag (a new dir)')
    parser.add_argument('--ns', default='/ea01', help='the bag\'s namespace')
    return parser.parse_args(argv)


def main(argv=None) -> int:
    """Run one batch from the command line; 0 when the source was acquired."""
    from vla_ephemeris.source import FRAME_HADEC
    from vla_plant.params import WindParams
    from vla_common.memo import FT_LB
    args = parse_args(argv)
    source = SourceSpec(name='batch', frame=FRAME_HADEC, ha_rad=args.ha_h * math.pi / 12.0,
                        dec_rad=math.radians(args.dec_deg), epoch_unix_s=args.start_unix_s)
    loops = {a: AxisLoopParams.for_axis(a, controller=args.controller) for a in AXES}
    config = BatchConfig(source, args.start_unix_s, args.duration_s, seed=args.seed,
                         plant=PlantParams(fidelity=args.fidelity,
                                           wind=WindParams(preset=args.wind)), loops=loops)
    try:
        r = run_tracking(config, bag_path=args.bag, namespace=args.ns)
    except (ValueError, FileExistsError) as exc:
        print(f'batch: {exc}')
        return 2
    print(f'batch: {args.fidelity} plant, {args.wind} wind, {args.controller} position law, '
          f'{args.duration_s:g} s, seed {args.seed}')
    if r.acquired_s is None:
        print('batch: the source was not acquired')
        return 1
    after = r.acquired_s + args.settle_s
    keep = r.t_s >= after
    if not keep.any():
        print(f'batch: on source after {r.acquired_s:.1f} s: no sample after the '
              f'{args.settle_s:g} s settle within {args.duration_s:g} s (a longer '
              '--duration-s, or a shorter --settle-s)')
        return 1
    print(f'on source after {r.acquired_s:.1f} s; true boresight error (command minus the '
          f'true boresight) from {after:.1f} s [arcsec]:')
    print(f'  {"axis":<5}{"mean":>8}{"rms":>8}{"3-sigma":>9}{"max":>8}   rms drive torque')
    st = r.stats_arcsec(after_s=after)
    for a in AXES:
        t = st[f'{a}_true']
        torque = np.std(r.motor_current_a[a][keep]) * loops[a].gear_ratio * \
            loops[a].torque_constant_n_m_a / FT_LB
        print(f'  {a:<5}{t["mean"]:8.2f}{t["rms"]:8.2f}{t["three_sigma"]:9.2f}'
              f'{t["max"]:8.2f}   {torque:8.0f} ft-lb')
    if args.bag:
        print(f'bag: {args.bag} (python -m vla_bringup.report {args.bag})')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
