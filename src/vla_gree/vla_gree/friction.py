"""Dahl solid friction with hysteresis on the encoder bearing (report Eq. 8-9, ref. [4]).

Eq. 8 is the closed-form solution of Dahl's model with material exponent i = 1,

    dT/dbeta = (sgn(beta') T_c - T) / tau_c * sgn(beta'),

for a monotonic excursion beta from the last reversal:

    T(beta) = sgn(beta') T_c + [T(0) - sgn(beta') T_c] exp(-|beta| / tau_c).

Because it is exact for any monotonic increment, the integrators apply it per sub-step or
input sample (``kernels.dahl``, which :meth:`DahlFriction.advance` calls): unconditionally
stable whatever the rate (the ODE form has the rate-dependent stiff eigenvalue
-|beta'|/tau_c).  The slope at a reversal is T_c/tau_c = k (Eq. 9).  Per increment d, Eq. 8
is the affine map T -> e T + sgn(d) T_c (1 - e) with e = exp(-|d|/tau_c).
"""

import math

from vla_gree.kernels import dahl
from vla_gree.params import FrictionParams


class DahlFriction:
    """Bearing friction torque state.

    ``beta`` is the bearing angle, case minus shaft (report: "beta = eps" when nulled); the
    torque ``torque_n_m`` acts on the rotor in the +theta direction (it drags the rotor
    along with the case).
    """

    def __init__(self, params: FrictionParams, torque0_n_m: float = 0.0):
        """Start at torque ``torque0_n_m`` [N m], |torque0| <= T_c."""
        if not math.isfinite(torque0_n_m) or abs(torque0_n_m) > params.t_c_n_m:
            raise ValueError(f'torque0_n_m = {torque0_n_m!r}: valid range '
                             f'[-{params.t_c_n_m}, {params.t_c_n_m}]')
        self.p = params
        self.torque_n_m = float(torque0_n_m)

    def advance(self, d_beta_rad: float) -> float:
        """Apply a monotonic bearing increment ``d_beta_rad`` [rad] (Eq. 8); return torque."""
        self.torque_n_m = dahl(self.torque_n_m, float(d_beta_rad), self.p.t_c_n_m,
                               1.0 / self.p.tau_c_rad)
        return self.torque_n_m

    @staticmethod
    def rate(params: FrictionParams, torque_n_m: float, beta_rate_rad_s: float) -> float:
        """Dahl ODE dT/dt [N m/s] (i = 1) at torque [N m] and bearing rate [rad/s]."""
        return (params.t_c_n_m * beta_rate_rad_s
                - torque_n_m * abs(beta_rate_rad_s)) / params.tau_c_rad
