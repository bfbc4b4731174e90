"""The encoder interpolated between counts by the tachometer (vla_servo.reference
.EncoderInterpolator): never farther than one count from the truth, far closer than the raw
counts once synced, and back on the reading after a fault."""

import math

import numpy as np
import pytest

from vla_servo.reference import EncoderInterpolator

Q = 2.0 * math.pi / (1 << 17)           # spec 3.2.6: 17 bits, 9.9 arcsec
DT = 0.02


def _reading(x):
    """The nearest count (as the plant's encoder reports it)."""
    return round(x / Q) * Q


def _motion(seconds, seed):
    """A shaft moving as an axis does: a slow sinusoid on a ramp, sampled every DT."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, seconds, DT)
    amp, w, v0, phase = rng.uniform(5, 50) * Q, rng.uniform(0.2, 2.0), rng.uniform(-30, 30) * Q, \
        rng.uniform(0, 2 * math.pi)
    x = 1.0 + rng.uniform(-0.5, 0.5) * Q + v0 * t + amp * np.sin(w * t + phase)
    rate = v0 + amp * w * np.cos(w * t + phase)
    return x, rate


@pytest.mark.parametrize('seed', range(5))
def test_the_estimate_stays_within_a_count_and_beats_the_raw_counts(seed):
    x, rate = _motion(60.0, seed)
    interp = EncoderInterpolator(Q)
    est = np.array([interp.position(_reading(xi), wi, DT) for xi, wi in zip(x, rate)])
    err = est - x
    assert np.max(np.abs(err)) <= Q * (1 + 1e-9)
    raw = np.array([_reading(xi) for xi in x]) - x
    # the raw counts: uniform error, q / sqrt(12) rms; the estimate after 30 s of sync
    assert np.std(raw[1500:]) == pytest.approx(Q / math.sqrt(12.0), rel=0.2)
    assert np.sqrt(np.mean(err[1500:] ** 2)) < 0.1 * Q


def test_a_first_count_change_after_rest_is_a_slow_correction_not_a_step():
    # half a count off its reading at the start, then moving: the estimate must not jump
    x0 = 1.0 + 0.49 * Q
    interp = EncoderInterpolator(Q)
    rate = 20.0 * Q                                     # 200 arcsec/s
    prev = interp.position(_reading(x0), rate, DT)     # starts moving at its first sample
    for k in range(1, 500):
        x = x0 + rate * k * DT
        est = interp.position(_reading(x), rate, DT)
        assert abs(est - prev - rate * DT) <= interp.SYNC_RATE_RAD_S * DT * (1 + 1e-9) + 1e-15
        prev = est


def test_a_lost_tach_or_a_jumping_encoder_restarts_at_the_reading():
    interp = EncoderInterpolator(Q)
    assert interp.position(_reading(1.0), 0.0, DT) == _reading(1.0)
    assert interp.position(_reading(1.0), math.nan, DT) == _reading(1.0)
    jumped = _reading(1.0 + 10.0 * Q)
    interp.position(_reading(1.0), 0.0, DT)
    assert interp.position(jumped, 0.0, DT) == jumped
    with pytest.raises(ValueError):
        EncoderInterpolator(0.0)
