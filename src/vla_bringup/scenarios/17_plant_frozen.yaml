name: plant_frozen
summary: The drive and sensor process (the plant) freezes for 1 s; the supervisor raises sensor-stale on both axes and they come back braked.
duration_s: 8
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 15.0, el: 60.0}
target_deg: {az: 16.0, el: 61.0}
events:
  - {at_s: 4.0, freeze: plant, for_s: 1.0}
expect:
  - {axis: both, interlock: sensor_stale, within_s: 0.2}
  - {axis: both, braked: true, within_s: 1.1}
