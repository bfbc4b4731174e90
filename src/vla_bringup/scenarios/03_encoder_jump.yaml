name: encoder_jump
summary: The elevation encoder jumps by 0.5 deg while tracking; the encoder/tach check brakes the axis before it follows the jump.
duration_s: 10
plant: {fidelity: flexible, wind.preset: calm}
start_deg: {az: 120.0, el: 50.0}
target_deg: {az: 120.5, el: 50.5}
events:
  - {at_s: 5.0, fault: "el.encoder:jump:0.5"}
expect:
  - {axis: el, interlock: encoder_tach, within_s: 0.1}
  - {axis: el, braked: true, within_s: 0.2}
  - {axis: el, still_deg: 0.05, within_s: 0.0}
  - {axis: az, mode: remote_position}
