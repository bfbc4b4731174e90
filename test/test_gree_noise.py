"""GREE noise and drift (report Sec. II, Fig. 4): emulated levels against independent numbers.

- accelerometer noise: 0.32 mdeg rms, 250 Hz noise-equivalent bandwidth;
- the emulated elevation reading's noise against a Lyapunov covariance of the hand-
  linearised closed loop (Eq. 4 + PID of Eq. 10-12 + the noise shaping filter);
- bias drift: 3 sigma after detrending over 27 days against the exact expectation of the
  detrended variance of the Gauss-Markov process, and against the report's 0.8 mdeg.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from vla_gree.controller import design_pid
from vla_gree.emulator import GreeEmulator
from vla_gree.params import (AccelerometerParams, DisturbanceParams, EncoderParams,
                             GreeParams, MDEG_RAD, MotorParams)
from vla_gree.sensors import AccelNoise, BiasDrift

SIGMA = 0.32 * MDEG_RAD
TWO_PI = 2.0 * math.pi


def test_accelerometer_noise_variance_and_bandwidth():
    """Shaped noise: variance sigma^2; one-step correlation exp-consistent with w = 8 B."""
    acc = AccelerometerParams()
    noise = AccelNoise(acc, 1e-4, np.random.default_rng(11))
    x = noise.draw(200_000)[:, 0]
    assert np.std(x) == pytest.approx(SIGMA, rel=0.05)
    # ENBW of w^2/(s+w)^2 is w/8 Hz (hand integral), so w = 8 * 250 = 2000 rad/s; the
    # lag-h autocorrelation of that process is (1 + w h) exp(-w h)
    w = 8.0 * 250.0
    h = 1e-4
    rho = np.corrcoef(x[:-1], x[1:])[0, 1]
    assert rho == pytest.approx((1 + w * h) * math.exp(-w * h), abs=5e-3)


def _closed_loop_noise_variance(p: GreeParams) -> float:
    """Var(theta1) from the hand-linearised loop with the noise filter (Lyapunov)."""
    m = p.mass
    j1 = m.i1_kg_m2 + m.m1_kg * m.l1_m ** 2 + m.m2_kg * (m.l1_m + m.k1_m) ** 2
    j2 = m.i2_kg_m2 + m.m2_kg * m.l2_m ** 2
    mu = j1 * j2 / (j1 + j2)
    p1 = TWO_PI * 2000.0
    kk, cc = mu * p1 ** 2, 2 * mu * p1
    kx = m.l1_m * (m.m1_kg + m.m2_kg) + m.k1_m * m.m2_kg
    g = m.g_m_s2
    gains = design_pid(p, back_emf=False)
    g_m = 0.191 / 24.0 * 287.0                 # k_t / r * SF (Table 2)
    w = 8.0 * 250.0
    q = 4.0 * SIGMA ** 2 / w
    # states: th1, w1, th2, w2, z, n, n'
    a = np.zeros((7, 7))
    a[0, 1] = a[2, 3] = a[5, 6] = 1.0
    a[4, 2] = a[4, 5] = 1.0                    # z' = th2 + n
    a[1, 0] = (-kx * g - 5.3e-3 / 4e-4 - kk) / j1
    a[1, 1] = -cc / j1
    a[1, 2] = (kk - g_m * gains.b0) / j1
    a[1, 3] = (cc - g_m * gains.b1_s) / j1
    a[1, 4] = -g_m * gains.b_m1_per_s / j1
    a[1, 5] = -g_m * gains.b0 / j1
    a[1, 6] = -g_m * gains.b1_s / j1
    a[3, 0] = kk / j2
    a[3, 1] = cc / j2
    a[3, 2] = (-m.l2_m * m.m2_kg * g - kk) / j2
    a[3, 3] = -cc / j2
    a[6, 5] = -w * w
    a[6, 6] = -2 * w
    b = np.zeros((7, 1))
    b[6, 0] = w * w
    cov = solve_continuous_lyapunov(a, -q * (b @ b.T))
    return float(cov[0, 0])


def test_reading_noise_matches_lyapunov_and_report():
    """Reading error std (no vibration, drift, quantisation; drive unclipped) vs Lyapunov."""
    base = GreeParams()
    p = dataclasses.replace(
        base,
        motor=MotorParams(v_max_v=1e5),
        accel=AccelerometerParams(drift_3sigma_rad=0.0),
        encoder=EncoderParams(quantum_rad=0.0),
        disturbance=DisturbanceParams(vib_rms_m_s2=0.0))
    emu = GreeEmulator(p, seed=5)
    emu.reset(0.8)
    err = []
    for k in range(2500):
        r = emu.step(1e-3, 0.8, 0.0, 0.0)
        if k >= 100:
            err.append(r.elevation_rad - r.el_true_rad)
    std_ref = math.sqrt(_closed_loop_noise_variance(p))
    assert np.std(err) == pytest.approx(std_ref, rel=0.08)
    # the 500 Hz loop passes the accelerometer noise nearly unchanged to the reading
    assert std_ref == pytest.approx(SIGMA, rel=0.15)


def _detrended_variance_expectation(sigma, tau_s, t):
    """E[mean squared residual] of a linear fit to an OU process: tr(M Sigma) / N."""
    cov = sigma ** 2 * np.exp(-np.abs(t[:, None] - t[None, :]) / tau_s)
    x = np.column_stack([np.ones_like(t), t])
    m = np.eye(t.size) - x @ np.linalg.solve(x.T @ x, x.T)
    return float(np.trace(m @ cov)) / t.size


def test_bias_drift_27_days_detrended():
    """27-day drift: 3 sigma detrended vs the exact expectation and the report's 0.8 mdeg."""
    acc = AccelerometerParams()
    dt = 1800.0
    n = int(27 * 86400 / dt)
    t = dt * np.arange(n)
    rng = np.random.default_rng(7)
    variances = []
    for _ in range(30):
        d = BiasDrift(acc, rng)
        b = np.array([d.bias_rad] + [d.advance(dt) for _ in range(n - 1)])
        resid = b - np.polyval(np.polyfit(t, b, 1), t)
        variances.append(np.mean(resid ** 2))
    expect = _detrended_variance_expectation(acc.drift_3sigma_rad / 3.0,
                                             acc.drift_corr_time_s, t)
    assert np.mean(variances) == pytest.approx(expect, rel=0.12)
    assert 3 * math.sqrt(expect) == pytest.approx(0.8 * MDEG_RAD, rel=0.01)


def test_trend_is_added_linearly():
    """A configured trend (report: 0.2 mdeg over 27 days seen) adds trend * t."""
    trend = 0.2 * MDEG_RAD / (27 * 86400)
    acc = AccelerometerParams(drift_3sigma_rad=0.0, drift_trend_rad_s=trend)
    d = BiasDrift(acc, np.random.default_rng(0))
    for _ in range(27):
        d.advance(86400.0)
    assert d.bias_rad == pytest.approx(0.2 * MDEG_RAD, rel=1e-9)
