"""Tests of the report: statistics against numbers computed directly from a synthetic run.

A synthetic bag holds a quadratic pointing command (exactly representable by the cubic
Hermite interpolation from its samples and rates), a true boresight displaced from it by
a known error series, and servo status with a known encoder error. The report's
statistics must equal numpy's statistics of those known series.
"""

import math

import numpy as np
import pytest

from vla_bringup import bag_report as br
from vla_bringup import recorder as core
from vla_bringup import report

ARCSEC = math.pi / 180.0 / 3600.0


def test_error_stats_hand_numbers():
    e = np.array([1.0, -1.0, 3.0, np.nan]) * ARCSEC
    s = br.error_stats(e)
    # mean 1, rms sqrt(11/3), std sqrt(((0)^2 + 2^2 + 2^2)/3) = sqrt(8/3), max 3
    assert s.n == 3
    assert s.mean_arcsec == pytest.approx(1.0)
    assert s.rms_arcsec == pytest.approx(math.sqrt(11.0 / 3.0))
    assert s.three_sigma_arcsec == pytest.approx(3.0 * math.sqrt(8.0 / 3.0))
    assert s.max_abs_arcsec == pytest.approx(3.0)
    assert br.error_stats([]).n == 0


@pytest.mark.parametrize('x,expected', [
    (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi / 2, -math.pi / 2), (0.1, 0.1),
    (-2 * math.pi - 0.1, -0.1)], ids=['pi', 'minus-pi', '3pi/2', 'small', 'below-minus-2pi'])
def test_wrap_pi(x, expected):
    assert float(br.wrap_pi(x)) == pytest.approx(expected)


def test_interp_command_exact_for_cubic():
    t = np.linspace(0.0, 10.0, 21)
    pos = 0.3 + 1e-3 * t - 2e-5 * t ** 2 + 1e-7 * t ** 3
    rate = 1e-3 - 4e-5 * t + 3e-7 * t ** 2
    tq = np.array([-1.0, 0.0, 0.123, 5.55, 10.0, 10.5])
    got = br.interp_command(t, pos, rate, tq)
    want = 0.3 + 1e-3 * tq - 2e-5 * tq ** 2 + 1e-7 * tq ** 3
    assert np.isnan(got[0]) and np.isnan(got[-1])
    np.testing.assert_allclose(got[1:-1], want[1:-1], rtol=0, atol=1e-14)


def test_spectrum_of_a_sine():
    """Parseval: the ASD squared integrates to the variance; the peak is at the tone."""
    fs, f0, amp = 50.0, 2.0, 4.0 * ARCSEC
    t = np.arange(0, 200.0, 1.0 / fs)
    f, asd = br.error_spectrum(t, amp * np.sin(2 * math.pi * f0 * t), nperseg=1000)
    assert f[np.argmax(asd)] == pytest.approx(f0, abs=fs / 1000)
    var = np.sum(asd ** 2) * (f[1] - f[0])
    assert var == pytest.approx((4.0 ** 2) / 2.0, rel=0.02)


SHAPED_UNTIL_S = 5.0     # [s] the synthetic az servo's reference is shaped before this


def _write_synthetic_bag(path, storage, rng):
    """Return the known error arrays; write the bag at ``path``."""
    from builtin_interfaces.msg import Time
    from rclpy.serialization import serialize_message
    from vla_interfaces.msg import (AxisStatus, PlantTruth, PointingCommand, PointingSample,
                                    SourceStatus)

    def stamp(t):
        sec = int(math.floor(t))
        return Time(sec=1_800_000_000 + sec, nanosec=int(round((t - sec) * 1e9)))

    t_epoch = 1_800_000_000.0
    cmd = {'az': (0.4, 2e-4, -3e-6), 'el': (0.9, -1e-4, 2e-6)}   # quadratic coefficients

    def command(axis, t):
        a, b, c = cmd[axis]
        return a + b * t + c * t * t, b + 2 * c * t

    bag = core.BagRecorder(path, core.make_typestore(), storage=storage)
    topics = {'/ea01/pointing_command': 'vla_interfaces/msg/PointingCommand',
              '/ea01/plant/truth': 'vla_interfaces/msg/PlantTruth',
              '/ea01/az/servo_status': 'vla_interfaces/msg/AxisStatus',
              '/ea01/el/servo_status': 'vla_interfaces/msg/AxisStatus',
              '/ea01/source_status': 'vla_interfaces/msg/SourceStatus'}
    for topic, typ in topics.items():
        assert bag.add_topic(topic, typ) is None

    def put(topic, t, msg):
        bag.write(topic, int((t_epoch + t) * 1e9), serialize_message(msg))

    put('/ea01/source_status', -1.0, SourceStatus(state=SourceStatus.STATE_SLEWING))
    put('/ea01/source_status', 0.0, SourceStatus(state=SourceStatus.STATE_TRACKING))
    for t in np.arange(-1.0, 60.0 + 1e-9, 0.05):            # 20 Hz commands
        pc = PointingCommand()
        (az, azr), (el, elr) = command('az', t), command('el', t)
        pc.current = PointingSample(stamp=stamp(t), az_rad=az, el_rad=el,
                                    az_rate_rad_s=azr, el_rate_rad_s=elr)
        put('/ea01/pointing_command', t, pc)
    t_truth = np.arange(0.0, 59.0, 0.01) + 0.003            # 100 Hz, between commands
    true_err = {'az': 2.0 * ARCSEC + 3.0 * ARCSEC * np.sin(2 * math.pi * 0.7 * t_truth)
                + 1.5 * ARCSEC * rng.standard_normal(t_truth.size),
                'el': -1.0 * ARCSEC + 2.0 * ARCSEC * rng.standard_normal(t_truth.size)}
    for i, t in enumerate(t_truth):
        m = PlantTruth(az_boresight_rad=command('az', t)[0] - true_err['az'][i],
                       el_boresight_rad=command('el', t)[0] - true_err['el'][i])
        m.header.stamp = stamp(t)
        put('/ea01/plant/truth', t, m)
    t_st = np.arange(-1.0, 59.0, 0.02)                       # 50 Hz servo status
    enc_err = {a: rng.normal(0.5 * ARCSEC, 4.0 * ARCSEC, t_st.size) for a in br.AXES}
    # az catches up with the plan for its first 5 s in remote position: shaped, off it
    shaped = {'az': t_st < SHAPED_UNTIL_S - 0.01, 'el': np.zeros(t_st.size, dtype=bool)}
    for axis, topic in (('az', '/ea01/az/servo_status'), ('el', '/ea01/el/servo_status')):
        for i, t in enumerate(t_st):
            m = AxisStatus(mode=AxisStatus.MODE_REMOTE_POSITION if t >= 0.0
                           else AxisStatus.MODE_STANDBY, error_rad=enc_err[axis][i],
                           motor_current_a=[1.0, -1.0],
                           following_command=bool(t >= 0.0 and not shaped[axis][i]))
            m.header.stamp = stamp(t)
            put(topic, t, m)
    bag.close()
    tracking = t_st >= 0.0
    on = {'az': t_truth >= SHAPED_UNTIL_S, 'el': np.ones(t_truth.size, dtype=bool)}
    return ({a: true_err[a][on[a]] for a in br.AXES},
            {a: enc_err[a][tracking & ~shaped[a]] for a in br.AXES})


