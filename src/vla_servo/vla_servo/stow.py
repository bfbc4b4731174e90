"""Stow: on high wind, on lost contact with the central computer, or on an operator's word.

Pure core (no rclpy, no clock: every call takes ``t_s``); the supervisor runs it
(``Supervisor.anemometer``, ``.heartbeat``, ``.request_stow``) beside its mode machine.

Rules (all numbers are :class:`StowParams`):

* Wind [spec 3.2.7.1: the drive operates in 20 mph gusting to 30 mph]. The anemometer's
  mean speed above ``wind_stow_mean_m_s`` or its gust above ``wind_stow_gust_m_s``, lasting
  ``wind_holdoff_s``, stows. The wind counts as fallen once the mean is below
  ``wind_resume_mean_m_s`` and the gust below ``wind_resume_gust_m_s`` for
  ``wind_resume_hold_s`` (the hysteresis); an anemometer silent for ``wind_timeout_s``
  does not stow by itself, but a wind stow is not released on no data.
* Contact. The central computer's heartbeat arms the check when first heard (an antenna
  run on its own has no central computer). No heartbeat for ``heartbeat_hold_s`` (T1):
  the axes in remote position hold (standby, brakes set) and remote position is refused;
  for ``heartbeat_stow_s`` (T2): stow, unless the local control unit holds authority (its
  modes do not depend on the central computer, spec 3.2.2.1): then once it releases it.
  ``heartbeat_hold_s`` 0 turns the check off.
* The stow. Every axis with a stow position (``az_stow_rad``, ``el_stow_rad``; NaN: that
  axis sets its brakes where it stands) slews there in MODE_STOW under the servo's shaped
  reference (20 deg/min, 15 deg/min^2); once within ``pin_window_rad`` and slower than
  ``pin_rate_rad_s`` for ``pin_settle_s`` its stow pin is commanded in (spec 3.2.7.5); the
  pin is the stow interlock, so the axis drops to pre-standby with its brakes set. Stowed:
  every such pin in and every axis braked. Until released, every mode request but
  emergency off and power off is refused with the stow's reason. A supervisor that starts
  (or restarts) and senses a stow pin in takes the antenna as stowed, until released: its
  pin commands are PIN_HOLD until then, so a restart never pulls a pin.
* The release (``request_stow(False)``) withdraws the pins (PIN_WITHDRAW until each is
  sensed out); the axes come back to standby
  by themselves (the interlock clears) and wait for a mode request. It is refused while a
  cause lasts (the wind has not fallen, no heartbeat), and to the central computer while
  the local control unit holds authority. The local control unit may release a stow for
  lost contact without the heartbeat (the antenna is then its own until the heartbeat comes
  back and is lost again).
"""

from dataclasses import dataclass, fields
import math
from typing import Dict, List, Optional

from vla_common.units import MPH_M_S
from vla_servo.axis_loop import MODE_STOW
from vla_servo.modes import (AUTHORITY_LOCAL, AXES, INTERLOCK_STOW, Lasting, NOTES_KEPT,
                             REQUESTER_LOCAL, REQUESTER_NAMES)

MPH = MPH_M_S                    # [m/s] per mph
STOW_NONE, STOW_SLEWING, STOW_STOWED = 0, 1, 2            # AntennaStatus.STOW_*
STOW_NAMES = {STOW_NONE: 'not stowed', STOW_SLEWING: 'stowing', STOW_STOWED: 'stowed'}
CONTACT_UNARMED, CONTACT_OK, CONTACT_HOLD, CONTACT_LOST = 0, 1, 2, 3  # AntennaStatus.CONTACT_*
CAUSE_WIND, CAUSE_CONTACT, CAUSE_OPERATOR, CAUSE_FOUND = 'wind', 'contact', 'operator', 'found'
CAUSE_BITS = {CAUSE_WIND: 1, CAUSE_CONTACT: 2, CAUSE_OPERATOR: 4, CAUSE_FOUND: 8}
#                                                    AntennaStatus.STOW_CAUSE_*
PIN_HOLD, PIN_INSERT, PIN_WITHDRAW = 0, 1, 2                # DriveEnable.PIN_*


