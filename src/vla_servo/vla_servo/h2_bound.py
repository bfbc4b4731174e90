"""The H2 (LQG) bound on the wind error: the least boresight error any linear controller can
reach for the memo's flexible axis, against the rms drive torque it spends (issue 14 item 3).

Pure (numpy, scipy). The plant is :func:`vla_servo.design.plant_matrices` 'flexible' (memo
Eq. 1.37-1.38: motor side q_m, antenna theta, spring K_s, damping f), driven by the total
motor current i (torque n K_T i at the axis), with the worst-case gust torque as the
first-order Markov state of memo Eq. 2.18 (T_w' = -wg T_w + noise, variance beta^2). The
sensors are the shaft encoder (17 bits: quantisation q^2/12 per sample) and the tachometer
(rms noise per sample), both sampled at ``sensor_rate_hz``; as white noise their spectral
densities are variance x sample period. The current is the input, known to the controller.

For a weight rho the optimal controller minimises E[theta^2] + rho E[i^2] (continuous
LQG): the regulator gain from the control Riccati equation (Q = c_b' c_b, R = rho), the
Kalman gain from the filter Riccati equation (W = 2 wg beta^2 on the gust state, V the
sensor densities), and by the separation principle the closed-loop covariance is the
estimation error covariance P plus the estimate's covariance X, (A - B K) X + X (A - B K)'
+ L V L' = 0. The boresight variance is c_b (P + X) c_b' and the input variance K X K'.
Sweeping rho traces the bound: the boresight 3-sigma against the rms torque, which no
linear controller with these sensors can beat (the memo's lead-lag loop sits above it).
"""

import math
from dataclasses import dataclass, replace
from typing import List, Optional, Sequence

import numpy as np
from scipy.linalg import (expm, solve_continuous_are, solve_continuous_lyapunov,
                          solve_discrete_are, solve_discrete_lyapunov)

from vla_common.memo import FT_LB, GUST_BREAK_RAD_S, GUST_RMS_TORQUE_N_M
from vla_common.units import RAD_TO_ARCSEC
from vla_servo.axis_loop import AxisLoopParams
from vla_servo.design import plant_matrices, wind_response

BUDGET_ARCSEC = 5.1        # spec 3.2.8: the wind share of the pointing budget, 3-sigma


@dataclass(frozen=True)
class SensorNoise:
    """The sensors of the bound: encoder bits and tach noise, sampled at one rate."""

    encoder_bits: int = 17
    tach_noise_rad_s: float = 1.0 / RAD_TO_ARCSEC     # [rad/s] rms per sample (1 arcsec/s)
    sensor_rate_hz: float = 200.0

    def densities(self) -> np.ndarray:
        """White-noise spectral densities [encoder rad^2 s, tach (rad/s)^2 s]."""
        dt = 1.0 / self.sensor_rate_hz
        q = 2.0 * math.pi / 2 ** self.encoder_bits
        return np.array([q * q / 12.0 * dt, self.tach_noise_rad_s ** 2 * dt])


# the sensors as the graph samples them: one reading per 50 Hz position-loop sample
LOOP_RATE_SENSORS = SensorNoise(sensor_rate_hz=50.0)


@dataclass(frozen=True)
class BoundPoint:
    """One point of the bound: the optimal controller for the weight ``rho``."""

    rho: float                    # [arcsec^2] weight on (i / i_ref)^2
    boresight_3sigma_arcsec: float
    torque_rms_ft_lb: float       # rms drive torque at the axis, n K_T i
    estimation_3sigma_arcsec: float   # the boresight error of the estimate alone (floor)


