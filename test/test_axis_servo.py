"""The axis servo's per-sample decisions (vla_servo.axis_servo), through the pure core.

Every mode x input combination is a table row: which reference the loop runs on, and that
a refused input changes nothing.
"""

import itertools
import math

import pytest

from vla_servo.axis_loop import (AxisLoopParams, MODE_EMERGENCY_OFF, MODE_LOCAL_POSITION,
                                 MODE_LOCAL_RATE, MODE_POWER_OFF, MODE_PRE_STANDBY,
                                 MODE_REMOTE_POSITION, MODE_STANDBY, MODE_STOW)
from vla_servo.axis_servo import AxisServo, AxisServoConfig

DT = 0.02
ALL = (MODE_EMERGENCY_OFF, MODE_POWER_OFF, MODE_PRE_STANDBY, MODE_STANDBY, MODE_LOCAL_RATE,
       MODE_LOCAL_POSITION, MODE_REMOTE_POSITION)
RATE_LIMIT = math.radians(20.0) / 60.0     # spec 3.2.7.1: 20 deg/min


def _servo(axis='az', **config):
    return AxisServo(AxisLoopParams.for_axis(axis), AxisServoConfig(**config), axis)


def _step(servo, t, enc=1.0, tach=0.0, now=None):
    return servo.step(t, t if now is None else now, enc, tach, False, False, False, (0.0, 0.0))


ARCSEC = math.pi / 180.0 / 3600.0
# within one encoder count of the axis at 1.0 rad: the reference shaper takes them as they
# are (a farther target is shaped from the axis position: test_shaper.py)
POINT, LOCAL = 1.0 + 5.0 * ARCSEC, 1.0 - 5.0 * ARCSEC


@pytest.mark.parametrize('mode,command', list(itertools.product(
    ALL, ('none', 'pointing', 'local_rate', 'local_position'))))
def test_each_mode_uses_only_its_own_command(mode, command):
    s = _servo()
    s.set_mode(mode, False, 0.0)
    assert {'none': lambda: '',
            'pointing': lambda: s.pointing(0.0, POINT, 0.0, 0.0),
            'local_rate': lambda: s.local_rate(0.0, 0.5 * RATE_LIMIT),
            'local_position': lambda: s.local_position(LOCAL)}[command]() == ''
    r = _step(s, 0.0, enc=1.0)
    operating = mode in (MODE_LOCAL_RATE, MODE_LOCAL_POSITION, MODE_REMOTE_POSITION)
    assert r.mode == mode and r.fault == ''
    assert r.loop.brakes_released == operating and r.loop.power_on == operating
    expected_ref = {MODE_REMOTE_POSITION: POINT if command == 'pointing' else 1.0,  # or hold
                    MODE_LOCAL_POSITION: LOCAL if command == 'local_position' else 1.0}
    # on the pointing command as given: remote position with a fresh one (within one count
    # of the axis, so not shaped); a hold on no command, or a local mode, is not
    assert s.follows_command(r) == (mode == MODE_REMOTE_POSITION and command == 'pointing')
    if mode in expected_ref:
        assert r.reference_rad == pytest.approx(expected_ref[mode], abs=1e-12)
        assert r.stale == (mode == MODE_REMOTE_POSITION and command != 'pointing')
    else:
        assert math.isnan(r.reference_rad)
    if mode == MODE_LOCAL_RATE:
        # slewed from the tachometer's 0 toward the commanded rate (or toward 0 without one)
        want = 0.5 * RATE_LIMIT if command == 'local_rate' else 0.0
        assert 0.0 <= r.loop.rate_command_rad_s <= want + 1e-15
        assert (r.loop.rate_command_rad_s > 0.0) == (command == 'local_rate')
    elif not operating:
        assert r.loop.rate_command_rad_s == 0.0


