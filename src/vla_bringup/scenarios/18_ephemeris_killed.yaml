name: ephemeris_killed
summary: The ephemeris dies during a slew; the servos bring the axes to a shaped stop on the stale command, hold there, and nothing trips.
duration_s: 16
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 150.0, el: 35.0}
target_deg: {az: 150.3, el: 35.2}
live: true
events:
  - {at_s: 5.0, kill: ephemeris}
expect:
  - {axis: both, still_deg: 0.002, within_s: 7.0}
  - {axis: both, peak_rate_deg_min: 20.2}
  - {axis: both, mode: remote_position}
  - {axis: both, no_interlock: true}