def augmented_plant(p: AxisLoopParams, gust_break_rad_s: float = GUST_BREAK_RAD_S):
    """(A, B_i, G, C_meas, c_boresight) of the flexible axis with the gust state appended:
    x = [q_m, w_m, theta, w, T_w], measured [encoder q_m, tach w_m], boresight theta."""
    a, b, _ = plant_matrices(p, 'flexible')
    n = a.shape[0]
    big = np.zeros((n + 1, n + 1))
    big[:n, :n] = a
    big[:n, n] = b[:, 1]           # the gust torque drives the antenna (1/J_a)
    big[n, n] = -gust_break_rad_s
    b_i = np.vstack([b[:, :1], [[0.0]]])
    g = np.zeros((n + 1, 1))
    g[n, 0] = 1.0
    c_meas = np.zeros((2, n + 1))
    c_meas[0, 0] = 1.0             # encoder on the gear output (motor side)
    c_meas[1, 1] = 1.0             # tach on the same shaft
    c_b = np.zeros((1, n + 1))
    c_b[0, 2] = 1.0
    return big, b_i, g, c_meas, c_b


def bound_point(p: AxisLoopParams, rho: float, sensors: SensorNoise = SensorNoise(),
                gust_rms_torque_n_m: float = GUST_RMS_TORQUE_N_M,
                gust_break_rad_s: float = GUST_BREAK_RAD_S) -> BoundPoint:
    """The optimal LQG controller's boresight 3-sigma and rms torque for the weight ``rho``
    [arcsec^2 per (i / i_ref)^2, i_ref = the rated current of all motors].

    Solved in scaled units (angles in arcsec, the gust in units of beta, the current in
    units of i_ref): in SI the Riccati equations span 30 decades and do not solve.
    """
    if not (math.isfinite(rho) and rho > 0.0):
        raise ValueError(f'rho={rho!r} must be finite and > 0')
    a_s, b_s, w, c_s, cb_s, i_ref = _scaled(p, gust_rms_torque_n_m, gust_break_rad_s)
    v = np.diag(sensors.densities()) * RAD_TO_ARCSEC ** 2
    # The gust state cannot be controlled but is stable (-wg): the pair is stabilisable
    # and the control Riccati equation of the whole state gives the optimal gain, gust
    # feedforward included.
    pc = solve_continuous_are(a_s, b_s, cb_s.T @ cb_s, np.array([[rho]]))
    k = (b_s.T @ pc) / rho
    pf = solve_continuous_are(a_s.T, c_s.T, w, v)
    l_gain = pf @ c_s.T @ np.linalg.inv(v)
    # the estimate's covariance: driven by the innovations L V L'
    x = solve_continuous_lyapunov(a_s - b_s @ k, -(l_gain @ v @ l_gain.T))
    var_b = float((cb_s @ (pf + x) @ cb_s.T)[0, 0])      # [arcsec^2]
    var_u = float((k @ x @ k.T)[0, 0])                   # [(i / i_ref)^2]
    nkt = p.gear_ratio * p.torque_constant_n_m_a
    return BoundPoint(rho, 3.0 * math.sqrt(var_b), nkt * i_ref * math.sqrt(var_u) / FT_LB,
                      3.0 * math.sqrt(float((cb_s @ pf @ cb_s.T)[0, 0])))


def _scaled(p: AxisLoopParams, gust_rms_torque_n_m: float, gust_break_rad_s: float):
    """The augmented plant in the scaled units of :func:`bound_point`: (A, B, W, C, c_b,
    i_ref), with W the continuous process-noise intensity."""
    a, b, g, c, c_b = augmented_plant(p, gust_break_rad_s)
    i_ref = p.motors * p.rated_current_a
    scale = np.diag([RAD_TO_ARCSEC] * 4 + [1.0 / gust_rms_torque_n_m])
    inv = np.linalg.inv(scale)
    # memo Eq. 2.18
    w = scale @ (2.0 * gust_break_rad_s * gust_rms_torque_n_m ** 2 * (g @ g.T)) @ scale.T
    return (scale @ a @ inv, scale @ b * i_ref, w, RAD_TO_ARCSEC * c @ inv,
            RAD_TO_ARCSEC * c_b @ inv, i_ref)


