"""Linear axis models of the three fidelities and their exact zero-order-hold discretisation.

All angles and torques are referred to the axis (gear output). Inputs u = [T_d, T_w]:
T_d the torque on the drive body (motors through the gears, friction, brakes), T_w the
wind torque on the antenna. The "drive body" is what the brakes, friction and hard stops
act on: the whole axis in the rigid model, the motor rotors (n theta_m = theta_1) in the
others.

- rigid (memo Eq. 1.16-1.20): x = [theta, omega]; J theta'' = T_d + T_w,
  J = J_a + 2 n^2 J_m (Eq. 1.17). Shaft = boresight = theta.
- flexible (memo Fig. 1.4-1.5, Eq. 1.35-1.38 with seed-reading's dots): x = [theta_m,
  omega_m, theta, omega]; J_M theta_m'' = T_d - T_c, J_a theta'' = T_w + T_c,
  T_c = K_s (theta_m - theta) + f (omega_m - omega), J_M = 2 n^2 J_m. Encoder and tach
  on the gear output (theta_m), boresight theta.
- geared (memo Eq. 1.45-1.48): x = [theta_m, omega_m, theta_2, theta, omega];
  J_M theta_m'' = T_d - K_g (theta_m - theta_2); massless gear-output node (Eq. 1.48)
  K_g (theta_m - theta_2) = K_s (theta_2 - theta) + f (theta_2' - omega);
  J_a theta'' = T_w + K_g (theta_m - theta_2) (Eq. 1.47). Encoder and tachometer on the
  gear output theta_2 (memo: "tachometer ... at the output of the gear train").
"""

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from vla_plant.params import AxisParams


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
    """Build the linear model of one axis (see the module docstring for the equations)."""
    Ja = p.inertia_kg_m2
    Ks = p.structure_stiffness_n_m_rad
    f = p.damping_n_m_s_rad
    if fidelity == 'rigid':
        J = p.rigid_inertia_kg_m2
        A = np.array([[0.0, 1.0], [0.0, 0.0]])
        B = np.array([[0.0, 0.0], [1.0 / J, 1.0 / J]])
        e0 = np.array([1.0, 0.0])
        e1 = np.array([0.0, 1.0])
        return LinearAxisModel(A, B, 0, 1, 0, 1, np.zeros(2), 1.0, e0, e1)
    Jm = p.motor_side_inertia_kg_m2
    if Jm <= 0.0:
        raise ValueError('motor_inertia_kg_m2 must be > 0 for the flexible and geared models')
    if fidelity == 'flexible':
        A = np.array([[0.0, 1.0, 0.0, 0.0],
                      [-Ks / Jm, -f / Jm, Ks / Jm, f / Jm],
                      [0.0, 0.0, 0.0, 1.0],
                      [Ks / Ja, f / Ja, -Ks / Ja, -f / Ja]])
        B = np.array([[0.0, 0.0], [1.0 / Jm, 0.0], [0.0, 0.0], [0.0, 1.0 / Ja]])
        c = np.array([-Ks, -f, Ks, f])
        return LinearAxisModel(A, B, 0, 1, 2, 3, c, 0.0, np.eye(4)[0], np.eye(4)[1])
    if fidelity == 'geared':
        if f <= 0.0:
            raise ValueError('structure_damping_ratio must be > 0 for the geared model '
                             '(the gear-output node of Eq. 1.48 is first order through f)')
        Kg = p.gear_stiffness_n_m_rad
        # theta_2' = omega + (K_g (theta_m - theta_2) - K_s (theta_2 - theta)) / f
        r2 = np.array([Kg / f, 0.0, -(Kg + Ks) / f, Ks / f, 1.0])
        A = np.array([[0.0, 1.0, 0.0, 0.0, 0.0],
                      [-Kg / Jm, 0.0, Kg / Jm, 0.0, 0.0],
                      r2,
                      [0.0, 0.0, 0.0, 0.0, 1.0],
                      [Kg / Ja, 0.0, -Kg / Ja, 0.0, 0.0]])
        B = np.array([[0.0, 0.0], [1.0 / Jm, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0 / Ja]])
        c = np.array([-Kg, 0.0, Kg, 0.0, 0.0])
        return LinearAxisModel(A, B, 0, 1, 3, 4, c, 0.0, np.eye(5)[2], r2.copy())
    raise ValueError(f'fidelity {fidelity!r} not one of rigid, flexible, geared')
