"""Short ROS test: supervisor + the el servo in one executor (refusals, reasons, drive)."""

import contextlib
import math

from conftest import spin_until, step_ros_clock


def _call(executor, client, req, timeout_s=5.0):
    fut = client.call_async(req)
    assert spin_until(executor, fut.done, timeout_s), 'service did not answer'
    return fut.result()


def test_supervisor_and_servo(ros_context):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from vla_interfaces.msg import (AntennaStatus, AxisSensors, AxisStatus, DriveCommand,
                                    DriveEnable)
    from vla_interfaces.srv import CommandAuthority, SetMode

    from vla_servo import qos
    from vla_servo.servo_node import ServoNode
    from vla_servo.supervisor_node import SupervisorNode

    sup = SupervisorNode(context=ros_context, parameter_overrides=[
        Parameter('startup_hold_s', value=0.3), Parameter('sensor_timeout_s', value=0.5)])
    servo = ServoNode(axis='el', context=ros_context)
    probe = Node('probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (sup, servo, probe):
        ex.add_node(n)
    try:
        status, drives, enables = [], [], []
        probe.create_subscription(AntennaStatus, 'antenna_status', status.append, qos.LATCHED)
        probe.create_subscription(DriveEnable, 'drive_enable', enables.append, qos.COMMAND)
        az_brake_released = [False]     # a failed az brake (the feedback check's case)
        probe.create_subscription(DriveCommand, 'el/drive_command', drives.append,
                                  qos.COMMAND)
        pubs = {a: probe.create_publisher(AxisSensors, f'{a}/sensors', qos.SENSORS)
                for a in ('az', 'el')}
        sending = [False]

        def tick():
            if not sending[0]:
                return
            for a, pub in pubs.items():
                m = AxisSensors()
                m.header.stamp = probe.get_clock().now().to_msg()
                m.axis = 0 if a == 'az' else 1
                m.encoder_angle_rad = 0.0 if a == 'az' else math.radians(45.0)
                if a == 'el' and drives:
                    # as the plant does: the sample the drive's last command answered,
                    # and the drive's power and brakes as last commanded
                    m.drive_command_stamp = drives[-1].header.stamp
                    m.drive_power_on = drives[-1].power_on
                    m.brake_set = [not drives[-1].brakes_released] * 2
                else:
                    m.brake_set = [not (a == 'az' and az_brake_released[0])] * 2
                pub.publish(m)
        probe.create_timer(0.02, tick)
        set_mode = probe.create_client(SetMode, 'set_mode')
        authority = probe.create_client(CommandAuthority, 'local/command_authority')
        central_authority = probe.create_client(CommandAuthority, 'command_authority')
        assert spin_until(ex, lambda: set_mode.service_is_ready() and status, 5.0)
        assert status[-1].el_mode == AxisStatus.MODE_PRE_STANDBY

        r = _call(ex, set_mode, SetMode.Request(axis=2, mode=99, requester=0))
        assert not r.success and 'unknown mode' in r.message
        r = _call(ex, set_mode, SetMode.Request(axis=2, mode=3, requester=9))
        assert not r.success and r.message.startswith('unknown requester 9: 0 (the central')
        r = _call(ex, set_mode, SetMode.Request(axis=2, mode=AxisStatus.MODE_REMOTE_POSITION,
                                                requester=0))
        assert not r.success and 'pre-standby' in r.message and 'stale' in r.message
        assert r.el_mode == AxisStatus.MODE_PRE_STANDBY

        # run-time parameter change: an unstable compensation is refused with the reason.
        # Before the sensors start: the design check takes seconds in this one executor,
        # and a servo that answers no sample for 0.5 s is (rightly) found silent.
        res = servo.set_parameters([Parameter('lead_ratio', value=1.01)])[0]
        assert not res.successful and 'unstable' in res.reason
        assert servo.params.lead_ratio == 2.5
        res = servo.set_parameters([Parameter('ff_accel_gain', value=0.5)])[0]
        assert res.successful and servo.params.ff_accel_gain == 0.5
        # the position law at run time: an unknown one refused, the LQG taken, and back
        res = servo.set_parameters([Parameter('controller', value='pid')])[0]
        assert not res.successful and 'memo' in res.reason and 'lqg' in res.reason
        res = servo.set_parameters([Parameter('controller', value='lqg')])[0]
        assert res.successful and servo.core.loop.params.controller == 'lqg'
        res = servo.set_parameters([Parameter('controller', value='memo')])[0]
        assert res.successful and servo.core.loop.params.controller == 'memo'

        sending[0] = True                 # sensors arrive: interlock clears -> standby
        assert spin_until(ex, lambda: status[-1].el_mode == AxisStatus.MODE_STANDBY, 5.0)
        # only the el servo runs: az stays in pre-standby, and says why
        r = _call(ex, set_mode, SetMode.Request(axis=2, mode=AxisStatus.MODE_REMOTE_POSITION,
                                                requester=0))
        assert not r.success and 'az servo is not reporting' in r.message
        assert status[-1].az_mode == AxisStatus.MODE_PRE_STANDBY
        r = _call(ex, set_mode, SetMode.Request(axis=1, mode=AxisStatus.MODE_REMOTE_POSITION,
                                                requester=0))
        assert r.success, r.message
        assert spin_until(ex, lambda: drives and drives[-1].brakes_released, 5.0)
        # the interlock chain to the drive: el enabled, az (pre-standby) not
        assert spin_until(ex, lambda: enables and enables[-1].el_enabled, 1.0)
        assert not enables[-1].az_enabled and not enables[-1].emergency_off
        # a run-time change of the memo's law while the axis runs: its stability is decided
        # between two samples (the margins follow from a worker thread), so the servo keeps
        # answering and the axis stays in remote position (the whole check stalled this one
        # executor about 1.5 s, and the supervisor found the servo silent)
        res = servo.set_parameters([Parameter('crossover_rad_s', value=1.6)])[0]
        assert res.successful and servo.params.crossover_rad_s == 1.6
        n_drives = len(drives)
        spin_until(ex, lambda: False, 2.0)
        assert status[-1].el_mode == AxisStatus.MODE_REMOTE_POSITION, status[-1].message
        assert len(drives) > n_drives + 50         # 50 Hz samples answered throughout
        res = servo.set_parameters([Parameter('lead_ratio', value=1.01)])[0]
        assert not res.successful and 'unstable' in res.reason
        assert servo.params.lead_ratio == 2.5 and servo.params.crossover_rad_s == 1.6
        # no pointing stream: the servo holds position and says so
        assert spin_until(ex, lambda: servo.core.reference.at(
            servo.get_clock().now().nanoseconds * 1e-9, 0.0).stale, 1.0)

        # the requester is the endpoint: the local unit's request on the central one fails
        r = _call(ex, central_authority, CommandAuthority.Request(requester=1, take=True))
        assert not r.success and 'local/' in r.message
        r = _call(ex, authority, CommandAuthority.Request(requester=1, take=True))
        assert r.success and r.authority == AntennaStatus.AUTHORITY_LOCAL
        r = _call(ex, set_mode, SetMode.Request(axis=1, mode=AxisStatus.MODE_REMOTE_POSITION,
                                                requester=0))
        assert not r.success and 'local control unit' in r.message
        assert spin_until(ex, lambda: drives and not drives[-1].brakes_released, 5.0)

        # The el servo goes silent while the sensors go on: the supervisor finds it by the
        # drive's stamps (the sample stamp runs 0.5 s past drive_command_stamp) and holds el
        # in pre-standby with the interlock bit.
        r = _call(ex, authority, CommandAuthority.Request(requester=1, take=False))
        assert r.success
        r = _call(ex, set_mode, SetMode.Request(axis=1, mode=AxisStatus.MODE_REMOTE_POSITION,
                                                requester=0))
        assert r.success, r.message
        assert spin_until(ex, lambda: drives[-1].brakes_released, 2.0)
        ex.remove_node(servo)
        assert spin_until(ex, lambda: status[-1].el_mode == AxisStatus.MODE_PRE_STANDBY, 5.0)
        assert status[-1].el_interlocks & AxisStatus.INTERLOCK_SERVO_STALE
        assert 'el servo is not reporting' in status[-1].message
        # a brake reported released on a disabled axis for feedback_grace_s: interlock
        assert not status[-1].az_interlocks & AxisStatus.INTERLOCK_DRIVE_FEEDBACK
        az_brake_released[0] = True
        assert spin_until(ex, lambda: status[-1].az_interlocks
                          & AxisStatus.INTERLOCK_DRIVE_FEEDBACK, 3.0)
        # emergency off reaches the drive's enable at once
        r = _call(ex, set_mode, SetMode.Request(axis=2, mode=AxisStatus.MODE_EMERGENCY_OFF,
                                                requester=0))
        assert r.success
        assert spin_until(ex, lambda: enables[-1].emergency_off, 1.0)
        assert not enables[-1].az_enabled and not enables[-1].el_enabled
    finally:
        ex.shutdown()
        for n in (sup, servo, probe):
            n.destroy_node()


def test_the_design_notes_are_one_concise_warning(ros_context):
    # finding (issue 11): every start printed several design WARNs (M 1.44, el unstable with
    # one gear train unloaded) that belong in the design report
    from vla_servo.servo_node import ServoNode

    servo = ServoNode(axis='el', context=ros_context)
    try:
        said = []

        class Logger:
            def warning(self, text, **kw):
                said.append(('warn', text))

            def debug(self, text, **kw):
                said.append(('debug', text))
        servo.get_logger = Logger
        servo._check(servo.params)
        warns = [text for level, text in said if level == 'warn']
        assert len(warns) == 1 and '\n' not in warns[0]
        assert warns[0].endswith('(margins: python -m vla_servo.design)')
        assert 'one train' in warns[0] or 'unloaded' in warns[0]
        assert len(warns[0]) < 600
        assert any(level == 'debug' and 'PM' in text for level, text in said)
    finally:
        servo.destroy_node()


@contextlib.contextmanager
def _probe_beside(node, context):
    """Yield (probe node, executor) with ``node`` and the probe on one executor; destroy
    both after."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    probe = Node('probe', context=context)
    ex = SingleThreadedExecutor(context=context)
    for n in (node, probe):
        ex.add_node(n)
    try:
        yield probe, ex
    finally:
        ex.shutdown()
        for n in (node, probe):
            n.destroy_node()


def test_the_supervisor_takes_the_heartbeat_of_its_central_computer_only(ros_context):
    """Review finding: any node's beats kept the contact (a second array controller on the
    domain, started for a test, kept antennas in contact whose own controller had died).
    Beats from another sender are ignored, saying so; the contact is lost after T2."""
    from rclpy.parameter import Parameter
    from std_msgs.msg import Header
    from vla_common.heartbeat import HEARTBEAT_QOS, HEARTBEAT_SENDER, HEARTBEAT_TOPIC
    from vla_interfaces.msg import AntennaStatus

    from vla_servo import qos
    from vla_servo.supervisor_node import SupervisorNode

    sup = SupervisorNode(context=ros_context, parameter_overrides=[
        Parameter('heartbeat_hold_s', value=0.5), Parameter('heartbeat_stow_s', value=1.0)])
    logs = []
    with _probe_beside(sup, ros_context) as (probe, ex):
        sup.get_logger().warning = lambda text, **kw: logs.append(text)
        status = []
        probe.create_subscription(AntennaStatus, 'antenna_status', status.append, qos.LATCHED)
        beat = probe.create_publisher(Header, HEARTBEAT_TOPIC, HEARTBEAT_QOS)

        def contact_while(sender):
            return lambda: (beat.publish(Header(frame_id=sender)), bool(status) and
                            status[-1].contact)[1]
        assert spin_until(ex, lambda: contact_while(HEARTBEAT_SENDER)() ==
                          AntennaStatus.CONTACT_OK, 5.0)
        assert spin_until(ex, lambda: contact_while('/array_controller_test')() ==
                          AntennaStatus.CONTACT_LOST, 5.0)
        assert any("'/array_controller_test' ignored" in t for t in logs)


def test_a_step_of_the_system_clock_is_no_elapsed_time_for_the_supervisor(ros_context):
    """The contact watch (T1 1 s, T2 2 s here) across steps of the node's ROS clock (what a
    step of the system clock is to it: set here through rclpy's time override): 120 s
    forward is no lost contact, and after 120 s back the contact is lost after T2 of real
    time, not 120 s later."""
    import time

    from rclpy.parameter import Parameter
    from std_msgs.msg import Header
    from vla_common.heartbeat import HEARTBEAT_QOS, HEARTBEAT_SENDER, HEARTBEAT_TOPIC
    from vla_interfaces.msg import Anemometer, AntennaStatus

    from vla_servo import qos
    from vla_servo.supervisor_node import SupervisorNode

    BEAT = Header(frame_id=HEARTBEAT_SENDER)

    sup = SupervisorNode(context=ros_context, parameter_overrides=[
        Parameter('heartbeat_hold_s', value=1.0), Parameter('heartbeat_stow_s', value=2.0)])
    with _probe_beside(sup, ros_context) as (probe, ex):
        status = []
        probe.create_subscription(AntennaStatus, 'antenna_status', status.append, qos.LATCHED)
        beat = probe.create_publisher(Header, HEARTBEAT_TOPIC, HEARTBEAT_QOS)
        wind = probe.create_publisher(Anemometer, 'anemometer', qos.STATUS)
        assert spin_until(ex, lambda: (beat.publish(BEAT), bool(status) and
                                       status[-1].contact == AntennaStatus.CONTACT_OK)[1], 5.0)

        beat.publish(BEAT)
        t_beat = time.monotonic()
        spin_until(ex, lambda: False, 0.2)
        step_ros_clock(sup, 120.0)
        wind.publish(Anemometer(mean_speed_m_s=1.0, gust_speed_m_s=2.0))   # an update
        spin_until(ex, lambda: False, 0.5)
        assert status[-1].contact == AntennaStatus.CONTACT_OK
        assert status[-1].heartbeat_age_s < 1.0

        step_ros_clock(sup, -240.0)            # 120 s behind where it was
        assert spin_until(ex, lambda: status[-1].contact == AntennaStatus.CONTACT_LOST, 5.0)
        assert 1.9 < time.monotonic() - t_beat < 3.0    # T2 after the last heartbeat


def test_a_step_of_the_system_clock_is_no_silence_of_the_supervisor_to_a_servo(ros_context):
    """The el servo in local rate, its supervisor last heard now (antenna_status_timeout_s
    1.5 s), its ROS clock stepped 120 s forward (through rclpy's time override): it stays
    operating; stepped back 120 s, it finds the silent supervisor 1.5 s after its last
    antenna_status, not 120 s later."""
    import time

    from rclpy.parameter import Parameter
    from vla_interfaces.msg import AntennaStatus, AxisSensors, AxisStatus

    from vla_servo import qos
    from vla_servo.servo_node import ServoNode

    servo = ServoNode(axis='el', context=ros_context, parameter_overrides=[
        Parameter('antenna_status_timeout_s', value=1.5)])
    with _probe_beside(servo, ros_context) as (probe, ex):
        status = []
        probe.create_subscription(AxisStatus, 'el/servo_status', status.append, qos.STATUS)
        mode_pub = probe.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
        sensors = probe.create_publisher(AxisSensors, 'el/sensors', qos.SENSORS)

        def sample():
            m = AxisSensors(axis=1, encoder_angle_rad=math.radians(45.0),
                            drive_power_on=True)
            m.header.stamp = probe.get_clock().now().to_msg()
            sensors.publish(m)
        probe.create_timer(0.02, sample)

        def heard():
            mode_pub.publish(AntennaStatus(az_mode=AxisStatus.MODE_STANDBY,
                                           el_mode=AxisStatus.MODE_LOCAL_RATE))
            return time.monotonic()
        t_heard = heard()
        assert spin_until(ex, lambda: status and status[-1].mode == AxisStatus.MODE_LOCAL_RATE,
                          5.0)

        t_heard = heard()
        spin_until(ex, lambda: False, 0.2)          # taken before the step
        step_ros_clock(servo, 120.0)
        spin_until(ex, lambda: False, 0.5)
        assert status[-1].mode == AxisStatus.MODE_LOCAL_RATE

        t_heard = heard()
        spin_until(ex, lambda: False, 0.2)
        step_ros_clock(servo, -240.0)
        assert spin_until(ex, lambda: status[-1].mode == AxisStatus.MODE_PRE_STANDBY, 5.0)
        assert 1.4 < time.monotonic() - t_heard < 2.5


def test_in_sim_time_the_start_up_hold_runs_from_the_first_clock(ros_context):
    """Built before the first /clock (its time 0), the supervisor's 2 s start-up hold was
    over at the first sample near 1e3 s of sim time (review finding): it runs from the
    first clock instead."""
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    from vla_servo import modes as md
    from vla_servo.supervisor_node import SupervisorNode

    sup = SupervisorNode(context=ros_context, parameter_overrides=[
        Parameter('use_sim_time', value=True)])
    with _probe_beside(sup, ros_context) as (probe, ex):
        pub = probe.create_publisher(Clock, '/clock', 10)
        first = Clock()
        first.clock.sec = 1000
        assert spin_until(ex, lambda: (pub.publish(first), sup._now() > 0.0)[1], 5.0)
        m, quiet = sup.machine, {'az': 0, 'el': 0}
        alive = {'az': True, 'el': True}
        m.update(1001.9, quiet, servo_ok=alive)
        assert m.mode('az') == md.MODE_PRE_STANDBY          # still in its hold
        m.update(1002.1, quiet, servo_ok=alive)
        assert m.mode('az') == md.MODE_STANDBY
