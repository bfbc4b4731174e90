"""ROS test of the ephemeris node: a source in, an accepted status and commands out; a bad
source is rejected and the command stream goes on unchanged."""

import logging
import math
import time

import pytest
import rclpy
from conftest import spin_until, step_ros_clock
from rclpy.executors import SingleThreadedExecutor
from vla_interfaces.msg import AntennaStatus, AxisStatus, PointingCommand, Source, SourceStatus
from vla_interfaces.srv import SetSource

from vla_ephemeris import qos
from vla_ephemeris.ephemeris_node import EphemerisNode


@pytest.fixture
def ephemeris_and_peer(ros_context):
    """The ephemeris node and a peer node on one executor, destroyed after the test."""
    node = EphemerisNode(context=ros_context)
    peer = rclpy.create_node('ephemeris_test_peer', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    ex.add_node(peer)
    yield node, peer, ex
    ex.shutdown()
    peer.destroy_node()
    node.destroy_node()


def source_publisher_at_rest(node, peer, ex):
    """A ``source`` publisher of ``peer``, once the supervisor's read-back (at rest at
    (0.1, 0.7) rad, sensed now) has reached the ephemeris ``node``."""
    src_pub = peer.create_publisher(Source, 'source', qos.COMMAND)
    status_pub = peer.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
    assert spin_until(ex, lambda: src_pub.get_subscription_count() > 0
                      and status_pub.get_subscription_count() > 0, 5.0)
    status_pub.publish(AntennaStatus(
        position_stamp=node.get_clock().now().to_msg(), az_position_rad=0.1,
        el_position_rad=0.7, az_rate_rad_s=0.0, el_rate_rad_s=0.0))
    assert spin_until(ex, lambda: node._sensed is not None, 5.0)
    return src_pub


def slewing_to_3c286_in_standby(node, peer, ex):
    """Give ``node`` 3C286 with the antenna at rest in standby; return the lists that
    collect its pointing commands and source statuses, once it accepted the source."""
    commands, statuses = [], []
    peer.create_subscription(PointingCommand, 'pointing_command', commands.append,
                             qos.COMMAND)
    peer.create_subscription(SourceStatus, 'source_status', statuses.append, qos.LATCHED)
    src_pub = source_publisher_at_rest(node, peer, ex)
    src_pub.publish(Source(name='3C286', frame=Source.FRAME_HADEC, ha_rad=-0.5,
                           dec_rad=0.53))
    assert spin_until(ex, lambda: any(s.name == '3C286' and s.accepted for s in statuses),
                      10.0)
    return commands, statuses


def test_node_accepts_rejects_and_streams(ephemeris_and_peer, caplog):
    from rcl_interfaces.msg import Log
    caplog.set_level(logging.DEBUG)
    node, peer, ex = ephemeris_and_peer
    statuses, commands, rejected, logs = [], [], [], []
    peer.create_subscription(Log, '/rosout', logs.append, 100)
    peer.create_subscription(SourceStatus, 'source_status', statuses.append, qos.LATCHED)
    peer.create_subscription(SourceStatus, 'source_rejected', rejected.append, qos.COMMAND)
    peer.create_subscription(PointingCommand, 'pointing_command', commands.append,
                             qos.COMMAND)
    # a latched status from the start: idle, before any source
    assert spin_until(ex, lambda: statuses, 5.0)
    assert statuses[0].state == SourceStatus.STATE_IDLE and statuses[0].name == ''
    src_pub = source_publisher_at_rest(node, peer, ex)
    client = peer.create_client(SetSource, 'set_source')

    good = Source(name='3C286', frame=Source.FRAME_HADEC, ha_rad=-0.5, dec_rad=0.53)
    src_pub.publish(good)
    assert spin_until(ex, lambda: any(s.name == '3C286' and s.accepted for s in statuses),
                      5.0)
    assert spin_until(ex, lambda: len(commands) >= 3, 5.0)
    last = commands[-1]
    assert last.source_name == '3C286'
    assert len(last.lookahead) == 5
    stamps = [s.stamp.sec + 1e-9 * s.stamp.nanosec for s in last.lookahead]
    assert stamps == sorted(stamps)
    # Slewing from the encoder position (0.1, 0.7) rad, at most v_max away by now.
    assert abs(last.current.el_rad - 0.7) < 0.1

    n_before = len(commands)
    bad = Source(name='bogus', frame=Source.FRAME_HADEC, dec_rad=2.0)
    src_pub.publish(bad)
    assert spin_until(ex, lambda: any(s.name == 'bogus' for s in rejected), 5.0)
    rej = [s for s in rejected if s.name == 'bogus'][-1]
    assert not rej.accepted and 'dec' in rej.reason
    assert spin_until(ex, lambda: len(commands) >= n_before + 3, 5.0)
    assert all(c.source_name == '3C286' for c in commands[n_before:])
    # the rejection is told once, on /rosout through the node's logger; the core logs
    # nothing of its own (it used Python logging: printed twice, never on /rosout)
    assert spin_until(ex, lambda: any("'bogus' rejected" in m.msg for m in logs), 5.0)
    assert sum("'bogus' rejected" in m.msg for m in logs) == 1
    assert not [r for r in caplog.records if r.name.startswith('vla_ephemeris')]
    # the latched status still describes the track in force, for a late joiner too
    assert all(s.name == '3C286' and s.accepted for s in statuses[1:])
    late = []
    peer.create_subscription(SourceStatus, 'source_status', late.append, qos.LATCHED)
    assert spin_until(ex, lambda: late, 5.0)
    assert late[-1].name == '3C286' and late[-1].accepted

    # The service answers inline with the same status.
    assert client.wait_for_service(timeout_sec=5.0)
    fut = client.call_async(SetSource.Request(source=Source(
        name='nan', frame=Source.FRAME_RADEC_J2000, ra_rad=math.nan, dec_rad=0.1)))
    assert spin_until(ex, fut.done, 5.0)
    res = fut.result()
    assert not res.success and 'finite' in res.message
    assert res.status.name == 'nan' and not res.status.accepted
    fut = client.call_async(SetSource.Request(source=Source(
        name='frame9', frame=9)))
    assert spin_until(ex, fut.done, 5.0)
    assert not fut.result().success and 'frame' in fut.result().message
    assert node.tracker.source_name == '3C286'


def test_a_burst_of_sources_never_stalls_the_pointing_stream(ephemeris_and_peer):
    # review finding: 100 sources in 5 ms stalled the stream for 0.545 s (planning ran in
    # the callback), past the servos' 0.5 s stale timeout
    node, peer, ex = ephemeris_and_peer
    arrivals = []
    peer.create_subscription(PointingCommand, 'pointing_command',
                             lambda m: arrivals.append((time.monotonic(), m)),
                             qos.COMMAND)
    src_pub = source_publisher_at_rest(node, peer, ex)
    src_pub.publish(Source(name='first', frame=Source.FRAME_HADEC, ha_rad=-0.5,
                           dec_rad=0.53))
    assert spin_until(ex, lambda: arrivals and arrivals[-1][1].source_name == 'first',
                      10.0)
    # 100 sources as the subscription delivers them (its depth-10 queue would keep
    # only 10): each callback returns at once, the worker plans the newest
    t_burst = time.monotonic()
    for k in range(100):
        # RA/Dec sources on the far side of the wrap: astrometry and an unwind to plan
        node._on_source(Source(name=f'burst{k}', frame=Source.FRAME_RADEC_J2000,
                               ra_rad=(1.0 + 0.05 * k) % (2 * math.pi),
                               dec_rad=0.2 + 0.005 * k))
    # (not planning 100 sources, about 3 s here; the worker holds the GIL between
    # Python's 5 ms switches, so each call may wait that long)
    assert time.monotonic() - t_burst < 1.0
    t_after = time.monotonic()       # the executor spins again: the worker plans now
    assert spin_until(ex, lambda: arrivals[-1][1].source_name == 'burst99', 20.0)
    spin_until(ex, lambda: False, 0.5)
    during = [t for t, _ in arrivals if t >= t_after]
    gaps = [b - a for a, b in zip(during, during[1:])]
    assert max(gaps) < 0.25, max(gaps)             # 20 Hz, never near the 0.5 s stale
    assert node.tracker.source_name == 'burst99'   # the newest one is tracked


def test_parameter_changes_are_validated(ros_context):
    node = EphemerisNode(context=ros_context)
    try:
        from rclpy.parameter import Parameter
        res = node.set_parameters([Parameter('keyhole_fraction', value=0.8)])
        assert res[0].successful
        assert node.tracker.params.keyhole_fraction == pytest.approx(0.8)
        res = node.set_parameters([Parameter('site_lat_deg', value=10.0)])
        assert not res[0].successful                       # read-only
        # the mount's travel, rates and margin are read-only (review finding: a wider one
        # was taken at run time, planning past what the servos take)
        for name, value in (('az_max_rad', 1.0), ('el_min_rad', 0.0), ('az_v_max_rad_s', 1.0),
                            ('el_a_max_rad_s2', 1.0), ('limit_margin_rad', 0.0)):
            res = node.set_parameters([Parameter(name, value=value)])
            assert not res[0].successful and 'read-only' in res[0].reason, res[0].reason
        assert node.tracker.params.el_min_rad == pytest.approx(math.radians(5.0))
        # the horizon mask: pairs at increasing azimuth, else refused with the reason
        res = node.set_parameters([Parameter('horizon_mask_deg', value=[90.0, 20.0, 10.0])])
        assert not res[0].successful and 'pairs' in res[0].reason
        res = node.set_parameters([Parameter('horizon_mask_deg', value=[90.0, 20.0, 270.0,
                                                                        10.0])])
        assert res[0].successful
        assert node.tracker.params.horizon_mask.elevation(math.pi / 2) == pytest.approx(
            math.radians(20.0))
    finally:
        node.destroy_node()


def test_params_file_matches_the_node_and_the_spec():
    # Every key of the params file is a declared parameter, and its values give the
    # spec's limits (spec 3.2.1.4, 3.2.1.6, 3.2.7.1, converted by hand here).
    from pathlib import Path

    import yaml

    from vla_ephemeris.ephemeris_node import _FLOAT_PARAMS, tracker_params_from
    path = Path(__file__).resolve().parents[1] / 'src/vla_bringup/config/ephemeris.yaml'
    values = yaml.safe_load(path.read_text())['/**/ephemeris']['ros__parameters']
    declared = set(_FLOAT_PARAMS) | {'lookahead_n', 'allow_over_the_top', 'allow_unwind',
                                     'pointing_model_file', 'horizon_mask_deg'}
    assert set(values) <= declared
    p = tracker_params_from(values)
    assert p.az_v_max_rad_s == pytest.approx(20.0 / 60.0 * math.pi / 180.0, rel=1e-12)
    assert p.az_a_max_rad_s2 == pytest.approx(15.0 / 3600.0 * math.pi / 180.0, rel=1e-12)
    assert (p.az_min_rad, p.az_max_rad) == pytest.approx((-1.5 * math.pi, 1.5 * math.pi))
    assert (p.el_min_rad, p.el_max_rad) == pytest.approx((math.radians(5), math.radians(125)))
    assert p.site_lat_rad == pytest.approx(math.radians(34.0784))


def test_the_pointing_model_file_loads_at_run_time_and_a_bad_one_changes_nothing(
        ephemeris_and_peer, tmp_path):
    import yaml
    from rclpy.parameter import Parameter
    from std_srvs.srv import Trigger
    good = tmp_path / 'model.yaml'
    good.write_text(yaml.safe_dump({'version': 'fit A', 'terms_arcsec': {'IA': 12.0}}))
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump({'version': 'fit B', 'terms_arcsec': {'QQ': 1.0}}))
    node, peer, ex = ephemeris_and_peer
    statuses = []
    peer.create_subscription(SourceStatus, 'source_status', statuses.append, qos.LATCHED)
    res = node.set_parameters([Parameter('pointing_model_file', value=str(good))])
    assert res[0].successful
    assert node.tracker.pointing_model.terms_rad['IA'] == pytest.approx(
        12.0 * math.pi / 180.0 / 3600.0)
    assert spin_until(ex, lambda: any(s.pointing_model == 'fit A' for s in statuses), 5.0)
    last = [s for s in statuses if s.pointing_model == 'fit A'][-1]
    assert list(last.pointing_terms) == ['IA'] and len(last.pointing_terms_rad) == 1
    for path, words in ((bad, 'QQ'), (tmp_path / 'missing.yaml', 'missing')):
        res = node.set_parameters([Parameter('pointing_model_file', value=str(path))])
        assert not res[0].successful and words in res[0].reason
        assert node.tracker.pointing_model.version == 'fit A'
    # the file edited in place: the service reloads it
    good.write_text(yaml.safe_dump({'version': 'fit C', 'terms_arcsec': {'TF': -5.0}}))
    client = peer.create_client(Trigger, 'reload_pointing_model')
    assert client.wait_for_service(timeout_sec=5.0)
    fut = client.call_async(Trigger.Request())
    assert spin_until(ex, fut.done, 5.0)
    assert fut.result().success and 'fit C' in fut.result().message
    assert node.tracker.pointing_model.version == 'fit C'
    good.write_text('version: [unclosed')
    fut = client.call_async(Trigger.Request())
    assert spin_until(ex, fut.done, 5.0)
    assert not fut.result().success and 'unchanged' in fut.result().message
    assert node.tracker.pointing_model.version == 'fit C'


