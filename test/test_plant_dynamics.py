"""Plant dynamics against python-control transfer functions derived by hand from the memo.

The transfer functions are written here from the physical equations (memo Eq. 1.17,
1.37-1.38 with seed-reading's dots, 1.46-1.48), not from the plant's state matrices:

- rigid: theta / T_d = 1 / (J s^2), J = J_a + 2 n^2 J_m, T_d = n K_T (i1 + i2).
- flexible: with c = f s + K_s and J_M = 2 n^2 J_m,
  (J_M s^2 + c) theta_m - c theta = T_d and -c theta_m + (J_a s^2 + c) theta = T_w, so
  D = J_M J_a s^4 + (J_M + J_a) c s^2, theta/T_d = c/D, theta_m/T_d = (J_a s^2 + c)/D,
  theta/T_w = (J_M s^2 + c)/D.
- geared: the massless gear-output node puts K_g in series with c,
  K_e = K_g c / (K_g + c), and the flexible formulas hold with c -> K_e.
- locked rotor (brakes set): theta/T_w = 1/(J_a s^2 + K_e) with K_e = c or the series K_e.

The plant holds its inputs over each 1 ms step, so the reference is the ZOH-sampled
transfer function (control.sample_system) driven by the same sequence: the two agree to
rounding.
"""

import math

import control
import numpy as np
import pytest

from vla_plant.params import FT_LB, PlantParams
from vla_plant.plant import AntennaPlant, DriveInput

H = 1e-3
S = control.tf('s')
BIAS_A = 1.218          # 10% of rated current (brief: anti-backlash torque bias)


def frictionless(fidelity, **extra):
    """Nominal plant without friction and wind (the linear part alone); the open-loop
    current steps here outrun the drive's overspeed trip, which is tested on its own."""
    d = {'fidelity': fidelity, 'wind.preset': 'calm'}
    for ax in ('az', 'el'):
        d[f'{ax}.breakout_torque_n_m'] = 0.0
        d[f'{ax}.coulomb_torque_n_m'] = 0.0
        d[f'{ax}.overspeed_trip_rad_s'] = 1.0
    d.update(extra)
    return PlantParams.from_dict(d)


def axis_numbers(axis):
    """The memo's/brief's numbers, converted here independently of params.py."""
    n, kt, jm = 31500.0, 0.5, 0.005
    if axis == 'az':
        ja, ks = 1.8e6 * FT_LB, 2.84e8 * FT_LB       # memo Eq. 1.43
    else:
        ja, ks = 1.2e6 * FT_LB, 3.6e8 * FT_LB       # brief's chosen elevation values
    f = 2 * 0.02 * math.sqrt(ks * ja)                # memo Eq. 1.44 reading
    kg = 1e9 * FT_LB                                 # memo Eq. 1.45
    return dict(n=n, kt=kt, jm=jm, ja=ja, ks=ks, f=f, kg=kg, jM=2 * n * n * jm)


def reference_tfs(axis, fidelity):
    """(theta/T_d, theta_m/T_d, theta/T_w) from the equations in the module docstring."""
    v = axis_numbers(axis)
    if fidelity == 'rigid':
        g = 1 / ((v['ja'] + v['jM']) * S ** 2)
        return g, g, g
    c = v['f'] * S + v['ks']
    if fidelity == 'flexible':
        num_c, den_k = c, 1
    else:
        num_c, den_k = v['kg'] * c, v['kg'] + c        # K_e = num_c / den_k
    # multiply through by den_k: D' = J_M J_a s^4 den_k + (J_M + J_a) num_c s^2
    d = v['jM'] * v['ja'] * S ** 4 * den_k + (v['jM'] + v['ja']) * num_c * S ** 2
    return (num_c / d, (v['ja'] * S ** 2 * den_k + num_c) / d,
            (v['jM'] * S ** 2 * den_k + num_c) / d)