def bound_point_sampled(p: AxisLoopParams, rho: float, sensors: SensorNoise = SensorNoise(),
                        gust_rms_torque_n_m: float = GUST_RMS_TORQUE_N_M,
                        gust_break_rad_s: float = GUST_BREAK_RAD_S) -> BoundPoint:
    """The bound at the sensors' sample rate: the current held over each sample (ZOH),
    one encoder and tach reading per sample (variances q^2/12 and the tach's), the
    optimal discrete LQG with the filtered estimate (no computation delay), and the cost
    and figures on the samples. ``rho`` as in :func:`bound_point`.

    The process noise over a sample is Van Loan's integral of W; the closed loop
    [x_k, x_k|k-1] is solved as one discrete Lyapunov equation.
    """
    if not (math.isfinite(rho) and rho > 0.0):
        raise ValueError(f'rho={rho!r} must be finite and > 0')
    a, b, w, c, c_b, i_ref = _scaled(p, gust_rms_torque_n_m, gust_break_rad_s)
    n = a.shape[0]
    dt = 1.0 / sensors.sensor_rate_hz
    zoh = expm(np.block([[a, b], [np.zeros((1, n + 1))]]) * dt)
    ad, bd = zoh[:n, :n], zoh[:n, n:]
    van = expm(np.block([[-a, w], [np.zeros((n, n)), a.T]]) * dt)
    qd = ad @ van[:n, n:]
    qd = 0.5 * (qd + qd.T)
    rd = np.diag(sensors.densities() * sensors.sensor_rate_hz) * RAD_TO_ARCSEC ** 2
    pc = solve_discrete_are(ad, bd, c_b.T @ c_b, np.array([[rho]]))
    k = np.linalg.solve(np.array([[rho]]) + bd.T @ pc @ bd, bd.T @ pc @ ad)
    pp = solve_discrete_are(ad.T, c.T, qd, rd)              # the predicted covariance
    m = pp @ c.T @ np.linalg.inv(c @ pp @ c.T + rd)         # the filter's update gain
    eye = np.eye(n)
    # u_k = -K (xh + M (C x + v - C xh));  xh_k+1 = A (xh + M (C x + v - C xh)) + B u_k
    u_x, u_h, u_v = -k @ m @ c, -k @ (eye - m @ c), -k @ m
    big = np.block([[ad + bd @ u_x, bd @ u_h],
                    [ad @ m @ c + bd @ u_x, ad @ (eye - m @ c) + bd @ u_h]])
    noise = np.block([[eye, bd @ u_v], [np.zeros((n, n)), ad @ m + bd @ u_v]])
    intensity = np.block([[qd, np.zeros((n, 2))], [np.zeros((2, n)), rd]])
    cov = solve_discrete_lyapunov(big, noise @ intensity @ noise.T)
    sel_b = np.hstack([c_b, np.zeros((1, n))])
    sel_u = np.hstack([u_x, u_h])
    var_b = float((sel_b @ cov @ sel_b.T)[0, 0])
    var_u = float((sel_u @ cov @ sel_u.T + u_v @ rd @ u_v.T)[0, 0])
    filt = pp - m @ c @ pp                                  # the filtered covariance
    nkt = p.gear_ratio * p.torque_constant_n_m_a
    return BoundPoint(rho, 3.0 * math.sqrt(var_b), nkt * i_ref * math.sqrt(var_u) / FT_LB,
                      3.0 * math.sqrt(float((c_b @ filt @ c_b.T)[0, 0])))


def bound_curve(p: AxisLoopParams, rhos: Optional[Sequence[float]] = None,
                sensors: SensorNoise = SensorNoise()) -> List[BoundPoint]:
    """The bound over the weights ``rhos`` (default: a log sweep from cheap to costly
    torque), sorted by torque."""
    rhos = np.logspace(-6, 6, 25) if rhos is None else rhos
    return sorted((bound_point(p, float(r), sensors) for r in rhos),
                  key=lambda q: q.torque_rms_ft_lb)


RHO_LOG_RANGE = (-8.0, 8.0)   # log10 rho of the searches: cheap torque .. costly torque


def _bisect_rho(point, p: AxisLoopParams, sensors: SensorNoise, low_side) -> tuple:
    """(lo, hi) log10 rho about where ``low_side(point(p, rho))`` turns false; it must hold
    at the low-rho (much torque) end of :data:`RHO_LOG_RANGE`."""
    lo, hi = RHO_LOG_RANGE
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if low_side(point(p, 10.0 ** mid, sensors)):
            lo = mid
        else:
            hi = mid
    return lo, hi


