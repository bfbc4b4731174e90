"""The plant's injectable hardware faults: one table, the parser of their text form, and the
sensor faults applied to a reading (pure, no ROS).

Each fault is ``axis.part:mode[:value]`` (the plant node's ``faults`` parameter, the fault
scenarios): for example ``az.encoder:stuck``, ``el.encoder:jump:0.5`` (a 0.5 deg jump),
``az.tach:lost``, ``el.brake:stuck_set``. ``axis.part:ok`` clears that part's fault. The
limit switches keep their own form (``switch_faults``: ``az.upper.0:stuck_open``).

Where each acts:

- in the drive (kernel.py, so the drive's analog rate loop and brakes see them):
  ``tach:lost`` (the tachometer signal reads zero; the rate loop runs open, the drive's
  overspeed trip has its own sensing), ``brake:stuck_set`` / ``brake:stuck_released``
  (a brake that fails to release / to set), ``supply:lost`` (drive power lost: no
  current, the spring-set brakes engage);
- in the reading (:class:`SensorFaults`): ``encoder:stuck`` (the count freezes),
  ``encoder:jump`` (an offset of ``value`` deg), ``encoder:noisy`` (Gaussian noise of
  ``value`` deg rms), ``encoder:lost`` (no reading: the angle reads NaN, the word and
  the overlap bits 0), ``current:full_scale`` (both motor currents read the sensors' full
  scale, twice the current limit);
- in the motors' thermal model: ``motor:hot`` (both windings at the steady heat of
  ``value`` per-unit heating, by default 2.25, that of 150 % current held: past the
  thermal trip of spec 3.2.7.1.1).
"""

import math
from dataclasses import dataclass
from typing import Dict, List, NamedTuple, Optional

import numpy as np

from vla_plant import kernel as K

AXES = ('az', 'el')
HOT_LOAD = 2.25        # [1] per-unit heating of 150 % current held (thermal.Q_150)


class FaultKind(NamedTuple):
    """One part's fault modes: names, whether a value is needed, its unit, what it does."""

    modes: tuple
    needs_value: tuple        # modes whose value is required
    unit: str
    text: str


FAULT_KINDS: Dict[str, FaultKind] = {
    'encoder': FaultKind(('ok', 'stuck', 'jump', 'noisy', 'lost'), ('jump', 'noisy'), 'deg',
                         'stuck: the count freezes; jump: an offset of value deg; noisy: '
                         'noise of value deg rms; lost: no reading (the angle NaN, the '
                         'word 0)'),
    'tach': FaultKind(('ok', 'lost'), (), '', 'lost: the tachometer signal reads zero'),
    'current': FaultKind(('ok', 'full_scale'), (), '',
                         'full_scale: both motor currents read twice the current limit'),
    'brake': FaultKind(('ok', 'stuck_set', 'stuck_released'), (), '',
                       'stuck_set: fails to release; stuck_released: fails to set'),
    'supply': FaultKind(('ok', 'lost'), (), '', 'lost: the drive power supply fails'),
    'motor': FaultKind(('ok', 'hot'), (), 'per-unit heating',
                       'hot: both windings at the heat of value per unit (default 2.25: '
                       '150 % current held)'),
}


@dataclass(frozen=True)
class Fault:
    """One injected fault (see the module docstring)."""

    axis: str
    part: str
    mode: str
    value: float = math.nan

    def __post_init__(self):
        """Refuse an unknown axis, part or mode, or a missing or non-finite value."""
        if self.axis not in AXES:
            raise ValueError(f'fault axis {self.axis!r} not one of {", ".join(AXES)}')
        kind = FAULT_KINDS.get(self.part)
        if kind is None:
            raise ValueError(f'fault part {self.part!r} not one of {", ".join(FAULT_KINDS)}')
        if self.mode not in kind.modes:
            raise ValueError(f'{self.part} fault mode {self.mode!r} not one of '
                             f'{", ".join(kind.modes)}')
        if self.mode in kind.needs_value and not math.isfinite(self.value):
            raise ValueError(f'{self.part}:{self.mode} needs a finite value [{kind.unit}]')

    def text(self) -> str:
        """The fault in its text form."""
        v = f':{self.value:g}' if math.isfinite(self.value) else ''
        return f'{self.axis}.{self.part}:{self.mode}{v}'


