"""Physical parameters of the antenna plant: frozen dataclasses, SI units, seed equations.

Every field carries its unit and the seed equation it comes from (``metadata``) and a
comment beside it. ``PlantParams()`` is the nominal plant of the project brief;
``PlantParams.from_dict`` builds one from the node's flat ROS parameter names
(``az.axis_inertia_kg_m2``, ``wind.preset``, ``fidelity`` ...).

Unit conversions (memo works in ft-lb, slug ft^2, ft-lb/rad):
1 ft-lb = 1.3558179483 N m, 1 slug ft^2 = 1.3558179483 kg m^2, 1 mph = 0.44704 m/s.
"""

from dataclasses import dataclass, field, fields, replace
import math
from typing import Dict, Tuple

from vla_common import memo
from vla_common.memo import FT_LB     # N m per ft-lb (and kg m^2 per slug ft^2)
from vla_common.mount import SLEW_RATE_RAD_S, TRAVEL_RAD
from vla_common.units import MPH_M_S

MPH = MPH_M_S                 # m/s per mph (vla_common.units)
FT = 0.3048                   # m per ft
# memo Eq. 2.8 (Rohr): C_w = 200 lb s^2/ft; torque [ft-lb] = C_w V^2 with V in ft/s,
# so in SI C_w = 200 * 1.3558 / 0.3048^2 = 2918.7 N m / (m/s)^2.
C_W_SI = 200.0 * FT_LB / FT ** 2

WORST_CASE_MEAN_SPEED_M_S = 15.0 * MPH    # CHOSEN: the anemometer's V0 of worst_case

FIDELITIES = memo.FIDELITIES
WIND_PRESETS = ('calm', 'worst_case', 'gusty_20_30_mph', 'custom')


def _f(default, unit, src, lo=-math.inf, hi=math.inf):
    """Declare a float field with its unit, seed source and valid (closed) range."""
    return field(default=default, metadata={'unit': unit, 'src': src, 'range': (lo, hi)})


def _check_range(owner: str, obj) -> None:
    """Raise ValueError naming the field and the valid range for any bad numeric field."""
    for f in fields(obj):
        rng = f.metadata.get('range')
        if rng is None:
            continue
        v = getattr(obj, f.name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f'{owner}.{f.name} = {v!r} is not a number')
        if not math.isfinite(v) or not (rng[0] <= v <= rng[1]):
            raise ValueError(
                f'{owner}.{f.name} = {v!r} [{f.metadata["unit"]}] outside the valid range '
                f'[{rng[0]}, {rng[1]}]')


