"""Stow live (issue 12 items 2 and 3): two antenna graphs (composed, one process) and the
array controller (its own process, ``resume_after_stow``) tracking a fixed position 1 deg
from the zenith. A wind ramp on both plants stows both antennas within their slew time;
once the wind has fallen for the hysteresis the array controller releases them and they
come back on source. Then the array controller is frozen (SIGSTOP: its heartbeat stops):
both antennas hold at T1, stow at T2, and are released when it is thawed. Last, an
operator stows the subarray through the array controller (which does not release that
stow by itself) and releases it.

The times are printed (``pytest -s``) for the closing note."""

import math
import os
import signal
import time

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import String
from vla_interfaces.msg import AntennaStatus, AxisStatus, Source
from vla_interfaces.srv import SetMode, SetSubarraySource, SetSubarrayStow

from conftest import spin_until
from test_stow import slew_time_s
from vla_bringup import graph
from vla_bringup.runner import GraphProcesses
from vla_ephemeris import qos

NAMESPACES = ['/st01', '/st02']
STOW = {'wind_holdoff_s': 2.0, 'wind_resume_hold_s': 5.0, 'heartbeat_hold_s': 3.0,
        'heartbeat_stow_s': 8.0}
EL0_DEG = 89.0
DEG_MIN = math.radians(1.0) / 60.0


def _double(name: str, value: float) -> Parameter:
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                     double_value=float(value)))


