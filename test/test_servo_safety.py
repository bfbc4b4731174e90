"""Bad input that must change nothing, or put the axis in a safe state (review findings)."""

import math

import pytest
from conftest import spin_until

from vla_servo import modes as md
from vla_servo.axis_loop import AxisLoopParams
from vla_servo.reference import CommandReference


def test_future_stamped_command_is_stale_not_extrapolated_back():
    ref = CommandReference(timeout_s=0.5)
    # Stamped 1e8 s ahead (a node on another clock): extrapolating it back would command
    # -7000 rad; it must count as stale and hold the measured position.
    ref.set(1e8 + 10.0, 1.0, 7e-5, 0.0)
    r = ref.at(10.0, 0.25)
    assert r.stale and r.position_rad == 0.25 and r.rate_rad_s == 0.0
    ref.set(10.2, 1.0, 7e-5, 0.0)             # slightly ahead is fine
    r = ref.at(10.0, 0.25)
    assert not r.stale and r.position_rad == pytest.approx(1.0 - 0.2 * 7e-5)


def test_nan_measurement_does_not_latch_the_hold():
    ref = CommandReference(timeout_s=0.5)
    assert math.isnan(ref.at(0.0, math.nan).position_rad)
    assert ref.at(0.005, 0.3).position_rad == 0.3     # the next good sample is held
    assert ref.at(0.010, 0.4).position_rad == 0.3


@pytest.mark.parametrize('axis,requester', [(9, 0), (0, 9), (255, 255)],
                         ids=['bad-axis', 'bad-requester', 'both-bad'])
def test_emergency_off_is_never_refused(axis, requester):
    m = md.ModeMachine(md.ModeParams(startup_hold_s=0.0), 0.0)
    m.update(0.0, {'az': 0, 'el': 0}, servo_ok={'az': True, 'el': True})
    assert m.request_mode(md.AXIS_BOTH, 6, md.REQUESTER_REMOTE, 0.1).success
    d = m.request_mode(axis, md.MODE_EMERGENCY_OFF, requester, 0.2)
    assert d.success and m.modes == {'az': 0, 'el': 0} and not m.power_on
    assert m.brakes_set('az') and m.brakes_set('el')


@pytest.mark.parametrize('pos,rate,acc,word', [
    (math.radians(271.0), 0.0, 0.0, 'travel'),
    (0.0, 0.01, 0.0, 'rate'),
    (0.0, 0.0, 1.0, 'acceleration'),
], ids=['past-limit', 'too-fast', 'wild-accel'])
def test_pointing_command_outside_the_drive_is_refused(pos, rate, acc, word):
    from vla_servo.axis_servo import command_out_of_range
    p = AxisLoopParams.for_axis('az')
    assert word in command_out_of_range(p, pos, rate, acc)
    # a real trajectory sample (20 deg/min, 15 deg/min^2, inside travel) passes
    assert command_out_of_range(p, math.radians(269.0), p.rate_limit_rad_s,
                                p.local_rate_accel_rad_s2) == ''


