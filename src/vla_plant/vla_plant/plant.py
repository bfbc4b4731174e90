"""The antenna plant: two axes of drive, gears, structure, wind, brakes, limits and sensors.

Pure core (no ROS, no clock): ``AntennaPlant.step(dt_s, az=..., el=...)`` advances the
true state by ``dt_s`` in internal steps of ``params.step_s`` (1 ms). In each internal step
the linear part (models.py) is propagated exactly (zero-order hold of the held inputs);
the nonlinear parts act between steps:

- the drive's analog rate loop (spec 3.2.4.1, the split of node-graph.md): tachometer
  feedback, rate-loop amplifiers, torque bias and current-source amplifiers (memo Eq.
  1.16), run at every internal step from the held rate command and current feedforward
  of the servo's digital position loop; each motor current clipped to ``current_limit_a``
  (spec 3.2.7.1.1), zero without power, zero for a failed motor;
- gear backlash per pinion train (spec 3.2.4, 3.2.7.1): a train transmits its motor's
  torque only while in contact on the side its torque pushes; on a torque reversal it
  crosses the gap ``backlash_rad`` driven by its own motor's torque on its own rotor
  inertia n^2 J_m (axis-referred), relative to the bull gear, and re-engages
  plastically. The torque bias of the servo (currents demand/2 +- bias) keeps both
  trains in contact on opposite flanks, which removes the dead time (anti-backlash).
  Simplification: the rotor inertia stays lumped in the linear model while a train is
  open (the momentum exchange at re-engagement is not modelled);
- breakout friction (stiction ``breakout_torque_n_m``, running ``coulomb_torque_n_m``)
  on the drive body, plus the spring-set brakes (one per motor, ``brake_torque_n_m``
  each, spec 3.2.7.1.3), stow pins (infinite holding) and hard stops: while held, the
  drive body is clamped and the rest of the structure moves by the clamped ZOH model;
  it breaks free when the torque it must hold exceeds the holding capacity;
- motor thermal model and overload signal (thermal.py, spec 3.2.7.1.1);
- wind: mean C_w V0^2 plus OU gust (wind.py, memo Eq. 2.11-2.18), held over a step.
"""

from dataclasses import dataclass
import math
import numbers
from operator import mul
from typing import Dict, Optional, Tuple

import numpy as np

from vla_plant.models import build_model
from vla_plant.params import AxisParams, PlantParams, WindParams
from vla_plant.thermal import MotorThermal
from vla_plant.wind import GustTorque

SWITCH_MODES = ('ok', 'stuck_open', 'stuck_closed')
AXES = ('az', 'el')


def _finite(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)


@dataclass(frozen=True)
class DriveInput:
    """What the drive of one axis receives (DriveCommand.msg), held until the next one.

    The drive holds the analog rate loop (spec 3.2.4.1): the servo's digital position loop
    sends a rate command and a current feedforward; the rate-loop amplifiers close the loop
    on the tachometer at every internal step.

    Attributes
    ----------
    power_on : bool
        Power applied to the amplifiers.
    brakes_released : bool
        Release commanded; the spring-set brakes release only with power on as well.
    motor_current_a : tuple of 2 float, optional
        Current mode, for the plant's own tests and studies only (no message carries it):
        the rate loop is open and these are the amplifiers' current commands [A].
        None (the default): rate mode.
    rate_command_rad_s : float
        [rad/s] axis rate demanded of the rate loop.
    current_feedforward_a : float
        [A] total current (both motors) added to the rate-loop output: the position
        loop's acceleration feedforward J a / (n K_T).
    """

    power_on: bool = False
    brakes_released: bool = False
    motor_current_a: Optional[Tuple[float, float]] = None
    rate_command_rad_s: float = 0.0
    current_feedforward_a: float = 0.0

    def __post_init__(self):
        """Refuse a malformed command (ValueError), so it cannot change the plant."""
        if self.motor_current_a is not None:
            c = tuple(self.motor_current_a)
            if len(c) != 2 or not all(_finite(v) for v in c):
                raise ValueError(f'motor_current_a {self.motor_current_a!r} must be two '
                                 'finite numbers [A]')
            object.__setattr__(self, 'motor_current_a', (float(c[0]), float(c[1])))
        for name in ('rate_command_rad_s', 'current_feedforward_a'):
            v = getattr(self, name)
            if not _finite(v):
                raise ValueError(f'{name} {v!r} must be a finite number')
            object.__setattr__(self, name, float(v))

    @classmethod
    def fail_safe(cls) -> 'DriveInput':
        """No power, brakes set: what a lost command stream means (spec 3.2.1)."""
        return cls(False, False)


