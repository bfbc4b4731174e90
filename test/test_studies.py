"""Tests of the wind-error analysis: I5 closed form, Lyapunov, independent derivations, MC.

References used here, each independent of the code under test:
* the memo's printed Eq. 1.24 transfer function (rigid model);
* transfer functions solved by polynomial algebra (Cramer's rule) from the physical
  equations Eq. 1.37-1.38 and Eq. 1.45-1.48, not from the state space;
* a Lyapunov solution of python-control's own realisation (tf2ss) of random c/d;
* numerical frequency-domain integration of |H|^2 S_T;
* hand asymptotes of the servo stiffness.
"""

import math

import control
import numpy as np
import pytest
from scipy import linalg

from vla_bringup import studies
from vla_bringup import wind_analysis as wa

NOMINAL = wa.WindModelParams()


def test_compensator_matches_memo_numbers():
    tau1, tau2, ka = wa.compensator(1.7)
    # memo Eq. 1.29: tau1 = 1.47 s, tau2 = 0.235 s, Ka = 1.15
    assert tau1 == pytest.approx(1.47, abs=0.005)
    assert tau2 == pytest.approx(0.235, abs=0.001)
    assert ka == pytest.approx(1.15, abs=0.01)
    # Eq. 1.28: wc = 1/sqrt(tau1 tau2)
    assert 1.0 / math.sqrt(tau1 * tau2) == pytest.approx(1.7)


@pytest.mark.parametrize('field,value', [('crossover_rad_s', float('nan')), ('tau_m_s', -1.0),
                                         ('model', 'soil'), ('k_tach', float('inf'))],
                         ids=['nan-wc', 'negative-tau', 'unknown-model', 'inf-tach'])
def test_params_refuse_bad_values(field, value):
    with pytest.raises(ValueError, match=field):
        NOMINAL.replace(**{field: value})


def _lyap_of_cd(c_asc, d_asc):
    """(1/2pi) int |c/d|^2 dw via python-control's realisation + scipy Lyapunov."""
    sys = control.tf2ss(control.tf(c_asc[::-1], d_asc[::-1]))
    p = linalg.solve_continuous_lyapunov(sys.A, -sys.B @ sys.B.T)
    return float((sys.C @ p @ sys.C.T)[0, 0])


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_i5_formula_on_random_systems(seed):
    rng = np.random.default_rng(seed)
    poles = -rng.uniform(0.2, 5.0, 5)
    d = np.real(np.poly(poles))[::-1]           # ascending
    c = rng.normal(size=5)
    assert wa.i5_closed_form(list(c), list(d)) == pytest.approx(_lyap_of_cd(c, d), rel=1e-9)


@pytest.mark.parametrize('wc', [0.5, 1.7, 3.0], ids=['wc0.5', 'wc1.7', 'wc3'])
@pytest.mark.parametrize('tau_m', [0.005, 0.05], ids=['tm5ms', 'tm50ms'])
def test_rigid_i5_equals_lyapunov_and_frequency_integral(wc, tau_m):
    p = NOMINAL.replace(crossover_rad_s=wc, tau_m_s=tau_m)
    lyap = wa.wind_variance_lyapunov(p)
    assert wa.rigid_wind_variance_i5(p) == pytest.approx(lyap, rel=1e-8)
    assert wa.wind_variance_frequency(p, n_points=40001) == pytest.approx(lyap, rel=1e-4)


def test_rigid_state_space_equals_eq_1_24():
    w = np.logspace(-3, 4, 50)
    for wc in (0.8, 1.7, 2.6):
        p = NOMINAL.replace(crossover_rad_s=wc)
        h_ss = np.asarray(wa.closed_loop_ss(p)(1j * w)).ravel()
        h_tf = np.asarray(wa.rigid_tf(p)(1j * w)).ravel()
        np.testing.assert_allclose(h_ss, h_tf, rtol=1e-8)


