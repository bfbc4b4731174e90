"""Mode state machine, interlocks, override and authority (spec 3.2.1-3.2.3).

Expected outcomes come from a table written here from the spec text (not from the code).
"""

import itertools

import pytest

from vla_servo import axis_loop as al
from vla_servo import modes as md

M = md.ModeParams
ALL = list(range(7))
OPER = (4, 5, 6)
NAMES = {0: 'emergency', 1: 'power_off', 2: 'pre_standby', 3: 'standby', 4: 'local_rate',
         5: 'local_position', 6: 'remote_position', 7: 'stow'}


def machine_in(mode: int) -> md.ModeMachine:
    """Return a machine with both axes in ``mode``, reached by legitimate requests (the
    stow slew, 7, as the stow enters it)."""
    if mode == al.MODE_STOW:
        return machine_stowing()
    if mode == 1:
        return md.ModeMachine(M(power_on_at_start=False), 0.0)
    if mode == 2:
        return md.ModeMachine(M(startup_hold_s=10.0), 0.0)
    m = md.ModeMachine(M(startup_hold_s=0.0), 0.0)
    m.update(0.0, {'az': 0, 'el': 0})
    assert m.modes == {'az': 3, 'el': 3}
    if mode == 0:
        assert m.request_mode(md.AXIS_BOTH, 0, md.REQUESTER_LOCAL, 0.5).success
    elif mode in OPER:
        assert m.request_mode(md.AXIS_BOTH, mode, md.REQUESTER_REMOTE, 0.5).success
    assert m.modes == {'az': mode, 'el': mode}
    return m


def expected(start: int, req: int):
    """(success, resulting az mode) from spec 3.2.1-3.2.3 (AXIS_AZ requested)."""
    if req == 0:
        return True, 0                       # 3.2.1.1 from anywhere
    if req == 1:
        return True, 1                       # power off / emergency reset
    if start == 0:
        return False, 0                      # emergency needs a reset first
    if req in (2, 3) and start == 1:
        return True, 2                       # power on -> pre-standby (3.2.1.3)
    if req == 2:
        return False, start                  # pre-standby is never requested
    if start in (1, 2):
        return False, start                  # not powered / still in pre-standby
    if req == 3:
        return True, 3
    return True, req                         # operating: from standby or directly


AXIS_IDS = {md.AXIS_AZ: 'az', md.AXIS_EL: 'el', md.AXIS_BOTH: 'both'}
CASES = [pytest.param(s, r, q, x, id=f'{NAMES[s]}-to-{NAMES[r]}-by-'
                      f'{"local" if q else "remote"}-{AXIS_IDS[x]}')
         for s, r, q, x in itertools.product(ALL, ALL, (0, 1), AXIS_IDS)]


@pytest.mark.parametrize('start,req,requester,axis', CASES)
def test_transition_table(start, req, requester, axis):
    m = machine_in(start)
    before = m.snapshot()
    d = m.request_mode(axis, req, requester, 1.0)
    ok, mode = expected(start, req)
    assert d.success is ok, d.message
    assert d.message
    if not ok:
        assert m.snapshot() == before, 'a refusal changed the state'
    asked = {md.AXIS_AZ: ('az',), md.AXIS_EL: ('el',), md.AXIS_BOTH: md.AXES}[axis]
    # emergency off, power off and power on are antenna-wide; the rest the axes asked
    wide = req in (0, 1) or (start == 1 and req in (2, 3))
    for a in md.AXES:
        assert m.mode(a) == (mode if a in asked or wide else start), a
        assert m.brakes_set(a) == (m.mode(a) not in OPER)


def machine_stowing() -> md.ModeMachine:
    """Both axes in the stow slew (mode 7), entered as the stow enters it."""
    m = machine_in(3)
    m.stow_refusal = 'stowing: stow requested by the test'
    for a in md.AXES:
        m.stow_axis(a, slew=True)
    assert m.modes == {'az': al.MODE_STOW, 'el': al.MODE_STOW}
    return m


@pytest.mark.parametrize('req,requester,axis', [
    pytest.param(r, q, x, id=f'stow-to-{NAMES.get(r, "stow")}-by-{"local" if q else "remote"}'
                 f'-{AXIS_IDS[x]}')
    for r, q, x in itertools.product(ALL + [al.MODE_STOW], (0, 1), AXIS_IDS)])
