"""The antenna node graph as data: one description read by the launch file and the runner.

A full ROS 2 install starts the graph with ``ros2 launch vla_bringup antenna.launch.py``;
a pip-only install with ``python -m vla_bringup.runner``. Both build their processes from
:data:`NODES` and the parameter files of :func:`default_param_files`, so the two ways of
starting the graph cannot drift apart.
"""

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple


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
    node_class : str
        ``module:Class`` of the rclpy node, built in one process with others (composed).
    parameters : dict
        Parameters set on the command line in addition to the YAML files.
    """

    name: str
    package: str
    executable: str
    entry_point: str
    node_class: str
    parameters: Dict[str, object] = field(default_factory=dict)


NODES: Tuple[NodeSpec, ...] = (
    NodeSpec('plant', 'vla_plant', 'plant', 'vla_plant.plant_node:main',
             'vla_plant.plant_node:PlantNode'),
    NodeSpec('supervisor', 'vla_servo', 'supervisor', 'vla_servo.supervisor_node:main',
             'vla_servo.supervisor_node:SupervisorNode'),
    NodeSpec('az_servo', 'vla_servo', 'axis_servo', 'vla_servo.servo_node:main',
             'vla_servo.servo_node:ServoNode', {'axis': 'az'}),
    NodeSpec('el_servo', 'vla_servo', 'axis_servo', 'vla_servo.servo_node:main',
             'vla_servo.servo_node:ServoNode', {'axis': 'el'}),
    NodeSpec('ephemeris', 'vla_ephemeris', 'ephemeris', 'vla_ephemeris.ephemeris_node:main',
             'vla_ephemeris.ephemeris_node:EphemerisNode'),
    NodeSpec('gree', 'vla_gree', 'gree', 'vla_gree.gree_node:main',
             'vla_gree.gree_node:GreeNode'),
)

RECORDER = NodeSpec('recorder', 'vla_bringup', 'recorder', 'vla_bringup.recorder_node:main',
                    'vla_bringup.recorder_node:RecorderNode')
# The one simulated clock of a domain with several antennas (global: no namespace).
SIM_CLOCK = NodeSpec('sim_clock', 'vla_plant', 'sim_clock', 'vla_plant.sim_clock_node:main',
                     'vla_plant.sim_clock_node:SimClockNode')
# The central computer's array controller (global: it commands every antenna's namespace).
ARRAY = NodeSpec('array_controller', 'vla_ephemeris', 'array_controller',
                 'vla_ephemeris.array_node:main', 'vla_ephemeris.array_node:ArrayControllerNode')
# Every node of one or more antennas in one process (composed layout).
CONTAINER = NodeSpec('antenna_container', 'vla_bringup', 'antenna_container',
                     'vla_bringup.container:main', '')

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


def antenna_namespaces(count: int, first: str = '') -> List[str]:
    """Return the namespaces of ``count`` antennas: /ea01, /ea02, ... (VLA pad names).

    ``first`` (e.g. ``/ea01``), when given with ``count`` 1, is used as it is.
    """
    if not 1 <= count <= 99:
        raise ValueError(f'antennas = {count!r} must be in 1..99')
    if count == 1 and first:
        return ['/' + first.strip('/')]
    return [f'/ea{k:02d}' for k in range(1, count + 1)]


def plant_name(namespace: str) -> str:
    """Return the fully qualified name of the plant node in ``namespace``."""
    ns = namespace.strip('/')
    return f'/{ns}/plant' if ns else '/plant'


def sim_time_parameters(real_time_factor: float = 1.0, start_unix_s: float = 0.0,
                        namespaces: Sequence[str] = ('',)):
    """Return (parameters of every node, of the plants, of the sim_clock or None).

    One antenna: its plant is the clock; it publishes /clock and steps in lockstep with
    both servos (waiting up to 5 s of wall time for a late one). Several antennas in one
    domain: the sim_clock node publishes /clock and every plant follows it, answering each
    tick when its servos have. Either way simulated time is paced at ``real_time_factor``
    simulated seconds per wall second (0: as fast as the servos answer) so that the nodes
    outside the lockstep keep up. ``start_unix_s`` (> 0) sets the UTC epoch of simulated
    time 0.
    """
    pace = float(real_time_factor)
    if len(namespaces) <= 1:
        plant = {'sim_time': True, 'clock_source': 'self', 'lockstep_timeout_s': 5.0,
                 'max_real_time_factor': pace}
        if start_unix_s > 0.0:
            plant['sim_start_unix_s'] = float(start_unix_s)
        return {'use_sim_time': True}, plant, None
    plant = {'sim_time': True, 'clock_source': 'sim_clock', 'lockstep_timeout_s': 5.0}
    clock = {'plants': [plant_name(ns) for ns in namespaces], 'lockstep_timeout_s': 5.0,
             'max_real_time_factor': pace}
    if start_unix_s > 0.0:
        clock['sim_start_unix_s'] = float(start_unix_s)
    return {'use_sim_time': True}, plant, clock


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


@dataclass(frozen=True)
class NodeLaunch:
    """One node of a planned graph: spec, namespace, ``--ros-args`` and its own parameters.

    ``params`` are the parameters set after the YAML files (what ``args`` carries as
    ``-p``), for a launch file's ``parameters=[files..., params]``.
    """

    spec: NodeSpec
    namespace: str
    args: Tuple[str, ...]
    params: Dict[str, object] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """``/ea01/plant`` (or ``plant`` without a namespace): the node's unique name."""
        ns = self.namespace.strip('/')
        return f'/{ns}/{self.spec.name}' if ns else self.spec.name


