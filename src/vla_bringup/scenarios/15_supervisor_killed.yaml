name: supervisor_killed
summary: The supervisor is killed during a slew; without its enable the drives remove power and set the brakes on both axes.
duration_s: 8
plant: {fidelity: flexible, wind.preset: calm}
start_deg: {az: -50.0, el: 20.0}
target_deg: {az: -20.0, el: 30.0}
live: true
events:
  - {at_s: 4.0, kill: supervisor}
expect:
  - {axis: both, braked: true, within_s: 0.5}
  - {axis: both, still_deg: 0.05, within_s: 0.5}
