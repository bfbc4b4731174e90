"""The array controller: its core over every subarray rule and antenna state (pure), and
its node against stub antennas (one refusing, one silent) on a private domain."""

import math
import threading

import pytest

from vla_ephemeris.array import (MODE_REMOTE_POSITION, MODE_STANDBY, REENGAGE_WITHIN_S,
                                 RESUMABLE_CAUSES, RESUME_RETRY_S, STATE_STOPPED,
                                 STATE_TRACKING, STOW_NONE, ArrayCore, parse_subarrays)


def test_the_cores_constants_are_the_interfaces():
    from vla_interfaces.msg import AxisStatus, SourceStatus
    assert STATE_TRACKING == SourceStatus.STATE_TRACKING
    assert STATE_STOPPED == SourceStatus.STATE_STOPPED
    assert MODE_REMOTE_POSITION == AxisStatus.MODE_REMOTE_POSITION
    assert MODE_STANDBY == AxisStatus.MODE_STANDBY
    from vla_interfaces.msg import AntennaStatus as A
    assert STOW_NONE == A.STOW_NONE
    assert RESUMABLE_CAUSES == A.STOW_CAUSE_WIND | A.STOW_CAUSE_CONTACT


# (stow state, causes, release allowed, responding) -> released by resume_after_stow
_RESUME = [((state, causes, allowed, responding),
            state != STOW_NONE and causes in (1, 2, 3) and allowed and responding)
           for state in (0, 1, 2) for causes in (0, 1, 2, 3, 4, 5, 8) for allowed in (False, True)
           for responding in (False, True)]


@pytest.mark.parametrize('case, released', _RESUME)
def test_the_array_releases_only_a_wind_or_contact_stow_its_supervisor_allows(case, released):
    state, causes, allowed, responding = case
    core = ArrayCore(parse_subarrays(['A=/ea01']))
    core.antenna_status('/ea01', 0.0, MODE_STANDBY, MODE_STANDBY, 32, 32, '',
                        (state, causes, 'why', allowed))
    now = 1.0 if responding else 1.0 + core.stale_after_s + 1.0
    assert core.to_resume(now) == (['/ea01'] if released else [])
    if released:
        assert core.to_resume(now + 1.0) == []                   # not again at once ...
        core.antenna_status('/ea01', now + RESUME_RETRY_S, MODE_STANDBY, MODE_STANDBY, 0, 0,
                            '', (state, causes, 'why', allowed))
        assert core.to_resume(now + RESUME_RETRY_S) == ['/ea01']   # ... but after the retry


def test_a_released_antenna_goes_back_to_remote_position_once_in_standby():
    core = ArrayCore(parse_subarrays(['A=/ea01,/ea02']))
    core.released('/ea01', 0.0)
    core.antenna_status('/ea01', 0.0, 2, MODE_STANDBY, 32, 0, '', (0, 0, '', False))
    assert core.to_reengage(0.0) == []                # az still in pre-standby (pin)
    core.antenna_status('/ea01', 0.1, MODE_STANDBY, MODE_STANDBY, 0, 0, '', (0, 0, '', False))
    assert core.to_reengage(0.1) == ['/ea01']
    assert core.to_reengage(0.2) == []                # once


@pytest.mark.parametrize('between, standby_at, reengaged', [
    (None, 5.0, True),                        # the pins out, standby: back on source
    (None, REENGAGE_WITHIN_S + 1.0, False),   # held (an interlock, a crew): left in standby
    ((1, 4), 7200.0, False),                  # an operator's stow meanwhile, a crew's
    ((1, 8), 20.0, False),                    # release later; a pin found in
    ((1, 1), 20.0, True),                     # the wind again, released again in time
])
def test_a_release_puts_the_antenna_back_only_in_time_and_if_nobody_else_stowed_it(
        between, standby_at, reengaged):
    # review finding: the flag outlived an operator's stow and a crew's release two hours
    # later, and the antenna went to remote position by itself
    core = ArrayCore(parse_subarrays(['A=/ea01']))
    core.released('/ea01', 0.0)
    core.antenna_status('/ea01', 0.5, 2, 2, 32, 32, '', (2, 1, 'wind', False))
    assert core.to_reengage(0.5) == []
    if between is not None:
        core.antenna_status('/ea01', 1.0, 2, 2, 32, 32, '', (between[0], between[1], '',
                                                             False))
        core.to_reengage(1.0)
    core.antenna_status('/ea01', standby_at, MODE_STANDBY, MODE_STANDBY, 0, 0, '',
                        (0, 0, '', False))
    assert core.to_reengage(standby_at) == (['/ea01'] if reengaged else [])
    assert core.to_reengage(standby_at + 0.1) == []


