"""PID null loop of the GREE (report Eq. 9-12) and its reduced-order plant (Fig. 10).

Reduced-order plant (Fig. 10): motor as a static torque gain k_t/r (its coil pole r/l is
dropped), accelerometer as the gain SF (its 2 kHz double pole dropped), back-emf and the
linearised bearing spring k = T_c/tau_c folded into the rotor:

    theta1/tau = k_r / (s^2 + 2 zeta wn s + wn^2),
    wn^2 = omega0^2 + k k_r,   2 zeta wn = k_r k_t k_v / r.

From Tables 1-2: wn = 32.20 rad/s (Fig. 10 prints 32.2: agrees) and zeta = 0.00184 (Fig. 10
prints 0.002: agrees to its one significant figure).

Seed disagreement (computed here, asserted in test_gree_controller.py): the reduced model
drops the coil pole r/l = 555.6 rad/s, which lies BELOW the 2 pi 500 = 3142 rad/s target
poles; with Eq. 6 restored (voltage drive) the Eq. 12 gains give closed-loop poles near
+590 +- 1920j rad/s, i.e. unstable.  The emulator therefore drives the motor from a current
amplifier by default (MotorParams.drive = 'current', torque = k_t v/r without the coil
pole: the same static gain k_t/r that Eq. 11-12 assume).
"""

from dataclasses import dataclass
import math

from vla_gree.params import GreeParams


@dataclass(frozen=True)
class ReducedPlant:
    """Reduced-order plant constants of Fig. 10 / Eq. 11."""

    k_r: float           # [1/(kg m^2)] rotor gain (Eq. 7)
    k: float             # [N m/rad] bearing spring T_c/tau_c (Eq. 9)
    wn_rad_s: float      # [rad/s] natural frequency (Fig. 10)
    zeta: float          # [-] damping ratio from back-emf (Fig. 10)
    loop_gain: float     # [1/(V s^2)...] k_t SF k_r / r, the common factor of Eq. 11-12


@dataclass(frozen=True)
class PidGains:
    """PID of Eq. 10, H(s) = b1 s + b0 + b_m1 / s, acting on the accelerometer volts."""

    b1_s: float          # [V/V s] derivative gain b_1 (Eq. 12)
    b0: float            # [V/V] proportional gain b_0 (Eq. 12)
    b_m1_per_s: float    # [V/(V s)] integral gain b_-1 (Eq. 12)


def reduced_plant(p: GreeParams, back_emf: bool = True) -> ReducedPlant:
    """Reduced-order plant of Fig. 10 from Tables 1-2.

    Parameters
    ----------
    p : GreeParams
        Emulator parameters.
    back_emf : bool
        Include the back-emf damping k_t k_v / r (voltage drive, as the report).  With an
        ideal current amplifier it is absent (zeta = 0).
    """
    m, mo = p.mass, p.motor
    k_r = m.k_r_per_kg_m2
    k = p.friction.k_n_m_rad
    wn = math.sqrt(m.omega0_rad_s ** 2 + k * k_r)
    damping = k_r * mo.k_t_n_m_a * mo.k_v_v_s_rad / mo.r_ohm if back_emf else 0.0
    zeta = damping / (2.0 * wn)
    gain = mo.k_t_n_m_a * p.accel.sf_v_rad * k_r / mo.r_ohm
    return ReducedPlant(k_r=k_r, k=k, wn_rad_s=wn, zeta=zeta, loop_gain=gain)


def design_pid(p: GreeParams, back_emf: bool = True) -> PidGains:
    """Pole placement of Eq. 12: closed loop (s + w1)(s + w2)(s + w3).

    Parameters
    ----------
    p : GreeParams
        Emulator parameters; the targets w1, w2, w3 [rad/s] are in ``p.controller``.
    back_emf : bool
        Passed to :func:`reduced_plant`.

    Returns
    -------
    PidGains
        Gains computed from the parameters (never typed in).
    """
    rp = reduced_plant(p, back_emf)
    c = p.controller
    w1, w2, w3 = c.w1_rad_s, c.w2_rad_s, c.w3_rad_s
    g = 1.0 / rp.loop_gain
    b1 = g * (w1 + w2 + w3 - 2.0 * rp.zeta * rp.wn_rad_s)
    b0 = g * (w1 * w2 + w1 * w3 + w2 * w3 - rp.wn_rad_s ** 2)
    bm1 = g * (w1 * w2 * w3)
    if b1 <= 0.0 or b0 <= 0.0:
        raise ValueError(f'pole targets w = ({w1}, {w2}, {w3}) rad/s give non-positive PID '
                         f'gains b1 = {b1}, b0 = {b0}: need sum(w) > 2 zeta wn and '
                         f'sum(wi wj) > wn^2 = {rp.wn_rad_s ** 2}')
    return PidGains(b1_s=b1, b0=b0, b_m1_per_s=bm1)


def error_tf_coefficients(p: GreeParams, gains: PidGains, back_emf: bool = True):
    """Numerator and denominator of Eq. 11, theta1/eps, highest power first.

    Returns
    -------
    tuple of list
        (num, den) with num = [k k_r, 0] and den the cubic of Eq. 11.
    """
    rp = reduced_plant(p, back_emf)
    g = rp.loop_gain
    den = [1.0,
           2.0 * rp.zeta * rp.wn_rad_s + g * gains.b1_s,
           g * gains.b0 + rp.wn_rad_s ** 2,
           g * gains.b_m1_per_s]
    return [rp.k * rp.k_r, 0.0], den
