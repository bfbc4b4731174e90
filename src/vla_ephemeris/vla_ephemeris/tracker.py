"""The ephemeris core: source -> feasible, limit-safe axis trajectory (issue 3).

Pipeline (no rclpy, no clock: every call takes the time), one module per step:

1. The sky track of a source (memo form HA/Dec, RA/Dec J2000 through pyerfa, or a fixed
   az/el: ``source``, ``sky_track``) is sampled on a plan grid (``plan_step_s``) from now
   to a day ahead plus the track.
2. The first visible stretch (sky elevation >= el_min + margin) is the track, cut to the
   requested duration and ``plan_horizon_s``. Sources that never rise are refused.
3. Samples whose rates or accelerations exceed ``keyhole_fraction`` of the drive limits
   (the zenith keyhole, memo Eq. 1.6-1.7: ``keyhole``) split the track into followable
   segments.
4. Each segment gets a branch (cable-wrap turns, over-the-top or not: ``wrap``) that keeps
   the whole segment - and the stop after it - inside travel, preferring the shortest slew
   (``branch_search``: for the first segment from the present position, for later ones from
   the end of the previous one: this is where switching over the top through a keyhole
   wins, because it turns the ~180 deg azimuth swing into a small move).
5. Each axis intercepts each segment time-optimally (``slew``) and then follows it; after
   the last segment it brakes to rest at full deceleration and holds (``planner`` builds
   the ``plan.TrackPlan``).

If no branch keeps a segment inside travel the track is cut where the axis could still stop
inside, and the status says so. ``command(t)`` never returns angles outside travel (a final
clip guards the plan and is counted in ``limit_clips``; the tests require it to stay 0).
:class:`Tracker` holds the plan in force: it validates sources, answers commands and the
status.
"""

import math
from dataclasses import dataclass, replace

import numpy as np
from vla_common.mount import SLEW_ACCEL_RAD_S2, SLEW_RATE_RAD_S, TRAVEL_RAD

from .astrometry import Site, Weather, VLA_HEIGHT_M, VLA_LAT_DEG, VLA_LON_DEG
from .geometry import max_elevation_rad
from .horizon import HorizonMask
from .plan import FollowPiece
from .planner import plan_fixed, plan_sky, stop_plan, travel_limits
from .pointing_model import NO_MODEL
from .sky_track import SkyTrack
from .source import FRAME_AZEL, FRAME_HADEC, FRAME_RADEC_J2000, FRAMES, SourceSpec
from .sun import position_refusal, sun_check
from .wrap import Branch, sky_direction
from vla_common.units import ARCSEC_RAD as _ARCSEC

# (re-exported: the tracker's users import the source and sky track from here too)
__all__ = ['FRAME_AZEL', 'FRAME_HADEC', 'FRAME_RADEC_J2000', 'FRAMES', 'NO_MODEL',
           'PointingSample', 'SkyTrack', 'SourceSpec', 'TrackStatus', 'Tracker',
           'TrackerParams']

STATE_IDLE = 0           # SourceStatus.STATE_*
STATE_SLEWING = 1
STATE_TRACKING = 2
STATE_UNREACHABLE = 3
STATE_KEYHOLE = 4
STATE_SET = 5
STATE_STOPPED = 6
# the plan's states in which the antenna should be on its source (following or holding)
ON_SOURCE_STATES = (STATE_TRACKING, STATE_STOPPED)

_DEG = math.pi / 180.0


