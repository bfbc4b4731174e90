"""The ephemeris core: source -> feasible, limit-safe axis trajectory (issue 3).

Pipeline (no rclpy, no clock: every call takes the time):

1. The sky track of a source (memo form HA/Dec, RA/Dec J2000 through pyerfa, or a fixed
   az/el) is sampled on a plan grid (``plan_step_s``) from now to a day ahead plus the track.
2. The first visible stretch (sky elevation >= el_min + margin) is the track, cut to the
   requested duration and ``plan_horizon_s``. Sources that never rise are refused.
3. Samples whose rates or accelerations exceed ``keyhole_fraction`` of the drive limits
   (the zenith keyhole, memo Eq. 1.6-1.7) split the track into followable segments.
4. Each segment gets a branch (cable-wrap turns, over-the-top or not: wrap.py) that keeps the
   whole segment - and the stop after it - inside travel, preferring the shortest slew (for
   the first segment from the present position, for later ones from the end of the previous
   one: this is where switching over the top through a keyhole wins, because it turns the
   ~180 deg azimuth swing into a small move).
5. Each axis intercepts each segment time-optimally (slew.py) and then follows it; after the
   last segment it brakes to rest at full deceleration and holds.

If no branch keeps a segment inside travel the track is cut where the axis could still stop
inside, and the status says so. ``command(t)`` never returns angles outside travel (a final
clip guards the plan and is counted in ``limit_clips``; the tests require it to stay 0).
"""

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .astrometry import ApparentPlace, Site, Weather, VLA_HEIGHT_M, VLA_LAT_DEG, VLA_LON_DEG
from .geometry import AzElState, SIDEREAL_RATE_RAD_S, hadec_to_azel_state, max_elevation_rad
from .keyhole import infeasible_mask, runs
from .pointing_model import PointingModel
from .slew import Phase, intercept, min_time_phases, rest_to_rest_time
from .wrap import Branch, candidate_branches, stop_point, unwrap_near

FRAME_HADEC = 0          # Source.FRAME_HADEC
FRAME_RADEC_J2000 = 1    # Source.FRAME_RADEC_J2000
FRAME_AZEL = 2           # Source.FRAME_AZEL
FRAMES = {FRAME_HADEC: 'HADEC', FRAME_RADEC_J2000: 'RADEC_J2000', FRAME_AZEL: 'AZEL'}

STATE_IDLE = 0           # SourceStatus.STATE_*
STATE_SLEWING = 1
STATE_TRACKING = 2
STATE_UNREACHABLE = 3
STATE_KEYHOLE = 4
STATE_SET = 5
STATE_STOPPED = 6

NO_MODEL = PointingModel()

_DEG = math.pi / 180.0
_DEG_PER_MIN = _DEG / 60.0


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
    az_min_rad: float = -270.0 * _DEG            # [rad] spec 3.2.1.4
    az_max_rad: float = 270.0 * _DEG             # [rad] spec 3.2.1.4
    el_min_rad: float = 5.0 * _DEG               # [rad] spec 3.2.1.6
    el_max_rad: float = 125.0 * _DEG             # [rad] spec 3.2.1.6
    limit_margin_rad: float = 0.1 * _DEG         # [rad] commands stay this far inside travel
    az_v_max_rad_s: float = 20.0 * _DEG_PER_MIN  # [rad/s] spec 3.2.7.1: 20 deg/min
    el_v_max_rad_s: float = 20.0 * _DEG_PER_MIN  # [rad/s] spec 3.2.7.1
    az_a_max_rad_s2: float = 15.0 * _DEG_PER_MIN / 60.0  # [rad/s^2] spec 3.2.7.1: 15 deg/min^2
    el_a_max_rad_s2: float = 15.0 * _DEG_PER_MIN / 60.0  # [rad/s^2] spec 3.2.7.1
    keyhole_fraction: float = 0.9                # [1] usable share of the limits on track
    allow_over_the_top: bool = True              # el beyond 90 deg (travel to 125 deg)
    allow_unwind: bool = True                    # unwind the cable wrap when a track needs it
    plan_step_s: float = 5.0                     # [s] plan grid step
    plan_horizon_s: float = 43200.0              # [s] longest track planned at once
    rise_search_s: float = 86400.0               # [s] how far ahead to look for a rise
    replan_tolerance_rad: float = 0.5 * _DEG     # [rad] re-plan from the command if within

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
class SourceSpec:
    """A source request (fields as vla_interfaces/Source; SI, radians)."""

    name: str = ''
    frame: int = FRAME_HADEC
    ha_rad: float = 0.0        # [rad] hour angle at epoch_unix_s, positive west (HADEC)
    ra_rad: float = 0.0        # [rad] ICRS right ascension (RADEC_J2000)
    dec_rad: float = 0.0       # [rad] declination (HADEC, RADEC_J2000)
    az_rad: float = 0.0        # [rad] sky azimuth, north 0 east +pi/2 (AZEL)
    el_rad: float = 0.0        # [rad] elevation axis angle (AZEL), el > pi/2 = over the top
    epoch_unix_s: float = 0.0  # [s] epoch of ha_rad; 0 = the time of set_source
    duration_s: float = 0.0    # [s] requested track length; 0 = until the source sets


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


