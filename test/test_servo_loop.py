"""Axis loop, compensation design and reference handling against independent numbers.

The plant in these tests is the memo's rigid model written here (memo Eq. 1.16-1.20):
J theta'' = n K_T i + T_w, J = J_a + 2 n^2 J_m, with the drive's rate loop as a continuous
proportional loop i = (J / (n K_T tau_r)) (w_cmd - omega) + i_ff (spec 3.2.4.1), solved in
closed form over each held position-loop sample.
"""

from dataclasses import replace
import math
import warnings

import control
import numpy as np
import pytest
from scipy.linalg import expm, solve_continuous_lyapunov

from vla_servo import design
from vla_common.memo import compensation_constants
from vla_servo.axis_loop import (AxisLoop, AxisLoopParams,
                                 MODE_LOCAL_POSITION, MODE_LOCAL_RATE, MODE_REMOTE_POSITION,
                                 MODE_STANDBY)
from vla_servo.reference import CommandReference, PositionBlender

FT_LB = 1.3558179483
ARCSEC = math.pi / 180.0 / 3600.0
DT = 0.02          # position-loop period (50 Hz)


class RigidPlant:
    """memo Eq. 1.16-1.20 with a continuous rate loop, exact for held inputs."""

    def __init__(self, p: AxisLoopParams, theta=0.0, omega=0.0):
        self.j = 1.8e6 * FT_LB if p.axis == 'az' else 1.2e6 * FT_LB
        self.j += 2 * 31500.0 ** 2 * 0.005            # memo Eq. 1.17 with the brief's motor
        self.nkt = 31500.0 * 0.5                      # memo Eq. 1.16
        self.tau = p.rate_loop_tau_s
        self.theta, self.omega = theta, omega
        self.current_a = 0.0

    def step(self, out, torque_w, dt):
        """Advance by ``dt`` holding the loop output's rate command and feedforward."""
        w, i_ff = out.rate_command_rad_s, out.current_feedforward_a
        if not out.power_on:
            w, i_ff = self.omega, 0.0
        self.current_a = self.j / (self.nkt * self.tau) * (w - self.omega) + i_ff
        u = w + self.tau * (self.nkt * i_ff + torque_w) / self.j   # rate it settles to
        decay = math.exp(-dt / self.tau)
        self.theta += u * dt + (self.omega - u) * self.tau * (1.0 - decay)
        self.omega = u + (self.omega - u) * decay


def run_parabola(p, accel, t_end, v0=1e-4, dt=DT):
    loop = AxisLoop(p)
    plant = RigidPlant(p, 0.1, v0)
    errs = []
    for k in range(int(t_end / dt)):
        t = k * dt
        ref = 0.1 + v0 * t + 0.5 * accel * t * t
        out = loop.step(MODE_REMOTE_POSITION, ref, v0 + accel * t, accel, plant.theta,
                        plant.omega, dt)
        errs.append((t, out.error_rad))
        plant.step(out, 0.0, dt)
    return np.array(errs)


def test_dynamic_error_equals_accel_over_ka():
    # memo Eq. 1.25-1.26: type 2 loop, C0 = C1 = 0, C2 = 1/Ka -> e = a0/Ka.
    p = AxisLoopParams.for_axis('az', ff_rate_gain=0.0, ff_accel_gain=0.0)
    a0 = 1.29e-6                                     # memo's azimuth acceleration
    _, _, ka = compensation_constants(1.7)
    ka_hand = 1.7 ** 2 / 2.5                          # Eq. 1.30-1.31: Ka = wc^2 / 2.5
    assert ka == pytest.approx(ka_hand, rel=1e-12)
    e = run_parabola(p, a0, 60.0)
    late = e[e[:, 0] > 45.0, 1]
    assert np.mean(late) == pytest.approx(a0 / ka_hand, rel=0.01)


def test_feedforward_removes_the_acceleration_error():
    a0 = 1.29e-6
    with_ff = run_parabola(AxisLoopParams.for_axis('az'), a0, 60.0)
    late = with_ff[with_ff[:, 0] > 45.0, 1]
    # What the feedforward gains: from a0/Ka = 1.12e-6 rad (0.23 arcsec) to < 1 % of it.
    assert np.max(np.abs(late)) < 0.01 * a0 / (1.7 ** 2 / 2.5)


