"""GREE emulator: nonlinear rotor/accelerometer dynamics under a PID null loop.

Two integrators (``GreeParams.integrator``); both use the same right-hand side
(``kernels.rhs``: Eq. 4-6, the PID of Eq. 10-12, the rebalance loop of sensors.py; its
readable form on dynamics.py is :meth:`GreeEmulator._rhs`, the tests' reference) and the same
Dahl friction (Eq. 8, advanced exactly over each bearing increment).

Implementation: all per-sample work of a ``step`` call (inputs, noise recursion, sub-steps,
friction) is one compiled kernel per integrator (kernels.py, numba, cached in
``__pycache__``); Python draws the random numbers, advances the bias drift, looks up the
cached discretisations and builds the reading.  The constructor runs the kernel once on
scratch arguments, so the compile (about 15 s the first time on this 2-core machine) or the
cache load (about 0.1 s, plus about 1 s of numba import and start-up) is paid there.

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
  per d with scipy.linalg.expm), a plain recursion per sample in the kernel.  One step of
  ``dt_internal_s`` (20 ms, the node's output step) is a predictor-corrector: predictor with
  the friction torque and N held at their start values; then the Dahl torque on the predicted
  bearing angle at every sample (Eq. 8, exact) and N from the predicted state at the step
  ends, linear in between (second order, ETD2-like); corrector with both.  Noise: exact
  Gauss-Markov samples (sensors.py) at every sample, linear between (RK4 holds them); the
  vibration multisine on a grid of <= 1 ms, linear between (<= 30 Hz by default).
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
  0.403 (3 seeds x 6 s).  Speed (bench_gree.py, process CPU time, 20 ms calls, 2-core shared
  machine): 110 to 190 emulated s per CPU s in the default configuration (100 to 180 us per
  call, with the machine's other load; the former pure-Python sub-steps: 6 to 10), about 150
  unclipped; calls of 1 ms make about 20 (a fixed 40 to 50 us per call: Python and the
  kernel's dispatch).

'rk4' (the former integrator, kept for comparison): fixed RK4 step ``dt_internal_s`` (use
100 us: |lambda h| = 0.28 for the loop poles and 1.4 for the rebalance pair, |R| = 0.35 < 1),
CHECKED at construction: the eigenvalues of the right-hand side linearised about the null
(friction as the Eq. 9 spring), refusing a step with |R(lambda h)| > 1.  The Dahl friction is
held during the RK4 stages at its value predicted for mid-step (Eq. 8 over half the previous
increment: second-order splitting); its stiffness k on J1 is only 32 rad/s.  The noise
states are held over a sub-step; jitter and vibration are evaluated at every stage time.
Compiled as well (kernels.rk4_step, same right-hand side), so the two compare as algorithms.

Both: the elevation between two ``step`` calls is a cubic Hermite interpolation of the angle
and rate, the acceleration linear.
"""

from dataclasses import dataclass
import enum
import functools
import math

import numpy as np
from scipy.linalg import expm

from vla_gree import kernels
from vla_gree.controller import design_pid
from vla_gree.disturbances import Jitter, Vibration
from vla_gree.dynamics import accelerations, base_acceleration
from vla_gree.friction import DahlFriction
from vla_gree.motor import Motor
from vla_gree.params import GreeParams
from vla_gree.sensors import AccelNoise, BiasDrift, Calibration, quantise, rebalance_gains