def test_a_source_beside_the_sun_is_refused_once_the_radius_is_set(ephemeris_and_peer):
    # issue 12 done-means: "a source 5 deg from the Sun refused with its reason"; the radius
    # is a run-time parameter (0, off, by default: the VLA observes the Sun)
    import erfa
    from rclpy.parameter import Parameter
    from vla_ephemeris.astrometry import Site
    from vla_ephemeris.sun import sun_azel
    node, peer, ex = ephemeris_and_peer
    source_publisher_at_rest(node, peer, ex)
    assert node.set_parameters([Parameter('sun_avoidance_deg', value=10.0)])[0].successful
    assert not node.set_parameters([Parameter('sun_avoidance_deg', value=-1.0)])[0].successful
    client = peer.create_client(SetSource, 'set_source')
    assert client.wait_for_service(timeout_sec=5.0)
    az, el = sun_azel(time.time())
    ha, dec = erfa.ae2hd(az[0], el[0], Site().lat_rad)
    fut = client.call_async(SetSource.Request(source=Source(
        name='beside_the_sun', frame=Source.FRAME_HADEC, ha_rad=float(ha),
        dec_rad=float(dec) + math.radians(5.0))))
    assert spin_until(ex, fut.done, 10.0)
    res = fut.result()
    assert not res.success
    assert 'the source is 5.0 deg from the Sun (sun_avoidance_deg 10)' in res.message
    assert node.tracker.source_name == ''