def _lyapunov_sigma(p, wg, beta):
    """Independent analytic sigma: H(s) = 1/(J s^2 + K s + K C(s)), K = J/tau_r, times
    the OU shaping filter sqrt(2 wg) beta/(s + wg) (memo Eq. 2.18, variance beta^2)."""
    plant = RigidPlant(p)
    j = plant.j
    kk = j / p.rate_loop_tau_s
    wc = p.crossover_rad_s
    tau1, tau2 = 2.5 / wc, 1.0 / (2.5 * wc)
    ka = 2.5 / tau1 ** 2
    s = control.tf('s')
    c = ka * (tau1 * s + 1) / (s * (tau2 * s + 1))
    h = 1 / (j * s ** 2 + kk * s + kk * c)
    shaped = control.ss(control.minreal(h * math.sqrt(2 * wg) * beta / (s + wg),
                                        verbose=False))
    a, b, cc = shaped.A, shaped.B, shaped.C
    pcov = solve_continuous_lyapunov(a, -b @ b.T)
    var = float((cc @ pcov @ cc.T)[0, 0])
    # integral of rho(tau)^2 over (-inf, inf): sets the variance of a time-average estimate
    taus = np.linspace(0.0, 120.0, 6001)
    rho = np.array([(cc @ expm(a * t) @ pcov @ cc.T)[0, 0] / var for t in taus])
    int_rho2 = 2.0 * np.trapezoid(rho ** 2, taus)
    return math.sqrt(var), int_rho2


def test_wind_three_sigma_matches_lyapunov():
    p = AxisLoopParams.for_axis('az')
    wg, beta = 0.36, 26400.0 * FT_LB                  # Section V 3.2.8 worst case
    sigma, int_rho2 = _lyapunov_sigma(p, wg, beta)
    rng = np.random.default_rng(20240605)
    dt, t_run, t_skip = DT, 600.0, 20.0
    n = int((t_run + t_skip) / dt)
    phi = math.exp(-wg * dt)
    noise = rng.standard_normal(n) * beta * math.sqrt(1.0 - phi * phi)
    loop = AxisLoop(p)
    plant = RigidPlant(p)
    tw = beta * rng.standard_normal()
    sq, cnt = 0.0, 0
    for k in range(n):
        out = loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, plant.theta, plant.omega, dt)
        plant.step(out, tw, dt)
        tw = phi * tw + noise[k]
        if k * dt >= t_skip:
            sq += plant.theta ** 2
            cnt += 1
    sim = math.sqrt(sq / cnt)
    # Tolerance: the variance estimate from a record of length T has relative std
    # sqrt(int rho^2 / T) (Gaussian process); allow 3.5 of those, plus 3 % on sigma for the
    # digital loop vs the continuous model (their PMs differ by 0.7 deg, design.report()).
    rel_var = math.sqrt(int_rho2 / t_run)
    tol = 0.5 * 3.5 * rel_var + 0.03
    assert tol < 0.25, 'run too short for a meaningful check'
    print(f"wind 3-sigma sim {3 * sim / ARCSEC:.3f} arcsec, Lyapunov {3 * sigma / ARCSEC:.3f}"
          f" arcsec, tol {tol:.3f}, int rho^2 {int_rho2:.3f} s")
    assert 3 * sim == pytest.approx(3 * sigma, rel=tol)


