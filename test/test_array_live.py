"""The array controller live: two antenna graphs (composed, one process) and the array
controller (its own process), a subarray commanded through its service; each antenna
answers, the subarray comes on source, and a bad source changes nothing."""

import math
import time

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import String
from vla_interfaces.msg import ArrayStatus, Source
from vla_interfaces.srv import SetMode, SetSubarraySource

from conftest import spin_until
from vla_bringup import graph
from vla_bringup.runner import GraphProcesses
from vla_ephemeris import qos


def test_a_subarray_comes_on_source_and_a_bad_source_changes_nothing(ros_context, tmp_path):
    namespaces = ['/ar01', '/ar02']
    nodes = graph.select_nodes(['plant', 'supervisor', 'az_servo', 'el_servo', 'ephemeris'])
    entries = graph.plan(nodes, namespaces, graph.default_param_files(),
                         array=graph.array_parameters(namespaces, 'S=/ar01,/ar02'))
    procs = GraphProcesses(entries, tmp_path, layout='one-process')
    probe = Node('array_live_probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(probe)
    events, status = [], []
    probe.create_subscription(String, '/array/events', lambda m: events.append(m.data),
                              qos.COMMAND)
    probe.create_subscription(ArrayStatus, '/array/status', status.append, qos.LATCHED)
    array = probe.create_client(SetSubarraySource, '/array/set_source')
    modes = [probe.create_client(SetMode, f'{ns}/set_mode') for ns in namespaces]
    procs.start()
    try:
        assert sorted(procs.processes) == ['antenna_container', 'array_controller']
        assert spin_until(ex, lambda: array.service_is_ready()
                          and all(c.service_is_ready() for c in modes), 90.0)

        def call(client, request, timeout_s=10.0):
            future = client.call_async(request)
            assert spin_until(ex, future.done, timeout_s)
            return future.result()

        for c in modes:          # remote position once the supervisor's start-up hold ends
            deadline = time.monotonic() + 30.0
            while not call(c, SetMode.Request(axis=2, mode=6, requester=0)).success:
                assert time.monotonic() < deadline
                spin_until(ex, lambda: False, 0.5)
        # a fixed position 2 deg from where the antennas stand (az 0, el 90 deg)
        target = Source(name='near', frame=Source.FRAME_AZEL, az_rad=0.0,
                        el_rad=math.radians(88.0))
        r = call(array, SetSubarraySource.Request(subarray='S', source=target))
        assert r.success and list(r.accepted) == [True, True], r.message
        assert spin_until(ex, lambda: any('every antenna on source' in e for e in events),
                          120.0), events
        # each antenna's tracking error, from its servos' 1 Hz /diagnostics
        assert spin_until(ex, lambda: status and all(
            abs(a.az_error_rad) < 1e-3 and abs(a.el_error_rad) < 1e-3
            for a in status[-1].antennas), 5.0), status[-1:]
        n = len(events)
        bad = Source(name='bad', frame=Source.FRAME_HADEC, ha_rad=0.0, dec_rad=float('nan'))
        r = call(array, SetSubarraySource.Request(subarray='S', source=bad))
        assert not r.success and list(r.accepted) == [False, False]
        assert all(reason for reason in r.reasons), list(r.reasons)
        spin_until(ex, lambda: False, 3.0)     # the track in force goes on: still on source
        assert not any('off source' in e for e in events[n:]), events[n:]
    finally:
        codes = procs.stop()
        ex.shutdown()
        probe.destroy_node()
    assert all(c in (0, -2) for c in codes.values()), codes
