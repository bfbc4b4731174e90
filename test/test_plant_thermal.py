"""Motor thermal overload against the duty cycle of spec 3.2.7.1.1.

Expected times come from the specification text, not from the model:
100% continuous never trips; 150% for 2 minutes (after 18 minutes at rated, every 20
minutes) trips at 120 s; 200% for 0.5 s (after 30 minutes at rated) trips at 0.5 s; and
200% pulses closer than once a minute trip.
"""

import pytest

from vla_plant.params import AxisParams, PlantParams
from vla_plant.plant import AntennaPlant, DriveInput
from vla_plant.thermal import MotorThermal

IR = AxisParams().rated_current_a


def run_until_trip(th, current_a, duration_s, dt_s):
    """Hold ``current_a`` on both motors; return the first overload time or None."""
    t = 0.0
    while t < duration_s - 1e-12:
        th.step((current_a, current_a), dt_s)
        t += dt_s
        if any(th.overload()):
            return t
    return None


def test_rated_current_is_continuous():
    th = MotorThermal(AxisParams())
    assert run_until_trip(th, IR, 4 * 3600.0, 1.0) is None
    assert th.temperature_k()[0] == pytest.approx(293.15 + 60.0, abs=0.01)


def test_150_percent_trips_at_two_minutes_in_the_20_minute_cycle():
    """Periodic duty: 18 min rated then 150%; the trip is at 120 s once the cycle settles."""
    th = MotorThermal(AxisParams(), load=1.0)     # after 30 min at rated
    trips = []
    for _ in range(5):
        for _ in range(100):                      # 5 s: the signal clears as it cools
            th.step((IR, IR), 0.05)
        assert run_until_trip(th, IR, 18 * 60.0 - 5.0, 0.05) is None
        t = run_until_trip(th, 1.5 * IR, 180.0, 0.05)
        trips.append(t)
        # finish the 2 minutes of the cycle (if it tripped at the boundary)
        for _ in range(int(round((120.0 - min(t or 120.0, 120.0)) / 0.05))):
            th.step((1.5 * IR, 1.5 * IR), 0.05)
    assert trips[-1] == pytest.approx(120.0, abs=0.1)
    assert all(t is not None and t >= 119.9 for t in trips)


def test_150_percent_from_cold_lasts_longer():
    th = MotorThermal(AxisParams(), load=0.0)
    t = run_until_trip(th, 1.5 * IR, 3600.0, 0.1)
    assert t is not None and t > 120.0


@pytest.mark.parametrize('level,expect', [(2.0, 0.5), (1.9, None)],
                         ids=['200pct_trips_0.5s', '190pct_not_in_0.5s'])
def test_200_percent_half_second(level, expect):
    th = MotorThermal(AxisParams(), load=1.0)
    t = run_until_trip(th, level * IR, 0.5 if expect is None else 1.0, 0.001)
    if expect is None:
        assert t is None
    else:
        assert t == pytest.approx(expect, abs=0.002)


@pytest.mark.parametrize('period_s,trips', [(45.0, True), (75.0, False)],
                         ids=['twice_in_45s_trips', 'once_per_75s_ok'])
def test_200_percent_not_oftener_than_once_a_minute(period_s, trips):
    th = MotorThermal(AxisParams(), load=1.0)
    pulse = 0.49
    assert run_until_trip(th, 2.0 * IR, pulse, 0.001) is None
    assert run_until_trip(th, IR, period_s - pulse, 0.01) is None
    t = run_until_trip(th, 2.0 * IR, pulse, 0.001)
    assert (t is not None) == trips


def test_plant_raises_the_overload_signal_per_motor():
    """In the plant the signal follows the motor's own current (failed motor: none)."""
    p = PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'calm',
                               'az.failed_motor': 2, 'az.overspeed_trip_rad_s': 1.0})
    plant = AntennaPlant(p, seed=0)       # (open loop at 200 %: past the overspeed trip)
    plant.motor_thermal('az').reset(1.0)
    drive = DriveInput(True, True, (2.0 * IR, 2.0 * IR))
    plant.step(0.45, az=drive)
    assert plant.sensors('az').motor_overload == (False, False)
    plant.step(0.1)
    assert plant.sensors('az').motor_overload == (True, False)
    assert plant.sensors('el').motor_overload == (False, False)


def test_one_motor_cannot_carry_the_20_mph_mean_wind_continuously():
    """Seed disagreement (spec 3.2.7.1 one-motor operation in 20 mph gusting 30 mph):
    C_w V0^2 = 200 x (29.33 ft/s)^2 = 172,089 ft-lb needs 172,089 / 141,500 = 1.216 x
    rated current on one motor, above the 100% continuous rating: the overload must trip
    (in this model after 16 min from cold), while 1.0 x rated never does."""
    v0 = 20 * 5280 / 3600.0
    pu = 200 * v0 ** 2 / (283000 / 2)
    assert pu == pytest.approx(1.216, abs=1e-3)
    th = MotorThermal(AxisParams(), load=0.0)
    t = run_until_trip(th, pu * IR, 3600.0, 0.5)
    assert t is not None and 120.0 < t < 3600.0
