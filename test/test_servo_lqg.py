"""The LQG position loop (vla_servo.lqg): its model, its closed-loop figures, its
robustness, bumpless transfers and the batch.

References are independent of the module's own analysis: the rate-loop model against
design.lifted_rate_loop (python-control's ZOH, a separate construction); the Lyapunov
figures against a seeded simulation of AxisLoop (the run-time law) on the lifted model;
the batch against the memo's loop in the same run.
"""

import math

import numpy as np
import pytest

from vla_plant.params import AxisParams
from vla_servo import lqg
from vla_servo.axis_loop import MODE_REMOTE_POSITION, AxisLoop, AxisLoopParams
from vla_servo.design import ROBUSTNESS_CASES, lifted_rate_loop, perturbed_plant

ARCSEC = math.pi / 180.0 / 3600.0


def _params(axis='az', **kw):
    return AxisLoopParams.for_axis(axis, controller='lqg', **kw)


def test_the_sensor_noise_of_the_figures_is_the_plants():
    a = AxisParams()
    assert lqg.SENSOR_TACH_NOISE_RAD_S == a.tach_noise_rad_s
    assert lqg.SENSOR_CURRENT_NOISE_A == a.current_noise_a


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_the_lifted_model_is_the_designs_rate_loop(axis):
    p = _params(axis)
    m = lqg.lifted_axis(p, 'flexible', bias=False)
    ref = lifted_rate_loop(p, 'flexible')
    # encoder response to a held unit rate command, both models, 50 samples
    x = np.zeros(m.a.shape[0])
    xr = np.zeros(ref.A.shape[0])
    for _ in range(50):
        enc, enc_ref = m.c[0] @ x, float((ref.C @ xr)[0])
        assert enc == pytest.approx(enc_ref, rel=1e-9, abs=1e-15)
        x = m.a @ x + m.b[:, 0]
        xr = ref.A @ xr + ref.B[:, 0]


def _simulate(p, n, seed=1, switch_to=None, switch_at=None):
    """AxisLoop (the run-time law) on the lifted model, holding a fixed command; the
    drive's current over each period's last step from the model's current rows. At
    sample ``switch_at`` the loop is rebuilt with ``switch_to`` (AxisServo.retune)."""
    loop = AxisLoop(p)
    true = lqg.lifted_axis(p, 'flexible', bias=False,
                           tach_noise_rad_s=lqg.SENSOR_TACH_NOISE_RAD_S,
                           current_noise_a=lqg.SENSOR_CURRENT_NOISE_A)
    rng = np.random.default_rng(seed)
    chol = np.linalg.cholesky(true.q + 1e-30 * np.eye(true.a.shape[0]))
    sd = np.sqrt(np.diag(true.r))
    row, dj = true.current_rows[-1]
    x = np.zeros(true.a.shape[0])
    cur = 0.0
    mid = 0.5 * (p.lower_limit_rad + p.upper_limit_rad)   # held mid-travel, x about it
    theta, current, commands = [], [], []
    for k in range(n):
        if k == switch_at:
            old, loop = loop, AxisLoop(switch_to)
            loop.take_over(old)
        enc = true.c[0] @ x + sd[0] * rng.standard_normal()
        tach = true.c[1] @ x + sd[1] * rng.standard_normal()
        out = loop.step(MODE_REMOTE_POSITION, mid, 0.0, 0.0, mid + enc, tach,
                        p.position_period_s, motor_current_a=cur)
        u = out.rate_command_rad_s
        commands.append((u, loop._law is not None and loop._law.in_command))
        cur = float((row @ x)[0] + dj * u) + math.sqrt(2.0) * lqg.SENSOR_CURRENT_NOISE_A \
            * rng.standard_normal()
        current.append(cur)
        x = true.a @ x + true.b[:, 0] * u + chol @ rng.standard_normal(x.size)
        theta.append(true.c_boresight[0] @ x)
    return np.array(theta), np.array(current), commands, loop


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_the_figures_agree_with_a_simulation_of_the_law(axis):
    p = _params(axis)
    f = lqg.figures(lqg.design(p))
    theta, current, _, _ = _simulate(p, 45000)
    keep = slice(15000, None)            # the filter has converged, the memo's phase gone
    sim_3sigma = 3.0 * np.std(theta[keep]) / ARCSEC
    torque = p.gear_ratio * p.torque_constant_n_m_a * np.std(current[keep]) / 1.3558179483
    # 600 s of a process with a 2.8 s correlation time: about 5 % sampling error
    assert sim_3sigma == pytest.approx(f.boresight_3sigma_arcsec, rel=0.12)
    # the simulated current is the last drive step's; the figure averages all steps
    assert torque == pytest.approx(f.torque_rms_ft_lb, rel=0.15)


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_stable_on_every_plant_of_the_sweep_but_one_train_unloaded(axis):
    p = _params(axis)
    d = lqg.design(p)
    for case, _, _ in ROBUSTNESS_CASES:
        fidelity, plant = perturbed_plant(p, case)
        f = lqg.figures(d, fidelity, plant)
        assert f.stable == (case != 'geared, one train unloaded'), (case, f)
    assert lqg.figures(d, 'rigid').stable


def test_the_nominal_lqg_beats_the_memo_loop_at_its_torque():
    from vla_servo.design import wind_response
    for axis in ('az', 'el'):
        p = _params(axis)
        f = lqg.figures(lqg.design(p))
        memo = wind_response(p, 'flexible')
        assert f.boresight_3sigma_arcsec < 0.7 * 3.0 * memo.boresight_rad / ARCSEC
        assert f.torque_rms_ft_lb < 1.1 * memo.torque_n_m / 1.3558179483