def test_memo_i5_closed_form_agrees_with_lyapunov():
    # memo Eq. 3.6-3.11 (I5) versus a Lyapunov solution of Eq. 1.24 * Eq. 2.18.
    j, tm, wg, beta = 1.2363e7, 0.005, 0.36, 26400.0 * FT_LB
    tau1, tau2, ka = 2.5 / 1.7, 1 / (2.5 * 1.7), 1.7 ** 2 / 2.5
    d = [wg * ka / (tm * tau2),
         wg * ka / tau2 * (tau1 + tm) / tm + ka / (tm * tau2),
         wg / tau2 * (1 / tm + ka * tau1) + ka / tau2 * (tau1 + tm) / tm,
         (1 / tau2 + 1 / tm) * wg + 1 / tau2 * (1 / tm + ka * tau1),
         1 / tau2 + 1 / tm + wg, 1.0]
    c = [0.0, 1.0, tau2, 0.0, 0.0]
    m1 = -d[0] * d[3] + d[1] * d[2]
    m2 = -d[0] * d[5] + d[1] * d[4]
    m0 = (d[3] * m1 - d[1] * m2) / d[5]
    m3 = (d[2] * m2 - d[4] * m1) / d[0]
    m4 = (d[2] * m3 - d[4] * m2) / d[0]
    delta = d[0] * (d[1] * m4 - d[3] * m3 + d[5] * m2)
    i5 = (c[4] ** 2 * m0 + (c[3] ** 2 - 2 * c[2] * c[4]) * m1
          + (c[2] ** 2 - 2 * c[1] * c[3] + 2 * c[0] * c[4]) * m2
          + (c[1] ** 2 - 2 * c[0] * c[2]) * m3 + c[0] ** 2 * m4) / (2 * delta)
    var_i5 = 2 * beta ** 2 * wg / (tau2 ** 2 * j ** 2) * i5           # Eq. 3.11
    num = [1 / (tau2 * j) * tau2, 1 / (tau2 * j), 0.0]                 # Eq. 1.24
    den = [1.0, 1 / tau2 + 1 / tm, (1 / tm + ka * tau1) / tau2,
           ka / tau2 * (tau1 + tm) / tm, ka / (tm * tau2)]
    h = control.tf(num, den) * control.tf([math.sqrt(2 * wg) * beta], [1.0, wg])
    sys = control.ss(h)
    pc = solve_continuous_lyapunov(sys.A, -sys.B @ sys.B.T)
    var_ly = float((sys.C @ pc @ sys.C.T)[0, 0])
    assert var_i5 == pytest.approx(var_ly, rel=1e-6)


def test_compensator_is_prewarped_tustin_of_cs():
    p = AxisLoopParams.for_axis('el')
    tau1, tau2, ka = p.compensation
    cs = control.tf([ka * tau1, ka], [tau2, 1.0, 0.0])
    ref = control.sample_system(cs, p.position_period_s, method='tustin',
                                prewarp_frequency=p.crossover_rad_s)
    mine = design.compensator_tf(p)
    w = np.logspace(-2, math.log10(0.9 * math.pi / p.position_period_s), 50)
    np.testing.assert_allclose(mine.frequency_response(w).frdata.squeeze(),
                               ref.frequency_response(w).frdata.squeeze(), rtol=1e-9)


def test_memo_eq115_phase_margin_by_hand():
    # Eq. 1.15 at s = j wc with tau1 wc = 2.5, tau2 wc = 0.4: |G| = 1 and
    # PM = atan(2.5) - atan(0.4) = 46.40 deg (the memo's "45 deg").
    pm_hand = math.degrees(math.atan(2.5) - math.atan(0.4))
    m = design.loop_margins(design.memo_open_loop(1.7))
    assert m.phase_margin_deg == pytest.approx(pm_hand, abs=0.05)
    assert m.crossover_rad_s == pytest.approx(1.7, rel=1e-3)
    # closed-loop peak by brute force on a dense grid
    w = np.logspace(-2, 2, 20001)
    s = 1j * w
    g = 1.156 * (1.4706 * s + 1) / (s ** 2 * (0.23529 * s + 1))
    assert m.peak_m == pytest.approx(np.max(np.abs(g / (1 + g))), rel=2e-3)


@pytest.mark.parametrize('fidelity', design.FIDELITIES)
@pytest.mark.parametrize('axis', ['az', 'el'])
def test_margins_on_each_fidelity(axis, fidelity):
    p = AxisLoopParams.for_axis(axis)
    m = design.margins(p, fidelity)
    assert m.stable
    # Independent continuous estimate: C(s)/(s (tau_r s + 1)) with the ZOH of the 50 Hz
    # output as a T/2 delay (first-order Pade); the structure hardly changes the PM.
    tau1, tau2, ka = p.compensation
    s = control.tf('s')
    half = p.position_period_s / 2
    lc = (ka * (tau1 * s + 1) / (s * (tau2 * s + 1)) / (s * (p.rate_loop_tau_s * s + 1))
          * (1 - half * s / 2) / (1 + half * s / 2))
    _, pm, _, _, wgc, _ = control.stability_margins(lc)
    assert m.phase_margin_deg == pytest.approx(pm, abs=1.5)
    assert m.crossover_rad_s == pytest.approx(wgc, rel=0.03)
    assert m.gain_margin_db > 6.0


