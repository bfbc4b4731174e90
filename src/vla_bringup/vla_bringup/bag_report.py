"""Pointing-error analysis of a recorded run (pure core: numpy/scipy/rosbags, no rclpy).

Two error definitions per axis (sign: command minus measured, wrapped to (-pi, pi]):

* encoder error: ``AxisStatus.error_rad`` as the servo computed it;
* true error: ``PointingCommand.current`` interpolated (cubic Hermite with its rates) at
  the ``PlantTruth`` stamps, minus the true boresight angle (structure included).

Statistics follow spec 3.2.8's use: mean, rms (about zero), 3-sigma = 3 x standard
deviation about the mean, and max |error|, in arcsec. The spec's error budget
(Section V 3.2.8) is tabulated beside the measured figures.
"""

from __future__ import annotations

import logging
import math
import pathlib
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import interpolate, signal

from vla_common.stamps import stamp_ns
from vla_common.units import RAD_TO_ARCSEC

_LOG = logging.getLogger(__name__)
AXES = ('az', 'el')

# Spec Section V 3.2.8: three-sigma axis error [arcsec], (az, el).
SPEC_BUDGET = (
    ('Servo noise', 3.6, 3.6),
    ('Breakout friction', 1.3, 1.1),
    ('Resolution limit', 5.0, 5.0),
    ('Servo drift', 2.0, 2.0),
    ('Backlash', 0.0, 0.0),
    ('Wind gusts', 5.1, 5.1),
)
SPEC_RSS_AXIS = (8.8, 8.3)       # spec 3.2.8 "RSS axis error"
SPEC_RSS_BOTH = 11.73            # spec 3.2.8 "RSS of both axes"

MODE_REMOTE_POSITION = 6         # AxisStatus.MODE_REMOTE_POSITION
MODE_LOCAL_POSITION = 5          # AxisStatus.MODE_LOCAL_POSITION
STATE_TRACKING = 2               # SourceStatus.STATE_TRACKING


def wrap_pi(x):
    """Wrap angles [rad] to (-pi, pi]."""
    y = np.mod(np.asarray(x, dtype=float) + math.pi, 2.0 * math.pi) - math.pi
    return np.where(y == -math.pi, math.pi, y)


@dataclass(frozen=True)
class ErrorStats:
    """Statistics of one error series, arcsec."""

    n: int
    mean_arcsec: float
    rms_arcsec: float
    three_sigma_arcsec: float
    max_abs_arcsec: float


def error_stats(err_rad) -> ErrorStats:
    """Mean, rms, 3-sigma (3 x std about the mean) and max |e| of ``err_rad`` [rad].

    NaN samples are ignored; an empty series gives NaN statistics with n = 0.
    """
    e = np.asarray(err_rad, dtype=float)
    e = e[np.isfinite(e)] * RAD_TO_ARCSEC
    if e.size == 0:
        nan = float('nan')
        return ErrorStats(0, nan, nan, nan, nan)
    return ErrorStats(int(e.size), float(np.mean(e)), float(np.sqrt(np.mean(e ** 2))),
                      float(3.0 * np.std(e)), float(np.max(np.abs(e))))


def interp_command(t_cmd_s, pos_rad, rate_rad_s, t_s):
    """Command position at times ``t_s`` [s]: cubic Hermite through (pos, rate) samples.

    Outside [t_cmd[0], t_cmd[-1]] the result is NaN. Duplicate stamps keep the last.
    """
    t_cmd = np.asarray(t_cmd_s, dtype=float)
    t = np.asarray(t_s, dtype=float)
    out = np.full(t.shape, np.nan)
    if t_cmd.size < 2:
        return out
    order = np.argsort(t_cmd, kind='stable')
    t_cmd, pos, rate = t_cmd[order], np.asarray(pos_rad)[order], np.asarray(rate_rad_s)[order]
    keep = np.append(np.diff(t_cmd) > 0.0, True)
    t_cmd, pos, rate = t_cmd[keep], pos[keep], rate[keep]
    if t_cmd.size < 2:
        return out
    inside = (t >= t_cmd[0]) & (t <= t_cmd[-1])
    out[inside] = interpolate.CubicHermiteSpline(t_cmd, pos, rate)(t[inside])
    return out


def zoh_lookup(t_event_s, values, t_s, before=np.nan):
    """Value of a piecewise-constant signal (last event at or before t) at ``t_s``."""
    te = np.asarray(t_event_s, dtype=float)
    v = np.asarray(values, dtype=float)
    if te.size == 0:
        return np.full(np.shape(t_s), before)
    order = np.argsort(te, kind='stable')
    idx = np.searchsorted(te[order], np.asarray(t_s, dtype=float), side='right') - 1
    return np.where(idx >= 0, v[order][np.clip(idx, 0, None)], before)


