"""The pointing model: TPOINT terms of an alt-az mount, applied to the commanded az/el.

Pure core (no rclpy). A real antenna points off by tens of arcseconds: encoder zero
offsets, a tilted azimuth axis, non-perpendicular axes, collimation, tube flexure, encoder
eccentricity. The model says, for a sky direction (A, E), the encoder angles that point the
beam there (TPOINT's convention, from the observed place to the mount):

    A_encoder = A + dA(A, E),    E_encoder = E + dE(A, E)

with dA, dE linear in the terms (:data:`TERMS`, each a pair of basis functions):

    IA    azimuth index error               dA = -IA
    IE    elevation index error             dE = +IE
    CA    collimation (beam left-right)     dA = -CA / cos E
    NPAE  az/el axes non-perpendicular      dA = -NPAE tan E
    AN    azimuth axis tilted north         dA = -AN sin A tan E,  dE = -AN cos A
    AW    azimuth axis tilted west          dA = -AW cos A tan E,  dE = +AW sin A
    TF    tube flexure                      dE = -TF cos E
    ACES  azimuth encoder eccentricity      dA = +ACES sin A
    ACEC  azimuth encoder eccentricity      dA = +ACEC cos A
    ECES  elevation encoder eccentricity    dE = +ECES sin E

(the elevation encoder's cosine eccentricity, ECEC, has TF's signature cos E and is not a
separate term). Angles are axis angles: a track over the top (E > 90 deg) uses the same
formulas with E beyond the zenith. The plant (``vla_plant.mount``) builds the same errors
from the mount's geometry, exactly; these are their first-order forms.

The model file (YAML, arcseconds at the user's edge)::

    version: fit of bag pointing_run (30 sources)
    terms_arcsec: {IA: 12.1, IE: -30.4, ...}

Unknown terms, non-finite values and a missing version are refused with the reason.
"""

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, Mapping, Tuple

import numpy as np
import yaml

from vla_common.units import ARCSEC_RAD

ARCSEC = ARCSEC_RAD                   # [rad] one arcsecond (the fit and the run use it)


# name -> (dA basis, dE basis, what it is): dA = sum_k p_k fA_k(A, E), dE likewise
TERMS: Dict[str, Tuple[Callable, Callable, str]] = {
    'IA': (lambda a, e: -1.0, lambda a, e: 0.0, 'azimuth index error'),
    'IE': (lambda a, e: 0.0, lambda a, e: 1.0, 'elevation index error'),
    'CA': (lambda a, e: -1.0 / np.cos(e), lambda a, e: 0.0, 'collimation error'),
    'NPAE': (lambda a, e: -np.tan(e), lambda a, e: 0.0, 'az/el axes non-perpendicular'),
    'AN': (lambda a, e: -np.sin(a) * np.tan(e), lambda a, e: -np.cos(a),
           'azimuth axis tilted north'),
    'AW': (lambda a, e: -np.cos(a) * np.tan(e), lambda a, e: np.sin(a),
           'azimuth axis tilted west'),
    'TF': (lambda a, e: 0.0, lambda a, e: -np.cos(e), 'tube flexure'),
    'ACES': (lambda a, e: np.sin(a), lambda a, e: 0.0, 'azimuth encoder eccentricity (sin)'),
    'ACEC': (lambda a, e: np.cos(a), lambda a, e: 0.0, 'azimuth encoder eccentricity (cos)'),
    'ECES': (lambda a, e: 0.0, lambda a, e: np.sin(e), 'elevation encoder eccentricity (sin)'),
}
TERM_NAMES = tuple(TERMS)


def design_matrix(az_rad, el_rad, names=TERM_NAMES) -> Tuple[np.ndarray, np.ndarray]:
    """The basis functions of ``names`` at (az, el) [rad]: (dA rows, dE rows), each of
    shape (len(az), len(names)); the model's (dA, dE) are these times the term vector."""
    a = np.atleast_1d(np.asarray(az_rad, dtype=float))
    e = np.atleast_1d(np.asarray(el_rad, dtype=float))
    shape = np.broadcast(a, e).shape
    fa = np.stack([np.broadcast_to(TERMS[n][0](a, e), shape) for n in names], axis=-1)
    fe = np.stack([np.broadcast_to(TERMS[n][1](a, e), shape) for n in names], axis=-1)
    return fa, fe


