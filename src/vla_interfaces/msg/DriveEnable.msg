# The supervisor's interlock chain to the drive (spec 3.2.1, 3.2.7.1): the drive may power
# an axis only while that axis' enable is set and fresh. The supervisor publishes it on
# `drive_enable` on every change and at 10 Hz; the plant removes drive power and sets the
# brakes of an axis whose enable is clear or older than its `enable_timeout_s` (0.3 s),
# whatever the drive commands say, so emergency off and a silent supervisor need no servo.

std_msgs/Header header
bool emergency_off                   # the antenna is in emergency off: nothing is enabled
bool az_enabled                      # azimuth in an operating mode: it may be powered
bool el_enabled
