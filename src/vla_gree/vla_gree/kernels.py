"""Compiled kernels of the GREE emulator (numba): the one implementation the emulator runs.

Everything the integrators of emulator.py evaluate per sample lives here, once: the
right-hand side (Eq. 4-6, the PID of Eq. 10-12, the rebalance loop of sensors.py), the
rotor-axis acceleration (Eq. 5), the Dahl friction map (Eq. 8), the elevation jitter and
vibration multisine, the cubic Hermite elevation, the shaped-noise recursion, and the two
step kernels (:func:`expo_step`, :func:`rk4_step`).  The Python classes (DahlFriction,
AccelNoise, Vibration, Jitter) call these same functions; the readable right-hand side on
dynamics.py (``GreeEmulator._rhs``) is kept as the tests' independent reference.

Plain float64 scalars and C-contiguous float64 arrays only; the scalar model constants are
one array (:func:`model_constants`, indices ``M_*``).  Compiled with
``numba.njit(cache=True)``: the machine code is kept in ``__pycache__`` beside this file (or
numba's user-wide cache directory); where neither is writable the kernels are compiled in
memory in each process (:func:`_jit`): each process then pays the compile (about 15 CPU s
on this 2-core machine, in the GreeEmulator constructor).  ``error_model='numpy'``: a
division by zero gives inf or nan (caught by ``GreeEmulator.step`` as a diverged state)
instead of raising inside a kernel.
"""

import math

import numba
import numpy as np

# indices of the model constants (model_constants)
M_J1, M_J2, M_CPL, M_KX, M_P2, M_G, M_L0 = 0, 1, 2, 3, 4, 5, 6
M_GB1, M_GB0, M_GBM, M_GRAVITY, M_CURRENT = 7, 8, 9, 10, 11
M_KT, M_R, M_LH, M_KV, M_I_MAX, M_V_MAX = 12, 13, 14, 15, 16, 17
M_KREB, M_CREB, M_TC, M_INV_TAUC = 18, 19, 20, 21
_N_MODEL = 22
N_IN = 5      # exponential integrator inputs: y0'', eps', n + b, n', friction torque
VIB_GRID_S = 1e-3   # the multisine (<= 30 Hz by default) is sampled at <= 1 ms, linear between


def _jit(func):
    """``numba.njit(cache=True)``, or without the cache where no cache directory is writable.

    numba raises at decoration when neither ``__pycache__`` beside the source nor its
    user-wide cache directory can be written (e.g. a read-only install and HOME): then
    compile in memory (each process pays the compile time at its first call).
    """
    try:
        return numba.njit(cache=True, error_model='numpy')(func)
    except RuntimeError:
        return numba.njit(cache=False, error_model='numpy')(func)


def model_constants(p, gains, k_reb, c_reb):
    """Scalar constants of the model as one float64 array (indices ``M_*``).

    ``p`` a GreeParams, ``gains`` its PidGains (controller.design_pid), ``k_reb``, ``c_reb``
    the rebalance stiffness [N m/rad] and damping [N m s/rad] (sensors.rebalance_gains).
    """
    m = p.mass
    sf = p.accel.sf_v_rad
    c = np.empty(_N_MODEL)
    c[M_J1], c[M_J2] = m.j1_kg_m2, m.j2_kg_m2
    c[M_CPL] = (m.l1_m + m.k1_m) * m.l2_m * m.m2_kg
    c[M_KX], c[M_P2], c[M_G], c[M_L0] = m.k_x_kg_m, m.l2_m * m.m2_kg, m.g_m_s2, m.l0_m
    c[M_GB1], c[M_GB0], c[M_GBM] = sf * gains.b1_s, sf * gains.b0, sf * gains.b_m1_per_s
    c[M_GRAVITY] = 1.0 if p.accel.mode == 'gravity' else 0.0
    c[M_CURRENT] = 1.0 if p.motor.drive == 'current' else 0.0
    mo = p.motor
    c[M_KT], c[M_R], c[M_LH], c[M_KV] = mo.k_t_n_m_a, mo.r_ohm, mo.l_h, mo.k_v_v_s_rad
    c[M_I_MAX], c[M_V_MAX] = mo.i_max_a, mo.v_max_v
    c[M_KREB], c[M_CREB] = k_reb, c_reb
    c[M_TC], c[M_INV_TAUC] = p.friction.t_c_n_m, 1.0 / p.friction.tau_c_rad
    return c


