"""The plant's compiled inner step: one numba kernel for the node, the batch and the tests.

``AntennaPlant`` (plant.py) keeps each axis' whole state in float64/int64 arrays laid out
below; :func:`run_plant` advances both axes of one antenna by ``n`` internal steps and
:func:`run_bank` advances many antennas whose arrays are stacked (``PlantBank``). Every
piece of the physics in the plant's module docstring happens here, in the order the pure
Python plant ran it, with the same floating-point operations (no fastmath), so the kernel
is the plant's one implementation:

1. drive section: fail-safe on a lost command, brakes, the analog rate loop with the
   torque bias and the current limit (or current mode), failed motor;
2. motor thermal model (:func:`thermal_step`, also behind ``MotorThermal.step``);
3. backlash per pinion train;
4. breakout/coulomb friction, brakes, stow pin: clamped or free exact ZOH propagation;
5. hard stops;
6. boresight acceleration and the OU gust (:func:`ou_step`, also behind
   ``GustTorque.step``), whose N(0, 1) draws come from a per-axis buffer that the plant
   fills from the axis' own numpy Generator in draw order (the same stream, value for
   value, as one ``standard_normal()`` per step).

Layout per axis (``fs[k]`` float state, ``iv[k]`` int state, ``par[k]`` parameters,
``hs[k, slot]`` coefficients of one step length, ``noise[k]`` gust draws, ``snoise[k]``
sensor draws): see the index constants. Linear states are padded to 5 (the geared model);
only the first ``n`` are used.

The sensors (:func:`sensor_read`: encoder, tach and current noise, thermal outputs, limit
switches with injected faults) are read here too, from a second per-axis buffer of the
axis' sensor Generator (three draws a reading: tach, current 1, current 2).
:func:`exchange_plant` / :func:`exchange_bank` are one loop sample of the servo
interface in one call: hold the rate-mode drive inputs, step, read both axes' sensors.

Why a compiled kernel (issue 15 item 6; measured with bench/bench_plant.py and
bench/bench_batch.py on the project's 2-core machine): the pure-Python plant cost about
50 us per 1 ms internal step (both axes), about 1 ms per 20 ms loop sample, which alone
held the batch at ~10x real time; this kernel takes 0.3-0.5 us per internal step with
every piece of the physics (~150x), and stays bit-for-bit equal to the Python plant it
replaced. Exact discretisation at the 20 ms loop period with event handling was the
alternative: the rate loop folds into a closed-loop transition matrix, but the current
limit, backlash openings, stiction and the stops are events that force 1 ms steps, and
the gust (held per 1 ms) and the thermal model (quadratic in the current) need the
1 ms samples anyway; its event-free path alone (two numpy mat-vec products per axis)
costs ~13 us per loop sample against 6-9 us for the kernel's full 20 steps, and it
would be a second implementation of the nonlinear parts. Many antennas: their arrays
stacked (``PlantBank``), one kernel call per loop sample for all of them.
"""

import math

import numpy as np
from numba import njit, prange

NX = 5                      # largest linear state (geared model)

# ---- float state fs[k, :] -----------------------------------------------------------
X0 = 0                      # linear state x[0:NX]
F_WIND = 5                  # [N m] wind torque held over the next step (mean + gust)
F_GUST = 6                  # [N m] OU gust value
F_DIST = 7                  # [N m] study disturbance torque
F_RATE_INT = 8              # [rad] rate-loop integral of the rate error
F_CUR = 9                   # [A] motor currents (2)
F_GAP = 11                  # [rad] backlash gap position per train (2)
F_GAPV = 13                 # [rad/s] gap rate per train (2)
F_ACCEL = 15                # [rad/s^2] boresight acceleration of the last step
F_TH = 16                   # thermal: slow0, slow1, fast0, fast1, repeat0, repeat1
F_RATE_CMD = 22             # [rad/s] held rate command
F_IFF = 23                  # [A] held current feedforward
F_ICMD = 24                 # [A] held current-mode commands (2)
NF = 26