def test_servo_sets_brakes_when_the_supervisor_goes_silent(ros_context):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from vla_interfaces.msg import AntennaStatus, AxisSensors, AxisStatus, DriveCommand

    from vla_servo import qos
    from vla_servo.servo_node import ServoNode

    servo = ServoNode(axis='az', context=ros_context, parameter_overrides=[
        Parameter('antenna_status_timeout_s', value=1.5)])
    probe = Node('probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (servo, probe):
        ex.add_node(n)
    try:
        drives = []
        probe.create_subscription(DriveCommand, 'az/drive_command', drives.append,
                                  qos.COMMAND)
        status = probe.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
        sensors = probe.create_publisher(AxisSensors, 'az/sensors', qos.SENSORS)

        def tick():
            m = AxisSensors()
            m.header.stamp = probe.get_clock().now().to_msg()
            sensors.publish(m)
        probe.create_timer(0.02, tick)
        # One antenna_status says local rate (an operating mode), then the supervisor dies.
        status.publish(AntennaStatus(az_mode=AxisStatus.MODE_LOCAL_RATE,
                                     el_mode=AxisStatus.MODE_LOCAL_RATE))
        assert spin_until(ex, lambda: drives and drives[-1].brakes_released, 5.0)
        assert spin_until(ex, lambda: not drives[-1].brakes_released
                          and not drives[-1].power_on, 5.0)
    finally:
        ex.shutdown()
        for n in (servo, probe):
            n.destroy_node()


def test_an_elevation_local_command_leaves_azimuth_still(ros_context):
    # Review finding: fields left at 0.0 counted as commands, so an elevation-only command
    # sent the azimuth, holding at 1.0 rad in local position, to 0.0 rad.
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from vla_interfaces.msg import AntennaStatus, AxisSensors, AxisStatus, LocalCommand

    from vla_servo import qos
    from vla_servo.servo_node import ServoNode

    servo = ServoNode(axis='az', context=ros_context)
    probe = Node('probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (servo, probe):
        ex.add_node(n)
    try:
        status = []
        probe.create_subscription(AxisStatus, 'az/servo_status', status.append, qos.STATUS)
        mode = probe.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
        local = probe.create_publisher(LocalCommand, 'local/command', qos.COMMAND)
        sensors = probe.create_publisher(AxisSensors, 'az/sensors', qos.SENSORS)

        def tick():
            m = AxisSensors(encoder_angle_rad=1.0, drive_power_on=True)   # brakes released
            m.header.stamp = probe.get_clock().now().to_msg()
            sensors.publish(m)
        probe.create_timer(0.02, tick)
        mode.publish(AntennaStatus(az_mode=AxisStatus.MODE_LOCAL_POSITION,
                                   el_mode=AxisStatus.MODE_LOCAL_POSITION))
        assert spin_until(ex, lambda: status and status[-1].command_rad == 1.0, 5.0)
        stale = LocalCommand(axis=LocalCommand.AXIS_AZ, command=LocalCommand.COMMAND_POSITION,
                             position_rad=0.0)
        stale.header.stamp.sec = probe.get_clock().now().to_msg().sec - 5    # delayed 5 s
        for msg in (LocalCommand(axis=LocalCommand.AXIS_EL, command=LocalCommand.COMMAND_POSITION,
                                 position_rad=0.0),
                    LocalCommand(command=LocalCommand.COMMAND_POSITION),    # no axis: refused
                    LocalCommand(axis=LocalCommand.AXIS_AZ),                # no command kind
                    stale):
            local.publish(msg)
        n = len(status)
        assert spin_until(ex, lambda: len(status) > n + 25, 5.0)
        assert all(s.command_rad == 1.0 for s in status)
        # the same command addressed to azimuth, stamped now, moves it (shaped: toward 0.5)
        fresh = LocalCommand(axis=LocalCommand.AXIS_AZ, command=LocalCommand.COMMAND_POSITION,
                             position_rad=0.5)
        fresh.header.stamp = probe.get_clock().now().to_msg()
        local.publish(fresh)
        assert spin_until(ex, lambda: status[-1].command_rad < 1.0 - 1e-6, 5.0)
    finally:
        ex.shutdown()
        for n in (servo, probe):
            n.destroy_node()


UP, LOW = md.INTERLOCK_LIMIT_UPPER, md.INTERLOCK_LIMIT_LOWER
FAULT = md.INTERLOCK_LIMIT_SWITCH_FAULT


@pytest.mark.parametrize('axis,angle_deg,upper,lower,expect', [
    ('az', 270.5, [False, False], [False, False], UP | FAULT),
    ('az', -270.5, [False, False], [False, False], LOW | FAULT),
    ('el', 125.5, [False, False], [False, False], UP | FAULT),
    ('el', 4.5, [False, False], [False, False], LOW | FAULT),
    ('az', 270.01, [False, False], [False, False], 0),     # inside the margin: switches' job
    ('az', 270.5, [True, True], [False, False], UP),        # healthy switches: no fault
    ('el', 60.0, [False, False], [False, False], 0),
], ids=['az-up-both-failed', 'az-low-both-failed', 'el-up-both-failed',
        'el-low-both-failed', 'az-within-margin', 'az-healthy', 'el-mid-travel'])
def test_encoder_travel_check_backs_up_failed_switches(axis, angle_deg, upper, lower, expect):
    mon = md.InterlockMonitor(md.ModeParams(), axis)
    bits = mon.update(0.0, 0.0, [0.0, 0.0], [False, False], upper, lower, False,
                      math.radians(angle_deg))
    assert bits == expect


def test_encoder_travel_check_is_off_without_an_axis_or_a_position():
    no_axis = md.InterlockMonitor(md.ModeParams())
    assert no_axis.update(0.0, 0.0, [0.0, 0.0], [False] * 2, [False] * 2, [False] * 2, False,
                          math.radians(300.0)) == 0
    az = md.InterlockMonitor(md.ModeParams(), 'az')
    assert az.update(0.0, 0.0, [0.0, 0.0], [False] * 2, [False] * 2, [False] * 2, False) == 0
    with pytest.raises(ValueError, match='axis'):
        md.InterlockMonitor(md.ModeParams(), 'x')


SPREAD = math.radians(0.01)      # the plant's limit_switch_spread_rad


@pytest.mark.parametrize('pos_deg,upper,dt,fault', [
    (270.0 + 0.005, [True, False], 5.0, False),   # between the pair's two angles: fine
    (269.5, [True, False], 0.4, False),           # outside the band, shorter than 0.5 s
    (269.5, [True, False], 0.6, True),            # outside the band, lasting: a fault
    (90.0, [True, False], 0.6, True),             # mid travel: a switch stuck closed
    (90.0, [False, True], 0.4, False),
], ids=['in-band', 'brief', 'lasting', 'mid-travel-stuck', 'mid-travel-brief'])
def test_switch_pair_disagreement_window(pos_deg, upper, dt, fault):
    mon = md.InterlockMonitor(md.ModeParams(), 'az')
    args = ([0.0, 0.0], [False, False], upper, [False, False], False, math.radians(pos_deg))
    assert not mon.update(0.0, 0.0, *args) & FAULT
    bits = mon.update(dt, 0.0, *args)
    assert bool(bits & FAULT) == fault


def test_moving_out_of_a_limit_under_override_raises_no_switch_fault():
    # the plant's pair trips at 270 deg and 270.01 deg: backing out at 20 deg/min passes
    # the band where only the first is tripped, sample by sample at 50 Hz
    p = md.ModeParams()
    assert SPREAD < p.switch_window_rad < p.travel_check_margin_rad
    mon = md.InterlockMonitor(p, 'az')
    lim = math.radians(270.0)
    rate = math.radians(20.0) / 60.0
    pos, t = lim + math.radians(0.5), 0.0
    while pos > lim - math.radians(0.1):
        up = [pos >= lim, pos >= lim + SPREAD]
        bits = mon.update(t, -rate, [1.0, -1.0], [False, False], up, [False, False], False,
                          pos)
        assert not bits & FAULT, math.degrees(pos)
        pos -= rate * 0.02
        t += 0.02
