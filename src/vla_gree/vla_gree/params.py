"""Parameters of the GREE emulator (JPL GREE report, Tables 1 and 2, Eq. 1-12).

Every field is SI with its unit and source beside it.  The report's numbers are used as
printed; where a printed number does not add up with the others, the derived value is a
property and the difference is written beside it (and in the issue note).
"""

from dataclasses import dataclass, field, fields, MISSING
import math

#: standard gravity [m/s^2] (the report's "g"; its value is not printed)
G_STANDARD_M_S2 = 9.80665
MDEG_RAD = math.radians(1e-3)          # 1 mdeg [rad], the report's unit for noise and drift
SECONDS_PER_DAY = 86400.0

_ACCEL_MODES = ('gravity', 'specific_force')
_MOTOR_DRIVES = ('current', 'voltage')
_INTEGRATORS = ('exponential', 'rk4')
# The parameters (GreeParams.to_dict keys) that take one of a fixed set of words.
CHOICES = {'integrator': _INTEGRATORS, 'motor.drive': _MOTOR_DRIVES,
           'accel.mode': _ACCEL_MODES}


def _check_positive(obj, allow_zero=()):
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if not math.isfinite(v):
            raise ValueError(f'{type(obj).__name__}.{f.name} = {v!r}: must be finite')
        if f.name in allow_zero:
            if v < 0.0:
                raise ValueError(f'{type(obj).__name__}.{f.name} = {v!r}: valid range >= 0')
        elif v <= 0.0:
            raise ValueError(f'{type(obj).__name__}.{f.name} = {v!r}: valid range > 0')


@dataclass(frozen=True)
class MassParams:
    """Mass properties of the two-DOF rigid-body model (report Table 1, Eq. 1-5)."""

    i1_kg_m2: float = 1.28e-2     # [kg m^2] rotor inertia about COM1 (Table 1, I_1)
    i2_kg_m2: float = 5.65e-4     # [kg m^2] accelerometer member inertia (Table 1, I_2)
    m1_kg: float = 1.02           # [kg] rotor mass (Table 1, m_1)
    m2_kg: float = 1.20e-4        # [kg] pendulous mass (Table 1, m_2)
    l1_m: float = 5.00e-3         # [m] rotor COM imbalance from rotor axis (Table 1, l_1)
    l2_m: float = 8.89e-3         # [m] pendulous COM from accelerometer axis (Table 1, l_2)
    k1_m: float = 1.00e-2         # [m] accelerometer axis from COM1 (Table 1, k_1)
    l0_m: float = 1.00            # [m] GREE off-axis mounting from elevation axis (Eq. 5)
    g_m_s2: float = G_STANDARD_M_S2   # [m/s^2] gravity (Eq. 2)

    def __post_init__(self):
        """Validate: every length, mass and inertia > 0 (l0 and l1 may be 0)."""
        _check_positive(self, allow_zero=('l0_m', 'l1_m'))

    @property
    def j1_kg_m2(self) -> float:
        """Rotor inertia about the rotor axis [kg m^2] (Eq. 4a coefficient of theta1'')."""
        return self.i1_kg_m2 + self.m1_kg * self.l1_m ** 2 + self.m2_kg * (
            self.l1_m + self.k1_m) ** 2

    @property
    def j2_kg_m2(self) -> float:
        """Pendulous member inertia about its axis [kg m^2] (Eq. 4b, I_2 + m_2 l_2^2)."""
        return self.i2_kg_m2 + self.m2_kg * self.l2_m ** 2

    @property
    def k_x_kg_m(self) -> float:
        """Vibration scale factor [kg m] (Eq. 4a: l1 (m1+m2) + k1 m2; Table 1 prints 5.09e-3)."""
        return self.l1_m * (self.m1_kg + self.m2_kg) + self.k1_m * self.m2_kg

    @property
    def k_r_per_kg_m2(self) -> float:
        """Rotor transfer-function gain [1/(kg m^2)] (Eq. 7: 1/(I1 + m1 l1^2); Table 1 77.8)."""
        return 1.0 / (self.i1_kg_m2 + self.m1_kg * self.l1_m ** 2)

    @property
    def omega0_rad_s(self) -> float:
        """Gravity (pendulum) frequency of the rotor [rad/s] (Eq. 7; Table 1 prints 1.97)."""
        return math.sqrt(self.m1_kg * self.l1_m * self.g_m_s2 * self.k_r_per_kg_m2)


