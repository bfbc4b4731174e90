name: encoder_stuck
summary: The azimuth encoder count freezes during a slew; the encoder/tach check brakes the axis.
duration_s: 12
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 10.0, el: 40.0}
target_deg: {az: 40.0, el: 41.0}
live: true
events:
  - {at_s: 5.0, fault: "az.encoder:stuck"}
expect:
  - {axis: az, interlock: encoder_tach, within_s: 1.0}
  - {axis: az, braked: true, within_s: 1.2}
  - {axis: el, mode: remote_position}
