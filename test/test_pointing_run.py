"""The pointing round trip of issue 10, through both command lines: errors of 10-100
arcsec in every TPOINT term injected into the plant's mount, a pointing run (30 scans of
the batch's closed loop, 1 arcsec measurement noise) into a bag, the fit from the bag, and
a second run with the fitted model applied by the ephemeris."""

import numpy as np
import yaml

from vla_bringup import pointing_run
from vla_ephemeris import pointing_fit
from vla_ephemeris.pointing_model import ARCSEC, TERM_NAMES

TRUE_ARCSEC = {'IA': 30.0, 'IE': -45.0, 'CA': 20.0, 'NPAE': -15.0, 'AN': 25.0, 'AW': -35.0,
               'TF': 100.0, 'ACES': 10.0, 'ACEC': -18.0, 'ECES': 40.0}


def _rms_offset_arcsec(bag):
    obs = pointing_fit.read_observations(bag)
    both = np.concatenate([obs.cross_el_offset_rad, obs.el_offset_rad])
    return float(np.sqrt(np.mean(both ** 2))) / ARCSEC, obs


def test_inject_observe_fit_and_repoint(tmp_path, capsys):
    mount = [f'{k}={v}' for k, v in TRUE_ARCSEC.items()]
    bag1, bag2, model = tmp_path / 'run1', tmp_path / 'run2', tmp_path / 'model.yaml'
    assert pointing_run.main(['-o', str(bag1), '--mount', *mount]) == 0
    before, obs = _rms_offset_arcsec(bag1)
    assert len(obs) == 30
    az_axis = np.degrees(_axis_azimuths(bag1))
    assert az_axis.min() < -180.0 and az_axis.max() > 180.0       # both overlap regions
    assert before > 30.0                                        # the errors show

    assert pointing_fit.main([str(bag1), '-o', str(model)]) == 0
    printed = capsys.readouterr().out
    assert 'NOT DETERMINED' not in printed
    doc = yaml.safe_load(model.read_text())
    assert set(doc['terms_arcsec']) == set(TERM_NAMES) and doc['observations'] == 30
    for name, true in TRUE_ARCSEC.items():
        sigma = doc['uncertainty_arcsec'][name]
        assert abs(doc['terms_arcsec'][name] - true) <= 3.0 * sigma, (name, doc)
    assert doc['residual_rms_arcsec'] <= 2.0
    assert (tmp_path / 'model.png').stat().st_size > 10000         # the residual plot

    assert pointing_run.main(['-o', str(bag2), '--mount', *mount, '--model', str(model),
                              '--seed', '1']) == 0
    after, obs2 = _rms_offset_arcsec(bag2)
    assert after <= 2.0, after
    assert obs2.applied[0].version == doc['version']


def _axis_azimuths(bag):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        return [reader.deserialize(raw, c.msgtype).az_axis_rad
                for c, _, raw in reader.messages()]


def test_bad_arguments_are_refused_with_the_reason(tmp_path, capsys):
    assert pointing_run.main(['-o', str(tmp_path / 'b'), '--mount', 'IA=abc']) == 2
    assert 'IA=abc' in capsys.readouterr().err
    assert pointing_run.main(['-o', str(tmp_path / 'b'), '--mount', 'XX=3']) == 2
    assert 'xx_rad' in capsys.readouterr().err
    assert not (tmp_path / 'b').exists()
    assert pointing_fit.main([str(tmp_path / 'none'), '-o', str(tmp_path / 'm.yaml')]) == 2
    assert not (tmp_path / 'm.yaml').exists()