@dataclass(frozen=True)
class PointingModel:
    """A set of TPOINT terms [rad] and the version that names where they come from.

    Attributes
    ----------
    terms_rad : mapping
        Term name (:data:`TERM_NAMES`) -> value [rad]; absent terms are 0.
    version : str
        Free text naming the model (the fit, its bag and date); '' for no model.
    """

    terms_rad: Mapping[str, float] = field(default_factory=dict)
    version: str = ''

    def __post_init__(self):
        """Refuse unknown terms and non-finite or implausible (> 1 deg) values."""
        for name, value in self.terms_rad.items():
            if name not in TERMS:
                raise ValueError(f'unknown pointing term {name!r} (known: '
                                 f'{", ".join(TERM_NAMES)})')
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or abs(value) > math.radians(1.0):
                raise ValueError(f'pointing term {name} = {value!r} rad must be finite and '
                                 'within 1 deg')
        if not isinstance(self.version, str):
            raise ValueError(f'version {self.version!r} must be text')

    @property
    def empty(self) -> bool:
        """True when every term is zero (commands pass unchanged)."""
        return not any(self.terms_rad.values())

    def offsets(self, az_rad, el_rad) -> Tuple[np.ndarray, np.ndarray]:
        """(dA, dE) [rad] at sky (az, el) [rad] (arrays or scalars)."""
        names = [n for n, v in self.terms_rad.items() if v]
        a = np.asarray(az_rad, dtype=float)
        e = np.asarray(el_rad, dtype=float)
        if not names:
            return np.zeros(np.broadcast(a, e).shape), np.zeros(np.broadcast(a, e).shape)
        p = np.array([self.terms_rad[n] for n in names])
        fa, fe = design_matrix(a, e, names)
        shape = np.broadcast(a, e).shape
        return (fa @ p).reshape(shape), (fe @ p).reshape(shape)

    def encoder_state(self, az, el):
        """Correct sky axis states into encoder states.

        ``az`` and ``el`` are (position [rad], rate [rad/s], acceleration [rad/s^2]) of the
        axis angles that would point an ideal mount at the source; returns the same for
        the encoders. The rate gets the chain rule of the offsets (their partials by
        central differences); the acceleration is left as it is (the correction's share of
        it is below 1e-3 of the track's own).
        """
        (pa, va, aa), (pe, ve, ae) = az, el
        da, de = self.offsets(pa, pe)
        h = 1e-5
        da_a, de_a = self.offsets(pa + h, pe)
        da_b, de_b = self.offsets(pa - h, pe)
        da_c, de_c = self.offsets(pa, pe + h)
        da_d, de_d = self.offsets(pa, pe - h)
        va_m = va + ((da_a - da_b) * va + (da_c - da_d) * ve) / (2 * h)
        ve_m = ve + ((de_a - de_b) * va + (de_c - de_d) * ve) / (2 * h)
        return (pa + da, va_m, aa), (pe + de, ve_m, ae)

    def terms_arcsec(self) -> Dict[str, float]:
        """Every term [arcsec], in :data:`TERM_NAMES` order."""
        return {n: float(self.terms_rad.get(n, 0.0)) / ARCSEC for n in TERM_NAMES}

    def describe(self) -> str:
        """One line: the version and the non-zero terms in arcsec."""
        words = ' '.join(f'{n}={v:+.1f}"' for n, v in self.terms_arcsec().items() if v)
        return f'{self.version or "(no version)"}: {words or "all terms zero"}'

    # ---- the file ------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d) -> 'PointingModel':
        """Build from the file's mapping (``version``, ``terms_arcsec``); ValueError says
        what is wrong."""
        if not isinstance(d, dict):
            raise ValueError('a pointing model file holds a mapping with version and '
                             'terms_arcsec')
        extra = set(d) - {'version', 'terms_arcsec', 'uncertainty_arcsec',
                          'residual_rms_arcsec', 'observations', 'not_determined'}
        if extra:
            raise ValueError(f'unknown keys {sorted(extra)} in the pointing model')
        version = d.get('version')
        if not isinstance(version, str) or not version.strip():
            raise ValueError('the pointing model needs a version (text naming its origin)')
        terms = d.get('terms_arcsec') or {}
        if not isinstance(terms, dict):
            raise ValueError('terms_arcsec must map term names to arcseconds')
        out = {}
        for name, value in terms.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f'pointing term {name} = {value!r} is not a number')
            out[str(name)] = float(value) * ARCSEC
        return cls(out, version.strip())

    @classmethod
    def load(cls, path) -> 'PointingModel':
        """Read a model file (YAML); OSError or ValueError name the file and the fault."""
        with open(path, encoding='utf-8') as f:
            try:
                data = yaml.safe_load(f)
            except yaml.YAMLError as exc:
                raise ValueError(f'{path}: not YAML: {exc}') from None
        try:
            return cls.from_dict(data)
        except ValueError as exc:
            raise ValueError(f'{path}: {exc}') from None

    def to_dict(self, **extra) -> dict:
        """The file's mapping (``extra`` keys: uncertainty_arcsec, residual_rms_arcsec ...)."""
        d = {'version': self.version,
             'terms_arcsec': {n: round(v, 3) for n, v in self.terms_arcsec().items()}}
        d.update(extra)
        return d


NO_MODEL = PointingModel()      # no pointing model: the axis angles are the sky's