def _pdet(m):
    """Determinant of a square matrix of numpy poly1d entries (cofactor expansion)."""
    if len(m) == 1:
        return m[0][0]
    total = np.poly1d([0.0])
    for j in range(len(m)):
        minor = [row[:j] + row[j + 1:] for row in m[1:]]
        total = total + (-1) ** j * m[0][j] * _pdet(minor)
    return total


def _cramer_tf(p):
    """theta/T_w from the physical equations by Cramer's rule (times the controller den).

    Unknowns [theta1, (theta2), theta]; controller T_m = -b s theta1 - b n Ka C theta
    (- b n k_tach s theta2), C = Nc/Dc; every row is multiplied by Dc.
    """
    P = np.poly1d
    tau1, tau2, ka = wa.compensator(p.crossover_rad_s)
    nc = P(ka * np.polymul([tau1, 1.0], [p.tau_m_s, 1.0]))
    dc = P([tau2, 1.0, 0.0])
    # jm: both motors' rotors, 2 J_m (the memo's J_m of Eq. 1.37 is the drive's)
    n, b, jm, ja = p.gear_ratio, p.backemf_damping, 2 * p.motor_inertia_kg_m2, p.axis_inertia_kg_m2
    z = P([p.structure_damper_n_m_s_rad, p.structure_stiffness_n_m_rad])           # K_s + s f
    if p.model == 'flexible':
        # Eq. 1.37: (J_m s^2 + b s + Z/n^2) th1 + (b n Ka C - Z/n) th = 0
        # Eq. 1.38: -(Z/n) th1 + (J_a s^2 + Z) th = T_w
        m = [[(P([jm, b, 0.0]) + z / n ** 2) * dc, b * n * nc - (z / n) * dc],
             [-(z / n) * dc, (P([ja, 0.0, 0.0]) + z) * dc]]
        rhs_col = 1
    else:
        kg = p.gear_stiffness_n_m_rad
        # Eq. 1.46 motor, Eq. 1.48 node, Eq. 1.47 antenna
        m = [[(P([jm, b, 0.0]) + kg / n ** 2) * dc,
              (P([b * n * p.k_tach, 0.0]) - kg / n) * dc, b * n * nc],
             [P([-kg / n]) * dc, (z + kg) * dc, -z * dc],
             [P([0.0]), -z * dc, (P([ja, 0.0, 0.0]) + z) * dc]]
        rhs_col = 2
    det = _pdet(m)
    # Cramer: replace the theta column by the right-hand side [0, .., Dc] (T_w row x Dc)
    rhs = [P([0.0])] * (len(m) - 1) + [dc]
    m_th = [row[:rhs_col] + [rhs[i]] + row[rhs_col + 1:] for i, row in enumerate(m)]
    return _pdet(m_th), det


@pytest.mark.parametrize('model,changes', [
    ('flexible', {}), ('flexible', {'crossover_rad_s': 1.0, 'tau_m_s': 0.02}),
    ('gear', {}), ('gear', {'k_tach': 1.0, 'structure_damping_ratio': 0.05}),
    ('flexible', {'tau_m_inertia': 'motor'}), ('gear', {'tau_m_inertia': 'motor'}),
], ids=['flexible-nominal', 'flexible-wc1', 'gear-nominal', 'gear-tach', 'flexible-eq-1.42',
        'gear-eq-1.42'])
def test_physical_models_equal_cramer_derivation(model, changes):
    p = NOMINAL.replace(model=model, **changes)
    num, den = _cramer_tf(p)
    w = np.logspace(-2, 3, 60)
    h_ref = num(1j * w) / den(1j * w)
    h_ss = np.asarray(wa.closed_loop_ss(p)(1j * w)).ravel()
    np.testing.assert_allclose(h_ss, h_ref, rtol=1e-6)


