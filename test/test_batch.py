"""The batch simulation closes the same cores as the graph; its errors match the analysis.

References are independent of the batch loop: the type-2 dynamic error coefficient
(memo Eq. 1.25-1.26, e = a/Ka) computed from the ephemeris' commanded acceleration, and
the 17-bit encoder quantum of spec 3.2.6.
"""

import math

import numpy as np
import pytest

from vla_bringup.batch import BatchConfig, run_many, run_tracking, source_position
from vla_ephemeris.tracker import FRAME_AZEL, FRAME_HADEC, SourceSpec, TrackerParams
from vla_plant.params import PlantParams, WindParams
from vla_servo.axis_loop import AxisLoopParams

LAT = math.radians(34.0784)
T0 = 1.8e9
QUANTUM = 2.0 * math.pi / 2 ** 17


def _worst_case_source():
    # Transit at E = 87.5 deg north of the zenith: the memo's worst azimuth case.
    return SourceSpec(name='wc', frame=FRAME_HADEC, ha_rad=-0.04 * math.pi / 12,
                      dec_rad=LAT + math.radians(2.5), epoch_unix_s=T0)


@pytest.fixture(scope='module', params=['memo', 'lqg'])
def calm_rigid_run(request):
    # both position laws keep the type-2 tracking (the LQG through its integral action)
    plant = PlantParams(fidelity='rigid', wind=WindParams(preset='calm'))
    loops = {a: AxisLoopParams.for_axis(a, controller=request.param) for a in ('az', 'el')}
    return run_tracking(BatchConfig(_worst_case_source(), T0, 90.0, plant=plant,
                                    loops=loops))


def test_acquires_and_tracks_within_the_type2_error(calm_rigid_run):
    r = calm_rigid_run
    assert r.acquired_s is not None and r.acquired_s < 60.0
    keep = r.t_s > r.acquired_s + 10.0
    # Commanded azimuth acceleration over the window, by differencing the command.
    dt = r.t_s[1] - r.t_s[0]
    accel = np.gradient(np.gradient(r.command_rad['az'], dt), dt)[keep]
    ka = AxisLoopParams.for_axis('az').compensation[2]
    # Without feedforward e = a/Ka; with feedforward smaller. Either way bounded by it,
    # plus the encoder quantisation the loop sees (q/2) and 10% for the digital loop.
    bound = 1.1 * np.max(np.abs(accel)) / ka + QUANTUM / 2.0
    assert np.max(np.abs(r.true_error_rad['az'][keep])) < bound


def test_servo_error_is_quantisation_limited(calm_rigid_run):
    r = calm_rigid_run
    keep = r.t_s > r.acquired_s + 10.0
    err = r.servo_error_rad['az'][keep]
    # Command minus a 17-bit encoder reading: uniform within +-q/2 of a good track, so
    # rms ~ q/sqrt(12); allow the loop's own small error on top (20%).
    assert np.sqrt(np.mean(err ** 2)) < 1.2 * QUANTUM / math.sqrt(12.0) + 1e-7


