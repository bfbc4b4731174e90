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
- the drive's own protections, whatever its commands say: no power and the brakes set while
  the interlock chain inhibits the axis (``set_drive_inhibit``: the supervisor's enable,
  emergency off) or the command watchdog fires; an overspeed trip on the tach rate
  (``overspeed_trip_rad_s``, latched until the command is power off); a tripped limit switch
  (either of the pair) removes power and sets the brakes while the demand pushes toward it;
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

The internal steps run in one compiled kernel (kernel.py, numba): the state of both axes
lives in float64/int64 arrays, so the node, the batch and ``PlantBank`` (many antennas
advanced by one kernel call) all run this same implementation.
"""

from dataclasses import dataclass
import math
import numbers
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from vla_plant import kernel as K
from vla_plant.faults import Fault, HOT_LOAD, SensorFaults
from vla_plant.models import build_model
from vla_plant.mount import MountGeometry
from vla_plant.params import AxisParams, PlantParams, WindParams, wind_from_speeds
from vla_plant.thermal import MotorThermal
from vla_plant.wind import GustTorque

SWITCH_MODES = ('ok', 'stuck_open', 'stuck_closed')
AXES = ('az', 'el')
_INDEX = {'az': 0, 'el': 1}
PIN_HOLD, PIN_INSERT, PIN_WITHDRAW = 0, 1, 2   # DriveEnable.PIN_*: the stow-pin actuator
NOISE_BLOCK = 2048          # gust draws buffered per axis (kernel.py)
SENSOR_READS = 256          # sensor readings buffered per axis (3 draws each, kernel.py)
_SWITCH_CODE = {'ok': K.SWITCH_OK, 'stuck_open': K.SWITCH_STUCK_OPEN,
                'stuck_closed': K.SWITCH_STUCK_CLOSED}
_SIDE_OFFSET = {'upper': 0, 'lower': 2}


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
            if type(v) is float and v - v == 0.0:      # finite float: nothing to convert
                continue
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


def reading_from_row(time_s: float, axis_index: int, row) -> AxisSensorReading:
    """The AxisSensorReading of one float row of :meth:`AntennaPlant.readings` (kernel
    R_* layout) of axis ``axis_index`` (0 az, 1 el): the same fields, typed."""
    def flag(i):
        return bool(row[i] != 0.0)
    return AxisSensorReading(
        time_s, axis_index, int(row[K.R_COUNTS]), float(row[K.R_ANGLE]),
        int(row[K.R_OVERLAP]), float(row[K.R_TACH]), (float(row[K.R_CUR0]),
                                                      float(row[K.R_CUR1])),
        (float(row[K.R_TEMP0]), float(row[K.R_TEMP1])), (flag(K.R_OVL0), flag(K.R_OVL1)),
        (flag(K.R_BRAKE), flag(K.R_BRAKE)), flag(K.R_POWER), flag(K.R_LIMITED),
        (flag(K.R_UP0), flag(K.R_UP1)), (flag(K.R_LOW0), flag(K.R_LOW1)), flag(K.R_STOW))


@dataclass(frozen=True)
class PlantTruthState:
    """The true state; field names as PlantTruth.msg (plus ``time_s``).

    ``az_sky_rad`` / ``el_sky_rad``: where the beam points on the sky, the boresight through
    the mount's geometric errors (vla_plant.mount); with a perfect mount, the boresight
    itself as a sky direction (az in (-pi, pi], over the top folded back).
    """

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
    az_sky_rad: float = math.nan
    el_sky_rad: float = math.nan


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
    if not math.isfinite(angle_rad):
        raise ValueError(f'angle_rad {angle_rad!r} must be finite')
    return K.encode(float(angle_rad), int(bits), bool(azimuth))


_warm = False


def _warm_up(fs, par, iv, hs, noise, snoise) -> None:
    """Compile (or load from numba's cache) the kernels a plant uses, on scratch copies.

    Called by the first plant of a process, so the compilation happens at construction
    (a node's start-up), not inside its first time step.
    """
    global _warm
    if _warm:
        return
    c = [a.copy() for a in (fs, par, iv, hs, noise, snoise)]
    K.exchange_plant(*c, np.zeros((2, K.ND)), 1, 0, np.zeros((2, K.NR)))
    K.sensor_read(c[0][0], c[1][0], c[2][0], c[5][0])
    K.truth_readout(c[0], c[1], c[2])
    K.shaft(c[0][0], c[1][0], c[2][0])
    _warm = True


class _Axis:
    """Python-side parts of one axis; its state is in the plant's arrays (row ``k``)."""

    def __init__(self, k: int, name: str, p: AxisParams, fidelity: str, wind: WindParams,
                 rng_wind: np.random.Generator, rng_sensor: np.random.Generator):
        self.k = k
        self.name = name
        self.p = p
        self.model = build_model(p, fidelity)
        self.rng = rng_sensor
        self.gust = GustTorque(wind.gust_rms_torque_n_m * abs(p.wind_torque_scale),
                               wind.gust_break_rad_s, rng_wind)
        self.mean_wind_n_m = wind.mean_torque_n_m * p.wind_torque_scale
        self.thermal = MotorThermal(p)
        self._mats: Dict[int, np.ndarray] = {}

    def init_rows(self, f: np.ndarray, par: np.ndarray, iv: np.ndarray, hs: np.ndarray,
                  angle0_rad: float, step_s: float) -> None:
        """Fill this axis' rows: parameters, model, initial state, slot 0 (``step_s``)."""
        p, m = self.p, self.model
        par[K.P_LIM] = p.current_limit_a
        par[K.P_BIAS] = p.torque_bias_a
        par[K.P_KR2] = 2.0 * p.rate_gain_a_per_rad_s        # both motors [A/(rad/s)]
        par[K.P_KI] = p.rate_loop_ki_per_s
        par[K.P_KT] = p.torque_per_amp_n_m_a
        par[K.P_HALF] = 0.5 * p.backlash_rad
        par[K.P_JROT] = p.gear_ratio ** 2 * p.motor_inertia_kg_m2
        par[K.P_BREAKOUT] = p.breakout_torque_n_m
        par[K.P_COULOMB] = p.coulomb_torque_n_m
        par[K.P_BRAKE] = p.brake_torque_n_m
        par[K.P_STOP_LO], par[K.P_STOP_HI] = p.hard_stops_rad
        par[K.P_IRATED] = p.rated_current_a
        par[K.P_TREPEAT] = p.repeat_time_constant_s
        par[K.P_DWIND] = m.d_wind
        mean_wind = self.mean_wind_n_m
        sign = math.copysign(1.0, p.wind_torque_scale)
        par[K.P_MEAN_WIND] = mean_wind
        par[K.P_WIND_SIGN] = sign
        par[K.P_UPPER] = p.upper_limit_rad
        par[K.P_LOWER] = p.lower_limit_rad
        par[K.P_OVERSPEED] = p.overspeed_trip_rad_s
        par[K.P_SPREAD] = p.limit_switch_spread_rad
        par[K.P_AMBIENT] = p.ambient_temperature_k
        par[K.P_RISE] = p.rated_temperature_rise_k
        th = self.thermal
        par[K.P_TRIP_SLOW], par[K.P_TRIP_FAST], par[K.P_TRIP_REPEAT] = (
            th.slow_trip, th.fast_trip, th.repeat_trip)
        n = m.n
        par[K.P_CDRIVE:K.P_CDRIVE + n] = m.c_drive
        par[K.P_SPOS:K.P_SPOS + n] = m.shaft_pos
        par[K.P_SVEL:K.P_SVEL + n] = m.shaft_vel
        par[K.P_TACH_NOISE] = p.tach_noise_rad_s
        par[K.P_CURRENT_NOISE] = p.current_noise_a
        iv[K.I_N] = n
        iv[K.I_IPOS], iv[K.I_IVEL], iv[K.I_IBORE], iv[K.I_IBVEL] = (
            m.i_pos, m.i_vel, m.i_bore, m.i_bore_vel)
        iv[K.I_BITS] = p.encoder_bits
        iv[K.I_AZIMUTH] = 1 if self.name == 'az' else 0
        iv[K.I_GUST] = 1 if self.gust.rms_torque_n_m > 0.0 else 0
        iv[K.I_FAILED] = p.failed_motor
        # drive fail-safe (no power, brakes set); at rest in static equilibrium with the
        # initial wind (structure preloaded), so a braked start does not ring the structure
        f[K.F_GUST] = self.gust.value_n_m
        f[K.F_WIND] = mean_wind + sign * self.gust.value_n_m
        f[K.X0:K.X0 + n] = m.initial_state(angle0_rad, f[K.F_WIND], p)
        iv[K.I_BRAKES_SET] = 1
        # backlash: train 1 starts on its + flank, train 2 on its - flank (biased state)
        half = 0.5 * p.backlash_rad
        f[K.F_GAP], f[K.F_GAP + 1] = half, -half
        iv[K.I_CONTACT], iv[K.I_CONTACT + 1] = 1, -1
        iv[K.I_STUCK] = 1 if p.breakout_torque_n_m + 2.0 * p.brake_torque_n_m > 0.0 else 0
        self.load_slot(hs[0], step_s)

    def load_slot(self, slot: np.ndarray, h: float) -> None:
        """Write the coefficients of a step ``h`` [s] into ``slot`` (kernel S_* layout)."""
        key = int(round(h * 1e9))
        mats = self._mats.get(key)
        if mats is None:
            if len(self._mats) > 64:
                self._mats.clear()
            n = self.model.n
            ad, bd, adc, bdc = self.model.discretise(h)
            mats = np.zeros(K.NS - K.S_AD)
            sq = np.zeros((K.NX, K.NX))
            sq[:n, :n] = ad
            mats[0:K.NX * K.NX] = sq.ravel()
            o = K.S_BD - K.S_AD
            mats[o:o + n] = bd[:, 0]
            o = K.S_BW - K.S_AD
            mats[o:o + n] = bd[:, 1]
            sq[:n, :n] = adc
            o = K.S_ADC - K.S_AD
            mats[o:o + K.NX * K.NX] = sq.ravel()
            o = K.S_BWC - K.S_AD
            mats[o:o + n] = bdc[:, 1]
            self._mats[key] = mats
        slot[K.S_H] = h
        slot[K.S_CS], slot[K.S_CF], slot[K.S_DR] = self.thermal.coefficients(h)
        slot[K.S_GA], slot[K.S_GB] = self.gust.coefficients(h)
        slot[K.S_AD:] = mats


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
        self._mount = MountGeometry(self.params.mount)
        for name, a0 in (('az0_rad', az0_rad), ('el0_rad', el0_rad)):
            if not _finite(a0):
                raise ValueError(f'{name} = {a0!r} must be finite [rad]')
        wind = self.params.wind.resolved()
        self._wind_speeds = (wind.mean_speed_m_s, wind.gust_speed_m_s)
        self._pins = {'az': [False, False], 'el': [False, False]}    # [by hand, actuator]
        streams = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)]
        self._axes = (
            _Axis(0, 'az', self.params.az, self.params.fidelity, wind, streams[0],
                  streams[2]),
            _Axis(1, 'el', self.params.el, self.params.fidelity, wind, streams[1],
                  streams[3]))
        fs = np.zeros((2, K.NF))
        par = np.zeros((2, K.NP))
        iv = np.zeros((2, K.NI), dtype=np.int64)
        hs = np.zeros((2, K.N_SLOTS, K.NS))
        noise = np.zeros((2, NOISE_BLOCK))
        snoise = np.zeros((2, 3 * SENSOR_READS))
        self._h = self.params.step_s
        for ax, a0 in zip(self._axes, (az0_rad, el0_rad)):
            ax.init_rows(fs[ax.k], par[ax.k], iv[ax.k], hs[ax.k], float(a0), self._h)
            ax.gust.fill(noise[ax.k])
            ax.rng.standard_normal(out=snoise[ax.k])
        self._slot1_h = None
        self._drv = np.zeros((2, K.ND))
        self._drv_mv = memoryview(self._drv.reshape(-1))    # fast scalar writes
        self._out = np.zeros((2, K.NR))
        self._last_dt = None
        self._sensor_faults = SensorFaults(seed + 1)
        self._bind(fs, par, iv, hs, noise, snoise)
        self._time_s = 0.0
        _warm_up(fs, par, iv, hs, noise, snoise)

    def _bind(self, fs, par, iv, hs, noise, snoise) -> None:
        """Keep the state in these arrays from now on (they hold its present values)."""
        self._fs, self._par, self._iv, self._hs = fs, par, iv, hs
        self._noise, self._snoise = noise, snoise
        self._iv_mv = memoryview(iv)                         # fast scalar reads
        for ax in self._axes:
            k = ax.k
            ax.f, ax.par, ax.iv, ax.sn = fs[k], par[k], iv[k], snoise[k]
            ax.thermal.bind(fs[k, K.F_TH:K.F_TH + 6])

    # The buffered draws: positions I_NPOS / I_SPOS in the int state are the only count
    # (the kernel advances them), so a plant stepped alone or in a bank stays consistent.
    def _refill_sensors(self, ax: '_Axis') -> None:
        """Move the axis' unread sensor draws to the front and draw the rest."""
        k = ax.k
        pos = int(self._iv[k, K.I_SPOS])
        left = 3 * SENSOR_READS - pos
        self._snoise[k, :left] = self._snoise[k, pos:]
        ax.rng.standard_normal(out=self._snoise[k, left:])
        self._iv[k, K.I_SPOS] = 0

    def _sensor_ready(self) -> None:
        """Make sure both axes have one more reading's draws buffered."""
        iv = self._iv_mv
        if iv[0, K.I_SPOS] > 3 * (SENSOR_READS - 1):
            self._refill_sensors(self._axes[0])
        if iv[1, K.I_SPOS] > 3 * (SENSOR_READS - 1):
            self._refill_sensors(self._axes[1])

    def _gust_room(self) -> int:
        """Internal steps the buffered gust draws suffice for."""
        iv = self._iv_mv
        return NOISE_BLOCK - max(iv[0, K.I_NPOS], iv[1, K.I_NPOS])

    def _refill(self) -> None:
        """Move the unread gust draws to the front and draw the rest of each buffer."""
        for ax in self._axes:
            k = ax.k
            if not self._iv[k, K.I_GUST]:
                continue
            pos = int(self._iv[k, K.I_NPOS])
            left = NOISE_BLOCK - pos
            self._noise[k, :left] = self._noise[k, pos:]
            ax.gust.fill(self._noise[k, left:])
            self._iv[k, K.I_NPOS] = 0

    def _load_remainder(self, rem: float) -> None:
        if rem != self._slot1_h:
            for ax in self._axes:
                ax.load_slot(self._hs[ax.k, 1], rem)
            self._slot1_h = rem

    def _run(self, n: int, slot: int) -> None:
        while n > 0:
            room = self._gust_room()
            if room == 0:
                self._refill()
                room = NOISE_BLOCK
            c = min(n, room)
            K.run_plant(self._fs, self._par, self._iv, self._hs, self._noise, c, slot)
            n -= c

    @property
    def time_s(self) -> float:
        """Simulated time since start [s]."""
        return self._time_s

    def _axis(self, axis: str) -> _Axis:
        k = _INDEX.get(axis) if isinstance(axis, str) else None
        if k is None:
            raise ValueError(f'axis {axis!r} not one of az, el')
        return self._axes[k]

    # -- commands ------------------------------------------------------------------------
    def set_drive(self, axis: str, drive: DriveInput) -> None:
        """Hold ``drive`` on ``axis`` until the next command."""
        if not isinstance(drive, DriveInput):
            raise ValueError(f'drive must be a DriveInput, got {type(drive).__name__}')
        ax = self._axis(axis)
        f, iv = ax.f, ax.iv
        mc = drive.motor_current_a
        iv[K.I_POWER_CMD] = drive.power_on
        iv[K.I_RELEASE_CMD] = drive.brakes_released
        if mc is None:
            iv[K.I_CURRENT_MODE] = 0
            f[K.F_RATE_CMD] = drive.rate_command_rad_s
            f[K.F_IFF] = drive.current_feedforward_a
        else:
            iv[K.I_CURRENT_MODE] = 1
            f[K.F_ICMD] = mc[0]
            f[K.F_ICMD + 1] = mc[1]

    def set_command_lost(self, axis: str, lost: bool) -> None:
        """Watchdog: while ``lost``, the axis drive is fail-safe (no power, brakes set)."""
        self._axis(axis).iv[K.I_LOST] = 1 if lost else 0

    def command_lost(self, axis: str) -> bool:
        """True while the watchdog holds ``axis`` fail-safe."""
        return bool(self._axis(axis).iv[K.I_LOST])

    def set_drive_inhibit(self, axis: str, inhibit: bool) -> None:
        """The interlock chain (e-stop, the supervisor's enable): while ``inhibit``, the axis
        drive has no power and its brakes are set, whatever its commands say."""
        self._axis(axis).iv[K.I_INHIBIT] = 1 if inhibit else 0

    def drive_inhibited(self, axis: str) -> bool:
        """True while the interlock chain removes the drive power of ``axis``."""
        return bool(self._axis(axis).iv[K.I_INHIBIT])

    def overspeed_tripped(self, axis: str) -> bool:
        """True while the drive's own overspeed trip holds ``axis`` off (it resets when
        the drive command is power off)."""
        return bool(self._axis(axis).iv[K.I_TRIPPED])

    def set_failed_motor(self, axis: str, motor: int) -> None:
        """Fail motor 1 or 2 (its current is zero; 0 restores both), spec 3.2.7.1."""
        if motor not in (0, 1, 2):
            raise ValueError(f'motor {motor!r} not one of 0 (none), 1, 2')
        self._axis(axis).iv[K.I_FAILED] = motor

    def set_stow_pin(self, axis: str, inserted: bool) -> Tuple[bool, str]:
        """Insert or withdraw the stow pin (spec 3.2.7.5).

        Insertion is refused unless the shaft is within ``stow_tolerance_rad`` of
        ``stow_angle_rad``; the state does not change on refusal.

        Returns
        -------
        (success, reason)
        """
        ax = self._axis(axis)
        pins = self._pins[ax.name]
        if not inserted:
            pins[0] = False
            if not pins[1]:
                ax.iv[K.I_STOW] = 0
            return True, 'stow pin withdrawn' if not pins[1] else (
                'hand pin withdrawn; the actuator holds its pin in')
        ok, why = self._insert_pin(axis)
        pins[0] = pins[0] or ok
        return ok, why

    def command_stow_pin(self, axis: str, command: int) -> Tuple[bool, str]:
        """The stow-pin actuator (DriveEnable.<axis>_stow_pin, spec 3.2.7.5): PIN_HOLD (0)
        changes nothing; PIN_INSERT (1) puts the pin in once the shaft is within
        ``stow_tolerance_rad`` (a refusal changes nothing; the command is tried again with
        the next enable); PIN_WITHDRAW (2) takes out the pin the actuator put in, not one
        put in by hand (:meth:`set_stow_pin`). Returns (success, what happened or '')."""
        if command not in (PIN_HOLD, PIN_INSERT, PIN_WITHDRAW):
            return False, f'stow pin command {command!r} not one of 0 hold, 1 insert, 2 withdraw'
        pins = self._pins[self._axis(axis).name]
        if command == PIN_HOLD or (command == PIN_INSERT) == pins[1]:
            return True, ''
        if command == PIN_INSERT:
            ok, why = self._insert_pin(axis)
            if ok:
                pins[1] = True
            return ok, why
        pins[1] = False
        if not pins[0]:
            self._axis(axis).iv[K.I_STOW] = 0
        return True, 'stow pin withdrawn by its actuator'

    def _insert_pin(self, axis: str) -> Tuple[bool, str]:
        ax = self._axis(axis)
        err = K.shaft(ax.f, ax.par, ax.iv)[0] - ax.p.stow_angle_rad
        if abs(err) > ax.p.stow_tolerance_rad:
            return False, (f'{axis} is {math.degrees(err):+.3f} deg from the stow position; '
                           f'the pin fits within {math.degrees(ax.p.stow_tolerance_rad):.3f} '
                           'deg')
        ax.iv[K.I_STOW] = 1
        ax.iv[K.I_STUCK] = 1
        ax.f[K.X0 + ax.model.i_vel] = 0.0
        return True, 'stow pin inserted'

    def wind_speed_m_s(self) -> float:
        """[m/s] the speed the anemometer reads now: V0 + V1, V1 = sigma_V1 times the
        azimuth gust over its rms (the gust torque is 2 C_w V0 V1, memo Eq. 2.13)."""
        mean, gust = self._wind_speeds
        ax = self._axes[0]
        beta = ax.gust.rms_torque_n_m
        v1 = (gust - mean) / 3.0 * ax.f[K.F_GUST] / beta if beta > 0.0 else 0.0
        return max(0.0, mean + v1)

    @property
    def wind_speeds(self) -> Tuple[float, float]:
        """(mean, peak gust) [m/s] of the wind the plant blows (WindParams' reading)."""
        return self._wind_speeds

    def set_wind_speeds(self, mean_speed_m_s: float, gust_speed_m_s: float) -> None:
        """Blow a wind of ``mean_speed_m_s`` gusting to ``gust_speed_m_s`` [m/s] from now:
        mean torque C_w (V0^2 + sigma^2) and rms gust 2 C_w V0 sigma (memo Eq. 2.11-2.17,
        ``params.wind_from_speeds``) on both axes, the gust's present value rescaled (or
        drawn from its stationary law when it was off). Raises ValueError, changing
        nothing, on a bad pair."""
        for name, v in (('mean_speed_m_s', mean_speed_m_s), ('gust_speed_m_s', gust_speed_m_s)):
            if not (_finite(v) and 0.0 <= v <= 100.0):
                raise ValueError(f'{name} {v!r} must be finite, in [0, 100] m/s')
        if gust_speed_m_s < mean_speed_m_s:
            raise ValueError(f'gust {gust_speed_m_s:g} m/s below the mean {mean_speed_m_s:g} '
                             'm/s: raise wind.gust_speed_m_s first (or set both at once)')
        mean_t, beta = wind_from_speeds(mean_speed_m_s, gust_speed_m_s)
        for ax in self._axes:
            k, scale = ax.k, ax.p.wind_torque_scale
            g = ax.gust
            new_beta = beta * abs(scale)
            if g.rms_torque_n_m > 0.0:
                ax.f[K.F_GUST] *= new_beta / g.rms_torque_n_m
            else:
                ax.f[K.F_GUST] = new_beta * float(g._rng.standard_normal())
            g.rms_torque_n_m, g._dt = new_beta, None
            ax.mean_wind_n_m = mean_t * scale
            ax.par[K.P_MEAN_WIND] = ax.mean_wind_n_m
            was_on = bool(self._iv[k, K.I_GUST])
            self._iv[k, K.I_GUST] = 1 if new_beta > 0.0 else 0
            if new_beta > 0.0 and not was_on:
                self._iv[k, K.I_NPOS] = NOISE_BLOCK     # no draws buffered: fill them
            ax.load_slot(self._hs[k, 0], self._h)
        self._slot1_h = None
        self._refill()
        self._wind_speeds = (float(mean_speed_m_s), float(gust_speed_m_s))

    def set_switch_fault(self, axis: str, side: str, index: int, mode: str) -> None:
        """Inject a limit-switch failure: ``mode`` ok | stuck_open | stuck_closed."""
        ax = self._axis(axis)
        if side not in ('upper', 'lower') or index not in (0, 1) or mode not in SWITCH_MODES:
            raise ValueError(f'bad switch fault ({side!r}, {index!r}, {mode!r}); side upper|'
                             f'lower, index 0|1, mode one of {SWITCH_MODES}')
        ax.iv[K.I_SWITCH + _SIDE_OFFSET[side] + index] = _SWITCH_CODE[mode]

    def set_fault(self, fault: Fault) -> None:
        """Inject (or clear, mode ``'ok'``) a hardware fault (faults.py lists them).

        Drive-side faults act in the kernel from the next step; reading-side faults from
        the next reading (:meth:`readings`, :meth:`exchange`, :meth:`sensors`; a
        ``PlantBank``'s readings do not carry them).
        """
        if not isinstance(fault, Fault):
            raise ValueError(f'fault must be a Fault, got {type(fault).__name__}')
        ax = self._axis(fault.axis)
        part, mode = fault.part, fault.mode
        if part == 'tach':
            ax.iv[K.I_TACH_LOST] = 1 if mode == 'lost' else 0
        elif part == 'supply':
            ax.iv[K.I_SUPPLY_LOST] = 1 if mode == 'lost' else 0
        elif part == 'brake':
            ax.iv[K.I_BRAKE_FAULT] = {'ok': K.BRAKE_OK, 'stuck_set': K.BRAKE_STUCK_SET,
                                      'stuck_released': K.BRAKE_STUCK_RELEASED}[mode]
        elif part == 'encoder':
            self._sensor_faults.set_encoder(ax.k, mode, math.radians(fault.value)
                                            if math.isfinite(fault.value) else 0.0)
        elif part == 'current':
            self._sensor_faults.set_current(
                ax.k, 2.0 * ax.p.current_limit_a if mode == 'full_scale' else None)
        elif part == 'motor' and mode == 'hot':
            ax.thermal.reset(fault.value if math.isfinite(fault.value) else HOT_LOAD)

    def _encode(self, angle_rad: float, k: int) -> tuple:
        iv = self._axes[k].iv
        return K.encode(float(angle_rad), int(iv[K.I_BITS]), bool(iv[K.I_AZIMUTH]))

    def _faulted(self, rows: list) -> list:
        return self._sensor_faults.apply(rows, self._encode)

    def set_disturbance_torque(self, axis: str, torque_n_m: float) -> None:
        """Add a held torque [N m] on the antenna of ``axis`` to the wind (for studies)."""
        if not _finite(torque_n_m):
            raise ValueError(f'torque_n_m {torque_n_m!r} must be finite [N m]')
        self._axis(axis).f[K.F_DIST] = float(torque_n_m)

    def motor_thermal(self, axis: str) -> MotorThermal:
        """The thermal model of ``axis`` (to inspect or preset, e.g. ``reset(1.0)``)."""
        return self._axis(axis).thermal

    def state(self, axis: str) -> np.ndarray:
        """Copy of the linear state vector of ``axis`` (see models.py for its layout)."""
        ax = self._axis(axis)
        return ax.f[K.X0:K.X0 + ax.model.n].copy()

    def shaft_rate_rad_s(self, axis: str) -> float:
        """True shaft (encoder-side) rate of ``axis`` [rad/s], noise free."""
        ax = self._axis(axis)
        return K.shaft(ax.f, ax.par, ax.iv)[1]

    # -- time ----------------------------------------------------------------------------
    def _steps(self, dt_s: float) -> Tuple[int, float]:
        if dt_s == self._last_dt and type(dt_s) is float:
            return self._last_steps
        if not (type(dt_s) is float and dt_s - dt_s == 0.0) and not _finite(dt_s):
            raise ValueError(f'dt_s = {dt_s!r} must be finite and >= 0 [s]')
        if dt_s < 0.0:
            raise ValueError(f'dt_s = {dt_s!r} must be finite and >= 0 [s]')
        h = self._h
        n = int(math.floor(dt_s / h + 1e-9))
        self._last_dt, self._last_steps = dt_s, (n, dt_s - n * h)
        return n, dt_s - n * h

    def step(self, dt_s: float, az: Optional[DriveInput] = None,
             el: Optional[DriveInput] = None) -> None:
        """Advance the true state by ``dt_s`` [s], holding the drive inputs.

        ``az``/``el`` replace the held input of that axis when given. Internal steps are
        ``params.step_s``; a remainder is taken as one shorter exact step.
        """
        n, rem = self._steps(dt_s)
        if az is not None:
            self.set_drive('az', az)
        if el is not None:
            self.set_drive('el', el)
        if n:
            self._run(n, 0)
        if rem > 1e-9:
            self._load_remainder(rem)
            self._run(1, 1)
        self._time_s += dt_s

    def exchange(self, dt_s: float, az: Sequence, el: Sequence) -> list:
        """One position-loop sample of the servo interface in one kernel call.

        Equivalent to ``set_drive(axis, DriveInput(*drive))`` on both axes (rate mode),
        ``step(dt_s)`` and :meth:`readings`, whose result it returns.

        Parameters
        ----------
        dt_s : float
            [s] time to advance.
        az, el : sequence of 4
            (power_on, brakes_released, rate_command_rad_s, current_feedforward_a) of
            each axis, as in DriveCommand.msg.
        """
        if dt_s == self._last_dt and type(dt_s) is float:
            n, rem = self._last_steps
        else:
            n, rem = self._steps(dt_s)
        d = self._drv_mv
        try:
            d[0], d[1], d[2], d[3] = az
            d[4], d[5], d[6], d[7] = el
        except (TypeError, ValueError) as exc:
            raise ValueError(f'drive inputs {az!r}, {el!r}: {exc}') from None
        if rem <= 1e-9:
            code = K.exchange_plant(self._fs, self._par, self._iv, self._hs, self._noise,
                                    self._snoise, self._drv, n, 0, self._out)
            if code == 0:
                self._time_s += dt_s
                rows = self._out.tolist()
                return self._faulted(rows) if self._sensor_faults.active else rows
            if code == 1 and n <= NOISE_BLOCK:
                self._refill()
                for ax in self._axes:
                    self._refill_sensors(ax)
                code = K.exchange_plant(self._fs, self._par, self._iv, self._hs,
                                        self._noise, self._snoise, self._drv, n, 0,
                                        self._out)
                if code == 0:
                    self._time_s += dt_s
                    rows = self._out.tolist()
                    return self._faulted(rows) if self._sensor_faults.active else rows
            if code == 2:
                raise ValueError(f'drive inputs {az!r}, {el!r} must have finite rate '
                                 'command and current feedforward')
        # a remainder step or a very long step: the general path, the same numbers
        if not np.isfinite(self._drv[:, K.D_RATE:]).all():
            raise ValueError(f'drive inputs {az!r}, {el!r} must have finite rate '
                             'command and current feedforward')
        for axis, (pw, rel, rate, iff) in zip(AXES, self._drv.tolist()):
            self.set_drive(axis, DriveInput(bool(pw), bool(rel), rate_command_rad_s=rate,
                                            current_feedforward_a=iff))
        self.step(dt_s)
        return self.readings()

    # -- outputs -------------------------------------------------------------------------
    def readings(self) -> list:
        """Sample both axes' measurements as two float rows (kernel R_* layout).

        The numbers of :meth:`sensors` ('az' then 'el', the same noise draws), as floats
        (0.0/1.0 for the flags), for loops that read many samples.
        """
        self._sensor_ready()
        for ax in self._axes:
            K.read_into(ax.f, ax.par, ax.iv, ax.sn, self._out[ax.k])
        rows = self._out.tolist()
        return self._faulted(rows) if self._sensor_faults.active else rows

    def sensor_values(self, axis: str) -> tuple:
        """The fields of :meth:`sensors` as a plain tuple, in AxisSensorReading order.

        Draws the tach and current noise, like :meth:`sensors` (which wraps this).
        """
        ax = self._axis(axis)
        if ax.iv[K.I_SPOS] > 3 * (SENSOR_READS - 1):
            self._refill_sensors(ax)
        (counts, decoded, bits, tach, cur, temp, ovl, brake, power, limited, up, low,
         stow) = K.sensor_read(ax.f, ax.par, ax.iv, ax.sn)
        if self._sensor_faults.active:
            row = [0.0] * K.NR
            row[K.R_COUNTS], row[K.R_ANGLE], row[K.R_OVERLAP] = counts, decoded, bits
            row[K.R_CUR0], row[K.R_CUR1] = cur
            self._sensor_faults.apply_row(ax.k, row, self._encode)
            counts, decoded, bits = (int(row[K.R_COUNTS]), row[K.R_ANGLE],
                                     int(row[K.R_OVERLAP]))
            cur = (row[K.R_CUR0], row[K.R_CUR1])
        return (self._time_s, ax.k, counts, decoded, bits, tach, cur, temp, ovl,
                (brake, brake), power, limited, up, low, stow)

    def sensors(self, axis: str) -> AxisSensorReading:
        """Sample the measurements of ``axis`` (draws the tach and current noise)."""
        return AxisSensorReading(*self.sensor_values(axis))

    def truth_values(self) -> tuple:
        """The fields of :meth:`truth` as a plain tuple, in PlantTruthState order."""
        return (self._time_s,) + K.truth_readout(self._fs, self._par, self._iv)

    def truth(self) -> PlantTruthState:
        """The true state (analysis only), with the beam's sky direction."""
        values = self.truth_values()
        az_sky, el_sky = self._mount.sky(values[3], values[4])
        return PlantTruthState(*values, float(az_sky), float(el_sky))