def test_engage_and_handover_are_bumpless():
    p = _params('az')
    _, _, commands, _ = _simulate(p, 300)
    handover = int(round(p.lqg_handover_s / p.position_period_s))
    assert not commands[handover - 1][1] and commands[handover][1]
    # the LQG's first command is the command the drive held
    assert commands[handover][0] == pytest.approx(commands[handover - 1][0], abs=1e-15)


def test_switching_the_law_at_run_time_is_bumpless():
    # the servo's retune: memo -> lqg while holding in the worst-case gusts
    memo = AxisLoopParams.for_axis('az')
    _, _, commands, _ = _simulate(memo, 900, switch_to=_params('az'), switch_at=500)
    u = np.array([c[0] for c in commands])
    steps = np.abs(np.diff(u))                   # steps[k - 1]: from sample k - 1 to k
    memo_typical = np.percentile(steps[100:499], 99)
    assert steps[499] <= memo_typical            # the new loop starts from the held command
    handover = 500 + int(round(_params('az').lqg_handover_s / 0.02))
    assert not commands[handover - 1][1] and commands[handover][1]
    lqg_typical = np.percentile(steps[handover + 10:], 99)
    assert steps[handover - 1] <= lqg_typical    # the LQG's first command is the held one


def test_a_gear_train_crossing_its_backlash_hands_back_to_the_memo_law():
    p = _params('az')
    loop = AxisLoop(p)
    handover = int(round(p.lqg_handover_s / p.position_period_s))
    for _ in range(handover + 1):
        loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02, motor_current_a=0.0)
    assert loop._law.in_command
    tach = 2.0 * ARCSEC
    out = loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, tach, 0.02,
                    motor_current_a=0.0, trains_loaded=False)
    assert not loop._law.in_command
    # the memo's law re-engaged from the measured rate (its integrator at the tach rate)
    assert out.rate_command_rad_s == pytest.approx(tach, rel=1e-9)
    # the memo's law commands lqg_handover_s from the crossing's sample, then the LQG's
    for _ in range(handover - 1):
        loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02, motor_current_a=0.0)
    assert not loop._law.in_command
    loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02, motor_current_a=0.0)
    assert loop._law.in_command


def test_the_lqg_needs_the_motor_current():
    loop = AxisLoop(_params('az'))
    with pytest.raises(ValueError, match='motor_current_a'):
        loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02)


@pytest.mark.parametrize('bad', [dict(controller='pid'), dict(lqg_integral_weight=0.0),
                                 dict(lqg_torque_weight=-1.0), dict(lqg_handover_s=-1.0),
                                 dict(controller='lqg', rate_loop_ki_per_s=1.0)])
def test_bad_lqg_parameters_are_refused(bad):
    with pytest.raises(ValueError):
        lqg.design(AxisLoopParams.for_axis('az', **bad))


@pytest.mark.parametrize('change, plant', [
    (dict(lqg_torque_weight=1.0, lqg_rate_weight=0.0, lqg_rate_step_weight=0.0,
          lqg_current_noise_a=0.01), 'geared'),          # (and the rigid)
    (dict(lqg_current_noise_a=1e-9), 'rigid'),     # review finding: was taken, oscillated
])
def test_check_design_refuses_an_lqg_unstable_on_any_plant(change, plant):
    with pytest.raises(ValueError, match=f'unstable on .*the {plant} plant'):
        lqg.check_design(_params('az', **change))


@pytest.mark.parametrize('axis', ['az', 'el'])
def test_the_default_lqg_is_stable_on_every_plant(axis):
    assert all(f.stable for f in lqg.check_design(_params(axis)).values())


def test_in_the_batch_the_lqg_halves_the_memo_loops_excess_at_its_torque():
    """The whole batch (the nonlinear plant: friction, backlash, quantisation, the
    supervisor): flexible plant, worst-case gusts, 120 s, one seed, both laws."""
    from vla_bringup.batch import BatchConfig, run_tracking
    from vla_ephemeris.tracker import FRAME_HADEC, SourceSpec
    from vla_plant.params import PlantParams, WindParams
    t0 = 1.8e9
    src = SourceSpec(name='s', frame=FRAME_HADEC, ha_rad=-0.5, dec_rad=math.radians(20.0),
                     epoch_unix_s=t0)
    plant = PlantParams(fidelity='flexible', wind=WindParams(preset='worst_case'))
    out = {}
    for law in ('memo', 'lqg'):
        loops = {a: AxisLoopParams.for_axis(a, controller=law) for a in ('az', 'el')}
        r = run_tracking(BatchConfig(src, t0, 120.0, plant=plant, loops=loops, seed=1))
        keep = r.t_s > r.acquired_s + 20.0
        out[law] = {a: (3.0 * np.std(r.true_error_rad[a][keep]) / ARCSEC,
                        np.std(r.motor_current_a[a][keep]),
                        np.max(np.abs(r.motor_current_a[a][keep]))) for a in ('az', 'el')}
    limit = 2.0 * AxisLoopParams().current_limit_a
    for a in ('az', 'el'):
        memo, lq = out['memo'][a], out['lqg'][a]
        assert lq[0] < 0.8 * memo[0], (a, out)
        assert lq[1] < 1.15 * memo[1], (a, out)      # at about the memo's torque
        assert lq[2] < 0.9 * limit, (a, out)         # and clear of the current limit
