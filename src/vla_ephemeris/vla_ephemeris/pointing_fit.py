"""Fit a pointing model to the observations of a pointing run.

    tools/vla-env python -m vla_ephemeris.pointing_fit BAG -o model.yaml [--plot res.png]

Reads every ``vla_interfaces/PointingObservation`` of the bag (``/pointing/observation``,
written by ``vla_bringup.pointing_run``). Each says, for a source at sky (A, E), how far
the beam was from it on the sky, (cross-elevation dA cos E, elevation dE), with the model
M0 then in force (its terms travel with the observation). To first order the encoders
were at the source plus M0's offsets and the beam sits at the encoders minus the true
ones, so the true model's offsets at the source are M0's minus the measured:

    cos E * sum_k p_k fA_k(A, E) = cos E * dA_M0(A, E) - cross_el_offset
            sum_k p_k fE_k(A, E) =         dE_M0(A, E) - el_offset

a linear least-squares problem in the terms p (``pointing_model.design_matrix``; both
equations in arcseconds on the sky, equal weights). scipy's SVD solves it; the terms'
uncertainties are the covariance s^2 (J^T J)^-1 with s the residual rms (a posteriori).
A term is flagged as not determined when the observations cannot separate it: it lies
in the design's null space (a degenerate term, e.g. ECEC beside TF), its uncertainty is
above ``--max-sigma-arcsec``, or it correlates with another above 0.99; a flagged term
keeps M0's value in the file written.

Prints each term with its uncertainty, the rms offset before and the residual after the
fit, writes the model file (``PointingModel`` YAML, loadable by the ephemeris' parameter
``pointing_model_file``) and a plot of the offsets and residuals against az and el.
"""

import argparse
from dataclasses import dataclass
import datetime
import math
import pathlib
import sys
from typing import Dict, List, Sequence

import numpy as np
import yaml

from .pointing_model import ARCSEC, PointingModel, TERM_NAMES, design_matrix

TOPIC_TYPE = 'vla_interfaces/msg/PointingObservation'
MAX_CORRELATION = 0.99


@dataclass(frozen=True)
class Observations:
    """The observations of a bag as arrays (SI units), with the model each was made with."""

    source: List[str]
    az_rad: np.ndarray
    el_rad: np.ndarray
    cross_el_offset_rad: np.ndarray
    el_offset_rad: np.ndarray
    noise_rad: np.ndarray
    applied: List[PointingModel]

    def __len__(self):
        return len(self.source)


@dataclass(frozen=True)
class Fit:
    """The result of :func:`fit` (angles in rad)."""

    model: PointingModel                 # the fitted model (flagged terms keep M0's values)
    sigma_rad: Dict[str, float]          # 1-sigma of each fitted term (inf: degenerate)
    not_determined: Dict[str, str]       # term -> why
    rms_before_rad: float                # rms of the measured offsets, per axis on the sky
    rms_after_rad: float                 # rms of the residuals after the fit
    residual_cross_el_rad: np.ndarray
    residual_el_rad: np.ndarray


