# The central computer's pointing command stream, published on `pointing_command` at a
# fixed rate (default 20 Hz). Servos interpolate between commands with the rates.
#
# header.stamp: the time at which `current` applies.

std_msgs/Header header
string source_name
PointingSample current           # the command for header.stamp
PointingSample[] lookahead       # future samples, increasing stamps, for feedforward