def error_spectrum(t_s, err_rad, nperseg: int = 1024):
    """One-sided amplitude spectral density of an error series.

    The series is resampled on a uniform grid at its median sample interval and passed
    to Welch's method. Returns (f_hz, asd_arcsec_per_sqrt_hz); empty arrays if fewer
    than 16 finite samples.
    """
    t = np.asarray(t_s, dtype=float)
    e = np.asarray(err_rad, dtype=float)
    ok = np.isfinite(t) & np.isfinite(e)
    t, e = t[ok], e[ok]
    if t.size < 16:
        return np.array([]), np.array([])
    order = np.argsort(t)
    t, e = t[order], e[order]
    dt = float(np.median(np.diff(t)))
    if not dt > 0.0:
        return np.array([]), np.array([])
    grid = np.arange(t[0], t[-1], dt)
    eg = np.interp(grid, t, e) * RAD_TO_ARCSEC
    f, pxx = signal.welch(eg, fs=1.0 / dt, nperseg=min(nperseg, grid.size),
                          detrend='constant')
    return f, np.sqrt(pxx)


# ------------------------------------------------------------------ bag reading


@dataclass
class Series:
    """Columns of one topic: name -> numpy array (row i = message i)."""

    columns: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.columns[key]

    def __len__(self):
        return len(next(iter(self.columns.values()))) if self.columns else 0


@dataclass
class RunData:
    """The series the report needs, from one namespace of a bag."""

    namespace: str
    status: dict                  # axis -> Series (AxisStatus)
    sensors: dict                 # axis -> Series (AxisSensors)
    command: Series               # PointingCommand.current
    truth: Series                 # PlantTruth
    source_state: Series          # SourceStatus
    message_count: int = 0


_SUFFIXES = {
    'az/servo_status': 'status_az', 'el/servo_status': 'status_el',
    'az/sensors': 'sensors_az', 'el/sensors': 'sensors_el',
    'pointing_command': 'command', 'plant/truth': 'truth', 'source_status': 'source',
}


def classify_topic(topic: str) -> tuple[str, str] | None:
    """(namespace, role) of a graph topic, e.g. '/ea01/az/servo_status' -> ('/ea01', ...)."""
    for suffix, role in _SUFFIXES.items():
        if topic == '/' + suffix or topic.endswith('/' + suffix):
            ns = topic[:-len(suffix) - 1] or '/'
            return ns, role
    return None


def _stamp_s(header_stamp, fallback_ns: int) -> float:
    ns = stamp_ns(header_stamp)
    return (ns if ns > 0 else fallback_ns) * 1e-9


def _extract(role: str, msg, t_bag_ns: int) -> dict:
    if role.startswith('status'):
        return {'t': _stamp_s(msg.header.stamp, t_bag_ns), 'mode': msg.mode,
                'command_rad': msg.command_rad, 'position_rad': msg.position_rad,
                'error_rad': msg.error_rad, 'rate_rad_s': msg.rate_rad_s,
                'current1_a': msg.motor_current_a[0], 'current2_a': msg.motor_current_a[1],
                # a bag recorded before the field: unknown, taken as following
                'following': float(getattr(msg, 'following_command', True))}
    if role.startswith('sensors'):
        return {'t': _stamp_s(msg.header.stamp, t_bag_ns),
                'encoder_rad': msg.encoder_angle_rad,
                'current1_a': msg.motor_current_a[0], 'current2_a': msg.motor_current_a[1]}
    if role == 'command':
        c = msg.current
        return {'t': _stamp_s(c.stamp, t_bag_ns), 'az_rad': c.az_rad, 'el_rad': c.el_rad,
                'az_rate_rad_s': c.az_rate_rad_s, 'el_rate_rad_s': c.el_rate_rad_s}
    if role == 'truth':
        return {'t': _stamp_s(msg.header.stamp, t_bag_ns),
                'az_rad': msg.az_boresight_rad, 'el_rad': msg.el_boresight_rad,
                'az_axis_rad': msg.az_axis_rad, 'el_axis_rad': msg.el_axis_rad,
                'az_wind_n_m': msg.az_wind_torque_n_m, 'el_wind_n_m': msg.el_wind_torque_n_m}
    return {'t': _stamp_s(msg.header.stamp, t_bag_ns), 'state': msg.state}


def read_run(bag_path, namespace: str | None = None,
             progress: Callable[[int, int], None] | None = None) -> RunData:
    """Read the report's topics of one namespace from a rosbag2 bag (MCAP or sqlite3).

    Parameters
    ----------
    bag_path : str or pathlib.Path
        rosbag2 directory (or a single .mcap/.db3 file's directory).
    namespace : str, optional
        Graph namespace such as '/ea01'; default: the first one with servo status.
    progress : callable(done, total), optional
        Called every 50,000 messages and at the end.
    """
    from rosbags.highlevel import AnyReader

    from vla_bringup.recorder import make_typestore, reindex

    if not (pathlib.Path(bag_path) / 'metadata.yaml').exists() and \
            list(pathlib.Path(bag_path).glob('*.mcap')):
        _LOG.warning('%s has no metadata.yaml (its recorder was killed): reindexing', bag_path)
        reindex(bag_path)
    rows: dict[tuple[str, str], list[dict]] = {}
    with AnyReader([pathlib.Path(bag_path)], default_typestore=make_typestore()) as reader:
        roles = {}
        for conn in reader.connections:
            c = classify_topic(conn.topic)
            if c is not None:
                roles[conn.id] = c
        spaces = sorted({ns for ns, role in roles.values() if role.startswith('status')}
                        or {ns for ns, _ in roles.values()})
        if namespace is None:
            namespace = spaces[0] if spaces else '/'
        conns = [c for c in reader.connections
                 if c.id in roles and roles[c.id][0] == namespace]
        total = sum(c.msgcount for c in conns)
        done = 0
        for conn, t_ns, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            rows.setdefault(roles[conn.id], []).append(_extract(roles[conn.id][1], msg, t_ns))
            done += 1
            if progress is not None and done % 50000 == 0:
                progress(done, total)
        if progress is not None:
            progress(done, total)

    def series(role):
        r = rows.get((namespace, role), [])
        if not r:
            return Series({'t': np.array([])})
        return Series({k: np.array([x[k] for x in r], dtype=float) for k in r[0]})

    return RunData(namespace=namespace,
                   status={a: series(f'status_{a}') for a in AXES},
                   sensors={a: series(f'sensors_{a}') for a in AXES},
                   command=series('command'), truth=series('truth'),
                   source_state=series('source'), message_count=done)


