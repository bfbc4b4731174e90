"""One antenna's safety cores wired as the node graph wires them, without ROS: the harness
the fuzz and the fault scenarios run.

    Supervisor --antenna_status--> AxisServo x 2 --drive_command--> DriveGuard + AntennaPlant
        ^      \\--drive_enable-------------------------------------^          |
        \\------------------------------- <axis>/sensors ----------------------/

:class:`AntennaCores` runs one 50 Hz exchange per :meth:`sample` in the order the graph
runs it (the supervisor judges the last sensor sample and publishes its enable; each live
servo takes the mode and the sample and answers with a drive command; the plant node's
``DriveGuard`` applies its watchdogs; the plant steps and reads its sensors). It can do to
the cores what happens to the processes and the wires: a node killed (it answers nothing;
``restart`` builds it anew, as a respawn does) or frozen (SIGSTOP: ``resume`` carries on
with its old state), a link's messages dropped (all or a random share), a rogue publisher
on an axis' drive commands (power on, brakes released).
"""

from typing import Dict, Optional

import numpy as np

from vla_plant.drive_guard import DriveGuard
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant
from vla_plant.wind import Anemometer
from vla_servo import modes as md
from vla_servo.axis_loop import AxisLoopParams
from vla_servo.axis_servo import AxisServo, AxisServoOutput
from vla_servo.stow import StowParams
from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor

DT = 0.02                       # [s] the 50 Hz exchange
NODES = ('supervisor', 'az', 'el', 'plant', 'ephemeris', 'central')
# 'az'/'el': that axis' servo; 'central': the central computer (its heartbeat)
LINKS = ('sensors', 'antenna_status', 'drive_command', 'drive_enable', 'pointing',
         'anemometer', 'heartbeat')
ANEMOMETER_PERIOD_S = 1.0       # [s] the plant node's anemometer_period_s default
ROGUE_DRIVE = (True, True, 2e-3, 0.0)     # power on, brakes released, 2e-3 rad/s