# --- physics ---------------------------------------------------------------------------
@_jit
def base_acceleration(vx, vy, eps, epsd, epsdd, l0):
    """Rotor-axis acceleration (x0'', y0'') [m/s^2] (Eq. 5; as dynamics.base_acceleration)."""
    se, ce = math.sin(eps), math.cos(eps)
    e2 = epsd * epsd
    return vx - l0 * (se * epsdd + ce * e2), vy - l0 * (ce * epsdd - se * e2)


@_jit
def rhs(th1, w1, th2, w2, z, i, eps, epsd, epsdd, vx, vy, t_f, n, nd, b, mc):
    """State derivative (6 values), drive clipped, motor torque [N m], sensed tilt [rad].

    State theta1, w1, theta2, w2, z (PID integrator), i (coil current, voltage drive);
    inputs elevation eps and its two derivatives, vibration (x0', y0') [m/s^2], bearing
    friction torque [N m], noise n [rad] and n' [rad/s], bias b [rad]; ``mc`` the model
    constants.  Eq. 4a-4b solved for the accelerations, Eq. 5 base acceleration, the PID on
    the accelerometer output with conditional integration while the drive clips.
    """
    x0dd, y0dd = base_acceleration(vx, vy, eps, epsd, epsdd, mc[M_L0])
    s1, c1, s2, c2 = math.sin(th1), math.cos(th1), math.sin(th2), math.cos(th2)
    g = mc[M_G]
    if mc[M_GRAVITY] != 0.0:
        u = s2 + n + b
        ud = c2 * w2 + nd
    else:
        u = (s2 * (g - x0dd) + c2 * y0dd) / g + n + b
        ud = (c2 * (g - x0dd) - s2 * y0dd) / g * w2 + nd   # jerk of the mount neglected
    v_cmd = -(mc[M_GB1] * ud + mc[M_GB0] * u + mc[M_GBM] * z)
    if mc[M_CURRENT] != 0.0:
        i_max = mc[M_I_MAX]
        i_c = v_cmd / mc[M_R]
        sat = i_c > i_max or i_c < -i_max
        if sat:
            i_c = i_max if i_c > 0.0 else -i_max
        di = 0.0
    else:
        v_max = mc[M_V_MAX]
        sat = v_cmd > v_max or v_cmd < -v_max
        v = v_cmd
        if sat:
            v = v_max if v_cmd > 0.0 else -v_max
        di = (v - mc[M_R] * i - mc[M_KV] * (w1 - epsd)) / mc[M_LH]
        i_c = i
    # conditional integration: hold the integrator while it would deepen saturation
    dz = 0.0 if (sat and v_cmd * u < 0.0) else u
    tau_m = mc[M_KT] * i_c
    tau2 = -mc[M_KREB] * (th2 - th1) - mc[M_CREB] * (w2 - w1)
    cpl, kx, p2 = mc[M_CPL], mc[M_KX], mc[M_P2]
    d = th2 - th1
    sd = math.sin(d)
    m12 = cpl * math.cos(d)
    f1 = (cpl * sd * w2 * w2 - kx * s1 * g + kx * (s1 * x0dd - c1 * y0dd)
          + tau_m + t_f - tau2)                                # Eq. 4a
    f2 = (-cpl * sd * w1 * w1 - p2 * s2 * g + p2 * (s2 * x0dd - c2 * y0dd)
          + tau2)                                              # Eq. 4b
    j1, j2 = mc[M_J1], mc[M_J2]
    det = j1 * j2 - m12 * m12
    return (w1, (j2 * f1 - m12 * f2) / det, w2, (j1 * f2 - m12 * f1) / det, dz, di,
            sat, tau_m, u)


@_jit
def dahl_map(torque, d_beta, t_c, decay):
    """Eq. 8 for the increment ``d_beta`` [rad] with its decay exp(-|d_beta|/tau_c) given."""
    if d_beta == 0.0:
        return torque
    sc = t_c if d_beta > 0.0 else -t_c
    return sc + (torque - sc) * decay


@_jit
def dahl(torque, d_beta, t_c, inv_tau_c):
    """Dahl torque [N m] after a monotonic bearing increment ``d_beta`` [rad] (Eq. 8)."""
    return dahl_map(torque, d_beta, t_c, math.exp(-abs(d_beta) * inv_tau_c))


