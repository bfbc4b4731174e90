name: motor_over_temperature
summary: The azimuth motor windings overheat (150 % current held); the thermal switch's interlock brakes the axis.
duration_s: 6
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: -100.0, el: 20.0}
target_deg: {az: -99.0, el: 20.5}
events:
  - {at_s: 3.0, fault: "az.motor:hot"}
expect:
  - {axis: az, interlock: motor_thermal, within_s: 0.1}
  - {axis: az, braked: true, within_s: 0.2}
  - {axis: el, mode: remote_position}
