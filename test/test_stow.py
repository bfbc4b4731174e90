"""Stow on wind, on lost contact and on request (vla_servo.stow), through the pure cores:
the rules as tables over every combination, the whole sequence closed loop on the harness
(supervisor, both servos, the plant), and the plant's anemometer and pin actuators."""

import itertools
import math

import numpy as np
import pytest

from vla_bringup.harness import AntennaCores
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant
from vla_servo import modes as md
from vla_servo import stow as sw
from vla_servo.axis_loop import ALL_MODES
from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor

MPH = 0.44704                      # [m/s], written here again: the test's own number
FAST = sw.StowParams(wind_holdoff_s=2.0, wind_resume_hold_s=5.0, heartbeat_hold_s=1.0,
                     heartbeat_stow_s=3.0)


def test_the_constants_agree_with_the_interfaces():
    from vla_interfaces.msg import AntennaStatus as A, DriveEnable as D
    from vla_plant import plant
    assert (sw.PIN_HOLD, sw.PIN_INSERT, sw.PIN_WITHDRAW) == \
        (D.PIN_HOLD, D.PIN_INSERT, D.PIN_WITHDRAW) == \
        (plant.PIN_HOLD, plant.PIN_INSERT, plant.PIN_WITHDRAW)
    assert (sw.STOW_NONE, sw.STOW_SLEWING, sw.STOW_STOWED) == \
        (A.STOW_NONE, A.STOW_SLEWING, A.STOW_STOWED)
    assert (sw.CONTACT_UNARMED, sw.CONTACT_OK, sw.CONTACT_HOLD, sw.CONTACT_LOST) == \
        (A.CONTACT_UNARMED, A.CONTACT_OK, A.CONTACT_HOLD, A.CONTACT_LOST)
    assert sw.CAUSE_BITS == {sw.CAUSE_WIND: A.STOW_CAUSE_WIND,
                             sw.CAUSE_CONTACT: A.STOW_CAUSE_CONTACT,
                             sw.CAUSE_OPERATOR: A.STOW_CAUSE_OPERATOR,
                             sw.CAUSE_FOUND: A.STOW_CAUSE_FOUND}


def test_the_default_thresholds_are_the_specifications_20_and_30_mph():
    p = sw.StowParams()
    assert p.wind_stow_mean_m_s == pytest.approx(20 * MPH)
    assert p.wind_stow_gust_m_s == pytest.approx(30 * MPH)
    assert p.el_stow_rad == pytest.approx(math.pi / 2) and math.isnan(p.az_stow_rad)


@pytest.mark.parametrize('change, word', [
    ({'wind_resume_mean_m_s': 9.0}, 'wind_resume_mean_m_s'),
    ({'wind_resume_gust_m_s': 14.0}, 'wind_resume_gust_m_s'),
    ({'heartbeat_stow_s': 5.0}, 'T2'),
    ({'wind_holdoff_s': math.nan}, 'wind_holdoff_s'),
    ({'pin_window_rad': 0.0}, 'pin_window_rad'),
    ({'el_stow_rad': math.inf}, 'el_stow_rad'),
])
def test_bad_stow_parameters_are_refused_by_name(change, word):
    with pytest.raises(ValueError, match=word):
        sw.StowParams(**{'heartbeat_hold_s': 10.0, **change})


@pytest.mark.parametrize('axis, deg, taken', [
    ('el', 130.0, False), ('el', 2.0, False), ('az', 100.0 * 180.0 / math.pi, False),
    ('az', -271.0, False), ('el', 124.9, True), ('el', 90.0, True), ('az', -269.9, True),
    ('az', math.nan, True)])