def plan(specs: Sequence[NodeSpec], namespaces: Sequence[str] = ('',),
         param_files: Sequence[Path] = (), overrides: Dict[str, object] = None,
         per_node: Dict[str, dict] = None, sim_clock: Dict[str, object] = None,
         recorder: Dict[str, object] = None,
         array: Dict[str, object] = None) -> List[NodeLaunch]:
    """Plan the nodes of one or more antenna graphs, as the runner and the launch file start.

    Parameters
    ----------
    specs : sequence of NodeSpec
        The nodes of each antenna (the recorder excluded: it records every antenna).
    namespaces : sequence of str
        One per antenna (:func:`antenna_namespaces`).
    param_files : sequence of Path
        YAML parameter files given to every node.
    overrides : dict, optional
        Parameters set on every node after the files (``use_sim_time``).
    per_node : dict, optional
        ``{node name: {parameter: value}}`` applied to that node of every antenna.
    sim_clock : dict, optional
        Parameters of the sim_clock node; when given it is planned (global namespace).
    recorder : dict, optional
        Parameters of the recorder; when given one recorder is planned (global namespace
        for several antennas, so it records all of them; the antenna's namespace for one).
    array : dict, optional
        Parameters of the array controller (``subarrays``); when given it is planned
        (global namespace; :func:`array_parameters`).
    """
    overrides = dict(overrides or {})
    per_node = per_node or {}
    out = []

    def entry(spec: NodeSpec, ns: str, params: Dict[str, object]) -> NodeLaunch:
        return NodeLaunch(spec, ns, tuple(ros_args(spec, ns, param_files, params)),
                          {**spec.parameters, **params})

    for ns in namespaces:
        out.extend(entry(spec, ns, {**overrides, **per_node.get(spec.name, {})})
                   for spec in specs)
    if sim_clock is not None:
        out.append(entry(SIM_CLOCK, '', {**overrides, **sim_clock}))
    if array is not None:
        out.append(entry(ARRAY, '', {**overrides, **array}))
    if recorder is not None:
        out.append(entry(RECORDER, namespaces[0] if len(namespaces) == 1 else '',
                         {**overrides, **recorder}))
    return out


# The launch file's `array:=` words that mean no array controller.
NO_ARRAY = ('false', 'none', 'off', '')


def array_parameters(namespaces: Sequence[str], subarrays: str = '') -> Dict[str, object]:
    """The array controller's parameters: ``subarrays`` as ``A=/ea01,/ea02;B=/ea03``, or
    (empty) every antenna in one subarray named ``all``."""
    entries = [e.strip() for e in subarrays.split(';') if e.strip()] if subarrays else \
        ['all=' + ','.join(namespaces)]
    return {'subarrays': entries}


# The launch file's `record:=` words that mean no recorder: `ros2 launch` refuses an empty
# value (`record:=` is a "malformed launch argument"), so "off" needs a word.
NO_RECORDING = ('false', 'none', 'off', '')


def recorder_parameters(record: str) -> Optional[Dict[str, object]]:
    """The recorder's parameters for a launch ``record:=`` value, or None for no recorder.

    'false' (the default), 'none' or 'off': no recorder; 'true': record into the recorder's
    own default directory (bags/vla_<UTC date-time>); anything else: that bag directory.
    """
    word = record.strip()
    if word.lower() in NO_RECORDING:
        return None
    return {'bag_path': '' if word.lower() == 'true' else word}


# The graph's DDS transports (dds_environment). 'udp' is the default: over FastDDS' shared
# memory, a process killed while its listener holds its port's interprocess mutex stalls
# every writer to that port in publish() for FastDDS' compiled 1 s lock timeout, so one
# crashed node would stall its peers (the supervisor's drive enable, the other axis).
DDS_TRANSPORTS = ('udp', 'shm')
UDP_LOCALHOST_PROFILE = 'fastdds_udp_localhost.xml'


def dds_environment(transport: str, environ: Optional[Dict[str, str]] = None
                    ) -> Dict[str, str]:
    """The environment variables that give the graph's processes ``transport``.

    'shm': none (FastDDS' default: shared memory between processes of one host, UDP
    between hosts). 'udp': UDPv4 only. rmw_fastrtps adds a shared-memory transport to
    every participant when ROS_AUTOMATIC_DISCOVERY_RANGE is LOCALHOST, so for that range
    the range becomes SYSTEM_DEFAULT and the FastDDS profile :data:`UDP_LOCALHOST_PROFILE`
    keeps discovery and data on the loopback interface (the same reach as LOCALHOST); for
    any other range FASTDDS_BUILTIN_TRANSPORTS=UDPv4. A FastDDS profile or builtin
    transport the user set is left as it is.
    """
    if transport not in DDS_TRANSPORTS:
        raise ValueError(f'dds transport {transport!r}: one of {", ".join(DDS_TRANSPORTS)}')
    env = os.environ if environ is None else environ
    if transport == 'shm' or env.get('FASTRTPS_DEFAULT_PROFILES_FILE') or \
            env.get('FASTDDS_BUILTIN_TRANSPORTS'):
        return {}
    if env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip().upper() == 'LOCALHOST':
        return {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT',
                'FASTRTPS_DEFAULT_PROFILES_FILE': str(config_dir() / UDP_LOCALHOST_PROFILE)}
    return {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}


