name: source_not_risen_while_slewing
summary: While the azimuth slews toward its upper limit at 10 deg/min, a source that has not risen is commanded; the ephemeris plans from the moving start, the axis brakes and turns for the rise point, never nearer its limit switch than the soft limit.
duration_s: 75
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 250.0, el: 40.0}
target_deg: {az: 269.9, el: 40.0}
live: true
events:
  - {at_s: 40.0, source: {ha_deg: -110.0, dec_deg: -30.0}}
expect:
  - {axis: both, margin_deg: 0.04, after_s: 0.0}
  - {axis: both, peak_rate_deg_min: 20.2, after_s: 0.0}
  - {axis: both, no_interlock: true, after_s: 0.5}
  - {axis: both, mode: remote_position}
