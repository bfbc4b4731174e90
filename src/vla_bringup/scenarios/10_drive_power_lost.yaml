name: drive_power_lost
summary: The elevation drive loses its power supply while tracking; the spring brakes set and the drive-feedback check drops the axis out of remote position.
duration_s: 8
plant: {fidelity: flexible, wind.preset: calm}
start_deg: {az: 45.0, el: 80.0}
target_deg: {az: 45.5, el: 80.5}
events:
  - {at_s: 4.0, fault: "el.supply:lost"}
expect:
  - {axis: el, braked: true, within_s: 0.05}
  - {axis: el, interlock: drive_feedback, within_s: 1.0}
  - {axis: az, mode: remote_position}
