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


@pytest.mark.parametrize('step_s', [-30.0, 0.6])
def test_a_step_of_the_plants_clock_neither_hides_nor_makes_a_feedback_fault(step_s):
    """Through the supervisor core, the plant's sample stamps stepping (its system clock
    set; the receipts, 20 ms apart, do not). Back 30 s: a drive powered in pre-standby is
    found after the grace time of samples (on the raw stamps it was hidden for 30 s). Forward
    0.6 s: brakes read set for 60 ms in an operating mode are no fault (on the raw stamps
    the mismatch lasted the step)."""
    from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor

    sup = Supervisor(md.ModeParams(startup_hold_s=0.0), SERVO_TIMEOUT_S, 0.0)
    dt, powered_fault = 0.02, step_s < 0.0

    def sample(k, power, brakes):
        now = k * dt
        stamp = now + (step_s if k >= 10 else 0.0)
        sup.sample('az', now, stamp, stamp, 0.0, (0.0, 0.0), (False, False), (False, False),
                   (False, False), False, 1.0, power, brakes)

    for k in range(5):
        sample(k, False, (True, True))
    if not powered_fault:
        d = sup.machine.request_mode(md.AXIS_AZ, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE,
                                     5 * dt)
        assert d.success, d.message
    # operating: released, then the brakes read set from 40 ms before the step to 20 ms
    # after it; or (the fault) powered while not operating, throughout
    n = int(GRACE / dt) + 3
    for k in range(5, 10 + n):
        sample(k, powered_fault, (True, True) if powered_fault or 8 <= k <= 10 else
               (False, False))
    found = bool(sup.machine.interlocks('az') & md.INTERLOCK_DRIVE_FEEDBACK)
    assert found == powered_fault, sup.feedback['az'].reason
