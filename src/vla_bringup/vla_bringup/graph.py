"""The antenna node graph as data: one description read by the launch file and the runner.

A full ROS 2 install starts the graph with ``ros2 launch vla_bringup antenna.launch.py``;
a pip-only install with ``python -m vla_bringup.runner``. Both build their processes from
:data:`NODES` and the parameter files of :func:`default_param_files`, so the two ways of
starting the graph cannot drift apart.
"""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Sequence, Tuple


@dataclass(frozen=True)
class NodeSpec:
    """One process of the graph.

    Attributes
    ----------
    name : str
        ROS node name (also the key of its section in the parameter YAML).
    package : str
        ROS package holding the executable.
    executable : str
        Executable name, as for ``ros2 run <package> <executable>``.
    entry_point : str
        ``module:function`` the executable runs (used by the pip-only runner).
    parameters : dict
        Parameters set on the command line in addition to the YAML files.
    """

    name: str
    package: str
    executable: str
    entry_point: str
    parameters: Dict[str, object] = field(default_factory=dict)


NODES: Tuple[NodeSpec, ...] = (
    NodeSpec('plant', 'vla_plant', 'plant', 'vla_plant.plant_node:main'),
    NodeSpec('supervisor', 'vla_servo', 'supervisor', 'vla_servo.supervisor_node:main'),
    NodeSpec('az_servo', 'vla_servo', 'axis_servo', 'vla_servo.servo_node:main',
             {'axis': 'az'}),
    NodeSpec('el_servo', 'vla_servo', 'axis_servo', 'vla_servo.servo_node:main',
             {'axis': 'el'}),
    NodeSpec('ephemeris', 'vla_ephemeris', 'ephemeris', 'vla_ephemeris.ephemeris_node:main'),
    NodeSpec('gree', 'vla_gree', 'gree', 'vla_gree.gree_node:main'),
)

RECORDER = NodeSpec('recorder', 'vla_bringup', 'recorder', 'vla_bringup.recorder_node:main')

PARAM_FILE_NAMES = ('plant.yaml', 'servo.yaml', 'ephemeris.yaml', 'gree.yaml', 'recorder.yaml')


def config_dir() -> Path:
    """Return the directory of the parameter YAML files.

    The source tree's ``config/`` is preferred so that edits take effect without a
    rebuild; an installed package falls back to ``share/vla_bringup/config``.
    """
    here = Path(__file__).resolve().parent.parent / 'config'
    if here.is_dir():
        return here
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('vla_bringup')) / 'config'


def default_param_files() -> List[Path]:
    """Return the parameter files every node is given (each node reads its own section)."""
    directory = config_dir()
    return [directory / name for name in PARAM_FILE_NAMES if (directory / name).is_file()]


def select_nodes(names: Sequence[str] = ()) -> List[NodeSpec]:
    """Return the node specs named in ``names`` (all of :data:`NODES` when empty).

    Raises
    ------
    ValueError
        If a name is not a node of the graph.
    """
    by_name = {spec.name: spec for spec in NODES + (RECORDER,)}
    if not names:
        return list(NODES)
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ValueError(f'unknown node(s) {unknown}; the graph has {sorted(by_name)}')
    return [by_name[n] for n in names]


def sim_time_parameters(real_time_factor: float = 1.0, start_unix_s: float = 0.0):
    """Return (parameters for every node, parameters for the plant) of simulated time.

    The plant publishes /clock and steps in lockstep with both servos (waiting up to 5 s of
    wall time for a late one), paced at ``real_time_factor`` simulated seconds per wall
    second (0: as fast as the servos answer) so that the nodes outside the lockstep keep up.
    ``start_unix_s`` (> 0) sets the UTC epoch of simulated time 0.
    """
    plant = {'sim_time': True, 'lockstep_timeout_s': 5.0,
             'max_real_time_factor': float(real_time_factor)}
    if start_unix_s > 0.0:
        plant['sim_start_unix_s'] = float(start_unix_s)
    return {'use_sim_time': True}, plant


def ros_args(spec: NodeSpec, namespace: str, param_files: Sequence[Path],
             overrides: Dict[str, object] = None) -> List[str]:
    """Build the ``--ros-args`` part of a node's command line.

    Parameters
    ----------
    spec : NodeSpec
        The node.
    namespace : str
        Namespace of the antenna graph, e.g. ``/ea01`` ('' or '/' for none).
    param_files : sequence of Path
        YAML parameter files, applied in order.
    overrides : dict, optional
        Parameters applied after the files (e.g. ``use_sim_time``).
    """
    args = ['--ros-args', '-r', f'__node:={spec.name}']
    if namespace and namespace != '/':
        args += ['-r', f'__ns:={namespace if namespace.startswith("/") else "/" + namespace}']
    for path in param_files:
        args += ['--params-file', str(path)]
    for key, value in {**spec.parameters, **(overrides or {})}.items():
        args += ['-p', f'{key}:={_param_literal(value)}']
    return args


def _param_literal(value: object) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return str(value)
