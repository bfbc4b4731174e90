name: rogue_publisher_emergency_off
summary: Emergency off during a slew while a rogue publisher keeps commanding the azimuth drive; power goes and the brakes set at the next exchange.
duration_s: 8
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 45.0, el: 45.0}
target_deg: {az: 60.0, el: 45.0}
events:
  - {at_s: 4.0, rogue: az}
  - {at_s: 4.0, request: emergency_off}
expect:
  - {axis: both, mode: emergency_off, within_s: 0.0}
  - {axis: both, braked: true, within_s: 0.02}
  - {axis: both, still_deg: 0.01, within_s: 0.1}
