"""The array controller's core: named subarrays of antennas, what each antenna last said,
and when a whole subarray is on source (issue 12 item 1).

Pure (no rclpy): ``vla_ephemeris.array_node`` wires it to each antenna's latched
``antenna_status`` and ``source_status`` and its ``set_source`` service. An antenna is
known by its graph namespace (``/ea01``). An antenna that refuses a source, or does not
answer, or falls silent, is reported as such and holds up no other: a subarray is on
source when every one of its antennas is, and each antenna's state is its own. Whether an
antenna is on source is its own judgement (its ephemeris' SourceStatus.on_source: both
encoders measured within its tolerance of the command, ``OnSourceWatch``), so a slew still
under way, after a resume or to a far source, is not on source yet.
"""

from dataclasses import dataclass, field
import math
import re
from typing import Dict, List, Optional, Sequence, Tuple

from .tracker import STATE_STOPPED, STATE_TRACKING, shown_name  # noqa: F401  (re-exported)

# AxisStatus.MODE_REMOTE_POSITION and the SourceStatus states (vla_interfaces; the core
# needs no ROS import; test_ephemeris_array checks they agree)
MODE_STANDBY = 3
MODE_REMOTE_POSITION = 6
NO_STATE = 255                    # no source_status heard yet
# AntennaStatus.STOW_NONE and STOW_CAUSE_WIND / _CONTACT: a stow the array controller may
# release by itself (``resume_after_stow``): one caused by nothing but wind and contact
STOW_NONE = 0
RESUMABLE_CAUSES = 1 | 2
RESUME_RETRY_S = 10.0             # [s] between two resume attempts on one antenna
# [s] a released antenna back in standby within this is put back in remote position; one
# held longer (an interlock, a crew at work) is left in standby (chosen: the pins come out
# at the next drive enable and the start-up hold is 2 s)
REENGAGE_WITHIN_S = 30.0

_NAME = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
_NAMESPACE = re.compile(r'^(/[A-Za-z][A-Za-z0-9_]*)+$')


def parse_subarrays(entries: Sequence[str]) -> Dict[str, Tuple[str, ...]]:
    """Subarrays from ``NAME=/ns1,/ns2`` entries (the node's ``subarrays`` parameter).

    Raises
    ------
    ValueError
        On a malformed entry, a bad name or namespace, an empty subarray, a name given
        twice or an antenna in two subarrays; the message names the entry.
    """
    out: Dict[str, Tuple[str, ...]] = {}
    owner: Dict[str, str] = {}
    for entry in entries:
        if '=' not in entry:
            raise ValueError(f'subarray {entry!r}: must be NAME=/ns1,/ns2')
        name, _, members = (x.strip() for x in entry.partition('='))
        if not _NAME.match(name):
            raise ValueError(f'subarray {entry!r}: name {name!r} must be a letter then '
                             'letters, digits or _')
        if name in out:
            raise ValueError(f'subarray {name!r} is given twice')
        antennas = tuple(m.strip().rstrip('/') for m in members.split(',') if m.strip())
        if not antennas:
            raise ValueError(f'subarray {name!r} has no antenna')
        for ns in antennas:
            if not _NAMESPACE.match(ns):
                raise ValueError(f'subarray {name!r}: {ns!r} is not a namespace like /ea01')
            if ns in owner:
                raise ValueError(f'antenna {ns} is in subarrays {owner[ns]!r} and {name!r}')
            owner[ns] = name
        out[name] = antennas
    return out


def replaces(sampled_s: float, last_s: float, now_s: float) -> bool:
    """Whether a report sampled at ``sampled_s`` [s] replaces the last one taken, sampled at
    ``last_s``: it is not older, or the last one is later than ``now_s`` (this clock stepped
    back past it, and reports before the step say nothing of the time after it)."""
    return not sampled_s < last_s or now_s < last_s


