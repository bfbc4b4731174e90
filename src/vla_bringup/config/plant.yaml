# Parameters of the plant node (vla_plant.plant_node). SI units and radians.
# Conversions: 1 ft-lb = 1.3558179483 N m; 1 slug ft^2 = 1.3558179483 kg m^2;
# 1 deg = 0.017453292519943 rad; 1 mph = 0.44704 m/s.
# Model parameters are read-only at run time (changing a model under a running servo makes
# no sense); run-time: az/el.failed_motor, az/el.stow_pin_inserted, wind.mean_speed_m_s,
# wind.gust_speed_m_s, switch_faults,
# watchdog_timeout_s, lockstep_timeout_s.
/**/plant:
  ros__parameters:
    fidelity: flexible            # rigid (memo Eq. 1.16-1.24) | flexible (Eq. 1.35-1.38) | geared (Eq. 1.45-1.48)
    step_s: 0.001                 # [s] internal step: linear part exact ZOH, nonlinear parts between steps
    seed: 0                       # wind and sensor-noise seed (reproducible runs)
    az0_rad: 0.0                  # [rad] initial azimuth (north)
    el0_rad: 1.5707963267948966   # [rad] initial elevation (zenith, the stow position)
    sim_time: false               # true: step in lockstep with the servos on simulated time
    clock_source: self            # sim time: self (this plant publishes /clock; one antenna) | sim_clock (follow the sim_clock node)
    sim_start_unix_s: 1700000000.0  # [s] UTC epoch of simulated time 0 (2023-11-14T22:13:20Z)
    publish_rate_hz: 50.0         # [Hz] AxisSensors = drive-command exchange rate: the servos'
    #                               position loop (spec 3.2.4.2); the rate loop runs at step_s
    truth_divider: 1              # plant/truth and joint_states every Nth sensor sample (50 Hz)
    watchdog_timeout_s: 0.1       # [s] drive-command age that sets the brakes (fail-safe)
    lockstep_timeout_s: 0.05      # [s] wall time to wait for both drive commands (sim time)
    max_real_time_factor: 0.0     # sim time: cap on simulated s per wall s (0: no cap)
    anemometer_period_s: 1.0      # [s] anemometer sample period (topic anemometer)
    anemometer_window_s: 60.0     # [s] its mean and gust window
    switch_faults: ''             # e.g. 'az.upper.0:stuck_open,el.lower.1:stuck_closed'
    az:
      stow_pin_inserted: false    # spec 3.2.7.5 (insertion refused unless within stow_tolerance)
      axis_inertia_kg_m2: 2440472.30694            # memo Eq. 1.43: J_a = 1.8e6 slug ft^2 x 1.35582
      structure_stiffness_n_m_rad: 385052297.3172  # memo Eq. 1.43: K_s = 2.84e8 ft-lb/rad x 1.35582
      structure_damping_ratio: 0.02           # memo Eq. 1.44: zeta -> f = 2 zeta sqrt(K_s J_a) = 9.04e5 ft-lb s/rad
      gear_ratio: 31500.0                     # memo Eq. 1.43 (spec 3.2.7.1.2 says 31,000:1)
      gear_stiffness_n_m_rad: 1355817948.3    # memo Eq. 1.45: K_g = 1e9 ft-lb/rad x 1.35582
      backlash_rad: 4.8e-05                   # chosen: gap of each pinion train at the axis (~1 count)
      torque_constant_n_m_a: 0.5        # brief's chosen motor: K_T (memo Eq. 1.16)
      motor_back_emf_v_s_rad: 0.5             # K_v (memo Eq. 1.18; current-source drive: info only)
      motor_inertia_kg_m2: 0.005              # J_m per motor (rotor + pinion)
      rated_current_a: 12.18                  # spec 3.2.7.1.2: 2 x 0.5 x 12.18 x 31500 = 383,670 N m = 283,000 ft-lb
      current_limit_a: 24.36                  # spec 3.2.7.1.1: 200% rated
      rate_loop_tau_s: 0.0075                 # spec 3.2.4.1 analog rate loop: tau_r = J/(2 n K_T K_r), chosen (vla_servo.design)
      rate_loop_ki_per_s: 0.0                 # rate-loop amplifier integral (0: proportional, memo Eq. 1.18-1.19)
      torque_bias_a: 3.654                    # spec 3.2.7.1 anti-backlash bias, 30 % rated (brief 10 % unloads a train in gusts)
      failed_motor: 0                         # spec 3.2.7.1: one-motor operation (0 none, 1, 2)
      breakout_torque_n_m: 3837.0             # chosen: 1% of rated axis torque (spec 3.2.8 breakout friction)
      coulomb_torque_n_m: 3070.0              # chosen: running friction 0.8 x breakout
      brake_torque_n_m: 191835.0              # spec 3.2.7.1.3: each brake stalls its motor at rated (K_T I n)
      lower_limit_rad: -4.71238898038469      # spec 3.2.1.4: -270 deg
      upper_limit_rad: 4.71238898038469       # spec 3.2.1.4: +270 deg
      override_travel_rad: 0.03490658503988659  # brief: 2 deg beyond the limit
      hard_stop_margin_rad: 0.05235987755982989  # brief: hard stop 3 deg beyond the limit
      stow_angle_rad: 0.0                     # spec 3.2.7.5: azimuth reference
      stow_tolerance_rad: 0.0017453292519943296  # chosen: 0.1 deg pin window
      encoder_bits: 17                        # spec 3.2.6: q = 2 pi / 2^17 = 4.79e-5 rad = 9.89 arcsec
      tach_noise_rad_s: 2.0e-06               # chosen: tach noise rms per sample
      current_noise_a: 0.01                   # chosen: current-sense noise rms
      wind_torque_scale: 1.0                  # chosen: lever-arm factor on the wind torque
      ambient_temperature_k: 293.15           # chosen: 20 C cooling air
      rated_temperature_rise_k: 60.0          # chosen: winding rise at 100%
      thermal_time_constant_s: 300.0          # chosen; 150% trip at 120 s of the 20-min cycle (spec 3.2.7.1.1)
      hotspot_time_constant_s: 0.3            # chosen; 200% trip at 0.5 s (spec 3.2.7.1.1)
      repeat_time_constant_s: 20.0            # chosen; 200% not oftener than once a minute (spec 3.2.7.1.1)
    el:
      stow_pin_inserted: false    # spec 3.2.7.5: zenith
      axis_inertia_kg_m2: 1626981.53796            # CHOSEN (memo gives none): 1.2e6 slug ft^2 x 1.35582
      structure_stiffness_n_m_rad: 488094461.388  # CHOSEN: 3.6e8 ft-lb/rad x 1.35582
      structure_damping_ratio: 0.02           # as azimuth (memo Eq. 1.44)
      gear_ratio: 31500.0                     # memo Eq. 1.43 (spec 3.2.7.1.2: 31,000:1)
      gear_stiffness_n_m_rad: 1355817948.3    # memo Eq. 1.45: 1e9 ft-lb/rad
      backlash_rad: 4.8e-05
      torque_constant_n_m_a: 0.5
      motor_back_emf_v_s_rad: 0.5
      motor_inertia_kg_m2: 0.005
      rated_current_a: 12.18
      current_limit_a: 24.36
      rate_loop_tau_s: 0.0075
      rate_loop_ki_per_s: 0.0
      torque_bias_a: 3.654
      failed_motor: 0
      breakout_torque_n_m: 3837.0
      coulomb_torque_n_m: 3070.0
      brake_torque_n_m: 191835.0
      lower_limit_rad: 0.08726646259971647    # spec 3.2.1.6: +5 deg
      upper_limit_rad: 2.181661564992912      # spec 3.2.1.6: +125 deg
      override_travel_rad: 0.03490658503988659
      hard_stop_margin_rad: 0.05235987755982989
      stow_angle_rad: 1.5707963267948966      # spec 3.2.7.5: zenith
      stow_tolerance_rad: 0.0017453292519943296
      encoder_bits: 17
      tach_noise_rad_s: 2.0e-06
      current_noise_a: 0.01
      wind_torque_scale: 1.0
      ambient_temperature_k: 293.15
      rated_temperature_rise_k: 60.0
      thermal_time_constant_s: 300.0
      hotspot_time_constant_s: 0.3
      repeat_time_constant_s: 20.0
    wind:
      preset: worst_case          # calm | worst_case | gusty_20_30_mph | custom (numbers below used only for custom)
      mean_torque_n_m: 0.0        # memo Eq. 2.11: C_w (V0^2 + <V1^2>), C_w = 200 lb s^2/ft = 2918.7 N m/(m/s)^2
      gust_rms_torque_n_m: 35793.59383512  # memo Eq. 2.17 / spec 3.2.8: beta = 26,400 ft-lb x 1.35582
      gust_break_rad_s: 0.36           # memo Eq. 2.18 / spec 3.2.8: wg
      mean_speed_m_s: 0.0         # the anemometer's V0 (presets fill it: worst_case 15 mph); run-time: the wind follows it (a wind ramp)
      gust_speed_m_s: 0.0         # its peak gust, V0 + 3 sigma_V1 (worst_case 21.1 mph); run-time with mean_speed_m_s
    mount:                        # geometric errors, TPOINT names [rad] (vla_plant.mount); 0 = perfect
      ia_rad: 0.0                 # IA: azimuth encoder zero offset
      ie_rad: 0.0                 # IE: elevation encoder zero offset
      ca_rad: 0.0                 # CA: collimation, beam not square to the elevation axis
      npae_rad: 0.0               # NPAE: elevation axis not square to the azimuth axis
      an_rad: 0.0                 # AN: azimuth axis tilted toward north
      aw_rad: 0.0                 # AW: azimuth axis tilted toward west
      tf_rad: 0.0                 # TF: tube flexure, beam raised by TF cos(el)
      aces_rad: 0.0               # ACES: azimuth encoder eccentricity, sin(az)
      acec_rad: 0.0               # ACEC: azimuth encoder eccentricity, cos(az)
      eces_rad: 0.0               # ECES: elevation encoder eccentricity, sin(el)
