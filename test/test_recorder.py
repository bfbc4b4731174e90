"""Tests of the recorder core and node: round trip through an independent MCAP reader.

Messages are serialized with rclpy (the ROS type support, not rosbags), written by the
recorder, and read back with the ``mcap`` library's ``mcap_ros2`` decoder, which parses
the message definitions stored in the bag: every field must come back intact.
"""

import contextlib
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from vla_bringup import recorder as core

TOP = pathlib.Path(__file__).resolve().parents[1]


def read_mcap(bag_dir):
    """All messages of the bag's .mcap file: list of (topic, schema name, decoded)."""
    files = sorted(pathlib.Path(bag_dir).glob('*.mcap'))
    assert len(files) == 1, files
    with open(files[0], 'rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        return [(ch.topic, sc.name, dec)
                for sc, ch, _msg, dec in reader.iter_decoded_messages()]


def mcap_schemas(bag_dir):
    """{schema name: (encoding, text)} of the bag's .mcap file."""
    path = sorted(pathlib.Path(bag_dir).glob('*.mcap'))[0]
    with open(path, 'rb') as fh:
        summary = make_reader(fh).get_summary()
    return {s.name: (s.encoding, s.data.decode()) for s in summary.schemas.values()}


# ------------------------------------------------------------------ pure core


@pytest.mark.parametrize('include,expected', [
    ([], {'/a', '/ns/b'}),
    (['/ns/b'], {'/ns/b'}),
    (['/rosout'], set()),
], ids=['all', 'listed', 'excluded-even-if-listed'])
def test_select_topics(include, expected):
    discovered = [('/a', ['std_msgs/msg/String']), ('/ns/b', ['vla_interfaces/msg/AxisStatus']),
                  ('/rosout', ['rcl_interfaces/msg/Log'])]
    chosen, warnings = core.select_topics(discovered, include)
    assert set(chosen) == expected
    assert warnings == []


def test_select_topics_warns_on_several_types():
    chosen, warnings = core.select_topics([('/x', ['a/msg/A', 'b/msg/B'])], [])
    assert chosen == {'/x': 'a/msg/A'}
    assert len(warnings) == 1 and '/x' in warnings[0]


@pytest.mark.parametrize('offered,expected', [
    ([(1, 2), (1, 2)], (True, False)),
    ([(1, 1)], (True, True)),
    ([(1, 1), (1, 2)], (True, False)),
    ([(2, 2), (1, 2)], (False, False)),
    ([], (True, False)),
], ids=['reliable-volatile', 'latched', 'mixed-durability', 'one-best-effort', 'none'])
def test_subscription_qos(offered, expected):
    assert core.subscription_qos(offered) == expected


def test_refuses_to_overwrite(tmp_path):
    store = core.make_typestore()
    existing_dir = tmp_path / 'bag'
    existing_dir.mkdir()
    (existing_dir / 'keep.txt').write_text('precious')
    with pytest.raises(core.BagExistsError, match='refusing to overwrite'):
        core.BagRecorder(existing_dir, store)
    assert (existing_dir / 'keep.txt').read_text() == 'precious'
    existing_file = tmp_path / 'file'
    existing_file.write_text('x')
    with pytest.raises(core.BagExistsError):
        core.BagRecorder(existing_file, store)
    with pytest.raises(ValueError, match='storage'):
        core.BagRecorder(tmp_path / 'new', store, storage='rosbag1')


def test_unknown_type_is_refused_with_reason(tmp_path):
    bag = core.BagRecorder(tmp_path / 'bag', core.make_typestore())
    assert 'no message definition' in bag.add_topic('/x', 'nosuch_msgs/msg/Thing')
    assert 'not a ROS 2 message type' in bag.add_topic('/y', 'garbage')
    bag.close()


def test_type_hash_matches_the_ros_build():
    """rosbags' RIHS01 of our .msg text equals the hash rosidl generated at build time."""
    store = core.make_typestore()
    share = TOP / 'install' / 'vla_interfaces' / 'share' / 'vla_interfaces' / 'msg'
    if not share.is_dir():
        pytest.fail('vla_interfaces is not built (install/ missing)')
    for name in ('AxisStatus', 'PointingCommand', 'PlantTruth'):
        desc = json.loads((share / f'{name}.json').read_text())
        want = [h['hash_string'] for h in desc['type_hashes']
                if h['type_name'] == f'vla_interfaces/msg/{name}'][0]
        assert store.hash_rihs01(f'vla_interfaces/msg/{name}') == want