def test_an_axis_switched_to_remote_position_restarts_the_slew_where_it_stands(
        ephemeris_and_peer, monkeypatch):
    # CI (the demo's test): the source came in standby, remote position later; the slew
    # planned at the source ran on without the antenna, which was still 432 arcsec behind
    # it 10 s after the planned acquisition (here, 1.6 s late under load: 640 arcsec at
    # the planned acquisition)
    from vla_ephemeris import ephemeris_node
    # the re-plan sets out 5 s ahead: room for a slow machine before it moves
    monkeypatch.setattr(ephemeris_node, 'RESTART_LATENCY_MIN_S', 5.0)
    node, peer, ex = ephemeris_and_peer
    commands, statuses = slewing_to_3c286_in_standby(node, peer, ex)
    wait_s = 3.0
    spin_until(ex, lambda: False, wait_s)
    # the planned slew has left the standing antenna: rate A t, A = 15 deg/min^2
    accel = node.tracker.params.el_a_max_rad_s2
    ahead = commands[-1].current
    assert math.hypot(ahead.az_rate_rad_s, ahead.el_rate_rad_s) > 0.6 * accel * wait_s
    n_status = len(statuses)
    status_pub = peer.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
    remote = AxisStatus.MODE_REMOTE_POSITION
    status_pub.publish(AntennaStatus(
        az_mode=remote, el_mode=remote, position_stamp=node.get_clock().now().to_msg(),
        az_position_rad=0.1, el_position_rad=0.7, az_rate_rad_s=0.0, el_rate_rad_s=0.0))
    assert spin_until(ex, lambda: len(statuses) > n_status, 5.0)
    restarted = statuses[-1]
    assert restarted.name == '3C286' and restarted.accepted
    assert restarted.state == SourceStatus.STATE_SLEWING
    n = len(commands)
    assert spin_until(ex, lambda: len(commands) > n, 2.0)
    now = commands[-1].current
    # at rest where the antenna stands: the re-plan starts a moment ahead (by then it is
    # in force), so the axes set out on it instead of chasing it (seen: 224-855 arcsec
    # behind at the planned acquisition when it started at the switch)
    assert (now.az_rad, now.el_rad, now.az_rate_rad_s, now.el_rate_rad_s) == (
        0.1, 0.7, 0.0, 0.0)
    assert spin_until(ex, lambda: any(c.current.az_rate_rad_s != 0.0
                                      for c in commands[n:]), 15.0)     # then sets out
    # a status that does not change who follows re-plans nothing
    n_status = len(statuses)
    status_pub.publish(AntennaStatus(
        az_mode=remote, el_mode=remote, position_stamp=node.get_clock().now().to_msg(),
        az_position_rad=now.az_rad, el_position_rad=now.el_rad))
    spin_until(ex, lambda: False, 1.0)
    assert len(statuses) == n_status