class OnSourceWatch:
    """Whether the antenna is on its source, measured rather than planned.

    A plan says when the antenna should be tracking; an axis switched to remote position
    late, or held back by its reference shaper or by wind, is not there yet. This watch
    takes the antenna's measured axis angles (the supervisor's read-back, once a second and
    on every change) and calls the antenna on source while the plan is in TRACKING or
    STOPPED, both axes follow the stream (remote position, remote authority), and both
    encoders are within ``tolerance_rad`` of the command at the reading's stamp. It is
    re-judged at every reading (not latched), and a new plan starts off source.
    """

    def __init__(self, tolerance_rad: float):
        """Build off source, with ``tolerance_rad`` [rad] per axis."""
        if not (math.isfinite(tolerance_rad) and tolerance_rad > 0.0):
            raise ValueError(f'tolerance_rad={tolerance_rad!r} must be positive')
        self.tolerance_rad = float(tolerance_rad)
        self.reset()

    def reset(self) -> None:
        """Off source until the next reading is judged (the commands changed)."""
        self._judged = (None, False)     # (plan key, on source): one object, read whole

    def on_source(self, key) -> bool:
        """On source under the plan ``key`` (a plan not yet judged is not)."""
        judged_key, on = self._judged
        return on and key is not None and key is judged_key

    def observe(self, key, planned_on: bool, following: bool, command_rad, measured_rad
                ) -> bool:
        """Judge one reading; return True if :meth:`on_source` for ``key`` changed.

        ``key``: the plan in force (Tracker.plan_key); ``planned_on``: the plan is on source
        at the reading's stamp; ``following``: both axes follow the stream;
        ``command_rad``, ``measured_rad``: (az, el) [rad] commanded at the stamp and read.
        """
        before = self.on_source(key)
        on = bool(key is not None and planned_on and following and all(
            math.isfinite(c) and math.isfinite(m) and abs(c - m) <= self.tolerance_rad
            for c, m in zip(command_rad, measured_rad)))
        self._judged = (key, on)
        return on != before


# a catalogue name fits (J1331+3030, PKS B1934-638); the name travels in every
# PointingCommand at 20 Hz and every status (review finding: a 5 MB name was taken)
SOURCE_NAME_MAX_CHARS = 64


def shown_name(name) -> str:
    """``name`` as a status or a log line may carry it: a valid name as it is, a longer one
    cut to SOURCE_NAME_MAX_CHARS (ending '...'), control characters escaped."""
    full = name if isinstance(name, str) else repr(name)
    text = full if full.isprintable() else (
        full[:4 * SOURCE_NAME_MAX_CHARS].encode('unicode_escape').decode('ascii'))
    return text if len(text) <= SOURCE_NAME_MAX_CHARS else (
        text[:SOURCE_NAME_MAX_CHARS - 3] + '...')


