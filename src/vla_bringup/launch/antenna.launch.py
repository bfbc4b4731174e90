"""Launch one antenna's graph on a full ROS 2 Jazzy install.

    ros2 launch vla_bringup antenna.launch.py namespace:=/ea01 use_sim_time:=false

The nodes and parameter files come from vla_bringup.graph, the same description the
pip-only runner (python -m vla_bringup.runner) uses.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from vla_bringup.graph import NODES, RECORDER, default_param_files, sim_time_parameters


def _nodes(context):
    namespace = LaunchConfiguration('namespace').perform(context)
    sim_time = LaunchConfiguration('use_sim_time').perform(context).lower() == 'true'
    record = LaunchConfiguration('record').perform(context)
    param_files = [str(p) for p in default_param_files()]
    specs = list(NODES) + ([RECORDER] if record else [])
    actions = []
    everyone, plant = sim_time_parameters() if sim_time else ({}, {})
    for spec in specs:
        params = dict(spec.parameters, **everyone)
        if spec.name == 'plant':
            params.update(plant)
        if spec.name == RECORDER.name:
            params['bag_path'] = record
        actions.append(Node(
            package=spec.package, executable=spec.executable, name=spec.name,
            namespace=namespace, parameters=param_files + [params], output='screen',
            emulate_tty=True))
    return actions


def generate_launch_description():
    """Declare the arguments and the graph's nodes."""
    return LaunchDescription([
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the antenna, e.g. /ea01'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='plant publishes /clock, all nodes follow it'),
        DeclareLaunchArgument('record', default_value='',
                              description='bag directory to record into (empty: no recorder)'),
        OpaqueFunction(function=_nodes),
    ])