def test_on_source_is_measured_from_the_read_back_not_planned(ephemeris_and_peer):
    # a fixed position where the antenna stands: the plan holds it at once (STOPPED);
    # on_source waits for both axes following and both encoders within the tolerance
    node, peer, ex = ephemeris_and_peer
    statuses = []
    peer.create_subscription(SourceStatus, 'source_status', statuses.append, qos.LATCHED)
    src_pub = source_publisher_at_rest(node, peer, ex)
    src_pub.publish(Source(name='park', frame=Source.FRAME_AZEL, az_rad=0.1, el_rad=0.7))
    assert spin_until(ex, lambda: any(s.name == 'park' and s.accepted for s in statuses),
                      10.0)
    assert spin_until(ex, lambda: statuses[-1].state == SourceStatus.STATE_STOPPED, 5.0)
    assert not statuses[-1].on_source          # standby: planned there, not following
    status_pub = peer.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
    remote = AxisStatus.MODE_REMOTE_POSITION
    tol = node.tracker.params.on_source_tolerance_rad
    cmd = node.tracker.command(node._now_s())      # (0.1, 0.7): the fixed position

    def read_back(d_el_rad, mode=remote):
        n = len(statuses)
        status_pub.publish(AntennaStatus(
            az_mode=mode, el_mode=mode, position_stamp=node.get_clock().now().to_msg(),
            az_position_rad=cmd.az_rad, el_position_rad=cmd.el_rad + d_el_rad))
        spin_until(ex, lambda: len(statuses) > n, 2.0)
        return statuses[n:]

    # switched to remote position where it stands: re-planned there, judged next time
    assert not any(s.on_source for s in read_back(0.0))
    # (the re-plan holds from a moment ahead: slewing, then holding again)
    assert spin_until(ex, lambda: statuses[-1].state == SourceStatus.STATE_STOPPED, 5.0)
    assert [s.on_source for s in read_back(2.0 * tol)] == []     # off source: no change
    news = read_back(0.5 * tol)
    assert [s.on_source for s in news] == [True] and news[0].name == 'park'
    assert [s.on_source for s in read_back(0.9 * tol)] == []     # still on: no status
    assert [s.on_source for s in read_back(1.5 * tol)] == [False]
    assert [s.on_source for s in read_back(0.0)] == [True]
    # an axis leaving remote position takes the antenna off source
    assert [s.on_source for s in read_back(0.0, AxisStatus.MODE_STANDBY)] == [False]