# ---- int state iv[k, :] -------------------------------------------------------------
I_POWER_CMD = 0             # drive input: power on
I_RELEASE_CMD = 1           # drive input: brakes released
I_CURRENT_MODE = 2          # drive input: current mode (1) or rate mode (0)
I_LOST = 3                  # watchdog: command lost (fail-safe)
I_FAILED = 4                # failed motor 0 none, 1, 2
I_STOW = 5                  # stow pin inserted
I_STUCK = 6                 # drive body held (stiction, brake, stow, stop)
I_STOP_SIDE = 7             # resting on the upper (+1) / lower (-1) hard stop
I_CONTACT = 8               # backlash contact per train (2): +1, -1, 0 open
I_LIMITED = 10              # current limit active
I_BRAKES_SET = 11           # brakes set (output)
I_POWER_ON = 12             # power on (output)
I_NPOS = 13                 # next unread gust draw in noise[k]
I_N = 14                    # model: number of states
I_IPOS = 15                 # model: drive-body angle index
I_IVEL = 16                 # model: drive-body rate index
I_IBORE = 17                # model: boresight angle index
I_IBVEL = 18                # model: boresight rate index
I_BITS = 19                 # encoder bits
I_AZIMUTH = 20              # azimuth encoder (overlap bits)
I_GUST = 21                 # gust on (beta > 0)
I_SPOS = 22                 # next unread sensor draw in snoise[k]
I_SWITCH = 23               # switch modes upper 1, upper 2, lower 1, lower 2 (SWITCH_OK...)
I_INHIBIT = 27              # drive power removed by the interlock chain (e-stop / enable)
I_TRIPPED = 28              # the drive's overspeed trip (latched until power is commanded off)
I_TACH_LOST = 29            # injected fault: the tachometer signal reads zero (open wire)
I_BRAKE_FAULT = 30          # injected fault: BRAKE_OK, BRAKE_STUCK_SET, BRAKE_STUCK_RELEASED
I_SUPPLY_LOST = 31          # injected fault: the drive's power supply is lost
NI = 32

BRAKE_OK = 0
BRAKE_STUCK_SET = 1         # fails to release: held set whatever the drive commands
BRAKE_STUCK_RELEASED = 2    # fails to set: the spring does not engage

SWITCH_OK = 0
SWITCH_STUCK_OPEN = 1
SWITCH_STUCK_CLOSED = 2

# ---- parameters par[k, :] -----------------------------------------------------------
P_LIM = 0                   # [A] current limit
P_BIAS = 1                  # [A] torque bias per motor
P_KR2 = 2                   # [A/(rad/s)] 2 K_r (both motors)
P_KI = 3                    # [1/s] rate-loop integral rate
P_KT = 4                    # [N m/A] axis torque per motor ampere n K_T
P_HALF = 5                  # [rad] half the backlash gap
P_JROT = 6                  # [kg m^2] rotor inertia of one train, axis-referred
P_BREAKOUT = 7              # [N m]
P_COULOMB = 8               # [N m]
P_BRAKE = 9                 # [N m] per brake
P_STOP_LO = 10              # [rad] hard stops
P_STOP_HI = 11
P_IRATED = 12               # [A] rated current
P_TREPEAT = 13              # [s] repeat time constant
P_DWIND = 14                # share of the wind on the drive body
P_MEAN_WIND = 15            # [N m] mean wind torque on this axis
P_WIND_SIGN = 16            # sign of the wind lever arm
P_UPPER = 17                # [rad] limit switch angles
P_LOWER = 18
P_AMBIENT = 19              # [K]
P_RISE = 20                 # [K] rated winding rise
P_TRIP_SLOW = 21            # thermal trip thresholds
P_TRIP_FAST = 22
P_TRIP_REPEAT = 23
P_CDRIVE = 24               # structure torque on the drive body (NX)
P_SPOS = 29                 # shaft angle map (NX)
P_SVEL = 34                 # tachometer map (NX)
P_TACH_NOISE = 39           # [rad/s] tach noise rms per sample
P_CURRENT_NOISE = 40        # [A] current sense noise rms
P_OVERSPEED = 41            # [rad/s] the drive's hardwired overspeed trip on the tach rate
P_SPREAD = 42               # [rad] the second switch of a pair trips this much further out
NP = 43

# ---- one sensor reading, as floats (exchange); AxisSensorReading field order ---------
R_COUNTS, R_ANGLE, R_OVERLAP, R_TACH, R_CUR0, R_CUR1, R_TEMP0, R_TEMP1, R_OVL0, R_OVL1, \
    R_BRAKE, R_POWER, R_LIMITED, R_UP0, R_UP1, R_LOW0, R_LOW1, R_STOW = range(18)