def test_a_stow_position_past_the_travel_is_refused_at_start(axis, deg, taken):
    # review finding: el 130 deg was taken, and a stow then never ended (the servo holds
    # where it is for a target past the travel; every request refused 'stowing')
    stow = sw.StowParams(**{f'{axis}_stow_rad': math.radians(deg)})
    if taken:
        Supervisor(md.ModeParams(), SERVO_TIMEOUT_S, 0.0, stow)
    else:
        with pytest.raises(ValueError, match=f'{axis}_stow_rad=.*outside the {axis} travel'):
            Supervisor(md.ModeParams(), SERVO_TIMEOUT_S, 0.0, stow)


def test_the_wind_watch_holds_off_and_has_hysteresis():
    w = sw.WindWatch(FAST)
    hi, mid, lo = (9.5, 10.0), (8.0, 10.0), (5.0, 8.0)    # mean, gust [m/s]
    # (time, reading, too_high, fallen)
    table = [(0.0, hi, False, False), (1.9, hi, False, False), (2.0, hi, True, False),
             (3.0, mid, False, False),       # below the stow threshold, above the resume one
             (4.0, lo, False, False), (8.9, lo, False, False), (9.0, lo, False, True),
             (9.5, mid, False, False),       # the hold restarts
             (10.0, (5.0, 13.0), False, False)]     # a gust above the resume threshold
    for t, (mean, gust), high, fallen in table:
        assert w.reading(t, mean, gust) == ''
        assert (w.too_high, w.fallen(t)) == (high, fallen), t
    assert not w.fallen(10.0 + FAST.wind_timeout_s + 1.0)      # no reading: not fallen
    for bad in ((math.nan, 1.0), (1.0, math.inf), (-1.0, 1.0), (5.0, 4.0)):
        assert 'refused' in w.reading(11.0, *bad)
    assert (w.mean_m_s, w.gust_m_s) == (5.0, 13.0)             # refused: nothing changed


@pytest.mark.parametrize('hold_s, last_s, t_s, state', [
    (1.0, None, 100.0, sw.CONTACT_UNARMED),      # never heard: not armed
    (0.0, 0.0, 100.0, sw.CONTACT_UNARMED),       # 0: the check is off
    (1.0, 10.0, 10.5, sw.CONTACT_OK),
    (1.0, 10.0, 11.5, sw.CONTACT_HOLD),
    (1.0, 10.0, 13.5, sw.CONTACT_LOST),
])
def test_the_contact_watch_states(hold_s, last_s, t_s, state):
    c = sw.ContactWatch(sw.StowParams(heartbeat_hold_s=hold_s, heartbeat_stow_s=3.0))
    if last_s is not None:
        c.heartbeat(last_s)
    assert c.state(t_s) == state


def _supervisor(**kw) -> Supervisor:
    return Supervisor(md.ModeParams(startup_hold_s=0.0), SERVO_TIMEOUT_S, 0.0,
                      sw.StowParams(**{'wind_holdoff_s': 0.0, 'wind_resume_hold_s': 1.0,
                                       'heartbeat_hold_s': 1.0, 'heartbeat_stow_s': 2.0,
                                       **kw}))


@pytest.mark.parametrize('requester, authority, causes, fallen, contact_ok', list(
    itertools.product((md.REQUESTER_REMOTE, md.REQUESTER_LOCAL), (0, 1),
                      ('wind', 'contact', 'operator', 'wind+contact'), (False, True),
                      (False, True))))
def test_the_release_rule_over_every_combination(requester, authority, causes, fallen,
                                                 contact_ok):
    sup = _supervisor()
    t = 0.0
    sup.heartbeat(t)
    if 'wind' in causes:
        sup.anemometer(t, 10.0, 12.0)                  # above 20 mph: stow
    if 'contact' in causes:
        t = 2.5                                        # past T2
        sup.tick(t)
    if causes == 'operator':
        assert sup.request_stow(True, md.REQUESTER_LOCAL, t).success
    assert sup.stow.stowing
    t += 0.1
    reading = (3.0, 5.0) if fallen else (8.0, 9.0)     # below 15 mph, or not
    sup.anemometer(t, *reading)
    t += 1.5
    sup.anemometer(t, *reading)
    if contact_ok:
        sup.heartbeat(t)
    if authority == md.AUTHORITY_LOCAL:
        assert sup.machine.request_authority(md.REQUESTER_LOCAL, True, t).success
    # the rule, written out: the local unit always may unless the wind has not fallen;
    # the central computer not under local authority, nor without its heartbeat
    expect = not ('wind' in causes and not fallen)
    if requester == md.REQUESTER_REMOTE:
        expect &= authority == md.AUTHORITY_REMOTE
        expect &= not ('contact' in causes and not contact_ok)
    d = sup.request_stow(False, requester, t)
    assert d.success == expect, d.message
    assert sup.stow.stowing == (not expect)
    if not expect:
        assert d.message.startswith('release refused: ')


