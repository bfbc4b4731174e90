"""One axis of the servo: the digital position loop about the drive's rate loop (spec 3.2.4).

Pure core (no rclpy, no clock): the node passes every measurement and ``dt_s`` in.

Structure (memo Section I, spec 3.2.4-3.2.4.2, the split of node-graph.md):

* Rate loop (spec 3.2.4.1): analog hardware of the drive section, modelled in vla_plant
  (``AxisParams.rate_loop_tau_s``, torque bias, current limit) and run at the plant's
  integration step. Total current demand ``d = 2 K_r (w_cmd - w_tach) + i_ff``, motor
  currents ``d/2 +- bias``; with the rigid plant J w' = n K_T (i1 + i2) (memo Eq.
  1.16-1.17) the closed rate loop is 1/(tau_r s + 1), tau_r = J/(2 n K_T K_r): the memo's
  voltage-driven motor (Eq. 1.18-1.22) written as a proportional loop. This module holds
  the controller's view of it (the same numbers) for the design check in design.py.
* Position loop, one sample per encoder sample (50 Hz, ``position_period_s``): C(s) = Ka
  (tau1 s + 1) / (s (tau2 s + 1)) so that C(s) / (s (tau_r s + 1)) approximates memo Eq.
  1.15 (in the reading of seed-reading.md); tau1, tau2, Ka from the crossover wc by memo
  Eq. 1.28-1.32. Discretised with Tustin prewarped at wc: the bilinear map is
  stable-to-stable and, with prewarping, exact in gain and phase at the crossover, where
  the margins are decided; at wc T = 0.034 rad the remaining distortion is < 0.1 %. The
  rate command is held by the drive for the period (ZOH), whose T/2 lag (0.6 deg at
  1.7 rad/s) the design module accounts.
* Feedforward (beyond the memo): commanded rate added to the rate command and commanded
  acceleration as a current feedforward J a / (n K_T) to the drive. With both the loop
  sees zero error for any command that the rate loop can follow (see design.py and
  test_servo_loop.py for what it gains).
* Anti-windup: the integrator is frozen while the rate command, a limit clamp or the
  drive's current limit (reported by the drive) saturates in the direction the error
  pushes (conditional integration).
* Bumpless transfer (spec 3.2.3): on entering or switching operating modes the compensator
  states are initialised from the present measurement, so the rate command starts at the
  measured tachometer rate and only the error integrates from there.
* Defence in depth: the rate command is never allowed to point further into a tripped limit
  (switch or soft travel limit), whatever the supervisor does.
"""

from dataclasses import dataclass, fields
import math
from typing import Mapping, Optional, Tuple

from vla_common import memo
from vla_common.memo import compensation_constants
from vla_common.mount import SLEW_ACCEL_RAD_S2, SLEW_RATE_RAD_S, TRAVEL_RAD

# Mode numbers: the single definition is AxisStatus.MODE_* in vla_interfaces; repeated here
# as plain ints so the core needs no ROS import (test_servo_modes checks they agree).
MODE_EMERGENCY_OFF = 0
MODE_POWER_OFF = 1
MODE_PRE_STANDBY = 2
MODE_STANDBY = 3
MODE_LOCAL_RATE = 4
MODE_LOCAL_POSITION = 5
MODE_REMOTE_POSITION = 6
MODE_STOW = 7                # the stow slew: entered by the supervisor only (vla_servo.stow)
OPERATING_MODES = (MODE_LOCAL_RATE, MODE_LOCAL_POSITION, MODE_REMOTE_POSITION, MODE_STOW)
POSITION_MODES = (MODE_LOCAL_POSITION, MODE_REMOTE_POSITION, MODE_STOW)
ALL_MODES = tuple(range(8))

DEG = math.pi / 180.0
DISCRETISATIONS = ('tustin_prewarp', 'tustin')
CONTROLLERS = ('memo', 'lqg')     # the position law: memo Eq. 1.15 lead-lag, or vla_servo.lqg


_AXIS_DEFAULTS = {
    # memo Eq. 1.43 (azimuth) and the brief's elevation structure (vla_common.memo)
    axis: dict(axis_inertia_kg_m2=memo.AXIS_INERTIA_KG_M2[axis],
               structure_stiffness_n_m_rad=memo.STRUCTURE_STIFFNESS_N_M_RAD[axis],
               lower_limit_rad=TRAVEL_RAD[axis][0], upper_limit_rad=TRAVEL_RAD[axis][1])
    for axis in ('az', 'el')
}


