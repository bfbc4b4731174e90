"""Composition: the nodes of two antennas in one process (vla_bringup.container), live.

The container runs the plant, supervisor and both servos of /ct01 and /ct02 on one executor;
both supervisors must come up to standby (which needs their own plant's sensors and their own
servos' status: names, namespaces and parameter files reached every node), and the process
must exit 0 on SIGINT.
"""

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from vla_interfaces.msg import AntennaStatus, AxisStatus

from conftest import spin_until
from vla_bringup import graph
from vla_bringup.qos import LATCHED
from vla_bringup.runner import GraphProcesses


def test_two_antennas_in_one_process_reach_standby(ros_context, tmp_path):
    namespaces = ['/ct01', '/ct02']
    nodes = graph.select_nodes(['plant', 'supervisor', 'az_servo', 'el_servo'])
    entries = graph.plan(nodes, namespaces, graph.default_param_files())
    procs = GraphProcesses(entries, tmp_path, layout='one-process')
    probe = Node('container_probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(probe)
    status = {}
    for ns in namespaces:
        probe.create_subscription(AntennaStatus, f'{ns}/antenna_status',
                                  lambda m, ns=ns: status.__setitem__(ns, m), LATCHED)
    standby = AxisStatus.MODE_STANDBY
    procs.start()
    try:
        assert list(procs.processes) == ['antenna_container']
        assert spin_until(ex, lambda: len(status) == 2 and all(
            s.az_mode == standby and s.el_mode == standby and s.position_stamp.sec > 0
            for s in status.values()), 90.0), status
    finally:
        codes = procs.stop()
        ex.shutdown()
        probe.destroy_node()
    assert codes == {'antenna_container': 0}, (tmp_path / 'antenna_container.log').read_text()
