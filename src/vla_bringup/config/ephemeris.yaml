# Parameters of the ephemeris node (vla_ephemeris.ephemeris_node). ROS params-file form;
# works in any namespace. SI units and radians, except the site position (degrees at the
# user edge, converted once). 1 deg = 0.017453292519943 rad; 1 deg/min = 2.908882e-4 rad/s;
# 1 deg/min^2 = 4.848137e-6 rad/s^2. Azimuth: north 0, east +90 deg (ERFA).
/**/ephemeris:
  ros__parameters:
    # Site: NRAO VLA (issue 3), WGS84.
    site_lat_deg: 34.0784            # [deg] north (read-only)
    site_lon_deg: -107.6184          # [deg] east positive: 107.6184 W (read-only)
    site_height_m: 2124.0            # [m] (read-only)
    dut1_s: 0.0                      # [s] UT1 - UTC; 0 = UT1 ~ UTC (<= 0.9 s = 6.6e-5 rad HA)
    # Refraction (ERFA eraRefco model); pressure 0 = off. Radio: wavelength > 100 um.
    pressure_hpa: 0.0                # [hPa] VLA typical ~790 hPa when enabled
    temperature_c: 10.0              # [deg C]
    relative_humidity: 0.3           # [1]
    wavelength_um: 1.0e6             # [um] 1 m: ERFA's radio formula
    # Travel (spec 3.2.1.4, 3.2.1.6). Azimuth +-270 deg about NORTH (brief); see the
    # ephemeris report: a south-centred wrap (-90..450 deg) avoids unwinds for sources
    # transiting south of the zenith. Change only together with plant/servo/supervisor.
    az_min_rad: -4.71238898038469    # [rad] -270 deg
    az_max_rad: 4.71238898038469     # [rad] +270 deg
    el_min_rad: 0.0872664625997165   # [rad] +5 deg
    el_max_rad: 2.18166156499291     # [rad] +125 deg
    limit_margin_rad: 0.00174532925199433  # [rad] 0.1 deg: commands stay inside travel
    # Drive limits (spec 3.2.7.1): 20 deg/min, 15 deg/min^2.
    az_v_max_rad_s: 0.00581776417331443    # [rad/s] 20 deg/min
    el_v_max_rad_s: 0.00581776417331443    # [rad/s] 20 deg/min
    az_a_max_rad_s2: 7.27220521664304e-05  # [rad/s^2] 15 deg/min^2
    el_a_max_rad_s2: 7.27220521664304e-05  # [rad/s^2] 15 deg/min^2
    # Planning.
    keyhole_fraction: 0.9            # [1] share of the limits a followed track may use
    allow_over_the_top: true         # el' = 180 deg - el, az' = az + 180 deg when it helps
    allow_unwind: true               # 360 deg cable-wrap unwind when no wrap holds a track
    plan_step_s: 5.0                 # [s] plan grid step
    plan_horizon_s: 43200.0          # [s] 12 h longest track planned at once
    rise_search_s: 86400.0           # [s] look one day ahead for a rise
    replan_tolerance_rad: 0.00872664625997165  # [rad] 0.5 deg: new source starts from
                                               # the command if the encoders agree
    on_source_tolerance_rad: 0.0001454441043328608  # [rad] 30 arcsec: source_status on_source
                                               # when both encoders are this near the command
    # Sun avoidance (vla_ephemeris.sun): a source or slew within this angle of the Sun is
    # refused with the reason, a track that enters it later is accepted with a warning.
    sun_avoidance_deg: 0.0           # [deg] 0 = off: the VLA observes the Sun
    # Horizon mask (vla_ephemeris.horizon): az, el pairs [deg] at increasing az, linear
    # between them; a source is up only above it and the travel limit. [0, 0] = none.
    horizon_mask_deg: [0.0, 0.0]
    # Output (brief: pointing at 20 Hz with look-ahead).
    rate_hz: 20.0                    # [Hz] pointing_command rate (read-only)
    lookahead_s: 1.0                 # [s] span of the look-ahead samples
    lookahead_n: 5                   # [1] look-ahead samples per command
    # Pointing model (vla_ephemeris.pointing_model; fitted by vla_ephemeris.pointing_fit).
    pointing_model_file: ''          # [path] YAML model file; '' = none (set at run time)

# The array controller (vla_ephemeris array_controller; `runner --array`, launch `array:=`),
# its subarrays given on its command line.
/**/array_controller:
  ros__parameters:
    stale_after_s: 3.0                # an antenna without antenna_status this long is not responding
    answer_timeout_s: 2.0             # per antenna set_source / set_stow / set_mode answer
    status_period_s: 1.0              # array/status at least this often
    heartbeat_period_s: 1.0           # /array/heartbeat to every supervisor (0: none)
    resume_after_stow: false          # true: release a wind / contact stow once allowed, back to remote position
