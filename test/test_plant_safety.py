"""Brakes, stow pins, limit switches, hard stops and the drive-command watchdog.

Holding capacity of the brakes (spec 3.2.7.1.3): each of the two brakes stalls its motor
at rated torque, so together they hold the rated axis torque 2 n K_T I_rated = 283,000
ft-lb; stiction adds the breakout torque.
"""

import math

import numpy as np
import pytest

from vla_plant.params import C_W_SI, FT_LB, MPH, PlantParams
from vla_plant.plant import AntennaPlant, DriveInput

RATED_N_M = 283000 * FT_LB          # spec 3.2.7.1.2
FIDS = ('rigid', 'flexible', 'geared')


def params(fidelity='rigid', **extra):
    d = {'fidelity': fidelity, 'wind.preset': 'calm'}
    d.update(extra)
    return PlantParams.from_dict(d)


@pytest.mark.parametrize('fidelity', FIDS)
@pytest.mark.parametrize('factor,holds', [(0.95, True), (1.05, False)],
                         ids=['below_capacity', 'above_capacity'])
def test_brakes_hold_up_to_their_capacity(fidelity, factor, holds):
    """A torque ramped up over 5 s (quasi-static: the structural mode at ~2 Hz would
    otherwise nearly double a step, and a step of 0.95 x capacity does slip)."""
    p = params(fidelity)
    capacity = 2 * p.az.brake_torque_n_m + p.az.breakout_torque_n_m
    assert 2 * p.az.brake_torque_n_m == pytest.approx(RATED_N_M, rel=2e-4)
    plant = AntennaPlant(p, seed=0, az0_rad=0.5)   # fail-safe start: brakes set
    shaft0 = plant.truth().az_axis_rad
    for k in range(500):
        plant.set_disturbance_torque('az', factor * capacity * min(1.0, (k + 1) / 500))
        plant.step(0.01)
    plant.step(2.0)
    moved = plant.truth().az_axis_rad - shaft0
    assert plant.sensors('az').brake_set == (True, True)
    if holds:
        # the structure deflects on K_s (and K_g) but the drive body does not move
        assert plant.state('az')[0] == 0.5
        if fidelity == 'rigid':
            assert moved == 0.0
    else:
        assert moved > 1e-4


@pytest.mark.parametrize('fidelity', FIDS)
def test_brakes_hold_against_the_rated_wind(fidelity):
    """Mean torque of 20 mph (Eq. 2.4: C_w V0^2) plus worst-case gusts (beta 26,400 ft-lb)."""
    p = PlantParams.from_dict({
        'fidelity': fidelity, 'wind.preset': 'custom',
        'wind.mean_torque_n_m': C_W_SI * (20 * MPH) ** 2,
        'wind.gust_rms_torque_n_m': 26400 * FT_LB, 'wind.gust_break_rad_s': 0.36})
    plant = AntennaPlant(p, seed=11, az0_rad=0.0)
    counts0 = plant.sensors('az').encoder_counts
    wind = np.empty(300)
    for k in range(300):
        plant.step(0.1)
        wind[k] = plant.truth().az_wind_torque_n_m
    capacity = 2 * p.az.brake_torque_n_m + p.az.breakout_torque_n_m
    assert wind.max() < capacity                 # the case is inside the brake rating
    assert wind.max() > C_W_SI * (20 * MPH) ** 2 + 26400 * FT_LB   # gusts did occur
    assert plant.state('az')[0] == 0.0
    assert abs(plant.sensors('az').encoder_counts - counts0) <= 1


def test_brakes_do_not_hold_a_steady_30_mph_wind():
    """Seed disagreement: C_w (30 mph)^2 = 387,200 ft-lb > 283,000 ft-lb of the brakes."""
    torque = C_W_SI * (30 * MPH) ** 2
    assert torque / FT_LB == pytest.approx(200 * 44.0 ** 2, rel=1e-9)
    plant = AntennaPlant(params('rigid'), seed=0)
    plant.set_disturbance_torque('az', torque)
    plant.step(1.0)
    assert plant.truth().az_axis_rad > 1e-4