def _sample_messages():
    from builtin_interfaces.msg import Time
    from sensor_msgs.msg import JointState
    from vla_interfaces.msg import AxisStatus, PointingCommand, PointingSample

    st = AxisStatus(axis=1, mode=AxisStatus.MODE_REMOTE_POSITION, interlocks=5,
                    command_rad=0.5, position_rad=0.4999, error_rad=1e-4,
                    motor_current_a=[1.5, -2.25], current_limited=True,
                    gree_minus_encoder_rad=float('nan'))
    st.header.stamp = Time(sec=12, nanosec=345)
    st.header.frame_id = 'el'
    pc = PointingCommand(source_name='3C 286')
    pc.current = PointingSample(stamp=Time(sec=7, nanosec=8), az_rad=-4.0, el_rad=1.0,
                                az_rate_rad_s=1e-4, el_rate_rad_s=-2e-5)
    pc.lookahead = [PointingSample(az_rad=float(i), el_rad=0.1 * i) for i in range(3)]
    # effort non-empty: rclpy/Fast-CDR pads an empty trailing float64[] with 4 bytes,
    # which rosbags' deserializer rejects (it tolerates at most 3)
    js = JointState(name=['az', 'el'], position=[0.1, 0.2], velocity=[0.0, 1.0],
                    effort=[0.5, 0.25])
    return [('/ea01/el/servo_status', 'vla_interfaces/msg/AxisStatus', st),
            ('/ea01/pointing_command', 'vla_interfaces/msg/PointingCommand', pc),
            ('/ea01/joint_states', 'sensor_msgs/msg/JointState', js)]


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_round_trip_every_field(tmp_path, storage):
    from rclpy.serialization import serialize_message
    from rosbags.highlevel import AnyReader

    msgs = _sample_messages()
    bag = core.BagRecorder(tmp_path / 'bag', core.make_typestore(), storage=storage)
    for topic, typ, _ in msgs:
        assert bag.add_topic(topic, typ) is None
    for k in range(5):
        for topic, _, m in msgs:
            bag.write(topic, 1_000_000_000 + k, serialize_message(m))
    bag.close()
    with AnyReader([tmp_path / 'bag'], default_typestore=core.make_typestore()) as reader:
        got = [(c.topic, reader.deserialize(raw, c.msgtype))
               for c, _, raw in reader.messages()]
    assert len(got) == 15
    if storage == 'mcap':
        decoded = read_mcap(tmp_path / 'bag')
        assert len(decoded) == 15
        schemas = mcap_schemas(tmp_path / 'bag')
        assert schemas['vla_interfaces/msg/AxisStatus'][0] == 'ros2msg'
        assert 'MODE_REMOTE_POSITION' in schemas['vla_interfaces/msg/AxisStatus'][1]
        by_topic = {}
        for topic, _, d in decoded:
            by_topic.setdefault(topic, []).append(d)
        st = by_topic['/ea01/el/servo_status'][0]
        assert (st.axis, st.mode, st.interlocks) == (1, 6, 5)
        assert (st.header.stamp.sec, st.header.stamp.nanosec, st.header.frame_id) == (
            12, 345, 'el')
        assert list(st.motor_current_a) == [1.5, -2.25]
        assert st.current_limited is True and st.error_rad == 1e-4
        assert st.gree_minus_encoder_rad != st.gree_minus_encoder_rad   # NaN survives
        pc = by_topic['/ea01/pointing_command'][0]
        assert pc.source_name == '3C 286'
        assert (pc.current.stamp.sec, pc.current.az_rad, pc.current.el_rate_rad_s) == (
            7, -4.0, -2e-5)
        assert [s.az_rad for s in pc.lookahead] == [0.0, 1.0, 2.0]
        js = by_topic['/ea01/joint_states'][0]
        assert list(js.name) == ['az', 'el'] and list(js.velocity) == [0.0, 1.0]
    # rosbags' own reader agrees on the custom type as well
    st2 = [m for t, m in got if t == '/ea01/el/servo_status'][0]
    assert st2.mode == 6 and list(st2.motor_current_a) == [1.5, -2.25]


# ------------------------------------------------------------------ ROS node