@dataclass
class _Limits:
    az_lo: float
    az_hi: float
    el_lo: float
    el_hi: float
    az_a_max: float
    el_a_max: float


class SkyTrack:
    """Sky az/el (+ rates, accelerations) of a source, with a plan grid for unwrapping.

    Parameters
    ----------
    spec : SourceSpec
        HADEC or RADEC_J2000 source.
    params : TrackerParams
    t0_unix_s : float
        Start of the plan grid [s].
    span_s : float
        Length of the plan grid [s].
    model : PointingModel
        Applied to the axis angles (:meth:`on_branch`); may be replaced while tracking.
    """

    def __init__(self, spec, params, t0_unix_s, span_s, model=NO_MODEL):
        import erfa
        self.spec = spec
        self.model = model
        self.lat = params.site_lat_rad
        w = params.weather
        if w.pressure_hpa > 0.0:
            self.refa, self.refb = erfa.refco(w.pressure_hpa, w.temperature_c,
                                              w.relative_humidity, w.wavelength_um)
        else:
            self.refa = self.refb = 0.0
        self._place = None
        if spec.frame == FRAME_RADEC_J2000:
            self._place = ApparentPlace(spec.ra_rad, spec.dec_rad, t0_unix_s, params.site,
                                        params.weather, params.dut1_s)
        self.epoch = spec.epoch_unix_s if spec.epoch_unix_s > 0.0 else t0_unix_s
        n = int(math.ceil(span_s / params.plan_step_s)) + 1
        self.t = t0_unix_s + params.plan_step_s * np.arange(n)
        self.state = self.azel(self.t)
        self.az_unwrapped = np.unwrap(self.state.az_rad)

    def hadec(self, t):
        """Apparent topocentric HA, Dec [rad] and HA rate [rad/s] at times t [s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self._place is not None:
            return self._place.hadec(t)
        ha = self.spec.ha_rad + SIDEREAL_RATE_RAD_S * (t - self.epoch)
        return ha, np.full_like(t, self.spec.dec_rad), SIDEREAL_RATE_RAD_S

    def azel(self, t):
        """Sky AzElState at times t [s]; refraction applied to the elevation if enabled."""
        from .astrometry import refract
        ha, dec, rate = self.hadec(t)
        s = hadec_to_azel_state(ha, dec, self.lat, rate)
        if self.refa == 0.0 and self.refb == 0.0:
            return s
        el, d1, d2 = refract(s.el_rad, self.refa, self.refb)
        return AzElState(s.az_rad, el, s.az_rate_rad_s, s.el_rate_rad_s * d1,
                         s.az_accel_rad_s2, s.el_accel_rad_s2 * d1 + s.el_rate_rad_s ** 2 * d2)

    def axes(self, t, branch):
        """Axis (az, el) position, rate, acceleration arrays for ``branch`` at times t."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        s = self.azel(t)
        return self.on_branch(s, unwrap_near(s.az_rad, np.interp(t, self.t, self.az_unwrapped)),
                              branch)

    def on_branch(self, s, az_unwrapped, branch):
        """Encoder (az, el) (position, rate, acceleration) for the sky state ``s`` with its
        unwrapped azimuth, on ``branch``, through the pointing model."""
        az_ax, el_ax = branch.axes(az_unwrapped, s.el_rad)
        sgn = -1.0 if branch.over_the_top else 1.0
        az = (az_ax, s.az_rate_rad_s, s.az_accel_rad_s2)
        el = (el_ax, sgn * s.el_rate_rad_s, sgn * s.el_accel_rad_s2)
        if self.model.empty:
            return az, el
        return self.model.encoder_state(az, el)