def test_from_the_stow_slew_only_emergency_off_and_power_off_are_taken(req, requester, axis):
    m = machine_stowing()
    before = m.snapshot()
    d = m.request_mode(axis, req, requester, 1.0)
    if req in (0, 1):
        assert d.success and m.modes == {'az': req, 'el': req} and not m.power_on
    else:
        assert not d.success and 'stow' in d.message and m.snapshot() == before
    for a in md.AXES:
        assert m.drive_enabled(a) == (m.mode(a) == al.MODE_STOW)


@pytest.mark.parametrize('start,req', [pytest.param(s, r, id=f'{NAMES[s]}-to-{NAMES[r]}')
                                       for s, r in itertools.product(ALL, ALL)])
def test_remote_refused_while_local_holds_authority(start, req):
    m = machine_in(start)
    assert m.request_authority(md.REQUESTER_LOCAL, True, 1.0).success
    before = m.snapshot()
    d = m.request_mode(md.AXIS_BOTH, req, md.REQUESTER_REMOTE, 1.0)
    if req == 0:
        assert d.success and m.modes == {'az': 0, 'el': 0}
    else:
        assert not d.success and 'local control unit' in d.message
        assert m.snapshot() == before


@pytest.mark.parametrize('start', ALL, ids=[NAMES[s] for s in ALL])
@pytest.mark.parametrize('requester', [0, 1], ids=['remote', 'local'])
def test_emergency_off_from_every_state(start, requester):
    m = machine_in(start)
    d = m.request_mode(md.AXIS_EL, 0, requester, 1.0)
    assert d.success
    assert m.modes == {'az': 0, 'el': 0} and not m.power_on
    assert m.brakes_set('az') and m.brakes_set('el')
    assert m.interlocks('az') & md.INTERLOCK_EMERGENCY_OFF


@pytest.mark.parametrize('bad', [
    pytest.param(dict(axis=7, mode=3), id='unknown-axis'),
    pytest.param(dict(axis=2, mode=99), id='unknown-mode'),
    pytest.param(dict(axis=2, mode=3, requester=5), id='unknown-requester')])
def test_unknown_inputs_refused(bad):
    m = machine_in(3)
    before = m.snapshot()
    d = m.request_mode(bad['axis'], bad['mode'], bad.get('requester', 0), 1.0)
    assert not d.success and 'unknown' in d.message and m.snapshot() == before


def test_startup_sequence_of_the_demo():
    m = md.ModeMachine(M(startup_hold_s=2.0), 100.0)
    assert m.modes == {'az': 2, 'el': 2} and m.power_on
    d = m.request_mode(md.AXIS_BOTH, 6, md.REQUESTER_REMOTE, 100.5)
    assert not d.success and 'start-up hold' in d.message
    m.update(101.0, {'az': 0, 'el': 0})
    assert m.modes == {'az': 2, 'el': 2}
    m.update(102.0, {'az': 0, 'el': 0})
    assert m.modes == {'az': 3, 'el': 3}
    assert m.request_mode(md.AXIS_BOTH, 6, md.REQUESTER_REMOTE, 102.1).success
    assert m.modes == {'az': 6, 'el': 6}


def test_prestandby_held_while_interlock_present():
    m = md.ModeMachine(M(startup_hold_s=0.0), 0.0)
    m.update(5.0, {'az': md.INTERLOCK_STOW, 'el': 0})
    assert m.modes == {'az': 2, 'el': 3}
    d = m.request_mode(md.AXIS_AZ, 4, md.REQUESTER_LOCAL, 5.0)
    assert not d.success and 'stow' in d.message
    m.update(6.0, {'az': 0})
    assert m.mode('az') == 3