def simulate(plant, axis, currents=None, torques=None):
    """Step ``plant`` 1 ms at a time; return the boresight and drive-body angles."""
    n = len(currents if currents is not None else torques)
    bore = np.empty(n + 1)
    drive = np.empty(n + 1)
    idx = 'az' if axis == 'az' else 'el'
    bore[0] = getattr(plant.truth(), f'{idx}_boresight_rad')
    drive[0] = plant.state(axis)[0]
    for k in range(n):
        if currents is not None:
            d = currents[k] / 2
            plant.set_drive(axis, DriveInput(True, True, (d + BIAS_A, d - BIAS_A)))
        else:
            plant.set_drive(axis, DriveInput(True, True, (BIAS_A, -BIAS_A)))
            plant.set_disturbance_torque(axis, torques[k])
        plant.step(H)
        bore[k + 1] = getattr(plant.truth(), f'{idx}_boresight_rad')
        drive[k + 1] = plant.state(axis)[0]
    return bore, drive


def zoh_response(g, u):
    """Response of the ZOH-sampled ``g`` to the held sequence ``u`` (python-control)."""
    gd = control.sample_system(control.ss(g), H, method='zoh')
    t = np.arange(len(u) + 1) * H
    res = control.forced_response(gd, T=t, U=np.append(u, 0.0))
    return np.asarray(res.outputs)