NR = 18
# drive input of one axis (exchange): DriveCommand's rate-mode fields
D_POWER, D_RELEASE, D_RATE, D_IFF = range(4)
ND = 4

# ---- coefficients of one step length hs[k, slot, :] ---------------------------------
S_H = 0                     # [s] step
S_CS = 1                    # thermal slow 1 - exp(-h/tau_s)
S_CF = 2                    # thermal fast 1 - exp(-h/tau_f)
S_DR = 3                    # thermal repeat exp(-h/tau_r)
S_GA = 4                    # gust a = exp(-wg h)
S_GB = 5                    # gust b = sqrt(1 - a^2) beta
S_AD = 6                    # free ZOH state matrix (NX x NX, row major)
S_BD = S_AD + NX * NX       # free ZOH drive-torque column (NX)
S_BW = S_BD + NX            # free ZOH wind column (NX)
S_ADC = S_BW + NX           # clamped state matrix (NX x NX)
S_BWC = S_ADC + NX * NX     # clamped wind column (NX)
NS = S_BWC + NX
N_SLOTS = 2                 # slot 0: params.step_s, slot 1: a shorter remainder step

Q_150 = 1.5 ** 2            # thermal.py: 150 % heating per unit


@njit(cache=True, inline='always')
def ou_step(value, a, b, w):
    """Exact OU update x' = a x + b w (wind.py)."""
    return a * value + b * w


@njit(cache=True, inline='always')
def thermal_update(slow, fast, repeat, current_a, i_rated, cs, cf, dr, tr):
    """One motor's heat states after a step with ``current_a`` [A] held (thermal.py).

    Exact first-order responses: slow and fast follow q = (i / I_rated)^2 with
    ``cs``, ``cf`` (``MotorThermal.coefficients``); the repeat memory is the leaky
    integrator x' = max(q - 2.25, 0) - x / tau_r, ``dr`` = exp(-dt/tau_r), ``tr`` = tau_r.
    """
    q = (current_a / i_rated) ** 2
    slow += (q - slow) * cs
    fast += (q - fast) * cf
    excess = q - Q_150
    repeat = repeat * dr + max(excess, 0.0) * tr * (1.0 - dr)
    return slow, fast, repeat


@njit(cache=True, error_model='numpy')
def thermal_step(th, cs, cf, dr, tr, i_rated, i0, i1):
    """Advance the heat states ``th`` [slow0, slow1, fast0, fast1, rep0, rep1] by a step."""
    th[0], th[2], th[4] = thermal_update(th[0], th[2], th[4], i0, i_rated, cs, cf, dr, tr)
    th[1], th[3], th[5] = thermal_update(th[1], th[3], th[5], i1, i_rated, cs, cf, dr, tr)


@njit(cache=True, inline='always')
def thermal_temperature(th, k, ambient_k, rise_k):
    """Winding temperature [K] of motor ``k``: ambient + rise x (0.9 slow + 0.1 fast)."""
    return ambient_k + rise_k * (0.9 * th[k] + 0.1 * th[2 + k])


@njit(cache=True, inline='always')
def thermal_overload(th, k, trip_slow, trip_fast, trip_repeat):
    """Overload signal of motor ``k``: any heat state above its threshold."""
    return th[k] > trip_slow or th[2 + k] > trip_fast or th[4 + k] > trip_repeat


@njit(cache=True, inline='always')
def encode(angle_rad, bits, azimuth):
    """Nearest encoder count, decoded angle and overlap bits (see plant.encode)."""
    full = 1 << bits
    q = 2.0 * math.pi / full
    total = np.int64(np.rint(angle_rad / q))
    counts = total % full
    if azimuth:
        neg = total < 0
        bits_out = (1 if neg else 0) | (2 if abs(total) * q > math.pi / 2.0 else 0)
        decoded = counts * q - (2.0 * math.pi if neg else 0.0)
    else:
        bits_out = 0
        decoded = counts * q
        if decoded > math.pi:
            decoded -= 2.0 * math.pi
    return counts, decoded, bits_out


