"""Disturbances of the GREE: antenna vibration stand-in and elevation jitter (report Sec. IV).

The measured DSS-14 vibration (Fig. 12) is not in the text; the stand-in is documented in
:class:`vla_gree.params.DisturbanceParams`: a random-phase multisine per axis, amplitudes
shaped by a structural mode, total rms ``vib_rms_m_s2``.  A multisine is exact at any time,
so RK4 stages see the true input, and its spectrum is known line by line for tests.
"""

import math

import numpy as np

from vla_gree.kernels import jitter, multisine, multisine_many
from vla_gree.params import DisturbanceParams


class Vibration:
    """Mount acceleration (x0'', y0'') [m/s^2] of Eq. 5 (the primed terms)."""

    def __init__(self, params: DisturbanceParams, rng: np.random.Generator):
        """Draw the phases; compute the line frequencies and amplitudes."""
        n = int(params.vib_lines)
        f = np.geomspace(params.vib_f_lo_hz, params.vib_f_hi_hz, n)
        df = np.gradient(f) if n > 1 else np.ones(1)
        r = f / params.vib_mode_hz
        shape = 1.0 / np.abs(1.0 - r * r + 2j * params.vib_mode_zeta * r)
        amp = shape * np.sqrt(df)                   # lines sample a continuous PSD ~ |H|^2
        rms_unit = math.sqrt(float(np.sum(amp * amp)) / 2.0)
        self.amp_m_s2 = amp * (params.vib_rms_m_s2 / rms_unit)
        self.omega_rad_s = 2.0 * np.pi * f
        self.phase_rad = rng.uniform(0.0, 2.0 * np.pi, size=(2, n))
        self.active = params.vib_rms_m_s2 > 0.0

    def at(self, t_s: float):
        """(x0'', y0'') [m/s^2] at time ``t_s`` [s]."""
        if not self.active:
            return 0.0, 0.0
        return multisine(float(t_s), self.omega_rad_s, self.phase_rad, self.amp_m_s2)

    def at_many(self, t_s: np.ndarray) -> np.ndarray:
        """(len(t), 2) array of accelerations [m/s^2] at times ``t_s`` [s]."""
        t = np.ascontiguousarray(t_s, dtype=float).ravel()
        if not self.active:
            return np.zeros((t.size, 2))
        return multisine_many(t, self.omega_rad_s, self.phase_rad, self.amp_m_s2)


class Jitter:
    """Elevation jitter A sin(2 pi f t) and its two derivatives (report Sec. IV)."""

    def __init__(self, params: DisturbanceParams):
        """Amplitude [rad] and frequency [Hz] from the parameters."""
        self.a = float(params.jitter_amplitude_rad)
        self.w = 2.0 * math.pi * float(params.jitter_hz)

    def at(self, t_s: float):
        """(eps [rad], eps' [rad/s], eps'' [rad/s^2]) added to the elevation at ``t_s``."""
        return jitter(self.a, self.w, float(t_s))
