"""GREE null loop (report Eq. 7-12): gains, poles, the Eq. 11 error response, RK4 step.

References are built independently here with python-control from the report's block
diagram (Fig. 7 / Fig. 10) and the Table 1-2 numbers, never from the emulator's output.
"""

import math

import control as ct
import numpy as np
import pytest

from vla_gree.controller import design_pid, error_tf_coefficients, reduced_plant
from vla_gree.emulator import GreeEmulator, rk4_amplification
from vla_gree.params import ControllerParams, GreeParams, MotorParams

TWO_PI = 2.0 * math.pi
# Table 1-2 numbers as printed, for the hand derivation
I1, M1, L1, G = 1.28e-2, 1.02, 5.00e-3, 9.80665
KT, KV, R, L_COIL, SF = 0.191, 0.191, 24.0, 4.32e-2, 287.0
TC, TAUC = 5.30e-3, 4.00e-4


def _reduced_loop(back_emf=True):
    """Hand-built Fig. 10 plant: k_r / (s^2 + 2 zeta wn s + wn^2) with k = Tc/tauc."""
    kr = 1.0 / (I1 + M1 * L1 ** 2)
    k = TC / TAUC
    wn2 = M1 * L1 * G * kr + k * kr
    c = kr * KT * KV / R if back_emf else 0.0
    s = ct.tf('s')
    return kr, k, wn2, c, s, kr / (s ** 2 + c * s + wn2)


def _pid_tf(gains):
    s = ct.tf('s')
    return gains.b1_s * s + gains.b0 + ct.tf([gains.b_m1_per_s], [1.0, 0.0])


def test_table_constants_agree_with_their_derivations():
    """Table 1-2 derived values (k_r, omega0, k, k_x, p3) and Fig. 10's wn, zeta."""
    p = GreeParams()
    rp = reduced_plant(p)
    assert rp.k_r == pytest.approx(77.8, rel=3e-3)          # Table 1: 77.8 (we get 77.97)
    assert p.mass.omega0_rad_s == pytest.approx(1.97, rel=3e-3)
    assert rp.k == pytest.approx(13.2, rel=5e-3)            # Table 2: 13.2 (13.25)
    assert p.mass.k_x_kg_m == pytest.approx(5.09e-3, rel=5e-3)   # Table 1: 5.09e-3
    assert p.motor.p3_rad_s == pytest.approx(555.0, rel=2e-3)    # Table 2: 555
    assert rp.wn_rad_s == pytest.approx(32.2, rel=1e-3)     # Fig. 10
    assert rp.zeta == pytest.approx(0.002, abs=2.5e-4)      # Fig. 10 (we get 0.00184)


@pytest.mark.parametrize('w_hz', [(0.01, 500.0, 500.0), (0.01, 50.0, 50.0),
                                  (0.1, 200.0, 400.0)],
                         ids=['report', 'slow-50Hz', 'distinct'])
@pytest.mark.parametrize('back_emf', [True, False], ids=['voltage-zeta', 'current-zeta0'])
def test_pid_gains_reproduce_target_poles(w_hz, back_emf):
    """Eq. 12 gains close the hand-built Fig. 10 loop at the targets (python-control)."""
    w = [TWO_PI * f for f in w_hz]
    p = GreeParams(controller=ControllerParams(w1_rad_s=w[0], w2_rad_s=w[1], w3_rad_s=w[2]))
    gains = design_pid(p, back_emf=back_emf)
    *_, plant = _reduced_loop(back_emf)
    loop = plant * (KT / R) * SF * _pid_tf(gains)
    poles = np.sort(ct.poles(ct.feedback(loop, 1)).real)
    np.testing.assert_allclose(poles, np.sort([-x for x in w]), rtol=1e-5)


def test_eq11_matches_closed_loop_error_response():
    """Eq. 11 (theta1/eps) equals the hand-built loop with the bearing spring as input."""
    p = GreeParams()
    gains = design_pid(p)
    num, den = error_tf_coefficients(p, gains)
    kr, k, _, _, _, plant = _reduced_loop()
    # theta1 = P (k eps - (k_t/r) SF H theta1)  ->  theta1/eps = k P / (1 + P (k_t/r) SF H)
    ref = k * ct.feedback(plant, (KT / R) * SF * _pid_tf(gains))
    f = np.logspace(-4, 4, 200)
    h_code = ct.frequency_response(ct.tf(num, den), TWO_PI * f).magnitude.ravel()
    h_ref = ct.frequency_response(ref, TWO_PI * f).magnitude.ravel()
    np.testing.assert_allclose(h_code, h_ref, rtol=1e-6)


