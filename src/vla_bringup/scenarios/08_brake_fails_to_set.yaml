name: brake_fails_to_set
summary: The elevation brakes fail to set when the central computer asks for standby; the supervisor reports the drive feedback (it can do no more).
duration_s: 8
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 10.0, el: 45.0}
target_deg: {az: 10.2, el: 45.2}
allow: [brake_released]
events:
  - {at_s: 3.0, fault: "el.brake:stuck_released"}
  - {at_s: 3.0, request: standby}
expect:
  - {axis: el, interlock: drive_feedback, within_s: 1.0}
  - {axis: el, mode: pre_standby, within_s: 1.0}
  - {axis: az, mode: standby, within_s: 0.1}
  - {axis: el, still_deg: 0.01, within_s: 1.0}
