"""The batch simulation closes the same cores as the graph; its errors match the analysis.

References are independent of the batch loop: the type-2 dynamic error coefficient
(memo Eq. 1.25-1.26, e = a/Ka) computed from the ephemeris' commanded acceleration, and
the 17-bit encoder quantum of spec 3.2.6.
"""

import math

import numpy as np
import pytest

from vla_bringup.batch import BatchConfig, run_tracking, source_position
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


@pytest.fixture(scope='module')
def calm_rigid_run():
    plant = PlantParams(fidelity='rigid', wind=WindParams(preset='calm'))
    return run_tracking(BatchConfig(_worst_case_source(), T0, 90.0, plant=plant))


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