@pytest.mark.parametrize('call,why', [
    (lambda s: s.pointing(0.0, math.nan, 0.0, 0.0), 'non-finite'),
    (lambda s: s.pointing(0.0, math.radians(300.0), 0.0, 0.0), 'outside the travel'),
    (lambda s: s.pointing(0.0, 1.0, 2.0 * RATE_LIMIT, 0.0), 'above the drive limit'),
    (lambda s: s.pointing(0.0, 1.0, 0.0, 1.0), 'acceleration'),
    (lambda s: s.pointing(math.inf, 1.0, 0.0, 0.0), 'non-finite'),
    (lambda s: s.local_rate(0.0, 1.01 * RATE_LIMIT), '20 deg/min'),
    (lambda s: s.local_rate(0.0, math.nan), 'refused'),
    (lambda s: s.local_position(math.radians(-271.0)), 'outside the travel'),
    (lambda s: s.local_position(math.inf), 'outside the travel'),
], ids=['pos-nan', 'pos-travel', 'rate', 'accel', 'stamp-inf', 'local-rate',
        'local-rate-nan', 'local-pos-travel', 'local-pos-inf'])
def test_a_refused_command_says_why_and_changes_nothing(call, why):
    s = _servo()
    s.set_mode(MODE_REMOTE_POSITION, False, 0.0)
    assert s.pointing(0.0, 1.1, 0.0, 0.0) == ''
    assert s.local_rate(0.0, 0.2 * RATE_LIMIT) == ''
    assert s.local_position(0.9) == ''
    before = (s.reference._cmd, s._local_rate, s._local_target)
    reason = call(s)
    assert why in reason and reason.startswith('az ')
    assert (s.reference._cmd, s._local_rate, s._local_target) == before


def test_a_silent_supervisor_sets_the_brakes_and_says_why():
    s = _servo(antenna_status_timeout_s=3.0)
    s.set_mode(MODE_LOCAL_RATE, False, 0.0)
    assert s.local_rate(0.0, RATE_LIMIT) == ''
    assert _step(s, 2.9, now=2.9).loop.brakes_released
    r = _step(s, 3.1, now=3.1)
    assert r.mode == MODE_PRE_STANDBY and not r.loop.brakes_released and not r.loop.power_on
    assert 'no antenna_status for 3.1 s' in r.fault
    s.set_mode(MODE_LOCAL_RATE, False, 3.2)          # the supervisor is back
    assert _step(s, 3.2, now=3.2).mode == MODE_LOCAL_RATE


def test_a_stale_local_rate_counts_as_zero():
    s = _servo(local_command_timeout_s=1.0)
    s.set_mode(MODE_LOCAL_RATE, False, 0.0)
    s.local_rate(0.0, RATE_LIMIT)
    for k in range(40):                               # 0.8 s: slewing up
        r = _step(s, k * DT, tach=0.0)
    assert r.loop.rate_command_rad_s > 0.0
    peak = r.loop.rate_command_rad_s
    for k in range(40, 120):                          # command older than 1 s: slews to 0
        r = _step(s, k * DT, tach=peak)
    assert r.loop.rate_command_rad_s == 0.0


def test_local_position_holds_where_it_entered_and_forgets_targets_on_a_mode_change():
    s = _servo()
    s.set_mode(MODE_LOCAL_POSITION, False, 0.0)
    assert _step(s, 0.0, enc=0.7).reference_rad == 0.7
    assert _step(s, DT, enc=0.7001).reference_rad == 0.7   # holds the entry position
    s.local_position(0.8)                   # a target: the shaped reference moves to it
    assert 0.7 < _step(s, 2 * DT, enc=0.7).reference_rad < 0.8
    s.set_mode(MODE_STANDBY, False, 0.1)
    s.set_mode(MODE_LOCAL_POSITION, False, 0.2)
    assert _step(s, 3 * DT, enc=0.75).reference_rad == 0.75  # the old target is forgotten


@pytest.mark.parametrize('enc,tach', [(math.nan, 0.0), (1.0, math.nan), (1.0, math.inf)])
def test_a_bad_measurement_runs_the_sample_in_the_safe_state(enc, tach):
    s = _servo()
    s.set_mode(MODE_LOCAL_POSITION, False, 0.0)
    s.local_position(1.0)
    assert _step(s, 0.0).loop.brakes_released
    r = _step(s, DT, enc=enc, tach=tach)
    assert not r.loop.brakes_released and not r.loop.power_on
    assert r.loop.rate_command_rad_s == 0.0 and 'loop sample refused' in r.fault
    assert _step(s, 2 * DT).loop.brakes_released       # next good sample: operating again