@pytest.mark.parametrize('mode, requester', list(itertools.product(ALL_MODES, (0, 1))))
def test_while_stowing_every_request_but_emergency_off_and_power_off_is_refused(
        mode, requester):
    sup = _supervisor()
    assert sup.request_stow(True, md.REQUESTER_REMOTE, 0.0).success
    before = sup.machine.modes
    d = sup.machine.request_mode(md.AXIS_BOTH, mode, requester, 0.1)
    if mode in (md.MODE_EMERGENCY_OFF, md.MODE_POWER_OFF):
        assert d.success
    else:
        assert not d.success and sup.machine.modes == before
        assert 'stow' in d.message, d.message


def _cores(el_deg: float, **stow) -> AntennaCores:
    params = PlantParams.from_dict({'fidelity': 'flexible', 'wind.preset': 'calm'})
    return AntennaCores(params, 3, 0.3, math.radians(el_deg),
                        stow_params=sw.StowParams(**{**FAST.__dict__, **stow}),
                        anemometer_window_s=3.0)


def _run_until(ant: AntennaCores, condition, limit_s: float) -> float:
    t0 = ant.t
    while not condition():
        assert ant.t - t0 < limit_s, f'not within {limit_s} s'
        ant.sample()
    return ant.t - t0


def slew_time_s(distance_rad: float, rate_rad_s: float, accel_rad_s2: float) -> float:
    """Rest to rest under a rate and an acceleration limit (the trapezoid, closed form)."""
    if distance_rad <= rate_rad_s ** 2 / accel_rad_s2:
        return 2.0 * math.sqrt(distance_rad / accel_rad_s2)
    return distance_rad / rate_rad_s + rate_rad_s / accel_rad_s2


def test_a_wind_ramp_stows_within_the_slew_time_and_it_resumes_after_the_hysteresis():
    ant = _cores(88.0)
    sup, m = ant.sup, ant.sup.machine
    _run_until(ant, lambda: m.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}, 2.0)
    assert m.request_mode(md.AXIS_BOTH, md.MODE_LOCAL_POSITION, md.REQUESTER_LOCAL,
                          ant.t).success
    for mean in (6.0, 8.0, 9.5):                       # the ramp, to 21 mph
        ant.plant.set_wind_speeds(mean, mean + 2.0)
        for _ in range(50):
            ant.sample()
    _run_until(ant, lambda: sup.stow.state == sw.STOW_SLEWING, 10.0)
    assert m.mode('el') == md.MODE_STOW and m.mode('az') == md.MODE_STANDBY
    assert 'wind mean' in sup.stow.reason
    took = _run_until(ant, lambda: sup.stow.state == sw.STOW_STOWED, 120.0)
    deg_min = math.radians(1.0) / 60.0
    slew = slew_time_s(math.radians(90.0 - 88.0), 20 * deg_min, 15 * deg_min / 60)
    # the shaped slew, its smoothing, the pin's settle time and one exchange at most
    assert took <= slew + ant.loops['el'].reference_smoothing_s + FAST.pin_settle_s + 1.0, \
        (took, slew)
    for a in md.AXES:
        assert ant.braked(a)
    assert ant.readings['el'].stow_pin_engaged
    assert abs(ant.readings['el'].encoder_angle_rad - math.pi / 2) <= FAST.pin_window_rad
    d = m.request_mode(md.AXIS_BOTH, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE, ant.t)
    assert not d.success and 'stowing' in d.message
    assert not sup.request_stow(False, md.REQUESTER_REMOTE, ant.t).success   # still windy
    ant.plant.set_wind_speeds(3.0, 5.0)
    waited = _run_until(ant, lambda: sup.request_stow(False, md.REQUESTER_REMOTE,
                                                      ant.t).success, 30.0)
    # the anemometer's 3 s window to fall below 15 mph, then the 5 s hold
    assert FAST.wind_resume_hold_s <= waited <= FAST.wind_resume_hold_s + 3.0 + 1.0
    _run_until(ant, lambda: m.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}, 1.0)
    assert not ant.readings['el'].stow_pin_engaged
    assert m.request_mode(md.AXIS_BOTH, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE,
                          ant.t).success