def test_brakes_release_only_with_power_and_release():
    plant = AntennaPlant(params(), seed=0)
    for power, release, expect in ((False, True, True), (True, False, True),
                                   (True, True, False)):
        plant.step(0.01, az=DriveInput(power, release, (0.0, 0.0)))
        s = plant.sensors('az')
        assert s.brake_set == (expect, expect)
        assert s.drive_power_on == power


def test_watchdog_sets_the_brakes_and_removes_power():
    p = params('rigid', **{'az.breakout_torque_n_m': 0.0, 'az.coulomb_torque_n_m': 0.0,
                           'az.overspeed_trip_rad_s': 1.0})
    plant = AntennaPlant(p, seed=0)
    plant.step(0.5, az=DriveInput(True, True, (10.0, 10.0)))
    assert plant.truth().az_rate_rad_s > 0
    plant.set_command_lost('az', True)
    plant.step(1.0)
    s = plant.sensors('az')
    assert s.brake_set == (True, True) and not s.drive_power_on
    assert plant.truth().az_rate_rad_s == 0.0          # braked to a stop
    assert s.motor_current_a[0] == pytest.approx(0.0, abs=0.1)
    plant.set_command_lost('az', False)
    plant.step(0.01)
    assert plant.sensors('az').brake_set == (False, False)


@pytest.mark.parametrize('axis,stow', [('az', 0.0), ('el', math.pi / 2)], ids=['az', 'el'])
def test_stow_pin(axis, stow):
    plant = AntennaPlant(params('flexible'), seed=0, az0_rad=0.3, el0_rad=1.0)
    ok, why = plant.set_stow_pin(axis, True)
    assert not ok and 'deg from the stow position' in why
    assert not plant.sensors(axis).stow_pin_engaged
    kw = {'az0_rad': stow, 'el0_rad': 1.0} if axis == 'az' else {'el0_rad': stow}
    plant = AntennaPlant(params('flexible'), seed=0, **kw)
    ok, _ = plant.set_stow_pin(axis, True)
    assert ok and plant.sensors(axis).stow_pin_engaged
    on = DriveInput(True, True, (24.0, 24.0))
    plant.step(1.0, **{axis: on})
    plant.set_disturbance_torque(axis, 3 * RATED_N_M)
    plant.step(1.0)
    assert plant.state(axis)[0] == stow               # pinned against 3x rated torque
    plant.set_stow_pin(axis, False)
    plant.step(0.5)
    assert plant.state(axis)[0] > stow


LIMITS = [('az', 'upper', 270.0, +1), ('az', 'lower', -270.0, -1),
          ('el', 'upper', 125.0, +1), ('el', 'lower', 5.0, -1)]


def _drive_into_limit(axis, side, limit_deg, sign, faults, steps=3000):
    """Open-loop 200 % current toward a limit from 0.05 deg inside it (overspeed trip off);
    return the plant, the angle the first switch of the pair tripped at, and one step's
    travel there."""
    start = math.radians(limit_deg - sign * 0.05)
    kw = {'az0_rad': start} if axis == 'az' else {'el0_rad': start}
    plant = AntennaPlant(params('rigid', **{f'{axis}.overspeed_trip_rad_s': 1.0}), seed=0,
                         **kw)
    for index, mode in faults:
        plant.set_switch_fault(axis, side, index, mode)
    drive = DriveInput(True, True, (sign * 24.0, sign * 24.0))
    limit = math.radians(limit_deg)
    trip_angle, travel = None, None
    prev = getattr(plant.truth(), f'{axis}_axis_rad')
    for _ in range(steps):
        plant.step(0.001, **{axis: drive})
        ang = getattr(plant.truth(), f'{axis}_axis_rad')
        sw = getattr(plant.sensors(axis), f'limit_{side}')
        if any(sw) and trip_angle is None:
            trip_angle, travel = ang, abs(ang - prev)
            assert sign * (prev - limit) < 0               # not tripped before the limit
        prev = ang
    return plant, trip_angle, travel