@dataclass(frozen=True)
class AxisParams(memo.DriveQuantities):
    """One axis: structure, gear train, two DC motors, brakes, limits, sensors, thermal.

    Torques, stiffnesses, inertias and angles are referred to the axis (gear output).
    """

    # --- structure (memo Eq. 1.43-1.44; elevation values chosen, the memo gives none)
    axis_inertia_kg_m2: float = _f(memo.AXIS_INERTIA_KG_M2['az'], 'kg m^2',
                                   'memo Eq. 1.43: J_a = 1.8e6 slug ft^2', 1.0)
    structure_stiffness_n_m_rad: float = _f(memo.STRUCTURE_STIFFNESS_N_M_RAD['az'], 'N m/rad',
                                            'memo Eq. 1.43: K_s = 2.84e8 ft-lb/rad', 1.0)
    structure_damping_ratio: float = _f(memo.STRUCTURE_DAMPING_RATIO, '1',
                                        'memo Eq. 1.44: zeta = 0.02', 0.0, 1.0)
    # --- gear train (memo Eq. 1.43, 1.45-1.48; spec 3.2.7.1.2)
    gear_ratio: float = _f(memo.GEAR_RATIO, '1', 'memo Eq. 1.43 (spec 3.2.7.1.2: 31,000)',
                           1.0, 1e6)
    gear_stiffness_n_m_rad: float = _f(
        memo.GEAR_STIFFNESS_N_M_RAD, 'N m/rad', 'memo Eq. 1.45: K_g = 1e9 ft-lb/rad', 1.0)
    backlash_rad: float = _f(
        4.8e-5, 'rad', 'chosen: total gap of each pinion train at the axis (~1 encoder count)',
        0.0, 0.01)
    # --- motors (spec 3.2.7.1.1, brief's chosen motor)
    torque_constant_n_m_a: float = _f(0.5, 'N m/A', 'memo Eq. 1.16: K_T', 1e-6)
    motor_back_emf_v_s_rad: float = _f(0.5, 'V s/rad', 'memo Eq. 1.18: K_v (info only)', 0.0)
    motor_inertia_kg_m2: float = _f(memo.MOTOR_INERTIA_KG_M2, 'kg m^2',
                                    'memo Eq. 1.37: J_m per motor', 0.0)
    rated_current_a: float = _f(12.18, 'A', 'spec 3.2.7.1.2: 2 K_T I n = 283,000 ft-lb', 1e-3)
    current_limit_a: float = _f(24.36, 'A', 'spec 3.2.7.1.1: 200% rated', 0.0)
    # --- analog rate loop of the drive (spec 3.2.4.1: tachometers, power amplifiers,
    #     rate-loop amplifiers, torque bias, current limit), run at every internal step
    rate_loop_tau_s: float = _f(
        0.0075, 's', 'spec 3.2.4.1: closed rate-loop time constant tau_r = J/(2 n K_T K_r); '
        'chosen (vla_servo.design report)', 1e-4, 1.0)
    rate_loop_ki_per_s: float = _f(
        0.0, '1/s', 'spec 3.2.4.1: rate-loop amplifier PI integral rate (0: proportional, '
        'memo Eq. 1.18-1.19)', 0.0, 1e3)
    torque_bias_a: float = _f(
        3.654, 'A', 'spec 3.2.7.1: anti-backlash torque bias per motor, 30 % rated (chosen)',
        0.0, 1e3)
    failed_motor: int = field(default=0, metadata={
        'unit': '1', 'src': 'spec 3.2.7.1: one-motor operation (0 none, 1 or 2)',
        'range': (0, 2)})
    # --- friction and brakes (spec 3.2.7.1.3, 3.2.8 breakout friction)
    breakout_torque_n_m: float = _f(
        3837.0, 'N m', 'chosen: static friction 1% of rated axis torque (spec 3.2.8)', 0.0)
    coulomb_torque_n_m: float = _f(
        3070.0, 'N m', 'chosen: running friction 0.8 x breakout (spec 3.2.7.3)', 0.0)
    brake_torque_n_m: float = _f(
        191835.0, 'N m', 'spec 3.2.7.1.3: each brake stalls its motor at rated torque '
        '(K_T I_rated n)', 0.0)
    # --- travel (spec 3.2.1.4, 3.2.1.6)
    lower_limit_rad: float = _f(TRAVEL_RAD['az'][0], 'rad', 'spec 3.2.1.4: -270 deg',
                                -2.0 * math.pi, 2.0 * math.pi)
    upper_limit_rad: float = _f(TRAVEL_RAD['az'][1], 'rad', 'spec 3.2.1.4: +270 deg',
                                -2.0 * math.pi, 2.0 * math.pi)
    override_travel_rad: float = _f(math.radians(2.0), 'rad',
                                    'chosen: 2 deg beyond the switch', 0.0)
    limit_switch_spread_rad: float = _f(
        math.radians(0.01), 'rad', 'chosen: the second switch of each redundant pair trips '
        'this much further out than the first (real pairs never trip together)', 0.0, 0.01)
    overspeed_trip_rad_s: float = _f(
        1.5 * SLEW_RATE_RAD_S, 'rad/s', "chosen: the drive's hardwired overspeed "
        'trip, 150 % of the 20 deg/min slew (spec 3.2.7.1), behind the supervisor 125 %',
        1e-5, 1.0)
    hard_stop_margin_rad: float = _f(math.radians(3.0), 'rad',
                                     'chosen: 3 deg beyond the switch', 0.0)
    stow_angle_rad: float = _f(0.0, 'rad', 'spec 3.2.7.5: az reference / el zenith',
                               -2.0 * math.pi, 2.0 * math.pi)
    stow_tolerance_rad: float = _f(
        math.radians(0.1), 'rad', 'chosen: pin insertion window', 0.0, 0.1)
    # --- sensors (spec 3.2.6)
    encoder_bits: int = field(default=17, metadata={
        'unit': 'bit', 'src': 'spec 3.2.6: 17-bit encoder', 'range': (8, 32)})
    tach_noise_rad_s: float = _f(2.0e-6, 'rad/s', 'chosen: tach noise rms per sample', 0.0)
    current_noise_a: float = _f(0.01, 'A', 'chosen: current sense noise rms', 0.0)
    wind_torque_scale: float = _f(1.0, '1', 'chosen: lever-arm factor on the wind torque '
                                  '(negative: the torque reversed)', -10.0, 10.0)
    # --- motor thermal model (spec 3.2.7.1.1 duty cycle, 3.2.4.1.3 overload signal)
    ambient_temperature_k: float = _f(293.15, 'K', 'chosen: 20 C cooling air', 1.0)
    rated_temperature_rise_k: float = _f(60.0, 'K', 'chosen: winding rise at 100%', 0.0)
    thermal_time_constant_s: float = _f(
        300.0, 's', 'chosen: winding/frame time constant (forced cooled)', 1.0)
    hotspot_time_constant_s: float = _f(
        0.3, 's', 'chosen: winding hot-spot time constant (200%/0.5 s rule)', 1e-3, 0.9)
    repeat_time_constant_s: float = _f(
        20.0, 's', 'chosen: overload-relay memory (200% once a minute rule)', 1.0)

    def __post_init__(self):
        """Validate every field (ValueError names the value and the valid range)."""
        _check_range('axis', self)
        if self.lower_limit_rad >= self.upper_limit_rad:
            raise ValueError(f'lower_limit_rad {self.lower_limit_rad} must be below '
                             f'upper_limit_rad {self.upper_limit_rad}')
        if self.current_limit_a < self.rated_current_a:
            raise ValueError(f'current_limit_a {self.current_limit_a} A must be >= '
                             f'rated_current_a {self.rated_current_a} A')
        if self.hard_stop_margin_rad < self.override_travel_rad:
            raise ValueError('hard_stop_margin_rad must be >= override_travel_rad')
        if self.torque_bias_a >= self.current_limit_a:
            raise ValueError(f'torque_bias_a {self.torque_bias_a} A must be below '
                             f'current_limit_a {self.current_limit_a} A')
        if self.coulomb_torque_n_m > self.breakout_torque_n_m:
            raise ValueError(f'coulomb_torque_n_m {self.coulomb_torque_n_m} must be <= '
                             f'breakout_torque_n_m {self.breakout_torque_n_m}')

    # ---- derived quantities (J, 2 n^2 J_m, f, K_r: memo.DriveQuantities) -----------
    @property
    def rated_axis_torque_n_m(self) -> float:
        """Rated axis torque 2 K_T I_rated n [N m] (spec 3.2.7.1.2: 283,000 ft-lb)."""
        return 2.0 * self.torque_constant_n_m_a * self.rated_current_a * self.gear_ratio

    @property
    def torque_per_amp_n_m_a(self) -> float:
        """Axis torque per motor ampere n K_T [N m/A] (memo Eq. 1.16)."""
        return self.gear_ratio * self.torque_constant_n_m_a

    @property
    def encoder_quantum_rad(self) -> float:
        """Encoder quantum 2 pi / 2^bits [rad] (spec 3.2.6)."""
        return 2.0 * math.pi / (1 << self.encoder_bits)

    @property
    def hard_stops_rad(self) -> Tuple[float, float]:
        """Lower and upper hard-stop angles [rad]."""
        return (self.lower_limit_rad - self.hard_stop_margin_rad,
                self.upper_limit_rad + self.hard_stop_margin_rad)


