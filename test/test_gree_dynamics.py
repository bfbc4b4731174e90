"""Two-DOF rigid-body model (report Eq. 1-5) against independent mechanics.

- free motion (no torques, fixed base) conserves the energy computed from the Eq. 1
  kinematics (a check of Eq. 4a-4b's mass matrix, Coriolis and gravity terms);
- a uniformly accelerated base equals a fixed base under the apparent gravity g - a0
  (equivalence principle), a check of the Eq. 4 right-hand sides;
- Eq. 5 equals the second derivative of the mount position (l0 cos eps, -l0 sin eps).
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vla_gree.dynamics import accelerations, base_acceleration
from vla_gree.params import MassParams

M = MassParams()


def _energy(th1, w1, th2, w2, m=M):
    """Kinetic + potential energy from Eq. 1 positions (x down, gravity +x)."""
    r1 = m.l1_m
    r12 = m.l1_m + m.k1_m
    v1 = np.array([-r1 * math.sin(th1) * w1, r1 * math.cos(th1) * w1])
    v2 = np.array([-r12 * math.sin(th1) * w1 - m.l2_m * math.sin(th2) * w2,
                   r12 * math.cos(th1) * w1 + m.l2_m * math.cos(th2) * w2])
    kin = 0.5 * (m.i1_kg_m2 * w1 ** 2 + m.m1_kg * v1 @ v1
                 + m.i2_kg_m2 * w2 ** 2 + m.m2_kg * v2 @ v2)
    x1 = r1 * math.cos(th1)
    x2 = r12 * math.cos(th1) + m.l2_m * math.cos(th2)
    return kin - m.g_m_s2 * (m.m1_kg * x1 + m.m2_kg * x2)


@pytest.mark.parametrize('m', [M, MassParams(m2_kg=0.05, i2_kg_m2=1e-4, l2_m=0.02)],
                         ids=['table1', 'heavy-pendulum'])
def test_free_motion_conserves_energy(m):
    """Large free swings (coupling visible with a heavier pendulum): energy constant."""
    def f(t, x):
        a1, a2 = accelerations(m, x[0], x[1], x[2], x[3], 0.0, 0.0, 0.0, 0.0)
        return [x[1], a1, x[3], a2]

    x0 = [0.8, 0.0, -0.5, 3.0]
    sol = solve_ivp(f, (0.0, 3.0), x0, rtol=1e-11, atol=1e-12, method='DOP853')
    e = [_energy(*sol.y[:, k], m=m) for k in range(sol.y.shape[1])]
    scale = abs(m.m1_kg * m.g_m_s2 * m.l1_m) + abs(_energy(*x0, m=m))
    assert (max(e) - min(e)) / scale < 1e-8


def test_accelerated_base_equals_apparent_gravity():
    """Base acceleration (ax, ay) == fixed base with gravity vector (g - ax, -ay)."""
    rng = np.random.default_rng(4)
    for _ in range(20):
        th1, w1, th2, w2 = rng.normal(0.0, [0.5, 1.0, 0.5, 1.0])
        ax, ay = rng.normal(0.0, 3.0, 2)
        tau1, tau2 = rng.normal(0.0, 1e-3, 2)
        got = accelerations(M, th1, w1, th2, w2, tau1, tau2, ax, ay)
        gx, gy = M.g_m_s2 - ax, -ay
        g_mag = math.hypot(gx, gy)
        phi = math.atan2(gy, gx)          # apparent gravity direction from +x
        m_rot = MassParams(g_m_s2=g_mag)
        ref = accelerations(m_rot, th1 - phi, w1, th2 - phi, w2, tau1, tau2, 0.0, 0.0)
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize('el', [0.1, 0.8, 1.6], ids=['el0.1', 'el0.8', 'el1.6'])
def test_eq5_is_mount_acceleration(el):
    """Eq. 5 vs central differences of the mount position on a rotating arm l0."""
    l0 = 1.0
    w0, w_dot = 0.3, 2.0
    h = 1e-4

    def pos(t):
        e = el + w0 * t + 0.5 * w_dot * t * t
        return np.array([l0 * math.cos(e), -l0 * math.sin(e)])

    fd = (pos(h) - 2 * pos(0.0) + pos(-h)) / h ** 2
    got = base_acceleration(0.0, 0.0, el, w0, w_dot, l0)
    np.testing.assert_allclose(got, fd, rtol=1e-5, atol=1e-6)
