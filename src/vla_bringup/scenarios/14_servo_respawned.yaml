name: servo_respawned
summary: The elevation servo is killed and respawned 2 s later; the axis stays braked and comes back in standby, not in motion.
duration_s: 10
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 100.0, el: 30.0}
target_deg: {az: 101.0, el: 40.0}
events:
  - {at_s: 4.0, kill: el_servo, for_s: 2.0}
expect:
  - {axis: el, braked: true, within_s: 0.5}
  - {axis: el, mode: standby, within_s: 3.0}
  - {axis: el, still_deg: 0.01, within_s: 0.5}
  - {axis: az, mode: remote_position}