def test_subarrays_parse():
    assert parse_subarrays(['A=/ea01, /ea02', 'B = /ea03/']) == {
        'A': ('/ea01', '/ea02'), 'B': ('/ea03',)}


@pytest.mark.parametrize('entries, words', [
    (['A/ea01'], 'NAME=/ns1'), (['1A=/ea01'], 'name'), (['A='], 'no antenna'),
    (['A=/ea01', 'A=/ea02'], 'twice'), (['A=ea01'], 'namespace'),
    (['A=/ea01', 'B=/ea01'], 'in subarrays')])
def test_bad_subarrays_are_refused_with_the_reason(entries, words):
    with pytest.raises(ValueError, match=words):
        parse_subarrays(entries)


def _core():
    return ArrayCore(parse_subarrays(['A=/ea01,/ea02', 'B=/ea03']), stale_after_s=3.0)


# a servo's diagnostics in remote position, following a live pointing stream
FOLLOWING = {'error_rad': '1e-6', 'mode': '6', 'command_stale': 'False'}


def _tracking(core, ns, t, on_source=True):
    core.antenna_status(ns, t, MODE_REMOTE_POSITION, MODE_REMOTE_POSITION, 0, 0, '')
    core.source_status(ns, t, '3C286', STATE_TRACKING, True, '', 3600.0, on_source)
    for axis in ('az', 'el'):
        core.servo_diagnostic(f'{ns[1:]}/{axis}_drive', FOLLOWING, t, t)


def test_a_subarray_is_on_source_when_every_antenna_is_and_says_so_once():
    core = _core()
    _tracking(core, '/ea01', 0.0)
    assert not core.subarray_on_source('A', 0.0) and core.events(0.0) == []
    _tracking(core, '/ea02', 0.5)
    assert core.subarray_on_source('A', 0.5)
    assert core.events(0.5) == ['subarray A: every antenna on source (/ea01, /ea02)']
    assert core.events(0.6) == []                  # an edge, once
    assert not core.subarray_on_source('B', 0.6)   # B is its own
    assert core.antennas['/ea01'].time_to_set_s(100.0) == pytest.approx(3500.0)
    # a fixed az/el position held is on it, too
    core.source_status('/ea03', 1.0, 'park', STATE_STOPPED, True, '', math.inf, True)
    core.antenna_status('/ea03', 1.0, MODE_REMOTE_POSITION, MODE_REMOTE_POSITION, 0, 0, '')
    for axis in ('az', 'el'):
        core.servo_diagnostic(f'ea03/{axis}_drive', FOLLOWING, 1.0, 1.0)
    assert core.subarray_on_source('B', 1.0)
    assert core.antennas['/ea03'].time_to_set_s(1.0) == math.inf


# the antenna's own word (SourceStatus.on_source), both axes in remote position by its
# antenna_status, and both servos' diagnostics within stale_after_s following a live
# pointing stream; a refused source leaves the flag of the track in force
_DIAG = {'following': (FOLLOWING, 1.0), 'command stale': (
    {**FOLLOWING, 'command_stale': 'True'}, 1.0), 'no word': ({'error_rad': '1e-6'}, 1.0),
    'old': (FOLLOWING, -2.5), 'none': (None, None)}
_ON = [((measured, az_mode, accepted, diag),
        (measured != accepted) and az_mode == MODE_REMOTE_POSITION and diag == 'following')
       for measured in (False, True) for az_mode in (MODE_STANDBY, MODE_REMOTE_POSITION)
       for accepted in (False, True) for diag in _DIAG]