@pytest.mark.parametrize('mode, enc, tach, ready', [
    (mode, enc, tach, ready)
    for mode in (MODE_LOCAL_RATE, MODE_LOCAL_POSITION, MODE_REMOTE_POSITION, MODE_STOW)
    for enc, tach in ((math.nan, 0.0), (1.0, math.nan), (1.0, math.inf))
    for ready in (False, True)
    if not (mode == MODE_LOCAL_RATE and math.isnan(enc))])   # local rate needs no encoder
def test_a_bad_measurement_sets_the_brakes_in_every_operating_mode_ready_or_not(
        mode, enc, tach, ready):
    # review finding: with the drive not ready, a NaN encoder asked for the brakes released
    s = _servo()
    s.set_mode(mode, False, 0.0)
    r = s.step(DT, DT, enc, tach, False, False, False, (0.0, 0.0), drive_ready=ready)
    assert not r.loop.brakes_released and not r.loop.power_on, r
    assert 'loop sample refused' in r.fault


def test_one_axis_core_never_sees_the_other_axis_commands():
    # The node routes a LocalCommand by its axis field; the cores hold nothing shared.
    az, el = _servo('az'), _servo('el')
    for s in (az, el):
        s.set_mode(MODE_LOCAL_POSITION, False, 0.0)
        _step(s, 0.0, enc=1.0)
    assert el.local_position(0.3) == ''
    assert _step(az, DT, enc=1.0).reference_rad == 1.0
    assert 0.3 < _step(el, DT, enc=1.0).reference_rad < 1.0   # el moves toward it


def test_config_refuses_non_positive_times():
    with pytest.raises(ValueError, match='command_timeout_s'):
        AxisServoConfig(command_timeout_s=0.0)
    with pytest.raises(ValueError, match='position_source'):
        AxisServo(AxisLoopParams.for_axis('el'), AxisServoConfig(position_source='x'))


def test_a_drive_that_does_not_follow_holds_the_loop_disengaged():
    s = _servo()
    s.set_mode(MODE_REMOTE_POSITION, False, 0.0)
    assert s.pointing(0.0, 1.01, 0.0, 0.0) == ''
    for k in range(10):                     # brakes set by the interlock chain
        r = s.step(k * DT, k * DT, 1.0, 0.0, False, False, False, (0.0, 0.0), False)
        assert r.loop.rate_command_rad_s == 0.0 and r.loop.current_feedforward_a == 0.0
        assert r.loop.power_on and r.loop.brakes_released    # asks for the drive back
        assert math.isnan(r.reference_rad) and r.fault == ''
        assert r.loop.error_rad == pytest.approx(0.01)
        assert not s.follows_command(r)
    # back: the shaped reference starts at the axis, at rest (no wound-up integrator)
    r = s.step(10 * DT, 10 * DT, 1.0, 0.0, False, False, False, (0.0, 0.0), True)
    assert r.reference_rad == pytest.approx(1.0, abs=1e-12)
    assert not s.follows_command(r)       # shaped toward the command 0.01 rad away
    assert abs(r.loop.rate_command_rad_s) < 1e-6


def test_a_stream_that_goes_stale_is_held_where_the_axis_can_stop():
    # moving at v in remote position, the stream stops: the hold is the stopping point
    # x + v |v| / (2 A) of the shaped reference, so it stops within A, not back where the
    # stream went stale
    p = AxisLoopParams.for_axis('az')
    s = _servo(command_timeout_s=0.5)
    s.set_mode(MODE_REMOTE_POSITION, False, 0.0)
    v = 0.5 * RATE_LIMIT
    t, x = 0.0, 1.0
    for k in range(100):
        t = k * DT
        s.pointing(t, x + v * t, v, 0.0)
        r = s.step(t, t, x + v * t, v, False, False, False, (0.0, 0.0))
    assert s.follows_command(r)
    ref_x = r.reference_rad
    stop = ref_x + v * v / (2.0 * p.local_rate_accel_rad_s2)
    for k in range(100, 100 + int(0.5 / DT) + 2):       # past the stale timeout
        t = k * DT
        r = s.step(t, t, x + v * t, v, False, False, False, (0.0, 0.0))
    assert r.stale and not s.follows_command(r)
    assert s.reference._hold == pytest.approx(stop + v * (0.5 + 2 * DT), abs=v * 2 * DT)


