"""vla_common.run_node: the shutdown cases every node's main() shares."""

import time

import pytest
import rclpy
from rclpy.executors import ExternalShutdownException

from vla_common.spin import run_node


@pytest.mark.parametrize('exc', [KeyboardInterrupt, ExternalShutdownException],
                         ids=['ctrl-c', 'external-shutdown'])
def test_interrupts_end_quietly_and_shut_down(exc):
    def factory():
        raise exc()
    assert run_node(factory, args=[]) == 0
    assert not rclpy.ok()


def test_runtime_error_after_shutdown_is_clean():
    def factory():
        rclpy.shutdown()          # what a SIGTERM does before rclpy raises from take_message
        raise RuntimeError('Unable to convert call argument')
    assert run_node(factory, args=[]) == 0


def test_runtime_error_while_running_is_raised_and_the_context_shut_down():
    def factory():
        raise RuntimeError('a real fault')
    with pytest.raises(RuntimeError, match='a real fault'):
        run_node(factory, args=[])
    assert not rclpy.ok()


def test_the_node_is_spun_then_destroyed():
    events = []

    class _Node(rclpy.node.Node):
        def __init__(self):
            super().__init__('spin_probe')
            self.create_timer(0.01, self._stop)

        def _stop(self):
            events.append('spun')
            raise KeyboardInterrupt     # as Ctrl-C inside a callback

        def destroy_node(self):
            events.append('destroyed')
            return super().destroy_node()

    assert run_node(_Node, args=[]) == 0
    assert events == ['spun', 'destroyed'] and not rclpy.ok()