def test_a_cut_heartbeat_holds_then_stows_and_its_return_allows_the_release():
    ant = _cores(89.5)
    sup, m = ant.sup, ant.sup.machine
    ant.heartbeat_period_s = 0.5
    _run_until(ant, lambda: m.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}, 2.0)
    assert m.request_mode(md.AXIS_BOTH, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE,
                          ant.t).success
    for _ in range(50):
        ant.sample()
    ant.kill('central')
    cut = ant.t
    _run_until(ant, lambda: m.mode('el') != md.MODE_REMOTE_POSITION, 3.0)
    assert m.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}
    assert FAST.heartbeat_hold_s - 0.5 <= ant.t - cut <= FAST.heartbeat_hold_s + 0.1
    d = m.request_mode(md.AXIS_BOTH, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE, ant.t)
    assert not d.success and 'heartbeat' in d.message
    _run_until(ant, lambda: sup.stow.stowing, 5.0)
    assert FAST.heartbeat_stow_s - 0.5 <= ant.t - cut <= FAST.heartbeat_stow_s + 0.1
    assert sup.stow.causes.keys() == {sw.CAUSE_CONTACT}
    _run_until(ant, lambda: sup.stow.state == sw.STOW_STOWED, 60.0)
    assert 'heartbeat' in sup.request_stow(False, md.REQUESTER_REMOTE, ant.t).message
    ant.resume('central')
    _run_until(ant, lambda: sup.stow.contact.state(ant.t) == sw.CONTACT_OK, 1.0)
    assert sup.request_stow(False, md.REQUESTER_REMOTE, ant.t).success


def test_a_restarted_supervisor_finds_the_antenna_stowed_and_pulls_no_pin():
    ant = _cores(90.0, pin_settle_s=0.2)
    sup = ant.sup
    _run_until(ant, lambda: sup.machine.mode('el') == md.MODE_STANDBY, 2.0)
    assert sup.request_stow(True, md.REQUESTER_LOCAL, ant.t).success
    _run_until(ant, lambda: sup.stow.state == sw.STOW_STOWED, 30.0)
    ant.kill('supervisor')
    ant.restart('supervisor')
    assert ant.sup.stow_pins() == (sw.PIN_HOLD, sw.PIN_HOLD)    # before it senses anything
    for _ in range(25):
        ant.sample()
        assert ant.readings['el'].stow_pin_engaged
    assert ant.sup.stow.causes.keys() == {sw.CAUSE_FOUND}
    assert ant.sup.stow.state == sw.STOW_STOWED
    assert ant.sup.request_stow(False, md.REQUESTER_LOCAL, ant.t).success
    _run_until(ant, lambda: not ant.readings['el'].stow_pin_engaged, 1.0)
    ant.sample()                       # the supervisor sees it out: back to hold
    assert ant.sup.stow_pins() == (sw.PIN_HOLD, sw.PIN_HOLD)


