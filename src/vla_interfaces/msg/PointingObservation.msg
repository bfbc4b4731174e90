# One pointing observation: what a radio pointing scan on a source measures, the beam's
# true direction minus the source's, averaged over the scan, plus the measurement noise.
# Written by the pointing run (vla_bringup.pointing_run) on `pointing/observation`; read
# by the fit (vla_ephemeris.pointing_fit).
#
# header.stamp: the middle of the scan.

std_msgs/Header header
string source                    # source name
float64 az_rad                   # [rad] the source's sky azimuth (north 0, east +pi/2)
float64 el_rad                   # [rad] the source's sky elevation (refraction applied)
float64 az_axis_rad              # [rad] the mean commanded encoder azimuth (cable wrap)
float64 el_axis_rad              # [rad] the mean commanded encoder elevation
float64 cross_el_offset_rad      # [rad] (beam az - source az) cos(el): on the sky
float64 el_offset_rad            # [rad] beam el - source el
float64 noise_rad                # [rad] rms measurement noise of each offset
string pointing_model            # version of the model the commands were corrected with
string[] pointing_terms          # its non-zero TPOINT terms ...
float64[] pointing_terms_rad     # ... and their values [rad] (the fit needs them)
