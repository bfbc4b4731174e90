"""vla_common.memo, the one home of the memo's axis model, against closed forms written here."""

import math

import control
import numpy as np
import pytest

from vla_common import memo

JA = memo.AXIS_INERTIA_KG_M2['az']
JM = memo.MOTORS_PER_AXIS * memo.GEAR_RATIO ** 2 * memo.MOTOR_INERTIA_KG_M2
KS = memo.STRUCTURE_STIFFNESS_N_M_RAD['az']
KG = memo.GEAR_STIFFNESS_N_M_RAD
F = memo.structure_damper_n_m_s_rad(KS, JA, memo.STRUCTURE_DAMPING_RATIO)


def mechanics(fidelity, **kw):
    args = dict(antenna_inertia_kg_m2=JA, motor_side_inertia_kg_m2=JM, stiffness_n_m_rad=KS,
                damper_n_m_s_rad=F, gear_stiffness_n_m_rad=KG)
    args.update(kw)
    return memo.axis_mechanics(fidelity, **args)


def test_the_memo_numbers_in_si():
    # memo Eq. 1.43: 1.8e6 slug ft^2 and 2.84e8 ft-lb/rad; 1 ft-lb = 0.3048 m x 4.448222 N
    ft_lb = 0.3048 * 4.4482216152605
    assert memo.FT_LB == pytest.approx(ft_lb, rel=1e-9)
    assert JA == pytest.approx(1.8e6 * ft_lb, rel=1e-9)
    assert KS == pytest.approx(2.84e8 * ft_lb, rel=1e-9)
    assert memo.GUST_RMS_TORQUE_N_M == pytest.approx(35793.6, abs=0.1)
    # Eq. 1.44: f = 2 zeta sqrt(K_s J_a)
    assert F == pytest.approx(2 * 0.02 * math.sqrt(KS * JA))


def test_the_flexible_mode_is_the_two_mass_oscillator():
    # J_M q'' = -K_s (q - th) - f (q' - th'), J_a th'' = K_s (q - th) + f (q' - th'):
    # the relative coordinate obeys s^2 + f (1/J_a + 1/J_M) s + K_s (1/J_a + 1/J_M) = 0
    m = mechanics('flexible')
    inv = 1.0 / JA + 1.0 / JM
    expected = np.roots([1.0, F * inv, KS * inv])
    poles = np.linalg.eigvals(m.a)
    moving = sorted(poles[np.abs(poles) > 1e-6], key=lambda z: z.imag)
    assert np.allclose(moving, sorted(expected, key=lambda z: z.imag), rtol=1e-9)
    assert np.sum(np.abs(poles) <= 1e-6) == 2          # the free rigid-body motion
    # the drive held (the servo's stiff loop): the antenna alone on K_s, 2.0 Hz (README)
    held = m.a[2:, 2:]
    assert np.abs(np.linalg.eigvals(held)) == pytest.approx([math.sqrt(KS / JA)] * 2)
    assert math.sqrt(KS / JA) / (2 * math.pi) == pytest.approx(2.0, abs=0.05)


def test_a_stiff_spring_gives_the_rigid_axis_eq_1_17():
    # T_d -> theta far below the mode: 1 / ((J_a + J_M) s^2) (memo Eq. 1.17)
    w = 0.05
    for fidelity in ('flexible', 'geared'):
        m = mechanics(fidelity, stiffness_n_m_rad=KS * 1e3, gear_stiffness_n_m_rad=KG * 1e3)
        sys = control.ss(m.a, m.b[:, :1], m.unit_row(m.i_boresight)[None, :], 0.0)
        h = complex(np.squeeze(sys(1j * w)))
        assert h == pytest.approx(-1.0 / ((JA + JM) * w * w), rel=1e-6)
    r = mechanics('rigid')
    assert r.b[1, 0] == pytest.approx(1.0 / (JA + JM))


def test_the_geared_axis_held_at_the_motor_is_two_springs_in_series():
    # drive body held, a steady wind torque: theta - q = T_w (1/K_g + 1/K_s) (Eq. 1.46-1.48)
    m = mechanics('geared')
    free = [m.i_shaft, m.i_boresight, m.i_boresight_rate]
    tw = 1.0e4
    x = np.linalg.solve(m.a[np.ix_(free, free)], -m.b[free, 1] * tw)
    assert x[1] == pytest.approx(tw * (1.0 / KG + 1.0 / KS), rel=1e-9)
    assert x[0] == pytest.approx(tw / KG, rel=1e-9)
    # the gear-output rate row is theta_2' itself
    assert np.array_equal(m.shaft_rate_row, m.a[m.i_shaft])


def test_bad_models_are_refused():
    with pytest.raises(ValueError, match='fidelity'):
        mechanics('gear')
    with pytest.raises(ValueError, match='motor inertia'):
        mechanics('flexible', motor_side_inertia_kg_m2=0.0)
    with pytest.raises(ValueError, match='damping'):
        mechanics('geared', damper_n_m_s_rad=0.0)


@pytest.mark.parametrize('r', [2.5, 2.75, 4.0])
def test_the_compensation_rule_eq_1_30_to_1_32(r):
    wc = 1.7
    tau1, tau2, ka = memo.compensation_constants(wc, r)
    # G(s) = Ka (tau1 s + 1) / (s^2 (tau2 s + 1)), memo Eq. 1.15: crossover at wc with the
    # phase margin atan(r) - atan(1/r)
    g = control.tf([ka * tau1, ka], [tau2, 1.0, 0.0, 0.0])
    _, pm, _, wcp = control.margin(g)[:4]
    assert wcp == pytest.approx(wc, rel=1e-6)
    assert pm == pytest.approx(math.degrees(math.atan(r) - math.atan(1 / r)), abs=1e-6)
    if r == 2.5:
        assert (tau1, tau2, ka) == pytest.approx((2.5 / 1.7, 1 / (2.5 / 1.7 * 1.7 ** 2),
                                                  2.5 / (2.5 / 1.7) ** 2))
    with pytest.raises(ValueError):
        memo.compensation_constants(wc, 1.0)
    with pytest.raises(ValueError):
        memo.compensation_constants(float('nan'))


def test_the_gust_covariance_of_a_first_order_lag():
    # x' = -a x + T_w, T_w the OU gust (beta, wg): var x = beta^2 / (a (a + wg))
    a, beta, wg = 3.0, 2.0, memo.GUST_BREAK_RAD_S
    big, g = memo.with_gust(np.array([[-a]]), np.array([1.0]), wg, beta)
    p = memo.stationary_covariance(big, g)
    assert p[1, 1] == pytest.approx(beta ** 2)
    assert p[0, 0] == pytest.approx(beta ** 2 / (a * (a + wg)), rel=1e-12)
    unstable, g = memo.with_gust(np.array([[0.1]]), np.array([1.0]), wg, beta)
    assert memo.stationary_covariance(unstable, g) is None