@dataclass(frozen=True)
class TrackerParams:
    """Ephemeris parameters (SI, radians; the node converts the *_deg user inputs)."""

    site_lat_rad: float = VLA_LAT_DEG * _DEG     # [rad] VLA 34.0784 N
    site_lon_rad: float = VLA_LON_DEG * _DEG     # [rad] VLA 107.6184 W (east positive)
    site_height_m: float = VLA_HEIGHT_M          # [m] VLA 2124 m
    dut1_s: float = 0.0                          # [s] UT1 - UTC (0: UT1 ~ UTC)
    pressure_hpa: float = 0.0                    # [hPa] 0 = no refraction (ERFA phpa)
    temperature_c: float = 10.0                  # [deg C] (ERFA tc)
    relative_humidity: float = 0.3               # [0..1] (ERFA rh)
    wavelength_um: float = 1.0e6                 # [um] radio (> 100 um, ERFA wl)
    az_min_rad: float = TRAVEL_RAD['az'][0]      # [rad] spec 3.2.1.4 (vla_common.mount)
    az_max_rad: float = TRAVEL_RAD['az'][1]      # [rad]
    el_min_rad: float = TRAVEL_RAD['el'][0]      # [rad] spec 3.2.1.6
    el_max_rad: float = TRAVEL_RAD['el'][1]      # [rad]
    limit_margin_rad: float = 0.1 * _DEG         # [rad] commands stay this far inside travel
    az_v_max_rad_s: float = SLEW_RATE_RAD_S      # [rad/s] spec 3.2.7.1: 20 deg/min
    el_v_max_rad_s: float = SLEW_RATE_RAD_S      # [rad/s]
    az_a_max_rad_s2: float = SLEW_ACCEL_RAD_S2   # [rad/s^2] spec 3.2.7.1: 15 deg/min^2
    el_a_max_rad_s2: float = SLEW_ACCEL_RAD_S2   # [rad/s^2]
    keyhole_fraction: float = 0.9                # [1] usable share of the limits on track
    allow_over_the_top: bool = True              # el beyond 90 deg (travel to 125 deg)
    allow_unwind: bool = True                    # unwind the cable wrap when a track needs it
    plan_step_s: float = 5.0                     # [s] plan grid step
    plan_horizon_s: float = 43200.0              # [s] longest track planned at once
    rise_search_s: float = 86400.0               # [s] how far ahead to look for a rise
    replan_tolerance_rad: float = 0.5 * _DEG     # [rad] re-plan from the command if within
    on_source_tolerance_rad: float = 30.0 * _ARCSEC   # [rad] on source: encoders this near
    sun_avoidance_rad: float = 0.0               # [rad] keep-out radius about the Sun; 0 = off
    horizon_mask: HorizonMask = HorizonMask()    # minimum elevation per azimuth (none)

    def __post_init__(self):
        """Validate every field; raise ValueError naming the value and the valid range."""
        def chk(name, lo, hi):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f'{name}={v!r} outside [{lo}, {hi}]')
        chk('az_min_rad', -2 * math.pi, math.pi)
        chk('az_max_rad', 0.0, 3 * math.pi)
        chk('el_min_rad', 0.0, 0.5 * math.pi)
        chk('el_max_rad', 0.5 * math.pi, math.pi)
        chk('limit_margin_rad', 0.0, 0.1)
        for n in ('az_v_max_rad_s', 'el_v_max_rad_s'):
            chk(n, 1e-6, 1.0)
        for n in ('az_a_max_rad_s2', 'el_a_max_rad_s2'):
            chk(n, 1e-7, 1.0)
        chk('keyhole_fraction', 0.1, 1.0)
        chk('plan_step_s', 0.1, 60.0)
        chk('plan_horizon_s', 60.0, 7 * 86400.0)
        chk('rise_search_s', 0.0, 7 * 86400.0)
        chk('replan_tolerance_rad', 0.0, 0.5)
        chk('on_source_tolerance_rad', 1e-6, 0.01)
        chk('sun_avoidance_rad', 0.0, 0.25 * math.pi)
        chk('dut1_s', -1.0, 1.0)
        if not 2 * math.pi <= self.az_max_rad - self.az_min_rad <= 4 * math.pi:
            raise ValueError('az travel must span 360..720 deg '
                             f'(az_min_rad={self.az_min_rad}, az_max_rad={self.az_max_rad})')
        self.site      # Site and Weather validate their own fields
        self.weather

    @property
    def site(self):
        """The observatory as an astrometry.Site."""
        return Site(self.site_lon_rad, self.site_lat_rad, self.site_height_m)

    @property
    def weather(self):
        """Refraction inputs as an astrometry.Weather."""
        return Weather(self.pressure_hpa, self.temperature_c, self.relative_humidity,
                       self.wavelength_um)


