"""Short ROS test of the ``gree`` node: truth in, NULLED readings out, FAULT when stale."""

import math

from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from vla_interfaces.msg import GreeReading, PlantTruth

from conftest import spin_until, step_ros_clock
from vla_gree.gree_node import GreeNode
from vla_gree.qos import READING, TRUTH


def _gree_and_peer(ros_context, *params):
    """A noiseless GREE node, a peer publishing plant/truth and collecting its readings."""
    import rclpy

    node = GreeNode(context=ros_context, parameter_overrides=[
        *params, Parameter('model.accel.noise_rms_rad', value=0.0)])
    peer = rclpy.create_node('gree_test_peer', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    ex.add_node(peer)
    got = []
    pub = peer.create_publisher(PlantTruth, 'plant/truth', TRUTH)
    peer.create_subscription(GreeReading, 'gree/reading', got.append, READING)
    return node, peer, ex, pub, got


def test_gree_node_reads_truth_and_faults_when_stale(ros_context):
    """Publish truth at 100 Hz for a while: readings NULLED near the truth; stop: FAULT."""
    node, peer, ex, pub, got = _gree_and_peer(ros_context,
                                              Parameter('stale_timeout_s', value=0.3))
    el = 0.7
    state = {'t': 100.0, 'k': 0}
    sent = []

    def send():
        # 10 ms samples stamped with the plant's floating-point jitter (0.24 us near 1.8e9 s)
        state['t'] += 0.01
        state['k'] += 1
        msg = PlantTruth()
        sec = int(state['t'])
        msg.header.stamp.sec = sec
        msg.header.stamp.nanosec = int(round((state['t'] - sec) * 1e9)) + (
            (-240, 0, 240)[state['k'] % 3] if state['k'] > 1 else 0)
        msg.el_boresight_rad = el
        sent.append((msg.header.stamp.sec, msg.header.stamp.nanosec))
        pub.publish(msg)

    timer = peer.create_timer(0.01, send)
    try:
        assert spin_until(ex, lambda: sum(r.status == GreeReading.STATUS_NULLED
                                          for r in got) >= 5, 10.0)
        ok = [r for r in got if r.status == GreeReading.STATUS_NULLED]
        assert all(abs(r.elevation_rad - el) < math.radians(1e-3) for r in ok)
        # one reading per truth sample, stamped with it (no reading timer of its own)
        assert {(r.header.stamp.sec, r.header.stamp.nanosec) for r in ok} <= set(sent)
        assert len({(r.header.stamp.sec, r.header.stamp.nanosec) for r in ok}) == len(ok)
        # the jitter costs no plan: one step length (the stamps taken to the microsecond)
        assert node.emulator._plan_for.cache_info().currsize == 1
        # a NaN sample is refused without crashing the executor
        bad = PlantTruth()
        bad.el_boresight_rad = math.nan
        pub.publish(bad)
        peer.destroy_timer(timer)
        n = len(got)
        assert spin_until(ex, lambda: any(r.status == GreeReading.STATUS_FAULT
                                          for r in got[n:]), 5.0)
        result = node.set_parameters([Parameter('stale_timeout_s', value=-1.0)])[0]
        assert not result.successful and 'stale_timeout_s' in result.reason
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()


def test_every_word_parameter_lists_its_choices(ros_context):
    # finding (issue 11): descriptions used internal words instead of listing the choices
    from vla_gree.params import GreeParams
    node = GreeNode(context=ros_context)
    try:
        words = {k: v for k, v in GreeParams().to_dict().items() if isinstance(v, str)}
        assert set(words) == {'integrator', 'motor.drive', 'accel.mode'}
        names = ['model.' + k for k in words]
        for key, d in zip(words, node.describe_parameters(names)):
            choices = {'integrator': ('exponential', 'rk4'),
                       'motor.drive': ('current', 'voltage'),
                       'accel.mode': ('gravity', 'specific_force')}[key]
            assert all(c in d.description for c in choices), d.description
    finally:
        node.destroy_node()


def test_stamps_are_taken_to_the_microsecond_for_the_step_lengths():
    from vla_gree.gree_node import STAMP_GRID_NS, on_grid_ns
    assert STAMP_GRID_NS == 1000
    t = 1_797_838_766_123_456_000
    assert [on_grid_ns(t + d) for d in (-499, -240, 0, 240, 499)] == [t] * 5
    assert on_grid_ns(t + 500) == t + 1000 and on_grid_ns(t - 501) == t - 1000


def _truth_every_20_ms(pub, state):
    """A timer callback publishing truth at el 0.7 rad, stamped ``state['t']`` + 20 ms each."""
    def send():
        state['t'] += 0.02
        msg = PlantTruth()
        msg.header.stamp.sec = int(state['t'])
        msg.header.stamp.nanosec = int(round((state['t'] % 1.0) * 1e9)) % 1_000_000_000
        msg.el_boresight_rad = 0.7
        pub.publish(msg)
    return send


def test_truth_stamps_stepping_back_with_the_clock_restart_the_emulator(ros_context):
    """The plant's stamps step back 5 s with the system clock: the GREE starts again from
    the next sample (as after a gap) instead of refusing every sample for 5 s."""
    node, peer, ex, pub, got = _gree_and_peer(ros_context)
    state = {'t': 100.0}
    peer.create_timer(0.02, _truth_every_20_ms(pub, state))
    try:
        assert spin_until(ex, lambda: sum(r.status == GreeReading.STATUS_NULLED
                                          for r in got) >= 5, 10.0)
        state['t'] -= 5.0
        n = len(got)
        # readings stamped after the step come back within a few samples, NULLED again
        assert spin_until(ex, lambda: sum(
            r.status == GreeReading.STATUS_NULLED and r.header.stamp.sec < 100
            for r in got[n:]) >= 3, 5.0)
        assert not any(r.status == GreeReading.STATUS_FAULT for r in got[n:])
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()


def test_a_stopped_truth_faults_whatever_the_system_clock_does(ros_context):
    """The GREE node's ROS clock stepped back 120 s (through rclpy's time override; there it
    also stands still) and the truth stops: FAULT after stale_timeout_s of real time. On the
    ROS clock its fault timer stalled, and the last NULLED reading stood."""
    import time

    node, peer, ex, pub, got = _gree_and_peer(ros_context,
                                              Parameter('stale_timeout_s', value=0.3))
    timer = peer.create_timer(0.02, _truth_every_20_ms(pub, {'t': 100.0}))
    try:
        assert spin_until(ex, lambda: sum(r.status == GreeReading.STATUS_NULLED
                                          for r in got) >= 5, 10.0)
        step_ros_clock(node, -120.0)
        peer.destroy_timer(timer)
        n, t0 = len(got), time.monotonic()
        assert spin_until(ex, lambda: any(r.status == GreeReading.STATUS_FAULT
                                          for r in got[n:]), 3.0)
        assert time.monotonic() - t0 < 1.0
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()