# The rate command is clipped this far above the reference's rate limit, so that the loop
# can still correct while its reference runs at the limit (a slew at 20 deg/min): clipped at
# the limit itself, the integrator froze for the whole constant-rate leg and the axis
# overshot the deceleration's start at 1.3x the 15 deg/min^2. The drive's own overspeed
# trip is 1.5x (vla_plant).
RATE_COMMAND_HEADROOM = 1.02


@dataclass(frozen=True)
class AxisLoopParams(memo.DriveQuantities):
    """Parameters of one axis loop (controller view of the plant + compensation).

    Every field is SI; the source is given beside it. Build per axis with
    :meth:`for_axis` and from the node's flat parameter dict with :meth:`from_dict`.
    """

    axis: str = 'az'                              # 'az' | 'el'
    crossover_rad_s: float = memo.MEMO_CROSSOVER_RAD_S  # [rad/s] wc, memo Eq. 1.28-1.32,
    #                                               Fig. 1.3
    lead_ratio: float = memo.MEMO_LEAD_RATIO      # [-] tau1 wc, memo Eq. 1.30-1.31 ("2.5")
    discretisation: str = 'tustin_prewarp'        # C(s) -> C(z) method (module docstring)
    rate_loop_tau_s: float = 0.0075               # [s] the drive's closed rate-loop time
    #   constant tau_r (vla_plant AxisParams.rate_loop_tau_s; chosen in design.report: the
    #   memo's tau_m = 0.005 s lets the el structural mode ring on the geared plant,
    #   0.02 s makes it unstable with the tach at the gear output)
    rate_loop_ki_per_s: float = 0.0               # [1/s] the drive's rate-loop PI integral
    drive_step_s: float = 0.001                   # [s] step at which the plant runs the
    #                                               drive's rate loop (plant step_s)
    position_period_s: float = 0.02               # [s] position-loop sample (50 Hz, spec
    #                                               3.2.4.2; the encoder sample rate)
    gear_ratio: float = memo.GEAR_RATIO           # n, memo Eq. 1.43 (spec 3.2.7.1.2: 31,000)
    torque_constant_n_m_a: float = 0.5            # [N m/A] K_T per motor (brief)
    motor_inertia_kg_m2: float = memo.MOTOR_INERTIA_KG_M2  # [kg m^2] J_m per motor incl.
    #                                               pinion (brief)
    motors: int = memo.MOTORS_PER_AXIS            # per axis, spec 3.2.4.1
    axis_inertia_kg_m2: float = memo.AXIS_INERTIA_KG_M2['az']   # [kg m^2] J_a, Eq. 1.43
    structure_stiffness_n_m_rad: float = memo.STRUCTURE_STIFFNESS_N_M_RAD['az']  # K_s
    structure_damping_ratio: float = memo.STRUCTURE_DAMPING_RATIO  # zeta, memo Eq. 1.44
    gear_stiffness_n_m_rad: float = memo.GEAR_STIFFNESS_N_M_RAD  # [N m/rad] K_g, Eq. 1.45
    rated_current_a: float = 12.18                # [A] per motor: 2 K_T I n = 283,000 ft-lb
    current_limit_a: float = 24.36                # [A] per motor, 200 % rated, spec 3.2.7.1.1
    torque_bias_a: float = 3.654                  # [A] anti-backlash bias, 30 % rated:
    #   chosen (brief default 10 %): with 10 % the worst-case gust (beta 35.8 kN m rms)
    #   unloads one gear train, K_g halves and the el structural mode goes unstable
    #   (design.check_design 'one train' check; closed-loop run on vla_plant geared).
    rate_limit_rad_s: float = SLEW_RATE_RAD_S     # [rad/s] 20 deg/min, spec 3.2.7.1
    local_rate_accel_rad_s2: float = SLEW_ACCEL_RAD_S2    # [rad/s^2] 15 deg/min^2 slew of
    #                                               the local rate knob (spec 3.2.7.1, 3.2.2.1)
    ff_rate_gain: float = 1.0                     # [-] commanded-rate feedforward, 0..1
    ff_accel_gain: float = 1.0                    # [-] commanded-accel (torque) feedforward
    lower_limit_rad: float = TRAVEL_RAD['az'][0]  # [rad] travel limit switch, spec 3.2.1.4
    upper_limit_rad: float = TRAVEL_RAD['az'][1]  # [rad]
    soft_limit_margin_rad: float = 0.05 * DEG     # [rad] the shaped reference stops this far
    #   inside the switches (the ephemeris plans 0.1 deg inside: tracks never meet it)
    reference_smoothing_s: float = 1.0            # [s] moving average of a shaped move
    #   (vla_servo.shaper): chosen by measurement (test_shaper): 1 s, two periods of the az
    #   structural mode and 2.8 of the el one, keeps a 10 deg step's boresight acceleration
    #   within 1.06x of 15 deg/min^2 in 1 s means (0.36 s: 1.11x in el; none: 1.14x)

    controller: str = 'memo'                      # position law in the position modes:
    #   'memo' (Eq. 1.15 lead-lag, C(z) below) or 'lqg' (vla_servo.lqg: a Kalman filter of
    #   shaft, structure and the torques on the antenna from encoder, tach and motor
    #   current; LQR with integral action). The LQG weights below were chosen by a search
    #   for the least wind error that stays stable on every plant of the robustness sweep
    #   but the one with a gear train unloaded (vla_servo.lqg, README)
    lqg_torque_weight: float = 120.0              # [arcsec^2] rho: the mean current over
    #   a period, in units of the rated current of both motors, against the boresight
    lqg_rate_weight: float = 0.13                 # [s^2] the rate command's deviation,
    #   (arcsec/s)^2, against the boresight (arcsec^2)
    lqg_rate_step_weight: float = 0.35            # [s^2] its step from one sample to the next
    lqg_integral_weight: float = 0.25             # [1/s^2] the boresight integral's
    lqg_performance_break_rad_s: float = 9.0      # [rad/s] the boresight is weighed through
    #   a first-order low pass at this break: the gusts' power lies below it
    lqg_tach_noise_rad_s: float = 2.0e-6          # [rad/s] the filter's tach noise rms per
    #   sample (the sensor's, vla_plant AxisParams.tach_noise_rad_s)
    lqg_current_noise_a: float = 3.5              # [A] the filter's noise on each motor
    #   current: far above the sensor's 0.01 A, for the rate loop's transient within a
    #   period, which the model has only as well as it knows J_m (a filter that trusts
    #   the current is unstable with J_m 10 % off, vla_servo.lqg)
    lqg_handover_s: float = 2.0                   # [s] after engaging a position mode, or a
    #   gear train's backlash crossing, the memo's law commands this long while the filter
    #   converges; then the LQG's takes over bumplessly

    def __post_init__(self):
        """Validate every field; raise ValueError naming the value and its valid range."""
        if self.axis not in ('az', 'el'):
            raise ValueError(f"axis={self.axis!r} must be 'az' or 'el'")
        if self.controller not in CONTROLLERS:
            raise ValueError(f'controller={self.controller!r} must be one of {CONTROLLERS}')
        if self.discretisation not in DISCRETISATIONS:
            raise ValueError(f'discretisation={self.discretisation!r} must be one of '
                             f'{DISCRETISATIONS}')
        positive = ('crossover_rad_s', 'rate_loop_tau_s', 'drive_step_s', 'position_period_s',
                    'gear_ratio',
                    'torque_constant_n_m_a', 'motor_inertia_kg_m2', 'axis_inertia_kg_m2',
                    'structure_stiffness_n_m_rad', 'gear_stiffness_n_m_rad',
                    'rated_current_a', 'current_limit_a', 'rate_limit_rad_s',
                    'local_rate_accel_rad_s2', 'lqg_torque_weight', 'lqg_tach_noise_rad_s',
                    'lqg_performance_break_rad_s', 'lqg_current_noise_a')
        for name in positive:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ValueError(f'{name}={v!r} must be finite and > 0')
        for name, lo, hi in (('structure_damping_ratio', 0.0, 1.0), ('lead_ratio', 1.01, 20.0),
                             ('reference_smoothing_s', 0.0, 10.0),
                             ('rate_loop_ki_per_s', 0.0, 1.0e3),
                             ('ff_rate_gain', 0.0, 1.0), ('ff_accel_gain', 0.0, 1.0),
                             ('lqg_integral_weight', 1.0e-6, 1.0e6),
                             ('lqg_rate_weight', 0.0, 1.0e9),
                             ('lqg_rate_step_weight', 0.0, 1.0e9),
                             ('lqg_handover_s', 0.0, 600.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f'{name}={v!r} must be in [{lo}, {hi}]')
        if self.position_period_s < self.drive_step_s:
            raise ValueError(f'position_period_s={self.position_period_s!r} must be >= '
                             f'drive_step_s={self.drive_step_s!r}')
        if not (isinstance(self.motors, int) and self.motors == 2):
            raise ValueError(f'motors={self.motors!r}: the torque-bias drive needs 2 motors')
        if not 0.0 <= self.torque_bias_a < self.current_limit_a:
            raise ValueError(f'torque_bias_a={self.torque_bias_a!r} must be in '
                             f'[0, current_limit_a={self.current_limit_a})')
        if not (math.isfinite(self.lower_limit_rad) and math.isfinite(self.upper_limit_rad)
                and self.lower_limit_rad < self.upper_limit_rad):
            raise ValueError(f'limits [{self.lower_limit_rad!r}, {self.upper_limit_rad!r}] '
                             'must be finite with lower < upper')
        if not (math.isfinite(self.soft_limit_margin_rad) and 0.0 <= self.soft_limit_margin_rad
                < 0.5 * (self.upper_limit_rad - self.lower_limit_rad)):
            raise ValueError(f'soft_limit_margin_rad={self.soft_limit_margin_rad!r} must be '
                             '>= 0 and below half the travel')
        if self.rate_loop_tau_s < self.drive_step_s:
            raise ValueError(f'rate_loop_tau_s={self.rate_loop_tau_s!r} must be >= '
                             f'drive_step_s={self.drive_step_s!r}: a proportional loop '
                             'sampled with tau_r < T is near its stability limit')

    @classmethod
    def for_axis(cls, axis: str, **overrides) -> 'AxisLoopParams':
        """Return the nominal parameters of ``axis`` ('az' or 'el'), with overrides."""
        if axis not in _AXIS_DEFAULTS:
            raise ValueError(f"axis={axis!r} must be 'az' or 'el'")
        kw = dict(_AXIS_DEFAULTS[axis])
        kw.update(overrides)
        return cls(axis=axis, **kw)

    @classmethod
    def from_dict(cls, d: Mapping[str, object]) -> 'AxisLoopParams':
        """Build from a flat dict of field names (the node's ROS parameter names).

        Unknown keys are refused (ValueError) so a typo in a YAML file is not ignored.
        Missing keys take the nominal value of ``d['axis']`` (default 'az').
        """
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f'unknown axis-loop parameters: {unknown}')
        kw = dict(d)
        axis = kw.pop('axis', 'az')
        return cls.for_axis(axis, **kw)

    # Derived quantities (J, motors n^2 J_m, f, K_r: memo.DriveQuantities) -------------
    @property
    def amps_per_rad_s2(self) -> float:
        """Total current per unit axis acceleration J/(n K_T) [A s^2/rad] (memo Eq. 1.17)."""
        return self.rigid_inertia_kg_m2 / (self.gear_ratio * self.torque_constant_n_m_a)

    @property
    def drive_steps_per_period(self) -> int:
        """Drive integration steps per position-loop sample [-]."""
        return max(1, int(round(self.position_period_s / self.drive_step_s)))

    @property
    def compensation(self) -> Tuple[float, float, float]:
        """(tau1_s, tau2_s, ka_per_s2) by memo Eq. 1.28-1.32."""
        return compensation_constants(self.crossover_rad_s, self.lead_ratio)