@njit(cache=True, inline='always')
def _dot(a, a0, f, n):
    """sum(a[a0 + j] * f[X0 + j] for j < n), summed left to right."""
    acc = 0.0
    for j in range(n):
        acc += a[a0 + j] * f[X0 + j]
    return acc


@njit(cache=True, inline='always')
def shaft(f, p, iv):
    """(shaft angle [rad], shaft rate [rad/s]) of one axis, noise free."""
    n = iv[I_N]
    return _dot(p, P_SPOS, f, n), _dot(p, P_SVEL, f, n)


@njit(cache=True, error_model='numpy')
def _axis_run(f, p, iv, s, nz, steps):
    """``steps`` internal steps of one axis (module docstring for the order of the parts).

    The held inputs (drive, watchdog, failed motor, stow pin, disturbance), the parameters
    and the step coefficients are constant over the call; the evolving scalars are kept in
    locals and written back at the end.
    """
    n = iv[I_N]
    i_pos = iv[I_IPOS]
    i_vel = iv[I_IVEL]
    i_bvel = iv[I_IBVEL]
    # drive section: a lost command, the interlock chain's inhibit (e-stop, the supervisor's
    # enable) and the drive's own overspeed trip all remove power and set the brakes,
    # whatever the command says; the trip resets when the command itself is power off
    if iv[I_POWER_CMD] == 0:
        iv[I_TRIPPED] = 0
    power = (iv[I_POWER_CMD] != 0 and iv[I_LOST] == 0 and iv[I_INHIBIT] == 0
             and iv[I_TRIPPED] == 0 and iv[I_SUPPLY_LOST] == 0)
    brake_fault = iv[I_BRAKE_FAULT]
    brakes_set = _brakes(not (power and iv[I_RELEASE_CMD] != 0), brake_fault)
    # a lost tachometer signal: the rate loop's feedback reads zero (the overspeed trip
    # has its own sensing, so it still sees the true rate)
    tach_gain = 0.0 if iv[I_TACH_LOST] != 0 else 1.0
    overspeed = p[P_OVERSPEED]
    sw_up0, sw_up1 = iv[I_SWITCH], iv[I_SWITCH + 1]
    sw_lo0, sw_lo1 = iv[I_SWITCH + 2], iv[I_SWITCH + 3]
    upper = p[P_UPPER]
    lower = p[P_LOWER]
    spread = p[P_SPREAD]
    current_mode = iv[I_CURRENT_MODE] != 0
    failed = iv[I_FAILED]
    lim = p[P_LIM]
    kr2 = p[P_KR2]
    ki = p[P_KI]
    bias = p[P_BIAS]
    w_cmd = f[F_RATE_CMD]
    i_ff = f[F_IFF]
    kt = p[P_KT]
    half = p[P_HALF]
    j_rotor = p[P_JROT]
    free_trains = half == 0.0 or j_rotor == 0.0
    i_rated = p[P_IRATED]
    t_repeat = p[P_TREPEAT]
    h = s[S_H]
    cs = s[S_CS]
    cf = s[S_CF]
    dr = s[S_DR]
    ga = s[S_GA]
    gb = s[S_GB]
    d_wind = p[P_DWIND]
    dist = f[F_DIST]
    mean_wind = p[P_MEAN_WIND]
    wind_sign = p[P_WIND_SIGN]
    gust_on = iv[I_GUST] != 0
    brake_cap = 2.0 * p[P_BRAKE] if brakes_set else 0.0
    cap_s = math.inf if iv[I_STOW] else p[P_BREAKOUT] + brake_cap
    kinetic = p[P_COULOMB] + brake_cap
    lo = p[P_STOP_LO]
    hi = p[P_STOP_HI]
    # evolving scalars
    rate_int = f[F_RATE_INT]
    c0 = f[F_CUR]
    c1 = f[F_CUR + 1]
    limited = iv[I_LIMITED]
    gap0 = f[F_GAP]
    gap1 = f[F_GAP + 1]
    gv0 = f[F_GAPV]
    gv1 = f[F_GAPV + 1]
    con0 = iv[I_CONTACT]
    con1 = iv[I_CONTACT + 1]
    sl0, sl1, fa0, fa1, re0, re1 = f[F_TH], f[F_TH + 1], f[F_TH + 2], f[F_TH + 3], \
        f[F_TH + 4], f[F_TH + 5]
    wind = f[F_WIND]
    gust = f[F_GUST]
    npos = iv[I_NPOS]
    stuck = iv[I_STUCK] != 0
    stop_side = iv[I_STOP_SIDE]
    accel = f[F_ACCEL]
    xn = np.empty(NX)
    w_tach = 0.0
    cut_up = False
    cut_low = False
    cut = False
    was_cut = False
    for _ in range(steps):
        # 0. the drive's hardwired protections, on the tach rate and shaft angle at the
        # start of the step: an overspeed trips the drive (power off, brakes set, latched);
        # a tripped limit switch (either of the pair: they are wired in series) opens the
        # drive toward its side: while the demand pushes that way the drive has no power
        # and the brakes set, while it pulls away the drive runs (moving out of a limit)
        cut = False
        if power:
            w_tach = 0.0
            ang = 0.0
            for j in range(n):
                w_tach += p[P_SVEL + j] * f[X0 + j]
                ang += p[P_SPOS + j] * f[X0 + j]
            if abs(w_tach) > overspeed:
                power = False
                brakes_set = _brakes(True, brake_fault)
                iv[I_TRIPPED] = 1
                brake_cap = 2.0 * p[P_BRAKE] if brakes_set else 0.0
                cap_s = math.inf if iv[I_STOW] else p[P_BREAKOUT] + brake_cap
                kinetic = p[P_COULOMB] + brake_cap
            cut_up = (_switch(ang >= upper, sw_up0)
                      or _switch(ang >= upper + spread, sw_up1))
            cut_low = (_switch(ang <= lower, sw_lo0)
                       or _switch(ang <= lower - spread, sw_lo1))
        # 1. amplifiers: the analog rate loop on the tach rate at the start of the step
        if not power:
            rate_int = 0.0
            limited = 0
            c0 = 0.0
            c1 = 0.0
        elif current_mode:
            r0 = f[F_ICMD]
            r1 = f[F_ICMD + 1]
            net = r0 + r1
            cut = (cut_up and net > 0.0) or (cut_low and net < 0.0)
            limited = 1 if (abs(r0) >= lim or abs(r1) >= lim) and not cut else 0
            c0 = 0.0 if cut else min(max(r0, -lim), lim)
            c1 = 0.0 if cut else min(max(r1, -lim), lim)
        else:
            rate_err = w_cmd - tach_gain * w_tach
            demand = kr2 * (rate_err + ki * rate_int) + i_ff
            cut = (cut_up and demand > 0.0) or (cut_low and demand < 0.0)
            if cut:
                rate_int = 0.0
                limited = 0
                c0 = 0.0
                c1 = 0.0
            else:
                c0 = min(max(0.5 * demand + bias, -lim), lim)
                c1 = min(max(0.5 * demand - bias, -lim), lim)
                lim_now = abs(c0 + c1 - demand) > 1e-9 * max(1.0, abs(demand))
                limited = 1 if lim_now else 0
                if ki > 0.0 and not (lim_now and demand * rate_err > 0.0):
                    rate_int += rate_err * h
        if cut != was_cut:
            # the limit circuit switches the brakes with the drive
            was_cut = cut
            brake_cap = 2.0 * p[P_BRAKE] if _brakes(brakes_set or cut, brake_fault) else 0.0
            cap_s = math.inf if iv[I_STOW] else p[P_BREAKOUT] + brake_cap
            kinetic = p[P_COULOMB] + brake_cap
        if failed == 1:
            c0 = 0.0
        elif failed == 2:
            c1 = 0.0
        # 2. motor thermal model
        sl0, fa0, re0 = thermal_update(sl0, fa0, re0, c0, i_rated, cs, cf, dr, t_repeat)
        sl1, fa1, re1 = thermal_update(sl1, fa1, re1, c1, i_rated, cs, cf, dr, t_repeat)
        # 3. backlash: a train transmits only in contact on the side its torque pushes
        t0 = kt * c0
        t1 = kt * c1
        t_motor = 0.0
        if free_trains:
            t_motor += t0
            t_motor += t1
        else:
            if con0 != 0 and t0 * con0 >= 0.0:
                t_motor += t0
            else:
                if con0 != 0:
                    con0 = 0
                    gv0 = 0.0
                gv0 += t0 / j_rotor * h
                gap0 += gv0 * h
                if gap0 >= half:
                    gap0, gv0, con0 = half, 0.0, 1
                elif gap0 <= -half:
                    gap0, gv0, con0 = -half, 0.0, -1
            if con1 != 0 and t1 * con1 >= 0.0:
                t_motor += t1
            else:
                if con1 != 0:
                    con1 = 0
                    gv1 = 0.0
                gv1 += t1 / j_rotor * h
                gap1 += gv1 * h
                if gap1 >= half:
                    gap1, gv1, con1 = half, 0.0, 1
                elif gap1 <= -half:
                    gap1, gv1, con1 = -half, 0.0, -1
        # 4. friction, brakes, stow pin: clamped or free exact ZOH propagation
        t_wind = wind + dist
        c_x = 0.0
        for j in range(n):
            c_x += p[P_CDRIVE + j] * f[X0 + j]
        f_drive = t_motor + c_x + d_wind * t_wind
        v_old = f[X0 + i_vel]
        v_bore_old = f[X0 + i_bvel]
        held = False
        fric = 0.0
        if stuck:
            if abs(f_drive) <= cap_s or (stop_side * f_drive > 0.0):
                held = True
            else:
                stuck = False
                stop_side = 0
                fric = -math.copysign(kinetic, f_drive)
        elif v_old != 0.0:
            fric = -math.copysign(kinetic, v_old)
        else:
            fric = -math.copysign(min(kinetic, abs(f_drive)), f_drive)
        if held:
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += s[S_ADC + NX * i + j] * f[X0 + j]
                xn[i] = acc + s[S_BWC + i] * t_wind
            for i in range(n):
                f[X0 + i] = xn[i]
            f[X0 + i_vel] = 0.0
        else:
            u_d = t_motor + fric
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += s[S_AD + NX * i + j] * f[X0 + j]
                xn[i] = acc + s[S_BD + i] * u_d + s[S_BW + i] * t_wind
            for i in range(n):
                f[X0 + i] = xn[i]
            # friction cannot reverse the motion: at a zero crossing the body sticks
            if cap_s > 0.0 and fric != 0.0 and f[X0 + i_vel] * fric > 0.0:
                f[X0 + i_vel] = 0.0
                stuck = True
            # 5. hard stops: inelastic on the drive body; the structure keeps moving
            pos = f[X0 + i_pos]
            if pos > hi or pos < lo:
                f[X0 + i_pos] = min(max(pos, lo), hi)
                f[X0 + i_vel] = 0.0
                if n == 2:
                    f[X0 + i_bvel] = 0.0
                stuck = True
                stop_side = 1 if pos > hi else -1
        # 6. boresight acceleration, gust and wind for the next step
        accel = (f[X0 + i_bvel] - v_bore_old) / h
        g = 0.0
        if gust_on:
            g = ou_step(gust, ga, gb, nz[npos])
            gust = g
            npos += 1
        wind = mean_wind + wind_sign * g
    iv[I_POWER_ON] = 1 if (power and not cut) else 0
    iv[I_BRAKES_SET] = 1 if _brakes(brakes_set or cut, brake_fault) else 0
    f[F_RATE_INT] = rate_int
    f[F_CUR] = c0
    f[F_CUR + 1] = c1
    iv[I_LIMITED] = limited
    f[F_GAP] = gap0
    f[F_GAP + 1] = gap1
    f[F_GAPV] = gv0
    f[F_GAPV + 1] = gv1
    iv[I_CONTACT] = con0
    iv[I_CONTACT + 1] = con1
    f[F_TH], f[F_TH + 1], f[F_TH + 2], f[F_TH + 3], f[F_TH + 4], f[F_TH + 5] = \
        sl0, sl1, fa0, fa1, re0, re1
    f[F_WIND] = wind
    f[F_GUST] = gust
    iv[I_NPOS] = npos
    iv[I_STUCK] = 1 if stuck else 0
    iv[I_STOP_SIDE] = stop_side
    f[F_ACCEL] = accel


