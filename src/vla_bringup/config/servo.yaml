# vla_servo parameters (ROS params-file form; works in any namespace).
# SI and radians. Memo values with their source equation and unit conversion beside them.
# ft-lb -> N m and slug ft^2 -> kg m^2: x 1.3558179483.

/**/az_servo:
  ros__parameters:
    axis: az
    crossover_rad_s: 1.7              # memo Eq. 1.28-1.32, Fig. 1.3 (wc = 1.7 rad/s)
    lead_ratio: 2.5                   # memo Eq. 1.30-1.31: tau1 = 2.5/wc, Ka = 2.5/tau1^2
    #                                   -> tau1 1.4706 s, tau2 0.2353 s, Ka 1.1560 s^-2.
    #                                   M = 1.44 > 1.4 (spec 3.2.4.2.1); 2.75 gives M 1.37
    discretisation: tustin_prewarp    # C(s) -> C(z), prewarped at wc
    # The drive's analog rate loop runs in the plant (plant.yaml az.rate_loop_tau_s, ...);
    # the servo holds the same numbers as its design model (check_design at start).
    rate_loop_tau_s: 0.0075           # chosen (design.report), = plant az.rate_loop_tau_s
    rate_loop_ki_per_s: 0.0           # proportional rate loop (memo Eq. 1.18-1.19 form)
    drive_step_s: 0.001               # the plant's integration step (plant step_s)
    position_period_s: 0.02           # 50 Hz position loop = encoder sample rate (brief)
    gear_ratio: 31500.0               # memo Eq. 1.43 (spec 3.2.7.1.2 says 31,000)
    torque_constant_n_m_a: 0.5        # brief: chosen motor K_T
    motor_inertia_kg_m2: 0.005        # brief: rotor + pinion per motor
    axis_inertia_kg_m2: 2.4405e+6      # memo Eq. 1.43: 1.8e+6 slug ft^2 x 1.3558
    structure_stiffness_n_m_rad: 3.8505e+8  # memo Eq. 1.43: 2.84e+8 ft-lb/rad x 1.3558
    structure_damping_ratio: 0.02     # memo Eq. 1.44
    gear_stiffness_n_m_rad: 1.3558e+9  # memo Eq. 1.45-1.48: 1e+9 ft-lb/rad x 1.3558
    rated_current_a: 12.18            # 2 K_T I n = 383,700 N m = 283,000 ft-lb (3.2.7.1.2)
    current_limit_a: 24.36            # 200 % rated, spec 3.2.7.1.1
    torque_bias_a: 3.654              # 30 % rated (brief: 10 %), spec 3.2.7.1 anti-backlash;
    #                                   10 % lets gusts unload a gear train (el unstable)
    rate_limit_rad_s: 5.8178e-3       # 20 deg/min, spec 3.2.7.1
    local_rate_accel_rad_s2: 7.2722e-5  # 15 deg/min^2, spec 3.2.7.1 (local-rate slew)
    ff_rate_gain: 1.0                 # feedforward of the ephemeris rate (beyond the memo)
    ff_accel_gain: 1.0                # feedforward of the ephemeris acceleration
    lower_limit_rad: -4.712389        # -270 deg, spec 3.2.1.4
    upper_limit_rad: 4.712389         # +270 deg
    reference_smoothing_s: 1.0        # moving average of a shaped move (vla_servo.shaper)
    encoder_bits: 17                  # spec 3.2.6: 9.9 arcsec per count
    encoder_interpolation: true       # tach interpolation between counts (false: raw counts)
    command_timeout_s: 0.5            # no pointing command for 0.5 s (10 at 20 Hz): hold
    local_command_timeout_s: 1.0
    # the position law: memo (Eq. 1.15 lead-lag) or lqg (vla_servo.lqg; README, Control)
    controller: memo
    lqg_torque_weight: 120.0          # arcsec^2: mean current (units of 2 x rated) vs boresight
    lqg_rate_weight: 0.13             # s^2: rate-command deviation (arcsec/s)^2
    lqg_rate_step_weight: 0.35        # s^2: its step per sample
    lqg_integral_weight: 0.25         # 1/s^2: the boresight integral (type 2 kept)
    lqg_performance_break_rad_s: 9.0  # the boresight weighed through this low pass
    lqg_tach_noise_rad_s: 2.0e-6      # the filter's tach noise (= plant tach_noise_rad_s)
    lqg_current_noise_a: 3.5          # the filter's current noise (sensor 0.01 A): J_m margin
    lqg_handover_s: 2.0               # memo law after engaging or a backlash crossing

