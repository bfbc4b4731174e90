"""src/vla_bringup/config/gree.yaml: loads into GreeParams and matches the report values."""

import math
import pathlib

import pytest
import yaml

from vla_gree.params import GreeParams

YAML = pathlib.Path(__file__).resolve().parents[1] / 'src/vla_bringup/config/gree.yaml'


def _flat(prefix, tree, out):
    for key, value in tree.items():
        if isinstance(value, dict):
            _flat(prefix + key + '.', value, out)
        else:
            out[prefix + key] = value
    return out


def test_yaml_builds_the_dataclass_defaults():
    """Every model.* entry is a GreeParams field and equals its default (5 digits)."""
    node = yaml.safe_load(YAML.read_text())['/**/gree']['ros__parameters']
    flat = _flat('', node['model'], {})
    built = GreeParams.from_dict(flat).to_dict()
    default = GreeParams().to_dict()
    assert set(flat) == set(default)
    for key, value in built.items():
        if isinstance(value, float):
            assert value == pytest.approx(default[key], rel=1e-4, abs=1e-15), key
        else:
            assert value == default[key], key
    assert 'publish_rate_hz' not in node       # readings follow the plant's truth samples
    # report Sec. III pole targets, written as numbers in the YAML
    assert flat['controller.w2_rad_s'] == pytest.approx(2 * math.pi * 500.0, rel=1e-9)
