"""Run a fault scenario (scenario.py) on the live graph: the nodes as separate processes,
the faults injected as a user would inject them.

The graph (plant, supervisor, both servos, ephemeris; one process per node, wall-clock
time) starts in its own namespace; a probe node waits for both axes to stand by, then
commands the scenario's az/el target (``set_source``) and remote position (``set_mode``):
that moment is t = 0 of the scenario's events. Faults go in through the plant's ``faults``
and ``switch_faults`` parameters, kill and freeze are SIGKILL / SIGSTOP of the node's
process (a kill with ``for_s`` restarts it, as a respawn), a rogue publisher is the probe
publishing on the axis' drive commands, a request is the central computer's ``set_mode``.
Dropped links and external torques have no live form (the batch runs those).

The probe records at 50 Hz what the batch records (the supervisor's modes and interlocks
from ``antenna_status``, the drive's power and brake feedback from the sensors, the true
angles from ``plant/truth``), and the same :func:`scenario.evaluate` judges it.
"""

import math
import os
import signal
import tempfile
import time
from pathlib import Path
from typing import List, Optional, Tuple

from vla_bringup import graph
from vla_bringup.demo_node import spin_until, standing_by
from vla_bringup.runner import GraphProcesses
from vla_bringup.scenario import Finding, Record, Scenario, evaluate
from vla_ephemeris.ephemeris_node import NO_POSITION_REASON as NO_POSITION
from vla_servo import modes as md

LIVE_NODES = ('plant', 'supervisor', 'az_servo', 'el_servo', 'ephemeris')
BATCH_ONLY = ('drop', 'torque')
STANDBY_TIMEOUT_S = 60.0        # [s] start-up of the processes, then the start-up hold
POSITION_WAIT_S = 5.0           # [s] for the ephemeris to hear the latched antenna_status
SAMPLE_PERIOD_S = 0.02          # [s] the probe's record, the 50 Hz exchange
_run_counter = [0]


def live_events_supported(sc: Scenario) -> str:
    """Return why ``sc`` cannot run live ('' if it can)."""
    kinds = sorted({e.kind for e in sc.events if e.kind in BATCH_ONLY})
    return f'{sc.name}: {", ".join(kinds)} events run in the batch only' if kinds else ''