@dataclass(frozen=True)
class CompensatorCoefficients:
    """Discrete C(z) = C_i(z) + C_f(z), both Tustin, as the loop implements them.

    C_i(z) = gi (z + 1)/(z - 1)              (integrator Ka/s)
    C_f(z) = gf (z + 1)/(z - af)             (lag Ka (tau1 - tau2)/(tau2 s + 1))
    The partial fraction C(s) = Ka/s + Ka (tau1 - tau2)/(tau2 s + 1) is exact, and the
    bilinear map is linear, so the sum of the sections is the Tustin map of C(s).
    """

    gi: float      # [1/s] integrator section gain
    gf: float      # [1/s] lag section gain
    af: float      # [-] lag section pole
    period_s: float


def compensator_coefficients(p: AxisLoopParams) -> CompensatorCoefficients:
    """Return the discrete position compensator the loop runs (see :class:`AxisLoop`)."""
    tau1, tau2, ka = p.compensation
    t = p.position_period_s
    if p.discretisation == 'tustin_prewarp':
        # s = (w / tan(w T/2)) (z - 1)/(z + 1): Tustin with the warped step T' below.
        w = p.crossover_rad_s
        t_eff = 2.0 * math.tan(w * t / 2.0) / w
    else:
        t_eff = t
    gi = ka * t_eff / 2.0
    gf = ka * (tau1 - tau2) * t_eff / (2.0 * tau2 + t_eff)
    af = (2.0 * tau2 - t_eff) / (2.0 * tau2 + t_eff)
    return CompensatorCoefficients(gi=gi, gf=gf, af=af, period_s=t)


