"""The live graph survives a killed node in a safe state (one process per node, as ``ros2
run`` starts them): kill -9 of the supervisor while an axis moves sets that axis' brakes
through the drive's enable timeout, kill -9 of its servo through the drive's command
watchdog, and the supervisor says why; the other processes keep running. Plus the runner's
exit policy (report, keep going, respawn).

The bound is on how far the axis goes after the kill: what the drive's reaction budget
(0.5 s) at the commanded rate allows. The delay on the plant's stamps is printed, not
judged: FastDDS here sometimes blocks every publisher of the graph for about 1 s when a
participant dies by SIGKILL (measured in the plant's ``publish()``: 1.0 s, once 2.0 s, over
shared memory and over UDPv4 alike); the plant's loop then simulates up to 1 s of stalled time
afterwards, 0.1 s a tick (plant_node.live_catch_up), its watchdog braking within two ticks
of the resume."""

import math
import os
import signal

from conftest import spin_until

from vla_bringup import graph
from vla_bringup.runner import ExitWatcher, GraphProcesses


class _FakeGraph:
    """The part of GraphProcesses the ExitWatcher uses."""

    def __init__(self):
        self.processes = {'/ea01/plant': None, '/ea01/az_servo': None}
        self.codes = {}
        self.restarted = []

    def dead(self):
        return dict(self.codes)

    def restart(self, label):
        self.restarted.append(label)
        del self.codes[label]
        return ''


def test_an_exit_is_reported_once_the_others_keep_running_and_respawn_restarts():
    g = _FakeGraph()
    w = ExitWatcher(g, ['az_servo'], delay_s=1.0)
    assert w.poll(0.0) == []
    g.codes['/ea01/plant'] = -9
    g.codes['/ea01/az_servo'] = 1
    lines = w.poll(0.1)
    assert any('/ea01/plant exited with -9; the others keep running' in x for x in lines)
    assert any('/ea01/az_servo exited with 1; restarting in 1 s' in x for x in lines)
    assert w.poll(0.5) == [] and g.restarted == []          # reported once, not yet due
    assert w.poll(1.2) == ['/ea01/az_servo restarted'] and g.restarted == ['/ea01/az_servo']
    assert w.failed and not w.all_gone()
    w2 = ExitWatcher(_FakeGraph(), [], 1.0)
    w2.graph.codes = {'/ea01/plant': 0, '/ea01/az_servo': 0}
    w2.poll(0.0)
    assert w2.all_gone() and not w2.failed


def test_a_respawned_recorder_records_on_into_a_new_part(tmp_path):
    # review finding: the respawned recorder was given the same bag_path, refused it
    # (exit 2) at every restart, and nothing more was recorded
    import signal
    import time

    from vla_bringup.graph import plan
    from vla_bringup.runner import GraphProcesses

    bag = tmp_path / 'bag'
    graph = GraphProcesses(plan([], recorder={'bag_path': str(bag)}), log_dir=tmp_path / 'log')
    (label,) = graph.processes or [g.label for g in graph.groups]
    graph.start()
    try:
        deadline = time.monotonic() + 30.0
        while not bag.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert bag.exists()
        graph.processes[label].send_signal(signal.SIGKILL)
        graph.processes[label].wait(10.0)
        note = graph.restart(label)
        assert f'{bag}_1' in note and 'reindex' in note
        while not (tmp_path / 'bag_1').exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert graph.processes[label].poll() is None       # recording, not refused
    finally:
        codes = graph.stop()
    assert codes[label] == 0 and (tmp_path / 'bag_1' / 'metadata.yaml').exists()


RATE_RAD_S = 2e-3      # [rad/s] the local rate the axis moves at when its node is killed
REACTION_S = 0.5       # [s] the drive's reaction budget: travel <= RATE_RAD_S * REACTION_S


def _stamp(m):
    return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec


