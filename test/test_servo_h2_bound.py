"""The H2 (LQG) bound on the wind error (issue 14 item 3): the separation-principle
figures against the explicit closed loop built with python-control's own LQR/LQE, the
figures the issue quotes, and the memo loop above the bound at its own torque."""

import math

import control
import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from vla_common.memo import FT_LB, GUST_BREAK_RAD_S, GUST_RMS_TORQUE_N_M
from vla_common.units import RAD_TO_ARCSEC
from vla_servo.axis_loop import AxisLoopParams
from vla_servo.design import wind_response
from vla_servo.h2_bound import (SensorNoise, augmented_plant, bound_at_torque, bound_curve,
                                bound_point, torque_for, with_motor_side_ratio)


def explicit_closed_loop(p, rho, sensors=SensorNoise()):
    """Boresight 3-sigma [arcsec] and rms torque [ft-lb] of plant + Kalman estimator +
    state feedback as one system, gains from control.lqr / control.lqe, one Lyapunov
    equation for the joint covariance of the state and its estimate."""
    a, b, g, c, cb = augmented_plant(p)
    i_ref = p.motors * p.rated_current_a
    s = np.diag([RAD_TO_ARCSEC] * 4 + [1.0 / GUST_RMS_TORQUE_N_M])
    si = np.linalg.inv(s)
    a_s, b_s = s @ a @ si, s @ b * i_ref
    g_s = g                     # the gust in units of beta: unit variance, intensity 2 wg
    c_s, cb_s = RAD_TO_ARCSEC * c @ si, RAD_TO_ARCSEC * cb @ si
    qn = 2.0 * GUST_BREAK_RAD_S          # memo Eq. 2.18 in units of beta
    v = np.diag(sensors.densities()) * RAD_TO_ARCSEC ** 2
    k, _, _ = control.lqr(a_s, b_s, cb_s.T @ cb_s, [[rho]])
    lg, _, _ = control.lqe(a_s, g_s, c_s, [[qn]], v)
    n = a_s.shape[0]
    big = np.block([[a_s, -b_s @ k], [lg @ c_s, a_s - b_s @ k - lg @ c_s]])
    noise_in = np.block([[g_s, np.zeros((n, 2))], [np.zeros((n, 1)), lg]])
    intensity = np.block([[np.array([[qn]]), np.zeros((1, 2))], [np.zeros((2, 1)), v]])
    cov = solve_continuous_lyapunov(big, -noise_in @ intensity @ noise_in.T)
    sel_b = np.hstack([cb_s, np.zeros((1, n))])
    sel_u = np.hstack([np.zeros((1, n)), -k])
    nkt = p.gear_ratio * p.torque_constant_n_m_a
    return (3.0 * math.sqrt((sel_b @ cov @ sel_b.T)[0, 0]),
            nkt * i_ref * math.sqrt((sel_u @ cov @ sel_u.T)[0, 0]) / FT_LB)


@pytest.mark.parametrize('axis', ['az', 'el'])
@pytest.mark.parametrize('rho', [1e4, 1e1, 1e-2])
def test_the_bound_agrees_with_the_explicit_closed_loop(axis, rho):
    p = AxisLoopParams.for_axis(axis)
    q = bound_point(p, rho)
    boresight, torque = explicit_closed_loop(p, rho)
    assert q.boresight_3sigma_arcsec == pytest.approx(boresight, rel=1e-5)
    assert q.torque_rms_ft_lb == pytest.approx(torque, rel=1e-5)


@pytest.mark.parametrize('ratio, torque_ft_lb, arcsec', [
    (None, 47000.0, 26.0), (None, 105000.0, 19.0),     # 2 n^2 J_m = 4.07 J_a (the code's)
    (1.0, 36000.0, 13.0), (1.0, 62000.0, 9.0)])        # a motor side as heavy as the antenna