def elevation_defaults() -> AxisParams:
    """Nominal elevation axis (CHOSEN structure: the memo gives azimuth values only).

    J_a = 1.2e6 slug ft^2, K_s = 3.6e8 ft-lb/rad, zeta = 0.02 (brief), travel +5..+125 deg
    (spec 3.2.1.6), stow pin at the zenith (spec 3.2.7.5).
    """
    return AxisParams(axis_inertia_kg_m2=memo.AXIS_INERTIA_KG_M2['el'],
                      structure_stiffness_n_m_rad=memo.STRUCTURE_STIFFNESS_N_M_RAD['el'],
                      lower_limit_rad=TRAVEL_RAD['el'][0],
                      upper_limit_rad=TRAVEL_RAD['el'][1],
                      stow_angle_rad=math.pi / 2.0)


def wind_from_speeds(mean_speed_m_s: float, gust_speed_m_s: float,
                     gust_sigmas: float = 3.0, c_w: float = C_W_SI) -> Tuple[float, float]:
    """Mean torque and rms gust torque of a wind "V0 gusting to V_gust".

    The gust peak is read as ``gust_sigmas`` standard deviations of the fluctuation V_1
    (a CHOSEN reading: the spec gives no statistics), sigma_V1 = (V_gust - V0)/gust_sigmas.

    Parameters
    ----------
    mean_speed_m_s : float
        Mean wind V0 [m/s].
    gust_speed_m_s : float
        Peak gust speed [m/s].
    gust_sigmas : float
        Number of standard deviations the peak gust represents [1].
    c_w : float
        Wind torque constant C_w [N m/(m/s)^2] (memo Eq. 2.4, 2.8).

    Returns
    -------
    (mean_torque_n_m, gust_rms_torque_n_m)
        Mean torque C_w (V0^2 + sigma_V1^2) (memo Eq. 2.11) and rms gust torque
        beta = 2 C_w V0 sigma_V1 (memo Eq. 2.13, 2.17) [N m].
    """
    if not (gust_speed_m_s >= mean_speed_m_s >= 0.0) or gust_sigmas <= 0.0:
        raise ValueError('need gust_speed_m_s >= mean_speed_m_s >= 0 and gust_sigmas > 0')
    sigma = (gust_speed_m_s - mean_speed_m_s) / gust_sigmas
    return c_w * (mean_speed_m_s ** 2 + sigma ** 2), 2.0 * c_w * mean_speed_m_s * sigma