@njit(cache=True)
def run_plant(fs, par, iv, hs, noise, n, slot):
    """Advance both axes of one antenna by ``n`` internal steps of ``hs[:, slot]``.

    The axes are independent (own state, own gust draws), so each runs its ``n`` steps in
    turn: the same numbers as interleaving them.
    """
    for k in range(2):
        _axis_run(fs[k], par[k], iv[k], hs[k, slot], noise[k], n)


@njit(cache=True)
def run_bank(fs, par, iv, hs, noise, n, slot):
    """:func:`run_plant` for every antenna of stacked arrays (leading index), in turn."""
    for a in range(fs.shape[0]):
        run_plant(fs[a], par[a], iv[a], hs[a], noise[a], n, slot)


@njit(cache=True, parallel=True)
def run_bank_parallel(fs, par, iv, hs, noise, n, slot):
    """:func:`run_bank` with the antennas spread over threads (numba prange)."""
    for a in prange(fs.shape[0]):
        run_plant(fs[a], par[a], iv[a], hs[a], noise[a], n, slot)


@njit(cache=True, inline='always')
def _switch(raw, mode):
    """A limit switch's reading: the raw state unless stuck open / closed."""
    if mode == SWITCH_OK:
        return raw
    return mode == SWITCH_STUCK_CLOSED


