name: encoder_noisy
summary: The azimuth encoder reads with 0.05 deg rms noise; the encoder/tach check brakes the axis.
duration_s: 8
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: -40.0, el: 30.0}
target_deg: {az: -39.5, el: 30.0}
events:
  - {at_s: 4.0, fault: "az.encoder:noisy:0.05"}
expect:
  - {axis: az, interlock: encoder_tach, within_s: 0.2}
  - {axis: az, braked: true, within_s: 0.3}
  - {axis: az, still_deg: 0.05}