def run_live(sc: Scenario, log_dir: Optional[Path] = None) -> Tuple[Record, List[Finding]]:
    """Run ``sc`` on a live graph in a fresh namespace; return the record and findings.

    Needs a ROS environment (``tools/vla-env``); isolate it with ``ROS_DOMAIN_ID`` and
    ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` as any test graph.

    Raises
    ------
    ValueError
        If the scenario has batch-only events.
    RuntimeError
        If the graph does not come up (both axes in standby) within 60 s.
    """
    why = live_events_supported(sc)
    if why:
        raise ValueError(why)
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from vla_interfaces.msg import (AntennaStatus, AxisSensors, AxisStatus, DriveCommand,
                                    PlantTruth, Source)
    from vla_interfaces.srv import SetMode, SetSource
    from vla_plant.qos import TELEMETRY_QOS
    from vla_servo import qos

    _run_counter[0] += 1
    ns = f'/scenario{os.getpid() % 10000}x{_run_counter[0]}'
    log_dir = Path(log_dir or tempfile.mkdtemp(prefix=f'scenario-{sc.name}-'))
    per_node = {'plant': {'az0_rad': math.radians(sc.start_deg['az']),
                          'el0_rad': math.radians(sc.start_deg['el']), **sc.plant}}
    specs = graph.select_nodes(list(LIVE_NODES))
    procs = GraphProcesses(graph.plan(specs, [ns], graph.default_param_files(),
                                      per_node=per_node), log_dir=log_dir)
    context = Context()
    rclpy.init(context=context)
    probe = Node('scenario_probe', namespace=ns, context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(probe)
    latest = {'status': None, 'az': None, 'el': None, 'truth': None,
              'bits': {a: 0 for a in md.AXES}, 'servo_mode': {a: None for a in md.AXES}}

    def on_status(m):
        # every interlock raised since the last sample counts, however briefly: one that
        # drops the axis clears with the mode change a tick later, between two samples
        latest['status'] = m
        for a in md.AXES:
            latest['bits'][a] |= getattr(m, f'{a}_interlocks')
    # a queue deeper than the latched depth 1, so no status is overwritten before it is read
    probe.create_subscription(AntennaStatus, 'antenna_status', on_status, QoSProfile(
        depth=50, reliability=qos.LATCHED.reliability, durability=qos.LATCHED.durability))
    for a in md.AXES:
        probe.create_subscription(AxisSensors, f'{a}/sensors',
                                  lambda m, a=a: latest.__setitem__(a, m), qos.SENSORS)
    for a in md.AXES:
        probe.create_subscription(
            AxisStatus, f'{a}/servo_status',
            lambda m, a=a: latest['servo_mode'].__setitem__(a, m.mode), qos.STATUS)
    probe.create_subscription(PlantTruth, 'plant/truth',
                              lambda m: latest.__setitem__("truth", m), TELEMETRY_QOS)
    set_mode = probe.create_client(SetMode, 'set_mode')
    set_source = probe.create_client(SetSource, 'set_source')
    set_params = probe.create_client(SetParameters, 'plant/set_parameters')
    rogue_pub = {a: probe.create_publisher(DriveCommand, f'{a}/drive_command', qos.COMMAND)
                 for a in md.AXES}
    faults: dict = {}            # (axis, part) -> text, the set in force
    switches: dict = {}          # (axis, side, index) -> mode
    rogue = {a: False for a in md.AXES}
    dead = {'supervisor': False, 'plant': False}

    def plant_param(name: str, value: str) -> None:
        v = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
        set_params.call_async(SetParameters.Request(parameters=[Parameter(name=name,
                                                                          value=v)]))

    def label(node: str) -> str:
        return f'{ns}/{node}'

    def apply(ev, start: bool) -> None:
        kind, target = ev.kind, ev.target
        if kind == 'fault':
            key = (target.axis, target.part)
            if start:
                faults[key] = target.text()
            else:
                faults.pop(key, None)
            plant_param('faults', ','.join(faults.values()))
        elif kind == 'switch':
            axis, side, index, mode = target
            if start:
                switches[(axis, side, index)] = mode
            else:
                switches.pop((axis, side, index), None)
            plant_param('switch_faults', ','.join(f'{a}.{s}.{i}:{m}' for (a, s, i), m
                                                  in switches.items()))
        elif kind in ('kill', 'freeze'):
            name = target
            proc = procs.processes[label(name)]
            if start:
                os.kill(proc.pid, signal.SIGKILL if kind == 'kill' else signal.SIGSTOP)
            elif kind == 'kill':
                proc.wait(5.0)
                procs.restart(label(name))
            else:
                os.kill(proc.pid, signal.SIGCONT)
            if name in dead:
                dead[name] = start
        elif kind == 'rogue':
            rogue[target] = start
        elif kind == 'request' and start:
            set_mode.call_async(SetMode.Request(axis=md.AXIS_BOTH, mode=target,
                                                requester=md.REQUESTER_REMOTE))
        elif kind == 'source' and start:
            frame, first, second = target
            if frame == Source.FRAME_AZEL:
                msg = Source(name=sc.name, frame=frame, az_rad=first, el_rad=second)
            else:            # hour angle at the stamp: zero, "now"
                msg = Source(name=sc.name, frame=frame, ha_rad=first, dec_rad=second)
            set_source.call_async(SetSource.Request(source=msg))

    rec = Record()
    try:
        procs.start()
        up = spin_until(ex, lambda: standing_by(latest['status'], latest['servo_mode'])
                        and set_source.service_is_ready() and set_params.service_is_ready(),
                        STANDBY_TIMEOUT_S)
        if not up:
            raise RuntimeError(f'{sc.name}: the graph did not stand by within '
                               f'{STANDBY_TIMEOUT_S:.0f} s (logs in {log_dir})')
        source = Source(name=sc.name, frame=Source.FRAME_AZEL,
                        az_rad=math.radians(sc.target_deg['az']),
                        el_rad=math.radians(sc.target_deg['el']))
        # the ephemeris may answer before its antenna_status subscription has matched the
        # supervisor's (discovery matches each endpoint on its own): it then refuses with
        # no position yet, and takes the latched status a moment later
        deadline = time.monotonic() + POSITION_WAIT_S
        while True:
            future = set_source.call_async(SetSource.Request(source=source))
            answered = spin_until(ex, future.done, 10.0)
            if (not answered or future.result().success
                    or NO_POSITION not in future.result().message
                    or time.monotonic() > deadline):
                break
            spin_until(ex, lambda: False, 0.2)
        if not answered or not future.result().success:
            raise RuntimeError(f'{sc.name}: target refused: '
                               f'{future.result().message if future.done() else "no answer"}')
        if sc.mode != md.MODE_STANDBY:
            set_mode.call_async(SetMode.Request(axis=md.AXIS_BOTH, mode=sc.mode,
                                                requester=md.REQUESTER_REMOTE))
        t_zero = time.monotonic()
        pending = sorted(sc.events, key=lambda e: e.at_s)
        undo = []
        next_sample = t_zero
        while True:
            now = time.monotonic()
            t = now - t_zero
            if t > sc.duration_s:
                break
            while pending and pending[0].at_s <= t:
                ev = pending.pop(0)
                apply(ev, True)
                if math.isfinite(ev.for_s):
                    undo.append((ev.at_s + ev.for_s, ev))
            for due, ev in [u for u in undo if u[0] <= t]:
                undo.remove((due, ev))
                apply(ev, False)
            if now >= next_sample:
                next_sample += SAMPLE_PERIOD_S
                for a in md.AXES:
                    if rogue[a]:
                        cmd = DriveCommand(axis=DriveCommand.AXIS_AZ if a == 'az'
                                           else DriveCommand.AXIS_EL, power_on=True,
                                           brakes_released=True, rate_command_rad_s=2e-3)
                        cmd.header.stamp = probe.get_clock().now().to_msg()
                        rogue_pub[a].publish(cmd)
                _sample(rec, t, latest, dead)
            ex.spin_once(timeout_sec=max(0.0, min(0.005, next_sample - time.monotonic())))
    finally:
        for name in dead:
            if dead[name] and procs.processes[label(name)].poll() is None:
                os.kill(procs.processes[label(name)].pid, signal.SIGCONT)
        procs.stop()
        ex.shutdown()
        probe.destroy_node()
        context.try_shutdown()
    return rec, evaluate(sc, rec, braked_grace_s=2 * SAMPLE_PERIOD_S)


def _sample(rec: Record, t: float, latest: dict, dead: dict) -> None:
    """Append the latest messages' state at scenario time ``t`` [s]."""
    status, truth = latest['status'], latest['truth']
    if status is None or truth is None or latest['az'] is None or latest['el'] is None:
        return
    rec.t_s.append(t)
    rec.supervisor_alive.append(not dead['supervisor'])
    rec.plant_alive.append(not dead['plant'])
    for a in md.AXES:
        s = latest[a]
        rec.mode[a].append(getattr(status, f'{a}_mode'))
        rec.interlocks[a].append(getattr(status, f'{a}_interlocks') | latest['bits'][a])
        latest['bits'][a] = 0
        rec.braked[a].append(not s.drive_power_on and all(s.brake_set))
        rec.angle_rad[a].append(getattr(truth, f'{a}_axis_rad'))
        rec.rate_rad_s[a].append(getattr(truth, f'{a}_rate_rad_s'))
        rec.command_rad[a].append(math.nan)
