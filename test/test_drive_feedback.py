"""The supervisor's drive-feedback check (vla_servo.modes.DriveFeedbackCheck), table-driven:
every (mode kind, power feedback, brake feedback) combination, with the grace time."""

import itertools

import pytest

from vla_servo import modes as md

GRACE = md.ModeParams().feedback_grace_s
CASES = list(itertools.product((True, False), (True, False),
                               ((True, True), (True, False), (False, True), (False, False))))


def _expected(enabled, power, brakes):
    # the independent statement of the rule: operating -> both brakes released;
    # non-operating -> no power and both brakes set
    if enabled:
        return not any(brakes)
    return not power and all(brakes)


@pytest.mark.parametrize('enabled,power,brakes', CASES)
def test_every_feedback_combination(enabled, power, brakes):
    check = md.DriveFeedbackCheck(md.ModeParams())
    ok = _expected(enabled, power, brakes)
    assert check.update(0.0, enabled, power, brakes) == 0          # grace starts
    assert check.update(GRACE - 1e-3, enabled, power, brakes) == 0
    bits = check.update(GRACE, enabled, power, brakes)
    assert bits == (0 if ok else md.INTERLOCK_DRIVE_FEEDBACK)
    assert bool(check.reason) == (not ok)


def test_a_mismatch_must_last_the_whole_grace_time():
    check = md.DriveFeedbackCheck(md.ModeParams())
    check.update(0.0, False, True, (True, True))              # powered while disabled
    check.update(0.3, False, False, (True, True))             # gone again: restarts
    assert check.update(0.6, False, True, (True, True)) == 0
    assert check.update(0.6 + GRACE, False, True, (True, True)) == md.INTERLOCK_DRIVE_FEEDBACK
    assert 'powered' in check.reason


def test_the_feedback_interlock_drops_an_operating_axis():
    m = md.ModeMachine(md.ModeParams(startup_hold_s=0.0), 0.0)
    m.update(0.0, {'az': 0, 'el': 0}, servo_ok={'az': True, 'el': True})
    assert m.request_mode(md.AXIS_BOTH, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE,
                          0.1).success
    assert m.drive_enabled('az') and m.drive_enabled('el')
    m.update(0.2, {'az': md.INTERLOCK_DRIVE_FEEDBACK})
    assert m.mode('az') == md.MODE_PRE_STANDBY and not m.drive_enabled('az')
    assert m.mode('el') == md.MODE_REMOTE_POSITION
    assert 'feedback' in md.interlock_text(m.interlocks('az'))


@pytest.mark.parametrize('mode', sorted(md.MODE_NAMES))
def test_the_drive_is_enabled_exactly_in_the_operating_modes(mode):
    m = md.ModeMachine(md.ModeParams(), 0.0)
    m._mode['az'] = mode
    assert m.drive_enabled('az') == (mode in md.OPERATING_MODES) == (not m.brakes_set('az'))


def test_brakes_set_by_the_watchdog_of_a_dead_servo_are_not_a_feedback_fault():
    # the servo-stale interlock says why; the feedback check must not race it
    check = md.DriveFeedbackCheck(md.ModeParams())
    for t in (0.0, GRACE, 2 * GRACE):
        assert check.update(t, True, False, (True, True), servo_alive=False) == 0
    assert check.update(3 * GRACE, True, False, (True, True), servo_alive=True) == 0
    assert check.update(4 * GRACE, True, False, (True, True)) == md.INTERLOCK_DRIVE_FEEDBACK