def _numpy_stats(e_rad):
    e = np.asarray(e_rad) / ARCSEC
    return (e.size, e.mean(), math.sqrt(np.mean(e ** 2)), 3 * e.std(), np.abs(e).max())


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_report_statistics_match_the_known_error(tmp_path, storage):
    rng = np.random.default_rng(7)
    true_err, enc_err = _write_synthetic_bag(tmp_path / 'bag', storage, rng)
    seen = []
    run = br.read_run(tmp_path / 'bag', progress=lambda d, n: seen.append((d, n)))
    assert run.namespace == '/ea01'
    assert seen[-1][0] == seen[-1][1] == run.message_count
    res = br.analyse(run)
    for axis in br.AXES:
        for kind, want in (('true', true_err[axis]), ('encoder', enc_err[axis])):
            s = getattr(res[axis], kind)
            n, mean, rms, three, mx = _numpy_stats(want)
            assert s.n == n, (axis, kind)
            assert s.mean_arcsec == pytest.approx(mean, abs=1e-6)
            assert s.rms_arcsec == pytest.approx(rms, abs=1e-6)
            assert s.three_sigma_arcsec == pytest.approx(three, abs=1e-6)
            assert s.max_abs_arcsec == pytest.approx(mx, abs=1e-6)


def test_report_cli_writes_page_and_plots(tmp_path, capsys):
    _write_synthetic_bag(tmp_path / 'bag', 'mcap', np.random.default_rng(3))
    assert report.main([str(tmp_path / 'bag'), '-o', str(tmp_path / 'out')]) == 0
    md = (tmp_path / 'out' / 'report.md').read_text()
    for name in ('time_az.png', 'time_el.png', 'spectrum.png', 'stats.csv'):
        assert (tmp_path / 'out' / name).stat().st_size > 0, name
    assert '11.73' in md and 'Wind gusts' in md and '| az | true' in md
    assert 'report written' in capsys.readouterr().out


def test_a_bag_cut_with_its_metadata_is_refused_saying_how_to_recover(tmp_path, capsys):
    # review finding: a traceback ("File end magic is invalid")
    import os
    _write_synthetic_bag(tmp_path / 'bag', 'mcap', np.random.default_rng(3))
    (mcap,) = (tmp_path / 'bag').glob('*.mcap')
    os.truncate(mcap, mcap.stat().st_size // 2)
    assert report.main([str(tmp_path / 'bag'), '-o', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err
    assert 'cannot read' in err and 'reindex' in err


def test_settle_time_masks_the_acquisition():
    run = br.RunData('/x', status={'az': br.Series({'t': np.array([0.0, 10.0]),
                                                   'mode': np.array([3.0, 6.0])}),
                                   'el': br.Series()},
                     sensors={}, command=br.Series(), truth=br.Series(),
                     source_state=br.Series())
    t = np.array([5.0, 10.0, 12.0, 15.0, 20.0])
    np.testing.assert_array_equal(br.analysis_mask(t, run, 'az'), [0, 1, 1, 1, 1])
    np.testing.assert_array_equal(br.analysis_mask(t, run, 'az', settle_s=5.0),
                                  [0, 0, 0, 1, 1])


def test_an_axis_off_its_command_is_off_source_and_the_settle_counts_from_its_end():
    # remote position at 10 s, the reference shaped (catching up with the plan) until 14 s
    status = br.Series({'t': np.array([0.0, 10.0, 14.0]), 'mode': np.array([3.0, 6.0, 6.0]),
                        'following': np.array([0.0, 0.0, 1.0])})
    run = br.RunData('/x', status={'az': status, 'el': br.Series()}, sensors={},
                     command=br.Series(), truth=br.Series(), source_state=br.Series())
    t = np.array([5.0, 10.0, 12.0, 14.0, 18.0, 19.0, 20.0])
    np.testing.assert_array_equal(br.analysis_mask(t, run, 'az'), [0, 0, 0, 1, 1, 1, 1])
    np.testing.assert_array_equal(br.analysis_mask(t, run, 'az', settle_s=5.0),
                                  [0, 0, 0, 0, 0, 1, 1])