@dataclass(frozen=True)
class AxisLoopOutput:
    """Result of one position-loop sample (names match DriveCommand / AxisStatus fields)."""

    rate_command_rad_s: float              # [rad/s] rate-loop input after all limits
    current_feedforward_a: float           # [A] total acceleration-feedforward current
    error_rad: float                       # [rad] command minus measured (NaN in local rate)
    current_limited: bool                  # the drive reports its current limit active
    brakes_released: bool
    power_on: bool
    rate_limited: bool = False             # rate command clipped at the rate limit
    limit_clamped: bool = False            # motion into a tripped limit refused


_IDLE = AxisLoopOutput(0.0, 0.0, math.nan, False, False, False)


def drive_saturation(current_limited: bool, motor_current_a) -> int:
    """Return the drive's saturation direction for :meth:`AxisLoop.step` (+1, -1 or 0).

    ``current_limited`` is the drive's current-limit indicator (AxisSensors), the sign
    that of the measured total current of both motors [A].
    """
    if not current_limited:
        return 0
    return 1 if sum(motor_current_a) > 0.0 else -1


def _finite(name: str, v: float) -> float:
    if not math.isfinite(v):
        raise ValueError(f'{name}={v!r} must be finite')
    return float(v)


class AxisLoop:
    """Digital position loop for one axis about the drive's rate loop (spec 3.2.4).

    Call :meth:`step` on every encoder sample (the position-loop rate); its output, a rate
    command and a current feedforward, is what the drive holds until the next sample.
    """

    def __init__(self, params: AxisLoopParams):
        """Build the loop; states start disengaged (brakes set, no current)."""
        self.params = params
        self.coef = compensator_coefficients(params)
        self._amps_per_rad_s2 = params.amps_per_rad_s2   # derived once, used every sample
        self._law = None
        self._held_rate = None    # [rad/s] the command to start from (take_over)
        self._handover_samples = int(round(params.lqg_handover_s / params.position_period_s))
        if params.controller == 'lqg':
            # imported here: the design needs scipy and python-control (seconds to import)
            from vla_servo.lqg import LqgLaw, design
            self._law = LqgLaw(design(params))
        self._engaged_mode = None
        self.reset()

    def reset(self) -> None:
        """Disengage: clear all states (the next operating sample re-initialises them)."""
        self._yi = 0.0            # [rad/s] integrator section output
        self._yf = 0.0            # [rad/s] lag section output
        self._e_prev = 0.0        # [rad] previous position error
        self._local_rate = 0.0    # [rad/s] slewed local rate command
        self._engaged_mode = None
        self._last_sat = 0        # sign of the last saturation (+1/-1/0)
        self._position_samples = 0    # samples since engaging a position mode
        self._w_cmd_prev = 0.0    # [rad/s] the rate command the drive holds
        self._i_ff_prev = 0.0     # [A] and its current feedforward
        if self._law is not None:
            self._law.reset()

    @property
    def engaged_mode(self):
        """The operating mode the loop is engaged in, or None."""
        return self._engaged_mode

    def _init_position(self, error_rad: float, tach_rate_rad_s: float,
                       ff_rate_rad_s: float) -> None:
        # Bumpless (spec 3.2.3): lag section at its steady state for the present error,
        # integrator such that the compensator output plus feedforward equals the measured
        # rate (or, taking over from another loop, the command the drive holds), so the
        # rate command does not jump at the switch; the first update then starts from this
        # state with e_prev = e.
        tau1, tau2, ka = self.params.compensation
        start = tach_rate_rad_s if self._held_rate is None else self._held_rate
        self._held_rate = None
        self._yf = ka * (tau1 - tau2) * error_rad
        self._yi = start - ff_rate_rad_s - self._yf
        self._e_prev = error_rad

    def take_over(self, old: 'AxisLoop') -> None:
        """Continue from ``old`` (a retune, a switch of position law): the first
        position sample starts from the rate command the drive holds, not the tach (which
        differs by the rate loop's error under load)."""
        if old.engaged_mode in POSITION_MODES:
            self._held_rate = old._w_cmd_prev
            self._w_cmd_prev, self._i_ff_prev = old._w_cmd_prev, old._i_ff_prev

    def step(self, mode: int, ref_rad: float, ref_rate_rad_s: float, ref_accel_rad_s2: float,
             position_rad: float, tach_rate_rad_s: float, dt_s: float, *,
             limit_upper: bool = False, limit_lower: bool = False,
             drive_saturation: int = 0, encoder_rad: Optional[float] = None,
             motor_current_a: float = math.nan, trains_loaded: bool = True
             ) -> AxisLoopOutput:
        """Run one position-loop sample.

        Parameters
        ----------
        mode : int
            MODE_* (AxisStatus numbering). Non-operating modes set the brakes, remove drive
            power and command zero rate (spec 3.2.1).
        ref_rad : float
            [rad] position command at this sample (position modes; unused in local rate).
        ref_rate_rad_s : float
            [rad/s] commanded rate: feedforward in position modes, the command in local rate.
        ref_accel_rad_s2 : float
            [rad/s^2] commanded acceleration (feedforward, position modes).
        position_rad : float
            [rad] measured axis angle (encoder/GREE); may be NaN in local rate, which does
            not depend on the encoders (spec 3.2.2.1).
        tach_rate_rad_s : float
            [rad/s] tachometer rate referred to the axis.
        dt_s : float
            [s] time since the previous sample (> 0). The compensator runs at its design
            period; dt_s drives only the local-rate slew limiter.
        limit_upper, limit_lower : bool
            A limit switch of this side is tripped: no motion further into it.
        drive_saturation : int
            +1 / -1 while the drive reports its current limit with a positive / negative
            demand, 0 otherwise (anti-windup).
        encoder_rad : float, optional
            [rad] the raw encoder angle, on which the travel limits are judged (default
            ``position_rad``; differs when the position is GREE-based); the LQG law's
            encoder measurement.
        motor_current_a : float
            [A] the measured total current of both motors (the LQG law's measurement of
            the drive's rate-loop error; needed in the position modes with ``controller``
            'lqg').
        trains_loaded : bool
            Both gear trains are loaded on their flanks (the torque bias holds: motor 1's
            current >= 0 >= motor 2's). While one crosses its backlash the drive is outside
            the LQG's linear model: the memo's law commands, bumplessly, and the LQG
            takes over again ``lqg_handover_s`` after the trains are loaded.

        Raises
        ------
        ValueError
            On an unknown mode or a non-finite required input; no state changes.
        """
        p = self.params
        if mode not in ALL_MODES:
            raise ValueError(f'mode={mode!r} is not one of {ALL_MODES}')
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f'dt_s={dt_s!r} must be finite and > 0')
        if mode not in OPERATING_MODES:
            self.reset()
            return _IDLE
        tach = _finite('tach_rate_rad_s', tach_rate_rad_s)
        ref_rate = _finite('ref_rate_rad_s', ref_rate_rad_s)
        if mode in POSITION_MODES:
            ref = _finite('ref_rad', ref_rad)
            ref_accel = _finite('ref_accel_rad_s2', ref_accel_rad_s2)
            pos = _finite('position_rad', position_rad)
        else:
            pos = position_rad if math.isfinite(position_rad) else math.nan

        if mode in POSITION_MODES:
            # Both angles are unwrapped axis angles inside the travel (cable wrap explicit in
            # the ephemeris); wrapping to (-pi, pi] would send a 300 deg azimuth move the
            # wrong way round the wrap, so the difference is taken as it is.
            error = ref - pos
            ff_rate = p.ff_rate_gain * (ref_rate + 0.5 * dt_s * ref_accel)
            if self._engaged_mode not in POSITION_MODES:
                self._init_position(error, tach, ff_rate)
                self._position_samples = 0
            if self._law is not None:
                self._lqg_observe(ref, ref_rate, pos if encoder_rad is None else encoder_rad,
                                  tach, motor_current_a, ff_rate, trains_loaded)
                if not trains_loaded and self._law.in_command:
                    self._law.release()
                    self._init_position(error, tach, ff_rate)   # bumpless to the memo's
                if not trains_loaded:
                    self._position_samples = 0
            if self._law is not None and self._position_samples >= self._handover_samples:
                sat = self._last_sat or drive_saturation
                w_cmd = self._law.command(self._w_cmd_prev - ff_rate,
                                          bool(sat and sat * error > 0.0)) + ff_rate
            else:
                w_cmd = self._position_update(error, drive_saturation) + ff_rate
            self._position_samples += 1
            self._engaged_mode = mode
            i_ff = p.ff_accel_gain * self._amps_per_rad_s2 * ref_accel
        else:
            # Local rate (spec 3.2.2.1): the operator's rate, slewed smoothly, tach only.
            error = math.nan
            if self._engaged_mode != MODE_LOCAL_RATE:
                self._local_rate = tach      # bumpless: start from the present rate
            self._engaged_mode = mode
            target = max(-p.rate_limit_rad_s, min(p.rate_limit_rad_s, ref_rate))
            dmax = p.local_rate_accel_rad_s2 * dt_s
            self._local_rate += max(-dmax, min(dmax, target - self._local_rate))
            w_cmd = self._local_rate
            i_ff = 0.0

        w_max = p.rate_limit_rad_s * RATE_COMMAND_HEADROOM
        rate_limited = abs(w_cmd) > w_max
        w_cmd = max(-w_max, min(w_max, w_cmd))
        # Defence in depth: never further into a tripped switch or past the soft limit.
        raw = pos if encoder_rad is None else encoder_rad
        up = limit_upper or (math.isfinite(raw) and raw >= p.upper_limit_rad)
        low = limit_lower or (math.isfinite(raw) and raw <= p.lower_limit_rad)
        clamped = (up and w_cmd > 0.0) or (low and w_cmd < 0.0)
        if up:
            w_cmd = min(w_cmd, 0.0)
            i_ff = min(i_ff, 0.0)
        if low:
            w_cmd = max(w_cmd, 0.0)
            i_ff = max(i_ff, 0.0)
        # Saturation seen by the integrator at the next sample (direction it blocks).
        if clamped:
            self._last_sat = 1 if (up and w_cmd >= 0.0) else -1
        elif rate_limited:
            self._last_sat = 1 if w_cmd > 0.0 else -1
        else:
            self._last_sat = 0
        if self._law is not None and mode in POSITION_MODES:
            self._law.applied(w_cmd - ff_rate)    # what the drive holds, after the limits
        self._w_cmd_prev, self._i_ff_prev = w_cmd, i_ff
        return AxisLoopOutput(float(w_cmd), i_ff, error, drive_saturation != 0, True, True,
                              rate_limited, clamped)

    def _lqg_observe(self, ref: float, ref_rate: float, encoder: float, tach: float,
                     motor_current_a: float, ff_rate: float, trains_loaded: bool) -> None:
        # The LQG filter on deviations from the commanded trajectory (vla_servo.lqg); it
        # runs from the first position sample, whichever law commands. The drive's
        # current over its last step is 2 K_r (w_cmd - w_tach) + i_ff: the rate it tells
        # is the held command minus the current's share.
        enc = _finite('encoder_rad', encoder)
        cur = _finite('motor_current_a', motor_current_a)
        w_cur = self._w_cmd_prev - (cur - self._i_ff_prev) / self._law.design.kr2
        if self._engaged_mode not in POSITION_MODES:
            self._law.reset()
        self._law.observe(enc - ref, tach - ref_rate, w_cur - ref_rate,
                          self._w_cmd_prev - ff_rate, trains_loaded)

    def _position_update(self, error: float, drive_saturation: int) -> float:
        c = self.coef
        e_sum = error + self._e_prev
        # Anti-windup: freeze the integrator while the output saturates (rate limit, limit
        # clamp, or the drive's current limit) in the direction the error pushes it
        # (conditional integration).
        sat = self._last_sat or drive_saturation
        if not (sat and sat * error > 0.0):
            self._yi += c.gi * e_sum
        self._yf = c.af * self._yf + c.gf * e_sum
        self._e_prev = error
        return self._yi + self._yf
