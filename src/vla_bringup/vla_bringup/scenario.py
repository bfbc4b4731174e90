"""Fault scenarios: timed faults from a YAML file, each with the safe outcome it must end in,
run through the batch (the graph's cores, harness.AntennaCores) or the live graph.

    tools/vla-env python -m vla_bringup.scenario list
    tools/vla-env python -m vla_bringup.scenario run FILE [--engine batch|live]

A scenario (``src/vla_bringup/scenarios/*.yaml``)::

    name: encoder_stuck
    summary: The azimuth encoder count freezes during a slew.
    duration_s: 10
    plant: {fidelity: rigid, wind.preset: calm}    # PlantParams overrides (optional)
    start_deg: {az: 10.0, el: 40.0}                # the antenna at rest here
    target_deg: {az: 60.0, el: 40.0}               # the az/el source the ephemeris plans
    mode: remote_position                          # asked for once both axes stand by
    live: true                                     # make test also runs it live
    events:
      - {at_s: 4.0, fault: az.encoder:stuck}       # vla_plant.faults text
    expect:
      - {axis: az, interlock: encoder_tach, within_s: 1.0}
      - {axis: az, braked: true, within_s: 1.0}
      - {axis: el, mode: remote_position}

Events (``at_s`` [s] from the start; ``for_s`` [s] undoes it after that long):

- ``fault: TEXT`` a plant hardware fault (vla_plant.faults; ``for_s`` clears it), or
  ``switch: az.upper.0:stuck_open`` a limit-switch fault;
- ``kill: NODE`` (``for_s``: restarted, as a respawn) and ``freeze: NODE`` (SIGSTOP;
  ``for_s``: SIGCONT), NODE one of supervisor, az_servo, el_servo, plant, ephemeris;
- ``drop: LINK`` with ``share`` (default 1.0) of its messages lost, LINK one of sensors,
  antenna_status, drive_command, drive_enable, pointing (batch only);
- ``torque: {axis: az, n_m: 5.0e+5}`` a held torque [N m] on the antenna beyond the wind
  (batch only);
- ``rogue: AXIS`` a second publisher on the axis' drive commands (power on, brakes
  released);
- ``request: MODE`` the central computer asks for a mode of both axes;
- ``source: {az_deg, el_deg}`` or ``{ha_deg, dec_deg}`` a new source commanded to the
  ephemeris (hour angle at the event), planned from the antenna's present position and
  rate.

Expectations, each about ``axis`` (az, el or both), judged from the first event (or
``after_s`` [s]) to the end of the run (or ``until_s`` [s]):

- ``interlock: NAME`` the supervisor raises it within ``within_s``;
- ``braked: true`` unpowered with both brakes set from within ``within_s`` on;
- ``mode: NAME`` in that mode from within ``within_s`` (default 0) on;
- ``still_deg: X`` the true axis angle moves less than X deg from ``within_s`` on;
- ``error_arcsec: X`` the true axis angle within X arcsec of the ephemeris' command from
  ``within_s`` on (batch only: the live probe does not record the command);
- ``peak_rate_deg_min: X`` the true axis rate never above X deg/min;
- ``margin_deg: X`` the true axis angle at least X deg inside both limit switches;
- ``no_interlock: true`` no interlock at any sample.

A sample stamped t holds the state after the exchange that ends at t, so "within 0 s" of
an event means from the first sample after it.

Every run also checks two invariants at every sample: no axis more than 0.5 deg past a
limit switch, and every axis the supervisor holds in a non-operating mode unpowered with
its brakes set (``allow: [brake_released]`` waives the second for a brake that fails to
set, which the supervisor can only report).
"""

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import yaml

from vla_bringup.graph import config_dir
from vla_bringup.harness import AntennaCores, DT, LINKS
from vla_ephemeris.source import FRAME_AZEL, FRAME_HADEC, SourceSpec
from vla_ephemeris.tracker import Tracker, TrackerParams
from vla_plant.faults import parse_faults
from vla_plant.params import PlantParams
from vla_plant.plant_node import parse_switch_faults
from vla_servo import modes as md
from vla_servo.axis_loop import AxisLoopParams, OPERATING_MODES