class AntennaCores:
    """The cores of one antenna and what can happen to their processes and links.

    Parameters
    ----------
    plant_params : PlantParams
    seed : int
        Plant noise and wind seed (the drop draws use ``seed + 1``).
    az0_rad, el0_rad : float
        [rad] initial axis angles.
    mode_params : ModeParams
        The supervisor's parameters (no start-up hold by default).
    """

    def __init__(self, plant_params: PlantParams, seed: int, az0_rad: float, el0_rad: float,
                 mode_params: md.ModeParams = md.ModeParams(startup_hold_s=0.0),
                 controller: str = 'memo', stow_params: StowParams = StowParams(),
                 anemometer_window_s: float = 60.0):
        """Build the cores at t = 0: the plant at rest, the supervisor powering on; the
        servos' position law ``controller``; the stow's ``stow_params``, the anemometer
        averaging over ``anemometer_window_s`` [s] (sampled every ANEMOMETER_PERIOD_S)."""
        self.mode_params = mode_params
        self.loops = {a: AxisLoopParams.for_axis(a, controller=controller) for a in md.AXES}
        self.plant = AntennaPlant(plant_params, seed=seed, az0_rad=az0_rad, el0_rad=el0_rad)
        self.stow_params = stow_params
        self.sup = Supervisor(mode_params, SERVO_TIMEOUT_S, 0.0, stow_params)
        self.servos = {a: AxisServo(self.loops[a], axis=a) for a in md.AXES}
        self.guard = DriveGuard()            # the plant node's watchdogs
        self.dead = {n: False for n in NODES}        # killed or frozen: answers nothing
        self.dead_since = {n: 0.0 for n in NODES}
        self.drop: Dict[str, float] = {}             # link -> share of messages dropped
        self.rogue = {a: False for a in md.AXES}
        self.outputs: Dict[str, Optional[AxisServoOutput]] = {a: None for a in md.AXES}
        self.t = 0.0
        self._rng = np.random.default_rng(seed + 1)
        self._answered = {a: 0.0 for a in md.AXES}
        self._servo_mode = {a: None for a in md.AXES}   # of the last command delivered
        self._drives = {a: (False, False, 0.0, 0.0) for a in md.AXES}
        self.stepped = ()             # the axes whose servo answered the last sample
        self.anemometer = Anemometer(anemometer_window_s)
        self._anemometer_next = 0.0
        self.heartbeat_period_s = 0.0   # > 0: the central computer's heartbeat, this often
        self._heartbeat_next = 0.0
        self.refresh()

    def refresh(self) -> None:
        """Read the sensors again (an injected fault shows in the next sample)."""
        self.readings = {a: self.plant.sensors(a) for a in md.AXES}

    # ---- what happens to processes and links --------------------------------------------
    def kill(self, node: str) -> None:
        """``node`` stops answering (a killed or frozen process)."""
        if node not in NODES:
            raise ValueError(f'node {node!r} not one of {", ".join(NODES)}')
        if not self.dead[node]:
            self.dead[node] = True
            self.dead_since[node] = self.t

    def resume(self, node: str) -> None:
        """A frozen ``node`` carries on with its old state (SIGCONT)."""
        self.dead[node] = False

    def restart(self, node: str) -> None:
        """``node`` starts anew, as a respawned process (the plant's physics is the antenna:
        a restarted plant node carries on from the antenna's present state)."""
        if node in md.AXES:
            self.servos[node] = AxisServo(self.loops[node], axis=node)
            self.outputs[node] = None
        elif node == 'supervisor':
            self.sup = Supervisor(self.mode_params, SERVO_TIMEOUT_S, self.t, self.stow_params)
        elif node == 'plant':
            self.guard = DriveGuard()
        self.dead[node] = False

    def _delivered(self, link: str) -> bool:
        share = self.drop.get(link, 0.0)
        return share <= 0.0 or (share < 1.0 and self._rng.random() >= share)

    # ---- the exchange ---------------------------------------------------------------------
    def pointing(self, t_s: float, az: tuple, el: tuple) -> None:
        """The ephemeris' pointing sample (position, rate, acceleration per axis) at ``t_s``."""
        if self.dead['ephemeris'] or not self._delivered('pointing'):
            return
        for a, cmd in (('az', az), ('el', el)):
            if not self.dead[a]:
                self.servos[a].pointing(t_s, *cmd)

    def sample(self) -> None:
        """One 50 Hz exchange (module docstring for the order)."""
        t, plant = self.t, self.plant
        if self.dead['plant']:
            self.stepped = ()
            self.t = t + DT         # the emulated antenna stops with its process
            if not self.dead['supervisor']:
                self.sup.tick(t)
            return
        readings = self.readings
        self.guard.published(round(t * 1e9))   # this exchange's sample goes out
        self.stepped = []
        sensed = {a: self._delivered('sensors') for a in md.AXES}
        wind = None
        if t >= self._anemometer_next - 1e-9:       # the plant node's anemometer
            self._anemometer_next = t + ANEMOMETER_PERIOD_S
            wind = self.anemometer.sample(t, plant.wind_speed_m_s())
        if not self.dead['supervisor']:
            sup = self.sup
            if wind is not None and self._delivered('anemometer'):
                sup.anemometer(t, *wind)
            if self.heartbeat_period_s > 0.0 and t >= self._heartbeat_next - 1e-9:
                self._heartbeat_next = t + self.heartbeat_period_s
                if not self.dead['central'] and self._delivered('heartbeat'):
                    sup.heartbeat(t)
            for a in md.AXES:
                if sensed[a]:
                    s = readings[a]
                    sup.sample(a, t, t, self._answered[a], s.tach_rate_rad_s,
                               s.motor_current_a, s.motor_overload, s.limit_upper,
                               s.limit_lower, s.stow_pin_engaged, s.encoder_angle_rad,
                               s.drive_power_on, s.brake_set, servo_mode=self._servo_mode[a])
            sup.tick(t)
            if self._delivered('drive_enable'):
                self.guard.enable(t, *sup.drive_enable())
                for a, insert in zip(md.AXES, sup.stow_pins()):
                    plant.command_stow_pin(a, insert)
        for a in md.AXES:
            if self.dead[a] or not sensed[a]:
                continue             # the drive holds its last command; the watchdog acts
            servo = self.servos[a]
            if not self.dead['supervisor'] and self._delivered('antenna_status'):
                servo.set_mode(self.sup.machine.mode(a), self.sup.machine.override(a), t,
                               self.sup.stow.params.stow_rad(a))
            s = readings[a]
            r = servo.step(t, t, s.encoder_angle_rad, s.tach_rate_rad_s, any(s.limit_upper),
                           any(s.limit_lower), s.current_limited, s.motor_current_a,
                           s.drive_power_on and not any(s.brake_set))
            self.outputs[a] = r
            self.stepped.append(a)
            if self._delivered('drive_command'):
                o = r.loop
                self._drives[a] = (o.power_on, o.brakes_released, o.rate_command_rad_s,
                                   o.current_feedforward_a)
                self._answered[a] = t
                self._servo_mode[a] = r.mode
                self.guard.command(a, t)
        drives = dict(self._drives)
        for a in md.AXES:
            if self.rogue[a]:
                drives[a] = ROGUE_DRIVE
                self.guard.command(a, t)
        self.guard.apply(plant, t)
        plant.exchange(DT, drives['az'], drives['el'])
        self.t = t + DT
        self.refresh()

    def braked(self, axis: str) -> bool:
        """The drive of ``axis`` is unpowered with both brakes set (its last reading)."""
        s = self.readings[axis]
        return not s.drive_power_on and all(s.brake_set)