def test_source_position_matches_erfa():
    import erfa
    spec = _worst_case_source()
    az, el = source_position(spec, T0, TrackerParams())
    az_ref, el_ref = erfa.hd2ae(spec.ha_rad, spec.dec_rad, LAT)
    assert math.remainder(az - az_ref, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert el == pytest.approx(el_ref, abs=1e-9)
    fixed = SourceSpec(name='fixed', frame=FRAME_AZEL, az_rad=1.0, el_rad=0.7)
    assert source_position(fixed, T0, TrackerParams()) == (1.0, 0.7)


def test_rejected_source_raises_with_the_reason():
    bad = SourceSpec(name='bad', frame=FRAME_HADEC, dec_rad=math.radians(-80.0))
    with pytest.raises(ValueError, match='rejected'):
        run_tracking(BatchConfig(bad, T0, 1.0))


@pytest.mark.parametrize('field,value', [('duration_s', 0.0), ('rate_hz', math.nan),
                                         ('pointing_hz', 400.0)], ids=['zero', 'nan', 'fast'])
def test_config_refuses_a_loop_that_cannot_run(field, value):
    kwargs = dict(source=_worst_case_source(), start_unix_s=T0, duration_s=1.0)
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        BatchConfig(**kwargs)


# ---- the fast loop is the graph's code path; the vectorised form is N single runs --------

def _reference_run(config):
    """The closed loop written plainly, call by call as the nodes make them (the batch
    loop before its speed-up): Tracker.command and status at every pointing sample,
    AntennaPlant.sensors / truth / step with DriveInput; the supervisor core judging every
    sample, its enable through the drive's guard; the servo's reference shaping and its
    wait while the drive does not follow."""
    from vla_ephemeris.tracker import STATE_TRACKING, Tracker
    from vla_plant.drive_guard import DriveGuard
    from vla_plant.plant import AntennaPlant, DriveInput
    from vla_servo import modes as md
    from vla_servo.axis_loop import AxisLoop, OPERATING_MODES, drive_saturation
    from vla_servo.axis_servo import shaper_limits
    from vla_servo.reference import CommandReference, EncoderInterpolator
    from vla_servo.shaper import ReferenceShaper
    from vla_servo.supervisor import SERVO_TIMEOUT_S, Supervisor
    dt = 1.0 / config.rate_hz
    n = int(round(config.duration_s * config.rate_hz))
    next_j = 0            # the next pointing command, stamped next_j / pointing_hz
    tracker = Tracker(TrackerParams())
    az0, el0 = source_position(config.source, config.start_unix_s, tracker.params)
    az0 += config.start_offset_rad[0]
    el0 += config.start_offset_rad[1]
    assert tracker.set_source(config.source, config.start_unix_s, az0, el0).accepted
    plant = AntennaPlant(config.plant, seed=config.seed, az0_rad=az0, el0_rad=el0)
    sup = Supervisor(md.ModeParams(startup_hold_s=0.0), SERVO_TIMEOUT_S, 0.0)
    guard = DriveGuard()
    asked = False
    loops = {a: AxisLoop(AxisLoopParams.for_axis(a)) for a in ('az', 'el')}
    refs = {a: CommandReference() for a in ('az', 'el')}
    shapers = {a: ReferenceShaper(shaper_limits(AxisLoopParams.for_axis(a)))
               for a in ('az', 'el')}
    interpolators = {a: EncoderInterpolator(2.0 * math.pi / (1 << 17)) for a in ('az', 'el')}
    out = {'t': [], 'acquired': None}
    for a in ('az', 'el'):
        out[a] = []
    for k in range(n):
        t_s = k * dt
        sensed = {a: plant.sensors(a) for a in ('az', 'el')}
        for a, s in sensed.items():
            sup.sample(a, t_s, t_s, t_s - dt, s.tach_rate_rad_s, s.motor_current_a,
                       s.motor_overload, s.limit_upper, s.limit_lower, s.stow_pin_engaged,
                       s.encoder_angle_rad, s.drive_power_on, s.brake_set)
        sup.tick(t_s)
        if not asked and sup.machine.modes == {'az': md.MODE_STANDBY, 'el': md.MODE_STANDBY}:
            sup.machine.request_mode(md.AXIS_BOTH, config.mode, md.REQUESTER_REMOTE, t_s)
            asked = True
        guard.enable(t_s, *sup.drive_enable())
        if t_s >= next_j / config.pointing_hz - 1e-9:
            # the ephemeris' 20 Hz command, taken at the first sample at or after its stamp
            t_cmd = next_j / config.pointing_hz
            next_j += 1
            cmd = tracker.command(config.start_unix_s + t_cmd)
            for a in ('az', 'el'):
                refs[a].set(t_cmd, getattr(cmd, f'{a}_rad'),
                            getattr(cmd, f'{a}_rate_rad_s'), getattr(cmd, f'{a}_accel_rad_s2'))
            if out['acquired'] is None and \
                    tracker.status(config.start_unix_s + t_cmd).state == STATE_TRACKING:
                out['acquired'] = t_cmd
        drives, rows = {}, {}
        # (the servo's sample period comes from the stamps, as AxisServo takes it)
        dt_stamps = t_s - (k - 1) * dt if k else dt
        for a in ('az', 'el'):
            s = sensed[a]
            # the shaft between the encoder's counts, from the tach (every sample)
            pos = interpolators[a].position(s.encoder_angle_rad, s.tach_rate_rad_s, dt_stamps)
            mode = sup.machine.mode(a)
            if mode != config.mode:
                # (standby, pre-standby: no reference, the loop idle, brakes set)
                loops[a].reset()
                shapers[a].reset()
                o = loops[a].step(mode, 0.0, 0.0, 0.0, 0.0, 0.0, dt)
                drives[a] = DriveInput(o.power_on, o.brakes_released)
                rows[a] = (math.nan, s.encoder_angle_rad, o.error_rad,
                           sum(s.motor_current_a))
                continue
            r = refs[a].at(t_s, shapers[a].stopping_point(pos, s.tach_rate_rad_s))
            if mode in OPERATING_MODES and (not s.drive_power_on or any(s.brake_set)):
                # the drive not yet following: the loop waits at zero rate and asks for
                # power and release
                loops[a].reset()
                shapers[a].reset()
                drives[a] = DriveInput(True, True)
                rows[a] = (math.nan, s.encoder_angle_rad, r.position_rad - pos,
                           sum(s.motor_current_a))
                continue
            x, v, acc = shapers[a].step(r.position_rad, r.rate_rad_s, r.accel_rad_s2,
                                        dt_stamps, pos, s.tach_rate_rad_s)
            o = loops[a].step(mode, x, v, acc, pos, s.tach_rate_rad_s, dt_stamps,
                              limit_upper=any(s.limit_upper), limit_lower=any(s.limit_lower),
                              drive_saturation=drive_saturation(s.current_limited,
                                                                s.motor_current_a),
                              encoder_rad=s.encoder_angle_rad)
            drives[a] = DriveInput(o.power_on, o.brakes_released,
                                   rate_command_rad_s=o.rate_command_rad_s,
                                   current_feedforward_a=o.current_feedforward_a)
            rows[a] = (x, s.encoder_angle_rad, o.error_rad, sum(s.motor_current_a))
        for a in ('az', 'el'):
            guard.command(a, t_s)
        guard.apply(plant, t_s)
        if k % config.record_every == 0:
            tr = plant.truth()
            out['t'].append(t_s)
            for a in ('az', 'el'):
                out[a].append(rows[a] + (getattr(tr, f'{a}_boresight_rad'),
                                         getattr(tr, f'{a}_wind_torque_n_m')))
        plant.step(dt, az=drives['az'], el=drives['el'])
    return out


def _assert_same_as_reference(result, ref):
    assert result.acquired_s == ref['acquired']
    np.testing.assert_array_equal(result.t_s, ref['t'])
    for a in ('az', 'el'):
        cmd, enc, err, cur, bore, wind = (np.array(c) for c in zip(*ref[a]))
        np.testing.assert_array_equal(result.command_rad[a], cmd)
        np.testing.assert_array_equal(result.encoder_rad[a], enc)
        np.testing.assert_array_equal(result.servo_error_rad[a], err)
        np.testing.assert_array_equal(result.motor_current_a[a], cur)
        np.testing.assert_array_equal(result.boresight_rad[a], bore)
        np.testing.assert_array_equal(result.true_error_rad[a], cmd - bore)
        np.testing.assert_array_equal(result.wind_torque_n_m[a], wind)


def test_run_tracking_equals_the_plain_node_style_loop():
    """Flexible plant, worst-case wind, through acquisition (43 s): the same bits."""
    plant = PlantParams(fidelity='flexible', wind=WindParams(preset='worst_case'))
    config = BatchConfig(_worst_case_source(), T0, 50.0, plant=plant, seed=3, record_every=2)
    result = run_tracking(config)
    assert result.acquired_s is not None
    _assert_same_as_reference(result, _reference_run(config))


def _many_configs(duration_s):
    wc = _worst_case_source()
    fixed = SourceSpec(name='fixed', frame=FRAME_AZEL, az_rad=1.0, el_rad=0.9)
    flex = PlantParams(fidelity='flexible', wind=WindParams(preset='worst_case'))
    out = [BatchConfig(wc, T0, duration_s, plant=flex, seed=s) for s in range(3)]
    out.append(BatchConfig(fixed, T0, duration_s, seed=4, start_offset_rad=(0.01, -0.005),
                           plant=PlantParams(fidelity='geared'), pointing_hz=10.0,
                           record_every=3))
    out.append(BatchConfig(wc, T0, duration_s, seed=5,
                           plant=PlantParams(fidelity='rigid', wind=WindParams(preset='calm'))))
    return out


@pytest.mark.parametrize('parallel', [False, True], ids=['serial', 'prange'])
def test_run_many_equals_single_runs(parallel):
    """Monte Carlo seeds and mixed antennas in lockstep: each run as run_tracking alone."""
    configs = _many_configs(8.0)
    many = run_many(configs, parallel=parallel)
    assert len(many) == len(configs)
    for config, got in zip(configs, many):
        one = run_tracking(config)
        assert got.acquired_s == one.acquired_s
        np.testing.assert_array_equal(got.t_s, one.t_s)
        for name in ('command_rad', 'encoder_rad', 'boresight_rad', 'servo_error_rad',
                     'true_error_rad', 'motor_current_a', 'wind_torque_n_m'):
            for a in ('az', 'el'):
                np.testing.assert_array_equal(getattr(got, name)[a], getattr(one, name)[a])
    # different seeds are different runs
    assert not np.array_equal(many[0].wind_torque_n_m['az'], many[1].wind_torque_n_m['az'])


def test_run_many_refuses_configs_that_cannot_share_a_loop():
    a = BatchConfig(_worst_case_source(), T0, 1.0)
    with pytest.raises(ValueError, match='rate_hz'):
        run_many([a, BatchConfig(_worst_case_source(), T0, 1.0, rate_hz=100.0)])
    with pytest.raises(ValueError, match='duration_s'):
        run_many([a, BatchConfig(_worst_case_source(), T0, 2.0)])
    assert run_many([]) == []