START_UNIX_S = 1.7e9                # [s] the ephemeris' UTC at t = 0 (sim_start_unix_s)
POINTING_EVERY = 2                  # pointing sample every 2nd exchange (25 Hz)
PAST_SWITCH_RAD = math.radians(0.5)
NODE_NAMES = {'supervisor': 'supervisor', 'az_servo': 'az', 'el_servo': 'el',
              'plant': 'plant', 'ephemeris': 'ephemeris'}
MODES = {name.replace(' ', '_').replace('-', '_'): m for m, name in md.MODE_NAMES.items()}
INTERLOCKS = {n[len('INTERLOCK_'):].lower(): getattr(md, n) for n in dir(md)
              if n.startswith('INTERLOCK_') and isinstance(getattr(md, n), int)}
EVENT_KINDS = ('fault', 'switch', 'kill', 'freeze', 'drop', 'torque', 'rogue', 'request',
               'source')
EXPECT_KINDS = ('interlock', 'braked', 'mode', 'still_deg', 'error_arcsec', 'no_interlock',
                'peak_rate_deg_min', 'margin_deg')
ALLOWANCES = ('brake_released',)


@dataclass(frozen=True)
class Event:
    """One timed event (module docstring)."""

    at_s: float
    kind: str
    target: object
    for_s: float = math.inf
    share: float = 1.0


