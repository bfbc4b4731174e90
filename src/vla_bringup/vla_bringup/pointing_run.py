"""A pointing run: scans on a grid of sources across the sky, their offsets into a bag.

What an observatory does to fit its pointing model: point at many sources spread over
the sky and measure, on each, how far the beam is from the source (a radio pointing scan
measures it to about an arcsecond). Here each scan is one run of the batch's closed loop
(the graph's cores: ephemeris Tracker with its pointing model, Supervisor, AxisServo x 2,
the flexible plant with its mount errors, calm air): the antenna starts at rest on the
source, tracks it for ``settle_s``, then the scan averages the beam's true sky direction
(``vla_plant.mount``) minus the source's (the ephemeris' sky track, pyerfa) over
``scan_s`` and adds Gaussian measurement noise. The scans run in lockstep
(``batch.run_many``).

The grid: elevations 15-75 deg by 15 deg, six azimuths on each ring (each ring turned
against the last), the sources given as HA/Dec at the start time; of the sources more
than 95 deg from north, every other one is started on the other cable wrap (its axis
azimuth 360 deg away, inside the +-270 deg travel), so both overlap regions are observed.

Each scan becomes a ``vla_interfaces/PointingObservation`` on ``/pointing/observation``
of a rosbag2 (MCAP) bag, stamped at the scan's middle (in simulated time from the
start time). The fit (``python -m vla_ephemeris.pointing_fit BAG``) reads it.

    tools/vla-env python -m vla_bringup.pointing_run -o pointing_bag \\
        --mount IA=30 IE=-45 CA=20 NPAE=-15 AN=25 AW=-35 TF=60 ACES=12 ACEC=-18 ECES=40
"""

import argparse
from dataclasses import dataclass, field
import math
import sys
from typing import List, Optional

import numpy as np

from vla_bringup.batch import BatchConfig, run_many
from vla_bringup.recorder import BagRecorder, make_typestore
from vla_ephemeris.pointing_model import ARCSEC, PointingModel
from vla_ephemeris.sky_track import SkyTrack
from vla_ephemeris.source import FRAME_HADEC, SourceSpec
from vla_ephemeris.tracker import TrackerParams
from vla_plant.mount import MountGeometry
from vla_plant.params import MountParams, PlantParams, WindParams

TOPIC = '/pointing/observation'
MSGTYPE = 'vla_interfaces/msg/PointingObservation'
START_UNIX_S = 1.7e9          # 2023-11-14 22:13:20 UTC


@dataclass(frozen=True)
class PointingRunConfig:
    """What the pointing run does (SI units).

    Attributes
    ----------
    mount : MountParams
        The plant's true geometric errors.
    model : PointingModel
        The ephemeris' pointing model applied to the commands.
    elevations_deg, azimuths_per_ring :
        The grid (module docstring).
    settle_s, scan_s : float
        [s] tracking before the scan, and the scan's length.
    noise_rad : float
        [rad] rms noise of each measured offset.
    seed : int
        Seed of the measurement noise (the plants use ``seed + k``).
    start_unix_s : float
        [s] UTC of the scans' start.
    """

    mount: MountParams = field(default_factory=MountParams)
    model: PointingModel = field(default_factory=PointingModel)
    elevations_deg: tuple = (15.0, 30.0, 45.0, 60.0, 75.0)
    azimuths_per_ring: int = 6
    settle_s: float = 15.0
    scan_s: float = 10.0
    noise_rad: float = 1.0 * ARCSEC
    seed: int = 0
    start_unix_s: float = START_UNIX_S

    def __post_init__(self):
        """Refuse a run that observes nothing."""
        for name in ('settle_s', 'scan_s'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f'{name} = {v!r} must be finite and > 0')
        if not (math.isfinite(self.noise_rad) and self.noise_rad >= 0.0):
            raise ValueError(f'noise_rad = {self.noise_rad!r} must be finite and >= 0')
        if self.azimuths_per_ring < 1 or not self.elevations_deg:
            raise ValueError('the grid needs at least one elevation and one azimuth')
        for el in self.elevations_deg:
            if not 10.0 <= el <= 85.0:
                raise ValueError(f'grid elevation {el} deg outside 10..85 deg')


@dataclass(frozen=True)
class Observation:
    """One scan's result (the fields of PointingObservation, SI units)."""

    t_unix_s: float
    source: str
    az_rad: float
    el_rad: float
    az_axis_rad: float
    el_axis_rad: float
    cross_el_offset_rad: float
    el_offset_rad: float
    noise_rad: float
    applied: PointingModel      # the model the commands were corrected with


def grid(config: PointingRunConfig, params: TrackerParams):
    """The sources of the run: [(SourceSpec, start offset (az, el) [rad])]."""
    import erfa
    out = []
    overlap = 0
    n = config.azimuths_per_ring
    for ring, el_deg in enumerate(config.elevations_deg):
        for j in range(n):
            az = math.radians((360.0 * j + 180.0 * ring / len(config.elevations_deg)) / n
                              + 10.0)
            ha, dec = erfa.ae2hd(az, math.radians(el_deg), params.site_lat_rad)
            az_wrapped = math.atan2(math.sin(az), math.cos(az))
            k = len(out)
            # where the other wrap is inside travel (|az| > 90 deg: axis az 360 deg away
            # within +-270 deg), every other such source is observed there
            turn = 0.0
            if abs(az_wrapped) > math.radians(95.0):
                overlap += 1
                if overlap % 2 == 0:
                    turn = -math.copysign(2.0 * math.pi, az_wrapped)
            spec = SourceSpec(name=f'P{k:02d}_az{math.degrees(az) % 360:03.0f}_el{el_deg:.0f}',
                              frame=FRAME_HADEC, ha_rad=float(ha), dec_rad=float(dec),
                              epoch_unix_s=config.start_unix_s)
            out.append((spec, (turn, 0.0)))
    return out


