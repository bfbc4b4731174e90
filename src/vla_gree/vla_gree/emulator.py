"""GREE emulator: nonlinear rotor/accelerometer dynamics under a PID null loop.

Two integrators (``GreeParams.integrator``); both use the same right-hand side
(:meth:`GreeEmulator._rhs`: Eq. 4-6, the PID of Eq. 10-12, the rebalance loop of
sensors.py) and the same Dahl friction (Eq. 8, advanced exactly over each bearing increment).

Why not the report's 10 ms RK4 (Sec. IV): the closed loop has poles at -w2 = -w3 =
-2 pi 500 = -3142 rad/s (Eq. 12; about -2630 +- 800j rad/s with the accelerometer lag) and
the accelerometer rebalance pair near -9900 +- 9900j rad/s (Table 2).  Fixed-step RK4 is
stable only where |R(lambda h)| <= 1, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, i.e. |lambda h|
< 2.785 on the negative real axis: at 10 ms |R| = 3.1e4 per step for the loop poles.

'exponential' (default): exact linear part, exponential quadrature of the rest.
  Split f(x, t) = A x + B u(t) + N(x, t) + g (clip(v) - v).  A is the closed loop linearised
  about the null (PID, current drive, Eq. 4 rotor and pendulum, rebalance loop; the Jacobian
  of the right-hand side itself, central differences); u = (y0'' of Eq. 5b, eps', n + b, n',
  bearing friction torque) enter through B; N = f - A x - B u is the remainder (the Eq. 4
  nonlinear terms minus their linearisation, x0'' times the state, the specific-force
  terms); v is the drive command and g its column.  Over an input-sample interval
  d = ``dt_sample_s`` (100 us) the linear part is propagated exactly, x_{k+1} = exp(A d) x_k
  + G0 u_k + G1 u_{k+1}, with u piecewise linear (Van Loan block exponential, computed once
  per d with scipy.linalg.expm), in the modal form of A (distinct closed-loop poles) so that a
  whole step is a few vectorised first-order recursions (scipy lfilter).  One step of
  ``dt_internal_s`` (20 ms, the node's output step) is a predictor-corrector: predictor with
  the friction torque and N held at their start values; then the Dahl torque on the predicted
  bearing angle at every sample (Eq. 8, exact) and N from the predicted state at the step
  ends, linear in between (second order, ETD2-like); corrector with both.  Noise: exact
  Gauss-Markov samples (sensors.py) at every sample, linear between (RK4 holds them).
  Stability: exp(A h) is stable for any h; what is explicit is the friction's dependence on
  the shaft angle (k = T_c/tau_c = 13.25 N m/rad, Eq. 9, through the predictor) and N.  The
  constructor computes the eigenvalues of the linearised step map (friction as the Eq. 9
  spring, as :meth:`_step_expo` applies it) and refuses a step with more eigenvalues outside
  the unit circle than the physics has growing modes; for the defaults the largest is
  exp(-w1 h) = 0.998744 at 20 ms (the PID integrator pole w1 = 2 pi 0.01 rad/s, exact).
  Clipping: a step is accepted only if the linear drive command stays within +-v_max at every
  sample (and the exact right-hand side reports no clipping at the step ends); else the step
  is redone in sub-steps of one sample, each exact in its mode: the closed loop, or the loop
  opened at the clip with the drive held at +-v_max and the integrator held while it would
  deepen the saturation (as :meth:`_rhs`).  When the command crosses the clip inside a
  sub-step (linear interpolation of v gives the fraction theta), the two modes are blended
  theta : (1 - theta): first order in the switching instant instead of a delay of up to a
  sub-step.  After a clipped call the next one goes to the sub-steps directly, until a call
  sees no clipping.  ``saturated_fraction`` is the share of clipped sub-step starts (as RK4).
  Measured (bench_gree.py, DOP853 rtol 1e-11 reference, jitter 0.01 rad @ 20 Hz + vibration,
  0.3 s): max error 3.87e-6 mdeg at steps of 1, 5 and 20 ms alike (the input sampling sets
  it; 200 us samples: 1.94e-5), against RK4 1.59e-5 (100 us) and 3.93e-6 (50 us).  Clipped
  (28 V, el 0.1 rad, 770 mdeg of error): within 0.55 % of RK4 at 25 us (RK4 at 100 us: 0.73 %).
  Default configuration (noise on: the 28 V drive clips on the noise 85 % of the time,
  switching about 2200 times a second): rotor-angle spread 0.405 mdeg against RK4's 0.400 to
  0.403 (3 seeds x 6 s).  Speed: see bench_gree.py; the clipped sub-steps dominate the default
  configuration (pure Python, about 3 to 6 us per 100 us sub-step).

'rk4' (the former integrator, kept for comparison): fixed RK4 step ``dt_internal_s`` (use
100 us: |lambda h| = 0.28 for the loop poles and 1.4 for the rebalance pair, |R| = 0.35 < 1),
CHECKED at construction: the eigenvalues of the right-hand side linearised about the null
(friction as the Eq. 9 spring), refusing a step with |R(lambda h)| > 1.  The Dahl friction is
held during the RK4 stages at its value predicted for mid-step (Eq. 8 over half the previous
increment: second-order splitting); its stiffness k on J1 is only 32 rad/s.  The noise
states are held over a sub-step; jitter and vibration are evaluated at every stage time.

Both: the elevation between two ``step`` calls is a cubic Hermite interpolation of the angle
and rate, the acceleration linear.
"""