def test_check_design_refuses_unstable_and_warns_on_m():
    fast = AxisLoopParams.for_axis('az', rate_loop_tau_s=0.005, drive_step_s=0.005)
    # tau_r = T with one step of delay: the sampled rate loop itself is unstable
    # (K T / tau_r = 1 with a z^-1 in the loop; |pole| > 1).
    with pytest.raises(ValueError, match='unstable on the rigid plant'):
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')
            design.check_design(fast, delay_samples=1)
    # Without the delay it is stable, but the gear/structure resonance crosses 0 dB again:
    # warned (M far above 1.4), not silently accepted.
    with pytest.warns(UserWarning, match='geared plant'):
        design.check_design(fast, fidelities=('geared',))
    with pytest.warns(UserWarning, match='spec <= 1.4'):
        design.check_design(AxisLoopParams.for_axis('az'), fidelities=('rigid',))


def test_check_stable_refuses_what_check_design_refuses_from_the_poles_alone():
    # the servo node's run-time check (poles only, no margins): the same refusal
    fast = AxisLoopParams.for_axis('az', rate_loop_tau_s=0.005, drive_step_s=0.005)
    with pytest.raises(ValueError, match='unstable on the rigid plant.*spectral radius'):
        design.check_stable(fast, delay_samples=1)
    design.check_stable(fast)                       # stable (only weak: warned elsewhere)
    for axis in ('az', 'el'):
        design.check_stable(AxisLoopParams.for_axis(axis))
    with pytest.raises(ValueError, match='unstable'):
        design.check_stable(AxisLoopParams.for_axis('az', lead_ratio=1.01))
    # the notes a worker thread logs: check_design's warnings, without warning
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        margins, notes = design.design_notes(fast, fidelities=('geared',))
    assert any('geared plant' in n for n in notes) and 'geared_one_train' in margins
    with pytest.warns(UserWarning) as warned:
        design.check_design(fast, fidelities=('geared',))
    assert [str(w.message) for w in warned] == notes
    # closed form: L(z) = k / (z - 1) closes to the pole z = 1 - k, stable for 0 < k < 2
    for k, stable in ((0.5, True), (1.9, True), (2.1, False)):
        ok, radius = design.closed_loop_stable(control.tf([k], [1.0, -1.0], 0.02))
        assert ok is stable and radius == pytest.approx(abs(1.0 - k), rel=1e-9)


def test_drive_saturation_freezes_the_integrator():
    # Conditional integration on the drive's current-limit indicator (spec 3.2.7.1.1):
    # an error pushing into the saturation does not integrate; one pulling out of it does.
    p = AxisLoopParams.for_axis('az', ff_rate_gain=0.0)
    free, held = AxisLoop(p), AxisLoop(p)
    for loop in (free, held):
        loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, 0.0, DT)
    gi = free.coef.gi
    a = free.step(MODE_REMOTE_POSITION, 1e-4, 0.0, 0.0, 0.0, 0.0, DT)
    b = held.step(MODE_REMOTE_POSITION, 1e-4, 0.0, 0.0, 0.0, 0.0, DT, drive_saturation=1)
    # the integrator section alone differs, by gi (e + e_prev) = gi * 1e-4
    assert a.rate_command_rad_s - b.rate_command_rad_s == pytest.approx(gi * 1e-4, rel=1e-9)
    assert b.current_limited and not a.current_limited
    c = AxisLoop(p)
    c.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, 0.0, DT)
    d = c.step(MODE_REMOTE_POSITION, -1e-4, 0.0, 0.0, 0.0, 0.0, DT, drive_saturation=1)
    e = AxisLoop(p)
    e.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, 0.0, DT)
    f = e.step(MODE_REMOTE_POSITION, -1e-4, 0.0, 0.0, 0.0, 0.0, DT)
    assert d.rate_command_rad_s == pytest.approx(f.rate_command_rad_s, rel=1e-12)


