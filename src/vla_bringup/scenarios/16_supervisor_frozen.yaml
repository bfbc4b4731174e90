name: supervisor_frozen
summary: The supervisor is frozen (SIGSTOP) for 2 s during a slew; the drives brake on its silent enable, and after SIGCONT the axes go on toward the plan, shaped within the rate limit (the plan, accelerating at the limit itself, is rejoined once it decelerates).
duration_s: 14
plant: {fidelity: rigid, wind.preset: calm}
start_deg: {az: 60.0, el: 50.0}
target_deg: {az: 70.0, el: 55.0}
events:
  - {at_s: 4.0, freeze: supervisor, for_s: 2.0}
expect:
  - {axis: both, braked: true, within_s: 0.5, until_s: 6.0}
  - {axis: both, mode: remote_position, after_s: 6.0}
  - {axis: both, peak_rate_deg_min: 20.2, after_s: 6.0}
