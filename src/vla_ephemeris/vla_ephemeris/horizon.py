"""The horizon mask: the lowest elevation a source may be followed at, per azimuth.

Pure. Terrain, buildings or a radio-frequency keep-out make the usable horizon depend on
azimuth; the planner treats a source as up only above both the elevation travel limit and
the mask, and a fixed position below the mask is refused.
"""

import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class HorizonMask:
    """Minimum elevations (az [rad], el [rad]) at increasing sky azimuths in [0, 2 pi),
    linear in azimuth between them and around north; no points: no mask (0 everywhere)."""

    points: Tuple[Tuple[float, float], ...] = ()

    def __post_init__(self):
        """Validate the points; raise ValueError naming the bad one."""
        last = -1.0
        for az, el in self.points:
            if not (math.isfinite(az) and 0.0 <= az < TWO_PI and az > last):
                raise ValueError(f'horizon mask azimuth {math.degrees(az):.3f} deg: the '
                                 'azimuths must increase within [0, 360) deg')
            if not (math.isfinite(el) and 0.0 <= el < 0.5 * math.pi):
                raise ValueError(f'horizon mask elevation {math.degrees(el):.3f} deg at az '
                                 f'{math.degrees(az):.3f} deg outside [0, 90) deg')
            last = az

    @classmethod
    def from_degrees(cls, flat: Sequence[float]) -> 'HorizonMask':
        """From the user's flat list [az0, el0, az1, el1, ...] in degrees (the node's
        ``horizon_mask_deg``); [0, 0] (one point at 0 deg) is the flat horizon: no mask."""
        values = [float(v) for v in flat]
        if len(values) % 2:
            raise ValueError(f'horizon mask: {len(values)} numbers, expected az, el pairs')
        pts = tuple((math.radians(values[i]), math.radians(values[i + 1]))
                    for i in range(0, len(values), 2))
        if all(el == 0.0 for _, el in pts):
            pts = ()
        return cls(pts)

    def elevation(self, az_rad) -> np.ndarray:
        """The mask's minimum elevation [rad] at the sky azimuths ``az_rad`` (any wrap)."""
        az = np.mod(np.asarray(az_rad, dtype=float), TWO_PI)
        if not self.points:
            return np.zeros_like(az)
        xs, ys = zip(*self.points)
        return np.interp(az, xs, ys, period=TWO_PI)

    def describe(self) -> str:
        """The points in degrees, for reasons and logs."""
        return ', '.join(f'{math.degrees(a):.0f}:{math.degrees(e):.1f}' for a, e in self.points)
