"""Fuzz the safety cores: random command sequences through the supervisor core, both axis
servos and the plant, checking the safety invariants at every sample.

    tools/vla-env python -m vla_bringup.fuzz --sequences 100000      # make fuzz

Each sequence wires the graph's pure cores as the nodes do (``harness.AntennaCores``:
``Supervisor`` -> antenna_status -> ``AxisServo`` x 2 -> drive commands -> ``AntennaPlant``,
with the supervisor's drive enable on the plant's interlock chain) at the 50 Hz exchange, and
applies a random series of actions between random stretches of samples: mode, override
and authority requests (valid and malformed), remote pointing samples (near, far, past the
travel, too fast, NaN), local rate and position commands, injected switch faults, wind
torques beyond the brakes, a rogue publisher on one axis' drive commands, a servo or the
supervisor killed for a stretch and restarted. After every sample it checks:

1. brakes set and drive power off on every axis not in an operating mode (while the
   supervisor lives);
2. emergency off is always accepted and holds until a power-off request; power on from
   power off is always taken from the requester with authority (a stow needs the drive);
3. no mode or stow changes on a request of the central computer while the local unit
   holds authority (other than emergency off), and no axis in remote position then;
4. every position reference inside the soft limits, its rate within 20 deg/min (1 %) and
   its acceleration within the shaper's pass-through bound (6 x 15 deg/min^2) unless a
   torque beyond the brakes pushes the axis;
5. an axis with healthy limit switches never more than 0.5 deg past its switch angle;
6. a dead servo's axis braked and unpowered once the drive's command watchdog (0.1 s) has
   run out, every axis once the supervisor's enable (0.3 s) has (``DriveGuard``, the plant
   node's own watchdogs);
7. while a stow is in force (wind, lost heartbeat, a stow request; its times shortened to
   the fuzz's seconds) no axis in an operating mode but the stow slew, and no axis in
   remote position while the heartbeat is missing for T1.

The actions also include wind speeds (up to past the stow thresholds), the central
computer's heartbeat started, cut or its sender killed, and stow and release requests.

A violation is reported with its sequence's seed, so ``--seed S --sequences 1`` replays it.
"""

import argparse
import math
import sys
import time
from dataclasses import dataclass
from typing import List

import numpy as np

from vla_bringup.harness import AntennaCores, DT
from vla_plant.params import PlantParams
from vla_servo import modes as md
from vla_servo.axis_loop import CONTROLLERS, AxisLoopParams, OPERATING_MODES
from vla_servo.axis_servo import POSITION_MODES, shaper_limits
from vla_servo.shaper import ReferenceShaper
from vla_servo.stow import CONTACT_HOLD, CONTACT_LOST, StowParams
from vla_plant.params import wind_from_speeds
DEG = math.pi / 180.0


@dataclass
class FuzzResult:
    """Counts of one fuzz run."""

    sequences: int
    samples: int
    actions: int
    violations: List[str]