def doublet(n, amp):
    """+amp for n/4 samples, -amp for n/4, then 0: a bounded motion of an integrator."""
    u = np.zeros(n)
    u[:n // 4] = amp
    u[n // 4:n // 2] = -amp
    return u


def assert_close(actual, expected, what):
    scale = np.max(np.abs(expected))
    assert scale > 0
    err = np.max(np.abs(actual - expected))
    assert err <= 1e-6 * scale + 1e-12, f'{what}: max error {err:.3e} of {scale:.3e}'


CASES = [(f, a) for f in ('rigid', 'flexible', 'geared') for a in ('az', 'el')]


@pytest.mark.parametrize('fidelity,axis', CASES, ids=[f'{f}-{a}' for f, a in CASES])
def test_current_to_angle_matches_transfer_function(fidelity, axis):
    """Motor current -> boresight and motor-side angle (memo Eq. 1.16-1.20, 1.37-1.38)."""
    az0, el0 = 0.2, 1.0
    plant = AntennaPlant(frictionless(fidelity), seed=1, az0_rad=az0, el0_rad=el0)
    v = axis_numbers(axis)
    i = doublet(1200, 2.0)                        # |i/2| < bias: both trains stay engaged
    bore, drive = simulate(plant, axis, currents=i)
    g_bore, g_drive, _ = reference_tfs(axis, fidelity)
    t_d = v['n'] * v['kt'] * i                    # memo Eq. 1.16, two motors
    x0 = az0 if axis == 'az' else el0
    assert_close(bore - x0, zoh_response(g_bore, t_d), 'boresight')
    assert_close(drive - x0, zoh_response(g_drive, t_d), 'drive body')


@pytest.mark.parametrize('fidelity,axis', CASES, ids=[f'{f}-{a}' for f, a in CASES])
def test_wind_torque_to_angle_matches_transfer_function(fidelity, axis):
    """Wind torque on the antenna -> boresight (memo Eq. 1.20, 1.38, 1.47)."""
    plant = AntennaPlant(frictionless(fidelity), seed=1, az0_rad=0.0, el0_rad=1.0)
    t = np.arange(1500) * H
    tw = 3.0e4 * np.sin(2 * math.pi * 1.3 * t) * (t < 1.0)
    bore, _ = simulate(plant, axis, torques=tw)
    x0 = 0.0 if axis == 'az' else 1.0
    assert_close(bore - x0, zoh_response(reference_tfs(axis, fidelity)[2], tw), 'boresight')


def locked_rotor_tf(axis, fidelity):
    """theta/T_w with the motor side held: 1/(J_a s^2 + K_e)."""
    v = axis_numbers(axis)
    c = v['f'] * S + v['ks']
    if fidelity == 'flexible':
        return 1 / (v['ja'] * S ** 2 + c)
    return (v['kg'] + c) / (v['ja'] * S ** 2 * (v['kg'] + c) + v['kg'] * c)


LOCKED = [(f, a) for f in ('flexible', 'geared') for a in ('az', 'el')]


@pytest.mark.parametrize('fidelity,axis', LOCKED, ids=[f'{f}-{a}' for f, a in LOCKED])
def test_locked_rotor_frequency_response(fidelity, axis):
    """Brakes set: the steady sinusoidal gain at 3 frequencies equals |G(e^{jwh})|."""
    g = control.sample_system(control.ss(locked_rotor_tf(axis, fidelity)), H, method='zoh')
    v = axis_numbers(axis)
    wn = math.sqrt(v['ks'] / v['ja'])
    for w in (0.5 * wn, wn, 2.0 * wn):
        plant = AntennaPlant(frictionless(fidelity), seed=1, az0_rad=0.0, el0_rad=1.0)
        n = 12000
        t = np.arange(n) * H
        amp = 1.0e4
        bore = np.empty(n)
        for k in range(n):
            plant.set_disturbance_torque(axis, amp * math.sin(w * t[k]))
            plant.step(H)
            bore[k] = getattr(plant.truth(), f'{axis}_boresight_rad')
        x0 = 0.0 if axis == 'az' else 1.0
        # the simulated response to the same held input, from python-control
        ref = np.asarray(control.forced_response(g, T=t, U=amp * np.sin(w * t)).outputs)
        assert_close(bore[:-1] - x0, ref[1:], f'w={w:.2f}')
        # and the steady gain of the last 4 s against the discrete frequency response
        tail = slice(n - 4000, n)
        basis = np.column_stack([np.sin(w * t[tail]), np.cos(w * t[tail]),
                                 np.ones(4000)])
        coef = np.linalg.lstsq(basis, bore[tail] - x0, rcond=None)[0]
        gain = math.hypot(coef[0], coef[1]) / amp
        expect = abs(complex(g(np.exp(1j * w * H))))
        # transient left after 8 s: exp(-zeta wn 8) < 0.17 for wn > 11 rad/s
        assert gain == pytest.approx(expect, rel=0.25)


@pytest.mark.parametrize('fidelity,axis', LOCKED, ids=[f'{f}-{a}' for f, a in LOCKED])
def test_locked_rotor_resonance_frequency(fidelity, axis):
    """Ring-down with the brakes set: frequency vs sqrt(K_s/J_a) (flexible) or the series
    stiffness K_s K_g/(K_s + K_g) (geared); damping vs zeta = 0.02 or the root pair."""
    v = axis_numbers(axis)
    plant = AntennaPlant(frictionless(fidelity), seed=1, az0_rad=0.0, el0_rad=1.0)
    plant.set_disturbance_torque(axis, 2.0e5)
    plant.step(H)                        # a 1 ms torque pulse
    plant.set_disturbance_torque(axis, 0.0)
    n = 8000
    x = np.empty(n)
    x0 = 0.0 if axis == 'az' else 1.0
    for k in range(n):
        plant.step(H)
        x[k] = getattr(plant.truth(), f'{axis}_boresight_rad') - x0
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    frac = -x[up] / (x[up + 1] - x[up])
    t_up = (up + frac) * H
    w_meas = 2 * math.pi / np.mean(np.diff(t_up))
    if fidelity == 'flexible':
        wn, zeta = math.sqrt(v['ks'] / v['ja']), 0.02          # memo Eq. 1.43-1.44
    else:
        # J_a s^2 (K_g + K_s + f s) + K_g (K_s + f s) = 0: the oscillatory root pair
        den = [v['ja'] * v['f'], v['ja'] * (v['kg'] + v['ks']), v['kg'] * v['f'],
               v['kg'] * v['ks']]
        r = [z for z in np.roots(den) if abs(z.imag) > 1.0][0]
        wn, zeta = abs(r), -r.real / abs(r)
        # close to the series stiffness K_s K_g / (K_s + K_g)
        assert wn == pytest.approx(math.sqrt(v['ks'] * v['kg'] / (v['ks'] + v['kg'])
                                             / v['ja']), rel=0.01)
    assert w_meas == pytest.approx(wn * math.sqrt(1 - zeta ** 2), rel=0.005)
    peaks = np.array([np.max(x[a:b]) for a, b in zip(up[:-1], up[1:])])
    delta = np.mean(np.log(peaks[:-1] / peaks[1:]))
    zeta_meas = delta / math.sqrt(4 * math.pi ** 2 + delta ** 2)
    assert zeta_meas == pytest.approx(zeta, rel=0.1)


def test_backlash_without_bias_delays_the_torque():
    """No bias: train 2 (resting on its - flank) must cross the gap before it drives.

    Gap crossing of a free rotor under its own torque: b = (T_k / (n^2 J_m)) t_c^2 / 2.
    Until then only train 1 drives: theta = (a/2) t^2 + (a/2) (t - t_c)^2, a = T_k / J.
    """
    p = frictionless('rigid')
    v = axis_numbers('az')
    plant = AntennaPlant(p, seed=0, az0_rad=0.0)
    i_k = 1.0
    t_k = v['n'] * v['kt'] * i_k
    t_c = math.sqrt(2 * p.az.backlash_rad * v['n'] ** 2 * v['jm'] / t_k)
    a = t_k / (v['ja'] + v['jM'])
    plant.step(1.0, az=DriveInput(True, True, (i_k, i_k)))
    expect = 0.5 * a * 1.0 ** 2 + 0.5 * a * (1.0 - t_c) ** 2
    dt_err = a * 2 * H * 1.0              # one step of timing error in t_c
    assert plant.truth().az_axis_rad == pytest.approx(expect, abs=dt_err)
    assert plant.truth().az_axis_rad < a * 1.0 ** 2 - 0.5 * dt_err   # really delayed


def test_one_motor_operation_halves_the_torque():
    """failed_motor = 2: only motor 1 drives (spec 3.2.7.1 reduced performance)."""
    p = frictionless('rigid', **{'az.failed_motor': 2})
    v = axis_numbers('az')
    plant = AntennaPlant(p, seed=0, az0_rad=0.0)
    plant.step(1.0, az=DriveInput(True, True, (10.0, 10.0)))
    a = v['n'] * v['kt'] * 10.0 / (v['ja'] + v['jM'])
    assert plant.truth().az_axis_rad == pytest.approx(0.5 * a, rel=1e-9)
    assert plant.sensors('az').motor_current_a[1] == pytest.approx(0.0, abs=0.1)


def test_current_limit_clips_each_motor():
    """Amplifier current limit 200% = 24.36 A (spec 3.2.7.1.1)."""
    p = frictionless('rigid', **{'az.backlash_rad': 0.0})
    v = axis_numbers('az')
    plant = AntennaPlant(p, seed=0, az0_rad=0.0)
    plant.step(0.5, az=DriveInput(True, True, (100.0, 100.0)))
    a = v['n'] * v['kt'] * 2 * 24.36 / (v['ja'] + v['jM'])
    assert plant.truth().az_axis_rad == pytest.approx(0.5 * a * 0.25, rel=1e-9)


@pytest.mark.parametrize('fidelity', ['rigid', 'flexible', 'geared'])
def test_encoder_shaft_and_tachometer_match_transfer_function(fidelity):
    """Shaft angle (encoder side) and tachometer against python-control.

    Shaft: rigid theta; flexible theta_m (rigid gears); geared the gear-output node of
    Eq. 1.48, theta_2 = (K_g theta_m + c theta) / (K_g + c). Tachometer = s x shaft.
    """
    v = axis_numbers('az')
    p = frictionless(fidelity, **{'az.tach_noise_rad_s': 0.0})
    plant = AntennaPlant(p, seed=1, az0_rad=0.0)
    i = doublet(1000, 2.0)
    shaft = np.empty(len(i) + 1)
    tach = np.empty(len(i) + 1)
    shaft[0], tach[0] = 0.0, 0.0
    for k in range(len(i)):
        plant.step(H, az=DriveInput(True, True, (i[k] / 2 + BIAS_A, i[k] / 2 - BIAS_A)))
        shaft[k + 1] = plant.truth().az_axis_rad
        tach[k + 1] = plant.sensors('az').tach_rate_rad_s
    g_bore, g_drive, _ = reference_tfs('az', fidelity)
    if fidelity == 'geared':
        c = v['f'] * S + v['ks']
        g_shaft = control.minreal((v['kg'] * g_drive + c * g_bore) / (v['kg'] + c),
                                  verbose=False)
    else:
        g_shaft = g_drive
    t_d = v['n'] * v['kt'] * i
    assert_close(shaft, zoh_response(g_shaft, t_d), 'shaft')
    # s x shaft is proper (relative degree >= 2 here): its sampled response is the tach
    assert_close(tach, zoh_response(control.minreal(S * g_shaft, verbose=False), t_d),
                 'tach')


# ---- the drive's analog rate loop (spec 3.2.4.1) ----------------------------------------

def test_rate_loop_is_first_order_with_tau_r_on_the_rigid_plant():
    # J w' = n K_T i, i = 2 K_r (w_cmd - w), K_r = J/(2 n K_T tau_r): w = w_cmd (1 - e^-t/tau)
    # in continuous time; the drive evaluates i at the start of each 1 ms step (ZOH), so
    # per step w_{k+1} = w_k + (h/tau)(w_cmd - w_k): the closed form of that recursion.
    # no backlash: a net positive demand would move motor 2 (biased negative) across its
    # gap first, and it transmits nothing until it re-engages
    pp = frictionless('rigid', **{'az.backlash_rad': 0.0})
    plant = AntennaPlant(pp, az0_rad=0.0)
    tau, w_cmd = 0.0075, 1e-4            # demand 2 K_r w_cmd = 10.5 A: below the limit
    drive = DriveInput(True, True, rate_command_rad_s=w_cmd)
    for k in range(1, 41):
        plant.step(H, az=drive)
        expected = w_cmd * (1.0 - (1.0 - H / tau) ** k)
        assert plant.shaft_rate_rad_s('az') == pytest.approx(expected, rel=1e-9, abs=1e-15)
    assert plant.shaft_rate_rad_s('az') == pytest.approx(
        w_cmd * (1.0 - math.exp(-0.04 / tau)), rel=0.08)


def test_rate_loop_torque_bias_and_current_limit():
    pp = frictionless('rigid')
    plant = AntennaPlant(pp, az0_rad=0.0)
    bias = 3.654                           # 30 % of 12.18 A (plant.yaml)
    plant.step(H, az=DriveInput(True, True, rate_command_rad_s=0.0))
    s = plant.sensors('az')
    assert not s.current_limited
    # at rest with zero command: the two motors oppose each other by the bias
    np.testing.assert_allclose(s.motor_current_a, (bias, -bias), atol=0.05)
    plant.step(H, az=DriveInput(True, True, rate_command_rad_s=5e-3))   # big rate error
    s = plant.sensors('az')
    assert s.current_limited
    assert max(s.motor_current_a) == pytest.approx(24.36, abs=0.05)


def test_rate_loop_feedforward_accelerates_by_j_a():
    # i_ff = J a / (n K_T) with the rate command following the ramp: no rate error
    pp = frictionless('rigid', **{'az.backlash_rad': 0.0})
    plant = AntennaPlant(pp, az0_rad=0.0)
    v = axis_numbers('az')
    j = v['ja'] + v['jM']
    accel = 1e-4
    i_ff = j * accel / (v['n'] * v['kt'])
    for k in range(200):
        plant.step(H, az=DriveInput(True, True, rate_command_rad_s=accel * k * H,
                                    current_feedforward_a=i_ff))
    assert plant.shaft_rate_rad_s('az') == pytest.approx(accel * 200 * H, rel=1e-6)


def test_rate_mode_without_power_gives_no_current():
    plant = AntennaPlant(frictionless('rigid'), az0_rad=0.0)
    plant.step(0.1, az=DriveInput(False, True, rate_command_rad_s=5e-3))
    assert plant.sensors('az').motor_current_a == pytest.approx((0.0, 0.0), abs=0.05)
    assert plant.shaft_rate_rad_s('az') == 0.0