@pytest.mark.parametrize('case, on', _ON)
def test_an_antenna_is_on_source_by_its_own_measure_with_both_axes_following(case, on):
    measured, az_mode, accepted, diag = case
    core = _core()
    core.antenna_status('/ea03', 1.0, az_mode, MODE_REMOTE_POSITION, 0, 0, '')
    core.source_status('/ea03', 1.0, 'park', STATE_TRACKING, True, '', math.inf, measured)
    # a second status saying the opposite: taken if it was accepted, not if refused
    core.source_status('/ea03', 1.1, 'next', STATE_TRACKING, accepted, '', math.inf,
                       not measured)
    values, sampled = _DIAG[diag]
    if values is not None:
        core.servo_diagnostic('ea03/az_drive', values, sampled, 1.0)
    core.servo_diagnostic('ea03/el_drive', FOLLOWING, 1.0, 1.0)
    assert core.subarray_on_source('B', 1.2) == on


def test_a_stopped_pointing_stream_takes_the_antenna_off_source():
    # review finding: the ephemeris killed, its last source_status said on source for
    # ever while the servos held still (366 arcsec off after 30 s); the servos' 1 Hz
    # diagnostics say their command is stale
    core = _core()
    _tracking(core, '/ea03', 0.0)
    assert core.subarray_on_source('B', 0.5) and core.events(0.5)
    for t in (1.0, 2.0):
        core.antenna_status('/ea03', t, MODE_REMOTE_POSITION, MODE_REMOTE_POSITION, 0, 0, '')
        core.servo_diagnostic('ea03/az_drive', FOLLOWING, t, t)
        core.servo_diagnostic('ea03/el_drive', {**FOLLOWING, 'command_stale': 'True'}, t, t)
    assert not core.subarray_on_source('B', 2.0)
    assert core.events(2.0) == ['subarray B: off source (/ea03)']
    # the servos' diagnostics silent: off source after stale_after_s, too
    _tracking(core, '/ea03', 3.0)
    for t, on in ((4.0, True), (6.0, True), (6.5, False)):
        core.antenna_status('/ea03', t, MODE_REMOTE_POSITION, MODE_REMOTE_POSITION, 0, 0, '')
        assert core.subarray_on_source('B', t) == on, t


def test_reports_count_from_their_stamps_so_a_stalled_controllers_backlog_is_not_fresh():
    # A controller frozen for a minute takes its backlog oldest first: reports sampled on
    # source before the freeze, while the antennas have since stowed (seen live: on source
    # read 0.3 s after a thaw). By their stamps they are a minute old: not on source.
    core = _core()
    ok = FOLLOWING
    for ns in ('/ea01', '/ea02'):
        _tracking(core, ns, 0.0)
        core.servo_diagnostic(ns[1:] + '/az_drive', ok, 0.0)
        core.servo_diagnostic(ns[1:] + '/el_drive', ok, 0.0)
    assert core.events(0.5) == ['subarray A: every antenna on source (/ea01, /ea02)']
    thaw = 70.0
    assert core.events(thaw) == ['subarray A: off source (/ea01, /ea02)']     # silent
    for ns in ('/ea01', '/ea02'):            # the backlog: sampled just after the freeze
        assert core.antenna_status(ns, thaw + 0.1, MODE_REMOTE_POSITION, MODE_REMOTE_POSITION,
                                   0, 0, '', sampled_s=1.0)
        assert core.servo_diagnostic(ns[1:] + '/az_drive', ok, 1.0)
        assert core.servo_diagnostic(ns[1:] + '/el_drive', ok, 1.0)
        assert not core.antennas[ns].responding(thaw + 0.1, 3.0)
    assert not core.subarray_on_source('A', thaw + 0.1) and core.events(thaw + 0.1) == []
    # the newest report (stowed, pre-standby) is taken; one sampled before it is dropped
    assert core.antenna_status('/ea01', thaw + 0.2, 2, 2, 32, 32, 'stowed', (2, 2, '', True),
                               sampled_s=thaw - 0.5)
    assert not core.antenna_status('/ea01', thaw + 0.3, MODE_REMOTE_POSITION,
                                   MODE_REMOTE_POSITION, 0, 0, '', sampled_s=30.0)
    v = core.antennas['/ea01']
    assert (v.az_mode, v.el_mode, v.stow_state) == (2, 2, 2) and v.responding(thaw + 0.3, 3.0)
    assert not core.servo_diagnostic('ea01/el_drive', ok, 0.5)     # older than the last
    # fresh reports bring it back
    for ns in ('/ea01', '/ea02'):
        _tracking(core, ns, thaw + 40.0)
    assert core.subarray_on_source('A', thaw + 40.0)
    # a stamp after the receipt (another host's clock a little ahead) counts as the receipt
    assert core.antenna_status('/ea02', thaw + 41.0, MODE_REMOTE_POSITION,
                               MODE_REMOTE_POSITION, 0, 0, '', sampled_s=thaw + 41.2)
    assert core.antennas['/ea02'].heard_s == thaw + 41.0