@dataclass(frozen=True)
class WindParams:
    """Wind torque: mean C_w V0^2 plus an Ornstein-Uhlenbeck gust (memo Eq. 2.11-2.18).

    ``preset`` other than ``custom`` overrides the numeric fields (see :meth:`resolved`):
    - ``calm``: no wind.
    - ``worst_case``: wg = 0.36 rad/s, beta = 26,400 ft-lb = 35,793 N m (spec 3.2.8); the
      spec gives the fluctuation only, so the mean torque is 0 (a steady load the type-2
      loop removes, memo Eq. 1.34).
    - ``gusty_20_30_mph`` (spec 3.2.7.1): V0 = 20 mph = 8.941 m/s, gust to 30 mph read as
      3 sigma, sigma_V1 = 1.490 m/s; beta = 2 C_w V0 sigma_V1 = 77,770 N m = 57,360 ft-lb
      (Eq. 2.13/2.17); mean = C_w (V0^2 + sigma_V1^2) = 239,800 N m = 176,870 ft-lb
      (Eq. 2.11); wg = 0.36 rad/s (the worst-case break).

    ``mean_speed_m_s`` and ``gust_speed_m_s`` are what the anemometer reads of it (vla_plant
    .wind.Anemometer: V0 + V1, V1 the gust torque over 2 C_w V0, memo Eq. 2.13): calm 0/0;
    gusty 20/30 mph; worst_case V0 = 15 mph (CHOSEN: the spec gives the torque only) with
    the fluctuation its beta implies, sigma_V1 = beta / (2 C_w V0) = 0.914 m/s, so a gust
    to V0 + 3 sigma_V1 = 21.1 mph; custom: as given.
    """

    preset: str = field(default='worst_case', metadata={
        'unit': '', 'src': 'one of calm, worst_case, gusty_20_30_mph, custom (custom: the '
        'numbers below)'})
    mean_torque_n_m: float = _f(0.0, 'N m', 'memo Eq. 2.11: C_w (V0^2 + <V1^2>)', -1e7, 1e7)
    gust_rms_torque_n_m: float = _f(memo.GUST_RMS_TORQUE_N_M, 'N m', 'memo Eq. 2.17: beta',
                                    0.0)
    gust_break_rad_s: float = _f(memo.GUST_BREAK_RAD_S, 'rad/s',
                                 'memo Eq. 2.18: wg (spec 3.2.8)', 1e-6, 1e3)
    mean_speed_m_s: float = _f(0.0, 'm/s', "the anemometer's mean speed V0 (presets fill it; "
                               'set at run time, the wind torques follow it, Eq. 2.11-2.17)',
                               0.0, 100.0)
    gust_speed_m_s: float = _f(0.0, 'm/s', "the anemometer's peak gust, V0 + 3 sigma_V1",
                               0.0, 100.0)

    def __post_init__(self):
        """Validate the preset name and the numbers."""
        if self.preset not in WIND_PRESETS:
            raise ValueError(f'wind.preset {self.preset!r} not one of {WIND_PRESETS}')
        _check_range('wind', self)

    def resolved(self) -> 'WindParams':
        """Return the parameters with the preset's numbers filled in."""
        if self.preset == 'calm':
            return replace(self, mean_torque_n_m=0.0, gust_rms_torque_n_m=0.0,
                           mean_speed_m_s=0.0, gust_speed_m_s=0.0)
        if self.preset == 'worst_case':
            beta, v0 = memo.GUST_RMS_TORQUE_N_M, WORST_CASE_MEAN_SPEED_M_S
            return replace(self, mean_torque_n_m=0.0, gust_rms_torque_n_m=beta,
                           gust_break_rad_s=memo.GUST_BREAK_RAD_S, mean_speed_m_s=v0,
                           gust_speed_m_s=v0 + 3.0 * beta / (2.0 * C_W_SI * v0))
        if self.preset == 'gusty_20_30_mph':
            mean, beta = wind_from_speeds(20.0 * MPH, 30.0 * MPH)
            return replace(self, mean_torque_n_m=mean, gust_rms_torque_n_m=beta,
                           gust_break_rad_s=memo.GUST_BREAK_RAD_S, mean_speed_m_s=20.0 * MPH,
                           gust_speed_m_s=30.0 * MPH)
        return self