@pytest.mark.parametrize('step_s', [0.13, 2.0, 30.0, -30.0])
def test_a_step_of_the_stamps_clock_is_no_time_for_the_loop(step_s):
    """Tracking at 10 deg/min when the plant's system clock steps (its sample stamps and
    the pointing stamps together; the receipts and the antenna do not): the reference moves
    no faster than the slew limit (20 deg/min) through it. Timed by the raw stamps, the
    first sample after a 2 s step moved it 1212 arcsec at once (the shaper integrating the
    step), and the rate command by 163 arcsec/s."""
    s = _servo()
    v, x = 0.5 * RATE_LIMIT, 1.0
    refs = []
    for k in range(300):
        now = k * DT
        t = now + (step_s if k >= 100 else 0.0)
        s.set_mode(MODE_REMOTE_POSITION, False, now)
        s.pointing(t, x + v * t, v, 0.0)
        r = s.step(t, now, x + v * now, v, False, False, False, (0.0, 0.0))
        assert r.fault == ''
        refs.append(r.reference_rad)
    assert max(abs(b - a) for a, b in zip(refs, refs[1:])) <= RATE_LIMIT * DT * 1.001


@pytest.mark.parametrize('name, value, taken', [
    ('command_timeout_s', 2.0, True), ('command_timeout_s', 2.5, False),
    ('command_timeout_s', 60.0, False), ('local_command_timeout_s', 2.0, True),
    ('local_command_timeout_s', 60.0, False), ('antenna_status_timeout_s', 10.0, True),
    ('antenna_status_timeout_s', 60.0, False), ('command_timeout_s', 0.0, False),
    ('local_command_timeout_s', math.nan, False)])
def test_a_guards_timeout_past_its_range_is_refused(name, value, taken):
    # review finding: 60 s was taken at run time; one local rate command then moved az 15 deg
    if taken:
        assert getattr(AxisServoConfig(**{name: value}), name) == value
    else:
        with pytest.raises(ValueError, match=name):
            AxisServoConfig(**{name: value})
    if name == 'command_timeout_s':
        s = _servo()
        if taken:
            s.set_command_timeout(value)
            assert s.reference.timeout_s == value
        else:
            with pytest.raises(ValueError, match=name):
                s.set_command_timeout(value)
            assert s.reference.timeout_s == 0.5


def test_a_local_rate_command_runs_no_longer_than_the_longest_deadman():
    # one 10 deg/min command from rest with the deadman at its most (2 s): the rate ramps at
    # the local acceleration limit while the command is fresh, so it never exceeds that
    # limit x 2 s (0.5 deg/min; with 60 s it reached the 10 deg/min commanded)
    hi = 2.0
    p = AxisLoopParams.for_axis('az')
    s = _servo(local_command_timeout_s=hi)
    v = 0.5 * RATE_LIMIT
    rates = []
    for k in range(int(4.0 / DT)):
        s.set_mode(MODE_LOCAL_RATE, False, k * DT)
        if k == 0:
            assert s.local_rate(0.0, v) == ''
        rates.append(s.step(k * DT, k * DT, 1.0, 0.0, False, False, False,
                            (0.0, 0.0)).loop.rate_command_rad_s)
    assert 0.0 < max(rates) <= p.local_rate_accel_rad_s2 * (hi + 2 * DT)


@pytest.mark.parametrize('age_s, taken', [
    (math.nan, True), (0.0, True), (0.9, True), (-0.9, True), (1.1, False), (-1.1, False),
    (-1.8e9, False), (3600.0, False)])
def test_a_local_command_is_taken_only_within_its_deadman_of_its_stamp(age_s, taken):
    # review finding: a stale-stamped (or a 1970 or far-future) command drove the axis
    s = _servo(local_command_timeout_s=1.0)
    why = s.local_stamp_refusal(age_s)
    assert (why == '') == taken
    if not taken:
        assert 'local command refused' in why and 'local_command_timeout_s' in why
