"""Launch one or more antenna graphs on a full ROS 2 Jazzy install.

    ros2 launch vla_bringup antenna.launch.py namespace:=/ea01 use_sim_time:=false
    ros2 launch vla_bringup antenna.launch.py antennas:=8 one_process:=true

The nodes and parameter files come from vla_bringup.graph (``plan``), the same description
the pip-only runner (python -m vla_bringup.runner) uses. ``one_process:=true`` runs every
node of every antenna in one ``antenna_container`` process (the recorder in its own).
"""

import json

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from vla_bringup.graph import (CONTAINER, NODES, RECORDER, antenna_namespaces,
                               default_param_files, plan, sim_time_parameters)


def _nodes(context):
    value = (lambda name: LaunchConfiguration(name).perform(context))
    sim_time = value('use_sim_time').lower() == 'true'
    one_process = value('one_process').lower() == 'true'
    record = value('record')
    namespaces = antenna_namespaces(int(value('antennas')), value('namespace'))
    param_files = default_param_files()
    overrides, per_node, clock = {}, {}, None
    if sim_time:
        overrides, per_node['plant'], clock = sim_time_parameters(namespaces=namespaces)
    entries = plan(NODES, namespaces, param_files, overrides, per_node, clock,
                   {'bag_path': record} if record else None)
    files = [str(p) for p in param_files]
    actions = []
    composed = [e for e in entries if one_process and e.spec.name != RECORDER.name]
    if composed:
        payload = json.dumps([{'node_class': e.spec.node_class, 'args': list(e.args)}
                              for e in composed])
        actions.append(Node(package=CONTAINER.package, executable=CONTAINER.executable,
                            arguments=['--entries-json', payload], output='screen',
                            emulate_tty=True))
    for e in entries:
        if e in composed:
            continue
        actions.append(Node(
            package=e.spec.package, executable=e.spec.executable, name=e.spec.name,
            namespace=e.namespace or None, parameters=files + [e.params], output='screen',
            emulate_tty=True))
    return actions


def generate_launch_description():
    """Declare the arguments and the graph's nodes."""
    return LaunchDescription([
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the antenna, e.g. /ea01 (one antenna)'),
        DeclareLaunchArgument('antennas', default_value='1',
                              description='number of antennas: namespaces /ea01 .. /eaNN'),
        DeclareLaunchArgument('one_process', default_value='false',
                              description='every node of every antenna in one process'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='lockstep simulated time, one /clock for all '
                              'antennas'),
        DeclareLaunchArgument('record', default_value='',
                              description='bag directory to record into (empty: no recorder)'),
        OpaqueFunction(function=_nodes),
    ])
