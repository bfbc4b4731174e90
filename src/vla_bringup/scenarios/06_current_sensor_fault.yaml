name: current_sensor_fault
summary: The elevation motor-current sensors read full scale; the overload interlock brakes the axis after its 0.5 s allowance.
duration_s: 8
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 200.0, el: 70.0}
target_deg: {az: 200.2, el: 70.5}
events:
  - {at_s: 4.0, fault: "el.current:full_scale"}
expect:
  - {axis: el, interlock: overload, within_s: 0.7}
  - {axis: el, braked: true, within_s: 0.8}
  - {axis: az, mode: remote_position}