def test_an_axis_switched_while_the_other_follows_leaves_the_other_on_its_plan(
        ephemeris_and_peer):
    # a re-plan that set out ahead would command the following axis to its start, at rest,
    # until then (review finding): with another axis following it starts now
    node, peer, ex = ephemeris_and_peer
    commands, statuses = slewing_to_3c286_in_standby(node, peer, ex)
    status_pub = peer.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)
    remote, standby = AxisStatus.MODE_REMOTE_POSITION, AxisStatus.MODE_STANDBY
    status_pub.publish(AntennaStatus(
        az_mode=remote, el_mode=standby, position_stamp=node.get_clock().now().to_msg(),
        az_position_rad=0.1, el_position_rad=0.7))
    # az held, then set out on its re-plan
    assert spin_until(ex, lambda: len(commands) > 2
                      and abs(commands[-1].current.az_rate_rad_s) > 1e-5, 15.0)
    n = len(commands)
    az_now = commands[-1].current.az_rad
    status_pub.publish(AntennaStatus(
        az_mode=remote, el_mode=remote, position_stamp=node.get_clock().now().to_msg(),
        az_position_rad=az_now, el_position_rad=0.7))
    n_status = len(statuses)
    assert spin_until(ex, lambda: len(statuses) > n_status, 5.0)
    assert spin_until(ex, lambda: len(commands) > n + 20, 5.0)
    az = [(c.current.az_rad, c.current.az_rate_rad_s) for c in commands[n - 1:]]
    # az keeps moving, continuously: never held at rest, no step beyond its rate
    assert all(abs(w) > 1e-5 for _, w in az)
    a_max = node.tracker.params.az_a_max_rad_s2
    for (x0, w0), (x1, w1) in zip(az, az[1:]):
        assert abs(w1 - w0) < a_max * 0.2 + 1e-9


