"""The graph description, the runner's command lines and the launch file agree."""

import ast
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vla_bringup import graph
from vla_bringup.runner import GraphProcesses, node_command

TOP = Path(__file__).resolve().parents[1]


def test_every_node_has_an_installed_entry_point_that_guards_its_import():
    # finding (issue 13): the `ros2 run` executables imported their node module directly,
    # so a Ctrl-C in ros2 launch's first seconds ended them with -2; each now runs its
    # node's entry point through vla_common.entry.run, as the runner does
    import importlib
    setup_text = {p.parent.name: p.read_text() for p in (TOP / 'src').glob('*/setup.py')}
    for spec in graph.NODES + (graph.RECORDER, graph.SIM_CLOCK, graph.CONTAINER, graph.ARRAY):
        entry = f"'{spec.executable} = {spec.package}.console:{spec.executable}'"
        assert entry in setup_text[spec.package], f'{spec.name}: {entry} not in setup.py'
        console = importlib.import_module(f'{spec.package}.console')
        assert getattr(console, spec.executable).target == spec.entry_point


def test_a_launch_record_word_chooses_the_recorder():
    # finding (issue 11): `record:=` cannot be left empty (ros2 launch refuses "name:=")
    for word in ('false', 'None', 'off', ''):
        assert graph.recorder_parameters(word) is None
    assert graph.recorder_parameters('true') == {'bag_path': ''}
    assert graph.recorder_parameters(' out/bag1 ') == {'bag_path': 'out/bag1'}


def test_ros_args_namespace_params_and_overrides():
    spec = graph.select_nodes(['az_servo'])[0]
    args = graph.ros_args(spec, 'ea01', [Path('/x/servo.yaml')], {'use_sim_time': True})
    assert args[:3] == ['--ros-args', '-r', '__node:=az_servo']
    assert '__ns:=/ea01' in args
    assert args[args.index('--params-file') + 1] == '/x/servo.yaml'
    assert 'axis:=az' in args and 'use_sim_time:=true' in args


def test_no_namespace_for_root():
    spec = graph.select_nodes(['plant'])[0]
    assert not any(a.startswith('__ns:=') for a in graph.ros_args(spec, '/', []))


def test_unknown_node_is_refused_with_the_valid_names():
    with pytest.raises(ValueError, match='unknown node.*plant'):
        graph.select_nodes(['plnat'])


def test_param_files_exist_and_are_ros_params_files():
    import yaml
    files = graph.default_param_files()
    assert files, 'no parameter YAML found'
    for path in files:
        doc = yaml.safe_load(path.read_text())
        for key, section in doc.items():
            assert key.startswith('/**/'), f'{path.name}: {key} does not match any namespace'
            assert 'ros__parameters' in section, f'{path.name}: {key}'


def test_sim_time_parameters_put_every_node_on_the_plant_clock():
    everyone, plant, clock = graph.sim_time_parameters(0.5, 1.8e9)
    assert everyone == {'use_sim_time': True} and clock is None
    assert plant['sim_time'] is True and plant['max_real_time_factor'] == 0.5
    assert plant['clock_source'] == 'self'
    assert plant['sim_start_unix_s'] == 1.8e9 and plant['lockstep_timeout_s'] > 0.05
    # Every plant parameter set here is one the plant node declares.
    import yaml
    declared = yaml.safe_load((graph.config_dir() / 'plant.yaml').read_text())
    assert set(plant) <= set(declared['/**/plant']['ros__parameters'])


def test_several_antennas_share_one_sim_clock():
    namespaces = graph.antenna_namespaces(3)
    assert namespaces == ['/ea01', '/ea02', '/ea03']
    everyone, plant, clock = graph.sim_time_parameters(0.0, 1.8e9, namespaces)
    assert plant['clock_source'] == 'sim_clock' and 'max_real_time_factor' not in plant
    assert clock['plants'] == ['/ea01/plant', '/ea02/plant', '/ea03/plant']
    assert clock['sim_start_unix_s'] == 1.8e9 and clock['max_real_time_factor'] == 0.0
    entries = graph.plan(graph.NODES, namespaces, [], everyone, {'plant': plant}, clock,
                         {'bag_path': '/tmp/b'})
    labels = [e.label for e in entries]
    assert len(labels) == len(set(labels)) == 3 * len(graph.NODES) + 2
    assert '/ea02/el_servo' in labels and 'sim_clock' in labels and 'recorder' in labels
    clock_args = next(e for e in entries if e.spec is graph.SIM_CLOCK).args
    assert "plants:=['/ea01/plant', '/ea02/plant', '/ea03/plant']" in clock_args
    assert '__ns:=/ea03' in next(e for e in entries if e.label == '/ea03/plant').args


