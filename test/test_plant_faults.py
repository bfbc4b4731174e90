"""Injected hardware faults of the plant (vla_plant.faults): the text form, and what each
does to the drive and the readings, checked against the plant's own parameters."""

import math

import numpy as np
import pytest

from vla_plant.faults import FAULT_KINDS, Fault, parse_faults
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant

DT = 0.02
RUN = (True, True, 0.0, 0.0)             # power on, brakes released, no rate
LSB_RAD = 2.0 * math.pi / 2 ** 17        # 17-bit encoder count


def plant(fidelity='rigid', **at):
    return AntennaPlant(PlantParams.from_dict({'fidelity': fidelity, 'wind.preset': 'calm'}),
                        seed=3, az0_rad=at.get('az', 0.5), el0_rad=at.get('el', 0.8))


def inject(p, text):
    for fault in parse_faults(text):
        p.set_fault(fault)


def test_parse_takes_the_text_form_and_names_a_bad_entry():
    faults = parse_faults(' az.encoder:stuck , el.encoder:jump:0.5,az.tach:lost ')
    assert faults == [Fault('az', 'encoder', 'stuck'), Fault('el', 'encoder', 'jump', 0.5),
                      Fault('az', 'tach', 'lost')]
    assert [f.text() for f in faults] == ['az.encoder:stuck', 'el.encoder:jump:0.5',
                                          'az.tach:lost']
    assert parse_faults('') == []
    for bad, word in (('az.encoder', 'axis.part:mode'), ('xx.encoder:stuck', 'axis'),
                      ('az.gearbox:stuck', 'part'), ('az.encoder:melted', 'mode'),
                      ('az.encoder:jump', 'value'), ('az.encoder:jump:abc', 'number'),
                      ('az.encoder:noisy:nan', 'value')):
        with pytest.raises(ValueError, match=word):
            parse_faults(bad)
    assert set(FAULT_KINDS) == {'encoder', 'tach', 'current', 'brake', 'supply', 'motor'}


def test_a_lost_tachometer_opens_the_rate_loop_until_the_overspeed_trip():
    p = plant('flexible')
    inject(p, 'el.tach:lost')
    trip = p.params.el.overspeed_trip_rad_s
    peak = 0.0
    for _ in range(100):
        rows = p.exchange(DT, RUN, (True, True, 1e-3, 0.0))
        assert rows[1][3] == 0.0                       # the tach reads zero
        peak = max(peak, abs(p.truth().el_rate_rad_s))
    # the rate loop, fed zero, drives the axis past the trip rate; the trip holds it off
    assert p.overspeed_tripped('el') and peak > trip
    s = p.sensors('el')
    assert not s.drive_power_on and all(s.brake_set)
    p.exchange(DT, RUN, (False, False, 0.0, 0.0))          # power off resets the trip
    assert not p.overspeed_tripped('el')


def test_a_lost_tachometer_with_no_rate_command_holds_still():
    p = plant()
    inject(p, 'az.tach:lost')
    a0 = p.truth().az_axis_rad
    for _ in range(50):
        p.exchange(DT, RUN, RUN)
    assert p.truth().az_axis_rad == pytest.approx(a0, abs=1e-9)


def test_a_brake_stuck_set_holds_against_the_drive_and_one_stuck_released_does_not_set():
    p = plant()
    inject(p, 'az.brake:stuck_set')
    cap = 2 * p.params.az.brake_torque_n_m
    a0 = p.truth().az_axis_rad
    p.set_disturbance_torque('az', 0.9 * cap)        # inside what the brakes hold
    for _ in range(50):
        p.exchange(DT, RUN, RUN)
    s = p.sensors('az')
    assert s.drive_power_on and all(s.brake_set)     # released by command, set in fact
    assert abs(p.truth().az_axis_rad - a0) < 1e-6
    q = plant()
    inject(q, 'az.brake:stuck_released')
    q.set_disturbance_torque('az', 0.5 * cap)       # half what the brakes would hold
    for _ in range(50):
        q.exchange(DT, (False, False, 0.0, 0.0), RUN)
    s = q.sensors('az')
    assert not s.drive_power_on and not any(s.brake_set)
    assert abs(q.truth().az_axis_rad - 0.5) > 1e-3      # nothing holds it


def test_a_lost_supply_removes_power_and_the_spring_brakes_set():
    p = plant()
    for _ in range(5):
        p.exchange(DT, RUN, RUN)
    assert p.sensors('el').drive_power_on
    inject(p, 'el.supply:lost')
    p.exchange(DT, RUN, RUN)
    s = p.sensors('el')
    assert not s.drive_power_on and all(s.brake_set)
    assert s.motor_current_a[0] == pytest.approx(0.0, abs=1.0)   # sense noise only
    inject(p, 'el.supply:ok')
    p.exchange(DT, RUN, RUN)
    assert p.sensors('el').drive_power_on


def test_encoder_faults_stuck_jump_and_noise():
    p = plant()
    for _ in range(3):
        p.exchange(DT, RUN, RUN)
    inject(p, 'az.encoder:stuck')
    held = p.sensors('az').encoder_angle_rad          # the count it sticks at
    for _ in range(100):
        rows = p.exchange(DT, (True, True, 2e-3, 0.0), RUN)
    assert rows[0][1] == held and p.sensors('az').encoder_angle_rad == held
    assert p.truth().az_axis_rad - held > 3e-3       # the axis moved 2e-3 rad/s x 2 s
    inject(p, 'az.encoder:jump:0.5')
    true = p.truth().az_axis_rad
    assert p.sensors('az').encoder_angle_rad - true == pytest.approx(math.radians(0.5),
                                                                     abs=1.5 * LSB_RAD)
    inject(p, 'el.encoder:noisy:0.05')
    el = np.array([p.sensors('el').encoder_angle_rad for _ in range(4000)])
    assert np.degrees(el.std()) == pytest.approx(0.05, rel=0.05)
    inject(p, 'az.encoder:ok, el.encoder:ok')
    assert p.sensors('az').encoder_angle_rad == pytest.approx(p.truth().az_axis_rad,
                                                              abs=LSB_RAD)


def test_current_sensor_full_scale_and_hot_motors():
    p = plant()
    inject(p, 'el.current:full_scale')
    assert p.sensors('el').motor_current_a == (2 * p.params.el.current_limit_a,) * 2
    assert p.exchange(DT, RUN, RUN)[1][4] == 2 * p.params.el.current_limit_a
    assert abs(sum(p.sensors('az').motor_current_a)) < 1.0   # the other: +-bias, true
    assert p.sensors('az').motor_overload == (False, False)
    inject(p, 'az.motor:hot')
    assert p.sensors('az').motor_overload == (True, True)


def test_reading_one_axis_leaves_the_other_axis_fault_alone():
    # el read first after both encoders stick: az must stick at its own count, not at the
    # blank the one-axis read used to pass for the other axis
    p = plant()
    inject(p, 'az.encoder:stuck, el.encoder:stuck')
    p.sensors('el')
    az = p.sensors('az').encoder_angle_rad
    assert az == pytest.approx(0.5, abs=LSB_RAD)