_MOUNT_RANGE = (-math.radians(1.0), math.radians(1.0))     # [rad] +-1 deg


def _m(text):
    return _f(0.0, 'rad', f'TPOINT {text}; chosen: 0', *_MOUNT_RANGE)


@dataclass(frozen=True)
class MountParams:
    """The mount's geometric errors, named as TPOINT names them (vla_plant.mount builds the
    beam from them; vla_ephemeris.pointing_model holds their first-order signatures)."""

    ia_rad: float = _m('IA: azimuth encoder zero offset')
    ie_rad: float = _m('IE: elevation encoder zero offset')
    ca_rad: float = _m('CA: collimation, beam not square to the elevation axis')
    npae_rad: float = _m('NPAE: elevation axis not square to the azimuth axis')
    an_rad: float = _m('AN: azimuth axis tilted toward north')
    aw_rad: float = _m('AW: azimuth axis tilted toward west')
    tf_rad: float = _m('TF: tube flexure, beam raised by TF cos(el)')
    aces_rad: float = _m('ACES: azimuth encoder eccentricity, sin(az) part')
    acec_rad: float = _m('ACEC: azimuth encoder eccentricity, cos(az) part')
    eces_rad: float = _m('ECES: elevation encoder eccentricity, sin(el) part')

    def __post_init__(self):
        """Validate the ranges."""
        _check_range('mount', self)

    @property
    def perfect(self) -> bool:
        """True when the mount has no geometric error."""
        return not any(getattr(self, f.name) for f in fields(self))