def _sensor_case(kind):
    """Monitor inputs that trip one interlock (kind) and the expected bit."""
    base = dict(tach_rate_rad_s=0.0, motor_current_a=(1.0, -1.0),
                motor_overload=(False, False), limit_upper=(False, False),
                limit_lower=(False, False), stow_pin_engaged=False)
    bit = {'limit_upper': md.INTERLOCK_LIMIT_UPPER, 'limit_lower': md.INTERLOCK_LIMIT_LOWER,
           'switch_fault': md.INTERLOCK_LIMIT_SWITCH_FAULT,
           'overspeed': md.INTERLOCK_OVERSPEED, 'overload': md.INTERLOCK_OVERLOAD,
           'thermal': md.INTERLOCK_MOTOR_THERMAL, 'stow': md.INTERLOCK_STOW}[kind]
    if kind == 'limit_upper':
        base['limit_upper'] = (True, True)
    elif kind == 'limit_lower':
        base['limit_lower'] = (True, True)
    elif kind == 'switch_fault':
        base['limit_upper'] = (True, False)
    elif kind == 'overspeed':
        base['tach_rate_rad_s'] = -1.3 * al.AxisLoopParams().rate_limit_rad_s
    elif kind == 'overload':
        base['motor_current_a'] = (24.36, 24.36)
    elif kind == 'thermal':
        base['motor_overload'] = (False, True)
    elif kind == 'stow':
        base['stow_pin_engaged'] = True
    return base, bit


KINDS = ['limit_upper', 'limit_lower', 'switch_fault', 'overspeed', 'overload', 'thermal',
         'stow', 'sensor_stale']


@pytest.mark.parametrize('mode', OPER + (al.MODE_STOW,),
                         ids=[NAMES[o] for o in OPER + (al.MODE_STOW,)])
@pytest.mark.parametrize('kind', KINDS)
@pytest.mark.parametrize('axis', md.AXES)
def test_interlock_in_operating_mode_drops_to_prestandby(mode, kind, axis):
    m = machine_in(mode)
    mon = md.InterlockMonitor(m.params)
    if kind == 'sensor_stale':
        bits, bit = md.INTERLOCK_SENSOR_STALE, md.INTERLOCK_SENSOR_STALE
    else:
        inp, bit = _sensor_case(kind)
        bits = mon.update(1.0, **inp)
        if kind in ('overload', 'switch_fault'):
            # 200 % is allowed for 0.5 s (spec 3.2.7.1.1); a pair may disagree for 0.5 s
            assert not bits & bit
            bits = mon.update(1.6, **inp)
    assert bits & bit
    other = 'el' if axis == 'az' else 'az'
    assert m.update(1.6, {axis: bits, other: 0})
    assert m.mode(axis) == 2 and m.brakes_set(axis)
    assert m.mode(other) == mode
    assert md.interlock_text(bit) in m.message
    m.update(2.0, {axis: 0})
    assert m.mode(axis) == 3, 'pre-standby must leave for standby when clear'


def test_thermal_overload_reported():
    mon = md.InterlockMonitor(M())
    inp, _ = _sensor_case('thermal')
    mon.update(0.0, **inp)
    assert mon.thermal_reported
    assert 'thermal' in md.interlock_text(md.INTERLOCK_MOTOR_THERMAL)


@pytest.mark.parametrize('side,away', [('upper', -1.0), ('lower', 1.0)])
def test_override_only_away_from_the_limit(side, away):
    bit = md.INTERLOCK_LIMIT_UPPER if side == 'upper' else md.INTERLOCK_LIMIT_LOWER
    m = machine_in(6)
    d = m.request_override(md.AXIS_AZ, True, md.REQUESTER_LOCAL, 1.0)
    assert not d.success and 'no az limit' in d.message
    m.update(1.0, {'az': bit}, {'az': 0.0})
    assert m.mode('az') == 2
    assert m.request_override(md.AXIS_AZ, True, md.REQUESTER_LOCAL, 1.1).success
    m.update(1.2, {'az': bit}, {'az': 0.0})
    assert m.mode('az') == 3                       # limit masked: standby by itself
    assert m.request_mode(md.AXIS_AZ, 4, md.REQUESTER_LOCAL, 1.3).success
    m.update(1.4, {'az': bit}, {'az': away * 1e-4})
    assert m.mode('az') == 4 and m.override('az')  # moving out: allowed
    m.update(1.5, {'az': bit}, {'az': -away * 1e-4})
    assert m.mode('az') == 2 and not m.override('az'), 'into the limit revokes it'
    assert 'revoked' in m.message


