"""The compiled plant step (vla_plant.kernel): one implementation behind every entry point.

References are independent of the kernel's buffering: the gust and the sensor noise are
compared with draws taken one at a time from Generators built from the same SeedSequence
(the plant's stream layout: az gust, el gust, az sensors, el sensors), and the fast entry
points (``exchange``, ``readings``, ``PlantBank``) with the plain API of the node
(``set_drive``, ``step``, ``sensors``, ``truth``).
"""

import dataclasses
import math

import numpy as np
import pytest

from vla_plant import kernel
from vla_plant.params import PlantParams
from vla_plant.plant import (AntennaPlant, DriveInput, NOISE_BLOCK, PlantBank,
                             SENSOR_READS)
from vla_plant.wind import GustTorque

FIDS = ('rigid', 'flexible', 'geared')


def _streams(seed):
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)]


def _drive(k, axis):
    """A varied rate-mode drive sequence (power, release, rate, current feedforward)."""
    sign = 1.0 if axis == 'az' else -1.0
    return (True, k > 3, sign * 2e-4 * math.sin(0.05 * k), 2.0 * math.cos(0.11 * k))


def _drive_input(d):
    return DriveInput(d[0], d[1], rate_command_rad_s=d[2], current_feedforward_a=d[3])


def test_gust_is_the_generator_stream_one_draw_per_step():
    """Past several buffer refills the wind equals the OU recursion on scalar draws."""
    p = PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'gusty_20_30_mph'})
    w = p.wind.resolved()
    plant = AntennaPlant(p, seed=21)
    streams = _streams(21)
    gusts = [GustTorque(w.gust_rms_torque_n_m * abs(p.axis(a).wind_torque_scale),
                        w.gust_break_rad_s, streams[i]) for i, a in enumerate(('az', 'el'))]
    n = 2 * NOISE_BLOCK + 300
    for k in range(n):
        plant.step(1e-3)
        for g in gusts:
            g.step(1e-3)
        if k % 97 == 0 or k == n - 1:
            t = plant.truth()
            assert t.az_wind_torque_n_m == w.mean_torque_n_m + gusts[0].value_n_m
            assert t.el_wind_torque_n_m == w.mean_torque_n_m + gusts[1].value_n_m


def test_sensor_noise_is_the_generator_stream_three_draws_per_reading():
    """Tach, current 1, current 2 of each reading, in order, across buffer refills."""
    p = PlantParams.from_dict({'wind.preset': 'calm', 'az.tach_noise_rad_s': 1e-5})
    plant = AntennaPlant(p, seed=8)
    rng = _streams(8)[2]
    for _ in range(SENSOR_READS + 40):
        s = plant.sensors('az')
        w = rng.standard_normal(3)
        assert s.tach_rate_rad_s == plant.shaft_rate_rad_s('az') + 1e-5 * w[0]
        assert s.motor_current_a == (0.0 + 0.01 * w[1], 0.0 + 0.01 * w[2])


@pytest.mark.parametrize('fidelity', FIDS)
def test_exchange_equals_set_drive_step_and_sensors(fidelity):
    """exchange/readings give the numbers of the node's calls, to the bit."""
    p = PlantParams.from_dict({'fidelity': fidelity})
    fast = AntennaPlant(p, seed=5, az0_rad=0.2, el0_rad=1.1)
    slow = AntennaPlant(p, seed=5, az0_rad=0.2, el0_rad=1.1)
    rows = fast.readings()
    for k in range(NOISE_BLOCK // 20 + 30):          # past a gust buffer refill
        for i, axis in enumerate(('az', 'el')):
            r = dataclasses.astuple(slow.sensors(axis))
            expect = [r[2], r[3], r[4], r[5], *r[6], *r[7], *r[8], r[9][0], r[10], r[11],
                      *r[12], *r[13], r[14]]
            assert rows[i] == [float(v) for v in expect]
        da, de = _drive(k, 'az'), _drive(k, 'el')
        rows = fast.exchange(0.02, da, de)
        slow.step(0.02, az=_drive_input(da), el=_drive_input(de))
        assert fast.truth() == slow.truth()
    # a remainder step takes the general path, with the same numbers
    da, de = _drive(7, 'az'), _drive(7, 'el')
    fast.exchange(0.0137, da, de)
    slow.step(0.0137, az=_drive_input(da), el=_drive_input(de))
    assert fast.truth() == slow.truth()


def test_exchange_refuses_a_non_finite_input_without_changing_the_plant():
    plant = AntennaPlant(seed=1)
    before = plant.truth()
    state = plant.state('az')
    with pytest.raises(ValueError, match='finite'):
        plant.exchange(0.02, (True, True, math.nan, 0.0), (True, True, 0.0, 0.0))
    with pytest.raises(ValueError):
        plant.exchange(0.02, (True, True, None, 0.0), (True, True, 0.0, 0.0))
    assert plant.truth() == before
    np.testing.assert_array_equal(plant.state('az'), state)


def _bank_configs():
    return [PlantParams.from_dict({'fidelity': f, 'wind.preset': w})
            for f, w in (('flexible', 'worst_case'), ('rigid', 'calm'),
                         ('geared', 'gusty_20_30_mph'), ('flexible', 'worst_case'))]


@pytest.mark.parametrize('parallel', [False, True], ids=['serial', 'prange'])
def test_bank_equals_plants_stepped_alone(parallel):
    """PlantBank.exchange / step over mixed fidelities equals each plant on its own."""
    params = _bank_configs()
    alone = [AntennaPlant(p, seed=s, az0_rad=0.1 * s) for s, p in enumerate(params)]
    banked = [AntennaPlant(p, seed=s, az0_rad=0.1 * s) for s, p in enumerate(params)]
    bank = PlantBank(banked, parallel=parallel)
    rows = bank.readings().tolist()
    expect = [p.readings() for p in alone]
    for k in range(NOISE_BLOCK // 20 + 20):
        assert rows == expect
        drives = [(_drive(k + i, 'az'), _drive(k - i, 'el')) for i in range(len(alone))]
        rows = bank.exchange(0.02, drives).tolist()
        expect = [p.exchange(0.02, da, de) for p, (da, de) in zip(alone, drives)]
    assert rows == expect
    for p in banked:
        p.set_disturbance_torque('az', 1e5)
    for p in alone:
        p.set_disturbance_torque('az', 1e5)
    bank.step(0.05)
    for p in alone:
        p.step(0.05)
    assert [p.truth() for p in banked] == [p.truth() for p in alone]
    assert [p.sensors('el') for p in banked] == [p.sensors('el') for p in alone]


def test_bank_refuses_mixed_plants():
    a = AntennaPlant(PlantParams.from_dict({'step_s': 1e-3}))
    b = AntennaPlant(PlantParams.from_dict({'step_s': 2e-3}))
    with pytest.raises(ValueError, match='step_s'):
        PlantBank([a, b])
    with pytest.raises(ValueError, match='twice'):
        PlantBank([a, a])
    with pytest.raises(ValueError):
        PlantBank([])


def test_encode_matches_python_rounding_and_modulo():
    """The compiled encoder: nearest count (half to even, as round()), floor modulo."""
    q = 2 * math.pi / 2 ** 17
    for a in (-4.5 * q, -0.5 * q, 0.5 * q, 1.5 * q, -3.0, 2.9, math.radians(-269.9)):
        counts, decoded, bits = kernel.encode(a, 17, True)
        total = round(a / q)
        assert counts == total % 2 ** 17
        assert bits & 1 == (1 if total < 0 else 0)