def test_node_records_across_a_publisher_restart(ros_context, tmp_path):
    from conftest import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from vla_interfaces.msg import AntennaStatus, AxisStatus

    from vla_bringup.recorder_node import RecorderNode

    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    executor = SingleThreadedExecutor(context=ros_context)
    nodes = []
    try:
        early = Node('supervisor', namespace='ea01', context=ros_context)
        nodes.append(early)
        early.create_publisher(AntennaStatus, 'antenna_status', latched).publish(
            AntennaStatus(message='latched before the recorder started'))
        rec = RecorderNode(context=ros_context, namespace='ea01', parameter_overrides=[
            Parameter('bag_path', value=str(tmp_path / 'bag')),
            Parameter('discovery_period_s', value=0.1)])
        nodes.append(rec)
        executor.add_node(early)
        executor.add_node(rec)
        sent = 0
        for life in range(2):        # the publishing node is destroyed and created again
            pub_node = Node('az_servo', namespace='ea01', context=ros_context)
            executor.add_node(pub_node)
            pub = pub_node.create_publisher(AxisStatus, 'az/servo_status', 100)
            assert spin_until(executor, lambda: pub.get_subscription_count() > 0, 10.0)
            for _ in range(20):
                pub.publish(AxisStatus(error_rad=float(sent)))
                sent += 1
                executor.spin_once(timeout_sec=0.005)
            topic = '/ea01/az/servo_status'
            assert spin_until(executor, lambda: rec.bag.topics[topic].count == sent, 10.0)
            executor.remove_node(pub_node)
            pub_node.destroy_node()
        assert spin_until(executor, lambda: '/ea01/antenna_status' in rec.bag.topics
                          and rec.bag.topics['/ea01/antenna_status'].count == 1, 10.0)
    finally:
        for n in nodes:
            n.destroy_node()       # RecorderNode.destroy_node closes the bag
    decoded = read_mcap(tmp_path / 'bag')
    errs = [d.error_rad for t, _, d in decoded if t == '/ea01/az/servo_status']
    assert errs == [float(i) for i in range(40)]
    latched_msgs = [d.message for t, _, d in decoded if t == '/ea01/antenna_status']
    assert latched_msgs == ['latched before the recorder started']


