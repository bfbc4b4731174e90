"""Batch simulation: the graph's pure cores in one loop, without ROS, much faster than real time.

The loop wires the same objects the nodes wrap, in the order the node graph runs them:

    ephemeris Tracker --(pointing_hz)--> CommandReference --> AxisLoop (rate_hz, per axis:
        the digital position loop) --> DriveInput (rate command, current feedforward)
        --> AntennaPlant.step(1/rate_hz) (the drive's analog rate loop at every internal
        step) --> AxisSensorReading --> AxisLoop

so an hour of tracking, a Monte Carlo study or a regression of the closed loop runs the code
that runs on the antenna. There is no supervisor in the loop: both axes run in the mode of
``BatchConfig.mode`` (remote position by default) from the first sample; interlocks are
the supervisor's business and tested there.
"""

import math
from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np

from vla_ephemeris.tracker import (FRAME_AZEL, STATE_TRACKING, SkyTrack, SourceSpec,
                                   Tracker, TrackerParams)
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant, DriveInput
from vla_servo.axis_loop import (MODE_REMOTE_POSITION, AxisLoop, AxisLoopParams,
                                 drive_saturation)
from vla_servo.reference import CommandReference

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
        Servo mode of both axes (AxisStatus.MODE_* numbering).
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


def run_tracking(config: BatchConfig, tracker_params: Optional[TrackerParams] = None
                 ) -> BatchResult:
    """Simulate the closed loop tracking ``config.source``; return the recorded series.

    Raises
    ------
    ValueError
        If the ephemeris rejects the source (its reason is the message).
    """
    dt_s = 1.0 / config.rate_hz
    n_steps = int(round(config.duration_s * config.rate_hz))
    pointing_every = max(1, int(round(config.rate_hz / config.pointing_hz)))
    tracker = Tracker(tracker_params or TrackerParams())

    az0, el0 = source_position(config.source, config.start_unix_s, tracker.params)
    az0 += config.start_offset_rad[0]
    el0 += config.start_offset_rad[1]
    status = tracker.set_source(config.source, config.start_unix_s, az0, el0)
    if not status.accepted:
        raise ValueError(f'source {config.source.name!r} rejected: {status.reason}')

    plant = AntennaPlant(config.plant, seed=config.seed, az0_rad=az0, el0_rad=el0)
    loops = {a: AxisLoop(config.loops.get(a) or AxisLoopParams.for_axis(a)) for a in AXES}
    refs = {a: CommandReference() for a in AXES}

    n_rec = (n_steps + config.record_every - 1) // config.record_every
    rec = {name: {a: np.empty(n_rec) for a in AXES} for name in (
        'command', 'encoder', 'boresight', 'servo_error', 'true_error', 'current', 'wind')}
    t_rec = np.empty(n_rec)
    acquired_s = None
    cmd = None
    j = 0
    for k in range(n_steps):
        t_s = k * dt_s
        t_unix = config.start_unix_s + t_s
        if k % pointing_every == 0:
            cmd = tracker.command(t_unix)
            if cmd is not None:
                for a in AXES:
                    refs[a].set(t_s, getattr(cmd, f'{a}_rad'), getattr(cmd, f'{a}_rate_rad_s'),
                                getattr(cmd, f'{a}_accel_rad_s2'))
            if acquired_s is None and tracker.status(t_unix).state == STATE_TRACKING:
                acquired_s = t_s
        drives = {}
        outputs = {}
        for a in AXES:
            s = plant.sensors(a)
            r = refs[a].at(t_s, s.encoder_angle_rad)
            out = loops[a].step(config.mode, r.position_rad, r.rate_rad_s, r.accel_rad_s2,
                                s.encoder_angle_rad, s.tach_rate_rad_s, dt_s,
                                limit_upper=any(s.limit_upper), limit_lower=any(s.limit_lower),
                                drive_saturation=drive_saturation(
                                    s.current_limited, s.motor_current_a))
            drives[a] = DriveInput(out.power_on, out.brakes_released,
                                   rate_command_rad_s=out.rate_command_rad_s,
                                   current_feedforward_a=out.current_feedforward_a)
            outputs[a] = (s, r, out)
        if k % config.record_every == 0:
            truth = plant.truth()
            t_rec[j] = t_s
            for a in AXES:
                s, r, out = outputs[a]
                bore = getattr(truth, f'{a}_boresight_rad')
                rec['command'][a][j] = r.position_rad
                rec['encoder'][a][j] = s.encoder_angle_rad
                rec['boresight'][a][j] = bore
                rec['servo_error'][a][j] = out.error_rad
                rec['true_error'][a][j] = r.position_rad - bore
                rec['current'][a][j] = sum(s.motor_current_a)
                rec['wind'][a][j] = getattr(truth, f'{a}_wind_torque_n_m')
            j += 1
        plant.step(dt_s, az=drives['az'], el=drives['el'])
    return BatchResult(t_rec, rec['command'], rec['encoder'], rec['boresight'],
                       rec['servo_error'], rec['true_error'], rec['current'], rec['wind'],
                       acquired_s)
