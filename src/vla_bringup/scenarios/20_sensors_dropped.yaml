name: sensors_dropped
summary: A tenth of the sensor messages are lost at random for 4 s while tracking in wind; the track goes on and nothing trips (five lost in a row, 0.1 s, is the sensor-stale interlock).
duration_s: 12
plant: {fidelity: flexible, wind.preset: worst_case}   # (gusty_20_30_mph sits on the wind-stow thresholds)
start_deg: {az: 80.0, el: 60.0}
target_deg: {az: 80.2, el: 60.2}
events:
  - {at_s: 5.0, drop: sensors, share: 0.1, for_s: 4.0}
expect:
  - {axis: both, no_interlock: true}
  - {axis: both, mode: remote_position}
  - {axis: both, error_arcsec: 90.0}
