"""Run one node in the Jazzy idiom, with the shutdown cases every node of the graph shares.

    def main(args=None):
        return run_node(EphemerisNode, args)
"""

from typing import Callable, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def run_node(factory: Callable[[], Node], args: Optional[Sequence[str]] = None) -> int:
    """Init rclpy, build the node with ``factory()``, spin until shutdown; return 0.

    Ctrl-C and an external shutdown end the spin quietly. A SIGINT/SIGTERM that shuts the
    context down while the executor takes a message surfaces in Jazzy as a RuntimeError from
    rclpy: that is a clean exit too when the context is already down; any other error is
    raised. The node is destroyed and the context shut down in every case.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = factory()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
