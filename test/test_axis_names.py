"""One name per quantity: the plant, the servo and the wind analysis describe one axis alike.

The plant's ``AxisParams`` (the antenna), the servo's ``AxisLoopParams`` (the controller's
model of it) and the wind analysis' ``WindModelParams`` (the memo's model) are three views
of one axis. Each memo quantity has one field name in all three, with one meaning (J_m
and K_T of one motor), so a nominal value set in one place is the same in the others and a
config or a study can be read across them.
"""

import dataclasses
import math

import pytest

from vla_bringup.wind_analysis import WindModelParams
from vla_common import memo
from vla_plant.params import PlantParams, RENAMED_PARAMS
from vla_servo.axis_loop import AxisLoopParams

# memo quantity -> the one field name (memo.AxisQuantities' docstring)
QUANTITIES = {
    'J_a': 'axis_inertia_kg_m2',
    'K_s': 'structure_stiffness_n_m_rad',
    'zeta': 'structure_damping_ratio',
    'n': 'gear_ratio',
    'K_g': 'gear_stiffness_n_m_rad',
    'J_m (one motor)': 'motor_inertia_kg_m2',
}
# the plant and the servo also share the drive's electrical quantities
DRIVE = ('torque_constant_n_m_a', 'rated_current_a', 'current_limit_a', 'torque_bias_a',
         'rate_loop_tau_s', 'rate_loop_ki_per_s', 'lower_limit_rad', 'upper_limit_rad')


def _views(axis):
    plant = PlantParams().axis(axis)
    loop = AxisLoopParams.for_axis(axis)
    views = {'plant': plant, 'servo': loop}
    if axis == 'az':    # the memo's wind analysis is of the azimuth axis
        views['wind'] = WindModelParams()
    return views


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_every_memo_quantity_has_one_name_and_one_nominal_value(axis):
    views = _views(axis)
    for symbol, name in QUANTITIES.items():
        values = {k: getattr(v, name) for k, v in views.items()}
        first = next(iter(values.values()))
        assert all(x == first for x in values.values()), (symbol, values)
    for name in DRIVE:
        assert getattr(views['plant'], name) == getattr(views['servo'], name), name


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_the_derived_quantities_agree_with_the_memo(axis):
    # Eq. 1.17 J = J_a + 2 n^2 J_m, Eq. 1.37 2 n^2 J_m, Eq. 1.44 f = 2 zeta sqrt(K_s J_a),
    # computed here from the memo's numbers
    ja = memo.AXIS_INERTIA_KG_M2[axis]
    jm_side = 2 * memo.GEAR_RATIO ** 2 * memo.MOTOR_INERTIA_KG_M2
    f = 2 * memo.STRUCTURE_DAMPING_RATIO * math.sqrt(memo.STRUCTURE_STIFFNESS_N_M_RAD[axis] * ja)
    for view in _views(axis).values():
        assert view.motor_side_inertia_kg_m2 == pytest.approx(jm_side, rel=1e-12)
        assert view.rigid_inertia_kg_m2 == pytest.approx(ja + jm_side, rel=1e-12)
        assert view.structure_damper_n_m_s_rad == pytest.approx(f, rel=1e-12)


def test_no_view_keeps_an_old_name():
    old = {'inertia_kg_m2', 'j_a_kg_m2', 'j_m_kg_m2', 'k_s_n_m_rad', 'k_g_n_m_rad', 'zeta',
           'wc_rad_s', 'beta_n_m', 'wg_rad_s', 'motor_torque_constant_n_m_a',
           'damping_n_m_s_rad', 'f_n_m_s_rad', 'j_total_kg_m2'}
    for cls in (type(PlantParams().az), AxisLoopParams, WindModelParams):
        names = {f.name for f in dataclasses.fields(cls)} | set(dir(cls))
        assert not names & old, (cls.__name__, names & old)


@pytest.mark.parametrize('old,new', sorted(RENAMED_PARAMS.items()))
def test_a_config_with_a_renamed_plant_parameter_is_refused_with_the_new_name(old, new):
    with pytest.raises(ValueError, match=f'was renamed {new!r}'):
        PlantParams.from_dict({old: 1.0})
    PlantParams.from_dict({new: 1.0})


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_the_rate_loop_gain_is_one_formula_for_the_drive_and_the_servo(axis):
    # spec 3.2.4.1: tau_r = J / (2 n K_T K_r), so K_r = J / (2 n K_T tau_r)
    plant, loop = PlantParams().axis(axis), AxisLoopParams.for_axis(axis)
    j = memo.AXIS_INERTIA_KG_M2[axis] + 2 * memo.GEAR_RATIO ** 2 * memo.MOTOR_INERTIA_KG_M2
    k_r = j / (2 * memo.GEAR_RATIO * 0.5 * plant.rate_loop_tau_s)
    assert plant.rate_gain_a_per_rad_s == pytest.approx(k_r, rel=1e-12)
    assert loop.rate_gain_a_per_rad_s == pytest.approx(k_r, rel=1e-12)
