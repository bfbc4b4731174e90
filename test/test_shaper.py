"""Reference shaping (vla_servo.shaper) against closed forms of the bang-bang profile, and
through the axis servo with the plant: a 10 deg local position step within the spec's
acceleration, a re-entry after a restart within the limits, a full-speed approach that
stops before the switch, and tracks passing through unchanged."""

import math

import pytest

from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant, DriveInput
from vla_servo.axis_loop import (AxisLoopParams, MODE_LOCAL_POSITION, MODE_REMOTE_POSITION)
from vla_servo.axis_servo import AxisServo, AxisServoConfig, shaper_limits
from vla_servo.shaper import ReferenceShaper, ShaperLimits

DEG = math.pi / 180.0
V = 20.0 * DEG / 60.0            # spec 3.2.7.1: 20 deg/min
A = 15.0 * DEG / 3600.0          # spec 3.2.7.1: 15 deg/min^2
DT = 0.02
FIDELITY = 'flexible'
LIM = ShaperLimits(V, A, -270.0 * DEG, 270.0 * DEG)


def _run(shaper, target, n, x0=0.0, v0=0.0):
    out = []
    for _ in range(n):
        out.append(shaper.step(target, 0.0, 0.0, DT, x0, v0))
    return out


@pytest.mark.parametrize('step_deg', [0.5, 10.0, 40.0, -25.0])
def test_a_step_follows_the_minimum_time_profile_within_the_limits(step_deg):
    d = step_deg * DEG
    # closed form of the time-optimal rest-to-rest move: triangular when d < V^2 / A
    t_opt = 2.0 * math.sqrt(abs(d) / A) if abs(d) < V * V / A else abs(d) / V + V / A
    s = ReferenceShaper(LIM)
    out = _run(s, d, int(1.3 * t_opt / DT) + 100)
    xs = [o[0] for o in out]
    vs = [o[1] for o in out]
    assert max(abs(v) for v in vs) <= V * (1 + 1e-9)
    accel = [(b - a) / DT for a, b in zip(vs, vs[1:])]
    assert max(abs(a) for a in accel) <= A * (1 + 1e-6)
    arrive = next(k for k, x in enumerate(xs) if abs(x - d) <= 0.5 / 3600 * DEG) * DT
    # the last 0.5 arcsec take sqrt(2 x 0.5 arcsec / A) = 0.26 s of the optimum
    assert t_opt - 0.3 <= arrive <= 1.03 * t_opt + 0.5
    assert xs[-1] == d and vs[-1] == 0.0 and not s.shaping      # met: passes through


def test_a_track_within_the_limits_passes_through_value_for_value():
    s = ReferenceShaper(LIM)
    for k in range(3000):
        t = k * DT
        x, v, a = 0.3 + 1e-4 * t + 0.5 * 2e-7 * t * t, 1e-4 + 2e-7 * t, 2e-7
        assert s.step(x, v, a, DT, 0.3, 1e-4) == (x, v, a)


def test_a_target_beyond_the_soft_limit_stops_at_it_from_full_speed():
    lim = ShaperLimits(V, A, -0.5, 0.5)
    s = ReferenceShaper(lim)
    xs, vs = [], []
    x0 = 0.5 - 30.0 * DEG                    # 30 deg away, well past the stopping distance
    for _ in range(20000):
        x, v, _a = s.step(2.0, 0.0, 0.0, DT, x0, V)
        xs.append(x)
        vs.append(v)
    assert max(xs) <= 0.5 and xs[-1] == 0.5 and vs[-1] == 0.0
    accel = [(b - a) / DT for a, b in zip(vs, vs[1:])]
    assert max(abs(a) for a in accel) <= A * (1 + 1e-6)


def test_limits_refuse_a_degenerate_envelope():
    with pytest.raises(ValueError):
        ShaperLimits(0.0, A, -1.0, 1.0)
    with pytest.raises(ValueError):
        ShaperLimits(V, A, 1.0, 1.0)


def _closed_loop(axis, mode, command, seconds, start_rad, interpolate=True):
    """AxisServo + the flexible plant (calm), as the graph runs them at 50 Hz; return the
    servo, the plant, the servo's references, and the boresight rate of every 1 ms step."""
    plant = AntennaPlant(PlantParams.from_dict({'fidelity': FIDELITY,
                                                'wind.preset': 'calm'}), seed=1,
                         **{f'{axis}0_rad': start_rad})
    servo = AxisServo(AxisLoopParams.for_axis(axis),
                      AxisServoConfig(encoder_interpolation=interpolate), axis=axis)
    refs, rates = [], []
    for k in range(int(seconds / DT)):
        t = k * DT
        servo.set_mode(mode, False, t)
        command(servo, t)
        s = plant.sensors(axis)
        r = servo.step(t, t, s.encoder_angle_rad, s.tach_rate_rad_s, any(s.limit_upper),
                       any(s.limit_lower), s.current_limited, s.motor_current_a)
        refs.append(r.reference_rad)
        o = r.loop
        drive = DriveInput(o.power_on, o.brakes_released,
                           rate_command_rad_s=o.rate_command_rad_s,
                           current_feedforward_a=o.current_feedforward_a)
        for _ in range(20):
            plant.step(0.001, **{axis: drive})
            rates.append(getattr(plant.truth(), f'{axis}_rate_rad_s'))
    return servo, plant, refs, rates


