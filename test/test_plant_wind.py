"""Wind gust torque statistics (memo Eq. 2.14-2.18) and the wind presets (Eq. 2.11-2.13).

Statistical tolerances (derivation). The exact discretisation at step dt is the Gaussian
AR(1) x[k+1] = a x[k] + sqrt(1 - a^2) beta w[k], a = exp(-wg dt), rho_m = a^m. For N
samples (Bartlett / standard AR(1) results):
- sample mean: Var = (beta^2 / N) (1 + a) / (1 - a);
- sample variance: Var(s^2) = (2 beta^4 / N) sum_k rho_k^2 = (2 beta^4 / N)(1 + a^2)/(1 - a^2);
- sample autocorrelation at lag m: Var(r_m) = (1/N) [(1 + a^2)(1 - a^(2m))/(1 - a^2)
  - 2 m a^(2m)];
- cross-correlation of two independent AR(1) with the same a: Var = (1/N)(1+a^2)/(1-a^2).
Each test allows 4.5 standard deviations (a false failure rate below 1e-5 per check), and
is seeded, so it is deterministic.
"""

import math

import numpy as np
import pytest

from vla_plant.params import C_W_SI, FT_LB, MPH, PlantParams, WindParams, wind_from_speeds
from vla_plant.plant import AntennaPlant
from vla_plant.wind import GustTorque

K_SIGMA = 4.5


def ou_samples(beta, wg, dt, n, seed):
    g = GustTorque(beta, wg, np.random.default_rng(seed))
    out = np.empty(n)
    out[0] = g.value_n_m
    for k in range(1, n):
        out[k] = g.step(dt)
    return out


@pytest.mark.parametrize('dt', [0.001, 0.1, 0.5], ids=['dt1ms', 'dt100ms', 'dt500ms'])
def test_gust_variance_and_autocorrelation(dt):
    """Variance beta^2 and autocorrelation exp(-wg |tau|) at any step (exact ZOH)."""
    beta, wg = 26400 * FT_LB, 0.36                  # spec 3.2.8 worst case
    n = 200000
    x = ou_samples(beta, wg, dt, n, seed=7)
    a = math.exp(-wg * dt)
    sd_mean = beta * math.sqrt((1 + a) / (1 - a) / n)
    assert abs(np.mean(x)) < K_SIGMA * sd_mean
    s2 = np.mean(x ** 2)
    sd_s2 = beta ** 2 * math.sqrt(2.0 / n * (1 + a * a) / (1 - a * a))
    assert abs(s2 - beta ** 2) < K_SIGMA * sd_s2
    for tau in (0.5 / wg, 1.0 / wg, 2.0 / wg):
        m = int(round(tau / dt))
        if m < 1 or m >= n // 10:
            continue
        r = np.mean(x[:-m] * x[m:]) / s2
        var_r = ((1 + a * a) * (1 - a ** (2 * m)) / (1 - a * a) - 2 * m * a ** (2 * m)) / n
        assert abs(r - math.exp(-wg * m * dt)) < K_SIGMA * math.sqrt(var_r), f'tau={tau:.2f}'


def test_gust_spectrum_matches_eq_2_18():
    """Averaged periodogram vs the two-sided spectrum (beta^2/pi) wg/(w^2 + wg^2).

    For the sampled process the exact (aliased) spectrum is that of the AR(1) process,
    S(w) = beta^2 dt (1 - a^2) / (2 pi |1 - a e^{-j w dt}|^2); far below Nyquist it equals
    Eq. 2.18. Welch averaging over M segments leaves a relative error ~ 1/sqrt(M).
    """
    from scipy.signal import welch
    beta, wg, dt = 1.0, 0.36, 0.1
    x = ou_samples(beta, wg, dt, 2 ** 18, seed=3)
    nper = 4096
    f_hz, p_one = welch(x, fs=1 / dt, nperseg=nper, return_onesided=True)
    w = 2 * math.pi * f_hz
    s_two = p_one / 2 / (2 * math.pi)              # one-sided per Hz -> two-sided per rad/s
    sel = (w > 0.1) & (w < 2.0)
    eq_2_18 = beta ** 2 / math.pi * wg / (w[sel] ** 2 + wg ** 2)
    m_seg = 2 * len(x) // nper - 1                 # 50% overlap
    ratio = s_two[sel] / eq_2_18
    # band average over len(sel) bins: relative sd ~ 1/sqrt(M * bins) (bins nearly indep.)
    tol = K_SIGMA / math.sqrt(m_seg * np.count_nonzero(sel)) + 0.02   # 2%: Hann leakage
    assert abs(np.mean(ratio) - 1.0) < tol


def test_wind_presets_numbers():
    """Presets against the memo's numbers, converted by hand here."""
    calm = WindParams(preset='calm').resolved()
    assert calm.mean_torque_n_m == 0.0 and calm.gust_rms_torque_n_m == 0.0
    worst = WindParams(preset='worst_case').resolved()
    assert worst.gust_rms_torque_n_m == pytest.approx(26400 * 1.3558179483)
    assert worst.gust_break_rad_s == 0.36
    g = WindParams(preset='gusty_20_30_mph').resolved()
    v0 = 20 * 5280 / 3600.0                        # ft/s
    sigma = (30 - 20) * 5280 / 3600.0 / 3          # gust to 30 mph read as 3 sigma
    # memo Eq. 2.11 and 2.17 in ft-lb with C_w = 200 lb s^2/ft
    assert g.mean_torque_n_m / FT_LB == pytest.approx(200 * (v0 ** 2 + sigma ** 2))
    assert g.gust_rms_torque_n_m / FT_LB == pytest.approx(2 * 200 * v0 * sigma)
    assert C_W_SI == pytest.approx(2918.7, rel=1e-4)


def test_wind_presets_refuse_bad_values():
    with pytest.raises(ValueError, match='preset'):
        WindParams(preset='hurricane')
    with pytest.raises(ValueError, match='gust_break_rad_s'):
        WindParams(gust_break_rad_s=float('nan'))
    with pytest.raises(ValueError):
        wind_from_speeds(10 * MPH, 5 * MPH)


def test_plant_wind_is_seeded_independent_per_axis_and_has_the_preset_mean():
    """Plant level: mean torque, rms, az/el independence, reproducibility from the seed."""
    p = PlantParams.from_dict({'wind.preset': 'gusty_20_30_mph', 'step_s': 0.01,
                               'fidelity': 'rigid'})
    w = p.wind.resolved()

    def run(seed, n=3000, dt=0.1):
        plant = AntennaPlant(p, seed=seed)
        out = np.empty((n, 2))
        for k in range(n):
            plant.step(dt)
            t = plant.truth()
            out[k] = t.az_wind_torque_n_m, t.el_wind_torque_n_m
        return out

    a = run(5)
    b = run(5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, run(6))
    n = len(a)
    rho = math.exp(-w.gust_break_rad_s * 0.1)
    g = a - w.mean_torque_n_m
    sd_mean = w.gust_rms_torque_n_m * math.sqrt((1 + rho) / (1 - rho) / n)
    assert np.all(np.abs(g.mean(axis=0)) < K_SIGMA * sd_mean)
    r = np.mean(g[:, 0] * g[:, 1]) / np.sqrt(np.mean(g[:, 0] ** 2) * np.mean(g[:, 1] ** 2))
    assert abs(r) < K_SIGMA * math.sqrt((1 + rho ** 2) / (1 - rho ** 2) / n)