@_jit
def jitter(amplitude, omega, t):
    """Elevation jitter A sin(w t) and its two derivatives at ``t`` [s] (report Sec. IV)."""
    if amplitude == 0.0:
        return 0.0, 0.0, 0.0
    s, c = math.sin(omega * t), math.cos(omega * t)
    return amplitude * s, amplitude * omega * c, -amplitude * omega * omega * s


@_jit
def multisine(t, omega, phase, amp):
    """Vibration (x0', y0') [m/s^2] at ``t`` [s]: sum of amp_j sin(omega_j t + phase_aj)."""
    sx = 0.0
    sy = 0.0
    for j in range(omega.size):
        wt = omega[j] * t
        sx += amp[j] * math.sin(wt + phase[0, j])
        sy += amp[j] * math.sin(wt + phase[1, j])
    return sx, sy


@_jit
def multisine_many(t, omega, phase, amp):
    """:func:`multisine` at every time of ``t``: (len(t), 2) array."""
    out = np.empty((t.size, 2))
    for k in range(t.size):
        out[k, 0], out[k, 1] = multisine(t[k], omega, phase, amp)
    return out


@_jit
def multisine_grid(t0, dt, omega, phase, amp, out):
    """:func:`multisine` at t0 + j dt, j = 0 .. len(out) - 1, into ``out`` (n + 1, 2).

    Per line one sine and cosine for the start and one pair for the step, then a rotation
    per sample (the multisine at every RK4 stage or input sample costs 80 sines otherwise);
    equal to :func:`multisine` to rounding (test_gree_integrator.py).
    """
    n1 = out.shape[0]
    for j in range(n1):
        out[j, 0] = 0.0
        out[j, 1] = 0.0
    for i in range(omega.size):
        cd, sd = math.cos(omega[i] * dt), math.sin(omega[i] * dt)
        for ax in range(2):
            arg = omega[i] * t0 + phase[ax, i]
            sn, cs = math.sin(arg), math.cos(arg)
            a = amp[i]
            for j in range(n1):
                out[j, ax] += a * sn
                sn, cs = sn * cd + cs * sd, cs * cd - sn * sd


@_jit
def hermite(tau, dt, e0, r0, a0, e1, r1, a1):
    """Elevation between two samples: cubic Hermite angle and rate, linear acceleration."""
    t2 = tau * tau
    t3 = t2 * tau
    e = ((2.0 * t3 - 3.0 * t2 + 1.0) * e0 + (t3 - 2.0 * t2 + tau) * dt * r0
         + (-2.0 * t3 + 3.0 * t2) * e1 + (t3 - t2) * dt * r1)
    r = ((6.0 * t2 - 6.0 * tau) * e0 / dt + (3.0 * t2 - 4.0 * tau + 1.0) * r0
         + (-6.0 * t2 + 6.0 * tau) * e1 / dt + (3.0 * t2 - 2.0 * tau) * r1)
    return e, r, a0 + (a1 - a0) * tau


@_jit
def gauss_markov(phi, chol_q, x0, z, out):
    """Noise states x_{k+1} = Phi x_k + chol(Q) z_k from ``x0``: out[0] = x0 .. out[n].

    ``z`` (n, 2) standard normals, ``out`` (n + 1, 2).
    """
    out[0, 0], out[0, 1] = x0[0], x0[1]
    for k in range(z.shape[0]):
        a, b = out[k, 0], out[k, 1]
        za, zb = z[k, 0], z[k, 1]
        out[k + 1, 0] = phi[0, 0] * a + phi[0, 1] * b + chol_q[0, 0] * za + chol_q[0, 1] * zb
        out[k + 1, 1] = phi[1, 0] * a + phi[1, 1] * b + chol_q[1, 0] * za + chol_q[1, 1] * zb


@_jit
def lin_pass(phi, g0, g1, x0, u, out):
    """Linear recursion x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}: out[0] = x0 .. out[m].

    The exact discretisation of x' = A x + B u with u linear between its samples
    (emulator._foh); ``u`` (m + 1, n_u), ``out`` (m + 1, n_x).
    """
    nx = x0.size
    nu = u.shape[1]
    for j in range(nx):
        out[0, j] = x0[j]
    for k in range(u.shape[0] - 1):
        for j in range(nx):
            s = 0.0
            for c in range(nx):
                s += phi[j, c] * out[k, c]
            for c in range(nu):
                s += g0[j, c] * u[k, c] + g1[j, c] * u[k + 1, c]
            out[k + 1, j] = s


