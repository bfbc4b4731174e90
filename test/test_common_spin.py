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
