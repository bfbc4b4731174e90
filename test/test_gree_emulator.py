"""GREE emulator: the report's nonlinear-simulation claim (< 1 mdeg, Sec. IV) and behaviour.

Where the claim holds and where it does not is stated with numbers:
- gravity-sensing accelerometer (the report's model), jitter 0.01 rad at 20 Hz plus the
  vibration stand-in, drive able to deliver the jitter torque: error < 1 mdeg (the rotor
  error is k_r/|char(j w)| times the l0-lever torque k_x l0 A w^2 cos(el), ~0.36 mdeg at
  el = 0.1 rad), checked against the linear prediction;
- at the chosen 28 V supply the jitter torque (0.80 cos(el) N m) exceeds the 0.223 N m
  limit below el ~ 1.29 rad: the claim fails there (hundreds of mdeg, SATURATED);
- a specific-force accelerometer cannot tell vibration from tilt: error ~ a/g.
"""

import dataclasses
import math

import control as ct
import numpy as np
import pytest

from vla_gree.controller import design_pid
from vla_gree.emulator import GreeEmulator, GreeStatus
from vla_gree.params import (AccelerometerParams, DisturbanceParams, EncoderParams,
                             GreeParams, MassParams, MDEG_RAD, MotorParams)

TWO_PI = 2.0 * math.pi
JIT_A, JIT_HZ = 0.01, 20.0            # report Sec. IV


def _params(v_max=28.0, mode='gravity', jitter=JIT_A, vib=0.01, quantum=None, **kw):
    enc = EncoderParams() if quantum is None else EncoderParams(quantum_rad=quantum)
    return dataclasses.replace(
        GreeParams(), motor=MotorParams(v_max_v=v_max),
        accel=AccelerometerParams(mode=mode, noise_rms_rad=0.0, drift_3sigma_rad=0.0),
        disturbance=DisturbanceParams(jitter_amplitude_rad=jitter, vib_rms_m_s2=vib),
        encoder=enc, **kw)


def _run(p, el, t_end=0.6, settle=0.2, dt=1e-3, seed=3):
    emu = GreeEmulator(p, seed=seed)
    emu.reset(el)
    out = []
    for _ in range(int(round(t_end / dt))):
        r = emu.step(dt, el, 0.0, 0.0)
        if r.time_s > settle:
            out.append(r)
    return out


def _jitter_rotor_prediction(el):
    """|theta1| from the jitter torque through the closed loop (python-control)."""
    p = GreeParams()
    m = p.mass
    kx = m.l1_m * (m.m1_kg + m.m2_kg) + m.k1_m * m.m2_kg
    w = TWO_PI * JIT_HZ
    torque = kx * m.l0_m * JIT_A * w * w * abs(math.cos(el))   # Eq. 4a RHS with Eq. 5b
    kr = 1.0 / (m.i1_kg_m2 + m.m1_kg * m.l1_m ** 2)
    wn2 = m.omega0_rad_s ** 2 + p.friction.k_n_m_rad * kr
    s = ct.tf('s')
    plant = kr / (s ** 2 + wn2)
    g = design_pid(p, back_emf=False)
    p1 = TWO_PI * 2000.0
    h = g.b1_s * s + g.b0 + ct.tf([g.b_m1_per_s], [1, 0])
    dist = ct.feedback(plant, 0.191 / 24.0 * 287.0 * h * (2 * p1 * s + p1 ** 2) / (s + p1) ** 2)
    return torque * abs(dist(1j * w))


@pytest.mark.parametrize('el', [0.1, 0.785, 1.5], ids=['el0.1', 'el0.785', 'el1.5'])
def test_report_claim_holds_with_gravity_sensing_and_enough_drive(el):
    """Jitter 0.01 rad @ 20 Hz + vibration: error < 1 mdeg; rotor motion as predicted."""
    rs = _run(_params(v_max=300.0), el)
    err = max(abs(r.elevation_rad - r.el_true_rad) for r in rs)
    assert err < 1.0 * MDEG_RAD
    rotor = max(abs(r.rotor_angle_rad) for r in rs)
    pred = _jitter_rotor_prediction(el)
    if pred > 0.05 * MDEG_RAD:
        assert rotor == pytest.approx(pred, rel=0.15)
    assert all(r.status == GreeStatus.NULLED for r in rs)


def test_report_claim_fails_at_low_elevation_with_28v_drive():
    """At 28 V the drive cannot supply the 0.80 cos(el) N m jitter torque at el = 0.1."""
    p = _params(v_max=28.0)
    need = p.mass.k_x_kg_m * p.mass.l0_m * JIT_A * (TWO_PI * JIT_HZ) ** 2 * math.cos(0.1)
    limit = p.motor.k_t_n_m_a * p.motor.i_max_a
    assert need > 3 * limit
    rs = _run(p, 0.1)
    err = max(abs(r.elevation_rad - r.el_true_rad) for r in rs)
    assert err > 10 * MDEG_RAD
    assert any(r.status == GreeStatus.SATURATED for r in rs)