def test_antenna_namespaces_refuse_a_bad_count():
    assert graph.antenna_namespaces(1, 'ea07') == ['/ea07']
    for bad in (0, 100):
        with pytest.raises(ValueError, match='antennas'):
            graph.antenna_namespaces(bad)


def test_node_command_runs_the_entry_point():
    entry = graph.plan(graph.select_nodes(['plant']), ['/ea01'])[0]
    cmd = node_command(entry)
    assert cmd[0] == sys.executable and 'vla_plant.plant_node' in cmd[2]
    assert cmd[3] == '--ros-args'


def test_one_process_layout_composes_all_but_the_recorder():
    entries = graph.plan(graph.NODES, ['/ea01', '/ea02'], recorder={'bag_path': '/tmp/b'})
    commands = GraphProcesses(entries, layout='one-process').commands()
    assert set(commands) == {'antenna_container', 'recorder'}
    assert 'vla_bringup.container' in commands['antenna_container'][2]


def test_one_process_layout_groups_antennas_per_process():
    namespaces = [f'/ea{i:02d}' for i in range(1, 6)]
    _, plant, clock = graph.sim_time_parameters(0.0, 0.0, namespaces)
    entries = graph.plan(graph.NODES, namespaces, per_node={'plant': plant}, sim_clock=clock,
                         array=graph.array_parameters(namespaces))
    groups = {g.label: g for g in graph.process_groups(entries, 'one-process', 2)}
    assert set(groups) == {'antenna_container', 'antenna_container_2', 'antenna_container_3',
                           'array_controller'}
    members = {label: sorted({e.namespace for e in g.entries})
               for label, g in groups.items()}
    assert members['antenna_container'] == ['', '/ea01', '/ea02']     # with the sim_clock
    assert members['antenna_container_2'] == ['/ea03', '/ea04']
    assert members['antenna_container_3'] == ['/ea05']
    placed = [e for g in groups.values() for e in g.entries]
    assert sorted(e.label for e in placed) == sorted(e.label for e in entries)
    for bad, layout in ((-1, 'one-process'), (2, 'per-node'), (1.5, 'one-process')):
        with pytest.raises(ValueError, match='antennas_per_process'):
            graph.process_groups(entries, layout, bad)
    from vla_bringup.runner import parse_args
    args = parse_args(['--antennas', '8', '--one-process', '--antennas-per-process', '4'])
    assert (args.layout, args.antennas_per_process) == ('one-process', 4)


def test_per_antenna_layout_gives_each_antenna_one_container():
    entries = graph.plan(graph.NODES, ['/ea01', '/ea02'], recorder={'bag_path': '/tmp/b'})
    groups = {g.label: g for g in graph.process_groups(entries, 'per-antenna')}
    assert set(groups) == {'/ea01/antenna_container', '/ea02/antenna_container',
                           '/ea01/ephemeris', '/ea02/ephemeris', 'recorder'}
    for ns in ('/ea01', '/ea02'):
        g = groups[f'{ns}/antenna_container']
        assert g.composed and {e.namespace for e in g.entries} == {ns}
        assert {e.spec.name for e in g.entries} == {s.name for s in graph.NODES} - {
            'ephemeris'}
    assert not any(groups[n].composed for n in ('recorder', '/ea01/ephemeris'))
    with pytest.raises(ValueError, match='layout'):
        graph.process_groups(entries, 'per-host')
    # every node in exactly one process, whatever the layout; sim_clock only where it works
    _, plant, clock = graph.sim_time_parameters(0.0, 0.0, ['/ea01', '/ea02'])
    sim = graph.plan(graph.NODES, ['/ea01', '/ea02'], per_node={'plant': plant},
                     sim_clock=clock)
    for layout in graph.LAYOUTS:
        for planned in (entries, sim):
            if planned is sim and layout == 'per-antenna':
                with pytest.raises(ValueError, match='sim time'):
                    graph.process_groups(planned, layout)
                continue
            placed = [e for g in graph.process_groups(planned, layout) for e in g.entries]
            assert sorted(e.label for e in placed) == sorted(e.label for e in planned)