@pytest.mark.parametrize('take_period_s', [0.05, 0.0])
def test_a_later_publisher_with_a_looser_qos_is_recorded_each_message_once(
        ros_context, tmp_path, take_period_s):
    # review finding: the subscription made for a reliable, transient-local publisher
    # cannot match a best-effort or volatile one that joins later: none of its messages
    # were recorded, silently (ros2 bag warns and drops them)
    from conftest import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    from vla_bringup.recorder_node import RecorderNode

    executor = SingleThreadedExecutor(context=ros_context)
    nodes = []
    try:
        strict = Node('strict', context=ros_context)
        loose = Node('loose', context=ros_context)
        rec = RecorderNode(context=ros_context, parameter_overrides=[
            Parameter('bag_path', value=str(tmp_path / 'bag')),
            Parameter('take_period_s', value=take_period_s)])
        nodes += [strict, loose, rec]
        for n in nodes:
            executor.add_node(n)
        a = strict.create_publisher(String, '/mix', QoSProfile(
            depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        a.publish(String(data='a-first'))
        assert spin_until(executor, lambda: '/mix' in rec.bag.topics, 10.0)
        b = loose.create_publisher(String, '/mix', QoSProfile(
            depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        assert spin_until(executor, lambda: '/mix' in rec._second
                          and rec._second['/mix'].get_publisher_count() == 2, 10.0)
        for i in range(20):
            a.publish(String(data=f'a{i}'))
            b.publish(String(data=f'b{i}'))
            executor.spin_once(timeout_sec=0.01)
        assert spin_until(executor, lambda: rec.bag.topics['/mix'].count >= 41, 10.0)
        spin_until(executor, lambda: False, 0.3)
    finally:
        for n in nodes:
            n.destroy_node()
    got = [d.data for t, _, d in read_mcap(tmp_path / 'bag') if t == '/mix']
    assert sorted(got) == sorted(['a-first'] + [f'{x}{i}' for x in 'ab' for i in range(20)])


def test_a_message_is_known_for_the_window_after_it_was_first_taken():
    d = core.Deduplicator(window_ns=1000)
    assert d.first(b'x', 0) and not d.first(b'x', 500) and d.first(b'y', 600)
    assert d.first(b'x', 1001) and not d.first(b'y', 1500)   # x forgotten, y not yet


@contextlib.contextmanager
def recorder_process_and_publisher(ros_context, bag_dir):
    """A recorder subprocess recording into ``bag_dir`` and a KEEP_ALL AxisStatus publisher
    on az/servo_status it has subscribed to: yields (process, publisher)."""
    from conftest import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile
    from vla_interfaces.msg import AxisStatus

    proc = subprocess.Popen(
        [sys.executable, '-m', 'vla_bringup.recorder_node', '--ros-args',
         '-p', f'bag_path:={bag_dir}', '-p', 'discovery_period_s:=0.1'],
        env=dict(os.environ), stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    executor = SingleThreadedExecutor(context=ros_context)
    node = Node('az_servo', context=ros_context)
    executor.add_node(node)
    try:
        pub = node.create_publisher(AxisStatus, 'az/servo_status',
                                    QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1))
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0, 20.0), \
            'the recorder subprocess never subscribed'
        yield proc, pub
    finally:
        if proc.poll() is None:
            proc.kill()
        node.destroy_node()


def test_sigterm_flushes_every_message_sent(ros_context, tmp_path):
    """SIGTERM a recorder subprocess mid-stream: every message sent before is in the bag."""
    from vla_interfaces.msg import AxisStatus

    bag_dir = tmp_path / 'bag'
    with recorder_process_and_publisher(ros_context, bag_dir) as (proc, pub):
        sent_before_term = None
        for seq in range(400):
            if seq == 300:
                proc.send_signal(signal.SIGTERM)
                sent_before_term = seq
            pub.publish(AxisStatus(interlocks=seq))
            time.sleep(0.002)
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0, out.decode()
    seqs = [d.interlocks for t, _, d in read_mcap(bag_dir) if t == '/az/servo_status']
    assert set(range(sent_before_term)) <= set(seqs), (
        f'missing: {sorted(set(range(sent_before_term)) - set(seqs))[:10]}')
    assert seqs == sorted(seqs)
    assert (bag_dir / 'metadata.yaml').exists()


def test_cli_refuses_existing_bag(tmp_path):
    (tmp_path / 'bag').mkdir()
    res = subprocess.run([sys.executable, '-m', 'vla_bringup.recorder_node', '--ros-args',
                          '-p', f'bag_path:={tmp_path / "bag"}'], env=dict(os.environ),
                         capture_output=True, text=True, timeout=30)
    assert res.returncode == 2
    assert 'refusing to overwrite' in res.stderr
    assert list((tmp_path / 'bag').iterdir()) == []


def test_cli_refuses_a_bag_under_a_file_with_the_reason(tmp_path):
    (tmp_path / 'afile').write_text('')
    res = subprocess.run([sys.executable, '-m', 'vla_bringup.recorder_node', '--ros-args',
                          '-p', f'bag_path:={tmp_path / "afile" / "bag"}'],
                         env=dict(os.environ), capture_output=True, text=True, timeout=30)
    assert res.returncode == 2 and 'cannot create the bag' in res.stderr
    assert 'Traceback' not in res.stderr


def test_a_bag_that_cannot_be_written_stops_the_recording_saying_so(ros_context, tmp_path):
    # review finding: a full disk raised out of the take timer (a FATAL traceback), and
    # the close raised again; now the recording stops, the lost messages are counted, the
    # log says how to recover, and main exits 1
    import errno

    from rclpy.parameter import Parameter

    from vla_bringup.recorder_node import RecorderNode

    rec = RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('bag_path', value=str(tmp_path / 'bag'))])
    errors = []
    rec.get_logger().error = lambda text, **kw: errors.append(text)
    rec.bag.add_topic('/a', 'std_msgs/msg/String')
    written = []

    def full(topic, stamp, data):
        if len(written) >= 2:
            raise OSError(errno.ENOSPC, 'No space left on device')
        written.append(stamp)
    rec.bag.write = full
    for k in range(5):
        rec._write('/a', k, b'')
    assert written == [0, 1] and rec.lost_count == 3
    assert isinstance(rec.write_error, OSError)
    assert any('No space left on device' in e and 'reindex' in e for e in errors)
    rec.bag.close = lambda: (_ for _ in ()).throw(OSError(errno.ENOSPC, 'No space'))
    rec.destroy_node()                          # no exception out of it
    assert any('bag not closed' in e for e in errors)
    assert any('3 messages' in e for e in errors)


def test_node_records_only_the_listed_topics(ros_context, tmp_path):
    from conftest import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from vla_interfaces.msg import AxisStatus

    from vla_bringup.recorder_node import RecorderNode

    executor = SingleThreadedExecutor(context=ros_context)
    pub_node = Node('az_servo', namespace='ea02', context=ros_context)
    rec = None
    try:
        wanted = pub_node.create_publisher(AxisStatus, 'az/servo_status', 10)
        other = pub_node.create_publisher(AxisStatus, 'el/servo_status', 10)
        rec = RecorderNode(context=ros_context, namespace='ea02', parameter_overrides=[
            Parameter('bag_path', value=str(tmp_path / 'bag')),
            Parameter('topics', value=['az/servo_status']),      # relative: resolves in ns
            Parameter('discovery_period_s', value=0.1)])
        executor.add_node(pub_node)
        executor.add_node(rec)
        assert spin_until(executor, lambda: wanted.get_subscription_count() > 0, 10.0)
        for i in range(5):
            wanted.publish(AxisStatus(error_rad=float(i)))
            other.publish(AxisStatus(error_rad=-1.0))
        assert spin_until(executor, lambda: rec.bag.message_count == 5, 10.0)
        spin_until(executor, lambda: False, 0.3)       # give a stray message time to arrive
        assert other.get_subscription_count() == 0
    finally:
        pub_node.destroy_node()
        if rec is not None:
            rec.destroy_node()
    decoded = read_mcap(tmp_path / 'bag')
    assert {t for t, _, _ in decoded} == {'/ea02/az/servo_status'}
    assert [d.error_rad for _, _, d in decoded] == [0.0, 1.0, 2.0, 3.0, 4.0]


@pytest.mark.parametrize('take_period_s', [0.05, 0.0], ids=['batched', 'callback'])
def test_live_messages_are_stamped_at_their_receipt_in_order(ros_context, tmp_path,
                                                             take_period_s):
    # live, the recorder takes its subscriptions in batches and stamps each message with
    # the time DDS received it: log times between the publish and the take, in the order
    # they were sent across topics, as with a callback each
    from conftest import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from vla_interfaces.msg import AxisStatus

    from vla_bringup.recorder_node import RecorderNode

    executor = SingleThreadedExecutor(context=ros_context)
    pub_node = Node('servos', namespace='ea03', context=ros_context)
    rec = None
    sent = []
    try:
        pubs = [pub_node.create_publisher(AxisStatus, f'{a}/servo_status', 10)
                for a in ('az', 'el')]
        rec = RecorderNode(context=ros_context, namespace='ea03', parameter_overrides=[
            Parameter('bag_path', value=str(tmp_path / 'bag')),
            Parameter('discovery_period_s', value=0.1),
            Parameter('take_period_s', value=take_period_s)])
        assert (rec._reader is None) == (take_period_s == 0.0)
        executor.add_node(pub_node)
        executor.add_node(rec)
        assert spin_until(executor, lambda: all(p.get_subscription_count() for p in pubs),
                          10.0)
        for i in range(40):
            sent.append(time.time_ns())
            pubs[i % 2].publish(AxisStatus(interlocks=i))
            executor.spin_once(timeout_sec=0.003)
        assert spin_until(executor, lambda: rec.bag.message_count >= 40, 10.0)
        taken_by = time.time_ns()
    finally:
        pub_node.destroy_node()
        if rec is not None:
            rec.destroy_node()
    path = sorted((tmp_path / 'bag').glob('*.mcap'))[0]
    with open(path, 'rb') as fh:
        got = [(m.log_time, d.interlocks) for _, ch, m, d in make_reader(
            fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages(log_time_order=False)
            if ch.topic.endswith('servo_status')]
    if take_period_s:
        assert [i for _, i in got] == list(range(40))       # written in the order sent
    else:
        # a callback a message: across topics in the executor's order, which takes two
        # messages ready at once in its own order (CI: 30 before 29 under load); each
        # topic in the order sent, and the log times never step back in the file
        assert sorted(i for _, i in got) == list(range(40))
        for parity in (0, 1):
            mine = [i for _, i in got if i % 2 == parity]
            assert mine == sorted(mine)
        assert [t for t, _ in got] == sorted(t for t, _ in got)
    for (log_ns, i) in got:
        assert sent[i] <= log_ns <= taken_by


def test_a_sim_time_bag_is_on_the_sim_clock_from_its_first_message(ros_context, tmp_path):
    # finding: messages before the first /clock were stamped with the wall clock (2026)
    # and the rest with sim time (2023): a metadata duration of 3.09 years
    import yaml
    from builtin_interfaces.msg import Time
    from conftest import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from vla_interfaces.msg import AxisStatus

    from vla_bringup.recorder_node import RecorderNode

    executor = SingleThreadedExecutor(context=ros_context)
    peer = Node('sim_peer', namespace='ea05', context=ros_context)
    rec = RecorderNode(context=ros_context, namespace='ea05', parameter_overrides=[
        Parameter('bag_path', value=str(tmp_path / 'bag')),
        Parameter('topics', value=['az/servo_status']),
        Parameter('discovery_period_s', value=0.1), Parameter('use_sim_time', value=True)])
    executor.add_node(peer)
    executor.add_node(rec)
    t0_ns = 1_700_000_000 * 10 ** 9
    try:
        pub = peer.create_publisher(AxisStatus, 'az/servo_status', 100)
        clock = peer.create_publisher(Clock, '/clock', 10)
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0
                          and clock.get_subscription_count() > 0, 10.0)
        for k in range(5):                            # before any /clock
            pub.publish(AxisStatus(error_rad=float(k)))
        assert spin_until(executor, lambda: len(rec._held) == 5, 5.0)
        for k in range(5, 15):                        # 0.1 s of sim time per message
            stamp = t0_ns + (k - 5) * 10 ** 8
            clock.publish(Clock(clock=Time(sec=stamp // 10 ** 9, nanosec=stamp % 10 ** 9)))
            assert spin_until(executor, lambda: rec.get_clock().now().nanoseconds == stamp,
                              5.0)
            pub.publish(AxisStatus(error_rad=float(k)))
            assert spin_until(executor, lambda: rec.bag.message_count == k + 1, 5.0)
    finally:
        peer.destroy_node()
        rec.destroy_node()
    info = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']
    assert info['message_count'] == 15
    assert info['starting_time']['nanoseconds_since_epoch'] == t0_ns
    assert info['duration']['nanoseconds'] == 9 * 10 ** 8          # the run's: 0.9 s


def test_a_bag_cut_by_sigkill_is_recovered_by_reindex(ros_context, tmp_path):
    """SIGKILL a recording recorder: reindex rebuilds the bag, at most 1 s lost."""
    from rosbags.highlevel import AnyReader
    from vla_interfaces.msg import AxisStatus

    bag_dir = tmp_path / 'bag'
    sent_at = []
    with recorder_process_and_publisher(ros_context, bag_dir) as (proc, pub):
        start = time.monotonic()
        while time.monotonic() - start < 3.0:
            pub.publish(AxisStatus(interlocks=len(sent_at)))
            sent_at.append(time.monotonic())
            time.sleep(0.005)
        proc.kill()
        killed_at = time.monotonic()
        proc.communicate(timeout=30)
    assert not (bag_dir / 'metadata.yaml').exists()
    res = subprocess.run([sys.executable, '-m', 'vla_bringup.recorder', 'reindex',
                          str(bag_dir)], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert (bag_dir / 'bag.mcap.cut').exists()                   # nothing deleted
    with AnyReader([bag_dir]) as reader:                          # rosbags opens it
        seqs = [reader.deserialize(raw, c.msgtype).interlocks
                for c, _, raw in reader.messages()]
        offered = reader.connections[0].ext.offered_qos_profiles    # kept from the file
    assert offered and offered[0].reliability.name == 'RELIABLE'
    assert seqs == list(range(len(seqs))) and seqs
    lost_s = killed_at - sent_at[seqs[-1]]
    assert lost_s <= 1.0, (lost_s, len(seqs), len(sent_at))
    print(f'recovered {len(seqs)} of {len(sent_at)} messages; the last {lost_s:.2f} s lost')


@pytest.mark.parametrize('storage, suffix', [('mcap', '.mcap'), ('sqlite3', '.db3')])
def test_a_killed_bag_is_recovered_and_a_reindex_that_fails_can_be_tried_again(
        tmp_path, monkeypatch, storage, suffix):
    # review findings: a sqlite3 bag lost every message to a SIGKILL (rosbags commits at
    # close), and a reindex on a full disk renamed the cut file first, so a second attempt
    # found no bag file at all
    import errno
    import shutil

    from rosbags.highlevel import AnyReader

    qos = core.make_qos(1, 10, 1, 1, 0, 0, 1, 0)      # keep last 10, reliable, transient
    writing = core.BagRecorder(tmp_path / 'live', core.make_typestore(), storage)
    writing.add_topic('/a', 'std_msgs/msg/String', [qos])
    for i in range(5):
        writing.write('/a', 1_000 + i, b'\x00\x01\x00\x00\x02\x00\x00\x00x\x00')
    writing.flush()
    cut = tmp_path / 'cut'
    cut.mkdir()
    shutil.copy(next((tmp_path / 'live').glob('*' + suffix)), cut / ('cut' + suffix))
    real_write = core.BagRecorder.write

    def full_disk(self, topic, stamp, data):
        if self.message_count >= 3:
            raise OSError(errno.ENOSPC, 'No space left on device')
        real_write(self, topic, stamp, data)
    monkeypatch.setattr(core.BagRecorder, 'write', full_disk)
    with pytest.raises(OSError):
        core.reindex(cut)
    assert sorted(p.name for p in cut.iterdir()) == ['cut' + suffix]   # as it was
    monkeypatch.setattr(core.BagRecorder, 'write', real_write)
    assert core.reindex(cut) == {'/a': 5}
    with AnyReader([cut]) as reader:
        assert len(list(reader.messages())) == 5
        assert reader.connections[0].ext.offered_qos_profiles == [qos]
    writing.close()


def test_a_message_taken_late_waits_so_log_times_never_step_back(ros_context, tmp_path,
                                                                 monkeypatch):
    # a message DDS receives while a take runs, on a topic already drained, comes with the
    # next take: written then, its log time would precede the ones written before it
    from rclpy.parameter import Parameter

    from vla_bringup import recorder_node
    from vla_bringup.recorder_node import RecorderNode

    class Sub:
        msg_type = None

        def __init__(self):
            self.queue = []
            self.handle = self

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def take_message(self, msg_type, raw):
            return self.queue.pop(0) if self.queue else None

    rec = RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('bag_path', value=str(tmp_path / 'bag'))])
    written = []
    try:
        rec._subs = {'/a': Sub(), '/b': Sub()}
        monkeypatch.setattr(rec.bag, 'write', lambda t, ns, d: written.append((ns, t)))
        clock = {'ns': 1_000}
        monkeypatch.setattr(recorder_node.time, 'time_ns', lambda: clock['ns'])
        a, b = rec._subs['/a'], rec._subs['/b']
        # take 1 begins at 1000: /a holds 900; /b holds 950 and 1010 (arrived mid-take)
        a.queue = [(b'a900', {'received_timestamp': 900})]
        b.queue = [(b'b950', {'received_timestamp': 950}),
                   (b'b1010', {'received_timestamp': 1010})]
        rec.take_all()
        assert written == [(900, '/a'), (950, '/b')]
        # take 2 at 2000: /a's 1005 had arrived mid-take 1 after /a was drained
        clock['ns'] = 2_000
        a.queue = [(b'a1005', {'received_timestamp': 1005})]
        rec.take_all()
        assert written == [(900, '/a'), (950, '/b'), (1005, '/a'), (1010, '/b')]
        # the system clock steps back: what waits is written, not held until it returns
        clock['ns'] = 1_500
        b.queue = [(b'b1600', {'received_timestamp': 1600})]
        rec.take_all()
        assert written[-1] == (1600, '/b') and not rec._pending
        # the bag closing writes whatever waits
        clock['ns'] = 3_000
        b.queue = [(b'b3500', {'received_timestamp': 3500})]
        rec.take_all(final=True)
        assert written[-1] == (3500, '/b')
        stamps = [ns for ns, _ in written if ns != 1600]
        assert stamps == sorted(stamps)
    finally:
        monkeypatch.undo()
        rec.destroy_node()