@dataclass
class AntennaView:
    """What the array controller last heard from one antenna (ArrayAntenna's fields)."""

    ns: str
    subarray: str
    # [s] when its last antenna_status was sampled (its stamp; never after its receipt)
    heard_s: float = -math.inf
    source: str = ''
    source_state: int = NO_STATE
    az_mode: int = 0
    el_mode: int = 0
    az_interlocks: int = 0
    el_interlocks: int = 0
    set_at_s: float = math.nan            # [s] when its source sets (now + time_to_set)
    last_accepted: bool = False
    message: str = ''
    stow_state: int = STOW_NONE
    stow_causes: int = 0
    stow_reason: str = ''
    stow_release_allowed: bool = False
    resume_tried_s: float = -math.inf     # [s] the last resume attempt
    reengage_by_s: float = -math.inf      # [s] released: remote position if in standby by then
    # its ephemeris' SourceStatus.on_source for the track in force: both encoders measured
    # within its tolerance of the command (vla_ephemeris.tracker.OnSourceWatch)
    measured_on_source: bool = False
    az_error_rad: float = math.nan        # [rad] the servos' last reported tracking error
    el_error_rad: float = math.nan
    az_diag_s: float = math.nan           # [s] when that diagnostics was sampled (NaN: unknown)
    el_diag_s: float = math.nan
    # the servos' word in that diagnostics: holding position, their remote command stale
    # (the pointing stream stopped: a killed ephemeris, a lost link)
    az_command_stale: bool = True
    el_command_stale: bool = True

    def responding(self, now_s: float, stale_after_s: float) -> bool:
        """An antenna_status sampled within ``stale_after_s`` before ``now_s`` (one sampled
        after it is from before a backward step of this clock: no sign of life now)."""
        return 0.0 <= now_s - self.heard_s <= stale_after_s

    def on_source(self, now_s: float, stale_after_s: float) -> bool:
        """Responding, its ephemeris says on source (measured: the antenna's own rule), both
        axes in remote position by its antenna_status, and both servos following a live
        pointing stream by their diagnostics within ``stale_after_s`` (an ephemeris that
        stops sends no more source_status: its last "on source" would stand for ever while
        the antenna held still; review finding, 366 arcsec off 30 s after a kill)."""
        return (self.responding(now_s, stale_after_s)
                and self.measured_on_source
                and self.az_mode == MODE_REMOTE_POSITION
                and self.el_mode == MODE_REMOTE_POSITION
                and self.following(now_s, stale_after_s))

    def following(self, now_s: float, stale_after_s: float) -> bool:
        """Both servos' diagnostics sampled within ``stale_after_s`` before ``now_s`` say
        their remote command is fresh."""
        return all(0.0 <= now_s - sampled <= stale_after_s and not stale for sampled, stale in (
            (self.az_diag_s, self.az_command_stale), (self.el_diag_s, self.el_command_stale)))

    def time_to_set_s(self, now_s: float) -> float:
        """[s] until its source sets (inf: never; NaN: no source)."""
        return self.set_at_s - now_s if math.isfinite(self.set_at_s) else self.set_at_s


@dataclass
class CommandResult:
    """The answers of one subarray to one source."""

    subarray: str
    antennas: Tuple[str, ...]
    accepted: Tuple[bool, ...]
    reasons: Tuple[str, ...]

    @property
    def success(self) -> bool:
        """Every antenna accepted."""
        return all(self.accepted)

    def summary(self, source: str) -> str:
        """The answers in words (a name no antenna would take shown cut and escaped)."""
        n, ok = len(self.accepted), sum(self.accepted)
        text = f'subarray {self.subarray}: {ok} of {n} antennas accepted {shown_name(source)!r}'
        answers = zip(self.antennas, self.accepted, self.reasons)
        refused = [f'{a}: {r}' for a, good, r in answers if not good]
        return text + ('; refused ' + '; '.join(refused) if refused else '')


