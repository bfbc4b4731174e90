"""Shared pytest fixtures: an isolated ROS 2 graph per test process.

Pure-core tests import the packages from src/ (tools/vla-env puts them on PYTHONPATH).
ROS tests use the ``ros_context`` fixture: a private rclpy Context on a ROS_DOMAIN_ID
derived from the process id, with discovery limited to localhost, so concurrent test
runs on one machine never see each other's nodes.
"""

import os

import pytest


def _domain_id_for_process() -> int:
    # 10..99: inside the range FastDDS maps to valid UDP ports on Linux.
    return 10 + os.getpid() % 90


os.environ.setdefault('ROS_DOMAIN_ID', str(_domain_id_for_process()))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

# Re-exported for the ROS tests (``from conftest import spin_until``).
from vla_bringup.demo_node import spin_until  # noqa: E402,F401


def step_ros_clock(node, by_s: float) -> int:
    """Step ``node``'s ROS clock by ``by_s`` [s] from now, as a step of the system clock is
    to it (through rclpy's time override, what the TimeSource does in sim time; the clock
    then stands there); return the new time [ns]."""
    from rclpy.time import Time

    clock = node.get_clock()
    to_ns = clock.now().nanoseconds + int(by_s * 1e9)
    clock._set_ros_time_is_active(True)
    clock.set_ros_time_override(Time(nanoseconds=to_ns))
    return to_ns


@pytest.fixture
def ros_context():
    """Yield an initialised rclpy Context; shut it down afterwards."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    try:
        yield context
    finally:
        context.try_shutdown()
