"""Two-DOF nonlinear rigid-body dynamics of the GREE (report Eq. 1-5).

Frame (report Fig. 6): x points down along gravity, y horizontal; angles are measured
from +x towards +y.  theta1 is the rotor (encoder shaft + motor rotor + accelerometer
case) angle with respect to gravity, theta2 the accelerometer pendulous mass angle with
respect to gravity.  The rotor axis (x0, y0) sits l0 from the elevation axis and moves
with the elevation eps(t) (Eq. 5) plus the antenna vibration (x0', y0').

Eq. 3 as printed has OCR slips (f_y2 carries "s_2" for "s_1" and "m_1 l_2" for "m_2 l_2");
they do not reach Eq. 4, which is used here as printed.
"""

import math

import numpy as np

from vla_gree.params import MassParams


def base_acceleration(vib_x_m_s2: float, vib_y_m_s2: float, el_rad: float,
                      el_rate_rad_s: float, el_accel_rad_s2: float, l0_m: float):
    """Rotor-axis acceleration (x0'', y0'') from vibration and elevation motion (Eq. 5).

    Scalars or numpy arrays (the exponential integrator evaluates it on its input samples).

    Parameters
    ----------
    vib_x_m_s2, vib_y_m_s2 : float or ndarray
        Antenna vibration acceleration x0'', y0'' at the mount [m/s^2].
    el_rad, el_rate_rad_s, el_accel_rad_s2 : float or ndarray
        Elevation eps [rad], its rate [rad/s] and acceleration [rad/s^2].
    l0_m : float
        Off-axis mounting distance [m].

    Returns
    -------
    tuple of float or ndarray
        (x0'', y0'') [m/s^2].
    """
    if np.ndim(el_rad):
        s, c = np.sin(el_rad), np.cos(el_rad)
    else:
        s, c = math.sin(el_rad), math.cos(el_rad)
    w2 = el_rate_rad_s * el_rate_rad_s
    xdd = vib_x_m_s2 - l0_m * (s * el_accel_rad_s2 + c * w2)     # Eq. 5a
    ydd = vib_y_m_s2 - l0_m * (c * el_accel_rad_s2 - s * w2)     # Eq. 5b
    return xdd, ydd


def accelerations(m: MassParams, th1: float, w1: float, th2: float, w2: float,
                  tau1_n_m: float, tau2_n_m: float, x0dd: float, y0dd: float):
    """Solve Eq. 4a-4b for (theta1'', theta2'').

    Parameters
    ----------
    m : MassParams
        Table 1 mass properties.
    th1, th2 : float
        Rotor and pendulous-mass angles from gravity [rad].
    w1, w2 : float
        Their rates [rad/s].
    tau1_n_m : float
        External torque on the rotor (motor + bearing friction) [N m].
    tau2_n_m : float
        Accelerometer rebalance torque on the pendulous mass (reaction -tau2 on the rotor)
        [N m].
    x0dd, y0dd : float
        Rotor-axis acceleration (Eq. 5) [m/s^2].

    Returns
    -------
    tuple of float
        (theta1'', theta2'') [rad/s^2].
    """
    s1, c1 = math.sin(th1), math.cos(th1)
    s2, c2 = math.sin(th2), math.cos(th2)
    d = th2 - th1
    a = (m.l1_m + m.k1_m) * m.l2_m * m.m2_kg
    m12 = a * math.cos(d)
    m11 = m.j1_kg_m2
    m22 = m.j2_kg_m2
    kx = m.k_x_kg_m
    # Eq. 4a: right-hand side minus the velocity and gravity terms of the left
    f1 = (a * math.sin(d) * w2 * w2 - kx * s1 * m.g_m_s2
          + kx * (s1 * x0dd - c1 * y0dd) + tau1_n_m - tau2_n_m)
    # Eq. 4b
    p2 = m.l2_m * m.m2_kg
    f2 = (-a * math.sin(d) * w1 * w1 - p2 * s2 * m.g_m_s2
          + p2 * (s2 * x0dd - c2 * y0dd) + tau2_n_m)
    det = m11 * m22 - m12 * m12
    return (m22 * f1 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det