@dataclass(frozen=True)
class MotorParams:
    """Brushless DC torque motor (report Table 2, Eq. 6)."""

    k_t_n_m_a: float = 0.191      # [N m/A] torque constant (Table 2; OCR prints "k_r")
    k_v_v_s_rad: float = 0.191    # [V s/rad] back-emf constant (Table 2)
    r_ohm: float = 24.0           # [ohm] coil resistance (Table 2)
    l_h: float = 4.32e-2          # [H] coil inductance (Table 2); r/l = 555.6 rad/s = p3
    v_max_v: float = 28.0         # [V] supply limit (CHOSEN: not in the report)
    drive: str = 'current'        # 'current' (ideal current amplifier, i = v/r) | 'voltage'
    # (Eq. 6 literally).  With Eq. 6's 555 rad/s coil pole inside the 2 pi 500 rad/s loop,
    # the Eq. 12 design is unstable (poles +590 +- 1920j rad/s); see controller.py.

    def __post_init__(self):
        """Validate constants > 0 and the drive name."""
        _check_positive(self)
        if self.drive not in _MOTOR_DRIVES:
            raise ValueError(f'MotorParams.drive = {self.drive!r}: one of {_MOTOR_DRIVES}')

    @property
    def p3_rad_s(self) -> float:
        """Coil half-power frequency r/l [rad/s] (Eq. 6; Table 2 prints 555)."""
        return self.r_ohm / self.l_h

    @property
    def i_max_a(self) -> float:
        """Current limit v_max/r [A] (stall current at the supply voltage)."""
        return self.v_max_v / self.r_ohm


@dataclass(frozen=True)
class AccelerometerParams:
    """Torque-balanced pendulous accelerometer (report Section II-III, Table 2, Fig. 4)."""

    sf_v_rad: float = 287.0       # [V/rad] scale factor SF (Table 2)
    break_hz: float = 2000.0      # [Hz] critically damped double pole p1 = p2 (Table 2)
    mode: str = 'gravity'         # 'gravity': senses g sin(theta2) (the report's Fig. 7/10
    # model, base acceleration acts only through the Eq. 4 torques) | 'specific_force':
    # senses the apparent gravity g - a0 at the rotor axis (Eq. 4b RHS, Eq. 5).  The
    # accelerometer's own lever arm l1 + k1 is left out: it would add the rotor's tangential
    # acceleration and leave an undamped 25.6 rad/s mode (test_gree_controller.py)
    noise_rms_rad: float = 0.32 * MDEG_RAD   # [rad] short-term noise rms (Sec. II, 0.32 mdeg)
    noise_bandwidth_hz: float = 250.0        # [Hz] noise-equivalent bandwidth (Sec. II)
    drift_3sigma_rad: float = 0.8613 * MDEG_RAD  # [rad] STATIONARY 3-sigma of the bias;
    # chosen so that after removing a linear trend over 27 days (Fig. 4b) the expected
    # 3-sigma is the report's 0.8 mdeg (detrending removes 7 % at a 1-day correlation time;
    # test_gree_noise.py computes the exact expectation)
    drift_corr_time_s: float = 1.0 * SECONDS_PER_DAY  # [s] bias correlation time (CHOSEN)
    drift_trend_rad_s: float = 0.0   # [rad/s] linear bias trend; report: 0.2 mdeg / 27 d seen,
    # blamed on pier micro-tilt, so 0 by default (0.2 mdeg/27 d = 1.50e-12 rad/s)

    def __post_init__(self):
        """Validate: positive constants, noise and drift >= 0, mode name."""
        if self.mode not in _ACCEL_MODES:
            raise ValueError(f'AccelerometerParams.mode = {self.mode!r}: one of {_ACCEL_MODES}')
        if not math.isfinite(self.drift_trend_rad_s):
            raise ValueError(f'drift_trend_rad_s = {self.drift_trend_rad_s!r}: must be finite')
        _check_positive(self, allow_zero=('noise_rms_rad', 'drift_3sigma_rad',
                                          'drift_trend_rad_s'))

    @property
    def p1_rad_s(self) -> float:
        """Break frequency [rad/s] (Table 2, 2000 Hz)."""
        return 2.0 * math.pi * self.break_hz