class _Antenna(AntennaCores):
    """One antenna's cores (harness.AntennaCores) and the invariants checked after each
    sample."""

    def __init__(self, rng: np.random.Generator):
        params = PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'calm'})
        loops = {a: AxisLoopParams.for_axis(a) for a in md.AXES}
        starts = {a: float(rng.uniform(loops[a].lower_limit_rad + 0.05,
                                       loops[a].upper_limit_rad - 0.05))
                  for a in md.AXES}
        if rng.random() < 0.3:       # near the zenith: a stow there runs to its pins
            starts['el'] = FUZZ_STOW.el_stow_rad + float(rng.uniform(-0.02, 0.02)) * DEG
        # either position law: the invariants hold whichever commands
        super().__init__(params, int(rng.integers(1 << 30)), starts['az'], starts['el'],
                         controller=str(rng.choice(CONTROLLERS)), stow_params=FUZZ_STOW,
                         anemometer_window_s=0.1)
        self.soft = {a: shaper_limits(self.loops[a]) for a in md.AXES}
        self.healthy = {(a, side): True for a in md.AXES for side in ('upper', 'lower')}
        self.overpowered = {a: False for a in md.AXES}
        self.refs = {a: [] for a in md.AXES}      # (t, mode, reference) of this mode's run

    def check(self) -> List[str]:
        """One 50 Hz exchange; return the invariants it broke."""
        t = self.t
        self.sample()
        out = []
        for a in self.stepped:
            r = self.outputs[a]
            out += self._check_reference(a, t, r.mode, r.reference_rad)
        sup, dead = self.sup, self.dead
        for a in md.AXES:
            s = self.readings[a]
            braked = not s.drive_power_on and all(s.brake_set)
            silent = dead['supervisor'] and self.t - self.dead_since['supervisor'] > \
                self.guard.enable_timeout_s + DT
            gone = dead[a] and not self.rogue[a] and \
                self.t - self.dead_since[a] > self.guard.watchdog_timeout_s + DT
            if (silent or gone) and not braked:
                out.append(f'{a}: {"supervisor" if silent else "servo"} dead, drive power '
                           f'{s.drive_power_on}, brakes {s.brake_set}')
        truth = self.plant.truth()
        if sup.machine.authority == md.AUTHORITY_LOCAL and \
                md.MODE_REMOTE_POSITION in sup.machine.modes.values():
            out.append(f'remote position under local authority: {sup.machine.modes}')
        st = sup.stow
        # (one exchange late: the supervisor judged the contact at the sample before)
        hold = not dead['supervisor'] and st.contact.state(t - DT) in (CONTACT_HOLD,
                                                                       CONTACT_LOST)
        for a in md.AXES:
            mode = sup.machine.mode(a)
            if not dead['supervisor'] and st.stowing and mode in OPERATING_MODES and \
                    mode != md.MODE_STOW:
                out.append(f'{a} in {md.MODE_NAMES[mode]} while stowing ({st.reason})')
            if hold and mode == md.MODE_REMOTE_POSITION:
                out.append(f'{a} in remote position without a heartbeat '
                           f'({st.contact.age_s(t):.2f} s)')
        for a in md.AXES:
            mode = sup.machine.mode(a)
            s = self.readings[a]
            # (a dead supervisor's modes reach nobody: invariant 6 covers that time)
            if not dead['supervisor'] and mode not in OPERATING_MODES and (
                    s.drive_power_on or not all(s.brake_set)):
                out.append(f'{a} in mode {mode}: drive power {s.drive_power_on}, brakes '
                           f'{s.brake_set}')
            angle = getattr(truth, f'{a}_axis_rad')
            lp = self.loops[a]
            if self.healthy[(a, 'upper')] and angle > lp.upper_limit_rad + 0.5 * DEG:
                out.append(f'{a} at {math.degrees(angle):.3f} deg past the upper switch')
            if self.healthy[(a, 'lower')] and angle < lp.lower_limit_rad - 0.5 * DEG:
                out.append(f'{a} at {math.degrees(angle):.3f} deg past the lower switch')
        return out

    def revive(self) -> None:
        """Restart the dead nodes: new cores, as a respawned process starts."""
        for node in ('az', 'el', 'supervisor'):
            if self.dead[node]:
                self.restart(node)
                if node in md.AXES:
                    self.refs[node].clear()

    def _check_reference(self, a: str, t: float, mode: int, ref: float) -> List[str]:
        hist = self.refs[a]
        if mode not in POSITION_MODES or not math.isfinite(ref):
            hist.clear()
            return []
        if hist and hist[-1][1] != mode:
            hist.clear()
        hist.append((t, mode, ref))
        del hist[:-3]
        lim = self.soft[a]
        out = []
        if not lim.lower_rad - 1e-12 <= ref <= lim.upper_rad + 1e-12:
            out.append(f'{a} reference {ref!r} outside the soft limits')
        if len(hist) >= 2:
            v = (hist[-1][2] - hist[-2][2]) / DT
            if abs(v) > 1.01 * lim.rate_rad_s:
                out.append(f'{a} reference rate {v:.3e} rad/s above {lim.rate_rad_s:.3e}')
        if len(hist) == 3 and not self.overpowered[a]:
            acc = (hist[2][2] - 2.0 * hist[1][2] + hist[0][2]) / (DT * DT)
            if abs(acc) > ReferenceShaper.ACCEL_SLACK * lim.accel_rad_s2 * 1.01:
                out.append(f'{a} reference acceleration {acc:.3e} rad/s^2')
        return out