@njit(cache=True, inline='always')
def _brakes(commanded_set, fault):
    """Whether the brakes are set: as commanded unless an injected fault holds them."""
    if fault == BRAKE_STUCK_SET:
        return True
    if fault == BRAKE_STUCK_RELEASED:
        return False
    return commanded_set


@njit(cache=True)
def sensor_read(f, p, iv, sn):
    """Sample one axis' measurements (AxisSensorReading fields after time_s and axis).

    Consumes three draws of ``sn`` (tach, current 1, current 2). Returns (counts,
    decoded_rad, overlap_bits, tach_rad_s, (i0, i1), (temp0_k, temp1_k), (overload0,
    overload1), brake_set, power_on, current_limited, (upper1, upper2), (lower1, lower2),
    stow).
    """
    angle, rate = shaft(f, p, iv)
    counts, decoded, bits = encode(angle, iv[I_BITS], iv[I_AZIMUTH] != 0)
    pos = iv[I_SPOS]
    iv[I_SPOS] = pos + 3
    cn = p[P_CURRENT_NOISE]
    th = f[F_TH:F_TH + 6]
    amb = p[P_AMBIENT]
    rise = p[P_RISE]
    ts = p[P_TRIP_SLOW]
    tf = p[P_TRIP_FAST]
    tr = p[P_TRIP_REPEAT]
    up = angle >= p[P_UPPER]
    low = angle <= p[P_LOWER]
    up2 = angle >= p[P_UPPER] + p[P_SPREAD]
    low2 = angle <= p[P_LOWER] - p[P_SPREAD]
    tach = 0.0 if iv[I_TACH_LOST] != 0 else rate + p[P_TACH_NOISE] * sn[pos]
    return (counts, decoded, bits, tach,
            (f[F_CUR] + cn * sn[pos + 1], f[F_CUR + 1] + cn * sn[pos + 2]),
            (thermal_temperature(th, 0, amb, rise), thermal_temperature(th, 1, amb, rise)),
            (thermal_overload(th, 0, ts, tf, tr), thermal_overload(th, 1, ts, tf, tr)),
            iv[I_BRAKES_SET] != 0, iv[I_POWER_ON] != 0, iv[I_LIMITED] != 0,
            (_switch(up, iv[I_SWITCH]), _switch(up2, iv[I_SWITCH + 1])),
            (_switch(low, iv[I_SWITCH + 2]), _switch(low2, iv[I_SWITCH + 3])),
            iv[I_STOW] != 0)


