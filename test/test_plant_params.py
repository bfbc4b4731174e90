"""Plant parameters: nominal values against the brief/memo numbers, from_dict, validation."""

import math

import pytest

from vla_plant.params import AxisParams, PlantParams

# the brief's "Nominal physical parameters", as printed there (4-5 significant figures)
BRIEF = {
    'az_inertia': 2.4405e6, 'az_stiffness': 3.8505e8, 'az_damping': 1.2260e6,
    'el_inertia': 1.6270e6, 'el_stiffness': 4.8809e8, 'gear_stiffness': 1.3558e9,
    'rated_torque': 383700.0, 'quantum': 4.7937e-5,
}


def test_nominal_values_match_the_brief():
    p = PlantParams()
    assert p.az.axis_inertia_kg_m2 == pytest.approx(BRIEF['az_inertia'], rel=1e-4)
    assert p.az.structure_stiffness_n_m_rad == pytest.approx(BRIEF['az_stiffness'], rel=1e-4)
    assert p.az.structure_damper_n_m_s_rad == pytest.approx(BRIEF['az_damping'], rel=2e-4)
    # memo Eq. 1.44: f = 9.05e5 ft-lb s/rad
    assert p.az.structure_damper_n_m_s_rad / 1.3558179483 == pytest.approx(9.05e5, rel=1e-3)
    assert p.el.axis_inertia_kg_m2 == pytest.approx(BRIEF['el_inertia'], rel=1e-4)
    assert p.el.structure_stiffness_n_m_rad == pytest.approx(BRIEF['el_stiffness'], rel=1e-4)
    assert p.az.gear_stiffness_n_m_rad == pytest.approx(BRIEF['gear_stiffness'], rel=1e-4)
    assert p.az.rated_axis_torque_n_m == pytest.approx(BRIEF['rated_torque'], rel=1e-4)
    assert p.az.encoder_quantum_rad == pytest.approx(BRIEF['quantum'], rel=1e-4)
    assert p.az.rigid_inertia_kg_m2 == pytest.approx(
        BRIEF['az_inertia'] + 2 * 31500 ** 2 * 0.005, rel=1e-4)      # memo Eq. 1.17
    assert math.degrees(p.el.lower_limit_rad) == pytest.approx(5.0)
    assert math.degrees(p.az.upper_limit_rad) == pytest.approx(270.0)
    assert p.el.stow_angle_rad == pytest.approx(math.pi / 2)
    assert p.fidelity == 'flexible' and p.step_s == 1e-3


def test_from_dict_round_trip_and_overrides():
    p = PlantParams()
    assert PlantParams.from_dict(p.to_dict()) == p
    q = PlantParams.from_dict({'az.gear_ratio': 31000, 'fidelity': 'geared',
                               'el.failed_motor': 1.0, 'wind.preset': 'calm'})
    assert q.az.gear_ratio == 31000.0 and isinstance(q.az.gear_ratio, float)
    assert q.fidelity == 'geared' and q.el.failed_motor == 1 and q.wind.preset == 'calm'
    assert q.el == p.el.__class__(**{**p.el.__dict__, 'failed_motor': 1})


BAD = [({'az.inertia': 1.0}, 'unknown'), ({'bogus': 1}, 'unknown'),
       ({'az.axis_inertia_kg_m2': float('nan')}, 'axis_inertia_kg_m2'),
       ({'az.axis_inertia_kg_m2': -5.0}, 'axis_inertia_kg_m2'),
       ({'el.structure_damping_ratio': 2.0}, 'structure_damping_ratio'),
       ({'fidelity': 'spongy'}, 'fidelity'), ({'az.failed_motor': 2.5}, 'integer'),
       ({'az.failed_motor': 3}, 'failed_motor'), ({'step_s': 0.5}, 'step_s'),
       ({'az.current_limit_a': 5.0}, 'current_limit_a'),
       ({'el.lower_limit_rad': 3.0}, 'lower_limit_rad'),
       ({'wind.preset': 'storm'}, 'preset'), ({'az.gear_ratio': 'x'}, 'number')]


@pytest.mark.parametrize('d,word', BAD, ids=[next(iter(d)) + '=' + str(next(iter(d.values())))
                                             for d, _ in BAD])
def test_bad_values_are_refused_with_a_reason(d, word):
    with pytest.raises(ValueError, match=word):
        PlantParams.from_dict(d)


def test_describe_gives_unit_source_and_range():
    unit, src, rng = PlantParams.describe('az.axis_inertia_kg_m2')
    assert unit == 'kg m^2' and 'Eq. 1.43' in src and rng[0] > 0
    with pytest.raises(ValueError):
        PlantParams.describe('az.nope')


def test_axis_params_validate_on_construction():
    with pytest.raises(ValueError, match='coulomb'):
        AxisParams(breakout_torque_n_m=1.0, coulomb_torque_n_m=2.0)
