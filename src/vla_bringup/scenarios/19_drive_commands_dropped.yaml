name: drive_commands_dropped
summary: Every drive command (both axes) is lost for 1 s; the drives' watchdogs brake the axes and the supervisor drops them.
duration_s: 8
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 5.0, el: 45.0}
target_deg: {az: 8.0, el: 45.0}
events:
  - {at_s: 4.0, drop: drive_command, for_s: 1.0}
expect:
  - {axis: both, braked: true, within_s: 0.2}
  - {axis: both, interlock: servo_stale, within_s: 1.0}