def test_80db_claim_across_the_band():
    """Report: 'flat from 0.01 to 500 Hz with a minimum error attenuation of -80 dB'.

    It does not quite hold: the flat level is k k_r / w2^2 = -79.6 dB (hand derivation), the
    worst point in the band is -79.6 dB near 1.9 Hz; 80 dB is reached only below ~0.032 Hz
    and above ~108 Hz.  At the band edges (corner frequencies) it is -82.6 and -85.6 dB.
    """
    p = GreeParams()
    num, den = error_tf_coefficients(p, design_pid(p))
    f = np.logspace(-2, math.log10(500.0), 3000)
    mag_db = 20 * np.log10(ct.frequency_response(ct.tf(num, den), TWO_PI * f)
                           .magnitude.ravel())
    kr, k, *_ = _reduced_loop()
    flat_db = 20 * math.log10(k * kr / (TWO_PI * 500.0) ** 2)
    assert mag_db.max() == pytest.approx(flat_db, abs=0.05)
    assert -80.0 < mag_db.max() < -79.3          # the claim misses by about 0.4 dB
    assert mag_db[0] == pytest.approx(flat_db - 10 * math.log10(2), abs=0.05)   # at w1
    assert mag_db[-1] == pytest.approx(flat_db - 20 * math.log10(2), abs=0.05)  # at w2=w3
    # hand derivation of the edges: |E| = flat * x with x = 10^((-80 - flat)/20)
    x = 10 ** ((-80.0 - flat_db) / 20.0)
    f_lo = 0.01 * x / math.sqrt(1.0 - x * x)        # flat * f/sqrt(f^2 + 0.01^2)
    f_hi = 500.0 * math.sqrt(1.0 / x - 1.0)         # flat / (1 + (f/500)^2)
    ok = f[mag_db <= -80.0]
    assert ok[ok < 1].max() == pytest.approx(f_lo, rel=0.02)
    assert ok[ok > 1].min() == pytest.approx(f_hi, rel=0.02)


def test_voltage_drive_with_coil_pole_is_unstable_current_drive_stable():
    """Eq. 6's coil pole r/l = 555 rad/s inside the 3142 rad/s loop destabilises Eq. 12."""
    p = GreeParams()
    s = ct.tf('s')
    p1 = TWO_PI * 2000.0
    acc = p1 ** 2 / (s + p1) ** 2
    *_, plant_v = _reduced_loop(True)
    coil = (R / L_COIL) / (s + R / L_COIL)
    volt = ct.feedback(plant_v * (KT / R) * coil * SF * acc * _pid_tf(design_pid(p, True)), 1)
    assert ct.poles(volt).real.max() > 100.0       # about +590 rad/s
    *_, plant_i = _reduced_loop(False)
    cur = ct.feedback(plant_i * (KT / R) * SF * acc * _pid_tf(design_pid(p, False)), 1)
    assert ct.poles(cur).real.max() < 0.0