def test_after_a_backward_step_of_the_clock_the_reports_after_it_count():
    # the host's clock steps back 100 s (both the antennas' stamps and the controller's
    # own): the reports after the step are taken, not dropped as older than the last, and
    # an antenna is responding only on a report from the new time line
    core = _core()
    ok = FOLLOWING
    for ns in ('/ea01', '/ea02'):
        _tracking(core, ns, 1000.0)
        core.servo_diagnostic(ns[1:] + '/az_drive', ok, 1000.0, 1000.0)
        core.servo_diagnostic(ns[1:] + '/el_drive', ok, 1000.0, 1000.0)
    assert core.subarray_on_source('A', 1000.5)
    assert not core.antennas['/ea01'].responding(900.5, 3.0)   # heard "in the future"
    assert not core.subarray_on_source('A', 900.5)
    # /ea01 falls to standby after the step: taken, and the subarray is off source
    assert core.antenna_status('/ea01', 901.0, MODE_STANDBY, MODE_STANDBY, 0, 0, 'standby',
                               sampled_s=900.9)
    assert core.antennas['/ea01'].az_mode == MODE_STANDBY
    _tracking(core, '/ea02', 901.0)
    for axis in ('az', 'el'):
        assert core.servo_diagnostic(f'ea02/{axis}_drive', ok, 901.0, 901.05)
    assert core.antennas['/ea02'].on_source(901.1, 3.0)
    assert not core.subarray_on_source('A', 901.1)
    # without the controller's clock (a stamp older than the last, no step): dropped
    assert not core.servo_diagnostic('ea02/az_drive', ok, 800.0)


def test_a_diagnostics_stamped_a_little_ahead_counts_as_received_now():
    # another host's clock 5 ms ahead: the report is taken at its receipt
    core = _core()
    ok = FOLLOWING
    for axis in ('az', 'el'):
        assert core.servo_diagnostic(f'ea01/{axis}_drive', ok, 1000.005, 1000.0)
        assert getattr(core.antennas['/ea01'], f'{axis}_diag_s') == 1000.0
    assert not core.servo_diagnostic('ea01/az_drive', ok, 999.999, 1000.0)   # older


@pytest.mark.parametrize('change, off', [
    (lambda c: c.antenna_status('/ea02', 1.0, 3, 6, 0, 0, 'az to standby'), '/ea02'),
    (lambda c: c.source_status('/ea01', 1.0, '3C286', 1, True, 'slewing', 3600.0), '/ea01'),
    (lambda c: None, '/ea01, /ea02')])   # silent past stale_after_s at t = 4
def test_an_antenna_that_leaves_takes_its_subarray_off_source(change, off):
    core = _core()
    _tracking(core, '/ea01', 0.0)
    _tracking(core, '/ea02', 0.0)
    core.events(0.0)
    change(core)
    t = 4.0 if off == '/ea01, /ea02' else 1.0
    assert core.events(t) == [f'subarray A: off source ({off})']


def test_a_refused_source_does_not_replace_the_track_in_force():
    core = _core()
    _tracking(core, '/ea01', 0.0)
    core.source_status('/ea01', 1.0, 'sun-ish', 0, False, 'too close to the Sun', math.nan)
    v = core.antennas['/ea01']
    assert v.source == '3C286' and v.message == 'too close to the Sun'