@dataclass(frozen=True)
class AxisSensorReading:
    """One axis' measurements; field names as AxisSensors.msg (plus ``time_s``)."""

    time_s: float
    axis: int
    encoder_counts: int
    encoder_angle_rad: float
    encoder_overlap_bits: int
    tach_rate_rad_s: float
    motor_current_a: Tuple[float, float]
    motor_temperature_k: Tuple[float, float]
    motor_overload: Tuple[bool, bool]
    brake_set: Tuple[bool, bool]
    drive_power_on: bool
    current_limited: bool
    limit_upper: Tuple[bool, bool]
    limit_lower: Tuple[bool, bool]
    stow_pin_engaged: bool


@dataclass(frozen=True)
class PlantTruthState:
    """The true state; field names as PlantTruth.msg (plus ``time_s``)."""

    time_s: float
    az_axis_rad: float
    el_axis_rad: float
    az_boresight_rad: float
    el_boresight_rad: float
    az_rate_rad_s: float
    el_rate_rad_s: float
    az_accel_rad_s2: float
    el_accel_rad_s2: float
    az_wind_torque_n_m: float
    el_wind_torque_n_m: float


def encode(angle_rad: float, bits: int, azimuth: bool) -> Tuple[int, float, int]:
    """Quantise a shaft angle as the absolute encoder and its overlap bits (spec 3.2.6).

    The count nearest to the angle is reported, so the quantisation error is uniform on
    [-q/2, q/2) (std q/sqrt(12)), q = 2 pi / 2^bits.

    Parameters
    ----------
    angle_rad : float
        Shaft angle [rad] (azimuth may span -270..+270 deg).
    bits : int
        Encoder resolution [bit].
    azimuth : bool
        True for the azimuth axis, whose overlap bits resolve the cable-wrap turn.

    Returns
    -------
    (counts, decoded_angle_rad, overlap_bits)
        counts in 0 .. 2^bits - 1; overlap bits (azimuth): bit 0 = angle below 0
        (counter-clockwise turn of the wrap), bit 1 = in an overlap region |az| > 90 deg
        where the counts alone are ambiguous. Elevation reports 0.
    """
    full = 1 << bits
    q = 2.0 * math.pi / full
    total = int(round(angle_rad / q))
    counts = total % full
    if azimuth:
        neg = total < 0
        bits_out = (1 if neg else 0) | (2 if abs(total) * q > math.pi / 2.0 else 0)
        decoded = counts * q - (2.0 * math.pi if neg else 0.0)
    else:
        bits_out = 0
        decoded = counts * q
        if decoded > math.pi:
            decoded -= 2.0 * math.pi
    return counts, decoded, bits_out