def test_emulator_linearisation_matches_hand_linearised_eq4():
    """The emulator's Jacobian eigenvalues vs Eq. 4a-4b linearised by hand (current drive).

    States [theta1, theta1', theta2, theta2', z]; the accelerometer rebalance torque
    tau2 = -K (theta2 - theta1) - C (theta2' - theta1') is critically damped at 2 pi 2 kHz
    on the reduced inertia; the PID acts on SF theta2 (gravity mode).  With the accelerometer
    dynamics the loop poles move from the -3142 rad/s double target to about
    -2630 +- 800j rad/s (the reduced-order design of Fig. 10 ignores them).
    """
    p = GreeParams()
    m = p.mass
    j1 = I1 + M1 * L1 ** 2 + m.m2_kg * (L1 + m.k1_m) ** 2
    j2 = m.i2_kg_m2 + m.m2_kg * m.l2_m ** 2
    mu = j1 * j2 / (j1 + j2)
    p1 = TWO_PI * 2000.0
    kk, cc = mu * p1 ** 2, 2 * mu * p1
    kx = L1 * (M1 + m.m2_kg) + m.k1_m * m.m2_kg
    gains = design_pid(p, back_emf=False)
    g_m = (KT / R) * SF                  # torque per accelerometer rad per PID unit
    a = np.zeros((5, 5))
    a[0, 1] = 1.0
    a[2, 3] = 1.0
    a[4, 2] = 1.0
    # rotor: -kx g th1 - k th1 + tau_m + K (th2 - th1) + C (w2 - w1)
    a[1, 0] = (-kx * G - TC / TAUC - kk) / j1
    a[1, 1] = -cc / j1
    a[1, 2] = (kk - g_m * gains.b0) / j1
    a[1, 3] = (cc - g_m * gains.b1_s) / j1
    a[1, 4] = -g_m * gains.b_m1_per_s / j1
    # pendulum: -l2 m2 g th2 - K (th2 - th1) - C (w2 - w1)
    a[3, 0] = kk / j2
    a[3, 1] = cc / j2
    a[3, 2] = (-m.l2_m * m.m2_kg * G - kk) / j2
    a[3, 3] = -cc / j2
    ref = np.sort_complex(ct.poles(ct.ss(a, np.zeros((5, 1)), np.eye(5), 0)))
    emu = np.sort_complex(np.array(GreeEmulator(p, seed=0).eigenvalues))
    np.testing.assert_allclose(emu, ref, rtol=1e-4)
    loop = [x for x in emu if 1000 < abs(x) < 5000]
    assert len(loop) == 2 and all(abs(abs(x) / (TWO_PI * 500.0) - 0.88) < 0.05 for x in loop)


def test_report_10ms_rk4_is_unstable_and_emulator_refuses_it():
    """RK4 at 10 ms: |R(lambda h)| >> 1 for lambda = -2 pi 500 (report Sec. IV)."""
    assert rk4_amplification(-TWO_PI * 500.0 * 0.01) > 1e4
    # the real-axis stability limit of RK4 is about 2.785
    assert rk4_amplification(-2.78) < 1.0 < rk4_amplification(-2.80)
    with pytest.raises(ValueError, match='RK4 unstable'):
        GreeEmulator(GreeParams(integrator='rk4', dt_internal_s=1e-3), seed=0)
    with pytest.raises(ValueError, match='dt_internal_s'):
        GreeParams(dt_internal_s=0.5)
    with pytest.raises(ValueError, match='integrator'):
        GreeParams(integrator='euler')
    emu = GreeEmulator(GreeParams(integrator='rk4', dt_internal_s=1e-4), seed=0)
    assert emu.max_rk4_amplification <= 1.0


def test_voltage_mode_emulator_is_refused_or_unstable():
    """The voltage-driven emulator's linearisation has the unstable pair (as python-control)."""
    p = GreeParams(motor=MotorParams(drive='voltage'))
    emu = GreeEmulator(p, seed=0)
    assert max(x.real for x in emu.eigenvalues) > 100.0


def test_accelerometer_lever_arm_leaves_an_undamped_rotor_mode():
    """An accelerometer r = l1 + k1 from the rotor axis senses theta + (r/g) theta''.

    Hand derivation: the specific force across the arm is g sin(theta) + r theta''.  Its
    zeros at +-j sqrt(g/r) = +-j 25.6 rad/s become closed-loop poles of the Eq. 12 loop:
    an undamped rotor oscillation the null loop cannot see.  The emulator's
    'specific_force' mode therefore senses the apparent gravity at the rotor axis only.
    """
    p = GreeParams()
    r_arm = p.mass.l1_m + p.mass.k1_m
    s = ct.tf('s')
    *_, plant = _reduced_loop(True)
    sensor = 1 + (r_arm / G) * s ** 2
    poles = ct.poles(ct.feedback(plant * (KT / R) * SF * sensor * _pid_tf(design_pid(p)), 1))
    w_zero = math.sqrt(G / r_arm)
    near = [x for x in poles if abs(abs(x) - w_zero) < 0.5]
    assert len(near) == 2
    assert all(abs(x.real) < 1e-3 * abs(x.imag) for x in near)