@dataclass
class ArrayCore:
    """Subarrays, the view of every antenna, and the subarrays' on-source events.

    An antenna's report counts from when it was sampled (its stamp), not when it arrived:
    a controller that stalls (frozen, overloaded) takes its backlog oldest first, and a
    report that sat in a socket buffer for a minute would otherwise read as fresh (seen: a
    thawed controller read its subarray on source from reports sampled before its freeze,
    while the antennas were stowed). The hosts share one clock (NTP or PTP, as the site's
    time); a stamp after the receipt counts as the receipt.

    Every time the core takes is on one time line, the receiver's: the node gives its
    steady clock live (``vla_common.stamps.sampled_on_receipt_timeline`` puts each stamp on
    it at the receipt), so staleness, the resume retry and the time to set run on elapsed
    time, not on the system clock that NTP may step.
    """

    subarrays: Dict[str, Tuple[str, ...]]
    stale_after_s: float = 3.0
    antennas: Dict[str, AntennaView] = field(default_factory=dict)
    _on_source: Dict[str, bool] = field(default_factory=dict)

    def __post_init__(self):
        """Build a view per antenna; validate the staleness window."""
        if not (math.isfinite(self.stale_after_s) and self.stale_after_s > 0.0):
            raise ValueError(f'stale_after_s={self.stale_after_s!r} must be finite and > 0')
        for name, members in self.subarrays.items():
            for ns in members:
                self.antennas[ns] = AntennaView(ns, name)
            self._on_source[name] = False

    def members(self, subarray: str) -> Tuple[str, ...]:
        """The namespaces of ``subarray``.

        Raises
        ------
        ValueError
            For an unknown subarray, naming the known ones.
        """
        if subarray not in self.subarrays:
            known = ', '.join(sorted(self.subarrays)) or 'none'
            raise ValueError(f'unknown subarray {shown_name(subarray)!r} (known: {known})')
        return self.subarrays[subarray]

    def antenna_status(self, ns: str, now_s: float, az_mode: int, el_mode: int,
                       az_interlocks: int, el_interlocks: int, message: str,
                       stow: Tuple[int, int, str, bool] = (STOW_NONE, 0, '', False),
                       sampled_s: float = math.nan) -> bool:
        """An antenna_status of ``ns`` sampled at ``sampled_s`` [s] (its stamp; NaN: at its
        receipt) and received at ``now_s`` [s]; ``stow``: its stow state, causes, reason
        and whether a release would be taken. One sampled before the last taken is
        dropped: return whether it was taken."""
        v = self.antennas[ns]
        sampled = now_s if not math.isfinite(sampled_s) else min(sampled_s, now_s)
        if not replaces(sampled, v.heard_s, now_s):
            return False
        v.heard_s = sampled
        v.stow_state, v.stow_causes, v.stow_reason, v.stow_release_allowed = (
            int(stow[0]), int(stow[1]), str(stow[2]), bool(stow[3]))
        if v.stow_causes & ~RESUMABLE_CAUSES:
            # stowed by someone else (an operator, a pin found in) since its release: the
            # release's "back to remote position" is over (review finding: a crew's
            # release two hours later put the antenna in remote position)
            v.reengage_by_s = -math.inf
        v.az_mode, v.el_mode = int(az_mode), int(el_mode)
        v.az_interlocks, v.el_interlocks = int(az_interlocks), int(el_interlocks)
        if message:
            v.message = message
        return True

    def source_status(self, ns: str, now_s: float, name: str, state: int, accepted: bool,
                      reason: str, time_to_set_s: float, on_source: bool = False) -> None:
        """A source_status of ``ns`` received at ``now_s`` [s]: the track in force, and
        whether the antenna measured itself on it (``on_source``)."""
        v = self.antennas[ns]
        if accepted:
            v.source, v.source_state = name, int(state)
            v.measured_on_source = bool(on_source)
            v.set_at_s = math.nan if math.isnan(time_to_set_s) else now_s + time_to_set_s
        if reason:
            v.message = reason

    def answers(self, subarray: str,
                answers: Dict[str, Optional[Tuple[bool, str]]]) -> CommandResult:
        """Each antenna's answer to a command other than a source (a stow or a release;
        None: it did not answer), its reason kept as the antenna's message."""
        members = self.members(subarray)
        accepted, reasons = [], []
        for ns in members:
            ok, why = answers.get(ns) or (False, 'no answer')
            if why:
                self.antennas[ns].message = why
            accepted.append(bool(ok))
            reasons.append('' if ok else why)
        return CommandResult(subarray, members, tuple(accepted), tuple(reasons))

    def command_result(self, subarray: str, source: str,
                       answers: Dict[str, Optional[Tuple[bool, str]]]) -> CommandResult:
        """Record each antenna's answer to ``source`` (None: it did not answer)."""
        members = self.members(subarray)
        accepted, reasons = [], []
        for ns in members:
            answer = answers.get(ns)
            ok, why = answer if answer is not None else (
                False, 'no answer from its set_source service')
            v = self.antennas[ns]
            v.last_accepted = bool(ok)
            v.message = why if why else ('accepted ' + repr(shown_name(source)) if ok else '')
            accepted.append(bool(ok))
            reasons.append(why if not ok else '')
        return CommandResult(subarray, members, tuple(accepted), tuple(reasons))

    def to_resume(self, now_s: float) -> List[str]:
        """The antennas whose stow the controller may release now (``resume_after_stow``):
        responding, stowed for wind or lost contact only, the release allowed, not tried
        within RESUME_RETRY_S; each returned is marked as tried."""
        out = []
        for ns, v in self.antennas.items():
            if (v.responding(now_s, self.stale_after_s) and v.stow_state != STOW_NONE
                    and v.stow_causes and not v.stow_causes & ~RESUMABLE_CAUSES
                    and v.stow_release_allowed
                    and now_s - v.resume_tried_s >= RESUME_RETRY_S):
                v.resume_tried_s = now_s
                out.append(ns)
        return out

    def servo_diagnostic(self, hardware_id: str, values: Dict[str, str],
                         sampled_s: float = math.nan, now_s: float = math.inf) -> bool:
        """A servo's /diagnostics status (``hardware_id`` ``ea01/az_drive``, its key-value
        pairs, sampled at ``sampled_s`` [s]: its stamp, NaN unknown; received at ``now_s``):
        take its ``error_rad`` and ``command_stale`` (stale unless it says 'False') for
        that antenna and axis;
        return True if taken (another antenna's, the supervisor's, a malformed one or one
        sampled before the last taken (``replaces``): False, nothing changes)."""
        antenna, _, part = hardware_id.rpartition('/')
        axis = part[:-len('_drive')] if part.endswith('_drive') else ''
        v = self.antennas.get('/' + antenna)
        if v is None or axis not in ('az', 'el') or 'error_rad' not in values:
            return False
        try:
            error = float(values['error_rad'])
        except ValueError:
            return False
        # unstamped: at its receipt; a clock a little ahead: counts as the receipt
        sampled_s = now_s if not math.isfinite(sampled_s) else min(sampled_s, now_s)
        if not replaces(sampled_s, getattr(v, f'{axis}_diag_s'), now_s):
            return False
        setattr(v, f'{axis}_diag_s', float(sampled_s))
        setattr(v, f'{axis}_error_rad', error)
        setattr(v, f'{axis}_command_stale', values.get('command_stale') != 'False')
        return True

    def released(self, ns: str, now_s: float) -> None:
        """``ns`` took a release at ``now_s`` [s]: put it back in remote position once both
        axes are in standby (the pins out, the stow interlock cleared), if that is within
        REENGAGE_WITHIN_S and nobody else stows it meanwhile."""
        self.antennas[ns].reengage_by_s = now_s + REENGAGE_WITHIN_S

    def to_reengage(self, now_s: float) -> List[str]:
        """The released antennas in standby with no stow by their time (each returned
        once; one not there in time is dropped)."""
        out = []
        for ns, v in self.antennas.items():
            if now_s > v.reengage_by_s:
                v.reengage_by_s = -math.inf
            elif v.stow_state == STOW_NONE and v.az_mode == v.el_mode == MODE_STANDBY:
                v.reengage_by_s = -math.inf
                out.append(ns)
        return out

    def subarray_on_source(self, subarray: str, now_s: float) -> bool:
        """Every antenna of ``subarray`` on source."""
        return all(self.antennas[ns].on_source(now_s, self.stale_after_s)
                   for ns in self.members(subarray))

    def events(self, now_s: float) -> List[str]:
        """The subarrays that came on source, or left it, since the last call, in words."""
        out = []
        for name in self.subarrays:
            now_on = self.subarray_on_source(name, now_s)
            if now_on != self._on_source[name]:
                self._on_source[name] = now_on
                members = ', '.join(self.subarrays[name])
                if now_on:
                    out.append(f'subarray {name}: every antenna on source ({members})')
                else:
                    off = [ns for ns in self.subarrays[name]
                           if not self.antennas[ns].on_source(now_s, self.stale_after_s)]
                    out.append(f'subarray {name}: off source ({", ".join(off)})')
        return out