def test_the_two_readings_of_tau_m():
    # Eq. 1.22 tau_m = J R_a / (K_v K_T n^2), Eq. 1.42 tau_m = J_m R_a / (K_T K_v): the same
    # motor (K_T K_v / R_a) under the two readings
    n2 = NOMINAL.gear_ratio ** 2
    jm = 2 * NOMINAL.motor_inertia_kg_m2          # both motors
    j = NOMINAL.axis_inertia_kg_m2 + n2 * jm
    eq122 = NOMINAL.replace(tau_m_inertia='total')
    eq142 = NOMINAL.replace(tau_m_inertia='motor')
    assert eq122.backemf_damping == pytest.approx(j / (n2 * NOMINAL.tau_m_s))
    assert eq142.backemf_damping == pytest.approx(jm / NOMINAL.tau_m_s)
    # one motor written both ways gives one error (without the compensator's motor zero,
    # which sits at 1/tau_m and so moves with the reading)
    tau_motor = NOMINAL.tau_m_s * jm * n2 / j
    for model in wa.MODELS:
        a = eq122.replace(model=model, motor_zero=False)
        b = eq142.replace(model=model, motor_zero=False, tau_m_s=tau_motor)
        assert wa.wind_variance_lyapunov(b) == pytest.approx(wa.wind_variance_lyapunov(a),
                                                             rel=1e-9)
    with pytest.raises(ValueError, match='tau_m_inertia'):
        NOMINAL.replace(tau_m_inertia='rotor')
    # Eq. 1.24 and the I5 closed form are written with Eq. 1.22's tau_m only
    for fn in (wa.rigid_tf, wa.rigid_wind_variance_i5):
        with pytest.raises(ValueError, match="Eq. 1.22"):
            fn(eq142)


def test_stiff_structure_reduces_to_rigid():
    rigid = wa.wind_variance_lyapunov(NOMINAL)
    stiff = {'structure_stiffness_n_m_rad': 1e13}
    flex = wa.wind_variance_lyapunov(NOMINAL.replace(model='flexible', **stiff))
    gear = wa.wind_variance_lyapunov(NOMINAL.replace(model='gear', gear_stiffness_n_m_rad=1e14,
                                                     **stiff))
    assert flex == pytest.approx(rigid, rel=2e-3)
    assert gear == pytest.approx(rigid, rel=2e-3)


def test_stiffness_asymptotes():
    """Eq. 1.24: low w -> J Ka/(tau_m w); high w -> J w^2 (hand derivation)."""
    p = NOMINAL
    _, _, ka = wa.compensator(p.crossover_rad_s)
    j = p.axis_inertia_kg_m2 + 2 * p.gear_ratio ** 2 * p.motor_inertia_kg_m2
    lo, hi = wa.servo_stiffness(p, np.array([1e-5, 1e5]))
    assert lo == pytest.approx(j * ka / (p.tau_m_s * 1e-5), rel=1e-3)
    assert hi == pytest.approx(j * 1e10, rel=1e-2)


@pytest.mark.parametrize('wc', [1.0, 1.7, 3.0], ids=['wc1', 'wc1.7', 'wc3'])
def test_monte_carlo_agrees_within_derived_tolerance(wc):
    p = NOMINAL.replace(crossover_rad_s=wc)
    r = wa.monte_carlo(p, duration_s=300.0, n_runs=16, dt_s=0.02, seed=11)
    # 4 predicted standard deviations of the pooled variance estimate
    assert abs(r.variance_rad2 / r.analytic_variance_rad2 - 1.0) < 4.0 * r.rel_std
    assert 0.0 < r.rel_std < 0.1


def test_derived_tolerance_matches_the_observed_spread():
    """The predicted std of one run's variance matches the spread over many runs."""
    p = NOMINAL
    dt, n_steps, n_runs = 0.05, 2000, 64
    theta = wa.simulate_batch(p, dt, n_steps, n_runs, np.random.default_rng(5))
    per_run = np.mean(theta ** 2, axis=0)
    observed = np.std(per_run, ddof=1) / wa.wind_variance_lyapunov(p)
    predicted = wa.variance_relative_std(p, dt, n_steps, 1)
    assert 0.65 * predicted < observed < 1.5 * predicted


