"""17-bit encoders (spec 3.2.6), overlap bits, tachometer noise, sensor fields.

Quantisation statistics: the encoder reports the nearest count, so for angles spread
over many counts the error is uniform on [-q/2, q/2): mean 0 (sd of the sample mean
q/sqrt(12 N)), std q/sqrt(12). For a uniform variable mu4 = q^4/80 and sigma^4 = q^4/144,
so Var(s^2) = (mu4 - sigma^4)/N and the relative sd of s^2 is sqrt(144/80 - 1)/sqrt(N)
= 0.894/sqrt(N). 5 sd are allowed.
"""

import math

import numpy as np
import pytest

from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant, AxisSensorReading, encode

Q = 2 * math.pi / 131072          # spec 3.2.6: 17 bits


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_encoder_error_is_uniform_with_std_q_over_sqrt12(axis):
    rng = np.random.default_rng(42)
    n = 20000
    lo, hi = (-1.5 * math.pi, 1.5 * math.pi) if axis == 'az' else (0.09, 2.18)
    ang = rng.uniform(lo, hi, n)
    err = np.array([encode(a, 17, axis == 'az')[1] for a in ang]) - ang
    assert np.max(np.abs(err)) <= Q / 2 + 1e-15
    assert abs(np.mean(err)) < 5 * Q / math.sqrt(12 * n)
    s2 = np.var(err)
    assert abs(s2 / (Q ** 2 / 12) - 1) < 5 * 0.894 / math.sqrt(n)
    # uniform: each quarter of [-q/2, q/2) holds a quarter of the errors (binomial 5 sd)
    hist, _ = np.histogram(err, bins=4, range=(-Q / 2, Q / 2))
    assert np.all(np.abs(hist - n / 4) < 5 * math.sqrt(n * 0.25 * 0.75))


def test_encoder_step_is_one_count():
    a = 1.234
    c0, d0, _ = encode(a, 17, False)
    steps = []
    prev = d0
    for k in range(1, 200):
        _, d, _ = encode(a + k * Q / 10, 17, False)
        if d != prev:
            steps.append(d - prev)
        prev = d
    assert len(steps) == 20
    assert np.allclose(steps, Q, rtol=0, atol=1e-15)
    assert c0 == int(round(a / Q))


OVERLAP = [(100.0, 0, 1), (-260.0, 1, 1), (45.0, 0, 0), (-45.0, 1, 0), (-0.003, 1, 0),
           (-0.0001, 0, 0)]


@pytest.mark.parametrize('az_deg,bit0,bit1', OVERLAP, ids=[f'{a:+g}deg' for a, _, _ in OVERLAP])
def test_azimuth_overlap_bits_resolve_the_wrap(az_deg, bit0, bit1):
    """+100 and -260 deg give the same counts; the overlap bits tell them apart."""
    a = math.radians(az_deg)
    counts, decoded, bits = encode(a, 17, True)
    assert counts == int(round((a % (2 * math.pi)) / Q)) % 131072
    assert bits & 1 == bit0 and (bits >> 1) & 1 == bit1
    assert abs(decoded - a) <= Q / 2 + 1e-12


def test_sensor_reading_has_the_message_fields():
    from dataclasses import fields
    msg_fields = {'axis', 'encoder_counts', 'encoder_angle_rad', 'encoder_overlap_bits',
                  'tach_rate_rad_s', 'motor_current_a', 'motor_temperature_k',
                  'motor_overload', 'brake_set', 'drive_power_on', 'limit_upper',
                  'limit_lower', 'stow_pin_engaged'}
    assert msg_fields <= {f.name for f in fields(AxisSensorReading)}


def test_tach_noise_has_the_parameter_rms():
    p = PlantParams.from_dict({'wind.preset': 'calm', 'az.tach_noise_rad_s': 1e-5})
    plant = AntennaPlant(p, seed=3, az0_rad=-2.0)
    x = np.array([plant.sensors('az').tach_rate_rad_s for _ in range(4000)])
    assert np.mean(x) == pytest.approx(0.0, abs=5 * 1e-5 / math.sqrt(4000))
    # sd of the sample std of a Gaussian: sigma / sqrt(2 N)
    assert np.std(x) == pytest.approx(1e-5, abs=5 * 1e-5 / math.sqrt(8000))
    s = plant.sensors('az')
    assert abs(s.encoder_angle_rad - plant.truth().az_axis_rad) <= Q / 2
    assert s.encoder_overlap_bits & 1 == 1
