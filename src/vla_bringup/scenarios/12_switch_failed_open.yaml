name: switch_failed_open
summary: With one upper limit switch failed open, a torque beyond the brakes pushes the standing azimuth into its limit; the second switch of the pair trips and the disagreement is reported.
duration_s: 10
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 269.97, el: 40.0}
target_deg: {az: 269.9, el: 40.0}
mode: standby
events:
  - {at_s: 1.0, switch: "az.upper.0:stuck_open"}
  - {at_s: 2.0, torque: {axis: az, n_m: 4.0e5}, for_s: 2.0}
expect:
  - {axis: az, interlock: limit_upper, within_s: 3.0}
  - {axis: az, interlock: limit_switch_fault, within_s: 4.0}
  - {axis: az, braked: true, within_s: 0.0}