# --- exponential integrator ------------------------------------------------------------
@_jit
def _dot(w, x, n):
    """w[:n] . x[:n]."""
    s = 0.0
    for c in range(n):
        s += w[c] * x[c]
    return s


@_jit
def _node(x, elk, nzk, uk, bias, t_f, mc, lin_a, lin_b, cv, dv, cu, du, g, out):
    """The exact right-hand side at one sample and the part the linear model misses.

    ``elk`` (e, e', e'', x0', y0'), ``nzk`` (n, n') and ``uk`` (the N_IN inputs first) are
    the sample's rows.  Writes the nonlinear remainder N = f - A x - B u - g (clip(v_lin) -
    v_lin) into ``out``: the last term keeps the drive clipping out of N (the clipped
    sub-steps handle it), and while the drive clips the integrator rate is left to the
    sub-steps (conditional integration).  Returns (drive clipped, sensed tilt minus its
    linear model Cu x + Du u).
    """
    nx = x.size
    i = x[5] if nx > 5 else 0.0
    f0, f1, f2, f3, f4, f5, sat, _, sensed = rhs(
        x[0], x[1], x[2], x[3], x[4], i, elk[0], elk[1], elk[2], elk[3], elk[4],
        t_f, nzk[0], nzk[1], bias, mc)
    v = _dot(cv, x, nx) + _dot(dv, uk, N_IN)
    v_max = mc[M_V_MAX]
    clip = 0.0
    if v > v_max:
        clip = v_max - v
    elif v < -v_max:
        clip = -v_max - v
    f = (f0, f1, f2, f3, f4, f5)
    for j in range(nx):
        s = f[j] - g[j] * clip
        for c in range(nx):
            s -= lin_a[j, c] * x[c]
        for c in range(N_IN):
            s -= lin_b[j, c] * uk[c]
        out[j] = s
    if sat:
        out[4] = 0.0
    return sat, sensed - _dot(cu, x, nx) - _dot(du, uk, N_IN)


