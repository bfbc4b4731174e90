"""The pointing model (issue 10): each TPOINT term against its formula written here from
the TPOINT table, the plant's exact mount geometry against the model's first-order form,
the model in the tracker's commands, the file, and the fit on synthetic observations."""

import math

import numpy as np
import pytest

from vla_ephemeris.pointing_fit import Observations, fit
from vla_ephemeris.pointing_model import ARCSEC, TERM_NAMES, PointingModel
from vla_ephemeris.tracker import FRAME_HADEC, SourceSpec, Tracker
from vla_plant.mount import sky_pointing
from vla_plant.params import MountParams, PlantParams
from vla_plant.plant import AntennaPlant

RNG = np.random.default_rng(7)
A = RNG.uniform(-1.5 * math.pi, 1.5 * math.pi, 300)     # axis azimuths, both wraps
E = RNG.uniform(math.radians(5.0), math.radians(85.0), 300)


def tpoint(name, a, e):
    """(dA, dE) per unit term, as the TPOINT manual tabulates the alt-az terms, written
    out here independently of vla_ephemeris.pointing_model."""
    s, c, t = math.sin, math.cos, math.tan
    return {'IA': (-1.0, 0.0), 'IE': (0.0, 1.0), 'CA': (-1.0 / c(e), 0.0),
            'NPAE': (-t(e), 0.0), 'AN': (-s(a) * t(e), -c(a)), 'AW': (-c(a) * t(e), s(a)),
            'TF': (0.0, -c(e)), 'ACES': (s(a), 0.0), 'ACEC': (c(a), 0.0),
            'ECES': (0.0, s(e))}[name]


@pytest.mark.parametrize('name', TERM_NAMES)
def test_each_term_matches_the_tpoint_formula(name):
    value = 37.0 * ARCSEC
    da, de = PointingModel({name: value}, 'v').offsets(A, E)
    want = np.array([tpoint(name, a, e) for a, e in zip(A, E)]) * value
    assert np.max(np.abs(da - want[:, 0])) < 1e-12
    assert np.max(np.abs(de - want[:, 1])) < 1e-12


@pytest.mark.parametrize('name', TERM_NAMES)
def test_the_plant_mount_geometry_is_the_term_to_first_order(name):
    # The plant builds the beam by rotations (vla_plant.mount); the encoder that points it
    # at (A, E) is (A, E) + (dA, dE): so the beam at the encoders (A, E) is at (A, E) minus
    # the offsets, up to second order (10 arcsec terms: < 0.05 arcsec below el 85 deg,
    # where tan E = 11).
    value = 10.0 * ARCSEC
    az, el = sky_pointing(A, E, MountParams(**{f'{name.lower()}_rad': value}))
    da, de = PointingModel({name: value}, 'v').offsets(A, E)
    assert np.max(np.abs(np.angle(np.exp(1j * (az - A))) + da)) < 0.05 * ARCSEC
    assert np.max(np.abs(el - E + de)) < 0.05 * ARCSEC


def test_over_the_top_the_same_formulas_hold_on_the_axis_angles():
    e = np.linspace(math.radians(95.0), math.radians(120.0), 20)
    a = np.linspace(-2.0, 2.0, 20)
    terms = {n: 10.0 * ARCSEC for n in TERM_NAMES}
    mount = MountParams(**{f'{n.lower()}_rad': v for n, v in terms.items()})
    az, el = sky_pointing(a, e, mount)
    perfect_az, perfect_el = sky_pointing(a, e, MountParams())
    assert np.allclose(perfect_el, math.pi - e) and np.allclose(
        np.angle(np.exp(1j * (perfect_az - a - math.pi))), 0.0)
    # the encoder move that brings the beam back onto the perfect mount's direction
    da, de = PointingModel(terms, 'v').offsets(a, e)
    az2, el2 = sky_pointing(a + da, e + de, mount)
    assert np.max(np.abs(np.angle(np.exp(1j * (az2 - perfect_az))) * np.cos(el2))) \
        < 0.05 * ARCSEC
    assert np.max(np.abs(el2 - perfect_el)) < 0.05 * ARCSEC


def test_a_perfect_mount_points_the_beam_at_the_boresight():
    tr = AntennaPlant(PlantParams(), az0_rad=-4.0, el0_rad=0.6).truth()
    assert tr.az_sky_rad == pytest.approx(tr.az_boresight_rad + 2.0 * math.pi, abs=1e-12)
    assert tr.el_sky_rad == pytest.approx(tr.el_boresight_rad, abs=1e-12)
    tr = AntennaPlant(PlantParams(mount=MountParams(ie_rad=20.0 * ARCSEC)), az0_rad=0.3,
                      el0_rad=0.6).truth()
    assert tr.el_sky_rad == pytest.approx(tr.el_boresight_rad - 20.0 * ARCSEC, abs=1e-12)