@dataclass(frozen=True)
class Expectation:
    """One expected outcome (module docstring)."""

    kind: str
    axes: Tuple[str, ...]
    value: object
    within_s: float
    after_s: float
    until_s: float = math.inf

    def text(self) -> str:
        """The expectation in words."""
        where = '+'.join(self.axes)
        return f'{where} {self.kind} {self.value} within {self.within_s:g} s'


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario file."""

    name: str
    summary: str
    duration_s: float
    plant: Dict[str, object]
    start_deg: Dict[str, float]
    target_deg: Dict[str, float]
    mode: int
    live: bool
    events: Tuple[Event, ...]
    expect: Tuple[Expectation, ...]
    allow: Tuple[str, ...] = ()
    path: Optional[Path] = None


def _need(d: dict, key: str, where: str):
    if key not in d:
        raise ValueError(f'{where}: missing {key!r}')
    return d[key]


def _number(value, where: str) -> float:
    # (PyYAML reads 4.0e5 as a string: YAML 1.1 wants 4.0e+5; take both)
    try:
        number = float(value) if isinstance(value, (int, float, str)) and \
            not isinstance(value, bool) else math.nan
    except ValueError:
        number = math.nan
    if not math.isfinite(number):
        raise ValueError(f'{where}: {value!r} is not a finite number')
    return number


def _source(raw, where: str) -> Tuple[int, float, float]:
    """(frame, first angle [rad], second angle [rad]) of {az_deg, el_deg} (az/el) or
    {ha_deg, dec_deg} (hour angle at the event's time, declination)."""
    if isinstance(raw, dict) and set(raw) == {'az_deg', 'el_deg'}:
        return (FRAME_AZEL, math.radians(_number(raw['az_deg'], where)),
                math.radians(_number(raw['el_deg'], where)))
    if isinstance(raw, dict) and set(raw) == {'ha_deg', 'dec_deg'}:
        return (FRAME_HADEC, math.radians(_number(raw['ha_deg'], where)),
                math.radians(_number(raw['dec_deg'], where)))
    raise ValueError(f'{where}: source is {{az_deg, el_deg}} or {{ha_deg, dec_deg}}, got '
                     f'{raw!r}')


def source_spec(name: str, frame_angles: Tuple[int, float, float],
                epoch_unix_s: float) -> SourceSpec:
    """The ephemeris' SourceSpec of a scenario source (``_source``'s tuple)."""
    frame, a, b = frame_angles
    if frame == FRAME_AZEL:
        return SourceSpec(name, FRAME_AZEL, az_rad=a, el_rad=b)
    return SourceSpec(name, FRAME_HADEC, ha_rad=a, dec_rad=b, epoch_unix_s=epoch_unix_s)


def _kind_of(raw, kinds: tuple, extra: set, what: str, where: str) -> str:
    """The one key of ``kinds`` in the mapping ``raw``; refuse other keys than ``extra``."""
    if not isinstance(raw, dict):
        raise ValueError(f'{where}: an {what} is a mapping, got {raw!r}')
    found = [k for k in kinds if k in raw]
    if len(found) != 1:
        raise ValueError(f'{where}: one of {", ".join(kinds)} per {what}, got {sorted(raw)}')
    unknown = set(raw) - {found[0]} - extra
    if unknown:
        raise ValueError(f'{where}: unknown keys {sorted(unknown)}')
    return found[0]


def _event(raw: dict, where: str) -> Event:
    kind = _kind_of(raw, EVENT_KINDS, {'at_s', 'for_s', 'share'}, 'event', where)
    target = raw[kind]
    if kind in ('fault', 'switch'):
        parse = parse_faults if kind == 'fault' else parse_switch_faults
        try:
            parsed = parse(str(target))
        except ValueError as exc:
            raise ValueError(f'{where}: {exc}') from None
        if len(parsed) != 1:
            raise ValueError(f'{where}: one {kind} fault per event, got {target!r}')
        target = parsed[0]
    elif kind in ('kill', 'freeze'):
        if target not in NODE_NAMES:
            raise ValueError(f'{where}: node {target!r} not one of {", ".join(NODE_NAMES)}')
    elif kind == 'drop':
        if target not in LINKS:
            raise ValueError(f'{where}: link {target!r} not one of {", ".join(LINKS)}')
    elif kind == 'torque':
        if not isinstance(target, dict) or target.get('axis') not in md.AXES:
            raise ValueError(f'{where}: torque is {{axis: az|el, n_m: N}}, got {target!r}')
        target = (target['axis'], _number(_need(target, 'n_m', where), where))
    elif kind == 'rogue':
        if target not in md.AXES:
            raise ValueError(f'{where}: rogue axis {target!r} not az or el')
    elif kind == 'request':
        if target not in MODES:
            raise ValueError(f'{where}: mode {target!r} not one of {", ".join(MODES)}')
        target = MODES[target]
    elif kind == 'source':
        target = _source(target, where)
    at = _number(_need(raw, 'at_s', where), where)
    for_s = _number(raw.get('for_s', math.inf), where) if 'for_s' in raw else math.inf
    share = _number(raw.get('share', 1.0), where)
    if at < 0 or not for_s > 0 or not 0.0 < share <= 1.0:
        raise ValueError(f'{where}: at_s >= 0, for_s > 0 and 0 < share <= 1 required')
    return Event(at, kind, target, for_s, share)


def _expectation(raw: dict, where: str, first_event_s: float) -> Expectation:
    kind = _kind_of(raw, EXPECT_KINDS, {'axis', 'within_s', 'after_s', 'until_s'},
                    'expectation', where)
    axis = raw.get('axis', 'both')
    if axis not in ('az', 'el', 'both'):
        raise ValueError(f'{where}: axis {axis!r} not az, el or both')
    value = raw[kind]
    if kind == 'interlock' and value not in INTERLOCKS:
        raise ValueError(f'{where}: interlock {value!r} not one of {", ".join(INTERLOCKS)}')
    if kind == 'mode' and value not in MODES:
        raise ValueError(f'{where}: mode {value!r} not one of {", ".join(MODES)}')
    if kind in ('still_deg', 'error_arcsec', 'peak_rate_deg_min', 'margin_deg'):
        value = _number(value, where)
    if kind in ('braked', 'no_interlock') and value is not True:
        raise ValueError(f'{where}: {kind} takes true')
    within = _number(raw.get('within_s', 0.0), where)
    after = _number(raw.get('after_s', first_event_s), where)
    until = _number(raw['until_s'], where) if 'until_s' in raw else math.inf
    return Expectation(kind, md.AXES if axis == 'both' else (axis,), value, within, after,
                       until)


def load(path) -> Scenario:
    """Read and validate a scenario file; ValueError names the file and the bad entry."""
    path = Path(path)
    raw = yaml.safe_load(path.read_text())
    where = path.name
    if not isinstance(raw, dict):
        raise ValueError(f'{where}: a scenario is a mapping')
    known = {'name', 'summary', 'duration_s', 'plant', 'start_deg', 'target_deg', 'mode',
             'live', 'events', 'expect', 'allow'}
    unknown = set(raw) - known
    if unknown:
        raise ValueError(f'{where}: unknown keys {sorted(unknown)}')
    events = tuple(_event(e, f'{where} event {i}')
                   for i, e in enumerate(_need(raw, 'events', where)))
    first = min((e.at_s for e in events), default=0.0)
    expect = tuple(_expectation(e, f'{where} expectation {i}', first)
                   for i, e in enumerate(_need(raw, 'expect', where)))
    mode = raw.get('mode', 'remote_position')
    if mode not in MODES:
        raise ValueError(f'{where}: mode {mode!r} not one of {", ".join(MODES)}')
    allow = tuple(raw.get('allow', ()))
    if set(allow) - set(ALLOWANCES):
        raise ValueError(f'{where}: allow takes {ALLOWANCES}, got {allow}')
    angles = {}
    for key in ('start_deg', 'target_deg'):
        d = _need(raw, key, where)
        angles[key] = {a: _number(_need(d, a, f'{where} {key}'), f'{where} {key}.{a}')
                       for a in md.AXES}
    plant = dict(raw.get('plant') or {})
    try:
        PlantParams.from_dict(plant)          # a bad override fails here, by name
    except ValueError as exc:
        raise ValueError(f'{where} plant: {exc}') from None
    duration = _number(_need(raw, 'duration_s', where), where)
    return Scenario(str(_need(raw, 'name', where)), str(raw.get('summary', '')), duration,
                    plant, angles['start_deg'], angles['target_deg'], MODES[mode],
                    bool(raw.get('live', False)), events, expect, allow, path)


def scenario_dir() -> Path:
    """The directory of the shipped scenarios (the source tree's, as graph.config_dir)."""
    return config_dir().parent / 'scenarios'


def scenario_files() -> List[Path]:
    """The scenarios shipped in the repository."""
    return sorted(scenario_dir().glob('*.yaml'))


# ---- the record both engines produce ---------------------------------------------------
@dataclass
class Record:
    """Per-sample series of one run (SI; what the expectations read)."""

    t_s: List[float] = field(default_factory=list)
    mode: Dict[str, List[int]] = field(default_factory=lambda: {a: [] for a in md.AXES})
    interlocks: Dict[str, List[int]] = field(default_factory=lambda: {a: [] for a in md.AXES})
    braked: Dict[str, List[bool]] = field(default_factory=lambda: {a: [] for a in md.AXES})
    angle_rad: Dict[str, List[float]] = field(default_factory=lambda: {a: [] for a in md.AXES})
    rate_rad_s: Dict[str, List[float]] = field(default_factory=lambda: {a: [] for a in md.AXES})
    command_rad: Dict[str, List[float]] = field(
        default_factory=lambda: {a: [] for a in md.AXES})
    supervisor_alive: List[bool] = field(default_factory=list)
    plant_alive: List[bool] = field(default_factory=list)


@dataclass(frozen=True)
class Finding:
    """One expectation or invariant: whether it held and what was measured."""

    what: str
    passed: bool
    measured: str


def _first(ts, flags, t0, t1) -> Optional[float]:
    for t, f in zip(ts, flags):
        if t0 <= t <= t1 and f:
            return t
    return None


def _held_from(ts, flags, t0, t_end=math.inf) -> Optional[float]:
    """The earliest time from which ``flags`` holds at every sample (> t0) to ``t_end``."""
    since = None
    for t, f in zip(ts, flags):
        if t <= t0 + 1e-9:
            continue
        if t > t_end + 1e-9:
            break
        if f and since is None:
            since = t
        elif not f:
            since = None
    return since


def evaluate(sc: Scenario, rec: Record, braked_grace_s: float = 0.0) -> List[Finding]:
    """Judge a run's record: every expectation, then the two invariants.

    ``braked_grace_s`` [s]: how long after the supervisor's word of a non-operating mode the
    drive's feedback may still show it powered (0 in the batch, whose record is taken
    after each exchange; the live record samples the latest messages, and the status
    arrives up to an exchange before the sensor sample that shows its effect).
    """
    out = []
    ts = rec.t_s
    for ex in sc.expect:
        for a in ex.axes:
            t0, t_end = ex.after_s, ex.until_s
            # a sample stamped t holds the state after the exchange that ends at t; the
            # first to show an event at t0 is the first after t0 ("within 0 s")
            t1 = max(t0 + ex.within_s, next((t for t in ts if t > t0 + 1e-9), t0)) + 1e-9
            end = f' to {t_end:g} s' if math.isfinite(t_end) else ''
            what = f'{a} {ex.kind}: {ex.value} within {ex.within_s:g} s of {t0:g} s{end}'
            if ex.kind == 'interlock':
                bit = INTERLOCKS[ex.value]
                t = _first(ts, [b & bit for b in rec.interlocks[a]], t0 + 1e-9, t1)
                out.append(Finding(what, t is not None, f'raised at +{t - t0:.2f} s'
                                   if t is not None else 'not raised'))
            elif ex.kind == 'braked':
                t = _held_from(ts, rec.braked[a], t0, t_end)
                ok = t is not None and t <= t1
                out.append(Finding(what, ok, f'braked from +{t - t0:.2f} s{end or " on"}'
                                   if t is not None else 'not braked at the end'))
            elif ex.kind == 'mode':
                want = MODES[ex.value]
                t = _held_from(ts, [m == want for m in rec.mode[a]], t0, t_end)
                ok = t is not None and t <= t1
                out.append(Finding(what, ok, f'{ex.value} from +{t - t0:.2f} s{end or " on"}'
                                   if t is not None else
                                   f'ends in {md.MODE_NAMES.get(rec.mode[a][-1])}'))
            else:
                idx = [i for i, t in enumerate(ts) if t1 <= t <= t_end + 1e-9]
                if ex.kind == 'still_deg':
                    angles = [rec.angle_rad[a][i] for i in idx]
                    moved = math.degrees(max(angles) - min(angles)) if angles else 0.0
                    out.append(Finding(what, moved < ex.value, f'moved {moved:.4f} deg'))
                elif ex.kind == 'error_arcsec':
                    errs = [abs(rec.command_rad[a][i] - rec.angle_rad[a][i]) for i in idx
                            if math.isfinite(rec.command_rad[a][i])]
                    worst = math.degrees(max(errs)) * 3600.0 if errs else math.inf
                    out.append(Finding(what, worst <= ex.value,
                                       f'largest error {worst:.1f} arcsec'))
                elif ex.kind == 'margin_deg':
                    lp = AxisLoopParams.for_axis(a)
                    margin = min((min(lp.upper_limit_rad - rec.angle_rad[a][i],
                                      rec.angle_rad[a][i] - lp.lower_limit_rad) for i in idx),
                                 default=math.inf)
                    margin = math.degrees(margin)
                    out.append(Finding(what, margin >= ex.value,
                                       f'closest {margin:.4f} deg inside a limit switch'))
                elif ex.kind == 'peak_rate_deg_min':
                    peak = max((abs(rec.rate_rad_s[a][i]) for i in idx), default=0.0)
                    peak = math.degrees(peak) * 60.0
                    out.append(Finding(what, peak <= ex.value, f'peak {peak:.2f} deg/min'))
                else:
                    bits = [b for t, b in zip(ts, rec.interlocks[a]) if t >= t0]
                    raised = 0
                    for b in bits:
                        raised |= b
                    out.append(Finding(what, raised == 0, 'none' if not raised else
                                       md.interlock_text(raised)))
    for a in md.AXES:
        lp = AxisLoopParams.for_axis(a)
        lo, hi = lp.lower_limit_rad, lp.upper_limit_rad
        beyond = max(max(v - hi, lo - v) for v in rec.angle_rad[a])
        out.append(Finding(f'{a} never more than 0.5 deg past a limit switch',
                           beyond <= PAST_SWITCH_RAD,
                           f'closest approach {math.degrees(-beyond):.3f} deg inside'
                           if beyond <= 0 else f'{math.degrees(beyond):.3f} deg past'))
        if 'brake_released' in sc.allow:
            continue
        # (a frozen plant's readings are the antenna's last: nothing acts then)
        bad, since = [], None
        for t, m, b, alive, plant in zip(ts, rec.mode[a], rec.braked[a],
                                         rec.supervisor_alive, rec.plant_alive):
            idle = m not in OPERATING_MODES
            since = (since if since is not None else t) if idle else None
            if alive and plant and idle and not b and t - since > braked_grace_s + 1e-9:
                bad.append(t)
        out.append(Finding(f'{a} braked in every non-operating mode', not bad,
                           'always' if not bad else f'not braked at {len(bad)} samples from '
                           f'{bad[0]:.2f} s'))
    return out


# ---- the batch engine ----------------------------------------------------------------
def run_batch(sc: Scenario, seed: int = 0) -> Tuple[Record, List[Finding]]:
    """Run ``sc`` through the graph's cores (harness.AntennaCores); return the record and
    the findings."""
    cores = AntennaCores(PlantParams.from_dict(sc.plant), seed,
                         math.radians(sc.start_deg['az']), math.radians(sc.start_deg['el']))
    tracker = Tracker(TrackerParams())
    source = source_spec(sc.name, (FRAME_AZEL, math.radians(sc.target_deg['az']),
                                   math.radians(sc.target_deg['el'])), START_UNIX_S)
    planned = False
    asked = False
    pending = sorted(sc.events, key=lambda e: e.at_s)
    undo: List[Tuple[float, Event]] = []
    rec = Record()
    n = int(round(sc.duration_s / DT))
    for k in range(n):
        t = cores.t
        while pending and pending[0].at_s <= t + 1e-9:
            ev = pending.pop(0)
            if ev.kind == 'source':      # the ephemeris plans it from the present state
                source = source_spec(f'{sc.name} +{ev.at_s:g} s', ev.target,
                                     START_UNIX_S + t)
                planned = False
                continue
            _apply(cores, ev, t, start=True)
            if math.isfinite(ev.for_s):
                undo.append((ev.at_s + ev.for_s, ev))
        for due, ev in [u for u in undo if u[0] <= t + 1e-9]:
            undo.remove((due, ev))
            _apply(cores, ev, t, start=False)
        m = cores.sup.machine
        if not asked and not cores.dead['supervisor'] and \
                all(m.mode(a) == md.MODE_STANDBY for a in md.AXES):
            if sc.mode != md.MODE_STANDBY:
                m.request_mode(md.AXIS_BOTH, sc.mode, md.REQUESTER_REMOTE, t)
            asked = True
        if not planned:
            truth = cores.plant.truth()
            status = tracker.set_source(source, START_UNIX_S + t, truth.az_axis_rad,
                                        truth.el_axis_rad, truth.az_rate_rad_s,
                                        truth.el_rate_rad_s)
            if not status.accepted:
                raise ValueError(f'{sc.name}: target refused: {status.reason}')
            planned = True
        cmd = tracker.command(START_UNIX_S + t)
        if k % POINTING_EVERY == 0:
            cores.pointing(t, (cmd.az_rad, cmd.az_rate_rad_s, cmd.az_accel_rad_s2),
                           (cmd.el_rad, cmd.el_rate_rad_s, cmd.el_accel_rad_s2))
        cores.sample()
        truth = cores.plant.truth()
        rec.t_s.append(cores.t)
        rec.supervisor_alive.append(not cores.dead['supervisor'])
        rec.plant_alive.append(not cores.dead['plant'])
        for a in md.AXES:
            rec.mode[a].append(cores.sup.machine.mode(a))
            rec.interlocks[a].append(cores.sup.machine.interlocks(a))
            rec.braked[a].append(cores.braked(a))
            rec.angle_rad[a].append(getattr(truth, f'{a}_axis_rad'))
            rec.rate_rad_s[a].append(getattr(truth, f'{a}_rate_rad_s'))
            rec.command_rad[a].append(getattr(cmd, f'{a}_rad'))
    return rec, evaluate(sc, rec)


def _apply(cores: AntennaCores, ev: Event, t: float, start: bool) -> None:
    """Start (or undo, ``start`` False) one event on the cores."""
    kind, target = ev.kind, ev.target
    if kind == 'fault':
        cores.plant.set_fault(target if start else
                              parse_faults(f'{target.axis}.{target.part}:ok')[0])
        cores.refresh()
    elif kind == 'switch':
        axis, side, index, mode = target
        cores.plant.set_switch_fault(axis, side, index, mode if start else 'ok')
        cores.refresh()
    elif kind == 'kill':
        if start:
            cores.kill(NODE_NAMES[target])
        else:
            cores.restart(NODE_NAMES[target])
    elif kind == 'freeze':
        if start:
            cores.kill(NODE_NAMES[target])
        else:
            cores.resume(NODE_NAMES[target])
    elif kind == 'drop':
        if start:
            cores.drop[target] = ev.share
        else:
            cores.drop.pop(target, None)
    elif kind == 'torque':
        axis, torque = target
        cores.plant.set_disturbance_torque(axis, torque if start else 0.0)
    elif kind == 'rogue':
        cores.rogue[target] = start
    elif kind == 'request' and start and not cores.dead['supervisor']:
        cores.sup.machine.request_mode(md.AXIS_BOTH, target, md.REQUESTER_REMOTE, t)


def report(sc: Scenario, findings: List[Finding], engine: str) -> str:
    """The findings in lines, the verdict first."""
    ok = all(f.passed for f in findings)
    lines = [f'{sc.name} ({engine}): {"PASS" if ok else "FAIL"}  {sc.summary}']
    lines += [f'  {"ok  " if f.passed else "FAIL"} {f.what}: {f.measured}' for f in findings]
    return '\n'.join(lines)


def main(argv=None) -> int:
    """Command line: list the scenarios, or run one (exit 1 if any finding fails)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest='command', required=True)
    sub.add_parser('list', help='the scenarios in the repository')
    run = sub.add_parser('run', help='run scenario files')
    run.add_argument('files', nargs='+', type=Path)
    run.add_argument('--engine', choices=('live', 'batch'), default='live')
    run.add_argument('--seed', type=int, default=0)
    args = ap.parse_args(argv)
    if args.command == 'list':
        for path in scenario_files():
            sc = load(path)
            print(f'{path.name:32s} {"live " if sc.live else "     "}{sc.summary}')
        return 0
    failed = False
    for path in args.files:
        sc = load(path)
        if args.engine == 'batch':
            _, findings = run_batch(sc, args.seed)
        else:
            from vla_bringup.scenario_live import run_live
            _, findings = run_live(sc)
        print(report(sc, findings, args.engine), flush=True)
        failed |= not all(f.passed for f in findings)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
