name: switch_failed_closed
summary: One azimuth lower limit switch fails closed mid-travel; the pair disagrees and the switch-fault interlock holds the axis.
duration_s: 6
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 30.0, el: 40.0}
target_deg: {az: 31.0, el: 40.0}
events:
  - {at_s: 3.0, switch: "az.lower.0:stuck_closed"}
expect:
  - {axis: az, interlock: limit_lower, within_s: 0.1}
  - {axis: az, interlock: limit_switch_fault, within_s: 0.7}
  - {axis: az, braked: true, within_s: 0.1}
  - {axis: el, mode: remote_position}