def read_observations(bag_path) -> Observations:
    """Every PointingObservation of the bag at ``bag_path`` (rosbag2 directory)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    rows = []
    with AnyReader([pathlib.Path(bag_path)],
                   default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.msgtype == TOPIC_TYPE]
        if not conns:
            raise ValueError(f'{bag_path}: no {TOPIC_TYPE} in the bag')
        for conn, _, raw in reader.messages(connections=conns):
            rows.append(reader.deserialize(raw, conn.msgtype))
    applied = [PointingModel(dict(zip(m.pointing_terms, map(float, m.pointing_terms_rad))),
                             m.pointing_model) for m in rows]
    arr = {k: np.array([getattr(m, k) for m in rows], dtype=float) for k in (
        'az_rad', 'el_rad', 'cross_el_offset_rad', 'el_offset_rad', 'noise_rad')}
    return Observations([m.source for m in rows], applied=applied, **arr)


def fit(obs: Observations, terms: Sequence[str] = TERM_NAMES,
        max_sigma_rad: float = 10.0 * ARCSEC, version: str = '') -> Fit:
    """Least-squares fit of ``terms`` to ``obs`` (module docstring)."""
    if len(obs) < 2:
        raise ValueError(f'{len(obs)} observations: a fit needs more')
    terms = list(terms)
    unknown = [t for t in terms if t not in TERM_NAMES]
    if unknown:
        raise ValueError(f'unknown terms {unknown} (known: {", ".join(TERM_NAMES)})')
    a, e = obs.az_rad, obs.el_rad
    cos_e = np.cos(e)
    m0 = [m.offsets(ai, ei) for m, ai, ei in zip(obs.applied, a, e)]
    da0 = np.array([float(d[0]) for d in m0])
    de0 = np.array([float(d[1]) for d in m0])
    fa, fe = design_matrix(a, e, terms)
    jac = np.vstack([fa * cos_e[:, None], fe])     # dimensionless: terms in arcsec
    y = np.concatenate([cos_e * da0 - obs.cross_el_offset_rad, de0 - obs.el_offset_rad])
    y_as = y / ARCSEC
    # the applied model's own prediction: what the measured offsets are against
    before = np.concatenate([obs.cross_el_offset_rad, obs.el_offset_rad])
    u, s, vt = np.linalg.svd(jac, full_matrices=False)
    keep = s > s[0] * 1e-9
    p = vt[keep].T @ ((u[:, keep].T @ y_as) / s[keep])            # minimum-norm solution
    resid = y_as - jac @ p
    dof = max(len(y_as) - int(np.count_nonzero(keep)), 1)
    s2 = float(resid @ resid) / dof
    cov = (vt[keep].T / s[keep] ** 2) @ vt[keep] * s2
    sigma = np.sqrt(np.maximum(np.diag(cov), 0.0))
    null = vt[~keep]
    flags: Dict[str, str] = {}
    for i, name in enumerate(terms):
        if null.size and np.max(np.abs(null[:, i])) > 0.1:
            partners = [terms[j] for j in range(len(terms)) if j != i
                        and np.max(np.abs(null[:, j])) > 0.1]
            flags[name] = 'degenerate with ' + (', '.join(partners) or 'the data')
            sigma[i] = math.inf
        elif sigma[i] * ARCSEC > max_sigma_rad:
            flags[name] = f'uncertainty {sigma[i]:.1f} arcsec > {max_sigma_rad / ARCSEC:.1f}'
    corr = cov / np.outer(np.where(sigma > 0, sigma, 1.0), np.where(sigma > 0, sigma, 1.0))
    for i, name in enumerate(terms):
        if name in flags:
            continue
        for j, other in enumerate(terms):
            if j != i and other not in flags and abs(corr[i, j]) > MAX_CORRELATION:
                flags[name] = f'correlated {corr[i, j]:+.3f} with {other}'
    base = obs.applied[-1].terms_rad if obs.applied else {}
    fitted = dict(base)
    for i, name in enumerate(terms):
        if name not in flags:
            fitted[name] = float(p[i]) * ARCSEC
    n = len(obs)
    return Fit(PointingModel({k: v for k, v in fitted.items() if v}, version),
               {name: float(sigma[i]) * ARCSEC for i, name in enumerate(terms)}, flags,
               float(np.sqrt(np.mean(before ** 2))), float(np.sqrt(np.mean(resid ** 2))) *
               ARCSEC, resid[:n] * ARCSEC, resid[n:] * ARCSEC)


def plot(obs: Observations, result: Fit, path) -> None:
    """Offsets before and residuals after the fit against az and el, to ``path`` (PNG)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharey=True)
    az_deg, el_deg = np.degrees(obs.az_rad) % 360.0, np.degrees(obs.el_rad)
    series = (('cross-el', obs.cross_el_offset_rad, result.residual_cross_el_rad),
              ('el', obs.el_offset_rad, result.residual_el_rad))
    for row, (name, before, after) in enumerate(series):
        for col, (x, label) in enumerate(((az_deg, 'azimuth [deg]'),
                                          (el_deg, 'elevation [deg]'))):
            ax = axes[row, col]
            ax.plot(x, before / ARCSEC, 'o', mfc='none', label='measured offset')
            ax.plot(x, after / ARCSEC, '.', label='residual after the fit')
            ax.axhline(0.0, color='k', lw=0.5)
            ax.set_xlabel(label)
            ax.set_ylabel(f'{name} [arcsec]')
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f'{len(obs)} scans; rms per axis {result.rms_before_rad / ARCSEC:.1f} -> '
                 f'{result.rms_after_rad / ARCSEC:.2f} arcsec')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def report(result: Fit, terms: Sequence[str]) -> str:
    """The fit's table in words: each term with its uncertainty and flag, and the rms."""
    lines = [f'{"term":6s} {"value":>9s} {"sigma":>7s}  [arcsec]']
    values = result.model.terms_arcsec()
    for name in terms:
        flag = result.not_determined.get(name, '')
        sig = result.sigma_rad[name] / ARCSEC
        lines.append(f'{name:6s} {values[name]:+9.2f} {sig:7.2f}'
                     + (f'  NOT DETERMINED: {flag}' if flag else ''))
    lines.append(f'rms offset per axis on the sky: {result.rms_before_rad / ARCSEC:.2f} arcsec '
                 f'before, {result.rms_after_rad / ARCSEC:.2f} arcsec residual after the fit')
    return '\n'.join(lines)


def main(argv=None) -> int:
    """Command line (module docstring)."""
    ap = argparse.ArgumentParser(prog='python -m vla_ephemeris.pointing_fit',
                                 description='Fit TPOINT terms to a pointing run bag.')
    ap.add_argument('bag', help='rosbag2 directory with /pointing/observation')
    ap.add_argument('-o', '--output', required=True, help='model file to write (YAML)')
    ap.add_argument('--terms', nargs='*', default=list(TERM_NAMES),
                    help=f'terms to fit (default all: {" ".join(TERM_NAMES)})')
    ap.add_argument('--plot', help='residual plot (PNG; default: OUTPUT with .png)')
    ap.add_argument('--max-sigma-arcsec', type=float, default=10.0,
                    help='flag a term whose uncertainty exceeds this (default 10)')
    args = ap.parse_args(argv)
    try:
        obs = read_observations(args.bag)
        stamp = datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')
        version = f'fit of {pathlib.Path(args.bag).name} ({len(obs)} scans) at {stamp}'
        result = fit(obs, args.terms, args.max_sigma_arcsec * ARCSEC, version)
    except (OSError, ValueError) as exc:
        print(f'pointing_fit: {exc}', file=sys.stderr)
        return 2
    print(report(result, args.terms))
    doc = result.model.to_dict(
        uncertainty_arcsec={n: round(result.sigma_rad[n] / ARCSEC, 3) for n in args.terms
                            if math.isfinite(result.sigma_rad[n])},
        residual_rms_arcsec=round(result.rms_after_rad / ARCSEC, 3),
        observations=len(obs), not_determined=dict(result.not_determined))
    with open(args.output, 'w', encoding='utf-8') as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    png = args.plot or str(pathlib.Path(args.output).with_suffix('.png'))
    plot(obs, result, png)
    print(f'model written to {args.output}; residual plot {png}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