def test_wind_and_a_lost_heartbeat_stow_the_antennas_and_they_resume(ros_context, tmp_path):
    nodes = graph.select_nodes(['plant', 'supervisor', 'az_servo', 'el_servo', 'ephemeris'])
    array = graph.array_parameters(NAMESPACES, 'S=/st01,/st02')
    array['resume_after_stow'] = True
    entries = graph.plan(nodes, NAMESPACES, graph.default_param_files(), array=array,
                         per_node={'plant': {'el0_rad': math.radians(EL0_DEG),
                                             'anemometer_window_s': 3.0},
                                   'supervisor': STOW})
    procs = GraphProcesses(entries, tmp_path, layout='one-process')
    probe = Node('stow_live_probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(probe)
    events, status = [], {}
    probe.create_subscription(String, '/array/events', lambda m: events.append(m.data),
                              qos.COMMAND)
    for ns in NAMESPACES:
        probe.create_subscription(AntennaStatus, f'{ns}/antenna_status',
                                  lambda m, ns=ns: status.__setitem__(ns, m), qos.LATCHED)
    set_source = probe.create_client(SetSubarraySource, '/array/set_source')
    stow_all = probe.create_client(SetSubarrayStow, '/array/set_stow')
    modes = [probe.create_client(SetMode, f'{ns}/set_mode') for ns in NAMESPACES]
    plants = [probe.create_client(SetParameters, f'{ns}/plant/set_parameters')
              for ns in NAMESPACES]

    def call(client, request, timeout_s=10.0):
        future = client.call_async(request)
        assert spin_until(ex, future.done, timeout_s)
        return future.result()

    def all_status(pred):
        return len(status) == 2 and all(pred(s) for s in status.values())

    def wind(mean, gust):
        for c in plants:
            r = call(c, SetParameters.Request(parameters=[
                _double('wind.mean_speed_m_s', mean), _double('wind.gust_speed_m_s', gust)]))
            assert all(x.successful for x in r.results), r.results

    def on_source_events():
        return sum('every antenna on source' in e for e in events)

    procs.start()
    try:
        assert spin_until(ex, lambda: set_source.service_is_ready()
                          and all(c.service_is_ready() for c in modes + plants), 90.0)
        for c in modes:
            deadline = time.monotonic() + 30.0
            while not call(c, SetMode.Request(axis=2, mode=6, requester=0)).success:
                assert time.monotonic() < deadline
                spin_until(ex, lambda: False, 0.5)
        target = Source(name='near_zenith', frame=Source.FRAME_AZEL, az_rad=0.0,
                        el_rad=math.radians(EL0_DEG))
        assert call(set_source, SetSubarraySource.Request(subarray='S', source=target)).success
        assert spin_until(ex, lambda: on_source_events() == 1, 60.0), events
        assert all_status(lambda s: s.contact == AntennaStatus.CONTACT_OK)

        # the wind ramp: 15, 18, 21 mph (gusts 6 mph above), 2 s a step
        t_ramp = time.monotonic()
        for mean in (6.7, 8.0, 9.4):
            wind(mean, mean + 2.7)
            spin_until(ex, lambda: False, 2.0)
        assert spin_until(ex, lambda: all_status(
            lambda s: s.stow_state != AntennaStatus.STOW_NONE), 20.0), status
        t_stow = time.monotonic()
        assert all_status(lambda s: s.stow_causes == AntennaStatus.STOW_CAUSE_WIND)
        assert spin_until(ex, lambda: all_status(
            lambda s: s.stow_state == AntennaStatus.STOW_STOWED), 90.0), status
        t_stowed = time.monotonic()
        slew = slew_time_s(math.radians(90.0 - EL0_DEG), 20 * DEG_MIN, 15 * DEG_MIN / 60)
        print(f'\nwind: stow decided {t_stow - t_ramp:.1f} s after the ramp began; '
              f'stowed {t_stowed - t_stow:.1f} s later (slew time {slew:.1f} s)')
        assert t_stowed - t_stow <= slew + 2.0 + 1.0 + 3.0    # smoothing, settle, status
        for s in status.values():
            assert s.el_brakes_set and s.az_brakes_set
            assert s.el_interlocks & AxisStatus.INTERLOCK_STOW

        wind(3.0, 5.0)
        t_calm = time.monotonic()
        assert spin_until(ex, lambda: on_source_events() == 2, 60.0), events
        t_back = time.monotonic()
        print(f'wind fallen: back on source {t_back - t_calm:.1f} s later (window 3 s, '
              f'resume hold {STOW["wind_resume_hold_s"]:.0f} s)')
        # on source only once the slew back from the zenith has ended (the servos say so)
        assert t_back - t_calm >= STOW['wind_resume_hold_s'] + 0.8 * slew
        assert sum('stow released' in e for e in events) == 2, events

        # the heartbeat cut: the array controller frozen
        pid = procs.processes['array_controller'].pid
        os.killpg(pid, signal.SIGSTOP)
        t_cut = time.monotonic()
        try:
            assert spin_until(ex, lambda: all_status(
                lambda s: s.contact == AntennaStatus.CONTACT_HOLD
                and s.el_mode == AxisStatus.MODE_STANDBY), 10.0), status
            t_hold = time.monotonic()
            assert spin_until(ex, lambda: all_status(
                lambda s: s.stow_causes & AntennaStatus.STOW_CAUSE_CONTACT), 15.0), status
            t_lost = time.monotonic()
            assert spin_until(ex, lambda: all_status(
                lambda s: s.stow_state == AntennaStatus.STOW_STOWED), 60.0), status
            t_stowed = time.monotonic()
        finally:
            os.killpg(pid, signal.SIGCONT)
        print(f'heartbeat cut: held after {t_hold - t_cut:.1f} s (T1 '
              f'{STOW["heartbeat_hold_s"]:.0f} s), stowing after {t_lost - t_cut:.1f} s (T2 '
              f'{STOW["heartbeat_stow_s"]:.0f} s), stowed {t_stowed - t_lost:.1f} s later')
        assert STOW['heartbeat_hold_s'] - 1.5 <= t_hold - t_cut <= STOW['heartbeat_hold_s'] + 2
        assert STOW['heartbeat_stow_s'] - 1.5 <= t_lost - t_cut <= STOW['heartbeat_stow_s'] + 2
        t_thaw = time.monotonic()
        assert spin_until(ex, lambda: on_source_events() == 3, 60.0), events
        print(f'heartbeat back: on source {time.monotonic() - t_thaw:.1f} s later')
        # not before the slew back: the thawed controller takes its backlog oldest first,
        # and judges each report by its stamp (once it read on source 0.3 s after the thaw
        # from reports sampled before its freeze)
        assert time.monotonic() - t_thaw >= 0.8 * slew, events

        # an operator's stow of the whole subarray, and its release, through the array
        r = call(stow_all, SetSubarrayStow.Request(subarray='S', stow=True))
        assert r.success and list(r.accepted) == [True, True], r.message
        assert spin_until(ex, lambda: all_status(
            lambda s: s.stow_causes == AntennaStatus.STOW_CAUSE_OPERATOR), 5.0), status
        r = call(stow_all, SetSubarrayStow.Request(subarray='nope', stow=True))
        assert not r.success and 'known: S' in r.message
        spin_until(ex, lambda: False, 3.0)      # resume_after_stow leaves an operator's stow
        assert all_status(lambda s: s.stow_state != AntennaStatus.STOW_NONE)
        r = call(stow_all, SetSubarrayStow.Request(subarray='S', stow=False))
        assert r.success and list(r.accepted) == [True, True], r.message
        assert spin_until(ex, lambda: all_status(
            lambda s: s.stow_state == AntennaStatus.STOW_NONE), 5.0), status
    finally:
        codes = procs.stop()
        ex.shutdown()
        probe.destroy_node()
    assert all(c in (0, -2) for c in codes.values()), codes
