"""GREE emulator: nonlinear rotor/accelerometer dynamics under a PID null loop.

Integration (why not the report's 10 ms RK4, Sec. IV): the closed loop has poles at
-w2 = -w3 = -2 pi 500 = -3142 rad/s (Eq. 12) and the accelerometer rebalance loop a
critically damped pair near -2 pi 2000 = -12566 rad/s (Table 2).  Fixed-step RK4 is stable
only where |R(lambda h)| <= 1, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, which on the negative
real axis means |lambda h| < 2.785.  At h = 10 ms, lambda h = -31.4 for the loop poles
(|R| = 3.1e4 per step: divergence) and -126 for the accelerometer.  The emulator uses a
fixed RK4 step ``dt_internal_s`` (default 100 us: |lambda h| = 0.28 for the loop poles
(about -2630 +- 800j rad/s once the accelerometer lag is included) and 1.4 for the
rebalance pair (about -9900 +- 9900j rad/s, |R| = 0.35 < 1); bench_gree.py measures the
accuracy against a tight solve_ivp reference; 50 us halves the speed) and
CHECKS it at construction: it linearises its own right-hand side about the null, takes the
eigenvalues and refuses a step with |R(lambda h)| > 1.

Splitting: the Dahl friction (Eq. 8) is advanced with its exact solution over each
sub-step's bearing increment (friction.py); during the RK4 stages the torque is held at its
value predicted for mid-step (Eq. 8 over half the previous increment), which makes the
splitting second order (bench_gree.py: error 1.6e-5 mdeg at 100 us, 3.9e-6 at 50 us
against a DOP853 rtol 1e-11 reference).  The friction's stiffness k = 13.25 N m/rad on J1
is only 32 rad/s, so holding it is stable; the Dahl ODE's own rate-dependent eigenvalue
-|beta'|/tau_c never enters RK4.  The noise states are exact discrete Gauss-Markov samples
held over a sub-step; the elevation between two ``step`` calls is a cubic Hermite
interpolation of the angle and rate, the acceleration linear; jitter and vibration are
evaluated exactly at every stage time.
"""

from dataclasses import dataclass
import enum
import math

import numpy as np

from vla_gree.controller import design_pid
from vla_gree.disturbances import Jitter, Vibration
from vla_gree.dynamics import accelerations, base_acceleration
from vla_gree.friction import DahlFriction
from vla_gree.motor import Motor
from vla_gree.params import GreeParams
from vla_gree.sensors import AccelNoise, BiasDrift, Calibration, quantise, rebalance_gains


class GreeStatus(enum.IntEnum):
    """Reading status (values match GreeReading.msg STATUS_*)."""

    NULLED = 0
    SLEWING = 1
    SATURATED = 2
    FAULT = 3


@dataclass(frozen=True)
class GreeReadingState:
    """One GREE sample (fields of GreeReading.msg, plus truth for analysis)."""

    time_s: float              # [s] emulator time of the sample
    status: GreeStatus
    elevation_rad: float       # [rad] boresight elevation: encoder + calibration
    shaft_angle_rad: float     # [rad] raw (quantised) encoder angle, case minus shaft
    null_error_rad: float      # [rad] accelerometer output / SF, mean over the last step
    motor_torque_n_m: float    # [N m] motor torque at the sample
    el_true_rad: float         # [rad] true boresight elevation incl. jitter (analysis only)
    rotor_angle_rad: float     # [rad] theta1, rotor from gravity: the report's error
    saturated_fraction: float  # [-] share of the last step's sub-steps with the drive clipped


def rk4_amplification(z: complex) -> float:
    """|R(z)| of classical RK4 for the test equation y' = lambda y, z = lambda h."""
    return abs(1.0 + z + z * z / 2.0 + z ** 3 / 6.0 + z ** 4 / 24.0)