def parse_faults(text: str) -> List[Fault]:
    """Parse ``'az.encoder:stuck, el.encoder:jump:0.5'`` into faults.

    Raises
    ------
    ValueError
        Naming the offending entry and the accepted form.
    """
    out = []
    for item in filter(None, (s.strip() for s in text.split(','))):
        fields = item.split(':')
        where = fields[0].split('.')
        if len(where) != 2 or len(fields) not in (2, 3):
            raise ValueError(f'fault {item!r} is not axis.part:mode[:value] (parts: '
                             f'{", ".join(FAULT_KINDS)})')
        try:
            value = float(fields[2]) if len(fields) == 3 else math.nan
        except ValueError:
            raise ValueError(f'fault {item!r}: value {fields[2]!r} is not a number') from None
        try:
            out.append(Fault(where[0], where[1], fields[1], value))
        except ValueError as exc:
            raise ValueError(f'fault {item!r}: {exc}') from None
    return out


class SensorFaults:
    """The reading-side faults of both axes, applied to the plant's reading rows.

    Rows are the kernel's R_* reading rows; only axes with a fault are touched, so a plant
    without faults reads exactly as before (``active`` is False and nobody calls
    :meth:`apply`).
    """

    def __init__(self, seed: int):
        """Build with no faults; ``seed`` seeds the noisy encoder's own Generator."""
        self._rng = np.random.default_rng(seed)
        self._encoder: Dict[int, tuple] = {}       # axis index -> (mode, value [rad])
        self._held: Dict[int, tuple] = {}          # stuck: (counts, angle, overlap)
        self._current: Dict[int, float] = {}       # full scale [A]
        self.active = False

    def set_encoder(self, k: int, mode: str, value_rad: float) -> None:
        """Set axis ``k``'s encoder fault (``'ok'`` clears it)."""
        self._held.pop(k, None)
        if mode == 'ok':
            self._encoder.pop(k, None)
        else:
            self._encoder[k] = (mode, value_rad)
        self.active = bool(self._encoder or self._current)

    def set_current(self, k: int, full_scale_a: Optional[float]) -> None:
        """Make axis ``k``'s current sensors read ``full_scale_a`` (None clears it)."""
        if full_scale_a is None:
            self._current.pop(k, None)
        else:
            self._current[k] = full_scale_a
        self.active = bool(self._encoder or self._current)

    def apply(self, rows: list, encode) -> list:
        """Apply the faults to both axes' ``rows`` in place and return them.

        ``encode(angle_rad, k)`` returns (counts, decoded_rad, overlap_bits) of axis ``k``'s
        encoder.
        """
        for k in set(self._encoder) | set(self._current):
            self.apply_row(k, rows[k], encode)
        return rows

    def apply_row(self, k: int, row: list, encode) -> None:
        """Apply axis ``k``'s faults to its reading ``row`` (kernel R_* layout) in place."""
        fault = self._encoder.get(k)
        if fault is not None:
            mode, value = fault
            if mode == 'lost':
                row[K.R_COUNTS], row[K.R_ANGLE], row[K.R_OVERLAP] = 0, math.nan, 0
            elif mode == 'stuck':
                held = self._held.setdefault(k, (row[K.R_COUNTS], row[K.R_ANGLE],
                                                 row[K.R_OVERLAP]))
                row[K.R_COUNTS], row[K.R_ANGLE], row[K.R_OVERLAP] = held
            else:
                shift = value if mode == 'jump' else value * self._rng.standard_normal()
                row[K.R_COUNTS], row[K.R_ANGLE], row[K.R_OVERLAP] = encode(
                    row[K.R_ANGLE] + shift, k)
        full_scale = self._current.get(k)
        if full_scale is not None:
            row[K.R_CUR0] = row[K.R_CUR1] = full_scale