def test_studies_write_tables_and_plots(tmp_path):
    md = studies.write_outputs(tmp_path, NOMINAL, mc_runs=0, mc_duration_s=1.0,
                               progress=lambda s: None)
    text = md.read_text()
    for fig in ('4_1', '4_2', '4_3', '4_4', '4_5', '4_6', '4_7'):
        assert (tmp_path / f'fig_{fig}.png').stat().st_size > 0
    assert '600%' in text and '0.7e8' in text and '5.1' in text
    rows = (tmp_path / 'studies.csv').read_text().splitlines()
    assert len(rows) == 1 + len(studies.WC_GRID) * sum(len(s.values) for s in studies.STUDIES)


def test_monte_carlo_through_plant_and_servo_cores():
    """The vla_plant + vla_servo batch loop agrees with the analytic rigid curve.

    Tolerance: 4 predicted standard deviations of the variance estimate for this run
    length (the cores' digital 200 Hz / 50 Hz loops are approximated by the continuous
    design; the Monte Carlo spread at this length dominates that difference).
    """
    r = studies.cores_monte_carlo(crossover_rad_s=1.7, duration_s=220.0, settle_s=20.0, seed=4)
    assert r is not None, 'vla_plant / vla_servo cores are not importable'
    assert abs(r['var_ratio'] - 1.0) < 4.0 * r['rel_std']
    assert r['rel_std'] < 0.2


def _three_sigma_arcsec_by_frequency(p):
    """3-sigma [arcsec] of theta/T_w from the Cramer derivation, |H|^2 times the gust
    spectrum 2 wg beta^2 / (w^2 + wg^2) integrated over w (both independent of the code)."""
    num, den = _cramer_tf(p)
    w = np.concatenate([np.linspace(1e-6, 5.0, 200001), np.logspace(np.log10(5.0001), 4, 100001)])
    h2 = np.abs(num(1j * w) / den(1j * w)) ** 2
    wg = p.gust_break_rad_s
    s_t = 2.0 * wg * p.gust_rms_torque_n_m ** 2 / (w ** 2 + wg ** 2)
    variance = 2.0 * np.trapezoid(h2 * s_t, w) / (2.0 * math.pi)
    return 3.0 * math.sqrt(variance) * 180.0 / math.pi * 3600.0


def test_the_readme_wind_numbers():
    # README "Where the models disagree": 3.54 arcsec rigid with J = J_a + n^2 J_m, 17.9
    # with J_a alone, 63.6 with the antenna spring, 116 with the gear train, a factor 14.8
    # flexible/rigid at wc = 1.5. The rigid cases as a spring too stiff to matter (1e13).
    stiff = {'model': 'flexible', 'structure_stiffness_n_m_rad': 1e13}
    got = {'rigid': _three_sigma_arcsec_by_frequency(NOMINAL.replace(**stiff)),
           'rigid_ja': _three_sigma_arcsec_by_frequency(NOMINAL.replace(motor_inertia_kg_m2=1e-12,
                                                                        **stiff)),
           'flexible': _three_sigma_arcsec_by_frequency(NOMINAL.replace(model='flexible')),
           'gear': _three_sigma_arcsec_by_frequency(NOMINAL.replace(model='gear'))}
    assert round(got['rigid'], 2) == 3.54
    assert round(got['rigid_ja'], 1) == 17.9
    assert round(got['flexible'], 1) == 63.6
    assert round(got['gear']) == 116
    at15 = NOMINAL.replace(crossover_rad_s=1.5)
    ratio = (_three_sigma_arcsec_by_frequency(at15.replace(model='flexible'))
             / _three_sigma_arcsec_by_frequency(NOMINAL.replace(crossover_rad_s=1.5, **stiff)))
    assert round(ratio, 1) == 14.8
    # tau_m read as Eq. 1.42 (J_m alone): 4.42 rigid, 61.7 flexible, 108 gear
    eq142 = NOMINAL.replace(tau_m_inertia='motor')
    assert round(_three_sigma_arcsec_by_frequency(eq142.replace(**stiff)), 2) == 4.42
    assert round(_three_sigma_arcsec_by_frequency(eq142.replace(model='flexible')), 1) == 61.7
    assert round(_three_sigma_arcsec_by_frequency(eq142.replace(model='gear'))) == 108
    # and the code's own figures agree with the derivation
    assert wa.wind_three_sigma_arcsec(NOMINAL) == pytest.approx(got['rigid'], rel=3e-3)
    assert wa.wind_three_sigma_arcsec(NOMINAL.replace(model='flexible')) == pytest.approx(
        got['flexible'], rel=1e-4)