/**/el_servo:
  ros__parameters:
    axis: el
    crossover_rad_s: 1.7              # memo Eq. 1.28-1.32
    lead_ratio: 2.5                   # memo Eq. 1.30-1.31
    discretisation: tustin_prewarp
    rate_loop_tau_s: 0.0075           # 0.02 s makes the el structural mode (17 rad/s)
    #                                   unstable with the tach at the gear output (geared)
    rate_loop_ki_per_s: 0.0
    drive_step_s: 0.001
    position_period_s: 0.02
    gear_ratio: 31500.0               # memo Eq. 1.43
    torque_constant_n_m_a: 0.5
    motor_inertia_kg_m2: 0.005
    axis_inertia_kg_m2: 1.6270e+6      # CHOSEN (brief): 1.2e+6 slug ft^2 x 1.3558
    structure_stiffness_n_m_rad: 4.8809e+8  # CHOSEN (brief): 3.6e+8 ft-lb/rad x 1.3558
    structure_damping_ratio: 0.02
    gear_stiffness_n_m_rad: 1.3558e+9  # memo Eq. 1.45-1.48
    rated_current_a: 12.18
    current_limit_a: 24.36
    torque_bias_a: 3.654              # 30 % rated, as az
    rate_limit_rad_s: 5.8178e-3       # 20 deg/min
    local_rate_accel_rad_s2: 7.2722e-5  # 15 deg/min^2
    ff_rate_gain: 1.0
    ff_accel_gain: 1.0
    lower_limit_rad: 0.0872665        # +5 deg, spec 3.2.1.6
    upper_limit_rad: 2.1816616        # +125 deg
    position_source: encoder          # encoder | gree | blend (GREE low-frequency truth)
    blend_tau_s: 10.0                 # [s] complementary-filter crossover of the blend
    reference_smoothing_s: 1.0
    encoder_bits: 17                  # spec 3.2.6
    encoder_interpolation: true       # tach interpolation between counts (false: raw counts)
    command_timeout_s: 0.5
    local_command_timeout_s: 1.0
    # the position law: memo (Eq. 1.15 lead-lag) or lqg (vla_servo.lqg; README, Control)
    controller: memo
    lqg_torque_weight: 120.0          # arcsec^2: mean current (units of 2 x rated) vs boresight
    lqg_rate_weight: 0.13             # s^2: rate-command deviation (arcsec/s)^2
    lqg_rate_step_weight: 0.35        # s^2: its step per sample
    lqg_integral_weight: 0.25         # 1/s^2: the boresight integral (type 2 kept)
    lqg_performance_break_rad_s: 9.0  # the boresight weighed through this low pass
    lqg_tach_noise_rad_s: 2.0e-6      # the filter's tach noise (= plant tach_noise_rad_s)
    lqg_current_noise_a: 3.5          # the filter's current noise (sensor 0.01 A): J_m margin
    lqg_handover_s: 2.0               # memo law after engaging or a backlash crossing

/**/supervisor:
  ros__parameters:
    power_on_at_start: true           # brief: power on at start -> pre-standby -> standby
    startup_hold_s: 2.0               # spec 3.2.1.3 start-up transients
    override_creep_rad_s: 1.0e-5      # rate into a limit that revokes the override
    overspeed_rad_s: 7.2722e-3        # 125 % of 20 deg/min (drive interlock, 3.2.1.4)
    overload_current_a: 24.0          # per motor, ~200 % rated (3.2.7.1.1)
    overload_time_s: 0.5              # 200 % is allowed for 0.5 s (3.2.7.1.1)
    sensor_timeout_s: 0.1             # 5 missed samples at 50 Hz: sensor-stale interlock
    servo_timeout_s: 0.5              # no servo_status (50 Hz) for 0.5 s: axis held in pre-standby
    status_period_s: 1.0              # antenna_status + /diagnostics at 1 Hz
    az_lower_limit_rad: -4.71238898038469   # -270 deg (spec 3.2.1.4): encoder travel check
    az_upper_limit_rad: 4.71238898038469    # +270 deg
    el_lower_limit_rad: 0.0872664625997165  # +5 deg (spec 3.2.1.6)
    el_upper_limit_rad: 2.18166156499291    # +125 deg
    travel_check_margin_rad: 3.4906585e-4   # 0.02 deg (~7 counts) beyond: both switches failed
    # stow (vla_servo.stow): wind (spec 3.2.7.1: operable in 20 mph gusting to 30 mph), contact
    wind_stow_mean_m_s: 8.9408        # 20 mph mean ...
    wind_stow_gust_m_s: 13.4112       # ... or a 30 mph gust, held wind_holdoff_s: stow
    wind_holdoff_s: 10.0
    wind_resume_mean_m_s: 6.7056      # a wind stow may be released once below 15 mph ...
    wind_resume_gust_m_s: 11.176      # ... and 25 mph gusts ...
    wind_resume_hold_s: 600.0         # ... for 10 min
    wind_timeout_s: 10.0              # an older anemometer reading is no reading
    heartbeat_topic: /array/heartbeat  # the central computer's (the array controller's)
    heartbeat_sender: /array_controller  # its frame_id: the beats taken (another node's ignored; "" any)
    heartbeat_hold_s: 10.0            # T1: no heartbeat -> remote position held (0: off; armed by the first)
    heartbeat_stow_s: 60.0            # T2: no heartbeat -> stow
    az_stow_rad: .nan                 # azimuth: brakes where it stands (0.0: the az stow pin, spec 3.2.7.5)
    el_stow_rad: 1.5707963267948966   # the zenith (spec 3.2.7.5)
    pin_window_rad: 8.7266463e-4      # 0.05 deg: the pin is commanded in ...
    pin_rate_rad_s: 5.8177642e-5      # ... below 0.2 deg/min ...
    pin_settle_s: 1.0                 # ... held this long
