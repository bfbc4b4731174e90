"""Dahl bearing friction (report Eq. 8-9): hysteresis loop against the analytic cycle."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vla_gree.friction import DahlFriction
from vla_gree.params import FrictionParams

P = FrictionParams()
TC, TAUC = 5.30e-3, 4.00e-4       # Table 2


def _cycle(amplitude_rad, n_cycles=4, n_per_cycle=4000):
    """Drive beta = A sin(phase); return beta and torque over the last cycle."""
    f = DahlFriction(P)
    ph = np.linspace(0.0, 2 * math.pi * n_cycles, n_cycles * n_per_cycle + 1)
    beta = amplitude_rad * np.sin(ph)
    torque = np.empty_like(beta)
    torque[0] = f.torque_n_m
    for k in range(1, beta.size):
        torque[k] = f.advance(beta[k] - beta[k - 1])
    last = slice(-n_per_cycle - 1, None)
    return beta[last], torque[last]


@pytest.mark.parametrize('amp_over_tauc', [0.5, 2.0, 10.0], ids=['A=0.5tc', 'A=2tc', 'A=10tc'])
def test_hysteresis_loop_area_and_tips(amp_over_tauc):
    """Steady cycle +-A: tip torque T* = T_c tanh(A/tau_c), area 4 A T_c - 2 (T*+T_c) tau_c
    (1 - exp(-2A/tau_c)) (integrating Eq. 8 along the two branches by hand)."""
    a = amp_over_tauc * TAUC
    beta, torque = _cycle(a)
    t_star = TC * math.tanh(a / TAUC)
    e = math.exp(-2 * a / TAUC)
    area_ref = 4 * a * TC - 2 * (t_star + TC) * TAUC * (1 - e)
    area = abs(np.trapezoid(torque, beta))
    assert area == pytest.approx(area_ref, rel=2e-3)
    assert torque.max() == pytest.approx(t_star, rel=1e-3)
    assert torque.min() == pytest.approx(-t_star, rel=1e-3)
    # large excursions saturate at the Coulomb torque (Fig. 9): T -> +-T_c
    if amp_over_tauc >= 10:
        assert torque.max() == pytest.approx(TC, rel=1e-6)


def test_slope_at_origin_is_spring_constant():
    """Eq. 9: dT/dbeta at a reversal from T = 0 is T_c / tau_c = 13.25 N m/rad."""
    f = DahlFriction(P)
    d = 1e-8
    assert f.advance(d) / d == pytest.approx(TC / TAUC, rel=1e-4)
    assert P.k_n_m_rad == pytest.approx(13.25)


def test_exact_update_matches_dahl_ode():
    """Eq. 8 stepping equals solve_ivp of the Dahl ODE along a reversing beta(t)."""
    def beta(t):
        return 2e-3 * math.sin(2 * math.pi * t) + 5e-4 * math.sin(6.1 * t)

    def beta_rate(t):
        return 2e-3 * 2 * math.pi * math.cos(2 * math.pi * t) + 5e-4 * 6.1 * math.cos(6.1 * t)

    sol = solve_ivp(lambda t, x: [DahlFriction.rate(P, x[0], beta_rate(t))], (0.0, 2.0),
                    [0.0], rtol=1e-10, atol=1e-14, dense_output=True, max_step=1e-3)
    f = DahlFriction(P)
    t = np.linspace(0.0, 2.0, 40001)
    out = []
    for k in range(1, t.size):
        out.append(f.advance(beta(t[k]) - beta(t[k - 1])))
    np.testing.assert_allclose(out, sol.sol(t[1:])[0], atol=2e-3 * TC)


def test_bad_initial_torque_refused():
    """|T(0)| > T_c is refused."""
    with pytest.raises(ValueError, match='torque0_n_m'):
        DahlFriction(P, 2 * TC)
    with pytest.raises(ValueError, match='tau_c_rad'):
        FrictionParams(tau_c_rad=0.0)