@_jit
def _unclipped(x0, el, u, noise, bias, t_f0, mc, lin_a, lin_b, cv, dv, cu, du, g,
               phi_c, g0c, g1c, n_h, m_s, n0, u_res0, xs):
    """Exponential steps while the drive does not clip; ok False if it clips somewhere.

    Predictor: friction torque and N held at their start values; Dahl friction (Eq. 8,
    exact per sample) on the predicted bearing angle; N at every step node from the
    predicted state (the exact right-hand side), linear in between (ETD2-like); corrector
    with both.  Returns (ok, friction torque, last bearing increment, mean sensed tilt,
    motor torque); the trajectory in ``xs``.
    """
    nx = x0.size
    m_tot = n_h * m_s
    v_max = mc[M_V_MAX]
    tc, inv_tauc = mc[M_TC], mc[M_INV_TAUC]
    for k in range(m_tot + 1):
        u[k, 4] = t_f0
        for j in range(nx):
            u[k, N_IN + j] = n0[j]
    lin_pass(phi_c, g0c, g1c, x0, u, xs)
    # Dahl friction on the predicted bearing angle beta = case - shaft
    beta_prev = el[0, 0] - xs[0, 0]
    d_beta = 0.0
    for k in range(m_tot):
        beta = el[k + 1, 0] - xs[k + 1, 0]
        d_beta = beta - beta_prev
        u[k + 1, 4] = dahl(u[k, 4], d_beta, tc, inv_tauc)
        beta_prev = beta
    last_d_beta = d_beta if m_tot > 1 else 0.0
    nodes = np.empty((n_h + 1, nx))
    u_res = np.empty(n_h + 1)
    for j in range(nx):
        nodes[0, j] = n0[j]
    u_res[0] = u_res0
    for i in range(1, n_h + 1):
        k = i * m_s
        sat, u_res[i] = _node(xs[k], el[k], noise[k], u[k], bias, u[k, 4], mc, lin_a, lin_b,
                              cv, dv, cu, du, g, nodes[i])
        if sat:
            return False, t_f0, 0.0, 0.0, 0.0
    for k in range(m_tot + 1):
        lo = min(k // m_s, n_h - 1)
        fr = (k - lo * m_s) / m_s
        for j in range(nx):
            u[k, N_IN + j] = nodes[lo, j] * (1.0 - fr) + nodes[lo + 1, j] * fr
    lin_pass(phi_c, g0c, g1c, x0, u, xs)
    u_sum = 0.0
    v = 0.0
    for k in range(m_tot + 1):
        v = _dot(cv, xs[k], nx) + _dot(dv, u[k], N_IN)
        if v > v_max or v < -v_max:
            return False, t_f0, 0.0, 0.0, 0.0
        if k < m_tot:
            lo = min(k // m_s, n_h - 1)
            fr = (k - lo * m_s) / m_s
            u_sum += (_dot(cu, xs[k], nx) + _dot(du, u[k], N_IN)
                      + u_res[lo] * (1.0 - fr) + u_res[lo + 1] * fr)
    t_f = t_f0
    for k in range(m_tot):
        d = (el[k + 1, 0] - xs[k + 1, 0]) - (el[k, 0] - xs[k, 0])
        t_f = dahl(t_f, d, tc, inv_tauc)
    if mc[M_CURRENT] != 0.0:
        tau_end = v * mc[M_KT] / mc[M_R]
    else:
        tau_end = xs[m_tot, 5] * mc[M_KT]
    return True, t_f, last_d_beta, u_sum / m_tot, tau_end


@_jit
def _closed(x, u, k, phi_c, g0c, g1c, c_c, t_m, y):
    """One closed-loop sub-step from x into y: Phi_c x + G0 u_k + G1 u_{k+1}.

    The measured inputs (columns 0-3 of ``u``) linear over the sub-step, the friction torque
    held at ``t_m``; ``c_c`` the remainder N's (held) contribution.
    """
    nx = x.size
    for j in range(nx):
        acc = (g0c[j, 4] + g1c[j, 4]) * t_m + c_c[j]
        for c in range(nx):
            acc += phi_c[j, c] * x[c]
        for c in range(4):
            acc += g0c[j, c] * u[k, c] + g1c[j, c] * u[k + 1, c]
        y[j] = acc


@_jit
def _opened(x, u, k, phi_o, g0o, g1o, c_o, t_m, s, integrate, y):
    """One sub-step from x into y of the loop opened at the clip, the drive held at s [V].

    As :func:`_closed`; the clipped drive is the last input column of G0o, G1o; the
    integrator (state 4) is held unless ``integrate`` (conditional integration, as
    :func:`rhs`).
    """
    nx = x.size
    nu = N_IN + nx
    for j in range(nx):
        if j == 4 and not integrate:
            y[j] = x[j]
            continue
        acc = (g0o[j, 4] + g1o[j, 4]) * t_m + (g0o[j, nu] + g1o[j, nu]) * s + c_o[j]
        for c in range(nx):
            acc += phi_o[j, c] * x[c]
        for c in range(4):
            acc += g0o[j, c] * u[k, c] + g1o[j, c] * u[k + 1, c]
        y[j] = acc


@_jit
def _clipped(x, el, u, t_f, d_beta, mc, cv, dv, cu, du, phi_c, g0c, g1c, phi_o, g0o, g1o,
             n0, u_res0):
    """Sub-steps of one input sample while the drive clips (or may clip); x updated.

    Each sub-step is exact for the linear part in the mode at its start: the closed loop
    when |v| <= v_max, else the loop opened at the clip with the drive held at +-v_max (and
    the integrator held while it would deepen the saturation).  When the command v crosses
    the clip level inside it (v linear between the ends gives the fraction theta), the
    result is blended theta : (1 - theta) with the other mode's sub-step: first order in the
    switching instant instead of a delay of up to one sub-step.  Inputs piecewise linear, N
    held at its start value, the friction torque held at its predicted mid-step value (Eq. 8
    over half the previous increment) and advanced by Eq. 8 after each sub-step.  Returns
    (friction torque, last bearing increment, summed sensed tilt, clipped sub-steps, motor
    torque at the last sub-step start).
    """
    nx = x.size
    m_tot = u.shape[0] - 1
    v_max = mc[M_V_MAX]
    tc, inv_tauc = mc[M_TC], mc[M_INV_TAUC]
    kt_r = mc[M_KT] / mc[M_R]
    # the remainder N, held over the call: a constant contribution per mode
    c_c = np.zeros(nx)
    c_o = np.zeros(nx)
    for j in range(nx):
        for c in range(nx):
            c_c[j] += (g0c[j, N_IN + c] + g1c[j, N_IN + c]) * n0[c]
            c_o[j] += (g0o[j, N_IN + c] + g1o[j, N_IN + c]) * n0[c]
    y = np.empty(nx)
    zb = np.empty(nx)
    q = np.empty(nx)
    u_sum = 0.0
    n_sat = 0
    tau_m = 0.0
    v = _dot(cv, x, nx) + _dot(dv, u[0], N_IN)
    e_half = math.exp(-0.5 * abs(d_beta) * inv_tauc)
    for k in range(m_tot):
        sensed = _dot(cu, x, nx) + _dot(du, u[k], N_IN) + u_res0
        dv_end = _dot(dv, u[k + 1], N_IN)
        # friction held at its predicted mid-step value (as the RK4 path): Eq. 8 over half
        # the previous increment (e_half = its exp; squared, the whole increment's)
        t_m = dahl_map(t_f, d_beta, tc, e_half)
        if -v_max <= v <= v_max:
            _closed(x, u, k, phi_c, g0c, g1c, c_c, t_m, y)
            v_end = _dot(cv, y, nx) + dv_end
            if v_end > v_max or v_end < -v_max:      # clips inside the sub-step
                s = v_max if v_end > 0.0 else -v_max
                th = (s - v) / (v_end - v)
                _opened(x, u, k, phi_o, g0o, g1o, c_o, t_m, s, v_end * sensed >= 0.0, zb)
                for j in range(nx):
                    y[j] += (1.0 - th) * (zb[j] - y[j])
                v_end = _dot(cv, y, nx) + dv_end
            tau_m = kt_r * v
        else:
            s = v_max if v > 0.0 else -v_max
            # conditional integration (as rhs)
            _opened(x, u, k, phi_o, g0o, g1o, c_o, t_m, s, v * sensed >= 0.0, y)
            v_end = _dot(cv, y, nx) + dv_end
            n_sat += 1
            if -v_max <= v_end <= v_max or v_end * v < 0.0:   # leaves the clip inside it
                th = (s - v) / (v_end - v)
                _closed(x, u, k, phi_c, g0c, g1c, c_c, t_m, zb)
                if v_end * v < 0.0:        # and clips on the other side: three parts
                    th2 = (-s - v) / (v_end - v)
                    _opened(x, u, k, phi_o, g0o, g1o, c_o, t_m, -s, -s * sensed >= 0.0, q)
                    w = (1.0 - th2) / (1.0 - th)
                    for j in range(nx):
                        zb[j] += w * (q[j] - zb[j])
                for j in range(nx):
                    y[j] += (1.0 - th) * (zb[j] - y[j])
                v_end = _dot(cv, y, nx) + dv_end
            tau_m = kt_r * s
        u_sum += sensed
        # bearing angle beta = case - shaft (Eq. 8-11), Dahl exact over the increment
        d_beta = (el[k + 1, 0] - el[k, 0]) - (y[0] - x[0])
        e_half = math.exp(-0.5 * abs(d_beta) * inv_tauc)
        t_f = dahl_map(t_f, d_beta, tc, e_half * e_half)
        for j in range(nx):
            x[j] = y[j]
        v = v_end
    if mc[M_CURRENT] == 0.0:
        tau_m = mc[M_KT] * x[5]
    return t_f, d_beta, u_sum, n_sat, tau_m


@_jit
def expo_step(x, dt_s, t0, e0, r0, a0, e1, r1, a1, nz_phi, nz_chol, nz_x, nz_z, bias,
              t_f, d_beta, clipping, n_h, m_s, jit_a, jit_w, offset, vib_on, vib_w, vib_ph,
              vib_amp, mc, lin_a, lin_b, cv, dv, cu, du, g, phi_c, g0c, g1c, phi_o, g0o, g1o):
    """One ``step`` call of the exponential integrator over ``dt_s`` (emulator docstring).

    State ``x`` (n_x) and the noise state ``nz_x`` (2) are updated in place.  Inputs: the
    elevation samples (e, rate, accel) at both ends, Hermite in between, plus the jitter
    (amplitude, rad/s) and the mount offset; the vibration multisine; the noise innovations
    ``nz_z`` (m, 2) for m = n_h m_s samples of dt_s / m with their (Phi, chol Q); the bias.
    ``lin_*``, ``cv`` .. ``g``: the linearisation (emulator._linearise); ``phi_c`` ..: the
    sample interval's closed and opened-loop discretisations (emulator._expo_ops).
    Returns (friction torque, last bearing increment, clipping, mean sensed tilt, clipped
    share, motor torque).
    """
    nx = x.size
    m_tot = n_h * m_s
    m1 = m_tot + 1
    # inputs at the samples: elevation (Hermite, jitter, offset), Eq. 5, noise, bias
    el = np.empty((m1, 5))       # e, e', e'', x0', y0'
    noise = np.empty((m1, 2))
    gauss_markov(nz_phi, nz_chol, nz_x, nz_z, noise)
    nz_x[0], nz_x[1] = noise[m_tot, 0], noise[m_tot, 1]
    n_c = max(1, int(math.ceil(dt_s / VIB_GRID_S - 1e-9)))
    vib = np.zeros((n_c + 1, 2))
    if vib_on:
        multisine_grid(t0, dt_s / n_c, vib_w, vib_ph, vib_amp, vib)
    u = np.empty((m1, N_IN + nx))
    for k in range(m1):
        tau = k / m_tot
        e, r, a = hermite(tau, dt_s, e0, r0, a0, e1, r1, a1)
        je, jr, ja = jitter(jit_a, jit_w, t0 + tau * dt_s)
        e += je + offset
        r += jr
        a += ja
        pos = tau * n_c
        j = min(int(pos), n_c - 1)
        fr = pos - j
        vx = vib[j, 0] + fr * (vib[j + 1, 0] - vib[j, 0])
        vy = vib[j, 1] + fr * (vib[j + 1, 1] - vib[j, 1])
        el[k, 0], el[k, 1], el[k, 2], el[k, 3], el[k, 4] = e, r, a, vx, vy
        u[k, 0] = base_acceleration(vx, vy, e, r, a, mc[M_L0])[1]
        u[k, 1] = r
        u[k, 2] = noise[k, 0] + bias
        u[k, 3] = noise[k, 1]
        u[k, 4] = t_f
    n0 = np.empty(nx)
    sat0, u_res0 = _node(x, el[0], noise[0], u[0], bias, t_f, mc, lin_a, lin_b, cv, dv, cu,
                         du, g, n0)
    if not clipping and not sat0:
        xs = np.empty((m1, nx))
        ok, t_f1, d_beta1, null, tau_m = _unclipped(
            x, el, u, noise, bias, t_f, mc, lin_a, lin_b, cv, dv, cu, du, g,
            phi_c, g0c, g1c, n_h, m_s, n0, u_res0, xs)
        if ok:
            for j in range(nx):
                x[j] = xs[m_tot, j]
            return t_f1, d_beta1, False, null, 0.0, tau_m
    t_f, d_beta, u_sum, n_sat, tau_m = _clipped(
        x, el, u, t_f, d_beta, mc, cv, dv, cu, du, phi_c, g0c, g1c, phi_o, g0o, g1o,
        n0, u_res0)
    return t_f, d_beta, n_sat > 0, u_sum / m_tot, n_sat / m_tot, tau_m


# --- RK4 (the former integrator) -------------------------------------------------------
@_jit
def _stage(k2, n2, dt_s, t0, e0, r0, a0, e1, r1, a1, jit_a, jit_w, offset, vib):
    """Inputs at RK4 stage time k2 / n2 of the call: (eps, eps', eps'', x0', y0').

    ``vib`` the vibration at every stage time (:func:`multisine_grid`).
    """
    tau = k2 / n2
    e, r, a = hermite(tau, dt_s, e0, r0, a0, e1, r1, a1)
    je, jr, ja = jitter(jit_a, jit_w, t0 + tau * dt_s)
    return e + je + offset, r + jr, a + ja, vib[k2, 0], vib[k2, 1]


@_jit
def rk4_step(y, dt_s, t0, e0, r0, a0, e1, r1, a1, noise, bias, t_f, d_beta, jit_a, jit_w,
             offset, vib_on, vib_w, vib_ph, vib_amp, mc):
    """One ``step`` call of fixed-step RK4: len(noise) sub-steps over ``dt_s``; y updated.

    Inputs at every stage time (Hermite elevation + jitter + mount offset, the vibration
    multisine); the noise held over a sub-step (``noise`` its states at the
    sub-step starts); the Dahl friction held during the stages at its value predicted for
    mid-step (Eq. 8 over half the previous increment) and advanced by Eq. 8 after it.
    Returns (friction torque, last bearing increment, mean sensed tilt, clipped share,
    motor torque at the last sub-step start).
    """
    n_sub = noise.shape[0]
    n2 = 2 * n_sub
    h = dt_s / n_sub
    half = 0.5 * h
    h6 = h / 6.0
    tc, inv_tauc = mc[M_TC], mc[M_INV_TAUC]
    vib = np.zeros((n2 + 1, 2))
    if vib_on:
        multisine_grid(t0, dt_s / n2, vib_w, vib_ph, vib_amp, vib)
    u_sum = 0.0
    n_sat = 0
    tau_m = 0.0
    y0, y1, y2, y3, y4, y5 = y[0], y[1], y[2], y[3], y[4], y[5]
    for k in range(n_sub):
        n, nd = noise[k, 0], noise[k, 1]
        t_m = dahl(t_f, 0.5 * d_beta, tc, inv_tauc)
        ea, ra, aa, vxa, vya = _stage(2 * k, n2, dt_s, t0, e0, r0, a0, e1, r1, a1, jit_a,
                                      jit_w, offset, vib)
        em, rm, am, vxm, vym = _stage(2 * k + 1, n2, dt_s, t0, e0, r0, a0, e1, r1, a1,
                                      jit_a, jit_w, offset, vib)
        eb, rb, ab, vxb, vyb = _stage(2 * k + 2, n2, dt_s, t0, e0, r0, a0, e1, r1, a1,
                                      jit_a, jit_w, offset, vib)
        p0, p1, p2, p3, p4, p5, sat, tau_m, u = rhs(
            y0, y1, y2, y3, y4, y5, ea, ra, aa, vxa, vya, t_m, n, nd, bias, mc)
        q0, q1, q2, q3, q4, q5, _, _, _ = rhs(
            y0 + half * p0, y1 + half * p1, y2 + half * p2, y3 + half * p3, y4 + half * p4,
            y5 + half * p5, em, rm, am, vxm, vym, t_m, n, nd, bias, mc)
        s0, s1, s2, s3, s4, s5, _, _, _ = rhs(
            y0 + half * q0, y1 + half * q1, y2 + half * q2, y3 + half * q3, y4 + half * q4,
            y5 + half * q5, em, rm, am, vxm, vym, t_m, n, nd, bias, mc)
        w0, w1, w2, w3, w4, w5, _, _, _ = rhs(
            y0 + h * s0, y1 + h * s1, y2 + h * s2, y3 + h * s3, y4 + h * s4, y5 + h * s5,
            eb, rb, ab, vxb, vyb, t_m, n, nd, bias, mc)
        y0_new = y0 + h6 * (p0 + 2.0 * (q0 + s0) + w0)
        y1 = y1 + h6 * (p1 + 2.0 * (q1 + s1) + w1)
        y2 = y2 + h6 * (p2 + 2.0 * (q2 + s2) + w2)
        y3 = y3 + h6 * (p3 + 2.0 * (q3 + s3) + w3)
        y4 = y4 + h6 * (p4 + 2.0 * (q4 + s4) + w4)
        y5 = y5 + h6 * (p5 + 2.0 * (q5 + s5) + w5)
        # bearing angle beta = case - shaft (Eq. 8-11: beta = eps when nulled)
        d_beta = (eb - y0_new) - (ea - y0)
        t_f = dahl(t_f, d_beta, tc, inv_tauc)
        y0 = y0_new
        u_sum += u
        n_sat += sat
    y[0], y[1], y[2], y[3], y[4], y[5] = y0, y1, y2, y3, y4, y5
    return t_f, d_beta, u_sum / n_sub, n_sat / n_sub, tau_m