def test_the_array_controller_is_planned_global_and_in_its_own_process():
    from vla_bringup.runner import parse_args, plan_from_args
    entries = plan_from_args(parse_args(['--antennas', '3', '--array']))
    arrays = [e for e in entries if e.spec.name == 'array_controller']
    assert len(arrays) == 1 and arrays[0].namespace == ''
    assert arrays[0].params['subarrays'] == ['all=/ea01,/ea02,/ea03']
    split = plan_from_args(parse_args(['--antennas', '3', '--array', 'A=/ea01,/ea02; B=/ea03']))
    assert [e.params['subarrays'] for e in split if e.spec.name == 'array_controller'] == [
        ['A=/ea01,/ea02', 'B=/ea03']]
    assert not any(e.spec.name == 'array_controller'
                   for e in plan_from_args(parse_args(['--antennas', '2'])))
    for layout in graph.LAYOUTS:       # a command waits for answers: never beside the loops
        group = [g for g in graph.process_groups(entries, layout)
                 if any(e.spec.name == 'array_controller' for e in g.entries)]
        assert len(group) == 1 and not group[0].composed
    # the launch file's array:= words
    assert graph.array_parameters(['/ea01', '/ea02']) == {'subarrays': ['all=/ea01,/ea02']}
    assert 'false' in graph.NO_ARRAY and 'off' in graph.NO_ARRAY


def test_launch_file_uses_the_graph_description():
    tree = ast.parse((TOP / 'src/vla_bringup/launch/antenna.launch.py').read_text())
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                and node.module == 'vla_bringup.graph' for alias in node.names}
    assert {'NODES', 'default_param_files', 'sim_time_parameters', 'dds_environment',
            'array_parameters'} <= imported
    assert any(isinstance(n, ast.FunctionDef) and n.name == 'generate_launch_description'
               for n in tree.body)


def test_graph_processes_stop_leaves_no_process(tmp_path):
    """SIGINT reaches a child that ignores it; SIGTERM/SIGKILL follow and nothing is left."""
    spec = graph.NodeSpec('sleeper', 'none', 'none', 'time:sleep', '')
    procs = GraphProcesses(graph.plan([spec]), log_dir=tmp_path)
    # node_command would run time.sleep(--ros-args ...); start a stubborn child instead.
    procs.processes['sleeper'] = subprocess.Popen(
        [sys.executable, '-c', 'import signal, time; signal.signal(signal.SIGINT, '
         'signal.SIG_IGN); time.sleep(60)'], start_new_session=True)
    time.sleep(0.3)
    codes = procs.stop(timeout_s=0.5)
    assert codes['sleeper'] == -signal.SIGTERM
    assert procs.processes['sleeper'].poll() is not None


def test_runner_refuses_an_existing_bag_and_unknown_nodes(tmp_path, capsys):
    from vla_bringup import runner
    existing = tmp_path / 'bag1'
    existing.mkdir()
    assert runner.main(['--record', str(existing)]) == 2
    assert 'refusing to overwrite' in capsys.readouterr().err
    assert list(existing.iterdir()) == []
    assert runner.main(['--nodes', 'plant,nosuchnode']) == 2
    assert 'nosuchnode' in capsys.readouterr().err


