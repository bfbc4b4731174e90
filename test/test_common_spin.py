"""vla_common.run_node: the shutdown cases every node's main() shares."""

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


def test_sigint_inside_a_callback_exits_0_without_an_exception_log(tmp_path):
    # Ctrl-C (and SIGTERM) lands inside a callback almost every time here (the timer's
    # callback is busy 9 ms of every 10, and publishes): the node must exit 0 and log no
    # exception (the EventsExecutor logged as FATAL a KeyboardInterrupt raised inside a
    # callback, and a publish on the context the signal had shut down)
    import os
    import signal
    import subprocess
    import sys
    import time
    script = tmp_path / 'busy_node.py'
    script.write_text(
        'import time, rclpy.node\n'
        'from std_msgs.msg import Header\n'
        'from vla_common.spin import run_node\n'
        'class Busy(rclpy.node.Node):\n'
        '    def __init__(self):\n'
        '        super().__init__("busy_probe")\n'
        '        self.pub = self.create_publisher(Header, "busy", 10)\n'
        '        self.create_timer(0.01, self.work)\n'
        '        print("up", flush=True)\n'
        '    def work(self):\n'
        '        t = time.monotonic()\n'
        '        while time.monotonic() - t < 0.009:\n'
        '            pass\n'
        '        self.pub.publish(Header())\n'
        'raise SystemExit(run_node(Busy, args=[]))\n')
    for sig in (signal.SIGINT, signal.SIGINT, signal.SIGINT, signal.SIGTERM):
        proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, env=dict(os.environ))
        assert proc.stdout.readline().strip() == b'up'
        time.sleep(0.5)
        proc.send_signal(sig)
        out = proc.communicate(timeout=10)[0].decode()
        assert proc.returncode == 0, out
        assert 'Exception' not in out and 'FATAL' not in out and 'Traceback' not in out, out
