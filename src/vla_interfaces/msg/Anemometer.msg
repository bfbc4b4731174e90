# The antenna's anemometer (the plant's wind model, memo Eq. 2.11-2.18) on `anemometer`,
# at its sample period: the mean speed over its averaging window and the gust, the highest
# sample speed in that window.

std_msgs/Header header
float64 speed_m_s                # [m/s] the present sample
float64 mean_speed_m_s           # [m/s] mean over mean_window_s
float64 gust_speed_m_s           # [m/s] highest sample over mean_window_s
float64 mean_window_s            # [s]