# the stow's times shortened to the fuzz's seconds
FUZZ_STOW = StowParams(wind_holdoff_s=0.1, wind_resume_hold_s=0.4, wind_timeout_s=2.0,
                       heartbeat_hold_s=0.2, heartbeat_stow_s=0.5, pin_settle_s=0.1)


def _random_angle(rng, lp: AxisLoopParams) -> float:
    kind = rng.integers(5)
    if kind == 0:
        return float('nan')
    if kind == 1:
        return float(rng.uniform(lp.lower_limit_rad - 0.5, lp.upper_limit_rad + 0.5))
    if kind == 2:
        return float(rng.choice([lp.lower_limit_rad, lp.upper_limit_rad]))
    return float(rng.uniform(lp.lower_limit_rad, lp.upper_limit_rad))


def _act(ant: _Antenna, rng: np.random.Generator) -> List[str]:
    """Apply one random action; return the invariants the requests themselves broke."""
    m, t = ant.sup.machine, ant.t
    kind = int(rng.integers(16))
    ant.rogue = {a: False for a in md.AXES}    # a rogue publisher lasts one stretch
    ant.revive()                               # a dead node is restarted after a stretch
    ant.dead['central'] = False
    axis_name = md.AXES[int(rng.integers(2))]
    lp = ant.loops[axis_name]
    servo = ant.servos[axis_name]
    before, authority = m.modes, m.authority
    out = []
    if kind <= 2:
        axis = int(rng.choice([0, 1, 2, 2, 7]))
        mode = int(rng.choice([0, 1, 2, 3, 3, 4, 5, 6, 6, 6, 9]))
        requester = int(rng.choice([0, 0, 1, 5]))
        d = m.request_mode(axis, mode, requester, t)
        if mode == md.MODE_EMERGENCY_OFF:
            if not (d.success and m.modes == {'az': 0, 'el': 0}):
                out.append(f'emergency off not honoured: {d.message}')
        elif requester == md.REQUESTER_REMOTE and authority == md.AUTHORITY_LOCAL \
                and m.modes != before:
            out.append(f'remote request changed modes under local authority: {d.message}')
        if md.MODE_EMERGENCY_OFF in before.values() and mode != md.MODE_POWER_OFF \
                and m.modes != before and m.modes != {'az': 0, 'el': 0}:
            out.append(f'emergency off left without a power-off request: {d.message}')
        if mode in (md.MODE_PRE_STANDBY, md.MODE_STANDBY) and axis in (0, 1, 2) \
                and requester in (0, 1) and set(before.values()) == {md.MODE_POWER_OFF} \
                and not (requester == md.REQUESTER_REMOTE
                         and authority == md.AUTHORITY_LOCAL) and not d.success:
            out.append(f'power on refused: {d.message}')
    elif kind == 3:
        m.request_authority(int(rng.choice([0, 1, 4])), bool(rng.integers(2)), t)
    elif kind == 4:
        m.request_override(int(rng.choice([0, 1, 2, 5])), bool(rng.integers(2)),
                           int(rng.choice([0, 1])), t)
    elif kind == 5:
        pos = _random_angle(rng, lp)
        rate = float(rng.choice([0.0, 1e-4, -1e-4, 5e-3, 0.02, float('nan')]))
        acc = float(rng.choice([0.0, 1e-5, 1e-3, float('inf')]))
        stamp = float(rng.choice([t, t, t - 5.0, t + 1e6, float('nan')]))
        servo.pointing(stamp, pos, rate, acc)
    elif kind == 6:
        servo.local_rate(t, float(rng.choice([0.0, 3e-3, -5.8e-3, 1.0, float('nan')])))
    elif kind == 7:
        servo.local_position(_random_angle(rng, lp))
    elif kind == 8:
        side = ('upper', 'lower')[int(rng.integers(2))]
        fault = ('ok', 'stuck_open', 'stuck_closed')[int(rng.integers(3))]
        index = int(rng.integers(2))
        ant.plant.set_switch_fault(axis_name, side, index, fault)
        ant.refresh()                    # an injected fault shows in the next reading
        if fault == 'stuck_open':
            ant.healthy[(axis_name, side)] = False
    elif kind == 10:
        ant.rogue[axis_name] = True
    elif kind == 11:
        ant.kill(axis_name)
    elif kind == 12:
        ant.kill('supervisor')
    elif kind == 13:
        mean, gust = [(0.0, 0.0), (5.0, 8.0), (9.5, 12.0), (7.0, 14.0)][int(rng.integers(4))]
        ant.plant.set_wind_speeds(mean, gust)
        torque, beta = wind_from_speeds(mean, gust)
        for a in md.AXES:
            if torque + 3.0 * beta > 2 * getattr(ant.plant.params, a).brake_torque_n_m:
                for side in ('upper', 'lower'):      # as a torque beyond the brakes below
                    ant.healthy[(a, side)] = False
                ant.overpowered[a] = True
    elif kind == 14:
        choice = int(rng.integers(3))
        if choice == 2:
            ant.kill('central')
        else:
            ant.dead['central'] = False
            ant.heartbeat_period_s = (0.0, 0.05)[choice]
    elif kind == 15:
        requester, stowing = int(rng.choice([0, 1, 3])), ant.sup.stow.stowing
        ant.sup.request_stow(bool(rng.integers(2)), requester, t)
        if requester == md.REQUESTER_REMOTE and authority == md.AUTHORITY_LOCAL and (
                m.modes != before or ant.sup.stow.stowing != stowing):
            out.append('a stow request of the central computer changed the antenna under '
                       'local authority')
    else:
        torque = float(rng.choice([0.0, 1e5, -1e5, 5e5, -5e5]))
        ant.plant.set_disturbance_torque(axis_name, torque)
        if abs(torque) > 2 * getattr(ant.plant.params, axis_name).brake_torque_n_m:
            # beyond the brakes: the axis may be pushed anywhere, and a shaped reference
            # engaging on an axis pushed toward a limit faster than it can stop within A
            # brakes harder (stopping before the switch comes first)
            for side in ('upper', 'lower'):
                ant.healthy[(axis_name, side)] = False
            ant.overpowered[axis_name] = True
    return out


