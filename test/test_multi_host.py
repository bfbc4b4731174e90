"""Across hosts (issue 12 item 5): three antenna graphs in three Linux network namespaces
(stand-ins for hosts) and the array controller with a probe in a fourth, on one DDS domain,
FastDDS over UDPv4 through a bridge (shared memory does not cross namespaces). The probe
commands the subarray and waits for it on source (test/mh_probe.py)."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[1]
ENV = str(TOP / 'tools' / 'vla-env')


def _ip(*args):
    subprocess.run(['ip', *args], check=True, capture_output=True, timeout=20)


@pytest.fixture
def hosts():
    """Four namespaces on one bridge, 10.201.<tag>.1-4/24; removed afterwards."""
    tag = os.getpid() % 250
    names = [f'vh{tag}_{i}' for i in range(1, 5)]
    bridge = f'vb{tag}'
    made = []
    try:
        _ip('link', 'add', bridge, 'type', 'bridge')
        made.append(('link', bridge))
        _ip('link', 'set', bridge, 'up')
        for i, ns in enumerate(names, 1):
            _ip('netns', 'add', ns)
            made.append(('netns', ns))
            veth = f'vv{tag}_{i}'
            _ip('link', 'add', veth, 'type', 'veth', 'peer', 'name', 'eth0', 'netns', ns)
            _ip('link', 'set', veth, 'master', bridge, 'up')
            _ip('-n', ns, 'addr', 'add', f'10.201.{tag}.{i}/24', 'dev', 'eth0')
            _ip('-n', ns, 'link', 'set', 'eth0', 'up', 'multicast', 'on')
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
            _ip('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', 'eth0')
    except (OSError, subprocess.SubprocessError) as exc:
        for kind, name in reversed(made):
            subprocess.run(['ip', kind, 'del', name], capture_output=True)
        pytest.skip(f'no network namespaces here ({exc})')
    yield names
    for kind, name in reversed(made):
        subprocess.run(['ip', kind, 'del', name], capture_output=True)


def _host_env():
    env = {k: v for k, v in os.environ.items()
           if k not in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'FASTRTPS_DEFAULT_PROFILES_FILE',
                        'FASTDDS_BUILTIN_TRANSPORTS')}
    # hosts on one subnet; FastDDS over UDPv4 only (the runner sets it the same way)
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET', FASTDDS_BUILTIN_TRANSPORTS='UDPv4')
    return env


def test_three_antennas_on_three_hosts_tracked_from_a_fourth(hosts, tmp_path):
    env = _host_env()
    antennas = ['/mh1', '/mh2', '/mh3']
    procs = []

    def start(host, *cmd, log):
        out = open(tmp_path / log, 'w')
        procs.append(subprocess.Popen(['ip', 'netns', 'exec', host, *cmd], env=env, cwd=TOP,
                                      stdout=out, stderr=subprocess.STDOUT,
                                      start_new_session=True))
    try:
        for host, ns in zip(hosts, antennas):
            start(host, ENV, 'python', '-m', 'vla_bringup.runner', '--ns', ns,
                  '--one-process', '--nodes', 'plant,supervisor,az_servo,el_servo,ephemeris',
                  log=f'{ns[1:]}.log')
        start(hosts[3], ENV, 'python', '-c',
              'from vla_ephemeris.array_node import main; main()', '--ros-args', '-p',
              f"subarrays:=['M={','.join(antennas)}']", log='array.log')
        probe = subprocess.run(['ip', 'netns', 'exec', hosts[3], ENV, 'python',
                                str(TOP / 'test' / 'mh_probe.py'), 'M', ','.join(antennas)],
                               env=env, cwd=TOP, capture_output=True, text=True, timeout=300)
        lines = [ln for ln in probe.stdout.splitlines() if ln.startswith('{')]
        assert lines, probe.stdout[-2000:] + probe.stderr[-2000:]
        result = json.loads(lines[-1])
        print(json.dumps(result))
        assert result['discovered'], result
        assert result['accepted'] == [True, True, True], result
        assert result['on_source'], result
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
    sys.stdout.flush()