def test_each_antenna_answers_for_itself():
    core = _core()
    r = core.command_result('A', '3C286', {'/ea01': (True, 'accepted'),
                                           '/ea02': None})
    assert not r.success and r.accepted == (True, False)
    assert r.reasons[1] == 'no answer from its set_source service'
    assert '1 of 2 antennas accepted' in r.summary('3C286') and '/ea02' in r.summary('3C286')
    assert core.antennas['/ea01'].last_accepted and not core.antennas['/ea02'].last_accepted


@pytest.mark.parametrize('name', ['x' * 5_000_000, 'a\x1b[2Jb' * 100])
def test_a_name_no_antenna_takes_is_shown_cut_in_the_summary(name):
    # the antennas refuse it (vla_ephemeris.tracker: 64 printable characters at most); the
    # summary that array/events publishes and the log carries shows it cut and escaped
    core = _core()
    r = core.command_result('A', name, {'/ea01': (False, 'source name too long'),
                                        '/ea02': (True, '')})
    text = r.summary(name)
    assert len(text) < 300 and '\x1b' not in text and '0 of 2' not in text
    assert len(core.antennas['/ea02'].message) < 100


def test_an_unknown_subarray_names_the_known_ones():
    with pytest.raises(ValueError, match=r"unknown subarray 'C' \(known: A, B\)"):
        _core().members('C')
    with pytest.raises(ValueError):
        ArrayCore({}, stale_after_s=0.0)


# ---- the node ---------------------------------------------------------------------------

def _stub_antenna(context, ns, refuse):
    """A stand-in for one antenna graph: set_source (refusing ``refuse``), latched
    source_status and antenna_status, as the ephemeris and supervisor publish them."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from vla_interfaces.msg import AntennaStatus, SourceStatus
    from vla_interfaces.srv import SetSource
    from vla_servo import qos as servo_qos

    from vla_ephemeris import qos
    node = rclpy.create_node('stub', namespace=ns, context=context)
    src_pub = node.create_publisher(SourceStatus, 'source_status', qos.LATCHED)
    ant_pub = node.create_publisher(AntennaStatus, 'antenna_status', qos.LATCHED)

    def set_source(request, response):
        ok = request.source.name != refuse
        response.success = ok
        response.message = 'accepted' if ok else f'{ns} refuses {refuse!r}: below the mask'
        if ok:
            src_pub.publish(SourceStatus(name=request.source.name, accepted=True,
                                         state=SourceStatus.STATE_TRACKING,
                                         time_to_set_s=1800.0, on_source=True))
        return response
    node.create_service(SetSource, 'set_source', set_source)
    diag_pub = node.create_publisher(DiagnosticArray, '/diagnostics', servo_qos.STATUS)

    def report():
        ant_pub.publish(AntennaStatus(az_mode=MODE_REMOTE_POSITION,
                                      el_mode=MODE_REMOTE_POSITION))
        diag_pub.publish(DiagnosticArray(status=[DiagnosticStatus(
            name=f'{ns}/{axis}_servo: {axis} servo', hardware_id=f'{ns[1:]}/{axis}_drive',
            values=[KeyValue(key=k, value=v) for k, v in FOLLOWING.items()])
            for axis in ('az', 'el')]))
    node.create_timer(0.2, report)
    return node


def _controller_and_probe(context, overrides):
    """(the array controller with ``overrides``, a probe node, one executor with both)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from vla_ephemeris.array_node import ArrayControllerNode

    node = ArrayControllerNode(context=context, parameter_overrides=overrides)
    probe = rclpy.create_node('probe', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)
    return node, probe, ex


def _spin_in_a_thread(context, nodes):
    """(executor, stop event, thread): ``nodes`` spun in a thread of their own (the stand-in
    antennas answer while the array controller's callback waits)."""
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=context)
    for n in nodes:
        ex.add_node(n)
    stop = threading.Event()
    thread = threading.Thread(target=lambda: [ex.spin_once(timeout_sec=0.05)
                                              for _ in iter(stop.is_set, True)], daemon=True)
    thread.start()
    return ex, stop, thread


