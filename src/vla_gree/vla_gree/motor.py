"""GREE brushless DC torque motor (report Eq. 6, Table 2).

Eq. 6: tau = (k_t/l)(v - k_v s beta_rel) / (s + r/l), i.e. l di/dt = v - r i - k_v w_rel,
tau = k_t i, with w_rel the rotor rate relative to the stator (the GREE case).  With
``drive='current'`` an ideal current amplifier sets i = v/r: the same static torque gain
k_t/r as the reduced-order design (Eq. 11-12), without the coil pole r/l = 555.6 rad/s that
makes the Eq. 12 design unstable (see controller.py) and without back-emf damping.
"""

from vla_gree.params import MotorParams


class Motor:
    """Voltage or current driven torque motor with a supply limit."""

    def __init__(self, params: MotorParams):
        """Keep the parameters; the state (current) lives in the emulator's state vector."""
        self.p = params

    def current_command(self, v_cmd_v: float):
        """Current-drive mode: (current [A], saturated) for a PID output [V], i = v/r."""
        i = v_cmd_v / self.p.r_ohm
        i_max = self.p.i_max_a
        if i > i_max:
            return i_max, True
        if i < -i_max:
            return -i_max, True
        return i, False

    def current_rate(self, v_cmd_v: float, i_a: float, w_rel_rad_s: float):
        """Voltage-drive mode: (di/dt [A/s], saturated) from Eq. 6 with v clipped to v_max."""
        v_max = self.p.v_max_v
        sat = abs(v_cmd_v) > v_max
        v = max(-v_max, min(v_max, v_cmd_v))
        return (v - self.p.r_ohm * i_a - self.p.k_v_v_s_rad * w_rel_rad_s) / self.p.l_h, sat

    def torque(self, i_a: float) -> float:
        """Motor torque [N m] = k_t i (Eq. 6)."""
        return self.p.k_t_n_m_a * i_a