def _envelope(refs):
    """(max |rate| / V, max |acceleration| / A) of a reference sampled at DT."""
    v = [(b - a) / DT for a, b in zip(refs, refs[1:])]
    acc = [(b - a) / DT for a, b in zip(v, v[1:])]
    return max(map(abs, v)) / V, max(map(abs, acc)) / A


def _mean_accel_peak(rates, window_s=1.0):
    """[rad/s^2] the largest boresight acceleration in means over ``window_s`` (1 s: the
    structural modes at 2.0 and 2.8 Hz average out; the antenna's motion does not)."""
    n = int(window_s / 0.001)
    return max(abs(b - a) for a, b in zip(rates, rates[n:])) / window_s


@pytest.mark.parametrize('axis, start_rad, step_deg', [
    ('az', 1.0, 10.0), ('el', 0.6, 10.0),
    ('az', 1.0, -30.0),                        # reaches 20 deg/min: a leg at full speed
    ('el', 0.6 + 4.5 / 3600 * DEG, 10.0),      # starts half an encoder count off its reading
])
def test_a_local_position_step_keeps_the_boresight_within_the_envelope(axis, start_rad,
                                                                       step_deg):
    # review finding: a 10 deg step gave 514x the acceleration and 1.45x the rate of spec
    # 3.2.7.1; done-means of issue 13: the boresight acceleration within 1.1x
    target = start_rad + step_deg * DEG

    def command(servo, t):
        if t == 1.0:
            assert servo.local_position(target) == ''
    t_move = (2.0 * math.sqrt(abs(step_deg) * DEG / A) if abs(step_deg) * DEG < V * V / A
              else abs(step_deg) * DEG / V + V / A)
    servo, plant, refs, rates = _closed_loop(axis, MODE_LOCAL_POSITION, command,
                                             t_move + 12.0, start_rad)
    v_ref, a_ref = _envelope(refs)
    assert v_ref <= 1.0 + 1e-6 and a_ref <= 1.0 + 1e-3       # the reference: exactly
    assert max(map(abs, rates)) <= 1.02 * V                    # the boresight rate
    assert _mean_accel_peak(rates) <= 1.1 * A                  # and its acceleration
    assert getattr(plant.truth(), f'{axis}_axis_rad') == pytest.approx(
        target, abs=5.0 / 3600 * DEG)


def test_the_raw_encoder_counts_through_the_loop_break_the_envelope():
    # What the tach interpolation removes (vla_servo.reference.EncoderInterpolator): the
    # memo's loop on the raw 17-bit counts follows their quantisation error, which beats
    # slowly at 50 counts/s (495 arcsec/s at 50 Hz).
    def command(servo, t):
        if t == 1.0:
            assert servo.local_position(1.0 + 10.0 * DEG) == ''
    _, _, _, raw = _closed_loop('az', MODE_LOCAL_POSITION, command, 110.0, 1.0,
                                interpolate=False)
    assert _mean_accel_peak(raw) > 1.5 * A


def test_reentry_into_remote_after_a_restart_stays_within_the_limits():
    # review finding: re-entering remote position after a stop stepped 2.9-13.7 deg to
    # where the plan had moved on; a restarted servo now starts from the axis
    def command(servo, t):
        servo.pointing(t, 1.0 + 3.0 * DEG + 1e-4 * t, 1e-4, 0.0)   # the plan, 3 deg on
    servo, plant, refs, rates = _closed_loop('az', MODE_REMOTE_POSITION, command, 150.0, 1.0)
    v_ref, a_ref = _envelope(refs)
    assert v_ref <= 1.0 + 1e-6 and a_ref <= 1.0 + 1e-3
    assert max(map(abs, rates)) <= 1.02 * V
    assert not servo.shaper.shaping                      # caught up: tracking the plan
    assert refs[-1] == 1.0 + 3.0 * DEG + 1e-4 * (len(refs) - 1) * DT