def test_acceleration_feedforward_current():
    # i_ff = J a / (n K_T) (memo Eq. 1.17), J = J_a + 2 n^2 J_m
    p = AxisLoopParams.for_axis('el')
    j = 1.2e6 * FT_LB + 2 * 31500.0 ** 2 * 0.005
    out = AxisLoop(p).step(MODE_REMOTE_POSITION, 1.0, 0.0, 2e-5, 1.0, 0.0, DT)
    assert out.current_feedforward_a == pytest.approx(j * 2e-5 / (31500.0 * 0.5), rel=1e-12)


def test_non_operating_modes_brake_and_zero_current():
    loop = AxisLoop(AxisLoopParams.for_axis('el'))
    for mode in range(4):
        out = loop.step(mode, 1.0, 0.0, 0.0, 0.5, 0.0, DT)
        assert not out.brakes_released and not out.power_on
        assert out.rate_command_rad_s == 0.0 and out.current_feedforward_a == 0.0


def test_bad_input_refused_without_state_change():
    p = AxisLoopParams.for_axis('az')
    a, b = AxisLoop(p), AxisLoop(p)
    for loop in (a, b):
        loop.step(MODE_REMOTE_POSITION, 0.01, 0.0, 0.0, 0.0, 0.0, DT)
    with pytest.raises(ValueError, match='position_rad'):
        a.step(MODE_REMOTE_POSITION, 0.01, 0.0, 0.0, math.nan, 0.0, DT)
    with pytest.raises(ValueError, match='mode'):
        a.step(42, 0.01, 0.0, 0.0, 0.0, 0.0, DT)
    oa = a.step(MODE_REMOTE_POSITION, 0.01, 0.0, 0.0, 0.0, 0.0, DT)
    ob = b.step(MODE_REMOTE_POSITION, 0.01, 0.0, 0.0, 0.0, 0.0, DT)
    assert oa == ob


@pytest.mark.parametrize('bad', [dict(crossover_rad_s=-1.0), dict(torque_bias_a=30.0),
                                 dict(axis='x'), dict(rate_loop_tau_s=0.0005)],
                         ids=['negative-wc', 'bias-above-limit', 'axis', 'tau-below-T'])
def test_params_validation(bad):
    with pytest.raises(ValueError):
        AxisLoopParams(**bad)
    with pytest.raises(ValueError, match='unknown'):
        AxisLoopParams.from_dict({'axis': 'az', 'crossover': 1.0})


def test_limit_defence_in_depth():
    p = AxisLoopParams.for_axis('el')
    loop = AxisLoop(p)
    up = loop.step(MODE_REMOTE_POSITION, 2.2, 0.0, 0.0, 2.0, 0.0, DT, limit_upper=True)
    assert up.rate_command_rad_s <= 0.0 and up.limit_clamped
    for _ in range(8):      # two position-loop samples
        down = loop.step(MODE_REMOTE_POSITION, 1.8, 0.0, 0.0, 2.0, 0.0, DT,
                         limit_upper=True)
    assert down.rate_command_rad_s < 0.0     # away from the limit: allowed
    soft = AxisLoop(p).step(MODE_LOCAL_RATE, math.nan, -1e-3, 0.0, p.lower_limit_rad - 1e-3,
                            -1e-4, DT)
    assert soft.rate_command_rad_s >= 0.0


def test_local_rate_needs_no_encoder_and_is_smooth():
    p = AxisLoopParams.for_axis('az')
    loop = AxisLoop(p)
    plant = RigidPlant(p)
    target = p.rate_limit_rad_s
    prev = 0.0
    for _ in range(2000):
        out = loop.step(MODE_LOCAL_RATE, math.nan, target, 0.0, math.nan, plant.omega, DT)
        assert abs(out.rate_command_rad_s - prev) <= p.local_rate_accel_rad_s2 * DT + 1e-15
        prev = out.rate_command_rad_s
        plant.step(out, 0.0, DT)
    assert prev == pytest.approx(p.local_rate_accel_rad_s2 * 2000 * DT, rel=1e-3)