# ------------------------------------------------------------------ analysis


@dataclass
class AxisAnalysis:
    """Per-axis results of :func:`analyse`."""

    encoder: ErrorStats
    true: ErrorStats
    t_true_s: np.ndarray          # [s] truth stamps used for the true error
    true_error_rad: np.ndarray    # [rad] command minus boresight at those stamps


def analysis_mask(t_s, run: RunData, axis: str, settle_s: float = 0.0):
    """Samples to include: the axis following the pointing command as given
    (AxisStatus.following_command; in a bag without it: a position mode), the source
    tracking (when known), and at least ``settle_s`` [s] after the last entry into that
    condition.

    The source's TRACKING is the plan's: an axis that started late (remote position long
    after the source) catches up with the plan only after it.
    """
    t = np.asarray(t_s, dtype=float)
    st = run.status[axis]
    ok = np.ones(t.shape, dtype=bool)
    if len(st):
        mode = zoh_lookup(st['t'], st['mode'], t)
        ok &= (mode == MODE_REMOTE_POSITION) | (mode == MODE_LOCAL_POSITION)
        if 'following' in st.columns:
            ok &= zoh_lookup(st['t'], st['following'], t) == 1.0
    src = run.source_state
    if len(src) and 'state' in src.columns:
        ok &= zoh_lookup(src['t'], src['state'], t) == STATE_TRACKING
    if settle_s > 0.0 and ok.any():
        # time since the condition last became true
        starts = t[np.flatnonzero(np.diff(np.concatenate([[False], ok])) == 1)]
        since = t - zoh_lookup(starts, starts, t, before=np.inf)
        ok &= since >= settle_s
    return ok


def analyse(run: RunData, settle_s: float = 0.0) -> dict[str, AxisAnalysis]:
    """Encoder and true error statistics per axis (see module docstring)."""
    out = {}
    for axis in AXES:
        st = run.status[axis]
        enc = (error_stats(wrap_pi(st['error_rad'])[analysis_mask(st['t'], run, axis,
                                                                  settle_s)])
               if len(st) else error_stats([]))
        t_true = np.array([])
        e_true = np.array([])
        if len(run.truth) and len(run.command) >= 2:
            t_true = run.truth['t']
            cmd = interp_command(run.command['t'], run.command[f'{axis}_rad'],
                                 run.command[f'{axis}_rate_rad_s'], t_true)
            e_true = wrap_pi(cmd - run.truth[f'{axis}_rad'])
            e_true = np.where(analysis_mask(t_true, run, axis, settle_s), e_true, np.nan)
        out[axis] = AxisAnalysis(enc, error_stats(e_true), t_true, e_true)
    return out


def budget_rows(results: dict[str, AxisAnalysis], wind_model_arcsec: float | None = None):
    """Rows (item, spec az, spec el, measured az, measured el) of the 3.2.8 table [arcsec]."""
    def f(x):
        return '-' if x is None or not math.isfinite(x) else f'{x:.2f}'
    rows = []
    for name, az, el in SPEC_BUDGET:
        meas = ('-', '-')
        if name == 'Wind gusts' and wind_model_arcsec is not None:
            meas = (f(wind_model_arcsec) + ' (model)', f(wind_model_arcsec) + ' (model)')
        rows.append((name, f'{az:.1f}', f'{el:.1f}', *meas))
    true = [results[a].true.three_sigma_arcsec for a in AXES]
    enc = [results[a].encoder.three_sigma_arcsec for a in AXES]
    rows.append(('RSS axis error (true pointing, measured)', f(SPEC_RSS_AXIS[0]),
                 f(SPEC_RSS_AXIS[1]), f(true[0]), f(true[1])))
    rows.append(('Encoder tracking error (servo, measured)', '', '', f(enc[0]), f(enc[1])))
    both = math.sqrt(true[0] ** 2 + true[1] ** 2) if all(map(math.isfinite, true)) else None
    rows.append(('RSS of both axes', f(SPEC_RSS_BOTH), '', f(both), ''))
    return rows