def test_the_node_commands_a_subarray_and_reports_each_antenna(ros_context):
    from conftest import spin_until
    from rclpy.parameter import Parameter
    from std_msgs.msg import String
    from vla_interfaces.msg import ArrayStatus, Source
    from vla_interfaces.srv import SetSubarraySource

    from vla_ephemeris import qos
    # /ea01 and /ea02 answer (ea02 refuses 'low'), /ea03 has no graph at all
    stubs = [_stub_antenna(ros_context, '/ea01', None), _stub_antenna(ros_context, '/ea02',
                                                                      'low')]
    stub_ex, stop, thread = _spin_in_a_thread(ros_context, stubs)
    node, probe, ex = _controller_and_probe(ros_context, [
        Parameter('subarrays', value=['A=/ea01,/ea02', 'B=/ea03']),
        Parameter('answer_timeout_s', value=1.0)])
    try:
        status, events = [], []
        probe.create_subscription(ArrayStatus, '/array/status', status.append, qos.LATCHED)
        probe.create_subscription(String, '/array/events', lambda m: events.append(m.data),
                                  qos.COMMAND)
        client = probe.create_client(SetSubarraySource, '/array/set_source')
        assert spin_until(ex, lambda: client.service_is_ready() and status, 5.0)

        def call(sub, name):
            f = client.call_async(SetSubarraySource.Request(
                subarray=sub, source=Source(name=name, frame=Source.FRAME_AZEL,
                                            az_rad=1.0, el_rad=0.8)))
            assert spin_until(ex, f.done, 10.0)
            return f.result()

        r = call('A', '3C286')
        assert r.success and list(r.antennas) == ['/ea01', '/ea02'] and all(r.accepted)
        assert spin_until(ex, lambda: any('subarray A: every antenna on source' in e
                                          for e in events), 5.0)
        assert spin_until(ex, lambda: status[-1].subarray_on_source == [True, False], 3.0)
        r = call('A', 'low')                    # ea02 refuses; ea01 accepts: not held up
        assert not r.success and list(r.accepted) == [True, False]
        assert 'below the mask' in r.reasons[1] and '1 of 2' in r.message
        r = call('B', '3C286')                  # no antenna graph: refused, with why
        assert not r.success and 'no /ea03/set_source service' in r.reasons[0]
        r = call('C', '3C286')
        assert not r.success and 'known: A, B' in r.message and not r.antennas
        by_ns = {a.ns: a for a in status[-1].antennas}
        assert by_ns['/ea01'].on_source and not by_ns['/ea03'].responding
        assert by_ns['/ea02'].message.endswith('below the mask')
    finally:
        stop.set()
        thread.join(2.0)
        ex.shutdown()
        stub_ex.shutdown()
        probe.destroy_node()
        node.destroy_node()
        for s in stubs:
            s.destroy_node()


@pytest.mark.parametrize('hardware_id, values, taken', [
    ('ea01/az_drive', {'error_rad': '1.500e-05', 'mode': '6'}, 'az'),
    ('ea01/el_drive', {'error_rad': '-2.000e-06'}, 'el'),
    ('ea09/az_drive', {'error_rad': '1.0e-5'}, None),       # not an antenna of the array
    ('ea01/az_drive', {'mode': '6'}, None),                 # no error (the supervisor's)
    ('ea01/az_drive', {'error_rad': 'fast'}, None),         # malformed
    ('ea01/tilt_drive', {'error_rad': '1.0e-5'}, None),
    ('az_drive', {'error_rad': '1.0e-5'}, None),            # the root namespace's
])
def test_the_tracking_error_comes_from_the_servos_diagnostics(hardware_id, values, taken):
    core = ArrayCore(parse_subarrays(['A=/ea01']))
    assert core.servo_diagnostic(hardware_id, values) == (taken is not None)
    v = core.antennas['/ea01']
    for axis in ('az', 'el'):
        error = getattr(v, f'{axis}_error_rad')
        if axis == taken:
            assert error == float(values['error_rad'])
        else:
            assert math.isnan(error)


def test_a_subarray_stow_keeps_each_antennas_answer():
    core = ArrayCore(parse_subarrays(['A=/ea01,/ea02,/ea03']))
    r = core.answers('A', {'/ea01': (True, 'stowing'),
                           '/ea02': (False, 'release refused: the wind has not fallen'),
                           '/ea03': None})
    assert r.accepted == (True, False, False) and not r.success
    assert r.reasons == ('', 'release refused: the wind has not fallen', 'no answer')
    assert core.antennas['/ea02'].message.startswith('release refused')
    assert not core.antennas['/ea01'].last_accepted       # a stow is not a source
    with pytest.raises(ValueError, match='known: A'):
        core.answers('B', {})