@dataclass(frozen=True)
class FrictionParams:
    """Dahl friction of the optical-encoder bearing (report Eq. 8-9, Table 2)."""

    t_c_n_m: float = 5.30e-3      # [N m] Coulomb torque T_c (Table 2)
    tau_c_rad: float = 4.00e-4    # [rad] spatial constant tau_c (Table 2)

    def __post_init__(self):
        """Validate: both > 0."""
        _check_positive(self)

    @property
    def k_n_m_rad(self) -> float:
        """Linearised spring constant T_c/tau_c [N m/rad] (Eq. 9; Table 2 prints 13.2)."""
        return self.t_c_n_m / self.tau_c_rad


@dataclass(frozen=True)
class ControllerParams:
    """Closed-loop pole targets of the Eq. 12 pole placement, and status thresholds."""

    w1_rad_s: float = 2.0 * math.pi * 0.01   # [rad/s] w1 (Sec. III, 2 pi 0.01)
    w2_rad_s: float = 2.0 * math.pi * 500.0  # [rad/s] w2 (Sec. III, 2 pi 500)
    w3_rad_s: float = 2.0 * math.pi * 500.0  # [rad/s] w3 (Sec. III, 2 pi 500)
    nulled_threshold_rad: float = 1.0 * MDEG_RAD  # [rad] |null error| below: NULLED (the
    # report's 1 mdeg error budget, Sec. IV)

    def __post_init__(self):
        """Validate: all > 0."""
        _check_positive(self)


@dataclass(frozen=True)
class EncoderParams:
    """Optical encoder on the rotor shaft, and the GREE -> boresight calibration."""

    quantum_rad: float = 2.0 * math.pi / 2 ** 21   # [rad] count size (CHOSEN, 21 bit,
    # 3.0e-6 rad = 0.17 mdeg; the report gives none); 0 disables quantisation
    mount_offset_rad: float = 0.0        # [rad] true GREE-to-boresight misalignment
    calibration_offset_rad: float = 0.0  # [rad] the calibration's estimate of it (Sec. II)

    def __post_init__(self):
        """Validate: quantum >= 0, offsets finite and within (-pi/2, pi/2)."""
        if not (math.isfinite(self.quantum_rad) and 0.0 <= self.quantum_rad < 0.01):
            raise ValueError(f'EncoderParams.quantum_rad = {self.quantum_rad!r}: '
                             'valid range [0, 0.01)')
        for name in ('mount_offset_rad', 'calibration_offset_rad'):
            v = getattr(self, name)
            if not math.isfinite(v) or abs(v) >= math.pi / 2:
                raise ValueError(f'EncoderParams.{name} = {v!r}: valid range (-pi/2, pi/2)')


@dataclass(frozen=True)
class DisturbanceParams:
    """Disturbances: a stand-in for the DSS-14 vibration (Fig. 12 is absent) and the jitter.

    Vibration stand-in: in each of the x (down) and y (horizontal, tangential at el = 0)
    directions of the GREE mount, a sum of ``vib_lines`` sinusoids with random phases at
    log-spaced frequencies from ``vib_f_lo_hz`` to ``vib_f_hi_hz``; their amplitudes follow
    the magnitude of a structural mode |1/(1 - (f/f_r)^2 + 2j zeta f/f_r)| and are scaled
    so that the total rms acceleration per axis is ``vib_rms_m_s2``.  Default 0.01 m/s^2
    (1 milli-g) rms, 0.5-30 Hz, mode at 2.0 Hz with zeta 0.05 (CHOSEN: a 70-m antenna's
    lowest structural modes are a few Hz).  Jitter (Sec. IV): eps += A sin(2 pi f t).
    """

    vib_rms_m_s2: float = 0.01    # [m/s^2] rms of each vibration acceleration (stand-in)
    vib_f_lo_hz: float = 0.5      # [Hz] lowest line
    vib_f_hi_hz: float = 30.0     # [Hz] highest line
    vib_mode_hz: float = 2.0      # [Hz] structural mode shaping the spectrum
    vib_mode_zeta: float = 0.05   # [-] its damping ratio
    vib_lines: int = 40           # [-] number of lines per axis
    jitter_amplitude_rad: float = 0.0   # [rad] elevation jitter (Sec. IV uses 0.01 rad)
    jitter_hz: float = 20.0             # [Hz] jitter frequency (Sec. IV: 20 Hz)

    def __post_init__(self):
        """Validate ranges; f_lo < f_hi; lines >= 1."""
        _check_positive(self, allow_zero=('vib_rms_m_s2', 'jitter_amplitude_rad'))
        if self.vib_f_lo_hz >= self.vib_f_hi_hz:
            raise ValueError(f'vib_f_lo_hz = {self.vib_f_lo_hz} must be < vib_f_hi_hz = '
                             f'{self.vib_f_hi_hz}')
        if int(self.vib_lines) != self.vib_lines or self.vib_lines < 1:
            raise ValueError(f'vib_lines = {self.vib_lines!r}: integer >= 1')
        if self.jitter_amplitude_rad > 0.1:
            raise ValueError(f'jitter_amplitude_rad = {self.jitter_amplitude_rad}: '
                             'valid range [0, 0.1]')