class PlantBank:
    """Many plants whose states live in stacked arrays, advanced by one kernel call.

    Each plant keeps its whole API (set_drive, sensors, truth, ...); its arrays become
    views into the bank's. :meth:`step` runs ``kernel.run_bank`` and :meth:`exchange`
    ``kernel.exchange_bank`` (``parallel``: their prange forms, numba threads) over all
    of them: the same kernel and the same numbers as each plant on its own.

    A plant belongs to the last bank it was put in (a new bank copies its state).

    Parameters
    ----------
    plants : sequence of AntennaPlant
        With one internal step ``params.step_s`` and one simulated time.
    parallel : bool
        Spread the antennas over numba threads.
    """

    def __init__(self, plants: Sequence[AntennaPlant], parallel: bool = False):
        """Stack the plants' states (their values are kept)."""
        self.plants = list(plants)
        if not self.plants:
            raise ValueError('a PlantBank needs at least one plant')
        h = self.plants[0]._h
        t = self.plants[0].time_s
        for p in self.plants:
            if not isinstance(p, AntennaPlant):
                raise ValueError(f'not an AntennaPlant: {type(p).__name__}')
            if p._h != h or p.time_s != t:
                raise ValueError('the plants of a bank need the same step_s and time_s')
        if len({id(p) for p in self.plants}) != len(self.plants):
            raise ValueError('a plant appears twice in the bank')
        arrays = [np.stack([getattr(p, name) for p in self.plants])
                  for name in ('_fs', '_par', '_iv', '_hs', '_noise', '_snoise')]
        self._arrays = arrays
        self._iv = arrays[2]
        for i, p in enumerate(self.plants):
            p._bind(*(a[i] for a in arrays))
        self._h = h
        self._drv = np.zeros((len(self.plants), 2, K.ND))
        self._out = np.zeros((len(self.plants), 2, K.NR))
        if parallel:
            self._run_kernel, self._exchange_kernel = K.run_bank_parallel, \
                K.exchange_bank_parallel
        else:
            self._run_kernel, self._exchange_kernel = K.run_bank, K.exchange_bank

    def __len__(self) -> int:
        """Number of plants."""
        return len(self.plants)

    def _gust_room(self) -> int:
        return NOISE_BLOCK - int(self._iv[:, :, K.I_NPOS].max())

    def _run(self, n: int, slot: int) -> None:
        while n > 0:
            room = self._gust_room()
            if room == 0:
                for p in self.plants:
                    p._refill()
                room = NOISE_BLOCK
            c = min(n, room)
            self._run_kernel(*self._arrays[:5], c, slot)
            n -= c

    def step(self, dt_s: float) -> None:
        """Advance every plant by ``dt_s`` [s], holding each one's drive inputs."""
        n, rem = self.plants[0]._steps(dt_s)
        if n:
            self._run(n, 0)
        if rem > 1e-9:
            for p in self.plants:
                p._load_remainder(rem)
            self._run(1, 1)
        for p in self.plants:
            p._time_s += dt_s

    def exchange(self, dt_s: float, drives) -> np.ndarray:
        """One position-loop sample of every plant: :meth:`AntennaPlant.exchange` for all.

        Parameters
        ----------
        dt_s : float
            [s] time to advance.
        drives : array_like, shape (len(bank), 2, 4)
            Per plant and axis (az, el): (power_on, brakes_released, rate_command_rad_s,
            current_feedforward_a).

        Returns
        -------
        numpy.ndarray, shape (len(bank), 2, kernel.NR)
            The readings after the step (kernel R_* layout); overwritten by the next call.
        """
        plants = self.plants
        n, rem = plants[0]._steps(dt_s)
        drv = self._drv
        drv[...] = drives
        args = (*self._arrays, drv, n, 0, self._out)
        code = self._exchange_kernel(*args) if rem <= 1e-9 else 1
        if code == 1 and rem <= 1e-9 and n <= NOISE_BLOCK:
            for p in plants:
                p._refill()
                for ax in p._axes:
                    p._refill_sensors(ax)
            code = self._exchange_kernel(*args)
        if code == 2:
            raise ValueError('drive inputs must have finite rate command and current '
                             'feedforward')
        if code == 1:       # a remainder step or a very long step: the general path
            for p, d in zip(plants, drv.tolist()):
                for axis, (pw, rel, rate, iff) in zip(AXES, d):
                    p.set_drive(axis, DriveInput(bool(pw), bool(rel), rate_command_rad_s=rate,
                                                 current_feedforward_a=iff))
            self.step(dt_s)
            return self.readings()
        for p in plants:
            p._time_s += dt_s
        return self._out

    def readings(self) -> np.ndarray:
        """Every plant's :meth:`AntennaPlant.readings`, shape (len(bank), 2, kernel.NR)."""
        for i, p in enumerate(self.plants):
            self._out[i] = p.readings()
        return self._out
