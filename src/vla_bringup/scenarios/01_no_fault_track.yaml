name: no_fault_track
summary: The reference run, no fault, in the worst-case wind on the flexible plant; nothing trips.
duration_s: 40
plant: {fidelity: flexible, wind.preset: worst_case}
start_deg: {az: 30.0, el: 45.0}
target_deg: {az: 31.0, el: 45.5}
mode: remote_position
events: []
expect:
  - {axis: both, no_interlock: true, after_s: 0.5}
  - {axis: both, mode: remote_position, after_s: 1.0}
  - {axis: both, error_arcsec: 30.0, after_s: 20.0}