class _Axis:
    """Internal state of one axis."""

    def __init__(self, name: str, p: AxisParams, fidelity: str, wind: WindParams,
                 rng_wind: np.random.Generator, rng_sensor: np.random.Generator,
                 angle0_rad: float):
        self.name = name
        self.p = p
        self.model = build_model(p, fidelity)
        self.rng = rng_sensor
        self.gust = GustTorque(wind.gust_rms_torque_n_m * abs(p.wind_torque_scale),
                               wind.break_rad_s, rng_wind)
        self.mean_wind_n_m = wind.mean_torque_n_m * p.wind_torque_scale
        self.wind_n_m = self.mean_wind_n_m + math.copysign(1.0, p.wind_torque_scale) * \
            self.gust.value_n_m
        # start at rest in static equilibrium with the initial wind (structure preloaded),
        # so a braked start does not ring the structure with a wind step
        # the state is a plain list: for 2-5 states Python arithmetic beats numpy's
        # per-call overhead by ~2x (bench/bench_plant.py)
        self.x = [float(v) for v in self.model.initial_state(angle0_rad, self.wind_n_m, p)]
        self._c_drive = tuple(float(v) for v in self.model.c_drive)
        self._shaft_pos = tuple(float(v) for v in self.model.shaft_pos)
        self._shaft_vel = tuple(float(v) for v in self.model.shaft_vel)
        self.thermal = MotorThermal(p)
        self.drive = DriveInput.fail_safe()
        self.lost = False
        self.failed_motor = p.failed_motor
        self.stow = False
        self.switch_fault: Dict[Tuple[str, int], str] = {
            (s, k): 'ok' for s in ('upper', 'lower') for k in (0, 1)}
        self.current = [0.0, 0.0]
        self.current_limited = False
        self._kr2 = 2.0 * p.rate_gain_a_per_rad_s    # both motors [A/(rad/s)]
        self._rate_int = 0.0          # [rad] rate-loop amplifier integral of the rate error
        self.disturbance_n_m = 0.0
        self.brakes_set = True
        self.power_on = False
        # backlash: train 1 starts on its + flank, train 2 on its - flank (biased state)
        half = 0.5 * p.backlash_rad
        self.gap = [half, -half]
        self.gap_vel = [0.0, 0.0]
        self.contact = [1, -1]
        self.stuck = self._static_capacity() > 0.0
        self.stop_side = 0
        self.accel = 0.0
        self._cache: Dict[int, tuple] = {}

    # -- holding capacities ----------------------------------------------------------
    def _brake_capacity(self) -> float:
        return 2.0 * self.p.brake_torque_n_m if self.brakes_set else 0.0

    def _static_capacity(self) -> float:
        if self.stow:
            return math.inf
        return self.p.breakout_torque_n_m + self._brake_capacity()

    def _kinetic_capacity(self) -> float:
        return self.p.coulomb_torque_n_m + self._brake_capacity()

    def _mats(self, h: float):
        key = int(round(h * 1e9))
        m = self._cache.get(key)
        if m is None:
            if len(self._cache) > 64:
                self._cache.clear()
            ad, bd, adc, bdc = self.model.discretise(h)
            rows = (lambda a: tuple(tuple(float(v) for v in r) for r in a))
            m = (rows(ad), tuple(bd[:, 0].tolist()), tuple(bd[:, 1].tolist()), rows(adc),
                 tuple(bdc[:, 1].tolist()))
            self._cache[key] = m
        return m

    # -- one internal step -------------------------------------------------------------
    def step(self, h: float) -> None:
        p = self.p
        d = DriveInput.fail_safe() if self.lost else self.drive
        self.power_on = bool(d.power_on)
        self.brakes_set = not (d.power_on and d.brakes_released)
        cur = self._amplifiers(d, h)
        if self.failed_motor:
            cur[self.failed_motor - 1] = 0.0
        self.current = cur
        self.thermal.step(cur, h)
        t_motor = self._backlash([p.torque_per_amp_n_m_a * c for c in cur], h)
        t_wind = self.wind_n_m + self.disturbance_n_m
        m = self.model
        x = self.x
        ad, bd_drive, bd_wind, adc, bdc_wind = self._mats(h)
        f_drive = t_motor + sum(map(mul, self._c_drive, x)) + m.d_wind * t_wind
        v_old = x[m.i_vel]
        v_bore_old = x[m.i_bore_vel]
        cap_s = self._static_capacity()
        if self.stuck:
            hold = abs(f_drive) <= cap_s or (self.stop_side * f_drive > 0.0)
            if hold:
                self.x = [sum(map(mul, r, x)) + b * t_wind for r, b in zip(adc, bdc_wind)]
                self.x[m.i_vel] = 0.0
                self._after_step(h, v_bore_old)
                return
            self.stuck = False
            self.stop_side = 0
            fric = -math.copysign(self._kinetic_capacity(), f_drive)
        elif v_old != 0.0:
            fric = -math.copysign(self._kinetic_capacity(), v_old)
        else:
            fric = -math.copysign(min(self._kinetic_capacity(), abs(f_drive)), f_drive)
        u_d = t_motor + fric
        xn = [sum(map(mul, r, x)) + bd * u_d + bw * t_wind
              for r, bd, bw in zip(ad, bd_drive, bd_wind)]
        v_new = xn[m.i_vel]
        # friction cannot reverse the motion: at a zero crossing the body sticks
        if cap_s > 0.0 and fric != 0.0 and v_new * fric > 0.0:
            xn[m.i_vel] = 0.0
            self.stuck = True
        self.x = xn
        self._hard_stops()
        self._after_step(h, v_bore_old)

    def _amplifiers(self, d: DriveInput, h: float):
        """Motor currents of this step: the analog rate loop (spec 3.2.4.1) or current mode.

        Rate mode: demand = 2 K_r (w_cmd - w_tach + K_i z) + i_ff on the tachometer rate
        at the start of the step (an analog loop, sampled at the integration step; its
        tachometer is noise free, the noise is in the sampled reading only), split into
        demand/2 +- bias (anti-backlash torque bias, spec 3.2.7.1), each motor clipped at
        the current limit (spec 3.2.7.1.1); the integral freezes while the limit holds in
        the direction of the rate error (anti-windup).
        """
        p = self.p
        lim = p.current_limit_a
        if not d.power_on:
            self._rate_int = 0.0
            self.current_limited = False
            return [0.0, 0.0]
        if d.motor_current_a is not None:
            cur = [min(max(c, -lim), lim) for c in d.motor_current_a]
            self.current_limited = any(abs(c) >= lim for c in d.motor_current_a)
            return cur
        rate_err = d.rate_command_rad_s - self.shaft_rate_rad_s()
        demand = self._kr2 * (rate_err + p.rate_loop_ki_per_s * self._rate_int) + \
            d.current_feedforward_a
        b = p.torque_bias_a
        i1 = min(max(0.5 * demand + b, -lim), lim)
        i2 = min(max(0.5 * demand - b, -lim), lim)
        limited = abs(i1 + i2 - demand) > 1e-9 * max(1.0, abs(demand))
        self.current_limited = limited
        if p.rate_loop_ki_per_s > 0.0 and not (limited and demand * rate_err > 0.0):
            self._rate_int += rate_err * h
        return [i1, i2]

    def _hard_stops(self) -> None:
        lo, hi = self.p.hard_stops_rad
        m = self.model
        pos = self.x[m.i_pos]
        if pos > hi or pos < lo:
            # inelastic stop on the drive body; the structure keeps moving on its spring
            self.x[m.i_pos] = min(max(pos, lo), hi)
            self.x[m.i_vel] = 0.0
            if m.n == 2:
                self.x[m.i_bore_vel] = 0.0
            self.stuck = True
            self.stop_side = 1 if pos > hi else -1

    def _after_step(self, h: float, v_bore_old: float) -> None:
        self.accel = (self.x[self.model.i_bore_vel] - v_bore_old) / h
        g = self.gust.step(h)
        self.wind_n_m = self.mean_wind_n_m + math.copysign(1.0, self.p.wind_torque_scale) * g

    def _backlash(self, torques, h: float) -> float:
        """Torque transmitted by the two pinion trains (see the module docstring)."""
        p = self.p
        half = 0.5 * p.backlash_rad
        j_rotor = p.gear_ratio ** 2 * p.motor_inertia_kg_m2
        total = 0.0
        for k in (0, 1):
            t = torques[k]
            if half == 0.0 or j_rotor == 0.0:
                total += t
                continue
            if self.contact[k] != 0:
                if t * self.contact[k] >= 0.0:
                    total += t
                    continue
                self.contact[k] = 0
                self.gap_vel[k] = 0.0
            self.gap_vel[k] += t / j_rotor * h
            self.gap[k] += self.gap_vel[k] * h
            if self.gap[k] >= half:
                self.gap[k], self.gap_vel[k], self.contact[k] = half, 0.0, 1
            elif self.gap[k] <= -half:
                self.gap[k], self.gap_vel[k], self.contact[k] = -half, 0.0, -1
        return total

    # -- outputs -----------------------------------------------------------------------
    def shaft_rad(self) -> float:
        return sum(map(mul, self._shaft_pos, self.x))

    def shaft_rate_rad_s(self) -> float:
        return sum(map(mul, self._shaft_vel, self.x))

    def switches(self):
        s = self.shaft_rad()
        raw = {'upper': s >= self.p.upper_limit_rad, 'lower': s <= self.p.lower_limit_rad}
        out = {}
        for side in ('upper', 'lower'):
            vals = []
            for k in (0, 1):
                mode = self.switch_fault[(side, k)]
                vals.append(raw[side] if mode == 'ok' else mode == 'stuck_closed')
            out[side] = tuple(vals)
        return out