def test_override_refused_on_switch_fault_and_withdrawn_when_out():
    m = machine_in(3)
    m.update(1.0, {'el': md.INTERLOCK_LIMIT_LOWER | md.INTERLOCK_LIMIT_SWITCH_FAULT})
    d = m.request_override(md.AXIS_EL, True, md.REQUESTER_REMOTE, 1.0)
    assert not d.success and 'disagree' in d.message
    m.update(2.0, {'el': md.INTERLOCK_LIMIT_LOWER})
    assert m.request_override(md.AXIS_EL, True, md.REQUESTER_REMOTE, 2.0).success
    m.update(3.0, {'el': 0})
    assert not m.override('el') and 'withdrawn' in m.message


def test_authority_take_release():
    m = machine_in(6)
    assert m.request_authority(md.REQUESTER_LOCAL, True, 1.0).success
    assert m.modes == {'az': 3, 'el': 3}           # remote stream no longer obeyed
    d = m.request_authority(md.REQUESTER_REMOTE, True, 1.0)
    assert not d.success and 'release' in d.message
    d = m.request_override(md.AXIS_AZ, True, md.REQUESTER_REMOTE, 1.0)
    assert not d.success and 'authority' in d.message
    assert m.request_mode(md.AXIS_AZ, 5, md.REQUESTER_LOCAL, 1.0).success
    assert m.request_authority(md.REQUESTER_LOCAL, False, 2.0).success
    assert m.authority == md.AUTHORITY_REMOTE
    assert m.request_mode(md.AXIS_BOTH, 6, md.REQUESTER_REMOTE, 2.0).success


def test_mode_numbers_match_the_interface():
    from vla_interfaces.msg import AxisStatus as s
    assert (s.MODE_EMERGENCY_OFF, s.MODE_POWER_OFF, s.MODE_PRE_STANDBY, s.MODE_STANDBY,
            s.MODE_LOCAL_RATE, s.MODE_LOCAL_POSITION, s.MODE_REMOTE_POSITION, s.MODE_STOW) == \
        tuple(range(8)) == al.ALL_MODES
    assert al.MODE_STOW == s.MODE_STOW
    for name in md.INTERLOCK_NAMES:
        assert name in (s.INTERLOCK_LIMIT_UPPER, s.INTERLOCK_LIMIT_LOWER, s.INTERLOCK_OVERSPEED,
                        s.INTERLOCK_OVERLOAD, s.INTERLOCK_MOTOR_THERMAL, s.INTERLOCK_STOW,
                        s.INTERLOCK_LIMIT_SWITCH_FAULT, s.INTERLOCK_EMERGENCY_OFF,
                        s.INTERLOCK_SENSOR_STALE, s.INTERLOCK_SERVO_STALE,
                        s.INTERLOCK_DRIVE_FEEDBACK, s.INTERLOCK_ENCODER_TACH)
    for name in ('LIMIT_UPPER', 'LIMIT_LOWER', 'OVERSPEED', 'OVERLOAD', 'MOTOR_THERMAL', 'STOW',
                 'LIMIT_SWITCH_FAULT', 'EMERGENCY_OFF', 'SENSOR_STALE', 'SERVO_STALE',
                 'ENCODER_TACH',
                 'DRIVE_FEEDBACK'):
        assert getattr(md, 'INTERLOCK_' + name) == getattr(s, 'INTERLOCK_' + name), name


def test_silent_servo_holds_prestandby_and_drops_operating_axis():
    m = md.ModeMachine(M(startup_hold_s=0.0), 0.0)
    m.update(0.0, {'az': 0, 'el': 0}, servo_ok={'az': False, 'el': True})
    assert m.modes == {'az': 2, 'el': 3}
    assert m.interlocks('az') & md.INTERLOCK_SERVO_STALE
    assert not m.interlocks('el') & md.INTERLOCK_SERVO_STALE
    d = m.request_mode(md.AXIS_BOTH, 6, md.REQUESTER_REMOTE, 0.1)
    assert not d.success and 'az servo is not reporting' in d.message
    m.update(0.2, {}, servo_ok={'az': True})
    assert m.request_mode(md.AXIS_BOTH, 6, md.REQUESTER_REMOTE, 0.3).success
    m.update(0.4, {}, servo_ok={'el': False})
    assert m.modes == {'az': 6, 'el': 2} and 'el servo is not reporting' in m.message