def test_specific_force_sensing_reads_vibration_as_tilt():
    """Specific-force accelerometer, vibration only: the rotor follows the apparent vertical,
    theta1 ~ -y0''/g (hand derivation from Eq. 4b's RHS), far above 1 mdeg."""
    p = _params(mode='specific_force', jitter=0.0, vib=0.01)
    emu = GreeEmulator(p, seed=4)
    emu.reset(0.785)
    rot, pred = [], []
    for _ in range(600):
        r = emu.step(1e-3, 0.785, 0.0, 0.0)
        _, ay = emu.vibration.at(r.time_s)
        if r.time_s > 0.2:
            rot.append(r.rotor_angle_rad)
            pred.append(-ay / p.mass.g_m_s2)
    rot, pred = np.array(rot), np.array(pred)
    assert np.std(rot - pred) < 0.1 * np.std(pred)
    assert np.max(np.abs(rot)) > 10 * MDEG_RAD


def test_slew_at_the_vla_rate_stays_nulled():
    """A 20 deg/min elevation slew (spec 3.2.7.1) with plant-rate truth: error < 1 mdeg."""
    p = _params(jitter=0.0, quantum=0.0)
    emu = GreeEmulator(p, seed=1)
    rate = math.radians(20.0) / 60.0
    el0 = 0.5
    emu.reset(el0, rate)
    errs, status = [], []
    for k in range(1, 301):
        t = 5e-3 * k
        r = emu.step(5e-3, el0 + rate * t, rate, 0.0)
        errs.append(r.elevation_rad - (el0 + rate * t))
        status.append(r.status)
    assert max(abs(e) for e in errs[40:]) < 0.2 * MDEG_RAD
    assert all(s == GreeStatus.NULLED for s in status[40:])


@pytest.mark.parametrize('mount,cal', [(0.01, 0.01), (0.01, 0.0), (-0.02, 0.005)],
                         ids=['calibrated', 'uncalibrated', 'mis-calibrated'])
def test_calibration_maps_gree_to_boresight(mount, cal):
    """Reading = true elevation + mount offset - calibration offset."""
    enc = EncoderParams(quantum_rad=0.0, mount_offset_rad=mount, calibration_offset_rad=cal)
    p = dataclasses.replace(_params(jitter=0.0, vib=0.0), encoder=enc)
    rs = _run(p, 0.9, t_end=0.1, settle=0.05)
    err = np.mean([r.elevation_rad - r.el_true_rad for r in rs])
    assert err == pytest.approx(mount - cal, abs=1e-7)


def test_bad_input_refused_and_state_kept():
    """NaN, inf and non-positive dt raise ValueError naming the value; state unchanged."""
    emu = GreeEmulator(GreeParams(), seed=0)
    emu.reset(0.5)
    emu.step(0.01, 0.5, 0.0, 0.0)
    before = (emu.time_s, list(emu.y), emu.reading)
    for args, name in [((0.01, math.nan, 0.0, 0.0), 'el_rad'),
                       ((0.01, 0.5, math.inf, 0.0), 'el_rate_rad_s'),
                       ((0.0, 0.5, 0.0, 0.0), 'dt_s'), ((-1.0, 0.5, 0.0, 0.0), 'dt_s')]:
        with pytest.raises(ValueError, match=name):
            emu.step(*args)
        assert (emu.time_s, list(emu.y), emu.reading) == before


@pytest.mark.parametrize('build,name', [
    (lambda: MassParams(m1_kg=-1.0), 'm1_kg'),
    (lambda: MotorParams(drive='pwm'), 'drive'),
    (lambda: AccelerometerParams(mode='laser'), 'mode'),
    (lambda: EncoderParams(mount_offset_rad=2.0), 'mount_offset_rad'),
    (lambda: DisturbanceParams(vib_f_lo_hz=50.0), 'vib_f_lo_hz'),
    (lambda: GreeParams.from_dict({'mass.zz': 1.0}), 'mass.zz'),
], ids=['neg-mass', 'drive', 'accel-mode', 'offset', 'vib-band', 'unknown-key'])
def test_parameters_validated(build, name):
    """Constructors refuse bad values, naming them."""
    with pytest.raises(ValueError, match=name.replace('.', r'\.')):
        build()


def test_params_dict_round_trip():
    """from_dict(to_dict()) rebuilds the same parameters (the node's flat names)."""
    p = _params(v_max=40.0, mode='specific_force')
    assert GreeParams.from_dict(p.to_dict()) == p


@pytest.mark.parametrize('mode,drive', [('gravity', 'current'), ('specific_force', 'current'),
                                        ('gravity', 'voltage')],
                         ids=['gravity-current', 'sf-current', 'gravity-voltage'])
def test_fast_rhs_equals_reference(mode, drive):
    """The inlined inner-loop RHS equals the readable one built on dynamics.py (Eq. 4-5)."""
    p = dataclasses.replace(GreeParams(), accel=AccelerometerParams(mode=mode),
                            motor=MotorParams(drive=drive))
    emu = GreeEmulator(p, seed=0)
    rng = np.random.default_rng(2)
    for _ in range(50):
        y = list(rng.normal(0.0, [1e-3, 1e-2, 1e-3, 1e-2, 1e-4, 1e-2]))
        args = (float(rng.uniform(0, 1.5)), *rng.normal(0.0, [0.1, 1.0, 0.1, 0.1]).tolist(),
                float(rng.uniform(-5e-3, 5e-3)), *rng.normal(0.0, [1e-5, 1e-2, 1e-5]).tolist())
        ref = emu._rhs(y, *args)
        fast = emu._fast_rhs(y, *args)
        np.testing.assert_allclose(fast[0], ref[0], rtol=1e-9, atol=1e-12)
        assert fast[1:] == pytest.approx(ref[1:], rel=1e-12, abs=1e-15)
