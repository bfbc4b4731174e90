"""GREE exponential integrator (emulator.py): accuracy, stability at long steps, clipping.

References are independent of the new code: scipy solve_ivp (DOP853, rtol 1e-11) on the
readable right-hand side built on dynamics.py (Eq. 4-5) with the Dahl friction as an ODE
state (Eq. 8 differential form), and the former fixed-step RK4.  The accuracy tolerance is
the error the RK4 (100 us, the former default) reaches against the same reference in the
same test.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vla_gree import kernels
from vla_gree.disturbances import Vibration
from vla_gree.emulator import GreeEmulator, GreeStatus
from vla_gree.friction import DahlFriction
from vla_gree.params import (AccelerometerParams, DisturbanceParams, GreeParams, MDEG_RAD,
                             MotorParams)
from vla_gree.sensors import AccelNoise

EL = 0.785
RK4 = dict(integrator='rk4', dt_internal_s=100e-6)


def _quiet(v_max=300.0, jitter=0.01, **kw):
    """Report Sec. IV scenario (jitter 0.01 rad @ 20 Hz + vibration), noise off."""
    return dataclasses.replace(
        GreeParams(), motor=MotorParams(v_max_v=v_max),
        accel=AccelerometerParams(noise_rms_rad=0.0, drift_3sigma_rad=0.0),
        disturbance=DisturbanceParams(jitter_amplitude_rad=jitter), **kw)


def _rotor(p, t_end, dt=1e-3, el=EL, seed=3):
    emu = GreeEmulator(p, seed=seed)
    emu.reset(el)
    out = [emu.step(dt, el, 0.0, 0.0) for _ in range(int(round(t_end / dt)))]
    return np.array([r.rotor_angle_rad for r in out]), out


def _dop853_rotor(t_end, dt=1e-3):
    emu = GreeEmulator(_quiet(**RK4), seed=3)     # same seed: same vibration phases
    fp = emu.p.friction

    def rhs(t, x):
        je, jr, ja = emu.jitter.at(t)
        vx, vy = emu.vibration.at(t)
        d = emu._rhs(list(x[:6]), EL + je, jr, ja, vx, vy, x[6], 0.0, 0.0, 0.0)[0]
        return [*d, DahlFriction.rate(fp, x[6], jr - x[1])]

    t_eval = dt * np.arange(1, int(round(t_end / dt)) + 1)
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(7), method='DOP853', rtol=1e-11,
                    atol=1e-16, t_eval=t_eval)
    assert sol.success
    return sol.y[0]


def test_accuracy_against_dop853_at_least_that_of_rk4():
    """Jitter + vibration + Dahl friction, 0.12 s: the default step (20 ms, samples
    100 us) errs no more than RK4 at 100 us against DOP853 (bench: 3.9e-6 vs 1.6e-5 mdeg)."""
    t_end = 0.12
    ref = _dop853_rotor(t_end)
    assert np.max(np.abs(ref)) > 0.1 * MDEG_RAD           # a non-trivial response
    err_rk4 = np.max(np.abs(_rotor(_quiet(**RK4), t_end)[0] - ref))
    default = GreeParams()
    assert default.integrator == 'exponential' and default.dt_internal_s >= 1e-3
    err_new = np.max(np.abs(_rotor(_quiet(), t_end)[0] - ref))
    assert err_new <= err_rk4
    # and when one call spans many steps (the node's 20 ms), the same accuracy
    th20 = _rotor(_quiet(), t_end, dt=0.02)[0]
    assert np.max(np.abs(th20 - ref[19::20])) <= err_rk4


@pytest.mark.parametrize('h', [1e-3, 5e-3, 20e-3], ids=['1ms', '5ms', '20ms'])
def test_long_steps_stable_where_rk4_refuses(h):
    """RK4 refuses h >= 1 ms; the exponential step map is contracting and a disturbed
    rotor nulls within a few loop time constants, stepping at h."""
    with pytest.raises(ValueError, match='RK4 unstable'):
        GreeEmulator(_quiet(integrator='rk4', dt_internal_s=h), seed=0)
    p = _quiet(jitter=0.0, dt_internal_s=h)
    emu = GreeEmulator(p, seed=0)
    mu = np.abs(emu.step_map_eigenvalues)
    assert mu.max() < 1.0
    # slowest mode: the PID integrator pole w1 = 2 pi 0.01 rad/s (Eq. 12), exactly
    assert mu.max() == pytest.approx(math.exp(-p.controller.w1_rad_s * h), rel=1e-6)
    emu.reset(EL)
    emu.y[0] = emu.y[2] = 5e-4                 # rotor and pendulum 29 mdeg off the null
    rs = [emu.step(h, EL, 0.0, 0.0) for _ in range(int(round(0.2 / h)))]
    rot = np.array([r.rotor_angle_rad for r in rs])
    assert np.all(np.isfinite(rot)) and np.max(np.abs(rot)) < 1e-3
    assert abs(rot[-1]) < 1e-3 * MDEG_RAD
    assert rs[-1].status == GreeStatus.NULLED


def test_clipped_drive_follows_rk4():
    """28 V drive, jitter at el = 0.1 (the drive clips ~99 % of the time, hundreds of
    mdeg of error): the exponential integrator's clipped sub-steps (exact open loop at the
    clip, blended at the crossing) against RK4 at 25 us: within 1 % (RK4 at 100 us: 0.7 %)."""
    ref, rs_ref = _rotor(_quiet(v_max=28.0, integrator='rk4', dt_internal_s=25e-6), 0.3,
                         el=0.1)
    th, rs = _rotor(_quiet(v_max=28.0), 0.3, el=0.1)
    assert np.max(np.abs(th - ref)) < 0.01 * np.max(np.abs(ref))
    assert np.max(np.abs(ref)) > 100 * MDEG_RAD
    assert [r.status for r in rs] == [r.status for r in rs_ref]
    sat = np.mean([r.saturated_fraction for r in rs])
    assert sat == pytest.approx(np.mean([r.saturated_fraction for r in rs_ref]), abs=0.01)


def test_default_configuration_noise_statistics_match_rk4():
    """Default parameters (noise on, 28 V: the drive clips on the noise ~85 % of the time,
    switching ~2 kHz): rotor-angle spread and clipped share against RK4 at 100 us.

    Tolerance from the RK4's own seed-to-seed scatter in 6 s runs (0.375-0.419 mdeg,
    about +-6 %): 15 % on the std, 0.03 on the clipped share.
    """
    def stats(p):
        emu = GreeEmulator(p, seed=12)
        emu.reset(0.8)
        rs = [emu.step(0.02, 0.8, 0.0, 0.0) for _ in range(150)][10:]
        return (np.std([r.rotor_angle_rad for r in rs]),
                np.mean([r.saturated_fraction for r in rs]), rs)

    std_rk4, sat_rk4, _ = stats(dataclasses.replace(GreeParams(), **RK4))
    std_new, sat_new, rs = stats(GreeParams())
    assert std_new == pytest.approx(std_rk4, rel=0.15)
    assert sat_new == pytest.approx(sat_rk4, abs=0.03)
    assert sat_new > 0.5                                # clipping is really active
    assert all(r.status == GreeStatus.NULLED for r in rs)


def test_voltage_drive_builds_and_grows_like_physics():
    """Voltage drive (unstable with the Eq. 12 gains, controller.py): the step map has
    exactly the physically growing modes outside the unit circle."""
    p = dataclasses.replace(GreeParams(), motor=MotorParams(drive='voltage'))
    emu = GreeEmulator(p, seed=0)
    n_growing = sum(1 for lam in emu.eigenvalues if lam.real > 0.0)
    assert n_growing == 2
    assert sum(1 for mu in emu.step_map_eigenvalues if abs(mu) > 1.0) == n_growing


@pytest.mark.parametrize('v_max', [300.0, 28.0], ids=['unclipped', 'clipped'])
def test_voltage_drive_steps_like_rk4(v_max):
    """Voltage drive (six states: the generic path of the kernel, physically unstable with
    the Eq. 12 gains): 30 ms of growth from the null follow RK4 at 10 us within 2 %."""
    def run(**kw):
        p = dataclasses.replace(
            GreeParams(), motor=MotorParams(drive='voltage', v_max_v=v_max),
            accel=AccelerometerParams(noise_rms_rad=0.0, drift_3sigma_rad=0.0),
            disturbance=DisturbanceParams(jitter_amplitude_rad=0.01), **kw)
        emu = GreeEmulator(p, seed=3)
        emu.reset(0.3)
        rs = [emu.step(1e-3, 0.3, 0.0, 0.0) for _ in range(30)]
        return (np.array([r.rotor_angle_rad for r in rs]),
                np.mean([r.saturated_fraction for r in rs]))
    th, sat = run()
    ref, sat_ref = run(integrator='rk4', dt_internal_s=10e-6)
    assert np.max(np.abs(ref)) > 50 * MDEG_RAD            # it really grows
    assert np.max(np.abs(th - ref)) < 0.02 * np.max(np.abs(ref))
    assert sat == pytest.approx(sat_ref, abs=0.01)


def test_multisine_grid_equals_multisine():
    """The kernels' vibration on a uniform grid (one rotation per sample) equals the
    multisine evaluated at every time, over a long grid late in time."""
    vib = Vibration(DisturbanceParams(), np.random.default_rng(4))
    t0, dt, n = 1234.5, 1e-4, 4000
    got = np.empty((n + 1, 2))
    kernels.multisine_grid(t0, dt, vib.omega_rad_s, vib.phase_rad, vib.amp_m_s2, got)
    ref = vib.at_many(t0 + dt * np.arange(n + 1))
    # the reference's own argument rounding at t0: omega_max t0 eps = 5e-11 rad per line
    np.testing.assert_allclose(got, ref, rtol=0.0, atol=1e-9 * np.max(np.abs(ref)))


def test_vectorised_noise_equals_the_recursion():
    """AccelNoise.draw (kernels.gauss_markov) equals x_{k+1} = Phi x_k + xi_k."""
    acc = AccelerometerParams()
    fast = AccelNoise(acc, 1e-4, np.random.default_rng(9))
    slow = AccelNoise(acc, 1e-4, np.random.default_rng(9))
    got = fast.draw(300)
    phi, chol_q = slow._discrete(1e-4)
    xi = slow.rng.standard_normal((300, 2)) @ chol_q.T
    x = slow.x
    ref = []
    for k in range(300):
        ref.append(x)
        x = phi @ x + xi[k]
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12 * acc.noise_rms_rad)
    np.testing.assert_allclose(fast.x, x, rtol=1e-9)
