"""Short ROS tests of the plant node: topics, watchdog -> brakes, parameters, sim time."""

import time

import pytest

from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from vla_interfaces.msg import AxisSensors, DriveCommand, DriveEnable, PlantTruth

from conftest import spin_until
from vla_common.stamps import stamp_s
from vla_plant.params import PlantParams
from vla_plant.plant_node import LIVE_CATCH_UP_S, LIVE_SKIP_S, PlantNode, live_catch_up
from vla_plant.qos import COMMAND_QOS, SENSOR_QOS, TELEMETRY_QOS
from vla_plant.sim_clock_node import SimClockNode


def make(ros_context, **params):
    overrides = [Parameter(k, value=v) for k, v in params.items()]
    return PlantNode(context=ros_context, parameter_overrides=overrides)


def enable_both(node, period_s=0.1, ns=''):
    """Stand in for the supervisor's interlock chain: both axes enabled at 10 Hz."""
    pub = node.create_publisher(DriveEnable, f'{ns}drive_enable', COMMAND_QOS)
    state = {'on': True}

    def tick():
        if state['on']:
            pub.publish(DriveEnable(az_enabled=True, el_enabled=True))
    node.create_timer(period_s, tick)
    return state


def test_live_topics_watchdog_and_parameters(ros_context):
    plant = make(ros_context, **{'wind.preset': 'calm', 'az0_rad': 1.0,
                                 'watchdog_timeout_s': 0.2})
    probe = Node('probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    got = {'az': [], 'el': [], 'truth': [], 'joints': []}
    logs = []
    try:
        # subscribed from the start: matched long before the plant warns
        probe.create_subscription(Log, '/rosout', logs.append, 100)
        for a in ('az', 'el'):
            probe.create_subscription(AxisSensors, f'{a}/sensors',
                                      lambda m, a=a: got[a].append(m), SENSOR_QOS)
        probe.create_subscription(PlantTruth, 'plant/truth',
                                  lambda m: got['truth'].append(m), TELEMETRY_QOS)
        probe.create_subscription(JointState, 'joint_states',
                                  lambda m: got['joints'].append(m), TELEMETRY_QOS)
        pub = probe.create_publisher(DriveCommand, 'az/drive_command', COMMAND_QOS)
        enable_both(probe)
        ex.add_node(plant)
        ex.add_node(probe)
        assert spin_until(ex, lambda: all(len(v) >= 3 for v in got.values()), 10.0)
        s = got['az'][-1]
        assert s.axis == AxisSensors.AXIS_AZ and list(s.brake_set) == [True, True]
        assert abs(s.encoder_angle_rad - 1.0) < 5e-5
        assert list(got['joints'][-1].name) == ['azimuth', 'elevation']
        # Every array filled (an empty trailing float64[] breaks rosbags' CDR reader), and
        # with the brakes set and no current the drive torque is zero within sensor noise.
        js = got['joints'][-1]
        assert len(js.position) == len(js.velocity) == len(js.effort) == 2
        n_kt = 31500.0 * 0.5
        assert abs(js.effort[0]) < n_kt * 0.1
        assert got['el'][-1].axis == AxisSensors.AXIS_EL

        def command():
            m = DriveCommand()
            m.header.stamp = probe.get_clock().now().to_msg()
            m.axis = DriveCommand.AXIS_AZ
            m.power_on = True
            m.brakes_released = True
            m.rate_command_rad_s = 0.0
            pub.publish(m)
            return not got['az'][-1].brake_set[0]
        assert spin_until(ex, command, 10.0)
        # bad command (wrong axis field) is refused and does not crash the executor
        bad = DriveCommand()
        bad.axis = DriveCommand.AXIS_EL
        pub.publish(bad)
        ex.spin_once(timeout_sec=0.05)
        # commands stop: the watchdog (0.2 s) sets the brakes again
        assert spin_until(ex, lambda: got['az'][-1].brake_set[0], 10.0)
        # stow pin refused away from the stow position, read-only model parameter refused
        res = plant.set_parameters([Parameter('az.stow_pin_inserted', value=True)])
        assert not res[0].successful and 'stow' in res[0].reason
        res = plant.set_parameters([Parameter('az.axis_inertia_kg_m2', value=1.0)])
        assert not res[0].successful
        res = plant.set_parameters([Parameter('switch_faults', value='az.upper.0:stuck_closed')])
        assert res[0].successful
        assert spin_until(ex, lambda: got['az'][-1].limit_upper[0], 5.0)
        res = plant.set_parameters([Parameter('switch_faults', value='az.up.0:x')])
        assert not res[0].successful
        # hardware faults: the set in force, a bad entry refused with the reason
        res = plant.set_parameters([Parameter('faults', value='az.current:full_scale')])
        assert res[0].successful
        limit = 2 * PlantParams().az.current_limit_a
        assert spin_until(ex, lambda: got['az'][-1].motor_current_a[0] == limit, 5.0)
        res = plant.set_parameters([Parameter('faults', value='az.encoder:melted')])
        assert not res[0].successful and 'melted' in res[0].reason
        assert plant.set_parameters([Parameter('faults', value='')])[0].successful
        assert spin_until(ex, lambda: got['az'][-1].motor_current_a[0] != limit, 5.0)
        # a stalled process (nothing spins for 0.4 s): the plant simulates the stalled time,
        # LIVE_CATCH_UP_S a tick, so no stamp gap is longer than that; one of 1.5 s is
        # skipped (the stamps jump), and says so on /rosout
        for stall_s, skipped in ((0.4, False), (LIVE_SKIP_S + 0.5, True)):
            n = len(got['az'])
            time.sleep(stall_s)
            assert spin_until(ex, lambda: len(got['az']) > n + 40, 5.0)
            stamps = [stamp_s(m.header.stamp) for m in got['az'][n - 1:]]
            gap = max(b - a for a, b in zip(stamps, stamps[1:]))
            if skipped:   # the skipped time, less one 50 Hz sample period of slack
                assert gap >= stall_s - LIVE_CATCH_UP_S - 0.05
                assert spin_until(ex, lambda: any('time skipped' in m.msg for m in logs), 5.0)
            else:
                assert gap <= LIVE_CATCH_UP_S + 0.005
                assert spin_until(ex, lambda: any('over the next ticks' in m.msg
                                                  for m in logs), 5.0)
    finally:
        ex.shutdown()
        plant.destroy_node()
        probe.destroy_node()


def test_a_live_stall_is_simulated_up_to_the_skip_limit_one_catch_up_a_tick():
    h = 0.001
    assert live_catch_up(0.02, h) == (20, 0.0)               # on time: one period
    assert live_catch_up(0.35, h) == (100, 0.0)              # behind: the most a tick
    n, skip = live_catch_up(LIVE_SKIP_S + 0.3, h)            # too long: skipped but a tick
    assert n == 100 and abs(skip - (LIVE_SKIP_S + 0.3 - LIVE_CATCH_UP_S)) < 1e-12
    n, skip = live_catch_up(0.35, h, first_tick=True)        # the start-up is skipped
    assert n == 100 and abs(skip - 0.25) < 1e-12


def test_emergency_off_and_a_silent_supervisor_beat_a_rogue_drive_publisher(ros_context):
    """Review finding: a second publisher on az/drive_command (power on, brakes released)
    moved the azimuth while the supervisor showed emergency off. The drive now obeys the
    interlock chain: emergency off removes power and sets the brakes at once, and an
    enable not heard for enable_timeout_s (0.3 s) does the same."""
    plant = make(ros_context, **{'wind.preset': 'calm', 'az0_rad': 1.0})
    probe = Node('probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    got = []
    try:
        probe.create_subscription(AxisSensors, 'az/sensors', got.append, SENSOR_QOS)
        rogue = probe.create_publisher(DriveCommand, 'az/drive_command', COMMAND_QOS)
        enable = probe.create_publisher(DriveEnable, 'drive_enable', COMMAND_QOS)

        def drive():
            m = DriveCommand(axis=DriveCommand.AXIS_AZ, power_on=True, brakes_released=True,
                             rate_command_rad_s=1e-3)
            m.header.stamp = probe.get_clock().now().to_msg()
            rogue.publish(m)
        probe.create_timer(0.02, drive)            # keeps commanding throughout
        state = {'msg': DriveEnable(az_enabled=True, el_enabled=True), 'on': True}
        probe.create_timer(0.1, lambda: state['on'] and enable.publish(state['msg']))
        ex.add_node(plant)
        ex.add_node(probe)
        assert spin_until(ex, lambda: got and got[-1].drive_power_on, 10.0)
        # emergency off: applied at the plant's next internal step once taken, so every
        # sample after the next 20 ms exchange shows it (the timer may run first)
        state['msg'] = DriveEnable(emergency_off=True, az_enabled=True, el_enabled=True)
        enable.publish(state['msg'])
        t_off = plant._timebase.stamp_s(plant._plant.time_s)

        def stamp(m):
            return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
        assert spin_until(ex, lambda: stamp(got[-1]) >= t_off + 0.1, 5.0)
        late = [m for m in got if stamp(m) >= t_off + 0.04 - 1e-6]
        assert late and all(not m.drive_power_on and all(m.brake_set) for m in late)
        # enabled again, then the supervisor goes silent: brakes within 0.5 s
        state['msg'] = DriveEnable(az_enabled=True, el_enabled=True)
        assert spin_until(ex, lambda: got[-1].drive_power_on, 5.0)
        state['on'] = False
        t_silent = plant._plant.time_s
        assert spin_until(ex, lambda: not got[-1].drive_power_on, 5.0)
        assert plant._plant.time_s - t_silent < 0.5
        assert all(got[-1].brake_set)
    finally:
        ex.shutdown()
        plant.destroy_node()
        probe.destroy_node()


def test_sim_time_clock_and_lockstep(ros_context):
    start = 1.7e9
    plant = make(ros_context, **{'sim_time': True, 'sim_start_unix_s': start,
                                 'lockstep_timeout_s': 5.0, 'wind.preset': 'calm'})
    servo = Node('fake_servo', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    clocks = []
    brakes = []
    pubs = {a: servo.create_publisher(DriveCommand, f'{a}/drive_command', COMMAND_QOS)
            for a in ('az', 'el')}

    def reply(axis, msg):
        # a servo answers each sensor sample with a command stamped at the sample time
        m = DriveCommand()
        m.header.stamp = msg.header.stamp
        m.axis = msg.axis
        m.power_on = True
        m.brakes_released = True
        m.rate_command_rad_s = 1e-4
        pubs[axis].publish(m)
        brakes.append(msg.brake_set[0])
    try:
        enable_both(servo)
        servo.create_subscription(Clock, '/clock', lambda m: clocks.append(m), 10)
        for a in ('az', 'el'):
            servo.create_subscription(AxisSensors, f'{a}/sensors',
                                      lambda m, a=a: reply(a, m), SENSOR_QOS)
        ex.add_node(plant)
        ex.add_node(servo)
        # with a 5 s lockstep timeout, 40 ticks within 10 s only happen by the handshake
        assert spin_until(ex, lambda: len(clocks) >= 40, 10.0)
        t = [c.clock.sec + c.clock.nanosec * 1e-9 for c in clocks]
        assert t[0] >= start
        steps = [b - a for a, b in zip(t[-20:-1], t[-19:])]
        assert all(abs(s - 0.02) < 1e-6 for s in steps)      # 50 Hz: publish_rate_hz
        assert brakes[0] and not brakes[-1]     # fail-safe at start, released by commands
    finally:
        ex.shutdown()
        plant.destroy_node()
        servo.destroy_node()


def test_two_plants_follow_one_sim_clock(ros_context):
    """Two antennas in one domain step on the sim_clock's /clock, each in lockstep with its
    own (fake) servos, and see the same ticks."""
    start = 1.8e9
    plants = [PlantNode(context=ros_context, namespace=ns, parameter_overrides=[
        Parameter('sim_time', value=True), Parameter('clock_source', value='sim_clock'),
        Parameter('lockstep_timeout_s', value=5.0), Parameter('wind.preset', value='calm')])
        for ns in ('/ea01', '/ea02')]
    clock = SimClockNode(context=ros_context, parameter_overrides=[
        Parameter('plants', value=['/ea01/plant', '/ea02/plant']),
        Parameter('sim_start_unix_s', value=start), Parameter('lockstep_timeout_s', value=5.0)])
    servo = Node('fake_servos', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    clocks, stamps = [], {'/ea01': [], '/ea02': []}
    pubs = {(ns, a): servo.create_publisher(DriveCommand, f'{ns}/{a}/drive_command',
                                            COMMAND_QOS)
            for ns in stamps for a in ('az', 'el')}

    def reply(ns, axis, msg):
        m = DriveCommand(axis=msg.axis, power_on=True, brakes_released=True)
        m.header.stamp = msg.header.stamp
        pubs[(ns, axis)].publish(m)
        if axis == 'az':
            stamps[ns].append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
    try:
        servo.create_subscription(Clock, '/clock', lambda m: clocks.append(m), 10)
        for ns in stamps:
            for a in ('az', 'el'):
                servo.create_subscription(AxisSensors, f'{ns}/{a}/sensors',
                                          lambda m, ns=ns, a=a: reply(ns, a, m), SENSOR_QOS)
        for node in plants + [clock, servo]:
            ex.add_node(node)
        # 5 s lockstep timeout: 50 ticks within 15 s only happen by the handshake
        assert spin_until(ex, lambda: min(len(v) for v in stamps.values()) >= 50, 15.0)
        a, b = stamps['/ea01'][:50], stamps['/ea02'][:50]
        assert a == b                                  # both on the one clock, same ticks
        assert a[0] == start
        assert all(abs((y - x) - 0.02) < 1e-6 for x, y in zip(a, a[1:]))
    finally:
        ex.shutdown()
        for node in plants + [clock, servo]:
            node.destroy_node()


def test_every_numeric_parameter_declares_its_range(ros_context):
    # finding: 48 numeric plant parameters declared no range (a one-sided range such as
    # [1, inf] was left out), so `ros2 param describe` showed none and a bad value only
    # failed deep in the model
    node = PlantNode(context=ros_context)
    try:
        names = [n for n, p in node._parameters.items() if n != 'use_sim_time'
                 and isinstance(p.value, (int, float)) and not isinstance(p.value, bool)]
        assert len(names) > 80
        bare = [n for n, d in zip(names, node.describe_parameters(names))
                if not d.floating_point_range and not d.integer_range]
        assert bare == []
        res = node.set_parameters([Parameter('az.failed_motor', value=7)])
        assert not res[0].successful
    finally:
        node.destroy_node()


class _SteppedClock:
    """The node's ROS clock read ``step_ns`` off once ``on`` (a step of the system clock)."""

    def __init__(self, clock, step_ns):
        self.clock, self.step_ns, self.on = clock, step_ns, False

    def now(self):
        from rclpy.time import Time
        t = self.clock.now().nanoseconds + (self.step_ns if self.on else 0)
        return Time(nanoseconds=t, clock_type=self.clock.clock_type)


@pytest.mark.parametrize('step_s', [-5.0, 0.7], ids=['back-5s', 'forward-0.7s'])
def test_a_step_of_the_system_clock_moves_the_stamps_not_the_antenna(ros_context, step_s):
    # the plant's physics and its drive watchdog run on the steady clock: a 5 s step back
    # of the system clock steps its stamps back 5 s, and a servo answering each sample
    # (with the sample's own stamp) keeps the drive powered. Stepping its physics by the
    # system clock froze the antenna for 5 s, repeated its stamps, and the watchdog tripped.
    # Forward (review finding): the stamp each sample carries back stays within a sample
    # or two of its own, or the supervisor (servo timeout 0.5 s) takes the servo for dead
    plant = make(ros_context, **{'wind.preset': 'calm'})
    stepped = _SteppedClock(plant.get_clock(), round(step_s * 1e9))
    plant.get_clock = lambda: stepped
    probe = Node('probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    got = {'az': [], 'el': []}
    logs = []
    pubs = {a: probe.create_publisher(DriveCommand, f'{a}/drive_command', COMMAND_QOS)
            for a in ('az', 'el')}

    def answer(axis, m):
        got[axis].append(m)
        c = DriveCommand()
        c.header.stamp = m.header.stamp           # the sample it answers, as a servo does
        c.axis = DriveCommand.AXIS_AZ if axis == 'az' else DriveCommand.AXIS_EL
        c.power_on = c.brakes_released = True
        pubs[axis].publish(c)
    try:
        probe.create_subscription(Log, '/rosout', logs.append, 100)
        for a in ('az', 'el'):
            probe.create_subscription(AxisSensors, f'{a}/sensors',
                                      lambda m, a=a: answer(a, m), SENSOR_QOS)
        enable_both(probe)
        ex.add_node(plant)
        ex.add_node(probe)
        assert spin_until(ex, lambda: got['az'] and not got['az'][-1].brake_set[0], 10.0)
        n, physics0, wall0 = len(got['az']), plant._plant.time_s, time.monotonic()
        n_logs = len(logs)
        stepped.on = True
        assert spin_until(ex, lambda: len(got['az']) > n + 100, 10.0)
        after = got['az'][n - 1:]
        stamps = [stamp_s(m.header.stamp) for m in after]
        steps = [b - a for a, b in zip(stamps, stamps[1:])]
        jump = [d for d in steps if abs(d) > 0.3]
        assert len(jump) == 1 and jump[0] == pytest.approx(step_s + 0.02, abs=0.03)
        # the others on the 1 ms step grid (a late tick takes several 20 ms worth at once)
        assert all(d > 0 and abs(d * 1e3 - round(d * 1e3)) < 1e-3 for d in steps
                   if abs(d) <= 0.3)
        # every answer on the sample's timeline: a sample or two (a late tick) behind it
        ages = [stamp_s(m.header.stamp) - stamp_s(m.drive_command_stamp) for m in after[1:]]
        assert 0.0 < min(ages) and max(ages) < 0.15
        # the antenna moved on with the steady clock, its brakes released throughout
        assert plant._plant.time_s - physics0 == pytest.approx(
            time.monotonic() - wall0, abs=0.15)
        assert not any(m.brake_set[0] or m.brake_set[1] for m in after)
        assert spin_until(ex, lambda: any(f'system clock stepped {step_s:+.1f}' in m.msg
                                          for m in logs), 5.0)
        assert not any('drive commands older than' in m.msg for m in logs[n_logs:])
    finally:
        ex.shutdown()
        plant.destroy_node()
        probe.destroy_node()