def test_bumpless_switch_local_rate_to_remote_position():
    p = AxisLoopParams.for_axis('az', local_rate_accel_rad_s2=1e-3)
    loop = AxisLoop(p)
    plant = RigidPlant(p)
    w = 2e-3
    for _ in range(2000):
        out = loop.step(MODE_LOCAL_RATE, math.nan, w, 0.0, plant.theta, plant.omega, DT)
        plant.step(out, 0.0, DT)
    before, current_before = out, plant.current_a
    # the remote command takes over at the present position and rate
    x0, t0 = plant.theta, 0.0
    jumps = []
    for k in range(400):
        t = t0 + k * DT
        out = loop.step(MODE_REMOTE_POSITION, x0 + w * t, w, 0.0, plant.theta, plant.omega,
                        DT)
        jumps.append(out.rate_command_rad_s)
        plant.step(out, 0.0, DT)
        if k == 0:
            current_after = plant.current_a
    assert abs(jumps[0] - before.rate_command_rad_s) < 1e-3 * w
    assert abs(current_after - current_before) < 0.5
    assert np.max(np.abs(np.array(jumps) - w)) < 0.01 * w


def test_anti_windup_on_a_large_step():
    p = AxisLoopParams.for_axis('el')
    loop = AxisLoop(p)
    plant = RigidPlant(p, 1.0)
    step = math.radians(1.0)
    peak = 0.0
    limited = False
    for _ in range(int(20.0 / DT)):
        out = loop.step(MODE_LOCAL_POSITION, 1.0 + step, 0.0, 0.0, plant.theta, plant.omega,
                        DT)
        limited |= out.rate_limited
        plant.step(out, 0.0, DT)
        peak = max(peak, plant.theta - 1.0 - step)
    assert limited
    # 1 deg at 20 deg/min takes 3 s: a wound-up integrator (Ka * 3 s * ~0.5 deg) would
    # overshoot by degrees; with conditional integration it is a few percent.
    assert peak < 0.1 * step
    assert abs(plant.theta - 1.0 - step) < 1e-3 * step


def test_standby_then_reengage_starts_from_measurement():
    p = AxisLoopParams.for_axis('az')
    loop = AxisLoop(p)
    loop.step(MODE_REMOTE_POSITION, 0.2, 0.0, 0.0, 0.0, 0.0, DT)
    loop.step(MODE_STANDBY, 0.0, 0.0, 0.0, 0.0, 0.0, DT)
    out = loop.step(MODE_LOCAL_POSITION, 0.5, 0.0, 0.0, 0.5, 0.0, DT)
    assert out.rate_command_rad_s == pytest.approx(0.0, abs=1e-12)


def test_command_reference_interpolates_and_holds_when_stale():
    r = CommandReference(timeout_s=0.5)
    s = r.at(0.0, 1.0)
    assert s.stale and s.position_rad == 1.0
    r.set(10.0, 0.5, 1e-3, 2e-5)
    s = r.at(10.03, 0.4)
    assert not s.stale
    assert s.position_rad == pytest.approx(0.5 + 1e-3 * 0.03 + 0.5 * 2e-5 * 0.03 ** 2)
    assert s.rate_rad_s == pytest.approx(1e-3 + 2e-5 * 0.03)
    s1 = r.at(10.6, 0.52)
    s2 = r.at(11.0, 0.53)
    assert s1.stale and s2.stale and s1.position_rad == s2.position_rad == 0.52
    assert s2.rate_rad_s == 0.0
    with pytest.raises(ValueError):
        r.set(11.0, math.nan, 0.0, 0.0)
    r.set(11.0, 0.6, 0.0, 0.0)
    assert not r.at(11.1, 0.53).stale


def test_stale_stream_holds_position_in_closed_loop():
    p = AxisLoopParams.for_axis('el')
    loop, plant, ref = AxisLoop(p), RigidPlant(p, 1.0, 1e-3), CommandReference(0.5)
    held = None
    for k in range(int(30.0 / DT)):
        t = k * DT
        if t < 5.0 and k % 10 == 0:                   # 20 Hz stream for 5 s, then silence
            ref.set(t, 1.0 + 1e-3 * t, 1e-3, 0.0)
        r = ref.at(t, plant.theta)
        if r.stale and held is None:
            held = r.position_rad
        out = loop.step(MODE_REMOTE_POSITION, r.position_rad, r.rate_rad_s, r.accel_rad_s2,
                        plant.theta, plant.omega, DT)
        plant.step(out, 0.0, DT)
    assert held is not None and r.stale
    assert plant.theta == pytest.approx(held, abs=1e-6)


