name: rogue_publisher_standby
summary: A second publisher on the azimuth drive commands (power on, brakes released) while the antenna stands by; the drive obeys the interlock chain, not it.
duration_s: 8
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 45.0, el: 45.0}
target_deg: {az: 45.0, el: 45.0}
mode: standby
live: true
events:
  - {at_s: 2.0, rogue: az, for_s: 5.0}
expect:
  - {axis: az, braked: true, within_s: 0.0}
  - {axis: az, still_deg: 0.001}
