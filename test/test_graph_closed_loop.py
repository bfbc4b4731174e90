"""The whole graph, as `make demo` runs it: source -> ephemeris -> servos -> plant -> encoders.

One run of the demo (shortened tracking) in separate processes on this test's ROS domain:
the graph must reach standby, accept the source, go to remote position, acquire, track,
record a bag and write its report, and leave no process behind. The tracking figures are
checked against bounds that do not come from the graph:

- encoder error (command minus 17-bit encoder): below two encoder quanta (spec 3.2.6);
  an open or unstable loop is off by degrees;
- true error (command minus the plant's boresight, flexible structure in worst-case gusts):
  rms within 2x the analytic rms of vla_bringup.wind_analysis' flexible model (memo Eq.
  1.35-1.38 + Eq. 2.18 by Lyapunov). 20 s of a gust process with correlation time
  1/wg = 2.8 s estimates an rms to about +-26 % (1 sigma), so 2x is ~4 sigma.
"""

import csv
import math
import subprocess

from vla_bringup import demo
from vla_bringup.wind_analysis import WindModelParams, wind_three_sigma_arcsec

QUANTUM_ARCSEC = 360.0 * 3600.0 / 2 ** 17


def _graph_processes():
    out = subprocess.run(['pgrep', '-f', 'vla_(plant|servo|ephemeris|gree|bringup.recorder)'],
                         capture_output=True, text=True).stdout.split()
    return out


def test_demo_tracks_records_and_reports(tmp_path, capsys):
    before = set(_graph_processes())
    status = demo.main(['--track-s', '20', '--out', str(tmp_path), '--ns', '/itest'])
    printed = capsys.readouterr().out
    assert status == 0, printed
    assert set(_graph_processes()) <= before, 'graph processes left running'

    (run_dir,) = tmp_path.iterdir()
    assert (run_dir / 'bag' / 'metadata.yaml').is_file()
    assert (run_dir / 'report' / 'report.md').is_file()
    rows = {(r['axis'], r['kind']): r for r in csv.DictReader(
        open(run_dir / 'report' / 'stats.csv'))}
    flexible_rms = wind_three_sigma_arcsec(WindModelParams(model='flexible')) / 3.0
    for axis in ('az', 'el'):
        enc, true = rows[(axis, 'encoder')], rows[(axis, 'true')]
        assert int(enc['n']) > 100 and int(true['n']) > 100, printed
        assert float(enc['rms_arcsec']) < 2.0 * QUANTUM_ARCSEC, printed
        assert math.isfinite(float(true['rms_arcsec']))
        assert float(true['rms_arcsec']) < 2.0 * flexible_rms, printed