def test_the_issue_s_lqg_estimate_comes_out(ratio, torque_ft_lb, arcsec):
    # issue 14: "about 26 arcsec at 47,000 ft-lb rms and 19 at 105,000; with n^2 J_m = J_a
    # about 13 at 36,000 and 9 at 62,000" (17-bit encoder at 200 Hz, tach 1 arcsec/s)
    p = AxisLoopParams.for_axis('az')
    p = p if ratio is None else with_motor_side_ratio(p, ratio)
    assert bound_at_torque(p, torque_ft_lb).boresight_3sigma_arcsec == pytest.approx(
        arcsec, abs=0.6)


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_the_memo_loop_lies_above_the_bound_at_its_own_torque(axis):
    p = AxisLoopParams.for_axis(axis)
    memo = wind_response(p, 'flexible')
    at = bound_at_torque(p, memo.torque_n_m / FT_LB)
    assert at.torque_rms_ft_lb == pytest.approx(memo.torque_n_m / FT_LB, rel=1e-3)
    assert 3.0 * memo.boresight_rad * RAD_TO_ARCSEC > 2.0 * at.boresight_3sigma_arcsec
    # and the curve: less error for more torque, never below the estimation floor
    curve = bound_curve(p, np.logspace(-3, 5, 9))
    errors = [q.boresight_3sigma_arcsec for q in curve]
    assert errors == sorted(errors, reverse=True)
    assert all(q.boresight_3sigma_arcsec > q.estimation_3sigma_arcsec for q in curve)


def test_the_budget_needs_a_light_motor_side():
    # 5.1 arcsec (spec 3.2.8) at the code's J_m needs far more than the rated 283,000
    # ft-lb; with the motor side at a quarter of the antenna's inertia about the gust's own
    # 26,400 ft-lb rms
    p = AxisLoopParams.for_axis('az')
    assert torque_for(p).torque_rms_ft_lb > 10 * 283000.0
    light = torque_for(with_motor_side_ratio(p, 0.25))
    assert light.boresight_3sigma_arcsec == pytest.approx(5.1, abs=0.01)
    assert 26400.0 < light.torque_rms_ft_lb < 35000.0
    with pytest.raises(ValueError, match='rho'):
        bound_point(p, 0.0)


def test_the_sampled_bound_tends_to_the_continuous_one():
    # sampled fast, the discrete LQG (ZOH current, Van Loan process noise, filtered
    # estimate) tends to the continuous optimum of the same sensors (their white-noise
    # densities: variance x period); at the 50 Hz loop rate it is worse at the same torque
    from vla_servo.h2_bound import LOOP_RATE_SENSORS, bound_point_sampled
    p = AxisLoopParams.for_axis('az')
    fast = SensorNoise(sensor_rate_hz=2000.0)
    cont = bound_at_torque(p, 60000.0, fast)
    sampled = bound_at_torque(p, 60000.0, fast, sampled=True)
    assert sampled.boresight_3sigma_arcsec == pytest.approx(cont.boresight_3sigma_arcsec,
                                                            rel=0.01)
    slow = bound_at_torque(p, 60000.0, LOOP_RATE_SENSORS, sampled=True)
    assert slow.boresight_3sigma_arcsec > bound_at_torque(
        p, 60000.0).boresight_3sigma_arcsec + 1.0
    with pytest.raises(ValueError, match='rho'):
        bound_point_sampled(p, -1.0)


def test_the_readme_s_bound_figures():
    # README "Where the models disagree": the bound at the memo loop's own torque
    # (continuous, and sampled at 50 Hz), and the torque that reaches 5.1 arcsec against
    # the motor side (the method is checked against python-control above)
    from vla_servo.h2_bound import LOOP_RATE_SENSORS
    for axis, cont, sampled in (('az', 31.9, 34.3), ('el', 24.8, 26.2)):
        p = AxisLoopParams.for_axis(axis)
        torque = wind_response(p, 'flexible').torque_n_m / FT_LB
        assert bound_at_torque(p, torque).boresight_3sigma_arcsec == pytest.approx(
            cont, abs=0.05)
        assert bound_at_torque(p, torque, LOOP_RATE_SENSORS, True).boresight_3sigma_arcsec \
            == pytest.approx(sampled, abs=0.05)
    p = AxisLoopParams.for_axis('az')
    assert torque_for(p).torque_rms_ft_lb == pytest.approx(4.7e6, rel=0.02)
    for ratio, torque in ((1.0, 176000.0), (0.5, 56000.0), (0.25, 30000.0)):
        assert torque_for(with_motor_side_ratio(p, ratio)).torque_rms_ft_lb == \
            pytest.approx(torque, rel=0.01)
