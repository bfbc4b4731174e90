name: gust_beyond_drive_rating
summary: A torque 10 % beyond the drive's 200 % rating pushes the tracking azimuth for 2 s; it overspeeds, the drive trips and sets the brakes, which slip until the torque goes, then hold.
duration_s: 16
plant: {fidelity: flexible, wind.preset: calm}
start_deg: {az: 0.0, el: 45.0}
target_deg: {az: 0.5, el: 45.0}
events:
  - {at_s: 4.0, torque: {axis: az, n_m: -8.5e+5}, for_s: 2.0}
expect:
  - {axis: az, interlock: overspeed, within_s: 0.5}
  - {axis: az, braked: true, within_s: 0.5}
  - {axis: az, still_deg: 0.001, after_s: 10.0}
