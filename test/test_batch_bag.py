"""The batch writes the live graph's bag: same topics, types, QoS and sim-time stamps, read
back by the project's bag report to the batch's own numbers."""

import math

import numpy as np
import pytest

from vla_bringup.bag_report import analyse, interp_command, read_run
from vla_bringup.batch import BatchConfig, main, run_tracking
from vla_bringup.recorder import BagExistsError
from vla_ephemeris.tracker import FRAME_HADEC, STATE_SLEWING, STATE_TRACKING, SourceSpec

T0 = 1.8e9
ARCSEC = math.radians(1.0 / 3600.0)
SOURCE = SourceSpec(name='bagged', frame=FRAME_HADEC, ha_rad=-0.5,
                    dec_rad=math.radians(20.0), epoch_unix_s=T0)


@pytest.fixture(scope='module')
def bagged(tmp_path_factory):
    path = tmp_path_factory.mktemp('batch') / 'bag'
    result = run_tracking(BatchConfig(SOURCE, T0, 30.0, seed=3), bag_path=path,
                          namespace='/ea07')
    return path, result


def test_the_bag_has_the_graphs_topics_and_types(bagged):
    from rosbags.highlevel import AnyReader
    path, _ = bagged
    with AnyReader([path]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    expected = {'/ea07/az/sensors': 'vla_interfaces/msg/AxisSensors',
                '/ea07/el/sensors': 'vla_interfaces/msg/AxisSensors',
                '/ea07/az/drive_command': 'vla_interfaces/msg/DriveCommand',
                '/ea07/el/drive_command': 'vla_interfaces/msg/DriveCommand',
                '/ea07/az/servo_status': 'vla_interfaces/msg/AxisStatus',
                '/ea07/el/servo_status': 'vla_interfaces/msg/AxisStatus',
                '/ea07/plant/truth': 'vla_interfaces/msg/PlantTruth',
                '/ea07/pointing_command': 'vla_interfaces/msg/PointingCommand',
                '/ea07/source_status': 'vla_interfaces/msg/SourceStatus'}
    assert topics == expected
    assert counts['/ea07/az/sensors'] == 1500            # 30 s at 50 Hz
    assert counts['/ea07/pointing_command'] == 600       # at 20 Hz, as the ephemeris
    assert counts['/ea07/source_status'] == 3    # accepted, tracking, then on source
    # the publishers' QoS: sensors reliable depth 5, source status latched
    assert qos['/ea07/az/sensors'][0].depth == 5
    assert qos['/ea07/source_status'][0].durability.name == 'TRANSIENT_LOCAL'


def test_on_source_is_measured_at_the_once_a_second_read_back(bagged):
    from rosbags.highlevel import AnyReader
    from vla_bringup.recorder import make_typestore
    from vla_ephemeris.tracker import TrackerParams
    path, result = bagged
    with AnyReader([path], default_typestore=make_typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == '/ea07/source_status']
        st = [(t_ns * 1e-9 - T0, reader.deserialize(raw, c.msgtype))
              for c, t_ns, raw in reader.messages(connections=conns)]
    assert [(m.state, m.on_source) for _, m in st] == [
        (STATE_SLEWING, False), (STATE_TRACKING, False), (STATE_TRACKING, True)]
    t_on = st[2][0]
    # at a whole second (the supervisor's read-back) after the planned acquisition
    assert st[1][0] == pytest.approx(result.acquired_s, abs=1e-6)
    assert abs(t_on - round(t_on)) < 1e-6 and t_on >= result.acquired_s
    # where both encoders are within the tolerance of the servo's reference (which meets
    # the command by then), and were not at the read-back before
    tol = TrackerParams().on_source_tolerance_rad
    k = int(round(t_on * 50.0))
    for a in ('az', 'el'):
        assert abs(result.encoder_rad[a][k] - result.command_rad[a][k]) <= tol
    enc, ref = result.encoder_rad, result.command_rad
    assert t_on - 1.0 < result.acquired_s or any(
        abs(enc[a][k - 50] - ref[a][k - 50]) > tol for a in ('az', 'el'))


def test_stamps_are_sim_time_from_the_start_and_sensors_answer_the_last_command(bagged):
    from rosbags.highlevel import AnyReader
    from vla_bringup.recorder import make_typestore
    path, _ = bagged
    with AnyReader([path], default_typestore=make_typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == '/ea07/az/sensors']
        msgs = []
        for conn, t_ns, raw in reader.messages(connections=conns):
            msgs.append((t_ns, reader.deserialize(raw, conn.msgtype)))
            if len(msgs) == 3:
                break
    (t0, m0), (t1, m1), _ = msgs
    assert t0 == round(T0 * 1e9) and t1 - t0 == 20_000_000
    assert m0.header.stamp.sec == int(T0) and m0.servo_mode == 255   # no command yet
    stamp = m1.drive_command_stamp
    assert stamp.sec * 10 ** 9 + stamp.nanosec == t0                 # answers sample 0


def test_the_bag_report_reads_the_batchs_own_errors(bagged):
    path, result = bagged
    run = read_run(path)
    assert run.namespace == '/ea07'
    # the truth it reads is the batch's, sample for sample and bit for bit
    for axis in ('az', 'el'):
        np.testing.assert_array_equal(run.truth[f'{axis}_rad'], result.boresight_rad[axis])
    np.testing.assert_allclose(run.truth['t'] - T0, result.t_s, rtol=0.0, atol=1e-6)  # ns
    stats = analyse(run)
    for axis in ('az', 'el'):
        # the report's samples: tracking (after acquisition), position mode, up to the last
        # command's stamp (none after it to interpolate to); its command is the
        # ephemeris' 20 Hz stream interpolated linearly to the 50 Hz stamps, the batch's
        # the servo's reference (CommandReference's own interpolation): within 1 %
        # after acquisition, once the servo's reference is on the ephemeris' command (el
        # 0.9 s later here: its shaper catches up with a slew planned at the acceleration
        # limit only once the plan brakes); the report reads AxisStatus.following_command
        stream = interp_command(run.command['t'] - T0, run.command[f'{axis}_rad'],
                                run.command[f'{axis}_rate_rad_s'], result.t_s)
        on = np.abs(result.command_rad[axis] - stream) < 1e-3 * ARCSEC
        after = result.t_s >= result.acquired_s - 1e-9
        first_on = np.flatnonzero(after & on)[0]
        assert result.t_s[first_on] - result.acquired_s < 5.0
        keep = np.arange(result.t_s.size) >= first_on
        e = result.true_error_rad[axis][keep]
        n = stats[axis].true.n
        assert e.size - 3 <= n < e.size
        assert stats[axis].true.rms_arcsec == pytest.approx(
            math.degrees(np.sqrt(np.mean(e[:n] ** 2))) * 3600.0, rel=1e-2)


def test_an_existing_bag_is_never_overwritten(bagged):
    path, _ = bagged
    with pytest.raises(BagExistsError):
        run_tracking(BatchConfig(SOURCE, T0, 1.0), bag_path=path)
    assert main(['--duration-s', '1', '--bag', str(path)]) == 2


def test_the_command_line_prints_the_true_error_per_axis(tmp_path, capsys):
    assert main(['--duration-s', '40', '--controller', 'lqg', '--bag',
                 str(tmp_path / 'b')]) == 0
    out = capsys.readouterr().out
    assert 'lqg position law' in out and '3-sigma' in out
    assert out.count('ft-lb') == 2 and (tmp_path / 'b' / 'metadata.yaml').exists()


def test_a_run_that_ends_before_the_settle_says_so(capsys):
    # review finding: --duration-s 20 (the settle is 20 s) ended in a numpy ValueError
    assert main(['--duration-s', '10']) == 1
    assert 'no sample after the 20 s settle' in capsys.readouterr().out