def test_the_pointing_stream_goes_on_across_a_step_of_the_system_clock(ephemeris_and_peer):
    """The node's ROS clock stepped back 120 s (through rclpy's time override; there it
    also stands still): the 20 Hz stream goes on, each command stamped at the ROS time
    now. On the ROS clock the timer stalled for the step's length (the servos then hold,
    their command stale)."""
    node, peer, ex = ephemeris_and_peer
    commands, _ = slewing_to_3c286_in_standby(node, peer, ex)
    assert spin_until(ex, lambda: len(commands) >= 3, 5.0)
    back = step_ros_clock(node, -120.0)
    n = len(commands)
    spin_until(ex, lambda: False, 0.5)
    after = commands[n + 1:]          # (one may have been on its way before the step)
    assert len(after) >= 6
    assert all(abs(c.header.stamp.sec * 1_000_000_000 + c.header.stamp.nanosec - back)
               < 1000 for c in after)


def test_in_sim_time_the_first_status_is_stamped_at_the_first_clock(ros_context):
    # review finding: the idle status published at start, before the first /clock, was
    # stamped 0 in a sim-time bag
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    node = EphemerisNode(context=ros_context,
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
    peer = rclpy.create_node('ephemeris_test_peer', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    ex.add_node(peer)
    try:
        statuses = []
        peer.create_subscription(SourceStatus, 'source_status', statuses.append, qos.LATCHED)
        clock = peer.create_publisher(Clock, '/clock', 10)
        spin_until(ex, lambda: False, 0.5)
        assert statuses == []                        # no clock yet: nothing stamped 0
        t = 1_800_000_000

        def tick():
            msg = Clock()
            msg.clock.sec = t
            clock.publish(msg)
            return bool(statuses)
        assert spin_until(ex, tick, 5.0)
        assert statuses[0].header.stamp.sec == t and statuses[0].state == SourceStatus.STATE_IDLE
    finally:
        ex.shutdown()
        peer.destroy_node()
        node.destroy_node()