@dataclass(frozen=True)
class GreeParams:
    """All GREE emulator parameters, plus the integrator and its steps (emulator.py)."""

    mass: MassParams = field(default_factory=MassParams)
    motor: MotorParams = field(default_factory=MotorParams)
    accel: AccelerometerParams = field(default_factory=AccelerometerParams)
    friction: FrictionParams = field(default_factory=FrictionParams)
    controller: ControllerParams = field(default_factory=ControllerParams)
    encoder: EncoderParams = field(default_factory=EncoderParams)
    disturbance: DisturbanceParams = field(default_factory=DisturbanceParams)
    integrator: str = 'exponential'   # 'exponential' (exact linear part + exponential
    # quadrature of the rest, stable at any step) | 'rk4' (the former fixed-step RK4, kept
    # for comparison: stable only below about 0.2 ms, checked at construction)
    dt_internal_s: float = 20e-3   # [s] integration step: the exponential integrator's step
    # (its nonlinear remainder is re-evaluated once per step), or the RK4 step (use 1e-4);
    # a ``step`` call longer than this is split; see emulator.py for the measurements
    dt_sample_s: float = 100e-6    # [s] exponential integrator: spacing of the input samples
    # inside a step (elevation, vibration, noise, friction) and the sub-step while the drive
    # clips; not used by RK4

    def __post_init__(self):
        """Validate the integrator name and the steps (RK4 stability is checked later)."""
        if self.integrator not in _INTEGRATORS:
            raise ValueError(f'GreeParams.integrator = {self.integrator!r}: one of '
                             f'{_INTEGRATORS}')
        if not (math.isfinite(self.dt_internal_s) and 0.0 < self.dt_internal_s <= 0.1):
            raise ValueError(f'dt_internal_s = {self.dt_internal_s!r}: valid range (0, 0.1]')
        if not (math.isfinite(self.dt_sample_s) and 0.0 < self.dt_sample_s <= 1e-3):
            raise ValueError(f'dt_sample_s = {self.dt_sample_s!r}: valid range (0, 1e-3]')

    @classmethod
    def _top_level(cls):
        """Names of the fields that are not parameter groups (integrator and steps)."""
        return tuple(f.name for f in fields(cls) if f.default_factory is MISSING)

    @classmethod
    def from_dict(cls, d: dict) -> 'GreeParams':
        """Build from a flat dict of ``<group>.<field>`` names (the node's parameters).

        Unknown keys raise ValueError.
        """
        top_names = cls._top_level()
        groups = {f.name: f for f in fields(cls) if f.name not in top_names}
        kw = {name: {} for name in groups}
        top = {}
        for key, value in d.items():
            if key in top_names:
                top[key] = str(value) if key == 'integrator' else float(value)
                continue
            group, _, name = key.partition('.')
            if group not in groups:
                raise ValueError(f'unknown GREE parameter {key!r}')
            cls_g = groups[group].default_factory
            names = {f.name for f in fields(cls_g)}
            if name not in names:
                raise ValueError(f'unknown GREE parameter {key!r}')
            kw[group][name] = value
        built = {g: groups[g].default_factory(**kw[g]) for g in groups}
        return cls(**built, **top)

    def to_dict(self) -> dict:
        """Flat ``<group>.<field>`` dict, the inverse of :meth:`from_dict`."""
        top_names = self._top_level()
        out = {name: getattr(self, name) for name in top_names}
        for f in fields(self):
            if f.name in top_names:
                continue
            sub = getattr(self, f.name)
            for g in fields(sub):
                out[f'{f.name}.{g.name}'] = getattr(sub, g.name)
        return out