@dataclass(frozen=True)
class StowParams:
    """Thresholds and times of the stow (module docstring; supervisor parameters of the
    same names). Speeds [m/s], times [s], angles [rad]."""

    wind_stow_mean_m_s: float = 20.0 * MPH       # spec 3.2.7.1: operable in 20 mph ...
    wind_stow_gust_m_s: float = 30.0 * MPH       # ... gusting to 30 mph
    wind_resume_mean_m_s: float = 15.0 * MPH     # chosen: 5 mph of hysteresis
    wind_resume_gust_m_s: float = 25.0 * MPH
    wind_holdoff_s: float = 10.0                 # chosen: above a threshold this long
    wind_resume_hold_s: float = 600.0            # chosen: fallen for 10 min
    wind_timeout_s: float = 10.0                 # chosen: no reading this long: unknown
    heartbeat_hold_s: float = 10.0               # T1, chosen (0: no contact check)
    heartbeat_stow_s: float = 60.0               # T2, chosen
    az_stow_rad: float = math.nan                # the azimuth holds where it stands
    el_stow_rad: float = math.pi / 2.0           # spec 3.2.7.5: the zenith
    pin_window_rad: float = math.radians(0.05)   # chosen: half the pin's 0.1 deg fit
    pin_rate_rad_s: float = math.radians(0.2) / 60.0   # chosen: 1 % of 20 deg/min
    pin_settle_s: float = 1.0                    # chosen

    def __post_init__(self):
        """Validate; raise ValueError naming the value and its valid range."""
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name.endswith('_stow_rad'):
                if not (math.isnan(v) or math.isfinite(v)):
                    raise ValueError(f'{f.name}={v!r} must be finite or NaN (no stow slew)')
            elif not (math.isfinite(v) and v >= 0.0) or (
                    v == 0.0 and f.name not in ('heartbeat_hold_s', 'pin_settle_s',
                                                'wind_holdoff_s')):
                raise ValueError(f'{f.name}={v!r} must be finite and > 0')
        if not self.wind_resume_mean_m_s < self.wind_stow_mean_m_s:
            raise ValueError('wind_resume_mean_m_s must be below wind_stow_mean_m_s')
        if not self.wind_resume_gust_m_s < self.wind_stow_gust_m_s:
            raise ValueError('wind_resume_gust_m_s must be below wind_stow_gust_m_s')
        if self.heartbeat_hold_s > 0.0 and not self.heartbeat_stow_s > self.heartbeat_hold_s:
            raise ValueError('heartbeat_stow_s (T2) must exceed heartbeat_hold_s (T1)')

    def stow_rad(self, axis: str) -> float:
        """[rad] where a stow takes ``axis`` (NaN: it brakes where it stands)."""
        return getattr(self, f'{axis}_stow_rad')


class WindWatch:
    """The anemometer against the stow and resume thresholds, with the hold-off and the
    hysteresis (module docstring)."""

    def __init__(self, params: StowParams):
        """Build with no reading."""
        self.params = params
        self.mean_m_s = math.nan
        self.gust_m_s = math.nan
        self._t: Optional[float] = None
        self._high = Lasting()
        self._low = Lasting()
        self.too_high = False        # above a stow threshold for the hold-off
        self._fallen = False         # below both resume thresholds for the resume hold

    def reading(self, t_s: float, mean_m_s: float, gust_m_s: float) -> str:
        """Take a reading at ``t_s`` [s]; return why it is refused ('' if taken)."""
        if not (math.isfinite(mean_m_s) and math.isfinite(gust_m_s)
                and 0.0 <= mean_m_s <= gust_m_s):
            return (f'anemometer reading refused: mean {mean_m_s!r}, gust {gust_m_s!r} m/s '
                    '(need 0 <= mean <= gust, finite)')
        p = self.params
        self._t, self.mean_m_s, self.gust_m_s = t_s, float(mean_m_s), float(gust_m_s)
        high = mean_m_s > p.wind_stow_mean_m_s or gust_m_s > p.wind_stow_gust_m_s
        self.too_high = self._high.held(t_s, high, p.wind_holdoff_s)
        low = mean_m_s < p.wind_resume_mean_m_s and gust_m_s < p.wind_resume_gust_m_s
        self._fallen = self._low.held(t_s, low, p.wind_resume_hold_s)
        return ''

    def fresh(self, t_s: float) -> bool:
        """A reading within ``wind_timeout_s``."""
        return self._t is not None and t_s - self._t <= self.params.wind_timeout_s

    def fallen(self, t_s: float) -> bool:
        """The wind is known to have stayed below the resume thresholds long enough."""
        return self._fallen and self.fresh(t_s)

    def describe(self) -> str:
        """The last reading in words (mph, as the specification states its limits)."""
        if self._t is None:
            return 'no anemometer reading'
        p = self.params
        return (f'wind mean {self.mean_m_s / MPH:.1f} mph (stow above '
                f'{p.wind_stow_mean_m_s / MPH:.0f}), gust {self.gust_m_s / MPH:.1f} mph '
                f'(stow above {p.wind_stow_gust_m_s / MPH:.0f})')


