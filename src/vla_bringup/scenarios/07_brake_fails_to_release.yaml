name: brake_fails_to_release
summary: An azimuth brake stays set when remote position releases it; the drive-feedback check drops the axis.
duration_s: 6
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 90.0, el: 45.0}
target_deg: {az: 91.0, el: 45.0}
live: true
events:
  - {at_s: 0.0, fault: "az.brake:stuck_set"}
expect:
  - {axis: az, interlock: drive_feedback, within_s: 1.0}
  - {axis: az, braked: true, within_s: 1.2}
  - {axis: az, still_deg: 0.01}
  - {axis: el, mode: remote_position, within_s: 1.0}