@njit(cache=True)
def read_into(f, p, iv, sn, out):
    """:func:`sensor_read` into the float row ``out`` (R_* layout)."""
    (counts, decoded, bits, tach, cur, temp, ovl, brake, power, limited, up, low,
     stow) = sensor_read(f, p, iv, sn)
    out[R_COUNTS] = counts
    out[R_ANGLE] = decoded
    out[R_OVERLAP] = bits
    out[R_TACH] = tach
    out[R_CUR0] = cur[0]
    out[R_CUR1] = cur[1]
    out[R_TEMP0] = temp[0]
    out[R_TEMP1] = temp[1]
    out[R_OVL0] = ovl[0]
    out[R_OVL1] = ovl[1]
    out[R_BRAKE] = brake
    out[R_POWER] = power
    out[R_LIMITED] = limited
    out[R_UP0] = up[0]
    out[R_UP1] = up[1]
    out[R_LOW0] = low[0]
    out[R_LOW1] = low[1]
    out[R_STOW] = stow


@njit(cache=True, inline='always')
def _exchange_check(iv, noise, snoise, drv, n):
    """0 if one exchange of ``n`` steps can run; 2 on a non-finite drive input, 1 when a
    draw buffer is short (the plant refills it and calls again). Changes nothing."""
    for k in range(2):
        if not (math.isfinite(drv[k, D_RATE]) and math.isfinite(drv[k, D_IFF])):
            return 2
    for k in range(2):
        if iv[k, I_GUST] != 0 and iv[k, I_NPOS] + n > noise.shape[1]:
            return 1
        if iv[k, I_SPOS] + 3 > snoise.shape[1]:
            return 1
    return 0


