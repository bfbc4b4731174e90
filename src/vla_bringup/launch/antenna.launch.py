"""Launch one or more antenna graphs on a full ROS 2 Jazzy install.

    ros2 launch vla_bringup antenna.launch.py namespace:=/ea01 use_sim_time:=false
    ros2 launch vla_bringup antenna.launch.py antennas:=8 layout:=per-antenna
    ros2 launch vla_bringup antenna.launch.py namespace:=/ea01 record:=out/bag1
    ros2 launch vla_bringup antenna.launch.py dds_transport:=shm
    ros2 launch vla_bringup antenna.launch.py antennas:=4 array:="A=/ea01,/ea02;B=/ea03,/ea04"

The nodes, parameter files and processes come from vla_bringup.graph (``plan``,
``process_groups``), the same description the pip-only runner (python -m
vla_bringup.runner) uses. ``layout:=per-antenna`` runs each antenna's nodes in one
``antenna_container`` process, ``layout:=one-process`` (or ``one_process:=true``) every node
of every antenna in one (the recorder and sim_clock always in their own).
"""

import json

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from vla_bringup.graph import (CONTAINER, DDS_TRANSPORTS, LAYOUTS, NO_ARRAY, NODES,
                               antenna_namespaces, array_parameters, container_entries,
                               dds_environment, default_param_files, plan, process_groups,
                               recorder_parameters, sim_time_parameters)


def _nodes(context):
    value = (lambda name: LaunchConfiguration(name).perform(context))
    sim_time = value('use_sim_time').lower() == 'true'
    layout = 'one-process' if value('one_process').lower() == 'true' else value('layout')
    # as the runner's --respawn all: a process that exits is restarted after the delay
    # (by default launch reports it and keeps the others running, as the runner does);
    # the DDS transport's environment as the runner's --dds-transport sets it
    common = {'respawn': value('respawn').lower() == 'true',
              'respawn_delay': float(value('respawn_delay')),
              'additional_env': dds_environment(value('dds_transport'))}
    namespaces = antenna_namespaces(int(value('antennas')), value('namespace'))
    param_files = default_param_files()
    overrides, per_node, clock = {}, {}, None
    if sim_time:
        overrides, per_node['plant'], clock = sim_time_parameters(namespaces=namespaces)
    # array:=false (default) none; true: the array controller, every antenna in one
    # subarray; else the subarrays as "A=/ea01,/ea02;B=/ea03"
    word = value('array').strip()
    array = None if word.lower() in NO_ARRAY else array_parameters(
        namespaces, '' if word.lower() == 'true' else word)
    entries = plan(NODES, namespaces, param_files, overrides, per_node, clock,
                   recorder_parameters(value('record')), array)
    files = [str(p) for p in param_files]
    actions = []
    for group in process_groups(entries, layout, int(value('antennas_per_process'))):
        if group.composed:
            payload = json.dumps(container_entries(group.entries))
            actions.append(Node(package=CONTAINER.package, executable=CONTAINER.executable,
                                arguments=['--entries-json', payload], output='screen',
                                emulate_tty=True, **common))
            continue
        e = group.entries[0]
        actions.append(Node(
            package=e.spec.package, executable=e.spec.executable, name=e.spec.name,
            namespace=e.namespace or None, parameters=files + [e.params], output='screen',
            emulate_tty=True, **common))
    return actions


def generate_launch_description():
    """Declare the arguments and the graph's nodes."""
    return LaunchDescription([
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the antenna, e.g. /ea01 (one antenna)'),
        DeclareLaunchArgument('antennas', default_value='1',
                              description='number of antennas: namespaces /ea01 .. /eaNN'),
        DeclareLaunchArgument('layout', default_value='per-node', choices=list(LAYOUTS),
                              description='processes: one per node, one per antenna '
                              '(composed), or one for all'),
        DeclareLaunchArgument('one_process', default_value='false',
                              description='true: same as layout:=one-process'),
        DeclareLaunchArgument('antennas_per_process', default_value='0',
                              description='layout one-process: one container per this many '
                              'antennas (0: one for all)'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='lockstep simulated time, one /clock for all '
                              'antennas'),
        DeclareLaunchArgument('record', default_value='false',
                              description="bag directory to record into; 'true': a new "
                              "bags/vla_<UTC time>; 'false' (default), 'none' or 'off': no "
                              'recorder'),
        DeclareLaunchArgument('array', default_value='false',
                              description="'true': the array controller with every antenna "
                              "in subarray all; subarrays as 'A=/ea01,/ea02;B=/ea03'; "
                              "'false' (default): none"),
        DeclareLaunchArgument('respawn', default_value='false', choices=['true', 'false'],
                              description='true: restart a process that exits'),
        DeclareLaunchArgument('respawn_delay', default_value='2.0',
                              description='seconds before a restart'),
        DeclareLaunchArgument('dds_transport', default_value='udp',
                              choices=list(DDS_TRANSPORTS),
                              description="udp (default): no shared memory, so a killed node "
                              "cannot stall its peers; shm: FastDDS' default"),
        OpaqueFunction(function=_nodes),
    ])