LAYOUTS = ('per-node', 'per-antenna', 'one-process')
# Outside the antenna's container in the per-antenna layout (see process_groups).
PER_ANTENNA_OWN_PROCESS = ('ephemeris',)


@dataclass(frozen=True)
class ProcessGroup:
    """The nodes one process runs: one node as ``ros2 run`` starts it, or a container."""

    label: str
    entries: Tuple[NodeLaunch, ...]
    composed: bool


def process_groups(entries: Sequence[NodeLaunch], layout: str = 'per-node',
                   antennas_per_process: int = 0) -> List[ProcessGroup]:
    """Group planned nodes into processes, as the runner and the launch file start them.

    ``per-node``: one process per node (the default, what ``ros2 run`` does).
    ``per-antenna``: one ``antenna_container`` per namespace with the antenna's real-time
    nodes (plant, servos, supervisor, GREE), so their 50 Hz messages stay inside the process
    (FastDDS intra-process delivery) while the antennas use every core; the ephemeris (the
    VLA's central computer) keeps its own process, since planning a source takes a third of
    a second of CPU in one callback, which would stall the antenna's loops beside it.
    ``one-process``: one container for every node of every antenna and the sim_clock;
    with ``antennas_per_process`` M > 0, one container per M antennas in their order
    (``antenna_container``, ``antenna_container_2``, ...; the sim_clock in the first), so
    that each executor thread has a core of its own (one container's executor is one
    thread: 8 antennas in one process left 38 Hz of the 50 Hz sensors). In
    every layout the recorder keeps its own process (a fault in the graph cannot lose the
    recording), and so does the array controller (a command waits up to its
    ``answer_timeout_s`` for the antennas' answers, which would stall the loops beside
    it). Sim time with several antennas (a sim_clock) runs per-node or one-process: with
    the plants in per-antenna containers the sim_clock, in its own process, gets their
    answers late (measured: 2 ticks/s instead of 50, cause not found), so that is refused.
    """
    if layout not in LAYOUTS:
        raise ValueError(f'layout {layout!r} is not one of {LAYOUTS}')
    if not (isinstance(antennas_per_process, int) and antennas_per_process >= 0):
        raise ValueError(f'antennas_per_process={antennas_per_process!r} must be an '
                         'integer >= 0')
    if antennas_per_process and layout != 'one-process':
        raise ValueError('antennas_per_process groups the one-process layout only')
    if layout == 'per-antenna' and any(e.spec.name == SIM_CLOCK.name for e in entries):
        raise ValueError('layout per-antenna runs live time or one antenna in sim time; '
                         'several antennas in sim time: per-node or one-process')
    own = {RECORDER.name, ARRAY.name} | (set(PER_ANTENNA_OWN_PROCESS)
                                         if layout == 'per-antenna' else set())
    alone = [e for e in entries if layout == 'per-node' or e.spec.name in own]
    groups: Dict[str, List[NodeLaunch]] = {}
    order: List[str] = []                  # the antennas' namespaces as planned
    for e in entries:
        if e not in alone:
            ns = e.namespace.strip('/')
            if ns and ns not in order:
                order.append(ns)
            key = f'/{ns}/{CONTAINER.name}' if layout == 'per-antenna' and ns else \
                CONTAINER.name
            if antennas_per_process and ns and order.index(ns) >= antennas_per_process:
                key = f'{CONTAINER.name}_{order.index(ns) // antennas_per_process + 1}'
            groups.setdefault(key, []).append(e)
    out = [ProcessGroup(label, tuple(group), True) for label, group in groups.items()]
    return out + [ProcessGroup(e.label, (e,), False) for e in alone]


def container_entries(entries: Sequence[NodeLaunch]) -> List[Dict[str, object]]:
    """The ``--entries-json`` payload of :mod:`vla_bringup.container` for ``entries``."""
    return [{'node_class': e.spec.node_class, 'label': e.label, 'args': list(e.args)}
            for e in entries]


_YAML_SPECIAL = set(",:[]{}#&*!|>'\"%@`")


def _param_literal(value: object, in_list: bool = False) -> str:
    # the -p name:=value text, which ROS parses as YAML: a string that YAML would read
    # otherwise (a leading '/', a comma or colon, or any string in a list) is quoted
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(_param_literal(v, True) for v in value) + ']'
    if isinstance(value, str) and (in_list or value.startswith('/')
                                   or _YAML_SPECIAL & set(value)):
        return "'" + value.replace("'", "''") + "'"
    return str(value)