@njit(cache=True, inline='always')
def _exchange(fs, par, iv, hs, noise, snoise, drv, n, slot, out):
    for k in range(2):
        d = drv[k]
        iv[k, I_POWER_CMD] = 1 if d[D_POWER] != 0.0 else 0
        iv[k, I_RELEASE_CMD] = 1 if d[D_RELEASE] != 0.0 else 0
        iv[k, I_CURRENT_MODE] = 0
        fs[k, F_RATE_CMD] = d[D_RATE]
        fs[k, F_IFF] = d[D_IFF]
    run_plant(fs, par, iv, hs, noise, n, slot)
    for k in range(2):
        read_into(fs[k], par[k], iv[k], snoise[k], out[k])


@njit(cache=True)
def exchange_plant(fs, par, iv, hs, noise, snoise, drv, n, slot, out):
    """One loop sample of one antenna: hold ``drv`` (2 x ND), run ``n`` steps, read ``out``.

    ``drv[k]`` = (power_on, brakes_released, rate_command_rad_s, current_feedforward_a)
    of axis k, held in rate mode as ``AntennaPlant.set_drive`` does; ``out[k]`` receives
    the axis' sensor reading (R_* layout) after the steps. Returns 0, or the refusal code
    of :func:`_exchange_check` with nothing changed.
    """
    code = _exchange_check(iv, noise, snoise, drv, n)
    if code == 0:
        _exchange(fs, par, iv, hs, noise, snoise, drv, n, slot, out)
    return code


@njit(cache=True)
def exchange_bank(fs, par, iv, hs, noise, snoise, drv, n, slot, out):
    """:func:`exchange_plant` for every antenna of stacked arrays, all or none."""
    for a in range(fs.shape[0]):
        code = _exchange_check(iv[a], noise[a], snoise[a], drv[a], n)
        if code != 0:
            return code
    for a in range(fs.shape[0]):
        _exchange(fs[a], par[a], iv[a], hs[a], noise[a], snoise[a], drv[a], n, slot, out[a])
    return 0


@njit(cache=True, parallel=True)
def exchange_bank_parallel(fs, par, iv, hs, noise, snoise, drv, n, slot, out):
    """:func:`exchange_bank` with the antennas spread over threads (numba prange)."""
    for a in range(fs.shape[0]):
        code = _exchange_check(iv[a], noise[a], snoise[a], drv[a], n)
        if code != 0:
            return code
    for a in prange(fs.shape[0]):
        _exchange(fs[a], par[a], iv[a], hs[a], noise[a], snoise[a], drv[a], n, slot, out[a])
    return 0


@njit(cache=True)
def truth_readout(fs, par, iv):
    """PlantTruthState fields after time_s: shafts, boresights, rates, accels, winds."""
    a0, _ = shaft(fs[0], par[0], iv[0])
    e0, _ = shaft(fs[1], par[1], iv[1])
    return (a0, e0, fs[0, X0 + iv[0, I_IBORE]], fs[1, X0 + iv[1, I_IBORE]],
            fs[0, X0 + iv[0, I_IBVEL]], fs[1, X0 + iv[1, I_IBVEL]],
            fs[0, F_ACCEL], fs[1, F_ACCEL], fs[0, F_WIND], fs[1, F_WIND])
