name: servo_killed
summary: The azimuth servo process is killed during a slew; the drive's command watchdog sets the brakes and the supervisor drops the axis (servo not reporting).
duration_s: 8
plant: {fidelity: flexible, wind.preset: calm}
start_deg: {az: 100.0, el: 30.0}
target_deg: {az: 130.0, el: 31.0}
live: true
events:
  - {at_s: 4.0, kill: az_servo}
expect:
  - {axis: az, braked: true, within_s: 0.5}
  - {axis: az, interlock: servo_stale, within_s: 1.0}
  - {axis: el, mode: remote_position}
