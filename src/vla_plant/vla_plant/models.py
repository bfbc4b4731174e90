"""Linear axis models of the three fidelities and their exact zero-order-hold discretisation.

The mechanics are the memo's, from their one home ``vla_common.memo`` (rigid Eq. 1.16-1.20,
flexible Eq. 1.35-1.38, geared Eq. 1.45-1.48), referred to the axis (gear output), inputs
u = [T_d, T_w]: T_d the torque on the drive body (motors through the gears, friction,
brakes), T_w the wind torque on the antenna. The "drive body" is what the brakes, friction
and hard stops act on: the whole axis in the rigid model, the motor rotors
(n theta_m = theta_1) in the others. The encoder and the tachometer sit on the gear output:
theta in the rigid model (shaft = boresight), theta_m in the flexible one (rigid gears),
the massless node theta_2 in the geared one (memo: "tachometer ... at the output of the
gear train").
"""

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from vla_common.memo import axis_mechanics

from vla_plant.params import FIDELITIES, AxisParams


@dataclass
class LinearAxisModel:
    """Continuous-time matrices and output maps of one axis at one fidelity."""

    A: np.ndarray          # state matrix
    B: np.ndarray          # input matrix, columns [T_d, T_w]
    i_pos: int             # index of the drive-body angle
    i_vel: int             # index of the drive-body rate
    i_bore: int            # index of the boresight angle
    i_bore_vel: int        # index of the boresight rate
    c_drive: np.ndarray    # structure torque on the drive body = c_drive . x
    d_wind: float          # share of the wind torque acting on the drive body
    shaft_pos: np.ndarray  # encoder (shaft) angle = shaft_pos . x
    shaft_vel: np.ndarray  # tachometer (shaft) rate = shaft_vel . x

    @property
    def n(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    def initial_state(self, angle_rad: float, wind_n_m: float = 0.0,
                      p: AxisParams = None) -> np.ndarray:
        """State at rest, drive body at ``angle_rad`` [rad], in static equilibrium with a
        wind torque ``wind_n_m`` [N m] held by the drive body (springs preloaded)."""
        x = np.zeros(self.n)
        for i in self.angle_indices:
            x[i] = angle_rad
        if wind_n_m and p is not None and self.n >= 4:
            ks = p.structure_stiffness_n_m_rad
            if self.n == 4:
                x[2] += wind_n_m / ks
            else:
                x[2] += wind_n_m / p.gear_stiffness_n_m_rad
                x[3] = x[2] + wind_n_m / ks
        return x

    @property
    def angle_indices(self):
        """Indices of the angle states."""
        return {2: (0,), 4: (0, 2), 5: (0, 2, 3)}[self.n]

    def discretise(self, h_s: float):
        """Exact ZOH of the free and the clamped (drive body held) systems.

        Returns
        -------
        (Ad, Bd, Adc, Bdc)
            x[k+1] = Ad x[k] + Bd u[k] free, Adc x + Bdc u with the drive body held.
        """
        return zoh(self.A, self.B, h_s) + zoh(*self.clamped(), h_s)

    def clamped(self):
        """Matrices with the drive body held (brake, stiction, stow pin, hard stop)."""
        A = self.A.copy()
        B = self.B.copy()
        for i in (self.i_pos, self.i_vel):
            A[i, :] = 0.0
            B[i, :] = 0.0
        return A, B


def zoh(A: np.ndarray, B: np.ndarray, h_s: float):
    """Exact zero-order-hold discretisation by the augmented matrix exponential.

    expm([[A, B], [0, 0]] h) = [[Ad, Bd], [0, I]].
    """
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = expm(M * h_s)
    return E[:n, :n].copy(), E[:n, n:].copy()


def build_model(p: AxisParams, fidelity: str) -> LinearAxisModel:
    """Build the linear model of one axis: the memo's mechanics (``vla_common.memo``,
    module docstring) with the plant's drive body, encoder and tachometer."""
    if fidelity not in FIDELITIES:
        raise ValueError(f'fidelity {fidelity!r} not one of rigid, flexible, geared')
    if fidelity != 'rigid' and p.motor_side_inertia_kg_m2 <= 0.0:
        raise ValueError('motor_inertia_kg_m2 must be > 0 for the flexible and geared models')
    if fidelity == 'geared' and p.structure_damper_n_m_s_rad <= 0.0:
        raise ValueError('structure_damping_ratio must be > 0 for the geared model '
                         '(the gear-output node of Eq. 1.48 is first order through f)')
    m = axis_mechanics(fidelity, p.axis_inertia_kg_m2, p.motor_side_inertia_kg_m2,
                       p.structure_stiffness_n_m_rad, p.structure_damper_n_m_s_rad,
                       p.gear_stiffness_n_m_rad)
    # the structure's torque on the drive body, J_M q'' = T_d + c_drive . x: its row of A
    # times J_M (= 1 / B[., T_d])
    c_drive = np.zeros(m.n)
    if fidelity != 'rigid':
        c_drive = m.a[m.i_drive_rate] / m.b[m.i_drive_rate, 0]
    return LinearAxisModel(m.a, m.b, m.i_drive, m.i_drive_rate, m.i_boresight,
                           m.i_boresight_rate, c_drive, 1.0 if fidelity == 'rigid' else 0.0,
                           m.unit_row(m.i_shaft), m.shaft_rate_row)