def test_the_dds_transport_words_set_the_environment():
    # 'udp' on LOCALHOST: rmw_fastrtps adds shared memory to every participant for that
    # range, so the range goes to SYSTEM_DEFAULT with the loopback-only UDP profile
    import xml.etree.ElementTree as ET
    env = graph.dds_environment('udp', {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
    root = ET.parse(env['FASTRTPS_DEFAULT_PROFILES_FILE']).getroot()
    text = ET.tostring(root, encoding='unicode')
    assert 'UDPv4' in text and '127.0.0.1' in text and 'SHM' not in text
    assert any(e.tag.endswith('useBuiltinTransports') and e.text == 'false'
               for e in root.iter())
    assert graph.dds_environment('udp', {}) == {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
    assert graph.dds_environment('udp', {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}) == {
        'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
    assert graph.dds_environment('shm', {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}) == {}
    mine = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
            'FASTRTPS_DEFAULT_PROFILES_FILE': '/etc/my_profile.xml'}
    assert graph.dds_environment('udp', mine) == {}       # the user's profile stays
    with pytest.raises(ValueError, match='one of udp, shm'):
        graph.dds_environment('tcp', {})
    with pytest.raises(ValueError, match='one of udp, shm'):
        GraphProcesses(graph.plan([graph.SIM_CLOCK]), dds_transport='tcp')


def _dds_threads(pid: int, timeout_s: float = 20.0) -> set:
    """The FastDDS transport threads' names of ``pid`` once its participant is up."""
    deadline = time.monotonic() + timeout_s
    names = set()
    while time.monotonic() < deadline and not any(n.startswith('dds.udp') for n in names):
        time.sleep(0.2)
        names = set()
        for comm in Path(f'/proc/{pid}/task').glob('*/comm'):
            try:
                names.add(comm.read_text().strip())
            except OSError:
                pass
    return names


@pytest.mark.parametrize('transport', graph.DDS_TRANSPORTS)
def test_a_graph_process_runs_on_its_dds_transport(transport, tmp_path):
    # finding (issue 13): a node killed by SIGKILL while its shared-memory listener held
    # its port's mutex stalled every writer to it for 1 s; on 'udp' no process of the
    # graph has a shared-memory port (FastDDS names its listener threads dds.shm.<port>)
    procs = GraphProcesses(graph.plan([graph.SIM_CLOCK]), log_dir=tmp_path,
                           dds_transport=transport)
    procs.start()
    try:
        names = _dds_threads(next(iter(procs.processes.values())).pid)
    finally:
        procs.stop()
    assert any(n.startswith('dds.udp') for n in names), names
    has_shm = any(n.startswith('dds.shm') for n in names)
    assert has_shm == (transport == 'shm'), names


def test_the_graph_stands_by_only_with_the_supervisor_and_both_servos_in_standby():
    from vla_bringup.demo_node import standing_by
    from vla_interfaces.msg import AntennaStatus, AxisStatus
    sb, off = AxisStatus.MODE_STANDBY, AxisStatus.MODE_POWER_OFF
    both = AntennaStatus(az_mode=sb, el_mode=sb)
    assert standing_by(both, {'az': sb, 'el': sb})
    # a servo that has not heard the supervisor (CI: still power off), or not reported
    assert not standing_by(both, {'az': sb, 'el': off})
    assert not standing_by(both, {'az': sb, 'el': None})
    assert not standing_by(None, {'az': sb, 'el': sb})
    assert not standing_by(AntennaStatus(az_mode=sb, el_mode=off), {'az': sb, 'el': sb})


def test_the_demos_track_window_is_elapsed_time_whatever_the_system_clock_does(ros_context):
    # the node's ROS clock stepped 100 s forward 0.1 s into a 0.5 s window (through rclpy's
    # time override, as a step of the system clock is to it): the window still lasts 0.5 s;
    # on the ROS clock it ended at the step
    import time

    import rclpy
    from conftest import step_ros_clock
    from rclpy.executors import SingleThreadedExecutor
    from vla_bringup.demo_node import _wait_clock
    from vla_common.spin import interval_clock

    node = rclpy.create_node('demo_window', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)

    class _Alive:
        @staticmethod
        def dead():
            return []
    stepped = []

    def step():
        if not stepped:
            stepped.append(step_ros_clock(node, 100.0))
    node.create_timer(0.1, step, clock=interval_clock(node))
    try:
        t0 = time.monotonic()
        _wait_clock(ex, node, 0.5, _Alive())
        assert stepped and time.monotonic() - t0 >= 0.45
    finally:
        ex.shutdown()
        node.destroy_node()