@pytest.mark.parametrize('axis,side,limit_deg,sign', LIMITS,
                         ids=[f'{a}_{s}' for a, s, _, _ in LIMITS])
def test_limit_switches_trip_at_their_angle_and_cut_the_drive_toward_them(
        axis, side, limit_deg, sign):
    """Drive through the limit with one switch of the pair stuck open: the other trips at
    the limit angle (within one step's travel), and the drive's hardwired cut (the pair
    in series) removes the torque toward it: the axis coasts to rest short of the hard
    stop; torque away from the limit still drives it out."""
    plant, trip_angle, travel = _drive_into_limit(axis, side, limit_deg, sign,
                                                  [(1, 'stuck_open')])
    limit = math.radians(limit_deg)
    assert trip_angle is not None
    assert sign * (trip_angle - limit) >= 0 and abs(trip_angle - limit) <= travel
    s = plant.sensors(axis)
    assert getattr(s, f'limit_{side}') == (True, False)   # the stuck-open one disagrees
    assert abs(sum(s.motor_current_a)) < 0.1                # no net torque into the limit
    rest = getattr(plant.truth(), f'{axis}_axis_rad')
    assert getattr(plant.truth(), f'{axis}_rate_rad_s') == 0.0
    assert 0.0 <= sign * (rest - limit) < math.radians(3.0)  # short of the hard stop
    back = DriveInput(True, True, (-sign * 24.0, -sign * 24.0))
    plant.step(0.5, **{axis: back})
    assert sign * (getattr(plant.truth(), f'{axis}_axis_rad') - rest) < 0


@pytest.mark.parametrize('axis,side,limit_deg,sign', LIMITS,
                         ids=[f'{a}_{s}' for a, s, _, _ in LIMITS])
def test_hard_stop_holds_when_both_switches_fail_open(axis, side, limit_deg, sign):
    """With both switches of the pair stuck open nothing cuts the drive: the axis stops
    on the hard stop 3 deg beyond the limit, and pulls back off it."""
    plant, trip_angle, _ = _drive_into_limit(axis, side, limit_deg, sign,
                                             [(0, 'stuck_open'), (1, 'stuck_open')])
    assert trip_angle is None
    stop = math.radians(limit_deg) + sign * math.radians(3.0)
    at = getattr(plant.truth(), f'{axis}_axis_rad')
    assert at == pytest.approx(stop, abs=1e-9)             # resting on the hard stop
    back = DriveInput(True, True, (-sign * 24.0, -sign * 24.0))
    plant.step(0.2, **{axis: back})
    assert sign * (getattr(plant.truth(), f'{axis}_axis_rad') - stop) < 0


def test_a_stuck_closed_switch_cuts_only_its_own_side():
    plant = AntennaPlant(params('rigid', **{'az.overspeed_trip_rad_s': 1.0}), seed=0,
                         az0_rad=0.0)
    plant.set_switch_fault('az', 'lower', 0, 'stuck_closed')
    plant.step(0.2, az=DriveInput(True, True, (-10.0, -10.0)))
    assert plant.truth().az_axis_rad == 0.0                   # no torque toward lower
    plant.step(0.2, az=DriveInput(True, True, (10.0, 10.0)))
    assert plant.truth().az_axis_rad > 0.0                    # away from it: free