def test_a_full_speed_approach_stops_before_the_switch_and_holds():
    # review finding: a full-speed approach tripped the switch and coasted 83 arcsec past
    p = AxisLoopParams.for_axis('el')
    soft = shaper_limits(p).upper_rad
    assert soft == p.upper_limit_rad - 0.05 * DEG

    def command(servo, t):
        servo.local_position(p.upper_limit_rad)            # at the switch angle
    servo, plant, refs, rates = _closed_loop('el', MODE_LOCAL_POSITION, command, 200.0,
                                             soft - 20.0 * DEG)
    assert max(refs) == soft
    el = plant.truth().el_axis_rad
    assert el == pytest.approx(soft, abs=5.0 / 3600 * DEG)
    assert not any(plant.sensors('el').limit_upper)


def test_catching_a_slew_late_never_overshoots_its_end():
    # The target slews 1 deg at A from rest (accelerate for T, decelerate for T, T =
    # sqrt(1 deg / A)); the shaped reference starts 2 s late (30 arcsec behind). Its braking curve
    # must allow for the target's own deceleration: closing on it at full relative braking
    # would overshoot the end by ~0.2 deg. Within A all along, and it stops at the end.
    shaper = ReferenceShaper(LIM)
    dist = 1.0 * DEG
    T = math.sqrt(dist / A)
    late = 2.0

    def target(t):
        if t < T:
            return 0.5 * A * t * t, A * t, A
        if t < 2 * T:
            u = t - T
            return 0.5 * dist + A * T * u - 0.5 * A * u * u, A * T - A * u, -A
        return dist, 0.0, 0.0

    xs, vs = [], []
    for k in range(int((2 * T + 30.0) / DT)):
        t = late + k * DT
        x, v, a = shaper.step(*target(t), DT, 0.0, 0.0)
        xs.append(x)
        vs.append(v)
        assert abs(a) <= A * (1 + 1e-6)
    assert max(xs) <= dist + 1.0 * DEG / 3600.0         # no overshoot past 1 arcsec
    assert xs[-1] == pytest.approx(dist, abs=1e-9) and vs[-1] == 0.0


def test_a_smoothed_step_ramps_its_acceleration_and_stays_in_the_envelope():
    # The moving average of N samples turns each acceleration step of the bang-bang profile
    # into a ramp over N samples: |change of a| per sample <= 2 A / N (+A to -A).
    n = 50
    s = ReferenceShaper(ShaperLimits(V, A, -270.0 * DEG, 270.0 * DEG, smoothing_samples=n))
    d = 10.0 * DEG
    out = _run(s, d, int((2.0 * math.sqrt(d / A) + 5.0) / DT))
    xs, vs, accs = zip(*out)
    assert max(map(abs, vs)) <= V * (1 + 1e-9)
    second = [(c - 2.0 * b + a) / DT ** 2 for a, b, c in zip(xs, xs[1:], xs[2:])]
    assert max(map(abs, second)) <= A * (1 + 1e-6)
    assert max(map(abs, accs)) <= A * (1 + 1e-9)
    jerk_steps = [abs(b - a) for a, b in zip(accs, accs[1:])]
    assert max(jerk_steps) <= 2.0 * A / n * (1 + 1e-6)
    assert xs[-1] == d and vs[-1] == 0.0 and not s.shaping


def test_a_smoothed_shaper_engages_on_a_moving_axis_bumplessly():
    # entering local position at full speed: the average starts on the axis at its rate
    n = 50
    s = ReferenceShaper(ShaperLimits(V, A, -270.0 * DEG, 270.0 * DEG, smoothing_samples=n))
    x0 = 0.3
    out = [s.step(x0 + 30.0 * DEG, 0.0, 0.0, DT, x0, V)]
    assert out[0][0] == pytest.approx(x0, abs=1e-12) and out[0][1] == pytest.approx(V)
    out += _run(s, x0 + 30.0 * DEG, int(200.0 / DT), x0, V)
    xs = [x0 - V * DT] + [o[0] for o in out]
    second = [(c - 2.0 * b + a) / DT ** 2 for a, b, c in zip(xs, xs[1:], xs[2:])]
    assert max(map(abs, second)) <= A * (1 + 1e-6)
    assert out[-1] == (x0 + 30.0 * DEG, 0.0, 0.0)
    with pytest.raises(ValueError, match='at rest'):
        s.step(1.0, 1e-4, 0.0, DT, 0.3, 0.0)


def test_a_smoothed_approach_to_the_soft_limit_stops_on_it():
    lim = ShaperLimits(V, A, -0.5, 0.5, smoothing_samples=50)
    s = ReferenceShaper(lim)
    xs = [s.step(2.0, 0.0, 0.0, DT, 0.5 - 30.0 * DEG, V)[0] for _ in range(20000)]
    assert max(xs) <= 0.5 and xs[-1] == 0.5