def test_the_motor_inertia_the_memos_claims_imply():
    # issue 14: every wind figure hangs on J_m, which the memo never gives; its 5.1 arcsec
    # budget and its "+600 %" each imply one (README: about 3.1e-3 and 1.9e-3 kg m^2 a motor)
    j_budget, j_factor = studies.implied_motor_inertia(NOMINAL)
    # rigid, by the derivation
    stiff = {'model': 'flexible', 'structure_stiffness_n_m_rad': 1e13}
    at_budget = NOMINAL.replace(motor_inertia_kg_m2=j_budget, **stiff)
    assert _three_sigma_arcsec_by_frequency(at_budget) == pytest.approx(5.1, rel=5e-3)
    p = NOMINAL.replace(motor_inertia_kg_m2=j_factor, crossover_rad_s=1.5)
    ratio = (_three_sigma_arcsec_by_frequency(p.replace(model='flexible'))
             / _three_sigma_arcsec_by_frequency(p.replace(**stiff)))
    assert ratio == pytest.approx(7.0, rel=5e-3)
    assert (round(j_budget, 5), round(j_factor, 5)) == (0.00309, 0.00193)   # per motor
    # the README's table ends: the rigid error falls with J_m, the flexible one rises
    got = {(j, m): _three_sigma_arcsec_by_frequency(NOMINAL.replace(
        motor_inertia_kg_m2=j, **(stiff if m == 'rigid' else {'model': m})))
        for j in (1e-3, 1e-2) for m in ('rigid', 'flexible')}
    assert [round(got[k], 1) for k in sorted(got)] == [55.6, 9.9, 67.2, 2.0]
    rows = {r['motor_inertia_kg_m2']: r
            for r in studies.motor_inertia_rows(NOMINAL, (1e-3, 1e-2))}
    assert rows[1e-3]['flexible'] == pytest.approx(got[(1e-3, 'flexible')], rel=1e-4)
    assert rows[1e-2]['rigid'] == pytest.approx(got[(1e-2, 'rigid')], rel=3e-3)


def test_every_verdict_follows_its_numbers():
    # issue 14: three of the claims table's verdicts were fixed text
    def verdicts(base):
        return {claim.split(':')[0]: verdict for claim, _, verdict in
                studies.memo_claims(base)}
    nominal = verdicts(NOMINAL)
    assert nominal['Spec 3.2.8'].startswith('within the budget: rigid')
    assert nominal['Fig. 4.3'].startswith('disagrees: 2.1x')
    assert nominal['Fig. 4.5'].startswith('disagrees: the tach lowers the error by 25 %')
    # Eq. 1.42's tau_m: J_m alone damps the rigid axis 1.25x less (4.42 against 3.54)
    assert nominal['tau_m, defined twice'] == 'the reading changes the error by up to 25 %'
    _, j_factor = studies.implied_motor_inertia(NOMINAL)
    light = verdicts(NOMINAL.replace(motor_inertia_kg_m2=j_factor))
    assert light['Fig. 4.3'].startswith('agrees')
    assert light['Spec 3.2.8'] == 'no model is within the budget'