def test_overspeed_trips_the_drive_until_power_is_commanded_off():
    p = params('rigid', **{'az.breakout_torque_n_m': 0.0, 'az.coulomb_torque_n_m': 0.0})
    trip = p.az.overspeed_trip_rad_s
    assert trip == pytest.approx(1.5 * math.radians(20.0) / 60.0)   # 150 % of 20 deg/min
    plant = AntennaPlant(p, seed=0, az0_rad=0.0)
    fast = DriveInput(True, True, (10.0, 10.0))
    peak = 0.0
    for _ in range(3000):
        plant.step(0.001, az=fast)
        peak = max(peak, plant.truth().az_rate_rad_s)
        if plant.overspeed_tripped('az'):
            break
    assert plant.overspeed_tripped('az')
    # tripped within one 1 ms step of the threshold (the tach reads the drive body)
    assert trip < peak < trip * 1.01
    plant.step(2.0, az=fast)                 # the command still says power: stays tripped
    s = plant.sensors('az')
    assert not s.drive_power_on and s.brake_set == (True, True)
    assert plant.truth().az_rate_rad_s == 0.0
    plant.step(0.01, az=DriveInput(False, False))      # power off resets the trip
    assert not plant.overspeed_tripped('az')
    plant.step(0.01, az=fast)
    assert plant.sensors('az').drive_power_on


def test_the_interlock_chain_inhibit_overrides_any_drive_command():
    p = params('rigid', **{'az.breakout_torque_n_m': 0.0, 'az.coulomb_torque_n_m': 0.0})
    plant = AntennaPlant(p, seed=0, az0_rad=0.0)
    plant.step(0.3, az=DriveInput(True, True, (5.0, 5.0)))
    assert plant.truth().az_rate_rad_s > 0.0
    plant.set_drive_inhibit('az', True)
    assert plant.drive_inhibited('az') and not plant.drive_inhibited('el')
    plant.step(0.002, az=DriveInput(True, True, (5.0, 5.0)))   # within two plant steps
    s = plant.sensors('az')
    assert not s.drive_power_on and s.brake_set == (True, True)
    plant.step(1.0, az=DriveInput(True, True, (5.0, 5.0)))
    assert plant.truth().az_rate_rad_s == 0.0
    plant.set_drive_inhibit('az', False)
    plant.step(0.01, az=DriveInput(True, True, (5.0, 5.0)))
    assert plant.sensors('az').drive_power_on


def test_drive_input_and_plant_refuse_bad_values():
    with pytest.raises(ValueError, match='motor_current_a'):
        DriveInput(True, True, (float('nan'), 0.0))
    with pytest.raises(ValueError):
        DriveInput(True, True, (1.0,))
    plant = AntennaPlant(params(), seed=0)
    before = plant.truth()
    with pytest.raises(ValueError, match='dt_s'):
        plant.step(float('inf'))
    with pytest.raises(ValueError):
        plant.step(-1.0)
    with pytest.raises(ValueError, match='axis'):
        plant.sensors('x')
    with pytest.raises(ValueError):
        plant.set_switch_fault('az', 'upper', 0, 'melted')
    with pytest.raises(ValueError):
        plant.set_failed_motor('az', 3)
    assert plant.truth() == before


@pytest.mark.parametrize('factor,moves', [(0.9, False), (1.1, True)],
                         ids=['below_breakout', 'above_breakout'])
def test_breakout_friction(factor, moves):
    """Rigid axis, brakes released: a torque below the breakout torque does not move it;
    above it, the axis accelerates at (T - T_coulomb) / J (hand formula)."""
    p = params('rigid', **{'az.backlash_rad': 0.0})
    v_brk, v_coul = p.az.breakout_torque_n_m, p.az.coulomb_torque_n_m
    i = factor * v_brk / (31500 * 0.5) / 2            # per motor, two motors
    plant = AntennaPlant(p, seed=0, az0_rad=0.1)
    plant.step(1.0, az=DriveInput(True, True, (i, i)))
    moved = plant.truth().az_axis_rad - 0.1
    if not moves:
        assert moved == 0.0
    else:
        j = 1.8e6 * FT_LB + 2 * 31500 ** 2 * 0.005
        assert moved == pytest.approx(0.5 * (factor * v_brk - v_coul) / j, rel=1e-6)