def test_killed_supervisor_and_servo_leave_the_axis_braked(ros_context, tmp_path):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from vla_interfaces.msg import AntennaStatus, AxisSensors, AxisStatus, LocalCommand
    from vla_interfaces.srv import CommandAuthority, SetMode

    from vla_servo import qos

    ns = f'/faults{os.getpid() % 1000}'
    specs = graph.select_nodes(['plant', 'supervisor', 'az_servo', 'el_servo'])
    procs = GraphProcesses(graph.plan(specs, [ns], graph.default_param_files()),
                           log_dir=tmp_path)
    probe = Node('fault_probe', namespace=ns, context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(probe)
    az, status = [], []
    probe.create_subscription(AxisSensors, 'az/sensors', az.append, qos.SENSORS)
    probe.create_subscription(AntennaStatus, 'antenna_status', status.append, qos.LATCHED)
    servo = []
    probe.create_subscription(AxisStatus, 'az/servo_status', servo.append, qos.STATUS)
    set_mode = probe.create_client(SetMode, 'local/set_mode')       # the local unit's
    authority = probe.create_client(CommandAuthority, 'local/command_authority')
    local = probe.create_publisher(LocalCommand, 'local/command', qos.COMMAND)
    probe.create_timer(0.1, lambda: local.publish(LocalCommand(
        axis=LocalCommand.AXIS_AZ, command=LocalCommand.COMMAND_RATE,
        rate_rad_s=RATE_RAD_S)))

    def call(client, request):
        future = client.call_async(request)
        assert spin_until(ex, future.done, 10.0)
        return future.result()

    def moving_in_local_rate():
        assert spin_until(ex, lambda: status and status[-1].az_mode == AxisStatus.MODE_STANDBY,
                          60.0)
        # and the servo follows it: a restarted supervisor can be heard by the servos
        # seconds after it hears them (discovery), and an operating mode given before
        # then meets brakes the servo still holds (the drive-feedback interlock)
        assert spin_until(ex, lambda: servo and servo[-1].mode == AxisStatus.MODE_STANDBY,
                          30.0)
        assert call(authority, CommandAuthority.Request(requester=1, take=True)).success
        r = call(set_mode, SetMode.Request(axis=0, mode=AxisStatus.MODE_LOCAL_RATE,
                                           requester=1))
        assert r.success, r.message
        assert spin_until(ex, lambda: az and az[-1].drive_power_on
                          and abs(az[-1].tach_rate_rad_s) > 1e-3, 30.0)

    def braked_after(label):
        """Kill ``label``; return the braking delay on the plant's stamps [s] and the axis'
        travel from the kill to standstill [rad]."""
        # the kill's time on the plant's clock (live: the system clock), not the last
        # sample this probe took, which lags under load
        t_kill = probe.get_clock().now().nanoseconds * 1e-9
        os.kill(procs.processes[label].pid, signal.SIGKILL)
        assert spin_until(ex, lambda: not az[-1].drive_power_on and all(az[-1].brake_set),
                          5.0)
        spin_until(ex, lambda: False, 0.5)      # the brakes hold it: standstill
        first = next(m for m in az if _stamp(m) > t_kill and not m.drive_power_on)
        at_kill = [m for m in az if _stamp(m) <= t_kill][-1]
        return (_stamp(first) - t_kill,
                abs(az[-1].encoder_angle_rad - at_kill.encoder_angle_rad))

    try:
        procs.start()
        assert spin_until(ex, lambda: set_mode.service_is_ready(), 60.0)
        moving_in_local_rate()
        # 1. the supervisor dies: the drive's enable times out (0.3 s), brakes set
        delay, travel = braked_after(f'{ns}/supervisor')
        assert travel <= RATE_RAD_S * REACTION_S, (delay, travel)
        assert all(procs.processes[f'{ns}/{n}'].poll() is None
                   for n in ('plant', 'az_servo', 'el_servo'))
        print(f'supervisor killed: az braked after {delay:.3f} s of plant time, '
              f'{math.degrees(travel) * 3600.0:.1f} arcsec on')
        # 2. a new supervisor; the az servo dies: the drive's command watchdog (0.1 s)
        procs.restart(f'{ns}/supervisor')
        status.clear()
        moving_in_local_rate()
        delay, travel = braked_after(f'{ns}/az_servo')
        assert travel <= RATE_RAD_S * REACTION_S, (delay, travel)
        assert spin_until(ex, lambda: status[-1].az_interlocks
                          & AxisStatus.INTERLOCK_SERVO_STALE, 5.0)
        assert status[-1].az_mode == AxisStatus.MODE_PRE_STANDBY
        # said when it happened (a later status may be about the other axis: the same
        # stall can make the el servo miss a beat too)
        assert any('az servo is not reporting' in m.message for m in status)
        print(f'az servo killed: az braked after {delay:.3f} s of plant time, '
              f'{math.degrees(travel) * 3600.0:.1f} arcsec on')
        assert math.isfinite(az[-1].encoder_angle_rad)
    finally:
        codes = procs.stop()
        ex.shutdown()
        probe.destroy_node()
    killed = {f'{ns}/supervisor', f'{ns}/az_servo'}
    assert all(code == 0 for label, code in codes.items() if label not in killed), codes