@dataclass(frozen=True)
class TrackStatus:
    """The fields of vla_interfaces/SourceStatus; times are relative to stamp_unix_s."""

    stamp_unix_s: float
    name: str = ''
    accepted: bool = True
    reason: str = ''
    state: int = STATE_IDLE
    az_wrap_turns: int = 0
    over_the_top: bool = False
    acquisition_time_s: float = 0.0
    time_to_set_s: float = math.inf
    keyhole_start_s: float = math.nan
    keyhole_end_s: float = math.nan
    pointing_model: str = ''          # version of the model applied ('' none)
    pointing_terms_rad: tuple = ()    # its non-zero terms, (name, value [rad]) pairs
    on_source: bool = False           # measured (OnSourceWatch), not planned

    def moved_to(self, t_unix_s):
        """The same status stamped ``t_unix_s`` [s] (not before its stamp): its times,
        relative to the stamp, moved with it (acquisition and set not below 0)."""
        dt = t_unix_s - self.stamp_unix_s
        if not dt >= 0.0:
            raise ValueError(f'cannot move a status stamped {self.stamp_unix_s} back to '
                             f'{t_unix_s}')
        return replace(self, stamp_unix_s=t_unix_s,
                       acquisition_time_s=max(self.acquisition_time_s - dt, 0.0),
                       time_to_set_s=max(self.time_to_set_s - dt, 0.0),
                       keyhole_start_s=self.keyhole_start_s - dt,
                       keyhole_end_s=self.keyhole_end_s - dt)


@dataclass(frozen=True)
class PointingSample:
    """One commanded sample in axis angles (wrap and over-the-top applied)."""

    t_unix_s: float
    az_rad: float
    el_rad: float
    az_rate_rad_s: float
    el_rate_rad_s: float
    az_accel_rad_s2: float
    el_accel_rad_s2: float


def hold_axes(sample, hold):
    """``sample`` with each axis that ``hold`` names ((az or None, el or None) [rad]) at
    rest at that angle: what the ephemeris streams to an axis between its switch to
    remote position and its re-plan, so the servo holds where it stands instead of setting
    out after the old plan (which the new one then starts behind)."""
    az, el = hold
    if az is not None:
        sample = replace(sample, az_rad=az, az_rate_rad_s=0.0, az_accel_rad_s2=0.0)
    if el is not None:
        sample = replace(sample, el_rad=el, el_rate_rad_s=0.0, el_accel_rad_s2=0.0)
    return sample