def test_the_tracker_commands_the_model_on_the_axis_angles():
    model = PointingModel({n: (10.0 + 7.0 * i) * ARCSEC * (-1) ** i
                           for i, n in enumerate(TERM_NAMES)}, 'test model')
    spec = SourceSpec(name='s', frame=FRAME_HADEC, ha_rad=-1.0, dec_rad=0.6,
                      epoch_unix_s=1.7e9)
    plain, corrected = Tracker(), Tracker(pointing_model=model)
    ref = plain.set_source(spec, 1.7e9, 0.0, 0.5)
    st = corrected.set_source(spec, 1.7e9, 0.0, 0.5)
    assert st.pointing_model == 'test model' and len(st.pointing_terms_rad) == 10
    assert ref.pointing_model == ''
    ts = 1.7e9 + 600.0 + np.arange(0.0, 20.0, 0.05)          # tracking by then
    p, c = plain.samples(ts), corrected.samples(ts)
    az, el = np.array([s.az_rad for s in p]), np.array([s.el_rad for s in p])
    da, de = model.offsets(az, el)
    assert np.max(np.abs(np.array([s.az_rad for s in c]) - az - da)) < 1e-3 * ARCSEC
    assert np.max(np.abs(np.array([s.el_rad for s in c]) - el - de)) < 1e-3 * ARCSEC
    # the commanded rate is the derivative of the commanded position
    pos = np.array([s.az_rad for s in c])
    rate = np.array([s.az_rate_rad_s for s in c])
    assert np.max(np.abs(np.gradient(pos, ts)[1:-1] - rate[1:-1])) < 1e-9
    # a new model applies at once; the status says which
    corrected.set_pointing_model(PointingModel(), ts[-1])
    assert corrected.samples([ts[-1]])[0].az_rad == pytest.approx(
        plain.samples([ts[-1]])[0].az_rad, abs=1e-12)
    assert corrected.status(ts[-1]).pointing_model == ''


def test_the_model_file_round_trips_and_refuses_bad_content(tmp_path):
    import yaml
    model = PointingModel({'IA': 12.5 * ARCSEC, 'TF': -40.0 * ARCSEC}, 'fit of x')
    path = tmp_path / 'm.yaml'
    path.write_text(yaml.safe_dump(model.to_dict()))
    back = PointingModel.load(path)
    assert back.version == 'fit of x'
    assert back.terms_arcsec()['IA'] == pytest.approx(12.5)
    assert back.terms_arcsec()['TF'] == pytest.approx(-40.0)
    for bad, words in (({'terms_arcsec': {'IA': 1.0}}, 'version'),
                       ({'version': 'v', 'terms_arcsec': {'XX': 1.0}}, 'unknown'),
                       ({'version': 'v', 'terms_arcsec': {'IA': float('nan')}}, 'finite'),
                       ({'version': 'v', 'terms_arcsec': {'IA': 'ten'}}, 'number'),
                       ({'version': 'v', 'terms_arcsec': {'IA': 7200.0}}, '1 deg'),
                       ([1, 2], 'mapping')):
        path.write_text(yaml.safe_dump(bad))
        with pytest.raises(ValueError, match=words):
            PointingModel.load(path)


def _synthetic(true, az, el, noise=0.0, applied=PointingModel()):
    """Offsets a pointing scan would measure (first order) at sources (az, el)."""
    da0, de0 = applied.offsets(az, el)
    dat, det = PointingModel(true, 'truth').offsets(az, el)
    rng = np.random.default_rng(3)
    n = len(az)
    return Observations([f's{i}' for i in range(n)], az, el,
                        (da0 - dat) * np.cos(el) + rng.normal(0, noise, n),
                        de0 - det + rng.normal(0, noise, n), np.full(n, noise), [applied] * n)


def test_the_fit_recovers_terms_and_flags_what_the_sky_cannot_separate():
    true = {n: (15.0 + 9.0 * i) * ARCSEC * (-1) ** i for i, n in enumerate(TERM_NAMES)}
    az = np.radians(np.tile(np.arange(10.0, 360.0, 60.0), 5))
    el = np.radians(np.repeat([15.0, 30.0, 45.0, 60.0, 75.0], 6))
    applied = PointingModel({'IA': 5.0 * ARCSEC, 'AN': -8.0 * ARCSEC}, 'old')
    res = fit(_synthetic(true, az, el, 1.0 * ARCSEC, applied))
    assert not res.not_determined
    for n in TERM_NAMES:
        assert abs(res.model.terms_rad.get(n, 0.0) - true[n]) < 3.0 * res.sigma_rad[n], n
    assert res.rms_after_rad < 1.3 * ARCSEC
    # all sources at one elevation: IA, CA and NPAE (dA = -IA - CA sec E - NPAE tan E)
    # cannot be told apart
    flat = fit(_synthetic(true, az, np.full_like(az, math.radians(40.0)), 1.0 * ARCSEC))
    for n in ('IA', 'CA', 'NPAE'):
        assert 'degenerate' in flat.not_determined[n]
    assert 'AN' not in flat.not_determined