def test_the_heartbeat_keeps_its_period_whatever_the_system_clock_does(ros_context):
    """The node's ROS clock stepped back 120 s (set through rclpy's time override; there
    it also stands still): the heartbeat goes on at its period. On the ROS clock its timer
    stalled for the step's length, and every antenna stowed for lost contact after T2."""
    import time

    from conftest import spin_until, step_ros_clock
    from rclpy.parameter import Parameter
    from std_msgs.msg import Header
    from vla_common.heartbeat import HEARTBEAT_QOS, HEARTBEAT_TOPIC

    node, probe, ex = _controller_and_probe(ros_context, [
        Parameter('subarrays', value=['A=/ea01']), Parameter('heartbeat_period_s', value=0.1)])
    try:
        beats = []
        probe.create_subscription(Header, HEARTBEAT_TOPIC,
                                  lambda m: beats.append(time.monotonic()), HEARTBEAT_QOS)
        assert spin_until(ex, lambda: len(beats) >= 2, 5.0)
        step_ros_clock(node, -120.0)
        n0, t0 = len(beats), time.monotonic()
        spin_until(ex, lambda: False, 1.0)
        assert len(beats) - n0 >= 8                       # 0.1 s period over 1 s
        assert max(b - a for a, b in zip([t0] + beats[n0:], beats[n0:])) < 0.3
    finally:
        ex.shutdown()
        probe.destroy_node()
        node.destroy_node()


def test_a_step_of_the_system_clock_leaves_every_antenna_responding(ros_context):
    """The site's clock (the node's ROS clock and the antennas' stamps alike, set through
    rclpy's time override; there it then stands still) steps 5 s forward, then 30 s back:
    the antenna last heard within ``stale_after_s`` stays responding and on source, and
    goes silent only after ``stale_after_s`` of elapsed time. By the stamps on the ROS
    clock, a step forward made every antenna silent until its next report, and a step back
    made its last report one "heard in the future"."""
    import time

    from conftest import spin_until, step_ros_clock
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.parameter import Parameter
    from vla_interfaces.msg import AntennaStatus, ArrayStatus, SourceStatus
    from vla_servo import qos as servo_qos

    from vla_ephemeris import qos

    node, probe, ex = _controller_and_probe(ros_context, [
        Parameter('subarrays', value=['A=/ea01']), Parameter('heartbeat_period_s', value=0.0),
        Parameter('status_period_s', value=0.1), Parameter('stale_after_s', value=1.5)])
    try:
        status = []
        probe.create_subscription(ArrayStatus, '/array/status', status.append, qos.LATCHED)
        src = probe.create_publisher(SourceStatus, '/ea01/source_status', qos.LATCHED)
        ant = probe.create_publisher(AntennaStatus, '/ea01/antenna_status', qos.LATCHED)

        diag = probe.create_publisher(DiagnosticArray, '/diagnostics', servo_qos.STATUS)

        def report():              # stamped on the site's clock, which the node reads too
            msg = AntennaStatus(az_mode=MODE_REMOTE_POSITION, el_mode=MODE_REMOTE_POSITION)
            msg.header.stamp = node.get_clock().now().to_msg()
            ant.publish(msg)
            diag.publish(DiagnosticArray(header=msg.header, status=[DiagnosticStatus(
                name=f'/ea01/{axis}_servo: {axis} servo', hardware_id=f'ea01/{axis}_drive',
                values=[
                    KeyValue(key=k, value=v) for k, v in FOLLOWING.items()])
                for axis in ('az', 'el')]))

        src.publish(SourceStatus(name='3C286', accepted=True, on_source=True,
                                 state=SourceStatus.STATE_TRACKING, time_to_set_s=1800.0))
        report()

        def on_source():
            return bool(status) and status[-1].antennas[0].on_source

        assert spin_until(ex, on_source, 5.0)
        for step_s in (5.0, -30.0):
            report()
            spin_until(ex, lambda: False, 0.2)        # taken
            step_ros_clock(node, step_s)
            n0, t0 = len(status), time.monotonic()
            spin_until(ex, lambda: time.monotonic() - t0 > 0.5, 2.0)
            seen = status[n0:]
            assert len(seen) >= 3 and all(s.antennas[0].responding and s.antennas[0].on_source
                                          for s in seen), step_s
        # silent: stale after 1.5 s of elapsed time, whatever the clock reads
        assert spin_until(ex, lambda: not status[-1].antennas[0].responding, 3.0)
        assert time.monotonic() - t0 >= 1.0
    finally:
        ex.shutdown()
        probe.destroy_node()
        node.destroy_node()