@dataclass(frozen=True)
class _Follow:
    """A stretch where the axis follows the sky track on a branch."""

    t0_s: float
    t1_s: float
    branch: Branch
    axis: int        # 0 az, 1 el


@dataclass
class _Plan:
    spec: SourceSpec
    sky: object                       # SkyTrack or None (fixed)
    pieces: list                      # [az pieces, el pieces], each sorted by t0_s
    t_rise: float                     # [s] the track may start (sky above the limit)
    t_acquired: float                 # [s] both axes on the first segment (or at rest)
    t_end: float                      # [s] last followed instant
    windows: list = field(default_factory=list)   # [(t0, t1)] keyhole windows
    branches: list = field(default_factory=list)  # [(t0, t1, Branch, turns)] per segment
    note: str = ''
    gaps: list = field(default_factory=list)      # [(t_end_i, t_start_i+1, 'keyhole'|'unwind')]
    starts: list = field(default_factory=list)    # per axis: np.array of piece start times

    def __post_init__(self):
        """Index the pieces by start time."""
        self.starts = [np.array([q.t0_s for q in ax]) for ax in self.pieces]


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
            self._plan = self._plan_fixed(pl.spec, t_unix_s, ((c.az_rad, c.az_rate_rad_s),
                                                              (c.el_rad, c.el_rate_rad_s)))

    def update_params(self, params):
        """Use ``params`` for the next plan; the current track goes on as planned."""
        self.params = params
        m = params.limit_margin_rad
        self._lim = _Limits(params.az_min_rad + m, params.az_max_rad - m,
                            params.el_min_rad + m, params.el_max_rad - m,
                            params.az_a_max_rad_s2, params.el_a_max_rad_s2)

    # ------------------------------------------------------------------ validation
    def validate(self, spec, t_unix_s):
        """Return None if ``spec`` is acceptable, else the reason in words."""
        p = self.params
        if not isinstance(spec.name, str) or not spec.name.strip():
            return f'name {spec.name!r} is empty: a source needs a name (status and bags)'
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
                   el_rate_now_rad_s=0.0):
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
        plan = None
        if reason is None:
            start = self._start_state(t_unix_s, az_now_rad, el_now_rad, az_rate_now_rad_s,
                                      el_rate_now_rad_s)
            try:
                plan, reason = self._make_plan(spec, t_unix_s, start)
            except (ValueError, FloatingPointError) as exc:   # never let bad input escape
                plan, reason = None, f'planning failed: {exc}'
        if plan is None:
            cur = self.status(t_unix_s)
            return replace(cur, name=spec.name, accepted=False, reason=reason)
        self._plan = plan
        return self.status(t_unix_s)

    def stop(self, t_unix_s):
        """Drop the track: brake both axes to rest from the present command, then hold."""
        if self._plan is None:
            return
        c = self.command(t_unix_s)
        pieces = [self._stop_pieces(0, t_unix_s, c.az_rad, c.az_rate_rad_s),
                  self._stop_pieces(1, t_unix_s, c.el_rad, c.el_rate_rad_s)]
        spec = SourceSpec(name=self._plan.spec.name, frame=FRAME_AZEL)
        self._plan = _Plan(spec, None, pieces, t_unix_s, t_unix_s, t_unix_s,
                           note='stopped')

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
        pl = self._plan
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        out = np.zeros((3, 2, ts.size))       # (pos, rate, accel) x (az, el) x samples
        idx = []
        need = np.zeros(ts.size, dtype=bool)
        for ax in (0, 1):
            i = np.maximum(np.searchsorted(pl.starts[ax], ts, side='right') - 1, 0)
            idx.append(i)
            for j in np.unique(i):
                if isinstance(pl.pieces[ax][j], _Follow):
                    need |= i == j
        sky = {}
        if need.any():
            tt = ts[need]
            s = pl.sky.azel(tt)
            az = unwrap_near(s.az_rad, np.interp(tt, pl.sky.t, pl.sky.az_unwrapped))
            sky = {'s': s, 'az': az, 'pos': np.cumsum(need) - 1}
        for ax in (0, 1):
            i = idx[ax]
            for j in np.unique(i):
                m = i == j
                q = pl.pieces[ax][j]
                if isinstance(q, _Follow):
                    k = sky['pos'][m]
                    out[:, ax, m] = pl.sky.on_branch(take_state(sky['s'], k), sky['az'][k],
                                                     q.branch)[ax]
                else:
                    tq = ts[m]
                    p, v, a = q.state(np.clip(tq, q.t0_s, q.t1_s))
                    outside = (tq < q.t0_s) | (tq > q.t1_s)   # hold before/after a piece
                    out[:, ax, m] = (p, np.where(outside, 0.0, v), np.where(outside, 0.0, a))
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
        br, turns = Branch(), 0
        for (b0, b1, b, k) in pl.branches:
            br, turns = b, k
            if t <= b1:
                break
        ks, ke = math.nan, math.nan
        for (w0, w1) in pl.windows:
            if w1 > t:
                ks, ke = w0 - t, w1 - t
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
                                     if t < pl.t_rise else
                                     'unwinding the cable wrap (az travel limit): off source'),
                 STATE_KEYHOLE: 'in the zenith keyhole: off source, re-acquiring',
                 STATE_SET: 'track ended (source set or duration reached); holding',
                 STATE_STOPPED: 'holding a fixed position'}
        text = words.get(state, '')
        if state == STATE_UNREACHABLE and t < pl.t_rise:
            text += f' in {pl.t_rise - t:.0f} s'
        return text + (f'; {pl.note}' if pl.note else '')

    def _state(self, t):
        pl = self._plan
        if pl.sky is None:
            return STATE_SLEWING if t < pl.t_acquired else STATE_STOPPED
        if t > pl.t_end:
            return STATE_SET
        kinds = [self._piece(ax, t) for ax in (0, 1)]
        if all(isinstance(k, _Follow) for k in kinds):
            return STATE_TRACKING
        if t < pl.t_acquired:
            return STATE_UNREACHABLE if t < pl.t_rise else STATE_SLEWING
        kind = 'keyhole'
        for (g0, _, k) in pl.gaps:
            if g0 <= t:
                kind = k
        # Off source: in the zenith keyhole, or unwinding the cable wrap (outside travel).
        return STATE_KEYHOLE if kind == 'keyhole' else STATE_UNREACHABLE

    def _piece(self, ax, t):
        pl = self._plan
        i = int(np.searchsorted(pl.starts[ax], t, side='right')) - 1
        return pl.pieces[ax][max(i, 0)]

    def _start_state(self, t, az, el, vaz, vel):
        """Plan from the present command if the antenna follows it, else from the encoders."""
        if self._plan is not None:
            c = self.command(t)
            tol = self.params.replan_tolerance_rad
            if c is not None and abs(c.az_rad - az) < tol and abs(c.el_rad - el) < tol:
                return (c.az_rad, c.az_rate_rad_s), (c.el_rad, c.el_rate_rad_s)
        return (az, vaz), (el, vel)

    def _limits(self, ax):
        p = self.params
        if ax == 0:
            return p.az_v_max_rad_s, p.az_a_max_rad_s2
        return p.el_v_max_rad_s, p.el_a_max_rad_s2

    def _stop_pieces(self, ax, t, p, v):
        _, a_max = self._limits(ax)
        out = []
        if v != 0.0:
            dur = abs(v) / a_max
            out.append(Phase(t, dur, p, v, -math.copysign(a_max, v)))
            p, t = float(stop_point(p, v, a_max)), t + dur
        out.append(Phase(t, math.inf, p, 0.0, 0.0))
        return out

    def _make_plan(self, spec, t0, start):
        if spec.frame == FRAME_AZEL:
            return self._plan_fixed(spec, t0, start), None
        return self._plan_sky(spec, t0, start)

    def _plan_fixed(self, spec, t0, start):
        lim = self._lim
        az_sky = math.fmod(spec.az_rad, 2 * math.pi)
        ott = spec.el_rad > 0.5 * math.pi
        cands = [az_sky + 2 * math.pi * k for k in range(-2, 3)]
        cands = [a for a in cands if lim.az_lo <= a <= lim.az_hi]
        az_t = min(cands, key=lambda a: abs(a - start[0][0]))
        k = int(round((az_t - az_sky) / (2 * math.pi)))
        # the pointing model on the axis angles, kept inside travel
        d_az, d_el = self.pointing_model.offsets(az_t, spec.el_rad)
        az_t = min(lim.az_hi, max(lim.az_lo, az_t + float(d_az)))
        el_t = min(lim.el_hi, max(lim.el_lo, spec.el_rad + float(d_el)))
        pieces, t_arr = [], t0
        for ax, target in ((0, az_t), (1, el_t)):
            v_max, a_max = self._limits(ax)
            (p, v) = start[ax]
            ph = min_time_phases(p, v, target, 0.0, v_max, a_max, t0)
            t_arr = max(t_arr, ph[-1].t1_s if ph else t0)
            pieces.append(ph + [Phase(ph[-1].t1_s if ph else t0, math.inf, target, 0.0, 0.0)])
        b = Branch(k, ott)
        return _Plan(spec, None, pieces, t0, t_arr, t_arr, branches=[(t0, math.inf, b, k)])

    def _safe_len(self, az, el, vaz, vel):
        """Largest m: samples [0, m) inside travel and the stop after sample m-1 inside."""
        lim = self._lim
        inside = (az >= lim.az_lo) & (az <= lim.az_hi) & (el >= lim.el_lo) & (el <= lim.el_hi)
        bad = np.flatnonzero(~inside)
        m = int(bad[0]) if bad.size else len(az)
        sa = stop_point(az[:m], vaz[:m], lim.az_a_max)
        se = stop_point(el[:m], vel[:m], lim.el_a_max)
        ok = (sa >= lim.az_lo) & (sa <= lim.az_hi) & (se >= lim.el_lo) & (se <= lim.el_hi)
        good = np.flatnonzero(ok)
        return int(good[-1]) + 1 if good.size else 0

    def _plan_sky(self, spec, t0, start):
        p = self.params
        span = p.rise_search_s + p.plan_horizon_s
        sky = SkyTrack(spec, p, t0, span, self.pointing_model)
        st = sky.state
        vis = st.el_rad >= self._lim.el_lo
        # A pass shorter than a minute (setting right now) is skipped for the next rise.
        vis_runs = [r for r in runs(vis) if r[1] - r[0] >= max(2, 60.0 / p.plan_step_s)]
        if not vis_runs:
            return None, (f'does not rise above {math.degrees(self._lim.el_lo):.2f} deg '
                          f'within {p.rise_search_s / 3600.0:.1f} h')
        i0, i1 = vis_runs[0]
        if i0 * p.plan_step_s > p.rise_search_s:
            return None, f'does not rise within {p.rise_search_s / 3600.0:.1f} h'
        note = ''
        n_max = int(p.plan_horizon_s / p.plan_step_s) + 1
        if spec.duration_s > 0.0:
            n_max = min(n_max, int(math.ceil(spec.duration_s / p.plan_step_s)) + 1)
        elif i1 - i0 > n_max:
            note = (('circumpolar: ' if i1 == len(vis) else '')
                    + f'track planned for plan_horizon_s = {p.plan_horizon_s / 3600.0:.1f} h')
        i1 = min(i1, i0 + n_max)
        bad = infeasible_mask(replace_slice(st, i0, i1), p.az_v_max_rad_s, p.el_v_max_rad_s,
                              p.az_a_max_rad_s2, p.el_a_max_rad_s2, p.keyhole_fraction)
        segs = [(a + i0, b + i0) for a, b in runs(~bad) if b - a >= 2]
        windows = [(float(sky.t[a + i0 - 1 if a + i0 > 0 else a + i0]),
                    float(sky.t[min(b + i0, len(sky.t) - 1)])) for a, b in runs(bad)]
        if not segs:
            return None, 'the whole track lies inside the zenith keyhole'
        # Branches: each first-segment branch is followed by greedy choices for the later
        # segments; keep the plan that covers most of the track, then the least slewing in
        # total (acquisition + transitions), so a cheap first slew cannot force a costly
        # keyhole swing later.
        options = []
        for skip in range(min(len(segs), 3)):       # also: acquire after a keyhole
            for first in candidate_branches(p.allow_over_the_top):
                res = self._choose_branches(sky, list(segs[skip:]), start, first)
                if res[1]:
                    options.append(((-res[5], res[4]), len(options), res))
        options.sort()
        res = None
        for _, _, (segs, chosen, kinds, notes, _, _) in options:
            # Pieces per axis; cut the plan at a segment whose transition fails.
            while segs:
                res = self._build(sky, segs, chosen, t0, start)
                if res is not None:
                    break
                segs, chosen = segs[:-1], chosen[:-1]
                notes = notes + ['a transition left travel: track cut']
            if res is not None:
                break
        if res is None:
            return None, 'cannot acquire the source before it sets or the track ends'
        if notes:
            note = '; '.join(([note] if note else []) + notes)
        pieces, t_acq = res
        t_rise = float(sky.t[i0])
        t_end = float(sky.t[segs[-1][1] - 1])
        windows = [w for w in windows if w[0] < t_end]
        gaps = []
        for i in range(len(segs) - 1):
            kind = kinds[i] if i < len(kinds) else 'keyhole'
            gaps.append((float(sky.t[segs[i][1] - 1]), float(sky.t[segs[i + 1][0]]), kind))
            if kind == 'keyhole':
                how = ('over the top' if chosen[i + 1].over_the_top != chosen[i].over_the_top
                       else 'at the maximum rate, same wrap')
                note = (note + '; ' if note else '') + f'keyhole crossed {how}'
            else:
                note = (note + '; ' if note else '') + (
                    f'cable-wrap unwind at +{gaps[-1][0] - t0:.0f} s (az travel limit)')
        brs = []
        for (a, b), br in zip(segs, chosen):
            # SourceStatus: commanded az = sky az (0..2 pi) + 2 pi turns (+ pi over the top).
            az_ax = br.axes(sky.az_unwrapped[a], 0.0)[0]
            k = int(round((az_ax - (math.pi if br.over_the_top else 0.0) - st.az_rad[a])
                          / (2 * math.pi)))
            brs.append((float(sky.t[a]), float(sky.t[b - 1]), br, k))
        return _Plan(spec, sky, pieces, t_rise, t_acq, t_end, windows, brs, note,
                     gaps=gaps), None

    def _choose_branches(self, sky, segs, start, first):
        """Greedy branch choice per segment after ``first``; split at travel limits.

        Returns (segs, chosen, kinds, notes, total_cost_s, covered_samples). A segment no
        branch can hold inside travel is split where the axis can still stop and the rest
        gets its own branch (a cable-wrap unwind), or is cut if unwinding is off.
        """
        p = self.params
        st = sky.state
        chosen, kinds, notes = [], [], []   # kinds[i]: what ends segment i
        prev = (start[0][0], start[1][0])
        total, si = 0.0, 0
        while si < len(segs):
            a, b = segs[si]
            best = None
            for br in ([first] if si == 0 else candidate_branches(p.allow_over_the_top)):
                az_ax, el_ax = br.axes(sky.az_unwrapped[a:b], st.el_rad[a:b])
                sgn = -1.0 if br.over_the_top else 1.0
                m = self._safe_len(az_ax, el_ax, st.az_rate_rad_s[a:b],
                                   sgn * st.el_rate_rad_s[a:b])
                cost = max(rest_to_rest_time(az_ax[0] - prev[0], *self._limits(0)),
                           rest_to_rest_time(el_ax[0] - prev[1], *self._limits(1)))
                key = (-int(m == b - a), -m, cost)
                if best is None or key < best[0]:
                    best = (key, br, m, az_ax, el_ax, cost)
            key, br, m, az_ax, el_ax, cost = best
            if m < 2:
                segs = segs[:si]
                notes.append('next segment unreachable in travel')
                break
            if m < b - a:
                if p.allow_unwind and len(segs) < 12 and b - (a + m) >= 2:
                    segs[si] = (a, a + m)
                    segs.insert(si + 1, (a + m, b))
                    kinds.insert(si, 'unwind')
                else:
                    segs[si] = (a, a + m)
                    segs = segs[:si + 1]
                    notes.append(f'track cut at the travel limit after '
                                 f'{m * p.plan_step_s:.0f} s of this segment')
            elif len(kinds) < si + 1:
                kinds.append('keyhole')
            chosen.append(br)
            total += cost
            prev = (az_ax[m - 1], el_ax[m - 1])
            si += 1
        covered = sum(b - a for a, b in segs[:len(chosen)])
        return segs[:len(chosen)], chosen, kinds, notes, total, covered

    def _build(self, sky, segs, chosen, t0, start):
        pieces = [[], []]
        t_acq = t0
        step = self.params.plan_step_s
        for ax in (0, 1):
            v_max, a_max = self._limits(ax)
            (p, v), t_dep = start[ax], t0
            for si, ((a, b), br) in enumerate(zip(segs, chosen)):
                ts, te = float(sky.t[a]), float(sky.t[b - 1])

                def target(t, br=br):
                    pva = sky.axes(t, br)[ax]
                    return float(pva[0][0]), float(pva[1][0])
                res = intercept(p, v, t_dep, target, ts, te, v_max, a_max, step)
                if res is None:
                    return None
                tj, phases = res
                if si > 0 and not self._phases_inside(ax, phases):
                    return None
                if si == 0:
                    t_acq = max(t_acq, tj)
                pieces[ax] += phases
                pieces[ax].append(_Follow(tj, te, br, ax))
                p, v = target(te)
                t_dep = te
            pieces[ax] += self._stop_pieces(ax, t_dep, p, v)
        return pieces, t_acq

    def _phases_inside(self, ax, phases):
        lim = self._lim
        lo, hi = (lim.az_lo, lim.az_hi) if ax == 0 else (lim.el_lo, lim.el_hi)
        for ph in phases:
            tt = np.linspace(ph.t0_s, ph.t1_s, 33)
            pos = ph.state(tt)[0]
            if pos.min() < lo - 1e-9 or pos.max() > hi + 1e-9:
                return False
        return True


def take_state(state, index):
    """An AzElState restricted to the samples ``index`` (a slice or index array)."""
    return AzElState(*(np.asarray(getattr(state, f))[index] for f in (
        'az_rad', 'el_rad', 'az_rate_rad_s', 'el_rate_rad_s', 'az_accel_rad_s2',
        'el_accel_rad_s2')))


def replace_slice(state, i0, i1):
    """An AzElState restricted to samples [i0, i1)."""
    return take_state(state, slice(i0, i1))