class GreeEmulator:
    """Emulated GREE.  Call :meth:`step` with the reflector elevation and its derivatives.

    Parameters
    ----------
    params : GreeParams
        All parameters.
    seed : int
        Seed of the noise, drift and vibration phases (numpy default_rng).
    """

    def __init__(self, params: GreeParams, seed: int = 0):
        """Design the PID (Eq. 12), build the sensors and check the RK4 step."""
        self.p = params
        self.rng = np.random.default_rng(seed)
        m = params.mass
        self.motor = Motor(params.motor)
        self.gains = design_pid(params, back_emf=params.motor.drive == 'voltage')
        self.k_reb, self.c_reb = rebalance_gains(m, params.accel)
        self.h = params.dt_internal_s
        self.noise = AccelNoise(params.accel, self.h, self.rng)
        self.drift = BiasDrift(params.accel, self.rng)
        self.vibration = Vibration(params.disturbance, self.rng)
        self.jitter = Jitter(params.disturbance)
        self.calibration = Calibration(params.encoder)
        self.friction = DahlFriction(params.friction)
        self.eigenvalues = self._linear_eigenvalues()
        self._fast_rhs = self._make_fast_rhs()
        # only the decaying modes must decay numerically; a growing physical mode (e.g. the
        # voltage drive, controller.py) grows in any integrator
        self.max_rk4_amplification = max(
            rk4_amplification(lam * self.h) for lam in self.eigenvalues if lam.real < 0.0)
        if self.max_rk4_amplification > 1.0:
            lam = max(self.eigenvalues, key=lambda x: abs(x))
            raise ValueError(
                f'dt_internal_s = {self.h} s: RK4 unstable for the closed-loop eigenvalue '
                f'{lam:.4g} rad/s (|R(lambda h)| = {self.max_rk4_amplification:.3g} > 1); '
                f'valid range about h < {2.78 / abs(lam):.3g} s')
        self.time_s = 0.0
        self._initialised = False
        self.y = [0.0] * 6
        self._last_d_beta = 0.0
        self._in = (0.0, 0.0, 0.0)
        self._reading = None

    # --- model ------------------------------------------------------------------------
    def _rhs(self, y, eps, epsd, epsdd, vx, vy, t_f, n, nd, b):
        """State derivative and (saturated, motor torque, sensed tilt) at one instant."""
        p = self.p
        th1, w1, th2, w2, z, i = y
        x0dd, y0dd = base_acceleration(vx, vy, eps, epsd, epsdd, p.mass.l0_m)
        s2, c2 = math.sin(th2), math.cos(th2)
        if p.accel.mode == 'gravity':
            u, ud = s2, c2 * w2
        else:
            g = p.mass.g_m_s2
            u = (s2 * (g - x0dd) + c2 * y0dd) / g
            ud = (c2 * (g - x0dd) - s2 * y0dd) / g * w2   # jerk of the mount neglected
        u += n + b
        ud += nd
        sf = p.accel.sf_v_rad
        gains = self.gains
        v_cmd = -sf * (gains.b1_s * ud + gains.b0 * u + gains.b_m1_per_s * z)
        if p.motor.drive == 'current':
            i_c, sat = self.motor.current_command(v_cmd)
            di = 0.0
        else:
            di, sat = self.motor.current_rate(v_cmd, i, w1 - epsd)
            i_c = i
        # conditional integration: hold the integrator while it would deepen saturation
        dz = 0.0 if (sat and v_cmd * u < 0.0) else u
        tau_m = self.motor.torque(i_c)
        tau2 = -self.k_reb * (th2 - th1) - self.c_reb * (w2 - w1)
        a1, a2 = accelerations(p.mass, th1, w1, th2, w2, tau_m + t_f, tau2, x0dd, y0dd)
        return (w1, a1, w2, a2, dz, di), sat, tau_m, u

    def _make_fast_rhs(self):
        """The same right-hand side as :meth:`_rhs`, with every constant bound once.

        Four evaluations per RK4 sub-step make this the emulator's inner loop; the test
        ``test_fast_rhs_equals_reference`` keeps it equal to :meth:`_rhs` and Eq. 4.
        """
        p = self.p
        m = p.mass
        j1, j2 = m.j1_kg_m2, m.j2_kg_m2
        cpl = (m.l1_m + m.k1_m) * m.l2_m * m.m2_kg
        kx, p2, g, l0 = m.k_x_kg_m, m.l2_m * m.m2_kg, m.g_m_s2, m.l0_m
        sf = p.accel.sf_v_rad
        gb1, gb0, gbm = sf * self.gains.b1_s, sf * self.gains.b0, sf * self.gains.b_m1_per_s
        gravity = p.accel.mode == 'gravity'
        current = p.motor.drive == 'current'
        kt, r, lh, kv = (p.motor.k_t_n_m_a, p.motor.r_ohm, p.motor.l_h,
                         p.motor.k_v_v_s_rad)
        i_max, v_max = p.motor.i_max_a, p.motor.v_max_v
        kreb, creb = self.k_reb, self.c_reb
        sin, cos = math.sin, math.cos

        def rhs(y, eps, epsd, epsdd, vx, vy, t_f, n, nd, b):
            th1, w1, th2, w2, z, i = y
            se, ce = sin(eps), cos(eps)
            e2 = epsd * epsd
            x0dd = vx - l0 * (se * epsdd + ce * e2)            # Eq. 5a
            y0dd = vy - l0 * (ce * epsdd - se * e2)            # Eq. 5b
            s1, c1, s2, c2 = sin(th1), cos(th1), sin(th2), cos(th2)
            if gravity:
                u, ud = s2 + n + b, c2 * w2 + nd
            else:
                u = (s2 * (g - x0dd) + c2 * y0dd) / g + n + b
                ud = (c2 * (g - x0dd) - s2 * y0dd) / g * w2 + nd
            v_cmd = -(gb1 * ud + gb0 * u + gbm * z)
            if current:
                i_c = v_cmd / r
                sat = i_c > i_max or i_c < -i_max
                if sat:
                    i_c = i_max if i_c > 0.0 else -i_max
                di = 0.0
            else:
                sat = v_cmd > v_max or v_cmd < -v_max
                v = (v_max if v_cmd > 0.0 else -v_max) if sat else v_cmd
                di = (v - r * i - kv * (w1 - epsd)) / lh
                i_c = i
            dz = 0.0 if (sat and v_cmd * u < 0.0) else u
            tau_m = kt * i_c
            tau2 = -kreb * (th2 - th1) - creb * (w2 - w1)
            d = th2 - th1
            sd = sin(d)
            m12 = cpl * cos(d)
            f1 = (cpl * sd * w2 * w2 - kx * s1 * g + kx * (s1 * x0dd - c1 * y0dd)
                  + tau_m + t_f - tau2)                        # Eq. 4a
            f2 = (-cpl * sd * w1 * w1 - p2 * s2 * g + p2 * (s2 * x0dd - c2 * y0dd)
                  + tau2)                                      # Eq. 4b
            det = j1 * j2 - m12 * m12
            return ((w1, (j2 * f1 - m12 * f2) / det, w2, (j1 * f2 - m12 * f1) / det, dz, di),
                    sat, tau_m, u)
        return rhs

    def _linear_eigenvalues(self):
        """Eigenvalues [rad/s] of the loop linearised about the null (friction as k)."""
        k = self.p.friction.k_n_m_rad

        def f(y):
            d, _, _, _ = self._rhs(y, 0.0, 0.0, 0.0, 0.0, 0.0, -k * y[0], 0.0, 0.0, 0.0)
            return np.array(d)

        y0 = np.zeros(6)
        eps = 1e-9
        jac = np.empty((6, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = eps
            jac[:, j] = (f(y0 + e) - f(y0 - e)) / (2.0 * eps)
        if self.p.motor.drive == 'current':
            jac = jac[:5, :5]                  # the current is algebraic
        return [complex(x) for x in np.linalg.eigvals(jac)]

    # --- public -----------------------------------------------------------------------
    def reset(self, el_rad: float, el_rate_rad_s: float = 0.0, el_accel_rad_s2: float = 0.0,
              time_s: float = 0.0):
        """Start nulled at elevation ``el_rad`` [rad] (rate [rad/s], accel [rad/s^2])."""
        for name, v in (('el_rad', el_rad), ('el_rate_rad_s', el_rate_rad_s),
                        ('el_accel_rad_s2', el_accel_rad_s2), ('time_s', time_s)):
            if not math.isfinite(v):
                raise ValueError(f'{name} = {v!r}: must be finite')
        self.y = [0.0] * 6
        self.friction = DahlFriction(self.p.friction)
        self._last_d_beta = 0.0
        self.time_s = float(time_s)
        self._in = (float(el_rad), float(el_rate_rad_s), float(el_accel_rad_s2))
        self._initialised = True
        self._reading = self._make_reading(0.0, 0.0, 0.0)
        return self._reading

    def _elevation_at(self, tau, dt, e0, r0, a0, e1, r1, a1):
        """Hermite angle/rate and linear acceleration at fraction ``tau`` of the step."""
        t2, t3 = tau * tau, tau * tau * tau
        e = ((2 * t3 - 3 * t2 + 1) * e0 + (t3 - 2 * t2 + tau) * dt * r0
             + (-2 * t3 + 3 * t2) * e1 + (t3 - t2) * dt * r1)
        r = ((6 * t2 - 6 * tau) * e0 / dt + (3 * t2 - 4 * tau + 1) * r0
             + (-6 * t2 + 6 * tau) * e1 / dt + (3 * t2 - 2 * tau) * r1)
        return e, r, a0 + (a1 - a0) * tau

    def step(self, dt_s: float, el_rad: float, el_rate_rad_s: float,
             el_accel_rad_s2: float) -> GreeReadingState:
        """Advance by ``dt_s`` [s] to the new reflector elevation state.

        Parameters
        ----------
        dt_s : float
            Time since the previous call [s], (0, 10].
        el_rad, el_rate_rad_s, el_accel_rad_s2 : float
            True boresight elevation [rad], rate [rad/s], acceleration [rad/s^2] at the end
            of the step (the plant's truth sample).

        Returns
        -------
        GreeReadingState
            The reading at the end of the step.  Bad input raises ValueError, state kept.
        """
        for name, v in (('dt_s', dt_s), ('el_rad', el_rad), ('el_rate_rad_s', el_rate_rad_s),
                        ('el_accel_rad_s2', el_accel_rad_s2)):
            if not math.isfinite(v):
                raise ValueError(f'{name} = {v!r}: must be finite')
        if not 0.0 < dt_s <= 10.0:
            raise ValueError(f'dt_s = {dt_s!r}: valid range (0, 10] s')
        if not self._initialised:
            self.reset(el_rad, el_rate_rad_s, el_accel_rad_s2, self.time_s)
            return self._reading
        n_sub = max(1, int(math.ceil(dt_s / self.h - 1e-9)))
        h = dt_s / n_sub
        e0, r0, a0 = self._in
        e1, r1, a1 = float(el_rad), float(el_rate_rad_s), float(el_accel_rad_s2)
        off = self.p.encoder.mount_offset_rad
        noise = self.noise.draw(n_sub, h)
        b = self.drift.advance(dt_s)
        y = self.y
        t0 = self.time_s
        u_sum = 0.0
        n_sat = 0
        tau_m = 0.0
        rhs = self._fast_rhs
        half = 0.5 * h
        # inputs at every RK4 stage time (sub-step starts, midpoints, ends), vectorised:
        # Hermite elevation + jitter + mount offset, and the vibration multisine
        tau = np.arange(2 * n_sub + 1) / (2.0 * n_sub)
        t_st = t0 + tau * dt_s
        e, r, a = self._elevation_at(tau, dt_s, e0, r0, a0, e1, r1, a1)
        jit = self.jitter
        if jit.a != 0.0:
            ph = jit.w * t_st
            e = e + jit.a * np.sin(ph)
            r = r + jit.a * jit.w * np.cos(ph)
            a = a - jit.a * jit.w ** 2 * np.sin(ph)
        vib = self.vibration.at_many(t_st)
        stage = list(zip((e + off).tolist(), r.tolist(), a.tolist(), vib[:, 0].tolist(),
                         vib[:, 1].tolist()))
        noise = noise.tolist()
        friction = self.friction
        tc, tauc = self.p.friction.t_c_n_m, self.p.friction.tau_c_rad
        d_beta = self._last_d_beta
        inp_a = stage[0]
        for k in range(n_sub):
            n, nd = noise[k]
            # friction held at its predicted mid-step value (Eq. 8 over half the previous
            # increment): second-order splitting instead of first-order
            t_f = friction.torque_n_m
            if d_beta != 0.0:
                sc = tc if d_beta > 0.0 else -tc
                t_f = sc + (t_f - sc) * math.exp(-0.5 * abs(d_beta) / tauc)
            inp_m = stage[2 * k + 1]
            inp_b = stage[2 * k + 2]
            d1, sat, tau_m, u = rhs(y, *inp_a, t_f, n, nd, b)
            y2 = [yi + half * di for yi, di in zip(y, d1)]
            d2 = rhs(y2, *inp_m, t_f, n, nd, b)[0]
            y3 = [yi + half * di for yi, di in zip(y, d2)]
            d3 = rhs(y3, *inp_m, t_f, n, nd, b)[0]
            y4 = [yi + h * di for yi, di in zip(y, d3)]
            d4 = rhs(y4, *inp_b, t_f, n, nd, b)[0]
            h6 = h / 6.0
            y_new = [yi + h6 * (p1 + 2.0 * (p2 + p3) + p4)
                     for yi, p1, p2, p3, p4 in zip(y, d1, d2, d3, d4)]
            # bearing angle beta = case - shaft (Eq. 8-11: beta = eps when nulled)
            d_beta = (inp_b[0] - y_new[0]) - (inp_a[0] - y[0])
            friction.advance(d_beta)
            y = y_new
            inp_a = inp_b
            u_sum += u
            n_sat += sat
        self.y = y
        self._last_d_beta = d_beta
        self.time_s = t0 + dt_s
        self._in = (e1, r1, a1)
        if not all(math.isfinite(v) for v in y):
            raise FloatingPointError(f'GREE state diverged at t = {self.time_s} s: {y}')
        self._reading = self._make_reading(u_sum / n_sub, n_sat / n_sub, tau_m)
        return self._reading

    def _make_reading(self, null_error, sat_fraction, tau_m):
        """Build the reading at the present state.

        NULLED when the step's mean null error is within ``nulled_threshold_rad``, whatever
        the clipping: with the report's 500 Hz loop the accelerometer noise alone (0.32 mdeg
        rms) asks for about 0.8 N m rms (100 V rms at 24 ohm), so at a 28 V supply the drive
        clips most of the time on noise, yet the reading error stays near the noise level
        (test_gree_emulator.py).  Otherwise SATURATED if the drive was clipped for more than
        half of the step (the rotor cannot follow), else SLEWING.
        """
        e, _, _ = self._in
        je, _, _ = self.jitter.at(self.time_s)
        el_true = e + je
        beta = el_true + self.p.encoder.mount_offset_rad - self.y[0]
        shaft = quantise(beta, self.p.encoder.quantum_rad)
        if abs(null_error) <= self.p.controller.nulled_threshold_rad:
            status = GreeStatus.NULLED
        elif sat_fraction > 0.5:
            status = GreeStatus.SATURATED
        else:
            status = GreeStatus.SLEWING
        return GreeReadingState(
            time_s=self.time_s, status=status,
            elevation_rad=self.calibration.gree_to_boresight(shaft),
            shaft_angle_rad=shaft, null_error_rad=float(null_error),
            motor_torque_n_m=float(tau_m), el_true_rad=el_true,
            rotor_angle_rad=float(self.y[0]), saturated_fraction=float(sat_fraction))

    @property
    def reading(self):
        """The latest :class:`GreeReadingState` (None before the first step/reset)."""
        return self._reading