def test_an_antenna_without_a_service_holds_up_neither_the_others_nor_the_heartbeat(
        ros_context):
    """Review findings: in a subarray of a missing antenna and a live one, the live one
    took the source but was reported refusing (the missing one's wait used up the shared
    deadline before the live one was asked); and commands queued for a silent antenna
    stopped the heartbeat for their waits (1 s each here), so the antennas of every other
    subarray held for lost contact."""
    import time

    import rclpy
    from conftest import spin_until
    from rclpy.parameter import Parameter
    from std_msgs.msg import Header
    from vla_common.heartbeat import HEARTBEAT_QOS, HEARTBEAT_TOPIC
    from vla_interfaces.msg import Source
    from vla_interfaces.srv import SetSubarraySource

    from vla_ephemeris import qos

    stub = _stub_antenna(ros_context, '/ea01', None)
    listener = rclpy.create_node('listener', context=ros_context)
    beats = []
    listener.create_subscription(Header, HEARTBEAT_TOPIC,
                                 lambda m: beats.append(time.monotonic()), HEARTBEAT_QOS)
    stub_ex, stop, thread = _spin_in_a_thread(ros_context, [stub, listener])
    node, probe, ex = _controller_and_probe(ros_context, [
        Parameter('subarrays', value=['A=/ea00,/ea01', 'B=/ea09']),
        Parameter('answer_timeout_s', value=1.0), Parameter('heartbeat_period_s', value=0.1)])
    try:
        client = probe.create_client(SetSubarraySource, '/array/set_source')
        to_b = probe.create_publisher(Source, '/array/B/source', qos.COMMAND)
        assert spin_until(ex, lambda: client.service_is_ready() and len(beats) >= 2, 5.0)
        src = Source(name='3C286', frame=Source.FRAME_AZEL, az_rad=1.0, el_rad=0.8)
        f = client.call_async(SetSubarraySource.Request(subarray='A', source=src))
        assert spin_until(ex, f.done, 5.0)
        r = f.result()
        assert list(r.accepted) == [False, True], r.reasons
        assert 'no /ea00/set_source service' in r.reasons[0]
        t0 = time.monotonic()
        for _ in range(3):
            to_b.publish(src)
        spin_until(ex, lambda: time.monotonic() - t0 > 3.5, 5.0)
        during = [b for b in beats if b > t0]
        assert len(during) >= 25
        assert max(b - a for a, b in zip([t0] + during, during)) < 0.35
    finally:
        stop.set()
        thread.join(2.0)
        ex.shutdown()
        stub_ex.shutdown()
        for n in (probe, node, stub, listener):
            n.destroy_node()


def test_the_automatic_release_asks_to_end_a_wind_or_contact_stow_only(ros_context):
    # review finding: its release ended an operator's stow that came after its last view
    from rclpy.parameter import Parameter

    node, probe, ex = _controller_and_probe(ros_context, [
        Parameter('subarrays', value=['A=/ea01']), Parameter('heartbeat_period_s', value=0.0)])
    try:
        sent = []
        node._call_all = lambda members, clients, request, service: (
            sent.append((request, service)), {ns: (True, 'released') for ns in members})[1]
        assert node.release('/ea01')
        (request, service), = sent
        assert service == 'set_stow' and not request.stow
        assert request.release_only_causes == RESUMABLE_CAUSES
    finally:
        ex.shutdown()
        probe.destroy_node()
        node.destroy_node()