@dataclass(frozen=True)
class PlantParams:
    """The whole plant: both axes, model fidelity, internal step, wind."""

    az: AxisParams = field(default_factory=AxisParams)
    el: AxisParams = field(default_factory=elevation_defaults)
    wind: WindParams = field(default_factory=WindParams)
    mount: MountParams = field(default_factory=MountParams)
    fidelity: str = field(default='flexible', metadata={
        'unit': '', 'src': 'rigid memo Eq. 1.16-1.24; flexible Eq. 1.35-1.38; '
        'geared Eq. 1.45-1.48'})
    step_s: float = _f(1e-3, 's', 'chosen: internal step (ZOH exact)', 1e-5, 0.01)

    def __post_init__(self):
        """Validate the fidelity name and the step."""
        if self.fidelity not in FIDELITIES:
            raise ValueError(f'fidelity {self.fidelity!r} not one of {FIDELITIES}')
        _check_range('plant', self)

    def axis(self, name: str) -> AxisParams:
        """Return the parameters of axis ``'az'`` or ``'el'``."""
        if name not in ('az', 'el'):
            raise ValueError(f'axis {name!r} not one of az, el')
        return self.az if name == 'az' else self.el

    def to_dict(self) -> Dict[str, object]:
        """Flat dict of the node's parameter names (``az.axis_inertia_kg_m2`` ...)."""
        out: Dict[str, object] = {'fidelity': self.fidelity, 'step_s': self.step_s}
        for prefix in _GROUPS:
            obj = getattr(self, prefix)
            for f in fields(obj):
                out[f'{prefix}.{f.name}'] = getattr(obj, f.name)
        return out

    @staticmethod
    def describe(name: str) -> Tuple[str, str, Tuple[float, float]]:
        """Return (unit, source, range) of a flat parameter name, for node descriptors."""
        prefix, _, short = name.rpartition('.')
        if prefix not in _GROUPS and prefix != '':
            raise _unknown(name)
        for f in fields(_GROUPS.get(prefix, PlantParams)):
            if f.name == short:
                return (f.metadata.get('unit', ''), f.metadata.get('src', ''),
                        f.metadata.get('range', (-math.inf, math.inf)))
        raise _unknown(name)

    @classmethod
    def from_dict(cls, d: Dict[str, object]) -> 'PlantParams':
        """Build from a flat dict of node parameter names; missing names keep nominal values.

        Raises
        ------
        ValueError
            On an unknown name or an invalid value (the message names both).
        """
        base = cls()
        groups: Dict[str, Dict[str, object]] = {g: {} for g in (*_GROUPS, '')}
        for key, value in d.items():
            prefix, _, short = key.rpartition('.')
            if prefix not in groups:
                raise _unknown(key)
            names = {f.name: f for f in fields(_GROUPS.get(prefix, PlantParams))}
            if short not in names or (prefix == '' and short in _GROUPS):
                raise _unknown(key)
            default = names[short].default
            if isinstance(default, int) and not isinstance(default, bool):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                if not isinstance(value, int) or isinstance(value, bool):
                    raise ValueError(f'{key} = {value!r} must be an integer')
            elif isinstance(default, float):
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ValueError(f'{key} = {value!r} must be a number')
                value = float(value)
            groups[prefix][short] = value
        built = {}
        for g in _GROUPS:
            try:
                built[g] = replace(getattr(base, g), **groups[g])
            except ValueError as exc:      # name the parameter as the user wrote it
                text = str(exc)
                raise ValueError(g + text[text.index('.'):] if text.startswith(
                    ('axis.', 'wind.', 'mount.')) else text) from None
        return cls(**built, **groups[''])


# the parameter groups of PlantParams: flat names '<group>.<field>'
_GROUPS = {'az': AxisParams, 'el': AxisParams, 'wind': WindParams, 'mount': MountParams}

# Parameters renamed so that the plant, the servo and the wind analysis name each memo
# quantity alike (vla_common.memo.AxisQuantities): a config with an old name is refused
# with the new one, not silently ignored.
RENAMED_PARAMS = {
    **{f'{ax}.inertia_kg_m2': f'{ax}.axis_inertia_kg_m2' for ax in ('az', 'el')},
    **{f'{ax}.motor_torque_constant_n_m_a': f'{ax}.torque_constant_n_m_a'
       for ax in ('az', 'el')},
    'wind.break_rad_s': 'wind.gust_break_rad_s',
}


def _unknown(name: str) -> ValueError:
    if name in RENAMED_PARAMS:
        return ValueError(f'plant parameter {name!r} was renamed {RENAMED_PARAMS[name]!r}')
    return ValueError(f'unknown plant parameter {name!r}')