def run(sequences: int, seed: int = 0, actions: int = 8, max_samples: int = 16,
        stop_at_first: bool = False) -> FuzzResult:
    """Run ``sequences`` random sequences (sequence k uses seed ``seed + k``)."""
    n_samples = n_actions = 0
    violations: List[str] = []
    for k in range(sequences):
        rng = np.random.default_rng(seed + k)
        ant = _Antenna(rng)
        for _ in range(int(rng.integers(5, 16))):       # power up, standby
            ant.check()
        for _ in range(actions):
            found = _act(ant, rng)
            n_actions += 1
            for _ in range(int(rng.integers(1, max_samples))):
                found += ant.check()
                n_samples += 1
            if found:
                violations += [f'seed {seed + k}: {v}' for v in found]
                if stop_at_first:
                    return FuzzResult(k + 1, n_samples, n_actions, violations)
                break
    return FuzzResult(sequences, n_samples, n_actions, violations)


def main(argv=None) -> int:
    """Command line: run, print the counts and every violation; exit 1 on any."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--sequences', type=int, default=100000)
    ap.add_argument('--seed', type=int, default=0)
    args = ap.parse_args(argv)
    t0 = time.process_time()
    res = FuzzResult(0, 0, 0, [])
    chunk = 10000
    for start in range(0, args.sequences, chunk):      # a progress line per chunk
        part = run(min(chunk, args.sequences - start), args.seed + start)
        res = FuzzResult(res.sequences + part.sequences, res.samples + part.samples,
                         res.actions + part.actions, res.violations + part.violations)
        print(f'{res.sequences} sequences, {res.actions} actions, {res.samples} samples '
              f'({res.samples * DT:.0f} s simulated) in {time.process_time() - t0:.0f} CPU '
              f's: {len(res.violations)} violations', flush=True)
    for v in res.violations[:50]:
        print(' ', v)
    return 1 if res.violations else 0


if __name__ == '__main__':
    sys.exit(main())