def test_blend_takes_low_frequency_from_gree():
    b = PositionBlender('blend', tau_s=1.0)
    for k in range(2000):
        t = k * DT
        b.set_gree(t, 1.0 + 1e-4, True)
        pos = b.position(t, 1.0, 0.005)
    assert pos == pytest.approx(1.0 + 1e-4, abs=1e-9)
    assert b.gree_minus_encoder_rad == pytest.approx(1e-4)
    assert PositionBlender('gree').position(0.0, 1.0, 0.005) == 1.0   # no GREE: encoder


def test_the_design_report_shows_no_margins_for_an_unstable_loop():
    # finding: `python -m vla_servo.design` printed PM/GM/M for loops it flagged unstable
    p = AxisLoopParams.for_axis('el')
    one = replace(p, gear_stiffness_n_m_rad=p.gear_stiffness_n_m_rad / 2.0)
    unstable = design.margins(one, 'geared', 0)
    assert not unstable.stable          # the README's "unstable with one train unloaded"
    assert 'n/a' in design.margins_text(unstable) and 'deg' not in design.margins_text(unstable)
    stable = design.margins(p, 'rigid', 0)
    assert f'{stable.phase_margin_deg:6.1f} deg' in design.margins_text(stable)


def test_the_readme_72_5_arcsec_of_the_implemented_loop():
    # README: 72.5 arcsec 3-sigma wind error for the implemented loop (az, flexible plant,
    # wc 1.7, the drive's rate loop tau_r 7.5 ms, C(s) = Ka (tau1 s + 1) / (s (tau2 s + 1))
    # on the gear-output encoder); vla_servo.design solves a Lyapunov equation. Here: the
    # physical equations (memo Eq. 1.37-1.38 with the current-driven drive) by Cramer's
    # rule, |H|^2 times the gust spectrum integrated over frequency.
    p = AxisLoopParams.for_axis('az')
    P = np.poly1d
    tau1, tau2, ka = p.compensation
    k = p.motors * p.rate_gain_a_per_rad_s          # total current per rad/s of rate error
    nkt = p.gear_ratio * p.torque_constant_n_m_a
    jm = p.motors * p.gear_ratio ** 2 * p.motor_inertia_kg_m2
    ja, ks = p.axis_inertia_kg_m2, p.structure_stiffness_n_m_rad
    spring = P([2.0 * p.structure_damping_ratio * math.sqrt(ks * ja), ks])     # f s + K_s
    nc, dc = P([ka * tau1, ka]), P([tau2, 1.0, 0.0])
    # i = k (C (0 - q_m) - s q_m); rows times Dc: motor, antenna (T_w on the antenna row)
    m11 = (P([jm, 0.0, 0.0]) + spring) * dc + nkt * k * (nc + P([1.0, 0.0]) * dc)
    m12, m21 = -spring * dc, -spring
    m22 = P([ja, 0.0, 0.0]) + spring
    num, den = m11, m11 * m22 - m12 * m21          # theta / T_w = M11 / det
    w = np.concatenate([np.linspace(1e-6, 5.0, 200001),
                        np.logspace(np.log10(5.0001), 4, 100001)])
    h2 = np.abs(num(1j * w) / den(1j * w)) ** 2
    wg, beta = 0.36, 26400.0 * 1.3558179483
    variance = 2.0 * np.trapezoid(h2 * 2.0 * wg * beta ** 2 / (w ** 2 + wg ** 2), w) / (
        2.0 * math.pi)
    three_sigma = 3.0 * math.sqrt(variance) * 180.0 / math.pi * 3600.0
    assert round(three_sigma, 1) == 72.5
    assert 3.0 * design.wind_sigma_rad(p, 'flexible') * 180.0 / math.pi * 3600.0 == \
        pytest.approx(three_sigma, rel=1e-4)