@pytest.mark.parametrize('module,arg,words', [
    ('vla_plant.plant_node', 'az.axis_inertia_kg_m2:=-5.0',
     ['az.axis_inertia_kg_m2 = -5.0', 'Min: 1.0, Max: inf']),
    ('vla_ephemeris.ephemeris_node', 'keyhole_fraction:=5.0',
     ['keyhole_fraction = 5.0', 'Min: 0.1, Max: 1.0']),
    ('vla_ephemeris.ephemeris_node', 'pointing_model_file:=/nonexistent/m.yaml',
     ['pointing_model_file', '/nonexistent/m.yaml', 'No such file']),
    ('vla_plant.plant_node', 'az.inertia_kg_m2:=2.0e6',    # a name from before the rename
     ["'az.inertia_kg_m2' was renamed 'az.axis_inertia_kg_m2'"]),
], ids=['plant-range', 'declared-range', 'model-file', 'renamed'])
def test_a_bad_parameter_at_start_is_one_line_and_exit_2(module, arg, words):
    # finding: `-p az.axis_inertia_kg_m2:=-5.0` ended in a Python traceback
    import subprocess
    import sys
    res = subprocess.run([sys.executable, '-m', module, '--ros-args', '-p', arg],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and 'not started' in lines[0], res.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_a_start_error_raises_system_exit_2_and_shuts_down():
    def factory():
        raise ValueError('x = 3 outside [0, 1]')
    with pytest.raises(SystemExit) as info:
        run_node(factory, args=[])
    assert info.value.code == 2 and not rclpy.ok()


def test_a_signal_during_the_entry_points_import_ends_the_process_with_0(tmp_path):
    # finding: a SIGINT while a node's modules import ended the process with -2
    import os
    import signal
    import subprocess
    import sys
    slow = tmp_path / 'slow_node.py'
    slow.write_text('import time\nopen(__file__ + ".importing", "w").close()\n'
                    'time.sleep(30)\n\ndef main():\n    return 5\n')
    code = ('import sys; sys.path.insert(0, sys.argv[1]); from vla_common.entry import run; '
            "sys.exit(run('slow_node:main'))")
    for sig in (signal.SIGINT, signal.SIGTERM):
        proc = subprocess.Popen([sys.executable, '-c', code, str(tmp_path)])
        deadline = time.monotonic() + 60.0
        while not os.path.exists(str(slow) + '.importing') and time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(sig)
        assert proc.wait(timeout=30) == 0
        os.remove(str(slow) + '.importing')
    # without a signal the entry point's own code runs
    fast = tmp_path / 'fast_node.py'
    fast.write_text('def main():\n    return 5\n')
    code = code.replace('slow_node', 'fast_node')
    assert subprocess.run([sys.executable, '-c', code, str(tmp_path)]).returncode == 5


def test_a_console_entry_runs_its_target_through_the_guard(tmp_path, monkeypatch):
    from vla_common.entry import console
    (tmp_path / 'fast_node.py').write_text('def main():\n    return 5\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    entry = console('fast_node:main')
    assert entry.target == 'fast_node:main' and entry() == 5


def test_a_node_process_runs_its_numerical_libraries_on_one_thread(tmp_path):
    # finding: OpenBLAS' pool (a thread per core) spun while its workers were descheduled,
    # and the GREE's matrix exponentials starved the plant in its process
    import os
    import subprocess
    import sys
    from vla_common.entry import NATIVE_THREAD_VARIABLES
    (tmp_path / 'env_node.py').write_text(
        'import os\n\ndef main():\n    print(",".join(os.environ.get(n, "-") for n in '
        f'{NATIVE_THREAD_VARIABLES!r}))\n    return 0\n')
    code = ('import sys; sys.path.insert(0, sys.argv[1]); from vla_common.entry import run; '
            "sys.exit(run('env_node:main'))")
    env = {k: v for k, v in os.environ.items() if k not in NATIVE_THREAD_VARIABLES}
    out = subprocess.run([sys.executable, '-c', code, str(tmp_path)], env=env,
                         capture_output=True, text=True, check=True).stdout.split()
    assert out == ['1,1,1']
    env['OPENBLAS_NUM_THREADS'] = '2'          # the user's choice is kept
    out = subprocess.run([sys.executable, '-c', code, str(tmp_path)], env=env,
                         capture_output=True, text=True, check=True).stdout.split()
    assert out == ['2,1,1']


def test_one_clock_subscription_sets_every_sim_time_clock_of_a_process(ros_context):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    from conftest import spin_until
    from vla_common.spin import share_sim_clock

    sim = [Parameter('use_sim_time', value=True)]
    nodes = [rclpy.create_node(f'sim_{i}', context=ros_context, parameter_overrides=sim)
             for i in range(3)]
    wall = rclpy.create_node('wall_clock', context=ros_context)
    owner = None
    for node in nodes + [wall]:
        owner = share_sim_clock(node, owner)
    pub = wall.create_publisher(Clock, '/clock', 1)
    ex = SingleThreadedExecutor(context=ros_context)
    for node in nodes + [wall]:
        ex.add_node(node)
    try:
        assert owner is nodes[0]
        # one /clock reader left in the process (the wall-clock node has none)
        assert spin_until(ex, lambda: wall.count_subscribers('/clock') == 1, 5.0)
        stamp = Clock()
        stamp.clock.sec = 42
        assert spin_until(ex, lambda: (pub.publish(stamp), all(
            n.get_clock().now().nanoseconds == 42_000_000_000 for n in nodes))[1], 5.0)
        assert wall.get_clock().now().nanoseconds > 1e18      # still the system clock
        # a later /clock moves every clock again: the attached ones follow the owner
        stamp.clock.sec = 43
        assert spin_until(ex, lambda: (pub.publish(stamp), all(
            n.get_clock().now().nanoseconds == 43_000_000_000 for n in nodes))[1], 5.0)
    finally:
        for node in nodes + [wall]:
            ex.remove_node(node)
            node.destroy_node()


def test_subscribed_by_names_the_node_not_a_count(ros_context):
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Header

    from conftest import spin_until
    from vla_common.spin import subscribed_by

    client = rclpy.create_node('client', context=ros_context)
    recorder = rclpy.create_node('recorder', namespace='/ea01', context=ros_context)
    ephemeris = rclpy.create_node('ephemeris', namespace='/ea01', context=ros_context)
    pub = client.create_publisher(Header, '/ea01/source', 10)
    ex = SingleThreadedExecutor(context=ros_context)
    for node in (client, recorder, ephemeris):
        ex.add_node(node)
    try:
        recorder.create_subscription(Header, 'source', lambda _m: None, 10)
        assert spin_until(ex, lambda: pub.get_subscription_count() == 1, 5.0)
        # matched by the recorder only: a count says yes, the ephemeris has not subscribed
        assert not subscribed_by(client, pub, 'ephemeris')
        assert subscribed_by(client, pub, 'recorder')
        ephemeris.create_subscription(Header, 'source', lambda _m: None, 10)
        assert spin_until(ex, lambda: subscribed_by(client, pub, 'ephemeris'), 5.0)
    finally:
        for node in (client, recorder, ephemeris):
            ex.remove_node(node)
            node.destroy_node()


def test_interval_clock_is_steady_live_and_the_node_clock_in_sim_time(ros_context):
    import time

    from rclpy.clock import ClockType
    from rclpy.parameter import Parameter

    from vla_common.spin import interval_clock

    live = rclpy.create_node('live', context=ros_context)
    sim = rclpy.create_node('sim', context=ros_context,
                            parameter_overrides=[Parameter('use_sim_time', value=True)])
    try:
        clock = interval_clock(live)
        assert clock.clock_type == ClockType.STEADY_TIME
        assert abs(clock.now().nanoseconds * 1e-9 - time.monotonic()) < 0.5
        assert interval_clock(sim) is sim.get_clock()
        # the clock chosen stays: a change of use_sim_time is refused, a same value taken
        res = live.set_parameters([Parameter('use_sim_time', value=True)])[0]
        assert not res.successful and 'restart the node' in res.reason
        assert live.set_parameters([Parameter('use_sim_time', value=False)])[0].successful
        assert not sim.set_parameters([Parameter('use_sim_time', value=False)])[0].successful
        assert sim.get_parameter('use_sim_time').value
    finally:
        live.destroy_node()
        sim.destroy_node()
