"""Time-optimal single-axis slews within velocity and acceleration limits (spec 3.2.7.1).

An axis is a double integrator with |v| <= v_max and |a| <= a_max (spec: 20 deg/min and
15 deg/min^2). The minimum-time path between two states (p0, v0) -> (p1, v1) is
bang-(coast)-bang: full acceleration towards a peak velocity, an optional cruise at v_max,
full acceleration to the final velocity (Pontryagin; e.g. Kroger, "On-line trajectory
generation", type II). A moving target x(t) is intercepted at the earliest time T with
t_min((p0, v0) -> (x(T), x'(T))) <= T - t0; from rest the reachable set only grows with time
(the axis may wait), so T is the first root of that inequality.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Phase:
    """A constant-acceleration piece of an axis trajectory."""

    t0_s: float        # [s] start time (absolute, same clock as the caller's)
    duration_s: float  # [s]
    p0_rad: float      # [rad] position at t0_s
    v0_rad_s: float    # [rad/s] velocity at t0_s
    a_rad_s2: float    # [rad/s^2] constant acceleration

    @property
    def t1_s(self):
        """End time [s]."""
        return self.t0_s + self.duration_s

    def state(self, t_s):
        """Position [rad], velocity [rad/s], acceleration [rad/s^2] at ``t_s`` (array ok)."""
        tau = np.asarray(t_s, dtype=float) - self.t0_s
        p = self.p0_rad + self.v0_rad_s * tau + 0.5 * self.a_rad_s2 * tau * tau
        v = self.v0_rad_s + self.a_rad_s2 * tau
        return p, v, np.full_like(p, self.a_rad_s2)


# [rad] an end position this near the direct velocity change's is that change (well below
# a 17-bit encoder count, 4.8e-5 rad)
_TIE_RAD = 1e-12


def _check_limits(v_max, a_max):
    if not (np.isfinite(v_max) and v_max > 0.0):
        raise ValueError(f'v_max={v_max} must be finite and > 0 rad/s')
    if not (np.isfinite(a_max) and a_max > 0.0):
        raise ValueError(f'a_max={a_max} must be finite and > 0 rad/s^2')


def min_time_phases(p0, v0, p1, v1, v_max, a_max, t0_s=0.0):
    """Minimum-time bang-(coast)-bang profile from (p0, v0) to (p1, v1).

    Parameters
    ----------
    p0, p1 : float
        Start and end positions [rad].
    v0, v1 : float
        Start and end velocities [rad/s]; |v| <= v_max (clipped otherwise).
    v_max : float
        Velocity limit [rad/s] (spec 3.2.7.1: 20 deg/min = 5.8178e-3 rad/s).
    a_max : float
        Acceleration limit [rad/s^2] (spec 3.2.7.1: 15 deg/min^2 = 7.2722e-5 rad/s^2).
    t0_s : float
        Start time [s] of the first phase.

    Returns
    -------
    list of Phase
        One to three phases (zero-length ones dropped); their durations sum to the minimum
        time.
    """
    _check_limits(v_max, a_max)
    v0 = float(np.clip(v0, -v_max, v_max))
    v1 = float(np.clip(v1, -v_max, v_max))
    d = float(p1 - p0)
    # Displacement while changing the velocity directly from v0 to v1 at full acceleration.
    d_direct = 0.5 * (v0 + v1) * abs(v1 - v0) / a_max
    if abs(d - d_direct) <= _TIE_RAD:
        # exactly that change: one phase (none if v0 == v1). The peak below takes the root
        # of sigma's sign, wrong here when both velocities are against sigma (from -v_max
        # to -v_max in place it gave 320 s, not 0: test_ephemeris_slew's property test)
        a = a_max if v1 >= v0 else -a_max
        t1, t2, t3 = abs(v1 - v0) / a_max, 0.0, 0.0
    else:
        sigma = 1.0 if d > d_direct else -1.0
        a = sigma * a_max
        # Peak velocity from d = (2 vp^2 - v0^2 - v1^2) / (2 sigma a); off the tie, the
        # choice of sigma makes |vp| >= |v0|, |v1| on the right side, so both
        # full-acceleration phases have t >= 0.
        vp2 = sigma * a_max * d + 0.5 * (v0 * v0 + v1 * v1)
        vp = sigma * np.sqrt(max(vp2, 0.0))
        if abs(vp) > v_max:
            vp = sigma * v_max
        t1 = max((vp - v0) / a, 0.0)
        t3 = max((vp - v1) / a, 0.0)
        d1 = v0 * t1 + 0.5 * a * t1 * t1
        d3 = vp * t3 - 0.5 * a * t3 * t3
        t2 = max((d - d1 - d3) / vp, 0.0) if vp != 0.0 else 0.0
    phases = []
    t, p, v = t0_s, float(p0), v0
    for dur, acc in ((t1, a), (t2, 0.0), (t3, -a)):
        if dur > 0.0:
            ph = Phase(t, dur, p, v, acc)
            phases.append(ph)
            p = p + v * dur + 0.5 * acc * dur * dur
            v = v + acc * dur
            t += dur
    return phases


def min_time(p0, v0, p1, v1, v_max, a_max):
    """Minimum slew time [s] from (p0, v0) to (p1, v1); see :func:`min_time_phases`."""
    return sum(ph.duration_s for ph in min_time_phases(p0, v0, p1, v1, v_max, a_max))


def rest_to_rest_time(distance_rad, v_max, a_max):
    """Closed-form rest-to-rest minimum time [s] for a move of ``distance_rad`` [rad].

    t = 2 sqrt(d / a) when d <= v^2 / a (no cruise), else d / v + v / a.
    """
    _check_limits(v_max, a_max)
    d = abs(distance_rad)
    if d <= v_max * v_max / a_max:
        return 2.0 * np.sqrt(d / a_max)
    return d / v_max + v_max / a_max


def intercept(p0, v0, t0_s, target, t_avail_s, t_last_s, v_max, a_max, step_s=5.0,
              tol_s=1e-6):
    """Earliest time-optimal intercept of a moving target.

    Parameters
    ----------
    p0, v0 : float
        Axis state at ``t0_s`` [rad, rad/s].
    t0_s : float
        Departure time [s].
    target : callable
        target(t_s) -> (position [rad], velocity [rad/s]) for scalar t.
    t_avail_s : float
        The target may only be joined at or after this time [s].
    t_last_s : float
        Give up if no intercept by this time [s].
    v_max, a_max : float
        Limits [rad/s], [rad/s^2].
    step_s : float
        Search step [s] before the bisection.
    tol_s : float
        Bisection tolerance [s]; joining the target at t_dep + t_min instead of T shifts the
        position by at most v * tol_s.

    Returns
    -------
    (t_join_s, phases) or None
        ``phases`` start at ``t0_s`` and end at the target state of ``t_join_s``. When the
        slew could be done before ``t_avail_s``, the axis first coasts at v0 (holds, from
        rest) so that it arrives at ``t_avail_s``.
    """
    t_start = max(t0_s, t_avail_s)

    def slack(t):
        x, xd = target(t)
        return min_time(p0, v0, x, xd, v_max, a_max) - (t - t0_s)

    if slack(t_start) <= 0.0:
        # Early: coast at v0 (hold, from rest) for tau, then slew to arrive exactly at
        # t_start. g(tau) = tau + t_min(after coasting) - (t_start - t0) is continuous with
        # g(0) <= 0 <= g(t_start - t0), so bisection finds the departure.
        x, xd = target(t_start)
        span = t_start - t0_s

        def g(tau):
            return tau + min_time(p0 + v0 * tau, v0, x, xd, v_max, a_max) - span

        lo, hi = 0.0, span
        while hi - lo > tol_s:
            mid = 0.5 * (lo + hi)
            if g(mid) <= 0.0:
                lo = mid
            else:
                hi = mid
        tau = lo
        ph = [Phase(t0_s, tau, p0, v0, 0.0)] if tau > 0.0 else []
        ph += min_time_phases(p0 + v0 * tau, v0, x, xd, v_max, a_max, t0_s + tau)
        return t_start, ph
    lo, t = t_start, t_start
    while t < t_last_s:
        t = min(t + step_s, t_last_s)
        if slack(t) <= 0.0:
            hi = t
            while hi - lo > tol_s:
                mid = 0.5 * (lo + hi)
                if slack(mid) <= 0.0:
                    hi = mid
                else:
                    lo = mid
            x, xd = target(hi)
            return hi, min_time_phases(p0, v0, x, xd, v_max, a_max, t0_s)
        lo = t
    return None