def torque_for(p: AxisLoopParams, target_arcsec: float = BUDGET_ARCSEC,
               sensors: SensorNoise = SensorNoise()) -> Optional[BoundPoint]:
    """The least-torque optimal controller that reaches ``target_arcsec`` 3-sigma (bisection
    on log rho), or None if even the costliest torque of the search cannot."""
    def meets(q):
        return q.boresight_3sigma_arcsec <= target_arcsec
    if not meets(bound_point(p, 10.0 ** RHO_LOG_RANGE[0], sensors)):
        return None
    lo, _ = _bisect_rho(bound_point, p, sensors, meets)
    return bound_point(p, 10.0 ** lo, sensors)


def bound_at_torque(p: AxisLoopParams, torque_ft_lb: float,
                    sensors: SensorNoise = SensorNoise(), sampled: bool = False) -> BoundPoint:
    """The optimal controller that spends ``torque_ft_lb`` rms (bisection on log rho),
    continuous or (``sampled``) at the sensors' sample rate."""
    point = bound_point_sampled if sampled else bound_point
    _, hi = _bisect_rho(point, p, sensors, lambda q: q.torque_rms_ft_lb > torque_ft_lb)
    return point(p, 10.0 ** hi, sensors)


def motor_side_ratio(p: AxisLoopParams) -> float:
    """motors n^2 J_m / J_a: the motor side's inertia at the axis against the antenna's."""
    return p.motors * p.gear_ratio ** 2 * p.motor_inertia_kg_m2 / p.axis_inertia_kg_m2


def with_motor_side_ratio(p: AxisLoopParams, ratio: float) -> AxisLoopParams:
    """``p`` with J_m set so that motors n^2 J_m = ``ratio`` J_a."""
    return replace(p, motor_inertia_kg_m2=ratio * p.axis_inertia_kg_m2
                   / (p.motors * p.gear_ratio ** 2))


def report(axes=('az', 'el'), ratios=(None, 1.0, 0.5, 0.25)) -> str:
    """The bound per axis and motor-side inertia, and the torque that reaches 5.1 arcsec."""
    lines = []
    for axis in axes:
        base = AxisLoopParams.for_axis(axis)
        for ratio in ratios:
            p = base if ratio is None else with_motor_side_ratio(base, ratio)
            lines.append(f'{axis}: motors n^2 J_m = {motor_side_ratio(p):.2f} J_a '
                         f'(J_m {p.motor_inertia_kg_m2:.2e} kg m^2 per motor)')
            for q in bound_curve(p, np.logspace(-4, 4, 9)):
                lines.append(f'  rho {q.rho:8.1e}: boresight 3-sigma '
                             f'{q.boresight_3sigma_arcsec:7.2f} arcsec at '
                             f'{q.torque_rms_ft_lb:9.0f} ft-lb rms (estimation '
                             f'{q.estimation_3sigma_arcsec:.2f})')
            memo = wind_response(p, 'flexible')
            if math.isfinite(memo.torque_n_m):
                at = bound_at_torque(p, memo.torque_n_m / FT_LB)
                at50 = bound_at_torque(p, memo.torque_n_m / FT_LB, LOOP_RATE_SENSORS, True)
                lines.append(f'  the memo loop: {3 * memo.boresight_rad * RAD_TO_ARCSEC:.1f} '
                             f'arcsec at {memo.torque_n_m / FT_LB:.0f} ft-lb rms; the bound '
                             f'there: {at.boresight_3sigma_arcsec:.1f} arcsec (sampled at '
                             f'the 50 Hz loop rate: {at50.boresight_3sigma_arcsec:.1f})')
            q = torque_for(p)
            lines.append('  5.1 arcsec: ' + (
                f'{q.torque_rms_ft_lb:.0f} ft-lb rms' if q else 'not reached by the sweep'))
    return '\n'.join(lines)


if __name__ == '__main__':
    print(report())
