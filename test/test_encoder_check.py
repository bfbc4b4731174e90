"""The supervisor's encoder/tachometer check (modes.EncoderTachCheck): closed-form trip
times for a stuck and a jumping encoder, no trip on consistent motion, the latch and its
reset by power off."""

import math

import numpy as np
import pytest

from vla_servo import modes as md
from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor

P = md.ModeParams(startup_hold_s=0.0)
DT = 0.02
V = math.radians(20.0) / 60.0                 # 20 deg/min
LSB = 2.0 * math.pi / 2 ** 17


def run(check, encoder, tach, t0=0.0):
    """Feed samples; return the time of the first trip (None if none)."""
    for k, (e, w) in enumerate(zip(encoder, tach)):
        t = t0 + k * DT
        if check.update(t, e, w):
            return t
    return None


def test_consistent_motion_with_quantisation_and_noise_never_trips():
    rng = np.random.default_rng(1)
    t = np.arange(0, 120.0, DT)
    rate = V * np.sin(2 * math.pi * t / 40.0)            # full speed both ways
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * DT)])
    encoder = np.round(angle / LSB) * LSB                 # one-count quantisation
    tach = rate + math.radians(1.0 / 3600.0) * rng.standard_normal(t.size)   # 1"/s
    assert run(md.EncoderTachCheck(P), encoder, tach) is None


def test_a_stuck_encoder_trips_when_the_travel_passes_the_tolerance():
    # moving at v with the count frozen: the window's disagreement is v W (the encoder 0,
    # the tach v W), allowed tol + frac v W: the first full window trips at full speed
    check = md.EncoderTachCheck(P)
    n = 200
    assert run(check, [0.0] * n, [V] * n) == P.encoder_check_window_s
    # slower: the trip waits until v W (1 - frac) > tol, i.e. never within one window at
    # v below tol / (W (1 - frac)); such an axis is creeping
    slow = P.encoder_check_tolerance_rad / (P.encoder_check_window_s *
                                            (1 - P.encoder_check_fraction))
    assert run(md.EncoderTachCheck(P), [0.0] * n, [0.9 * slow] * n) is None
    assert run(md.EncoderTachCheck(P), [0.0] * n, [1.1 * slow] * n) is not None


def test_a_jump_trips_at_the_first_full_window_and_the_trip_latches():
    check = md.EncoderTachCheck(P)
    enc = [0.0] * 30 + [math.radians(0.5)] * 30
    t_trip = run(check, enc, [0.0] * 60)
    assert t_trip == 30 * DT
    assert 'encoder moved +0.500 deg' in check.reason
    assert check.update(10.0, 0.0, 0.0) == md.INTERLOCK_ENCODER_TACH      # latched
    check.clear()
    assert check.update(10.0, 0.0, 0.0) == 0 and check.reason == ''


def test_a_gap_or_a_bad_sample_restarts_the_window():
    check = md.EncoderTachCheck(P)
    assert run(check, [0.0] * 10, [V] * 10) is None
    # a gap longer than the window: the stuck encoder is judged from the new window only
    assert check.update(5.0, 0.0, V) == 0
    assert check.update(5.0 + 0.4, 0.0, V) == 0
    assert check.update(5.0 + 0.5, 0.0, V) == md.INTERLOCK_ENCODER_TACH
    check = md.EncoderTachCheck(P)
    assert check.update(0.0, 0.0, math.inf) == 0 and check.update(0.02, 0.0, math.nan) == 0


@pytest.mark.parametrize('reading', [math.nan, math.inf, -math.inf])
def test_an_encoder_without_a_reading_latches_at_once(reading):
    check = md.EncoderTachCheck(P)
    assert check.update(0.0, 1.0, 0.0) == 0
    assert check.update(0.02, reading, 0.0) == md.INTERLOCK_ENCODER_TACH
    assert 'no position' in check.reason
    assert check.update(0.04, 1.0, 0.0) == md.INTERLOCK_ENCODER_TACH      # latched
    check.clear()
    assert check.update(0.06, 1.0, 0.0) == 0


def test_a_lost_encoder_drops_the_axis_and_its_drive_stays_braked():
    # review finding: with the encoder NaN the axis stayed in remote position, its servo
    # asking for the brakes released and setting them at every other sample
    sup = Supervisor(P, SERVO_TIMEOUT_S, 0.0)
    t = _in_remote_position(sup)
    m = sup.machine
    _sample(sup, t, math.nan, 0.0)
    assert m.mode('az') == md.MODE_PRE_STANDBY and not m.drive_enabled('az')
    assert not m.request_mode(md.AXIS_AZ, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE,
                              t + DT).success


def _sample(sup, t, encoder, tach, mode_hint=None):
    return sup.sample('az', t, t, t, tach, (0.0, 0.0), (False, False), (False, False),
                      (False, False), False, encoder, True, (False, False))


def _in_remote_position(sup) -> float:
    """Five samples at rest at 1.0 rad, then az in remote position; return the time."""
    t = 0.0
    for _ in range(5):
        _sample(sup, t, 1.0, 0.0)
        t += DT
    assert sup.machine.request_mode(md.AXIS_AZ, md.MODE_REMOTE_POSITION, md.REQUESTER_REMOTE,
                                    t).success
    return t


def test_the_supervisor_drops_the_axis_and_only_power_off_clears_the_latch():
    sup = Supervisor(P, SERVO_TIMEOUT_S, 0.0)
    t = _in_remote_position(sup)
    m = sup.machine
    for _ in range(40):                       # encoder stuck, the tach says 20 deg/min
        _sample(sup, t, 1.0, V)
        t += DT
    assert m.interlocks('az') & md.INTERLOCK_ENCODER_TACH
    assert m.mode('az') == md.MODE_PRE_STANDBY
    assert any('encoder check' in e for e in sup.drain_events())
    for _ in range(40):                       # at rest again: the latch holds
        _sample(sup, t, 1.0, 0.0)
        t += DT
    assert m.interlocks('az') & md.INTERLOCK_ENCODER_TACH
    assert m.request_mode(md.AXIS_AZ, md.MODE_POWER_OFF, md.REQUESTER_REMOTE, t).success
    _sample(sup, t, 1.0, 0.0)
    assert not m.interlocks('az') & md.INTERLOCK_ENCODER_TACH


@pytest.mark.parametrize('step_s', [0.1, 0.3, 0.45, -30.0])
def test_a_step_of_the_plants_clock_is_no_encoder_fault(step_s):
    """The axis moving at 0.25 deg/s when the plant's sample stamps step (the receipts do
    not): the tach integral is taken over the samples' time, not the step. Over the raw
    stamps a forward step inside the window latched ENCODER_TACH (the tach integrated over
    the step against 20 ms of encoder travel) and dropped the axis."""
    sup = Supervisor(P, SERVO_TIMEOUT_S, 0.0)
    v = math.radians(0.25)
    for k in range(100):
        now = k * DT
        stamp = now + (step_s if k >= 50 else 0.0)
        sup.sample('az', now, stamp, stamp, v, (0.0, 0.0), (False, False), (False, False),
                   (False, False), False, 1.0 + v * now, True, (False, False))
    assert not sup.machine.interlocks('az') & md.INTERLOCK_ENCODER_TACH
    assert sup.encoder_check['az'].reason == ''