_N_IN = kernels.N_IN  # exponential integrator inputs: y0'', eps', n + b, n', friction torque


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
        self.motor = Motor(params.motor)
        self.gains = design_pid(params, back_emf=params.motor.drive == 'voltage')
        self.k_reb, self.c_reb = rebalance_gains(params.mass, params.accel)
        self._mc = kernels.model_constants(params, self.gains, self.k_reb, self.c_reb)
        self.h = params.dt_internal_s
        self.integrator = params.integrator
        noise_dt = self.h if self.integrator == 'rk4' else params.dt_sample_s
        self.noise = AccelNoise(params.accel, noise_dt, self.rng)
        self.drift = BiasDrift(params.accel, self.rng)
        self.vibration = Vibration(params.disturbance, self.rng)
        self.jitter = Jitter(params.disturbance)
        self.calibration = Calibration(params.encoder)
        self.friction = DahlFriction(params.friction)
        vib = self.vibration
        # the kernels' constant arguments: jitter, mount offset, vibration, model constants
        self._kernel_args = (
            float(self.jitter.a), float(self.jitter.w), float(params.encoder.mount_offset_rad),
            bool(vib.active), vib.omega_rad_s, vib.phase_rad, vib.amp_m_s2, self._mc)
        self.eigenvalues = self._linear_eigenvalues()
        self.max_rk4_amplification = None
        self.step_map_eigenvalues = None
        if self.integrator == 'rk4':
            self._check_rk4()
        else:
            self._init_expo()
        self._compile_kernels()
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
        """Linearise the closed loop and check the linearised step map."""
        p = self.p
        self._nx = 5 if p.motor.drive == 'current' else 6     # the current is algebraic
        lin = self._linearise()
        self._lin = lin
        self._lin_args = tuple(np.ascontiguousarray(lin[k], dtype=float)
                               for k in ('a', 'b', 'cv', 'dv', 'cu', 'du', 'g'))
        self._ops_for = functools.lru_cache(maxsize=256)(self._compute_ops)
        self._plan_for = functools.lru_cache(maxsize=256)(self._compute_plan)
        self._clipping = False
        mu = self._step_map_radius(self.h)
        self.step_map_eigenvalues = mu
        n_growing = sum(1 for lam in self.eigenvalues if lam.real > 0.0)
        if sum(1 for x in mu if abs(x) > 1.0 + 1e-9) > n_growing:
            raise ValueError(
                f'dt_internal_s = {self.h} s: the exponential step map has spectral radius '
                f'{max(abs(mu)):.6g} > 1 with the friction spring k = '
                f'{p.friction.k_n_m_rad:.4g} N m/rad applied explicitly; use a shorter step')

    def _compile_kernels(self):
        """Run the step kernel once on scratch arguments, as :meth:`step` will call it.

        The first call compiles it (about 15 s) or loads it from numba's cache (about 0.1 s,
        plus numba's own start-up): paid here at construction, not in the first ``step``
        (a node's first truth sample).  No state of the emulator is touched.
        """
        self.jitter.at(0.0)
        one = np.zeros((1, 2))
        zero = 0.0
        if self.integrator == 'rk4':
            phi, chol_q = self.noise._discrete(self.h)
            kernels.gauss_markov(phi, chol_q, np.zeros(2), one, np.zeros((2, 2)))
            kernels.rk4_step(np.zeros(6), self.h, zero, zero, zero, zero, zero, zero, zero,
                             one, zero, zero, zero, *self._kernel_args)
            return
        dlt = self.p.dt_sample_s
        phi, chol_q = self.noise._discrete(dlt)
        kernels.expo_step(np.zeros(self._nx), dlt, zero, zero, zero, zero, zero, zero, zero,
                          phi, chol_q, np.zeros(2), one, zero, zero, zero, False, 1, 1,
                          *self._kernel_args, *self._lin_args, *self._expo_ops(dlt))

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

    def _fast_rhs(self, y, eps, epsd, epsdd, vx, vy, t_f, n, nd, b):
        """The right-hand side the integrators run (kernels.rhs), in the form of :meth:`_rhs`.

        ``test_fast_rhs_equals_reference`` keeps it equal to :meth:`_rhs` and Eq. 4.
        """
        out = kernels.rhs(*(float(v) for v in y[:6]), float(eps), float(epsd), float(epsdd),
                          float(vx), float(vy), float(t_f), float(n), float(nd), float(b),
                          self._mc)
        return out[:6], out[6], out[7], out[8]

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

        Closed loop (drive unclipped): exp(A dlt) and the first-order-hold input matrices of
        [B | I] (inputs, then the nonlinear remainder N).  Clipped drive: exp(A_o dlt) of the
        loop opened at the clip (A_o = A - g Cv), with the clipped drive as one more input.
        Returns (Phi_c, G0c, G1c, Phi_o, G0o, G1o) (kernels.expo_step).
        """
        return self._ops_for(round(dlt, 15))

    def _compute_ops(self, dlt):
        lin = self._lin
        nx = self._nx
        a, b, g = lin['a'], lin['b'], lin['g']
        phi_c, g0c, g1c = _foh(a, np.hstack([b, np.eye(nx)]), dlt)
        a_o = a - np.outer(g, lin['cv'])
        b_o = np.hstack([b - np.outer(g, lin['dv']), np.eye(nx), g[:, None]])
        phi_o, g0o, g1o = _foh(a_o, b_o, dlt)
        return tuple(np.ascontiguousarray(m) for m in (phi_c, g0c, g1c, phi_o, g0o, g1o))

    def _step_map_radius(self, h):
        """Spectral radius of one linearised exponential step (friction as the Eq. 9 spring).

        The map x0 -> x(h) as :meth:`_step_expo` computes it at the null with no input: the
        predictor with the friction torque held, the Dahl torque re-evaluated on the
        predicted shaft angle (linearised: -k theta1), the corrector with it.  The exact
        linear part alone would give max |exp(lambda h)| < 1 for every h.
        """
        nx = self._nx
        m = max(1, int(math.ceil(h / self.p.dt_sample_s - 1e-9)))
        phi_c, g0c, g1c = self._expo_ops(h / m)[:3]
        k = self.p.friction.k_n_m_rad
        cols = []
        xs = np.empty((m + 1, nx))
        for j in range(nx):
            x0 = np.zeros(nx)
            x0[j] = 1.0
            u = np.zeros((m + 1, _N_IN + nx))
            u[:, 4] = -k * x0[0]
            kernels.lin_pass(phi_c, g0c, g1c, x0, u, xs)
            u[:, 4] = -k * xs[:, 0]
            kernels.lin_pass(phi_c, g0c, g1c, x0, u, xs)
            cols.append(xs[-1].copy())
        return np.linalg.eigvals(np.array(cols).T)

    def _call_plan(self, dt_s):
        """Per call length ``dt_s`` [s]: steps, samples and the kernel's constant arguments.

        (n_h steps of m_s samples, the sample interval's noise (Phi, chol Q), and the tuple
        of constant kernel arguments), cached: the node calls with a few lengths (whole
        plant steps; a loaded machine spreads them), so the cache holds 256 (LRU) and never
        recomputes in a loop.
        """
        return self._plan_for(round(dt_s, 12))

    def _compute_plan(self, dt_s):
        n_h = max(1, int(math.ceil(dt_s / self.h - 1e-9)))
        m_s = max(1, int(math.ceil(dt_s / n_h / self.p.dt_sample_s - 1e-9)))
        dlt = dt_s / (n_h * m_s)
        phi, chol_q = self.noise._discrete(dlt)
        return (n_h, m_s, phi, chol_q,
                self._kernel_args + self._lin_args + self._expo_ops(dlt))

    def _step_expo(self, dt_s, e1, r1, a1):
        """Advance by ``dt_s`` with the exponential integrator (module docstring)."""
        e0, r0, a0 = self._in
        n_h, m_s, phi, chol_q, const = self._call_plan(dt_s)
        z = self.noise.normals(n_h * m_s)
        b = self.drift.advance(dt_s)
        x = np.array(self.y[:self._nx])
        t_f, d_beta, clipping, null_error, sat_fraction, tau_m = kernels.expo_step(
            x, dt_s, self.time_s, e0, r0, a0, e1, r1, a1, phi, chol_q, self.noise.x, z, b,
            self.friction.torque_n_m, self._last_d_beta, self._clipping, n_h, m_s, *const)
        self.friction.torque_n_m = t_f
        self._last_d_beta = d_beta
        self._clipping = clipping
        return x, null_error, sat_fraction, tau_m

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
        isfinite = math.isfinite
        if not (isfinite(dt_s) and isfinite(el_rad) and isfinite(el_rate_rad_s)
                and isfinite(el_accel_rad_s2)):
            for name, v in (('dt_s', dt_s), ('el_rad', el_rad),
                            ('el_rate_rad_s', el_rate_rad_s),
                            ('el_accel_rad_s2', el_accel_rad_s2)):
                if not isfinite(v):
                    raise ValueError(f'{name} = {v!r}: must be finite')
        if not 0.0 < dt_s <= 10.0:
            raise ValueError(f'dt_s = {dt_s!r}: valid range (0, 10] s')
        if not self._initialised:
            self.reset(el_rad, el_rate_rad_s, el_accel_rad_s2, self.time_s)
            return self._reading
        # plain floats: the kernels are compiled for float64 (an int would compile anew)
        dt_s = float(dt_s)
        e1, r1, a1 = float(el_rad), float(el_rate_rad_s), float(el_accel_rad_s2)
        if self.integrator == 'rk4':
            y, null_error, sat_fraction, tau_m = self._step_rk4(dt_s, e1, r1, a1)
        else:
            y, null_error, sat_fraction, tau_m = self._step_expo(dt_s, e1, r1, a1)
            y = y.tolist() + [0.0] * (6 - self._nx)
        self.y = y
        self.time_s += dt_s
        self._in = (e1, r1, a1)
        if not (isfinite(sum(y)) or all(isfinite(v) for v in y)):
            raise FloatingPointError(f'GREE state diverged at t = {self.time_s} s: {y}')
        self._reading = self._make_reading(null_error, sat_fraction, tau_m)
        return self._reading

    def _step_rk4(self, dt_s, e1, r1, a1):
        """Fixed-step RK4 over ``dt_s`` (the former integrator; module docstring)."""
        n_sub = max(1, int(math.ceil(dt_s / self.h - 1e-9)))
        e0, r0, a0 = self._in
        noise = self.noise.draw(n_sub, dt_s / n_sub)
        b = self.drift.advance(dt_s)
        y = np.array(self.y, dtype=float)
        t_f, d_beta, null_error, sat_fraction, tau_m = kernels.rk4_step(
            y, dt_s, self.time_s, e0, r0, a0, e1, r1, a1, noise, b, self.friction.torque_n_m,
            self._last_d_beta, *self._kernel_args)
        self.friction.torque_n_m = t_f
        self._last_d_beta = d_beta
        return y.tolist(), null_error, sat_fraction, tau_m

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