def test_the_anemometer_reads_the_wind_the_plant_blows():
    """The speed's mean and spread are V0 and sigma_V1 = (V_gust - V0)/3 (the reading of
    'V0 gusting to V_gust' of WindParams), and the mean torque is C_w (V0^2 + sigma^2)
    with C_w = 200 lb s^2/ft (memo Eq. 2.8, 2.11) in SI, converted here."""
    plant = AntennaPlant(PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'calm'}),
                         seed=5)
    assert plant.wind_speed_m_s() == 0.0
    v0, vg = 9.0, 13.5
    plant.set_wind_speeds(v0, vg)
    speeds = []
    for _ in range(50000):                 # 5000 s at 0.1 s: 1800 gust correlation times
        plant.step(0.1)
        speeds.append(plant.wind_speed_m_s())
    sigma = (vg - v0) / 3.0
    # 3 sigma of the estimates: sigma sqrt(2 / (wg T)) for the mean, 1/sqrt(wg T) relative
    # for the spread (T = 5000 s, wg = 0.36 rad/s)
    assert np.mean(speeds) == pytest.approx(v0, abs=0.15)
    assert np.std(speeds) == pytest.approx(sigma, rel=0.08)
    c_w = 200.0 * 4.4482216152605 * 0.3048 / 0.3048 ** 2     # lb s^2/ft -> N m/(m/s)^2
    assert plant._axes[0].mean_wind_n_m == pytest.approx(c_w * (v0 ** 2 + sigma ** 2))
    assert plant._axes[0].gust.rms_torque_n_m == pytest.approx(2 * c_w * v0 * sigma)
    with pytest.raises(ValueError):
        plant.set_wind_speeds(9.0, 8.0)           # a gust below the mean
    assert plant.wind_speeds == (v0, vg)


def test_the_worst_case_presets_anemometer_is_15_mph_below_the_stow_thresholds():
    from vla_plant.params import WindParams
    w = WindParams(preset='worst_case').resolved()
    assert w.mean_speed_m_s == pytest.approx(15 * MPH)
    assert w.gust_speed_m_s < sw.StowParams().wind_stow_gust_m_s
    g = WindParams(preset='gusty_20_30_mph').resolved()
    assert (g.mean_speed_m_s, g.gust_speed_m_s) == pytest.approx((20 * MPH, 30 * MPH))


def test_the_pin_actuator_holds_inserts_within_its_window_and_leaves_a_hand_pin():
    plant = AntennaPlant(PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'calm'}),
                         el0_rad=math.radians(89.0))
    ok, why = plant.command_stow_pin('el', sw.PIN_INSERT)
    assert not ok and 'from the stow position' in why
    assert not plant.sensors('el').stow_pin_engaged
    assert plant.command_stow_pin('el', 7)[0] is False
    plant = AntennaPlant(PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'calm'}),
                         el0_rad=math.pi / 2)
    assert plant.command_stow_pin('el', sw.PIN_INSERT) == (True, 'stow pin inserted')
    assert plant.command_stow_pin('el', sw.PIN_HOLD) == (True, '')
    assert plant.sensors('el').stow_pin_engaged
    assert plant.set_stow_pin('el', True)[0]                  # a hand pin as well
    plant.command_stow_pin('el', sw.PIN_WITHDRAW)
    assert plant.sensors('el').stow_pin_engaged               # the hand pin stays
    plant.set_stow_pin('el', False)
    assert not plant.sensors('el').stow_pin_engaged


@pytest.mark.parametrize('requester, authority', list(itertools.product(
    (md.REQUESTER_REMOTE, md.REQUESTER_LOCAL), (md.AUTHORITY_REMOTE, md.AUTHORITY_LOCAL))))