class AntennaPlant:
    """Both axes of one antenna (see the module docstring).

    Parameters
    ----------
    params : PlantParams, optional
        Model parameters; ``PlantParams()`` (nominal) when omitted.
    seed : int
        Seed of the wind and sensor noise (numpy SeedSequence, one stream per use).
    az0_rad, el0_rad : float
        Initial axis angles [rad], at rest with relaxed springs.
    """

    def __init__(self, params: Optional[PlantParams] = None, seed: int = 0,
                 az0_rad: float = 0.0, el0_rad: float = math.pi / 2.0):
        """Build the plant; the drive starts in its fail-safe state (no power, brakes set)."""
        self.params = params if params is not None else PlantParams()
        for name, a0 in (('az0_rad', az0_rad), ('el0_rad', el0_rad)):
            if not _finite(a0):
                raise ValueError(f'{name} = {a0!r} must be finite [rad]')
        wind = self.params.wind.resolved()
        streams = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)]
        self._axes = {
            'az': _Axis('az', self.params.az, self.params.fidelity, wind, streams[0],
                        streams[2], float(az0_rad)),
            'el': _Axis('el', self.params.el, self.params.fidelity, wind, streams[1],
                        streams[3], float(el0_rad)),
        }
        self._time_s = 0.0

    @property
    def time_s(self) -> float:
        """Simulated time since start [s]."""
        return self._time_s

    def _axis(self, axis: str) -> _Axis:
        if axis not in self._axes:
            raise ValueError(f'axis {axis!r} not one of az, el')
        return self._axes[axis]

    # -- commands ------------------------------------------------------------------------
    def set_drive(self, axis: str, drive: DriveInput) -> None:
        """Hold ``drive`` on ``axis`` until the next command."""
        if not isinstance(drive, DriveInput):
            raise ValueError(f'drive must be a DriveInput, got {type(drive).__name__}')
        self._axis(axis).drive = drive

    def set_command_lost(self, axis: str, lost: bool) -> None:
        """Watchdog: while ``lost``, the axis drive is fail-safe (no power, brakes set)."""
        self._axis(axis).lost = bool(lost)

    def command_lost(self, axis: str) -> bool:
        """True while the watchdog holds ``axis`` fail-safe."""
        return self._axis(axis).lost

    def set_failed_motor(self, axis: str, motor: int) -> None:
        """Fail motor 1 or 2 (its current is zero; 0 restores both), spec 3.2.7.1."""
        if motor not in (0, 1, 2):
            raise ValueError(f'motor {motor!r} not one of 0 (none), 1, 2')
        self._axis(axis).failed_motor = motor

    def set_stow_pin(self, axis: str, inserted: bool) -> Tuple[bool, str]:
        """Insert or withdraw the stow pin (spec 3.2.7.5).

        Insertion is refused unless the shaft is within ``stow_tolerance_rad`` of
        ``stow_angle_rad``; the state does not change on refusal.

        Returns
        -------
        (success, reason)
        """
        ax = self._axis(axis)
        if not inserted:
            ax.stow = False
            return True, 'stow pin withdrawn'
        err = ax.shaft_rad() - ax.p.stow_angle_rad
        if abs(err) > ax.p.stow_tolerance_rad:
            return False, (f'{axis} is {math.degrees(err):+.3f} deg from the stow position; '
                           f'the pin fits within {math.degrees(ax.p.stow_tolerance_rad):.3f} '
                           'deg')
        ax.stow = True
        ax.stuck = True
        ax.x[ax.model.i_vel] = 0.0
        return True, 'stow pin inserted'

    def set_switch_fault(self, axis: str, side: str, index: int, mode: str) -> None:
        """Inject a limit-switch failure: ``mode`` ok | stuck_open | stuck_closed."""
        ax = self._axis(axis)
        if side not in ('upper', 'lower') or index not in (0, 1) or mode not in SWITCH_MODES:
            raise ValueError(f'bad switch fault ({side!r}, {index!r}, {mode!r}); side upper|'
                             f'lower, index 0|1, mode one of {SWITCH_MODES}')
        ax.switch_fault[(side, index)] = mode

    def set_disturbance_torque(self, axis: str, torque_n_m: float) -> None:
        """Add a held torque [N m] on the antenna of ``axis`` to the wind (for studies)."""
        if not _finite(torque_n_m):
            raise ValueError(f'torque_n_m {torque_n_m!r} must be finite [N m]')
        self._axis(axis).disturbance_n_m = float(torque_n_m)

    def motor_thermal(self, axis: str) -> MotorThermal:
        """The thermal model of ``axis`` (to inspect or preset, e.g. ``reset(1.0)``)."""
        return self._axis(axis).thermal

    def state(self, axis: str) -> np.ndarray:
        """Copy of the linear state vector of ``axis`` (see models.py for its layout)."""
        return np.array(self._axis(axis).x)

    def shaft_rate_rad_s(self, axis: str) -> float:
        """True shaft (encoder-side) rate of ``axis`` [rad/s], noise free."""
        return self._axis(axis).shaft_rate_rad_s()

    # -- time ----------------------------------------------------------------------------
    def step(self, dt_s: float, az: Optional[DriveInput] = None,
             el: Optional[DriveInput] = None) -> None:
        """Advance the true state by ``dt_s`` [s], holding the drive inputs.

        ``az``/``el`` replace the held input of that axis when given. Internal steps are
        ``params.step_s``; a remainder is taken as one shorter exact step.
        """
        if not _finite(dt_s) or dt_s < 0.0:
            raise ValueError(f'dt_s = {dt_s!r} must be finite and >= 0 [s]')
        if az is not None:
            self.set_drive('az', az)
        if el is not None:
            self.set_drive('el', el)
        h = self.params.step_s
        n = int(math.floor(dt_s / h + 1e-9))
        rem = dt_s - n * h
        axes = (self._axes['az'], self._axes['el'])
        for _ in range(n):
            for ax in axes:
                ax.step(h)
        if rem > 1e-9:
            for ax in axes:
                ax.step(rem)
        self._time_s += dt_s

    # -- outputs -------------------------------------------------------------------------
    def sensors(self, axis: str) -> AxisSensorReading:
        """Sample the measurements of ``axis`` (draws the tach and current noise)."""
        ax = self._axis(axis)
        p = ax.p
        counts, decoded, bits = encode(ax.shaft_rad(), p.encoder_bits, axis == 'az')
        tach = ax.shaft_rate_rad_s() + p.tach_noise_rad_s * float(ax.rng.standard_normal())
        noise = p.current_noise_a * ax.rng.standard_normal(2)
        sw = ax.switches()
        return AxisSensorReading(
            time_s=self._time_s, axis=0 if axis == 'az' else 1, encoder_counts=counts,
            encoder_angle_rad=decoded, encoder_overlap_bits=bits, tach_rate_rad_s=tach,
            motor_current_a=(ax.current[0] + float(noise[0]), ax.current[1] + float(noise[1])),
            motor_temperature_k=ax.thermal.temperature_k(),
            motor_overload=ax.thermal.overload(),
            brake_set=(ax.brakes_set, ax.brakes_set), drive_power_on=ax.power_on,
            current_limited=ax.current_limited, limit_upper=sw['upper'],
            limit_lower=sw['lower'], stow_pin_engaged=ax.stow)

    def truth(self) -> PlantTruthState:
        """The true state (analysis only)."""
        a, e = self._axes['az'], self._axes['el']
        return PlantTruthState(
            time_s=self._time_s,
            az_axis_rad=a.shaft_rad(), el_axis_rad=e.shaft_rad(),
            az_boresight_rad=float(a.x[a.model.i_bore]),
            el_boresight_rad=float(e.x[e.model.i_bore]),
            az_rate_rad_s=float(a.x[a.model.i_bore_vel]),
            el_rate_rad_s=float(e.x[e.model.i_bore_vel]),
            az_accel_rad_s2=float(a.accel), el_accel_rad_s2=float(e.accel),
            az_wind_torque_n_m=float(a.wind_n_m), el_wind_torque_n_m=float(e.wind_n_m))
