# GREE emulator node (vla_gree.gree_node). ROS params-file form; any namespace.
# Report: JPL "Gravity Referenced Elevation Encoder Development" (seed 003), Tables 1-2.
# SI units; mdeg conversions: 1 mdeg = 1.745329e-5 rad.
/**/gree:
  ros__parameters:
    stale_timeout_s: 0.5           # [s] plant/truth older than this -> STATUS_FAULT
    seed: 0                        # noise / drift / vibration phases
    model:
      integrator: exponential      # exact linear part + exponential quadrature of the rest
                                   # (stable at any step); 'rk4' = the former fixed-step RK4
                                   # (needs dt_internal_s <= ~0.2 ms: use 1.0e-4)
      dt_internal_s: 0.02          # [s] exponential step (= the node's 20 ms): the error vs
                                   # a DOP853 reference does not depend on it from 1 to 20 ms
                                   # (bench_gree.py); the report's 10 ms RK4 is unstable
      dt_sample_s: 1.0e-4          # [s] input samples inside a step, and the sub-step while the
                                   # drive clips: 3.9e-6 mdeg vs DOP853 (RK4 at 100 us: 1.6e-5;
                                   # 200 us: 1.9e-5, too coarse)
      mass:
        i1_kg_m2: 1.28e-2          # [kg m^2] Table 1 I_1
        i2_kg_m2: 5.65e-4          # [kg m^2] Table 1 I_2
        m1_kg: 1.02                # [kg] Table 1 m_1
        m2_kg: 1.20e-4             # [kg] Table 1 m_2
        l1_m: 5.00e-3              # [m] Table 1 l_1 rotor imbalance
        l2_m: 8.89e-3              # [m] Table 1 l_2
        k1_m: 1.00e-2              # [m] Table 1 k_1
        l0_m: 1.0                  # [m] Table 1 l_0 off-axis mounting (Eq. 5)
        g_m_s2: 9.80665            # [m/s^2] standard gravity
      motor:
        k_t_n_m_a: 0.191           # [N m/A] Table 2 torque constant (OCR "k_r")
        k_v_v_s_rad: 0.191         # [V s/rad] Table 2
        r_ohm: 24.0                # [ohm] Table 2
        l_h: 4.32e-2               # [H] Table 2 (r/l = 555.6 rad/s = p3)
        v_max_v: 28.0              # [V] CHOSEN supply (report gives none): 0.223 N m max
        drive: current             # current amplifier; 'voltage' = Eq. 6 (unstable with Eq. 12)
      accel:
        sf_v_rad: 287.0            # [V/rad] Table 2 SF
        break_hz: 2000.0           # [Hz] Table 2 p1 = p2
        mode: gravity              # report's model; 'specific_force' senses g - a0
        noise_rms_rad: 5.585e-6    # [rad] 0.32 mdeg rms (Sec. II)
        noise_bandwidth_hz: 250.0  # [Hz] Sec. II
        drift_3sigma_rad: 1.50325e-5  # [rad] stationary 3-sigma 0.8613 mdeg -> 0.8 mdeg
                                      # 3-sigma after 27-d detrending (Fig. 4b)
        drift_corr_time_s: 86400.0 # [s] CHOSEN 1 day
        drift_trend_rad_s: 0.0     # [rad/s] report's 0.2 mdeg/27 d trend blamed on the pier
      friction:
        t_c_n_m: 5.30e-3           # [N m] Table 2 T_c
        tau_c_rad: 4.00e-4         # [rad] Table 2 tau_c (k = 13.25 N m/rad, Eq. 9)
      controller:
        w1_rad_s: 0.0628318530718  # [rad/s] 2 pi 0.01 (Sec. III)
        w2_rad_s: 3141.59265359    # [rad/s] 2 pi 500
        w3_rad_s: 3141.59265359    # [rad/s] 2 pi 500
        nulled_threshold_rad: 1.745329e-5   # [rad] 1 mdeg (Sec. IV error budget)
      encoder:
        quantum_rad: 2.99605e-6    # [rad] CHOSEN 21-bit optical encoder, 2 pi / 2^21
        mount_offset_rad: 0.0      # [rad] true GREE-to-boresight misalignment
        calibration_offset_rad: 0.0   # [rad] calibration's estimate of it
      disturbance:
        vib_rms_m_s2: 0.01         # [m/s^2] stand-in for DSS-14 Fig. 12 (absent), per axis
        vib_f_lo_hz: 0.5           # [Hz]
        vib_f_hi_hz: 30.0          # [Hz]
        vib_mode_hz: 2.0           # [Hz] structural mode shaping the stand-in spectrum
        vib_mode_zeta: 0.05
        vib_lines: 40
        jitter_amplitude_rad: 0.0  # [rad] report Sec. IV uses 0.01 rad (off: the plant
                                   # supplies the real elevation motion)
        jitter_hz: 20.0            # [Hz] report Sec. IV