def observe(config: PointingRunConfig, params: Optional[TrackerParams] = None
            ) -> List[Observation]:
    """Run the scans; return one Observation per source of :func:`grid`."""
    params = params or TrackerParams()
    sources = grid(config, params)
    plant = PlantParams(wind=WindParams(preset='calm'), mount=config.mount)
    duration = config.settle_s + config.scan_s
    configs = [BatchConfig(source=spec, start_unix_s=config.start_unix_s, duration_s=duration,
                           seed=config.seed + k, plant=plant, start_offset_rad=offset,
                           record_every=5)
               for k, (spec, offset) in enumerate(sources)]
    results = run_many(configs, params, pointing_model=config.model)
    mount = MountGeometry(config.mount)
    rng = np.random.default_rng(config.seed)
    out = []
    for (spec, _), res in zip(sources, results):
        scan = res.t_s >= config.settle_s
        t = res.t_s[scan]
        t_unix = config.start_unix_s + t
        beam_az, beam_el = mount.sky(res.boresight_rad['az'][scan], res.boresight_rad['el'][scan])
        src = SkyTrack(spec, params, float(t_unix[0]), float(t[-1] - t[0]) + 1.0).azel(t_unix)
        d_az = np.angle(np.exp(1j * (beam_az - src.az_rad)))
        cross = float(np.mean(d_az * np.cos(src.el_rad)))
        d_el = float(np.mean(beam_el - src.el_rad))
        noise = rng.normal(0.0, config.noise_rad, 2) if config.noise_rad > 0 else (0.0, 0.0)
        mid = len(t) // 2
        out.append(Observation(
            float(t_unix[mid]), spec.name, float(math.atan2(math.sin(src.az_rad[mid]),
                                                            math.cos(src.az_rad[mid]))),
            float(src.el_rad[mid]), float(np.mean(res.command_rad['az'][scan])),
            float(np.mean(res.command_rad['el'][scan])), cross + float(noise[0]),
            d_el + float(noise[1]), config.noise_rad, config.model))
    return out


def write_bag(path, observations: List[Observation]) -> None:
    """Write the observations to a new rosbag2 (MCAP) bag at ``path``."""
    store = make_typestore()
    types = store.types
    header_t, time_t = types['std_msgs/msg/Header'], types['builtin_interfaces/msg/Time']
    msg_t = types[MSGTYPE]
    bag = BagRecorder(path, store)
    try:
        reason = bag.add_topic(TOPIC, MSGTYPE)
        if reason:
            raise RuntimeError(reason)
        for o in observations:
            ns = int(round(o.t_unix_s * 1e9))
            fields = {k: getattr(o, k) for k in (
                'source', 'az_rad', 'el_rad', 'az_axis_rad', 'el_axis_rad',
                'cross_el_offset_rad', 'el_offset_rad', 'noise_rad')}
            terms = [(n, v) for n, v in o.applied.terms_rad.items() if v]
            msg = msg_t(header=header_t(stamp=time_t(sec=ns // 10 ** 9,
                                                     nanosec=ns % 10 ** 9),
                                        frame_id=''),
                        pointing_model=o.applied.version,
                        pointing_terms=[n for n, _ in terms],
                        pointing_terms_rad=np.array([v for _, v in terms], dtype=np.float64),
                        **fields)
            bag.write(TOPIC, ns, store.serialize_cdr(msg, MSGTYPE))
    finally:
        bag.close()


def parse_terms(words, what: str):
    """``NAME=arcsec`` words -> {NAME: value [arcsec]}; ValueError names a bad word."""
    out = {}
    for w in words or ():
        name, sep, value = w.partition('=')
        try:
            out[name.strip().upper()] = float(value)
        except ValueError:
            sep = ''
        if not sep or not math.isfinite(out.get(name.strip().upper(), math.nan)):
            raise ValueError(f'{what}: {w!r} is not NAME=arcsec')
    return out


def main(argv=None) -> int:
    """Command line (module docstring)."""
    ap = argparse.ArgumentParser(prog='python -m vla_bringup.pointing_run',
                                 description='Pointing scans on a grid of sources -> bag.')
    ap.add_argument('-o', '--output', required=True, help='bag directory to create')
    ap.add_argument('--mount', nargs='*', metavar='TERM=ARCSEC',
                    help='the plant mount errors, TPOINT names (IA IE CA NPAE AN AW TF '
                         'ACES ACEC ECES), arcsec')
    ap.add_argument('--model', help='pointing model file applied by the ephemeris')
    ap.add_argument('--noise-arcsec', type=float, default=1.0,
                    help='rms noise of each measured offset [arcsec] (default 1)')
    ap.add_argument('--seed', type=int, default=0)
    args = ap.parse_args(argv)
    try:
        mount = MountParams(**{f'{k.lower()}_rad': v * ARCSEC
                               for k, v in parse_terms(args.mount, '--mount').items()})
        model = PointingModel.load(args.model) if args.model else PointingModel()
        config = PointingRunConfig(mount=mount, model=model,
                                   noise_rad=args.noise_arcsec * ARCSEC, seed=args.seed)
    except (TypeError, ValueError, OSError) as exc:
        print(f'pointing_run: {exc}', file=sys.stderr)
        return 2
    obs = observe(config)
    write_bag(args.output, obs)
    rms = math.sqrt(np.mean([o.cross_el_offset_rad ** 2 + o.el_offset_rad ** 2
                             for o in obs]) / 2.0) / ARCSEC
    print(f'{len(obs)} scans written to {args.output} ({TOPIC}); offset rms per axis '
          f'{rms:.1f} arcsec; model applied: {model.version or "none"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
