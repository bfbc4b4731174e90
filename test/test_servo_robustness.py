"""Robustness of the memo's loop (issue 14 item 4, for the controller that exists): the
nominal controller on perturbed plants, with disk margins checked against their definition
evaluated here from the loop's state space."""

import math

import numpy as np
import pytest

from vla_servo.axis_loop import AxisLoopParams
from vla_servo.design import (ROBUSTNESS_CASES, _grid, loop_margins, open_loop,
                              perturbed_plant, robustness_sweep)


def balanced_disk_margin(loop, w):
    """alpha = 1 / max |(S - T) / 2| = 2 / max |(1 - L) / (1 + L)|, L from (A, B, C, D)."""
    a, b, c, d = loop.A, loop.B, loop.C, loop.D
    z = np.exp(1j * w * loop.dt)
    eye = np.eye(a.shape[0])
    g = np.array([(c @ np.linalg.solve(zi * eye - a, b) + d)[0, 0] for zi in z])
    return 2.0 / np.max(np.abs((1.0 - g) / (1.0 + g)))


@pytest.fixture(scope='module')
def sweeps():
    return {ax: (AxisLoopParams.for_axis(ax), robustness_sweep(AxisLoopParams.for_axis(ax)))
            for ax in ('az', 'el')}


def test_every_case_of_the_sweep_is_run_on_its_perturbed_plant(sweeps):
    for axis, (p, rows) in sweeps.items():
        assert [r.case for r in rows] == [c[0] for c in ROBUSTNESS_CASES]
        by = {r.case: r.plant for r in rows}
        assert by['K_s -30 %'].structure_stiffness_n_m_rad == pytest.approx(
            0.7 * p.structure_stiffness_n_m_rad)
        assert by['zeta 0.05'].structure_damping_ratio == 0.05
        assert by['J_m +50 %'].motor_inertia_kg_m2 == pytest.approx(1.5 * p.motor_inertia_kg_m2)
        assert by['geared, one train unloaded'].gear_stiffness_n_m_rad == pytest.approx(
            0.5 * p.gear_stiffness_n_m_rad)
    with pytest.raises(ValueError, match='robustness case'):
        perturbed_plant(AxisLoopParams(), 'K_s +300 %')


def test_stability_over_the_sweep(sweeps):
    # the memo's loop holds over K_s +-30 %, zeta 0.01-0.05 and J_m +-50 % on both axes;
    # with one gear train unloaded (K_g/2) elevation is unstable (the el servo's warning,
    # check_design), azimuth is not
    for axis, (_, rows) in sweeps.items():
        for r in rows:
            expected = not (axis == 'el' and r.case == 'geared, one train unloaded')
            assert r.margins.stable == expected, (axis, r.case)
            assert math.isnan(r.disk_margin) != expected


def test_disk_margins_agree_with_their_definition(sweeps):
    for axis, (p, rows) in sweeps.items():
        for r in rows:
            if not r.margins.stable:
                continue
            fidelity, plant = perturbed_plant(p, r.case)
            loop = open_loop(p, fidelity, 0, plant)
            w = _grid(loop, math.pi / loop.dt * 0.999)
            alpha = balanced_disk_margin(loop, w)
            assert r.disk_margin == pytest.approx(alpha, rel=1e-6), (axis, r.case)
            assert r.disk_gain_margin == pytest.approx((1 + alpha / 2) / (1 - alpha / 2),
                                                       rel=1e-6)
            assert r.disk_phase_margin_deg == pytest.approx(
                math.degrees(2 * math.atan(alpha / 2)), rel=1e-6)


def test_the_controller_stays_nominal_on_a_perturbed_plant():
    # a heavier motor under the nominal rate-loop gain slows the rate loop and loses phase;
    # re-tuning the gain for it (the whole loop built from the perturbed parameters) would
    # keep tau_r and the margins: the sweep must not do that
    p = AxisLoopParams.for_axis('az')
    _, heavy = perturbed_plant(p, 'J_m +50 %')
    kept = loop_margins(open_loop(p, 'flexible', 0, heavy)).phase_margin_deg
    retuned = loop_margins(open_loop(heavy, 'flexible')).phase_margin_deg
    nominal = loop_margins(open_loop(p, 'flexible')).phase_margin_deg
    assert kept < nominal - 0.2
    assert retuned == pytest.approx(nominal, abs=0.05)


def test_the_readme_s_robustness_figures(sweeps):
    # README: disk margin 0.82 (gain x2.40, phase 44.7 deg) at the nominal plant, 0.82-0.83
    # over J_m; azimuth with one gear train unloaded keeps a 19.2 dB gain margin
    _, rows = sweeps['az']
    by = {r.case: r for r in rows}
    assert by['nominal'].disk_margin == pytest.approx(0.823, abs=0.0005)
    assert by['nominal'].disk_gain_margin == pytest.approx(2.40, abs=0.005)
    assert by['nominal'].disk_phase_margin_deg == pytest.approx(44.7, abs=0.05)
    assert 0.815 < by['J_m +50 %'].disk_margin < by['J_m -50 %'].disk_margin < 0.83
    assert by['geared, one train unloaded'].margins.gain_margin_db == pytest.approx(19.2,
                                                                                    abs=0.05)
