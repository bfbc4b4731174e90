name: antenna_status_dropped
summary: The supervisor's antenna_status stops reaching the servos; after their 3 s timeout they set the brakes, and the supervisor, told by the drives that the servos no longer execute the mode in force, drops the axes.
duration_s: 12
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: -10.0, el: 50.0}
target_deg: {az: -9.0, el: 50.5}
events:
  - {at_s: 3.0, drop: antenna_status}
expect:
  - {axis: both, braked: true, within_s: 3.6}
  - {axis: both, interlock: servo_stale, within_s: 4.0}