class Tracker:
    """Source -> axis trajectory planner and command generator (see module docstring).

    Parameters
    ----------
    params : TrackerParams
    """

    def __init__(self, params=TrackerParams(), pointing_model=NO_MODEL):
        self._plan = None
        self.limit_clips = 0
        self.pointing_model = pointing_model
        self.update_params(params)

    def set_pointing_model(self, model, t_unix_s):
        """Apply ``model`` to every command from ``t_unix_s`` [s] on.

        A sky track follows it at once: its command steps by the change of the model (tens
        of arcseconds), which the servo's reference shaper takes within the rate and
        acceleration limits. A fixed position is re-planned to its corrected place from the
        present command.
        """
        self.pointing_model = model
        pl = self._plan
        if pl is None:
            return
        if pl.sky is not None:
            pl.sky.model = model
        elif pl.note != 'stopped':
            c = self.command(t_unix_s)
            self._plan = plan_fixed(pl.spec, t_unix_s, ((c.az_rad, c.az_rate_rad_s),
                                                        (c.el_rad, c.el_rate_rad_s)),
                                    self._lim, model)

    def update_params(self, params):
        """Use ``params`` for the next plan; the current track goes on as planned."""
        self.params = params
        self._lim = travel_limits(params)

    # ------------------------------------------------------------------ validation
    def validate(self, spec, t_unix_s):
        """Return None if ``spec`` is acceptable, else the reason in words."""
        p = self.params
        if not isinstance(spec.name, str) or not spec.name.strip():
            return (f'name {shown_name(spec.name)!r} is empty: a source needs a name (status '
                    'and bags)')
        if len(spec.name) > SOURCE_NAME_MAX_CHARS:
            return (f'name of {len(spec.name)} characters ({shown_name(spec.name)!r}): at most '
                    f'{SOURCE_NAME_MAX_CHARS} (it goes into every pointing command and status)')
        if not spec.name.isprintable():
            return (f'name {shown_name(spec.name)!r} has control characters: printable text '
                    'only')
        if not isinstance(spec.frame, int) or spec.frame not in FRAMES:
            return (f'unknown frame {spec.frame!r} (expected 0 HADEC, 1 RADEC_J2000, '
                    '2 AZEL)')
        for f in ('ha_rad', 'ra_rad', 'dec_rad', 'az_rad', 'el_rad', 'epoch_unix_s',
                  'duration_s'):
            v = getattr(spec, f)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                return f'{f}={v!r} is not a finite number'
        if not math.isfinite(t_unix_s):
            return f'time {t_unix_s!r} is not finite'
        if spec.duration_s < 0.0:
            return f'duration_s={spec.duration_s} is negative (0 = until the source sets)'
        # Angles beyond a turn are typing or unit errors (degrees for radians), not sources.
        for f in ('ha_rad', 'ra_rad', 'az_rad'):
            v = getattr(spec, f)
            if abs(v) > 2.0 * math.pi:
                return f'{f}={v!r} outside [-2 pi, 2 pi] rad (degrees given for radians?)'
        if spec.epoch_unix_s != 0.0 and abs(spec.epoch_unix_s - t_unix_s) > 86400.0:
            return (f'epoch_unix_s={spec.epoch_unix_s!r} is more than a day from now '
                    f'({t_unix_s:.0f}); 0 means now')
        if spec.frame == FRAME_AZEL:
            lo, hi = self._lim.el_lo, self._lim.el_hi
            if not lo <= spec.el_rad <= hi:
                return (f'el={math.degrees(spec.el_rad):.3f} deg outside the elevation '
                        f'travel {math.degrees(lo):.2f}..{math.degrees(hi):.2f} deg')
            if spec.el_rad > 0.5 * math.pi and not p.allow_over_the_top:
                return 'el above 90 deg needs over-the-top, which is disabled'
            sky_az, sky_el = (float(x) for x in sky_direction(spec.az_rad, spec.el_rad))
            floor = float(p.horizon_mask.elevation(sky_az))
            if sky_el < floor:
                return (f'el={math.degrees(sky_el):.3f} deg is below the horizon mask '
                        f'({math.degrees(floor):.2f} deg at az '
                        f'{math.degrees(sky_az) % 360.0:.1f} deg)')
            return None
        if abs(spec.dec_rad) > 0.5 * math.pi:
            return f'dec={math.degrees(spec.dec_rad):.4f} deg outside [-90, 90] deg'
        culm = max_elevation_rad(spec.dec_rad, p.site_lat_rad)
        if culm < p.el_min_rad + p.limit_margin_rad:
            return (f'never rises above the elevation limit {math.degrees(p.el_min_rad):.1f} '
                    f'deg (culminates at {math.degrees(culm):.2f} deg at latitude '
                    f'{math.degrees(p.site_lat_rad):.4f} deg)')
        return None

    # ------------------------------------------------------------------ public API
    def set_source(self, spec, t_unix_s, az_now_rad, el_now_rad, az_rate_now_rad_s=0.0,
                   el_rate_now_rad_s=0.0, from_measured=(False, False)):
        """Validate and plan a new source; on refusal the current track is unchanged.

        Parameters
        ----------
        spec : SourceSpec
        t_unix_s : float
            Now [s, Unix UTC].
        az_now_rad, el_now_rad : float
            Present axis angles [rad] (encoders).
        az_rate_now_rad_s, el_rate_now_rad_s : float
            Present axis rates [rad/s] (0 if unknown).
        from_measured : (bool, bool)
            Per axis (az, el): start that axis' slew from the present state given, even
            where the present command is near it (an axis that has not followed the
            command stands where it was, whatever the command did meanwhile).

        Returns
        -------
        TrackStatus
            accepted False with the reason, or the new track's status.
        """
        reason = self.validate(spec, t_unix_s)
        if reason is None:
            for v in (az_now_rad, el_now_rad, az_rate_now_rad_s, el_rate_now_rad_s):
                if not math.isfinite(v):
                    reason = f'present axis state {v!r} is not finite'
        if reason is None and spec.frame != FRAME_AZEL and self.params.sun_avoidance_rad > 0:
            # the source against the Sun now, risen or not, before any plan: a source that
            # sets with the Sun is refused for the Sun, not for its setting
            p = self.params
            now = SkyTrack(spec, p, t_unix_s, 0.0, self.pointing_model).azel([t_unix_s])
            reason = position_refusal('the source', t_unix_s, float(now.az_rad[0]),
                                      float(now.el_rad[0]), p.sun_avoidance_rad, p.site,
                                      p.dut1_s)
        plan = None
        if reason is None:
            start = self._start_state(t_unix_s, az_now_rad, el_now_rad, az_rate_now_rad_s,
                                      el_rate_now_rad_s, from_measured)
            try:
                plan, reason = self._make_plan(spec, t_unix_s, start)
                if plan is not None:
                    plan, reason = self._avoid_sun(plan, t_unix_s)
            except (ValueError, FloatingPointError) as exc:   # never let bad input escape
                plan, reason = None, f'planning failed: {exc}'
        if plan is None:
            cur = self.status(t_unix_s)
            return replace(cur, name=shown_name(spec.name), accepted=False, reason=reason)
        self._plan = plan
        return self.status(t_unix_s)

    def restart(self, t_unix_s, az_now_rad, el_now_rad, az_rate_now_rad_s,
                el_rate_now_rad_s, newly_following):
        """Re-plan the present source when axes begin to follow the command stream.

        A slew is planned from the moment its source is accepted. An axis that does not
        follow the stream then (in standby, or under the local unit's authority) stands
        where it was; switched to remote position later, it lags the planned slew by the
        delay times the slew's rate, which its reference shaper (15 deg/min^2) makes up
        only long after the plan says 'tracking' (seen: 640 arcsec off at the planned
        acquisition for a switch 1.6 s after the source). The new plan starts each axis
        of ``newly_following`` (az, el) from the present state given and the others from
        the present command, and ends a track of given duration when the old one would
        (to within a plan step). The source is re-anchored at ``t_unix_s`` (an hour angle
        at its epoch moved on at the sidereal rate), so a restart days after the source
        came is not refused for its epoch; one that would wait for the next rise (the
        pass ends in less than the shortest pass planned) is refused: the track goes on.

        Returns
        -------
        TrackStatus or None
            The re-planned track's status (a refusal leaves the track as it was), or None
            when there is nothing to re-plan: idle, a stop, a track that has ended.
        """
        pl = self._plan
        t = t_unix_s
        if pl is None or pl.is_stop or not any(newly_following) or (
                pl.sky is not None and t >= pl.t_end):
            return None
        spec = replace(pl.spec, epoch_unix_s=t)     # (the epoch moves only an hour angle)
        if pl.spec.frame == FRAME_HADEC:     # the hour angle now, as the track has it
            spec = replace(spec, ha_rad=math.remainder(float(pl.sky.hadec(t)[0][0]),
                                                       2.0 * math.pi))
        if pl.sky is not None and spec.duration_s > 0.0:
            # the duration counts from the track's start (its rise, if it had not risen)
            spec = replace(spec, duration_s=pl.t_end - max(t, pl.t_rise))
        st = self.set_source(spec, t, az_now_rad, el_now_rad, az_rate_now_rad_s,
                             el_rate_now_rad_s, from_measured=tuple(newly_following))
        if st.accepted and self._plan.t_rise > max(t, pl.t_rise) + self.params.plan_step_s:
            self._plan = pl
            st = replace(self.status(t), accepted=False, reason=(
                f'the pass ends in {pl.t_end - t:.0f} s: too short to plan, the next one '
                'is not what was asked'))
        return st

    def stop(self, t_unix_s):
        """Drop the track: brake both axes to rest from the present command, then hold."""
        if self._plan is None:
            return
        spec = SourceSpec(name=self._plan.spec.name, frame=FRAME_AZEL)
        self._plan = stop_plan(spec, t_unix_s, self.command(t_unix_s), self._lim)

    @property
    def plan_key(self):
        """The plan in force (None when idle): a new plan is a new object, so an
        OnSourceWatch keyed on it starts off source."""
        return self._plan

    def planned_on_source(self, t_unix_s):
        """Whether the plan has the antenna following its source or holding its position
        at ``t_unix_s`` [s] (TRACKING or STOPPED); where it is, OnSourceWatch measures."""
        return self._plan is not None and self._state(t_unix_s) in ON_SOURCE_STATES

    @property
    def source_name(self):
        """Name of the current source ('' when idle)."""
        return self._plan.spec.name if self._plan else ''

    def command(self, t_unix_s):
        """The commanded PointingSample at ``t_unix_s`` [s], or None when idle."""
        if self._plan is None:
            return None
        return self.samples([t_unix_s])[0]

    def lookahead(self, t_unix_s, horizon_s, n):
        """``n`` samples evenly spaced over (t, t + horizon_s] [s]; [] when idle."""
        if self._plan is None or n <= 0:
            return []
        return self.samples(t_unix_s + horizon_s * np.arange(1, int(n) + 1) / n)

    def command_and_lookahead(self, t_unix_s, horizon_s, n):
        """(command(t), lookahead(t, horizon_s, n)) in one evaluation; (None, []) when idle."""
        if self._plan is None:
            return None, []
        n = max(int(n), 0)
        out = self.samples(t_unix_s + horizon_s * np.arange(0, n + 1) / max(n, 1))
        return out[0], out[1:]

    def samples(self, ts):
        """PointingSamples at the times ``ts`` [s] (one sky evaluation for all of them).

        Angles never leave travel: a last-resort clip (counted in ``limit_clips``, which
        the node reports) guards the plan, which is built to stay inside. The core logs
        nothing: its callers say what happened, through their own loggers.
        """
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        out = self._plan.evaluate(ts)    # (pos, rate, accel) x (az, el) x samples
        prm = self.params
        az, el = out[0]
        bad = ((az < prm.az_min_rad) | (az > prm.az_max_rad) | (el < prm.el_min_rad)
               | (el > prm.el_max_rad))
        if bad.any():
            # Last-resort guard: never command through a limit.
            self.limit_clips += int(np.count_nonzero(bad))
            out[0, 0] = np.clip(az, prm.az_min_rad, prm.az_max_rad)
            out[0, 1] = np.clip(el, prm.el_min_rad, prm.el_max_rad)
            out[1:, :, bad] = 0.0
        return [PointingSample(float(t), *(float(x) for x in (
            out[0, 0, n], out[0, 1, n], out[1, 0, n], out[1, 1, n], out[2, 0, n],
            out[2, 1, n]))) for n, t in enumerate(ts)]

    def status(self, t_unix_s):
        """TrackStatus of the current track at ``t_unix_s`` [s]."""
        pl = self._plan
        model = self.pointing_model
        with_model = {'pointing_model': model.version, 'pointing_terms_rad': tuple(
            (n, v) for n, v in model.terms_rad.items() if v)}
        if pl is None:
            return TrackStatus(t_unix_s, state=STATE_IDLE, reason='no source', **with_model)
        t = t_unix_s
        state = self._state(t)
        seg = pl.segment_branch(t)
        br, turns = (seg.branch, seg.turns) if seg is not None else (Branch(), 0)
        ks, ke = math.nan, math.nan
        for w in pl.windows:
            if w.t1_s > t:
                ks, ke = w.t0_s - t, w.t1_s - t
                break
        tts = math.inf
        if pl.sky is not None and not pl.note.startswith('circumpolar'):
            tts = max(pl.t_end - t, 0.0)
        return TrackStatus(t, name=pl.spec.name, accepted=True, reason=self._reason(state, t),
                           state=state, az_wrap_turns=turns, over_the_top=br.over_the_top,
                           acquisition_time_s=max(pl.t_acquired - t, 0.0), time_to_set_s=tts,
                           keyhole_start_s=ks, keyhole_end_s=ke, **with_model)

    # ------------------------------------------------------------------ internals
    def _reason(self, state, t):
        pl = self._plan
        words = {STATE_SLEWING: 'slewing to acquire', STATE_TRACKING: 'tracking',
                 STATE_UNREACHABLE: ('below the elevation limit; waiting for rise'
                                     if self._before_rise(t) else
                                     'unwinding the cable wrap (az travel limit): off source'),
                 STATE_KEYHOLE: 'in the zenith keyhole: off source, re-acquiring',
                 STATE_SET: 'track ended (source set or duration reached); holding',
                 STATE_STOPPED: 'holding a fixed position'}
        text = words.get(state, '')
        if state == STATE_UNREACHABLE and self._before_rise(t):
            text += f' in {pl.t_rise - t:.0f} s'
        return text + (f'; {pl.note}' if pl.note else '')

    def _before_rise(self, t):
        """Waiting for the source to rise at ``t``: before the plan's rise, which is later
        than the plan's start (a plan that starts ahead, a restart, holds until then with
        its source up: slewing, not waiting)."""
        pl = self._plan
        return (pl.sky is not None and t < pl.t_rise
                and pl.t_rise > float(pl.sky.t[0]))

    def _state(self, t):
        pl = self._plan
        if pl.sky is None:
            return STATE_SLEWING if t < pl.t_acquired else STATE_STOPPED
        if t > pl.t_end:
            return STATE_SET
        kinds = [pl.piece(ax, t) for ax in (0, 1)]
        if all(isinstance(k, FollowPiece) for k in kinds):
            return STATE_TRACKING
        if t < pl.t_acquired:
            return STATE_UNREACHABLE if self._before_rise(t) else STATE_SLEWING
        kind = 'keyhole'
        for gap in pl.gaps:
            if gap.t_end_s <= t:
                kind = gap.kind
        # Off source: in the zenith keyhole, or unwinding the cable wrap (outside travel).
        return STATE_KEYHOLE if kind == 'keyhole' else STATE_UNREACHABLE

    def _start_state(self, t, az, el, vaz, vel, from_measured=(False, False)):
        """Plan from the present command if the antenna follows it, else from the encoders.

        ``from_measured`` (az, el) names the axes that did not follow (a restart): those
        start from the encoders, and each other axis from its command if it is near it.
        """
        measured = ((az, vaz), (el, vel))
        c = self.command(t) if self._plan is not None else None
        if c is None:
            return measured
        tol = self.params.replan_tolerance_rad
        command = ((c.az_rad, c.az_rate_rad_s), (c.el_rad, c.el_rate_rad_s))
        near = (abs(c.az_rad - az) < tol, abs(c.el_rad - el) < tol)
        if any(from_measured):
            return tuple(k if n and not use else m
                         for m, k, n, use in zip(measured, command, near, from_measured))
        return command if all(near) else measured

    def _avoid_sun(self, plan, t0):
        """(plan, None) with any Sun warning in its note, or (None, the refusal)."""
        p = self.params
        check = sun_check(plan, t0, p.sun_avoidance_rad, p.plan_horizon_s, p.site, p.dut1_s)
        if check.refusal:
            return None, check.refusal
        if check.warning:
            plan.note = f'{plan.note}; {check.warning}' if plan.note else check.warning
        return plan, None

    def _make_plan(self, spec, t0, start):
        if spec.frame == FRAME_AZEL:
            return plan_fixed(spec, t0, start, self._lim, self.pointing_model), None
        return plan_sky(spec, t0, start, self.params, self._lim, self.pointing_model)