class ContactWatch:
    """The central computer's heartbeat against T1 and T2 (module docstring)."""

    def __init__(self, params: StowParams):
        """Build unarmed (no heartbeat heard)."""
        self.params = params
        self.last_s: Optional[float] = None

    def heartbeat(self, t_s: float) -> None:
        """A heartbeat received at ``t_s`` [s]."""
        if math.isfinite(t_s):
            self.last_s = t_s

    def age_s(self, t_s: float) -> float:
        """[s] since the last heartbeat (inf: none yet)."""
        return math.inf if self.last_s is None else max(0.0, t_s - self.last_s)

    def state(self, t_s: float) -> int:
        """CONTACT_* at ``t_s``."""
        p = self.params
        if p.heartbeat_hold_s <= 0.0 or self.last_s is None:
            return CONTACT_UNARMED
        age = self.age_s(t_s)
        if age > p.heartbeat_stow_s:
            return CONTACT_LOST
        if age > p.heartbeat_hold_s:
            return CONTACT_HOLD
        return CONTACT_OK


class StowCore:
    """The stow's causes, its state and the pin commands of both axes.

    :meth:`update` is called after every change of the mode machine's inputs with the
    machine, the time and the last sensed position and rate of each axis; it asks the
    machine for the stow slew and the holds, and says which pins to command.
    """

    def __init__(self, params: StowParams):
        """Build with no cause, pins not commanded."""
        self.params = params
        self.wind = WindWatch(params)
        self.contact = ContactWatch(params)
        self.causes: Dict[str, str] = {}         # cause -> its reason in words
        self.pins = {a: PIN_HOLD for a in AXES}  # pin commands (DriveEnable.<axis>_stow_pin)
        self._sensed_once = {a: False for a in AXES}
        self.state = STOW_NONE
        self._settled = {a: Lasting() for a in AXES}
        self._contact_state = CONTACT_UNARMED
        self._contact_waived = False      # a local release of a contact stow, until contact
        self.notes: List[str] = []

    @property
    def stowing(self) -> bool:
        """A stow is in force (slewing or stowed)."""
        return bool(self.causes)

    @property
    def cause_bits(self) -> int:
        """The causes in force as AntennaStatus.STOW_CAUSE_* bits."""
        return sum(CAUSE_BITS[c] for c in self.causes)

    @property
    def reason(self) -> str:
        """Why it stows, in words ('' when not stowing)."""
        return '; '.join(self.causes.values())

    def release_refusal(self, t_s: float, requester: int, authority: int,
                        only_causes: int = 0) -> str:
        """Why a release would be refused now ('' if it would be taken); ``only_causes``
        (CAUSE_BITS, 0: any): refused if the stow has a cause outside them (the array
        controller's resume of a wind or contact stow must not end an operator's stow
        that came meanwhile: review finding)."""
        if not self.stowing:
            return 'not stowed'
        if requester not in REQUESTER_NAMES:
            return f'unknown requester {requester!r}: 0 remote, 1 local'
        outside = [c for c in self.causes if only_causes and not CAUSE_BITS[c] & only_causes]
        if outside:
            return f'the stow has a cause this release may not end: {", ".join(outside)}'
        if requester != REQUESTER_LOCAL and authority == AUTHORITY_LOCAL:
            return 'the local control unit holds command authority'
        if CAUSE_WIND in self.causes and not self.wind.fallen(t_s):
            p = self.params
            return (f'the wind has not stayed below {p.wind_resume_mean_m_s / MPH:.0f} mph '
                    f'mean and {p.wind_resume_gust_m_s / MPH:.0f} mph gust for '
                    f'{p.wind_resume_hold_s:g} s ({self.wind.describe()})')
        if CAUSE_CONTACT in self.causes and requester != REQUESTER_LOCAL and \
                self.contact.state(t_s) != CONTACT_OK:
            return (f'no heartbeat from the central computer for '
                    f'{self.contact.age_s(t_s):.1f} s')
        return ''

    def stow(self, cause: str, reason: str) -> bool:
        """Add a cause; return True if it starts a stow."""
        new = not self.causes
        if cause not in self.causes:
            self.notes.append(f'stow: {reason}')
        self.causes[cause] = reason
        if new:
            self.state = STOW_SLEWING
        return new

    def sensed(self, axis: str, pin_engaged: bool) -> None:
        """An axis sample's stow pin: the first one of each axis, with the pin in, takes the
        antenna as stowed (a restarted supervisor finds it so)."""
        if self._sensed_once[axis]:
            return
        self._sensed_once[axis] = True
        if pin_engaged:
            self.stow(CAUSE_FOUND, f'{axis} stow pin found in at start')
            self.pins[axis] = PIN_INSERT

    def release(self, t_s: float) -> None:
        """Forget every cause and withdraw the pins (at ``t_s``: a release without the
        heartbeat, the local unit's, waives the contact stow until contact returns)."""
        if self.contact.state(t_s) in (CONTACT_HOLD, CONTACT_LOST):
            self._contact_waived = True
        self.causes.clear()
        self.pins = {a: PIN_WITHDRAW for a in AXES}
        self.state = STOW_NONE
        self._settled = {a: Lasting() for a in AXES}

    def update(self, machine, t_s: float, position_rad: Dict[str, float],
               rate_rad_s: Dict[str, float]) -> None:
        """Judge the causes at ``t_s`` and drive the machine and the pins (class doc)."""
        p = self.params
        del self.notes[:-NOTES_KEPT]
        contact = self.contact.state(t_s)
        if contact == CONTACT_OK:
            self._contact_waived = False
        if contact != self._contact_state:
            age = self.contact.age_s(t_s)
            self.notes.append({CONTACT_OK: 'heartbeat from the central computer',
                               CONTACT_HOLD: f'no heartbeat for {age:.1f} s (T1 '
                               f'{p.heartbeat_hold_s:g} s): remote position held',
                               CONTACT_LOST: f'no heartbeat for {age:.1f} s (T2 '
                               f'{p.heartbeat_stow_s:g} s)',
                               CONTACT_UNARMED: 'contact check off'}[contact])
            self._contact_state = contact
        machine.remote_refusal = (
            f'no heartbeat from the central computer for {self.contact.age_s(t_s):.1f} s'
            if contact in (CONTACT_HOLD, CONTACT_LOST) else '')
        if contact in (CONTACT_HOLD, CONTACT_LOST):
            machine.hold_remote(f'no heartbeat for {self.contact.age_s(t_s):.1f} s')
        if self.wind.too_high and self.wind.fresh(t_s):
            self.stow(CAUSE_WIND, self.wind.describe())
        if contact == CONTACT_LOST and not self._contact_waived and \
                machine.authority != AUTHORITY_LOCAL:
            # the local control unit's modes "shall not depend on the central computer"
            # (spec 3.2.2.1): lost contact stows once it gives authority back
            self.stow(CAUSE_CONTACT, f'no heartbeat from the central computer for more '
                                     f'than {p.heartbeat_stow_s:g} s')
        machine.stow_refusal = f'stowing: {self.reason}' if self.stowing else ''
        if not self.stowing:
            for a in AXES:          # withdrawn: back to hold once the pin is sensed out
                if self.pins[a] == PIN_WITHDRAW and \
                        not machine.raw_interlocks(a) & INTERLOCK_STOW:
                    self.pins[a] = PIN_HOLD
            return
        done = True
        for a in AXES:
            target = p.stow_rad(a)
            pinned = bool(machine.raw_interlocks(a) & INTERLOCK_STOW)
            if math.isnan(target):
                machine.stow_axis(a, slew=False)
                done &= machine.brakes_set(a)
                continue
            if self.pins[a] == PIN_WITHDRAW:
                self.pins[a] = PIN_HOLD            # stowing again before the pin came out
            if not pinned and self.pins[a] != PIN_INSERT:
                machine.stow_axis(a, slew=True)
            pos, rate = position_rad.get(a, math.nan), rate_rad_s.get(a, math.nan)
            near = (math.isfinite(pos) and math.isfinite(rate)
                    and abs(pos - target) <= p.pin_window_rad
                    and abs(rate) <= p.pin_rate_rad_s)
            if self.pins[a] != PIN_INSERT and self._settled[a].held(
                    t_s, near and machine.mode(a) == MODE_STOW, p.pin_settle_s):
                self.pins[a] = PIN_INSERT
                self.notes.append(f'{a} at its stow position: stow pin commanded in')
            done &= pinned and machine.brakes_set(a)
        state = STOW_STOWED if done else STOW_SLEWING
        if state != self.state and state == STOW_STOWED:
            self.notes.append('stowed: pins in, brakes set')
        self.state = state
