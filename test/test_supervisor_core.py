"""The supervisor's per-sample core (vla_servo.supervisor), without ROS."""

import pytest

from vla_servo import modes as md
from vla_servo.supervisor import Supervisor

OK_SAMPLE = dict(tach_rate_rad_s=0.0, motor_current_a=(0.0, 0.0),
                 motor_overload=(False, False), limit_upper=(False, False),
                 limit_lower=(False, False), stow_pin_engaged=False, encoder_rad=1.0,
                 drive_power_on=False, brake_set=(True, True))


def _feed(sup, t, answered_lag=0.02, **over):
    for a in md.AXES:
        kw = dict(OK_SAMPLE, **over)
        sup.sample(a, t, t, t - answered_lag, **kw)


def test_up_to_standby_then_a_servo_found_silent_by_the_drive_stamps():
    sup = Supervisor(md.ModeParams(startup_hold_s=0.5), 0.5, 0.0)
    assert sup.drive_enable() == (False, False, False)
    for k in range(60):
        _feed(sup, 0.02 * k)
        sup.tick(0.02 * k)
    assert sup.machine.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}
    assert sup.machine.request_mode(md.AXIS_BOTH, md.MODE_REMOTE_POSITION,
                                    md.REQUESTER_REMOTE, 1.2).success
    assert sup.drive_enable() == (False, True, True)
    _feed(sup, 1.22, drive_power_on=True, brake_set=(False, False))
    assert sup.servo_alive == {'az': True, 'el': True}
    # the el drive's last command answered a sample 0.6 s old: its servo is gone
    sup.sample('el', 1.24, 1.24, 0.64, **dict(OK_SAMPLE, drive_power_on=True,
                                              brake_set=(False, False)))
    assert not sup.servo_alive['el'] and sup.machine.mode('el') == md.MODE_PRE_STANDBY
    assert sup.drive_enable() == (False, True, False)


def test_samples_that_stop_raise_the_sensor_stale_interlock_after_two_ticks():
    sup = Supervisor(md.ModeParams(startup_hold_s=0.0), 0.5, 0.0)
    _feed(sup, 0.0)
    sup.tick(0.0)
    assert not sup.machine.interlocks('az') & md.INTERLOCK_SENSOR_STALE
    sup.tick(0.15)                       # one quiet tick past the 0.1 s timeout: not yet
    assert not sup.machine.interlocks('az') & md.INTERLOCK_SENSOR_STALE
    sup.tick(0.2)
    assert sup.machine.interlocks('az') & md.INTERLOCK_SENSOR_STALE


def test_emergency_off_disables_both_axes_and_a_drive_that_stays_powered_is_reported():
    sup = Supervisor(md.ModeParams(startup_hold_s=0.0), 0.5, 0.0)
    _feed(sup, 0.0)
    assert sup.machine.request_mode(md.AXIS_BOTH, md.MODE_EMERGENCY_OFF,
                                    md.REQUESTER_LOCAL, 0.1).success
    assert sup.drive_enable() == (True, False, False)
    for k in range(40):                  # the drive ignores it: powered, brakes released
        _feed(sup, 0.1 + 0.02 * k, drive_power_on=True, brake_set=(False, False))
    assert sup.machine.interlocks('az') & md.INTERLOCK_DRIVE_FEEDBACK
    events = sup.drain_events()
    assert any('drive powered in a non-operating mode' in e for e in events)
    assert sup.drain_events() == []


def test_servo_timeout_must_be_positive():
    with pytest.raises(ValueError, match='servo_timeout_s'):
        Supervisor(md.ModeParams(), 0.0, 0.0)


def _in_remote(grace_s=0.5):
    sup = Supervisor(md.ModeParams(startup_hold_s=0.0, feedback_grace_s=grace_s), 0.5, 0.0)
    for k in range(1, 5):
        _feed(sup, 0.02 * k, servo_mode=md.MODE_STANDBY)
        sup.tick(0.02 * k)
    assert sup.machine.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}
    assert sup.machine.request_mode(md.AXIS_BOTH, md.MODE_REMOTE_POSITION,
                                    md.REQUESTER_REMOTE, 0.1).success
    return sup


@pytest.mark.parametrize('reported, follows', [
    (md.MODE_REMOTE_POSITION, True),    # the servo executes the mode in force
    (None, True),                       # not reported (an old drive): not judged
    (md.MODE_STANDBY, False),           # it never heard the new mode
    (md.MODE_PRE_STANDBY, False),       # it lost antenna_status and holds braked
    (md.MODE_LOCAL_POSITION, False)])   # it executes another operating mode
def test_a_servo_that_does_not_follow_the_operating_mode_drops_its_axis(reported, follows):
    # finding (stop 19): the supervisor accepted an operating mode the servos never
    # followed; only the drive-feedback check (brakes still set) caught it, 0.5-0.6 s later
    # and under another name. The drive now echoes the mode of the servo's last command.
    sup = _in_remote()
    powered = dict(drive_power_on=True, brake_set=(False, False))
    for k in range(1, 20):                              # 0.02 .. 0.38 s: within the grace
        _feed(sup, 0.1 + 0.02 * k, servo_mode=reported, **powered)
    assert sup.machine.mode('az') == md.MODE_REMOTE_POSITION
    for k in range(20, 40):                             # 0.40 .. 0.78 s
        _feed(sup, 0.1 + 0.02 * k, servo_mode=reported, **powered)
    assert (sup.machine.mode('az') == md.MODE_REMOTE_POSITION) == follows
    # dropped as for a silent servo (SERVO_STALE: pre-standby), the drive disabled
    assert sup.drive_enable()[1] == follows
    events = sup.drain_events()
    said = [e for e in events if 'servo executes' in e]
    if follows:
        assert not said
    else:
        name = md.MODE_NAMES[reported]
        assert f'az servo executes {name}, not {md.MODE_NAMES[md.MODE_REMOTE_POSITION]}' \
            in said[0]
        # the axis is out of the operating mode: a servo in standby now follows it
        _feed(sup, 1.0, servo_mode=sup.machine.mode('az'))
        assert sup.servo_alive['az']


def test_a_servo_that_catches_up_within_the_grace_keeps_its_axis():
    sup = _in_remote()
    for k in range(1, 40):
        lag = k < 10                                    # follows after 0.2 s
        _feed(sup, 0.1 + 0.02 * k, servo_mode=md.MODE_STANDBY if lag else
              md.MODE_REMOTE_POSITION, drive_power_on=True, brake_set=(False, False))
    assert sup.machine.mode('el') == md.MODE_REMOTE_POSITION
    assert not [e for e in sup.drain_events() if 'servo executes' in e]
