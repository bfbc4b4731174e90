name: encoder_lost
summary: The azimuth encoder's reading is lost during a slew (the angle reads NaN); the supervisor latches the encoder interlock at the first such sample and brakes the axis, which stays braked.
duration_s: 10
plant: {fidelity: flexible, wind.preset: calm}
start_deg: {az: 0.0, el: 60.0}
target_deg: {az: 20.0, el: 60.0}
live: true
events:
  - {at_s: 6.0, fault: "az.encoder:lost"}
expect:
  - {axis: az, interlock: encoder_tach, within_s: 0.5}
  - {axis: az, braked: true, within_s: 1.0}
  - {axis: az, still_deg: 0.5}
  - {axis: el, mode: remote_position}