# The authority rules of spec 3.2.2-3.2.3 written out independently: for every authority
# holder, requester and requested mode, whether the request may change anything.
def _authority_allows(authority, requester, mode):
    if mode == md.MODE_EMERGENCY_OFF:
        return True                                     # from anyone, always
    if requester == md.REQUESTER_REMOTE and authority == md.AUTHORITY_LOCAL:
        return False                                    # the local unit holds command
    if mode == md.MODE_REMOTE_POSITION and authority == md.AUTHORITY_LOCAL:
        return False                                    # nobody selects remote then
    return True


@pytest.mark.parametrize('authority', [md.AUTHORITY_REMOTE, md.AUTHORITY_LOCAL])
@pytest.mark.parametrize('requester', [md.REQUESTER_REMOTE, md.REQUESTER_LOCAL])
@pytest.mark.parametrize('mode', [md.MODE_EMERGENCY_OFF, md.MODE_POWER_OFF, md.MODE_STANDBY,
                                  md.MODE_LOCAL_RATE, md.MODE_LOCAL_POSITION,
                                  md.MODE_REMOTE_POSITION])
def test_authority_rules_over_every_combination(authority, requester, mode):
    m = md.ModeMachine(M(startup_hold_s=0.0), 0.0)
    m.update(0.0, {'az': 0, 'el': 0}, servo_ok={'az': True, 'el': True})
    if authority == md.AUTHORITY_LOCAL:
        assert m.request_authority(md.REQUESTER_LOCAL, True, 0.1).success
    before = m.modes
    d = m.request_mode(md.AXIS_AZ, mode, requester, 0.2)
    if _authority_allows(authority, requester, mode):
        assert d.success, d.message
    else:
        assert not d.success and m.modes == before
        assert 'authority' in d.message


def test_withdrawing_the_override_on_a_tripped_limit_drops_the_axis_at_once():
    # review finding: the axis stayed in local rate, drive enabled, on the tripped limit
    # until the next sensor sample
    m = md.ModeMachine(md.ModeParams(startup_hold_s=0.0), 0.0)
    m.update(0.0, {'az': 0, 'el': 0})
    m.update(1.0, {'az': md.INTERLOCK_LIMIT_UPPER}, {'az': -1e-3})
    assert m.request_override(md.AXIS_AZ, True, md.REQUESTER_LOCAL, 1.1).success
    m.update(1.2, {'az': md.INTERLOCK_LIMIT_UPPER}, {'az': -1e-3})
    assert m.request_mode(md.AXIS_AZ, md.MODE_LOCAL_RATE, md.REQUESTER_LOCAL, 1.3).success
    d = m.request_override(md.AXIS_AZ, False, md.REQUESTER_LOCAL, 1.4)
    assert d.success and 'pre-standby' in d.message
    assert m.mode('az') == md.MODE_PRE_STANDBY and not m.drive_enabled('az')
    assert m.mode('el') == md.MODE_STANDBY


def test_an_override_ends_once_the_axis_creeps_past_the_margin_into_its_limit():
    # review finding: a creep just under override_creep_rad_s went on for ever (0.93 deg
    # past the switch in 30 min); the tach integrated since the grant ends it at the
    # travel check's margin
    p = md.ModeParams(startup_hold_s=0.0)
    m = md.ModeMachine(p, 0.0)
    m.update(0.0, {'az': 0, 'el': 0})
    w = 0.9 * p.override_creep_rad_s
    m.update(1.0, {'az': md.INTERLOCK_LIMIT_UPPER}, {'az': w})
    assert m.request_override(md.AXIS_AZ, True, md.REQUESTER_LOCAL, 1.0).success
    t, expected = 1.0, 1.0 + p.travel_check_margin_rad / w
    while m.override('az'):
        t += 0.02
        m.update(t, {'az': md.INTERLOCK_LIMIT_UPPER}, {'az': w})
        assert t < expected + 1.0
    assert t == pytest.approx(expected, abs=0.05)
    assert m.interlocks('az') & md.INTERLOCK_LIMIT_UPPER and 'deg since the grant' in m.message
    # moving away from the limit keeps it however long
    m.update(t + 0.02, {'az': md.INTERLOCK_LIMIT_UPPER}, {'az': -w})
    assert m.request_override(md.AXIS_AZ, True, md.REQUESTER_LOCAL, t + 0.02).success
    for k in range(1, 5000):
        m.update(t + 0.02 + 0.02 * k, {'az': md.INTERLOCK_LIMIT_UPPER}, {'az': -w})
    assert m.override('az')