import copy
from dataclasses import dataclass
import enum
import math

import numpy as np
from scipy.linalg import expm
from scipy.signal import lfilter

from vla_gree.controller import design_pid
from vla_gree.disturbances import Jitter, Vibration
from vla_gree.dynamics import accelerations, base_acceleration
from vla_gree.friction import DahlFriction
from vla_gree.motor import Motor
from vla_gree.params import GreeParams
from vla_gree.sensors import AccelNoise, BiasDrift, Calibration, quantise, rebalance_gains

_N_IN = 5             # exponential integrator inputs: y0'', eps', n + b, n', friction torque
_ONE = np.ones(1)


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


def _foh(a, b, dt):
    """Exact discretisation of x' = a x + b u over ``dt`` [s] with u linear in time.

    Returns (phi, g0, g1) with x(dt) = phi x(0) + g0 u(0) + g1 u(dt) (Van Loan's block
    exponential; first-order hold).
    """
    n, m = b.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = a * dt
    big[:n, n:n + m] = b * dt
    big[n:n + m, n + m:] = np.eye(m)
    e = expm(big)
    p0, p1 = e[:n, n:n + m], e[:n, n + m:]
    return e[:n, :n], p0 - p1, p1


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
        """Design the PID (Eq. 12), build the sensors and check the integrator's step."""
        self.p = params
        self.rng = np.random.default_rng(seed)
        m = params.mass
        self.motor = Motor(params.motor)
        self.gains = design_pid(params, back_emf=params.motor.drive == 'voltage')
        self.k_reb, self.c_reb = rebalance_gains(m, params.accel)
        self.h = params.dt_internal_s
        self.integrator = params.integrator
        noise_dt = self.h if self.integrator == 'rk4' else params.dt_sample_s
        self.noise = AccelNoise(params.accel, noise_dt, self.rng)
        self.drift = BiasDrift(params.accel, self.rng)
        self.vibration = Vibration(params.disturbance, self.rng)
        self.jitter = Jitter(params.disturbance)
        self.calibration = Calibration(params.encoder)
        self.friction = DahlFriction(params.friction)
        self.eigenvalues = self._linear_eigenvalues()
        self._fast_rhs = self._make_fast_rhs()
        self.max_rk4_amplification = None
        self.step_map_eigenvalues = None
        if self.integrator == 'rk4':
            self._check_rk4()
        else:
            self._init_expo()
        self.time_s = 0.0
        self._initialised = False
        self.y = [0.0] * 6
        self._last_d_beta = 0.0
        self._in = (0.0, 0.0, 0.0)
        self._reading = None

    def _check_rk4(self):
        """Refuse an RK4 step with |R(lambda h)| > 1 for a decaying closed-loop mode."""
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

    def _init_expo(self):
        """Linearise, diagonalise the closed loop and check the linearised step map."""
        p = self.p
        self._nx = 5 if p.motor.drive == 'current' else 6     # the current is algebraic
        self._v_max = p.motor.v_max_v
        self._lin = self._linearise()
        lam, vec = np.linalg.eig(self._lin['a'])
        cond = np.linalg.cond(vec)
        if not cond < 1e10:
            raise ValueError(f'closed loop (nearly) defective, eigenvector condition {cond:.3g}: '
                             "the exponential integrator needs distinct poles; use "
                             "integrator = 'rk4'")
        rep = np.flatnonzero(lam.imag >= 0.0)
        weight = np.where(lam[rep].imag > 0.0, 2.0, 1.0)
        self._modes = (lam, vec, np.linalg.inv(vec), rep, weight)
        self._ops_cache, self._hermite_cache, self._node_cache = {}, {}, {}
        self._clipping = False
        mu = self._step_map_radius(self.h)
        self.step_map_eigenvalues = mu
        n_growing = sum(1 for lam in self.eigenvalues if lam.real > 0.0)
        if sum(1 for x in mu if abs(x) > 1.0 + 1e-9) > n_growing:
            raise ValueError(
                f'dt_internal_s = {self.h} s: the exponential step map has spectral radius '
                f'{max(abs(mu)):.6g} > 1 with the friction spring k = '
                f'{p.friction.k_n_m_rad:.4g} N m/rad applied explicitly; use a shorter step')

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

    # --- exponential integrator -------------------------------------------------------
    def _linearise(self):
        """Jacobians of the right-hand side at the null, all inputs zero (central differences).

        Inputs (columns of U, see :meth:`_step_expo`): y0'' [m/s^2] (Eq. 5b), eps' [rad/s]
        (back-emf), n + b [rad], n' [rad/s], bearing friction torque [N m].  Returns the
        closed-loop A, B, the drive command v [V] rows (Cv, Dv), the sensed tilt rows (Cu, Du)
        and the drive column g (state rate per volt of clipped drive).
        """
        p = self.p
        nx = self._nx
        rhs = self._fast_rhs
        current = p.motor.drive == 'current'
        mo = p.motor

        def ev(z):
            x, u = z[:nx], z[nx:]
            y = list(x) + [0.0] * (6 - nx)
            d, _, tau_m, sensed = rhs(y, 0.0, u[1], 0.0, 0.0, u[0], u[4], u[2], u[3], 0.0)
            # the drive command before clipping: v = r tau / k_t (current amplifier), or
            # from Eq. 6, v = l di/dt + r i + k_v (w1 - eps') (voltage drive)
            if current:
                v = tau_m * mo.r_ohm / mo.k_t_n_m_a
            else:
                v = mo.l_h * d[5] + mo.r_ohm * y[5] + mo.k_v_v_s_rad * (y[1] - u[1])
            return np.array(list(d[:nx]) + [v, sensed])

        nz = nx + _N_IN
        jac = np.empty((nx + 2, nz))
        for j in range(nz):
            step = np.zeros(nz)
            step[j] = 1e-7
            jac[:, j] = (ev(step) - ev(-step)) / 2e-7
        a, b = jac[:nx, :nx], jac[:nx, nx:]
        if current:
            g = b[:, 4] * mo.k_t_n_m_a / mo.r_ohm     # the torque enters where friction does
        else:
            g = np.zeros(nx)
            g[5] = 1.0 / mo.l_h
        return dict(a=a, b=b, cv=jac[nx, :nx], dv=jac[nx, nx:], cu=jac[nx + 1, :nx],
                    du=jac[nx + 1, nx:], g=g)

    def _expo_ops(self, dlt):
        """Per input-sample interval ``dlt`` [s]: exact discretisations, cached.

        Closed loop (drive unclipped): modal form of exp(A t) and the first-order-hold
        input matrices of [B | I] (inputs, then the nonlinear remainder N).  Clipped drive:
        exp(A_o dlt) of the loop opened at the clip (A_o = A - g Cv), with the clipped drive
        as one more input.
        """
        key = round(dlt, 15)
        ops = self._ops_cache.get(key)
        if ops is not None:
            return ops
        lin = self._lin
        nx = self._nx
        a, b, g = lin['a'], lin['b'], lin['g']
        b_full = np.hstack([b, np.eye(nx)])
        phi_c, g0c, g1c = _foh(a, b_full, dlt)
        a_o = a - np.outer(g, lin['cv'])
        b_o = np.hstack([b - np.outer(g, lin['dv']), np.eye(nx), g[:, None]])
        phi_o, g0o, g1o = _foh(a_o, b_o, dlt)
        lam, vec, vinv, rep, weight = self._modes
        ops = dict(
            dlt=dlt, mu=np.exp(lam[rep] * dlt), vinv=vinv[rep], vw=vec[:, rep] * weight,
            g0m=vinv[rep] @ g0c, g1m=vinv[rep] @ g1c,
            phi_c=phi_c, g0c=np.delete(g0c, 4, axis=1), g1c=np.delete(g1c, 4, axis=1),
            fc=g0c[:, 4] + g1c[:, 4],
            phi_o=phi_o, g0o=np.delete(g0o[:, :-1], 4, axis=1),
            g1o=np.delete(g1o[:, :-1], 4, axis=1),
            fo=g0o[:, 4] + g1o[:, 4], gs=g0o[:, -1] + g1o[:, -1])
        if len(self._ops_cache) > 32:
            self._ops_cache.clear()
        self._ops_cache[key] = ops
        return ops

    def _cl_pass(self, ops, x0, u):
        """Closed-loop trajectory at the input samples: x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}.

        Exact for the linear part and a piecewise-linear input; evaluated per mode as a
        first-order recursion (scipy lfilter), conjugate modes folded.
        """
        e = u[:-1] @ ops['g0m'].T + u[1:] @ ops['g1m'].T
        q0 = ops['vinv'] @ x0
        col = np.empty(u.shape[0], dtype=complex)
        q = np.empty((u.shape[0], q0.size), dtype=complex)
        for i, mu in enumerate(ops['mu']):
            col[0] = q0[i]
            col[1:] = e[:, i]
            q[:, i] = lfilter(_ONE, [1.0, -mu], col)
        return (q @ ops['vw'].T).real

    def _remainder(self, x, f, sat, u_row):
        """Nonlinear remainder N = f - A x - B u - g (clip(v_lin) - v_lin) at one sample.

        ``f`` is the exact right-hand side (Eq. 4-6, the clipped drive, conditional
        integration) there; the last term keeps the drive clipping out of N (it is handled
        by the clipped sub-steps), so N holds the Eq. 4 nonlinear terms minus their
        linearisation (and the specific-force terms in that mode).
        """
        lin = self._lin
        v = lin['cv'] @ x + lin['dv'] @ u_row
        vmax = self._v_max
        r = np.asarray(f[:self._nx]) - lin['a'] @ x - lin['b'] @ u_row
        if v > vmax or v < -vmax:
            r -= lin['g'] * ((vmax if v > 0.0 else -vmax) - v)
        if sat:
            r[4] = 0.0          # the clipped sub-steps apply the conditional integration
        return r, v

    def _step_map_radius(self, h):
        """Spectral radius of one linearised exponential step (friction as the Eq. 9 spring).

        The map x0 -> x(h) as :meth:`_step_expo` computes it at the null with no input: the
        predictor with the friction torque held, the Dahl torque re-evaluated on the
        predicted shaft angle (linearised: -k theta1), the corrector with it.  The exact
        linear part alone would give max |exp(lambda h)| < 1 for every h.
        """
        nx = self._nx
        m = max(1, int(math.ceil(h / self.p.dt_sample_s - 1e-9)))
        ops = self._expo_ops(h / m)
        k = self.p.friction.k_n_m_rad
        cols = []
        for j in range(nx):
            x0 = np.zeros(nx)
            x0[j] = 1.0
            u = np.zeros((m + 1, _N_IN + nx))
            u[:, 4] = -k * x0[0]
            x1 = self._cl_pass(ops, x0, u)
            u[:, 4] = -k * x1[:, 0]
            cols.append(self._cl_pass(ops, x0, u)[-1])
        mu = np.linalg.eigvals(np.array(cols).T)
        return mu

    def _inputs(self, m_tot, dt_s, e0, r0, a0, e1, r1, a1):
        """Inputs at the m_tot + 1 samples of [t, t + dt_s]: elevation, Eq. 5, noise, bias."""
        p = self.p
        basis = self._hermite_cache.get(m_tot)
        if basis is None:
            tau = np.arange(m_tot + 1) / m_tot
            t2, t3 = tau * tau, tau * tau * tau
            basis = (tau, np.array([2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + tau, -2 * t3 + 3 * t2,
                                    t3 - t2]),
                     np.array([6 * t2 - 6 * tau, 3 * t2 - 4 * tau + 1, -6 * t2 + 6 * tau,
                               3 * t2 - 2 * tau]))
            if len(self._hermite_cache) > 16:
                self._hermite_cache.clear()
            self._hermite_cache[m_tot] = basis
        tau, hb, hd = basis
        # cubic Hermite angle and rate, linear acceleration (as _elevation_at)
        e = np.array([e0, dt_s * r0, e1, dt_s * r1]) @ hb
        r = np.array([e0 / dt_s, r0, e1 / dt_s, r1]) @ hd
        a = a0 + (a1 - a0) * tau
        t = self.time_s + tau * dt_s
        jit = self.jitter
        if jit.a != 0.0:
            ph = jit.w * t
            s_ph = np.sin(ph)
            e = e + jit.a * s_ph
            r = r + jit.a * jit.w * np.cos(ph)
            a = a - jit.a * jit.w ** 2 * s_ph
        e = e + p.encoder.mount_offset_rad
        if self.vibration.active:
            # the multisine (<= 30 Hz by default) on a grid of <= 1 ms, linear in between
            n_c = max(1, int(math.ceil(dt_s / 1e-3 - 1e-9)))
            t_c = self.time_s + np.arange(n_c + 1) * (dt_s / n_c)
            vib_c = self.vibration.at_many(t_c)
            vx = np.interp(t, t_c, vib_c[:, 0])
            vy = np.interp(t, t_c, vib_c[:, 1])
        else:
            vx = vy = np.zeros(m_tot + 1)
        x0dd, y0dd = base_acceleration(vx, vy, e, r, a, p.mass.l0_m)
        noise = np.empty((m_tot + 1, 2))
        noise[:m_tot] = self.noise.draw(m_tot, dt_s / m_tot)
        noise[m_tot] = self.noise.x
        b = self.drift.advance(dt_s)
        u = np.zeros((m_tot + 1, _N_IN + self._nx))
        u[:, 0] = y0dd
        u[:, 1] = r
        u[:, 2] = noise[:, 0] + b
        u[:, 3] = noise[:, 1]
        u[:, 4] = self.friction.torque_n_m
        stage = (e, r, a, vx, vy, noise, b)
        return u, stage

    def _exact_at(self, k, x, u, stage, t_f):
        """The right-hand side (Eq. 4-6) at sample ``k``: (f, sat, tau_m, sensed tilt)."""
        e, r, a, vx, vy, noise, b = stage
        y = x.tolist() + [0.0] * (6 - self._nx)
        return self._fast_rhs(y, float(e[k]), float(r[k]), float(a[k]), float(vx[k]),
                              float(vy[k]), t_f, float(noise[k, 0]), float(noise[k, 1]), b)

    def _step_expo(self, dt_s, e1, r1, a1):
        """Advance by ``dt_s`` with the exponential integrator (module docstring)."""
        p = self.p
        lin = self._lin
        nx = self._nx
        e0, r0, a0 = self._in
        n_h = max(1, int(math.ceil(dt_s / self.h - 1e-9)))
        m_s = max(1, int(math.ceil(dt_s / n_h / p.dt_sample_s - 1e-9)))
        m_tot = n_h * m_s
        ops = self._expo_ops(dt_s / m_tot)
        u, stage = self._inputs(m_tot, dt_s, e0, r0, a0, e1, r1, a1)
        x0 = np.array(self.y[:nx])
        t_f0 = self.friction.torque_n_m
        f0, sat0, tau0, sensed0 = self._exact_at(0, x0, u[0], stage, t_f0)
        n0, v0 = self._remainder(x0, f0, sat0, u[0, :_N_IN])
        u_res0 = sensed0 - lin['cu'] @ x0 - lin['du'] @ u[0, :_N_IN]
        if not self._clipping and not sat0:
            out = self._unclipped(ops, x0, u, stage, n0, u_res0, n_h, m_s)
            if out is not None:
                return out
        return self._clipped(ops, x0, u, stage, n0, u_res0)

    def _unclipped(self, ops, x0, u, stage, n0, u_res0, n_h, m_s):
        """Exponential steps while the drive does not clip; None if it clips somewhere.

        Predictor: the friction torque and N held at their start values; Dahl friction
        (Eq. 8, exact per sample) on the predicted bearing angle; N at every step node from
        the predicted state (Eq. 4 via the right-hand side), linear in between (ETD2-like);
        corrector with both.
        """
        lin = self._lin
        nx = self._nx
        m_tot = n_h * m_s
        u[:, _N_IN:] = n0
        x1 = self._cl_pass(ops, x0, u)
        beta = stage[0] - x1[:, 0]
        u[:, 4] = copy.copy(self.friction).advance_many(np.diff(beta))
        nodes = np.empty((n_h + 1, nx))
        u_res = np.empty(n_h + 1)
        nodes[0] = n0
        u_res[0] = u_res0
        for i in range(1, n_h + 1):
            k = i * m_s
            f, sat, _, sensed = self._exact_at(k, x1[k], u[k], stage, float(u[k, 4]))
            if sat:
                return None
            nodes[i] = self._remainder(x1[k], f, sat, u[k, :_N_IN])[0]
            u_res[i] = sensed - lin['cu'] @ x1[k] - lin['du'] @ u[k, :_N_IN]
        lo, frac = self._node_weights(n_h, m_s)
        u[:, _N_IN:] = nodes[lo] * (1.0 - frac[:, None]) + nodes[lo + 1] * frac[:, None]
        x2 = self._cl_pass(ops, x0, u)
        v = x2 @ lin['cv'] + u[:, :_N_IN] @ lin['dv']
        if np.max(np.abs(v)) > self._v_max:
            return None
        sensed = (x2 @ lin['cu'] + u[:, :_N_IN] @ lin['du']
                  + u_res[lo] * (1.0 - frac) + u_res[lo + 1] * frac)
        self.friction.advance_many(np.diff(stage[0] - x2[:, 0]))
        self._last_d_beta = float(beta[-1] - beta[-2]) if m_tot > 1 else 0.0
        if self._nx == 5:
            tau_end = v[-1] * self.p.motor.k_t_n_m_a / self.p.motor.r_ohm
        else:
            tau_end = x2[-1, 5] * self.p.motor.k_t_n_m_a
        return x2[-1], float(np.mean(sensed[:-1])), 0.0, float(tau_end)

    def _node_weights(self, n_h, m_s):
        """Index of the step node before each sample and the fraction of the step, cached."""
        key = (n_h, m_s)
        w = self._node_cache.get(key)
        if w is None:
            k = np.arange(n_h * m_s + 1)
            lo = np.minimum(k // m_s, n_h - 1)
            w = (lo, (k - lo * m_s) / m_s)
            if len(self._node_cache) > 16:
                self._node_cache.clear()
            self._node_cache[key] = w
        return w

    def _clipped(self, ops, x0, u, stage, n0, u_res0):
        """Sub-steps of one input sample while the drive clips (or may clip).

        Each sub-step is exact for the linear part in the mode found at its start: the
        closed loop when |v| <= v_max, else the loop opened at the clip with the drive
        held at +-v_max (and the integrator held while it would deepen the saturation,
        as in :meth:`_rhs`).  Inputs piecewise linear, N held at its start value, the
        friction torque held over a sub-step and advanced by Eq. 8 after it.
        """
        lin = self._lin
        nx = self._nx
        u[:, _N_IN:] = n0
        keep = [c for c in range(u.shape[1]) if c != 4]
        uk = u[:, keep]
        ec = (uk[:-1] @ ops['g0c'].T + uk[1:] @ ops['g1c'].T).tolist()
        eo = (uk[:-1] @ ops['g0o'].T + uk[1:] @ ops['g1o'].T).tolist()
        dv = (u[:, :_N_IN] @ lin['dv']).tolist()
        du = (u[:, :_N_IN] @ lin['du'] + u_res0).tolist()
        eb = stage[0].tolist()
        run = self._loop5 if nx == 5 else self._loop_any
        y, t_f, u_sum, n_sat, tau_m, d_beta = run(ops, x0.tolist(), ec, eo, dv, du, eb,
                                                  self.friction.torque_n_m)
        self.friction.torque_n_m = t_f
        self._last_d_beta = d_beta
        m_tot = len(ec)
        self._clipping = n_sat > 0
        return np.array(y), u_sum / m_tot, n_sat / m_tot, tau_m

    def _loop5(self, ops, x, ec, eo, dv, du, eb, t_f):
        """The clipped sub-step loop for the five states of the current drive, unrolled.

        The mode of a sub-step is the one at its start; when the command v crosses the
        clip level inside it (linear interpolation of v between the ends gives the fraction
        theta), the result is blended theta : (1 - theta) with the other mode's sub-step:
        first order in the switching instant instead of a delay of up to one sub-step.  The
        command and the sensed tilt read the pendulum and the integrator only (Eq. 10).
        """
        lin = self._lin
        (c00, c01, c02, c03, c04), (c10, c11, c12, c13, c14), (c20, c21, c22, c23, c24), \
            (c30, c31, c32, c33, c34), (c40, c41, c42, c43, c44) = ops['phi_c'].tolist()
        # the opened loop: the integrator acts on nothing (its column is zero)
        (o00, o01, o02, o03, _), (o10, o11, o12, o13, _), (o20, o21, o22, o23, _), \
            (o30, o31, o32, o33, _), (o40, o41, o42, o43, o44) = ops['phi_o'].tolist()
        fc0, fc1, fc2, fc3, fc4 = ops['fc'].tolist()
        fo0, fo1, fo2, fo3, fo4 = ops['fo'].tolist()
        gs0, gs1, gs2, gs3, gs4 = ops['gs'].tolist()
        v2, v3, v4 = lin['cv'][2:].tolist()
        w2 = float(lin['cu'][2])
        vmax = self._v_max
        kt_r = self.p.motor.k_t_n_m_a / self.p.motor.r_ohm
        tc, inv_tauc = self.p.friction.t_c_n_m, 1.0 / self.p.friction.tau_c_rad
        exp = math.exp

        def closed(k, x0, x1, x2, x3, x4, t_f):
            e0, e1, e2, e3, e4 = ec[k]
            return (c00 * x0 + c01 * x1 + c02 * x2 + c03 * x3 + c04 * x4 + fc0 * t_f + e0,
                    c10 * x0 + c11 * x1 + c12 * x2 + c13 * x3 + c14 * x4 + fc1 * t_f + e1,
                    c20 * x0 + c21 * x1 + c22 * x2 + c23 * x3 + c24 * x4 + fc2 * t_f + e2,
                    c30 * x0 + c31 * x1 + c32 * x2 + c33 * x3 + c34 * x4 + fc3 * t_f + e3,
                    c40 * x0 + c41 * x1 + c42 * x2 + c43 * x3 + c44 * x4 + fc4 * t_f + e4)

        def opened(k, x0, x1, x2, x3, x4, t_f, s, integrate):
            e0, e1, e2, e3, e4 = eo[k]
            if integrate:
                x4 = (o40 * x0 + o41 * x1 + o42 * x2 + o43 * x3 + o44 * x4 + fo4 * t_f
                      + gs4 * s + e4)
            return (o00 * x0 + o01 * x1 + o02 * x2 + o03 * x3 + fo0 * t_f + gs0 * s + e0,
                    o10 * x0 + o11 * x1 + o12 * x2 + o13 * x3 + fo1 * t_f + gs1 * s + e1,
                    o20 * x0 + o21 * x1 + o22 * x2 + o23 * x3 + fo2 * t_f + gs2 * s + e2,
                    o30 * x0 + o31 * x1 + o32 * x2 + o33 * x3 + fo3 * t_f + gs3 * s + e3, x4)

        x0, x1, x2, x3, x4 = x
        u_sum = 0.0
        n_sat = 0
        tau_m = 0.0
        d_beta = self._last_d_beta
        v = v2 * x2 + v3 * x3 + v4 * x4 + dv[0]
        for k in range(len(ec)):
            sensed = w2 * x2 + du[k]
            # friction held at its predicted mid-step value (as the RK4 path)
            t_m = t_f
            if d_beta != 0.0:
                sc = tc if d_beta > 0.0 else -tc
                t_m = sc + (t_f - sc) * exp(-0.5 * abs(d_beta) * inv_tauc)
            if -vmax <= v <= vmax:
                e0, e1, e2, e3, e4 = ec[k]
                y0 = c00 * x0 + c01 * x1 + c02 * x2 + c03 * x3 + c04 * x4 + fc0 * t_m + e0
                y1 = c10 * x0 + c11 * x1 + c12 * x2 + c13 * x3 + c14 * x4 + fc1 * t_m + e1
                y2 = c20 * x0 + c21 * x1 + c22 * x2 + c23 * x3 + c24 * x4 + fc2 * t_m + e2
                y3 = c30 * x0 + c31 * x1 + c32 * x2 + c33 * x3 + c34 * x4 + fc3 * t_m + e3
                y4 = c40 * x0 + c41 * x1 + c42 * x2 + c43 * x3 + c44 * x4 + fc4 * t_m + e4
                v_end = v2 * y2 + v3 * y3 + v4 * y4 + dv[k + 1]
                if v_end > vmax or v_end < -vmax:      # clips inside the sub-step
                    s = vmax if v_end > 0.0 else -vmax
                    th = (s - v) / (v_end - v)
                    z0, z1, z2, z3, z4 = opened(k, x0, x1, x2, x3, x4, t_m, s,
                                                v_end * sensed >= 0.0)
                    y0 += (1.0 - th) * (z0 - y0)
                    y1 += (1.0 - th) * (z1 - y1)
                    y2 += (1.0 - th) * (z2 - y2)
                    y3 += (1.0 - th) * (z3 - y3)
                    y4 += (1.0 - th) * (z4 - y4)
                    v_end = v2 * y2 + v3 * y3 + v4 * y4 + dv[k + 1]
                tau_m = kt_r * v
            else:
                s = vmax if v > 0.0 else -vmax
                e0, e1, e2, e3, e4 = eo[k]
                y0 = o00 * x0 + o01 * x1 + o02 * x2 + o03 * x3 + fo0 * t_m + gs0 * s + e0
                y1 = o10 * x0 + o11 * x1 + o12 * x2 + o13 * x3 + fo1 * t_m + gs1 * s + e1
                y2 = o20 * x0 + o21 * x1 + o22 * x2 + o23 * x3 + fo2 * t_m + gs2 * s + e2
                y3 = o30 * x0 + o31 * x1 + o32 * x2 + o33 * x3 + fo3 * t_m + gs3 * s + e3
                if v * sensed >= 0.0:    # conditional integration (as _rhs)
                    y4 = (o40 * x0 + o41 * x1 + o42 * x2 + o43 * x3 + o44 * x4 + fo4 * t_m
                          + gs4 * s + e4)
                else:
                    y4 = x4
                v_end = v2 * y2 + v3 * y3 + v4 * y4 + dv[k + 1]
                n_sat += 1
                if -vmax <= v_end <= vmax or v_end * v < 0.0:   # leaves the clip inside it
                    th = (s - v) / (v_end - v)
                    z0, z1, z2, z3, z4 = closed(k, x0, x1, x2, x3, x4, t_m)
                    if v_end * v < 0.0:        # and clips on the other side: three parts
                        th2 = (-s - v) / (v_end - v)
                        q0, q1, q2, q3, q4 = opened(k, x0, x1, x2, x3, x4, t_m, -s,
                                                    -s * sensed >= 0.0)
                        z0 += (1.0 - th2) / (1.0 - th) * (q0 - z0)
                        z1 += (1.0 - th2) / (1.0 - th) * (q1 - z1)
                        z2 += (1.0 - th2) / (1.0 - th) * (q2 - z2)
                        z3 += (1.0 - th2) / (1.0 - th) * (q3 - z3)
                        z4 += (1.0 - th2) / (1.0 - th) * (q4 - z4)
                    y0 += (1.0 - th) * (z0 - y0)
                    y1 += (1.0 - th) * (z1 - y1)
                    y2 += (1.0 - th) * (z2 - y2)
                    y3 += (1.0 - th) * (z3 - y3)
                    y4 += (1.0 - th) * (z4 - y4)
                    v_end = v2 * y2 + v3 * y3 + v4 * y4 + dv[k + 1]
                tau_m = kt_r * s
            u_sum += sensed
            # bearing angle beta = case - shaft (Eq. 8-11), Dahl exact over the increment
            d_beta = (eb[k + 1] - eb[k]) - (y0 - x0)
            if d_beta != 0.0:
                sc = tc if d_beta > 0.0 else -tc
                t_f = sc + (t_f - sc) * exp(-abs(d_beta) * inv_tauc)
            x0, x1, x2, x3, x4 = y0, y1, y2, y3, y4
            v = v_end
        return [x0, x1, x2, x3, x4], t_f, u_sum, n_sat, tau_m, d_beta

    def _loop_any(self, ops, x, ec, eo, dv, du, eb, t_f):
        """The clipped sub-step loop for any state size (voltage drive), with numpy.

        Mode taken at each sub-step's start (no blending at the crossing), friction held at
        its start value: the voltage drive is unstable with the Eq. 12 gains anyway.
        """
        lin = self._lin
        x = np.array(x)
        ec, eo = np.array(ec), np.array(eo)
        vmax = self._v_max
        k_t = self.p.motor.k_t_n_m_a
        fr = DahlFriction(self.p.friction)
        fr.torque_n_m = t_f
        u_sum, n_sat, d_beta = 0.0, 0, 0.0
        for k in range(ec.shape[0]):
            v = float(lin['cv'] @ x) + dv[k]
            sensed = float(lin['cu'] @ x) + du[k]
            t_f = fr.torque_n_m
            if -vmax <= v <= vmax:
                y = ops['phi_c'] @ x + ops['fc'] * t_f + ec[k]
            else:
                s = vmax if v > 0.0 else -vmax
                y = ops['phi_o'] @ x + ops['fo'] * t_f + ops['gs'] * s + eo[k]
                if v * sensed < 0.0:
                    y[4] = x[4]
                n_sat += 1
            u_sum += sensed
            d_beta = (eb[k + 1] - eb[k]) - (y[0] - x[0])
            fr.advance(d_beta)
            x = y
        return x.tolist(), fr.torque_n_m, u_sum, n_sat, float(k_t * x[5]), d_beta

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
        self._clipping = False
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
        e1, r1, a1 = float(el_rad), float(el_rate_rad_s), float(el_accel_rad_s2)
        if self.integrator == 'rk4':
            y, null_error, sat_fraction, tau_m = self._step_rk4(dt_s, e1, r1, a1)
        else:
            y, null_error, sat_fraction, tau_m = self._step_expo(dt_s, e1, r1, a1)
            y = y.tolist() + [0.0] * (6 - self._nx)
        self.y = y
        self.time_s += dt_s
        self._in = (e1, r1, a1)
        if not all(math.isfinite(v) for v in y):
            raise FloatingPointError(f'GREE state diverged at t = {self.time_s} s: {y}')
        self._reading = self._make_reading(null_error, sat_fraction, tau_m)
        return self._reading

    def _step_rk4(self, dt_s, e1, r1, a1):
        """Fixed-step RK4 over ``dt_s`` (the former integrator; module docstring)."""
        n_sub = max(1, int(math.ceil(dt_s / self.h - 1e-9)))
        h = dt_s / n_sub
        e0, r0, a0 = self._in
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
        self._last_d_beta = d_beta
        return y, u_sum / n_sub, n_sat / n_sub, tau_m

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
