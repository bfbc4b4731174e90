# The supervisor's interlock chain to the drive (spec 3.2.1, 3.2.7.1): the drive may power
# an axis only while that axis' enable is set and fresh. The supervisor publishes it on
# `drive_enable` on every change and at 10 Hz; the plant removes drive power and sets the
# brakes of an axis whose enable is clear or older than its `enable_timeout_s` (0.3 s),
# whatever the drive commands say, so emergency off and a silent supervisor need no servo.

std_msgs/Header header
bool emergency_off                   # the antenna is in emergency off: nothing is enabled
bool az_enabled                      # azimuth in an operating mode: it may be powered
bool el_enabled
# The stow-pin actuators (spec 3.2.7.5). HOLD leaves a pin as it is (so a restarted
# supervisor, which does not know yet, changes nothing); INSERT puts the axis' pin in once
# the shaft is within its pin window of the stow position; WITHDRAW takes out a pin its
# actuator put in (a pin put in by hand stays: the plant's `<axis>.stow_pin_inserted`).
uint8 PIN_HOLD = 0
uint8 PIN_INSERT = 1
uint8 PIN_WITHDRAW = 2
uint8 az_stow_pin
uint8 el_stow_pin