def test_a_stow_is_taken_from_the_requester_with_authority_and_from_the_local_unit(
        requester, authority):
    # review finding: the central computer's stow slewed an antenna the local unit held
    sup = _supervisor()
    if authority == md.AUTHORITY_LOCAL:
        assert sup.machine.request_authority(md.REQUESTER_LOCAL, True, 0.0).success
    before = (sup.machine.modes, sup.stow.state, dict(sup.stow.causes))
    d = sup.request_stow(True, requester, 0.1)
    taken = not (requester == md.REQUESTER_REMOTE and authority == md.AUTHORITY_LOCAL)
    assert d.success == taken and sup.stow.stowing == taken, d.message
    if not taken:
        assert 'local control unit holds' in d.message
        assert (sup.machine.modes, sup.stow.state, dict(sup.stow.causes)) == before


def test_lost_contact_stows_only_once_the_local_unit_gives_authority_back():
    # spec 3.2.2.1: local rate "shall not depend on the central computer"; review finding:
    # a lost heartbeat stowed an antenna under the local unit's authority
    sup = _supervisor()
    m = sup.machine
    sup.heartbeat(0.0)
    assert m.request_authority(md.REQUESTER_LOCAL, True, 0.0).success
    sup.tick(2.5)                                       # past T2 (2 s)
    assert not sup.stow.stowing
    assert m.request_authority(md.REQUESTER_LOCAL, False, 3.0).success
    sup.tick(3.05)
    assert sup.stow.stowing and set(sup.stow.causes) == {sw.CAUSE_CONTACT}


def test_a_stow_stopped_by_an_emergency_off_finishes_once_powered_on_again():
    # review finding: power on was refused while stowing, and the release while the wind
    # lasted: the axis stayed where the emergency off stopped it, powered off
    ant = _cores(88.0)
    sup, m = ant.sup, ant.sup.machine
    _run_until(ant, lambda: m.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}, 2.0)
    assert sup.request_stow(True, md.REQUESTER_LOCAL, ant.t).success
    _run_until(ant, lambda: m.mode('el') == md.MODE_STOW, 2.0)
    for _ in range(25):
        ant.sample()
    assert m.request_mode(md.AXIS_BOTH, md.MODE_EMERGENCY_OFF, md.REQUESTER_LOCAL,
                          ant.t).success
    assert m.request_mode(md.AXIS_BOTH, md.MODE_POWER_OFF, md.REQUESTER_LOCAL, ant.t).success
    d = m.request_mode(md.AXIS_BOTH, md.MODE_LOCAL_RATE, md.REQUESTER_LOCAL, ant.t)
    assert not d.success and 'stow' in d.message      # still only power on is taken
    assert m.request_mode(md.AXIS_BOTH, md.MODE_STANDBY, md.REQUESTER_LOCAL, ant.t).success
    _run_until(ant, lambda: sup.stow.state == sw.STOW_STOWED, 120.0)
    assert abs(ant.readings['el'].encoder_angle_rad - math.pi / 2) <= FAST.pin_window_rad


@pytest.mark.parametrize('causes, only, taken', [
    (('wind',), 0, True), (('wind',), 1 | 2, True), (('wind', 'operator'), 1 | 2, False),
    (('wind', 'operator'), 0, True), (('operator',), 1, False), (('operator',), 4, True)])
def test_a_release_for_some_causes_only_leaves_a_stow_with_another(causes, only, taken):
    # review finding: the array controller's resume of a wind stow, racing an operator's
    # stow, cleared both; it now asks to release wind or contact only
    sup = _supervisor()
    sup.heartbeat(0.0)
    if 'wind' in causes:
        sup.anemometer(0.0, 10.0, 12.0)
    if 'operator' in causes:
        assert sup.request_stow(True, md.REQUESTER_REMOTE, 0.0).success
    for t in (0.1, 1.6):
        sup.anemometer(t, 3.0, 5.0)                   # the wind fallen for the hold
        sup.heartbeat(t)
    d = sup.request_stow(False, md.REQUESTER_REMOTE, 1.6, release_only_causes=only)
    assert d.success == taken and sup.stow.stowing == (not taken), d.message
    if not taken:
        assert 'operator' in d.message and set(sup.stow.causes) == set(causes)
