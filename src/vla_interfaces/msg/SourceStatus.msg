# The ephemeris' answer to each source, and its tracking state whenever that changes.
# Published latched (TRANSIENT_LOCAL, depth 1) on `source_status`.
#
# header.stamp: the time the status was computed.

uint8 STATE_IDLE = 0         # no source
uint8 STATE_SLEWING = 1      # moving to acquire the source
uint8 STATE_TRACKING = 2     # following the source (planned; on_source says it is there)
uint8 STATE_UNREACHABLE = 3  # the source cannot be followed now (below limit, outside travel)
uint8 STATE_KEYHOLE = 4      # inside a window where the required rate exceeds the drive
uint8 STATE_SET = 5          # the source has set below the elevation limit / track ended
uint8 STATE_STOPPED = 6      # a fixed position is held

std_msgs/Header header
string name                  # name of the source this status is about
bool accepted                # false: the last source received was rejected (reason says why)
string reason                # human-readable reason for a rejection or a state change
uint8 state                  # one of STATE_*
int8 az_wrap_turns           # chosen cable wrap: commanded az = sky az + 2 pi * az_wrap_turns
bool over_the_top            # true: elevation beyond zenith, el' = pi - el, az' = az + pi
float64 acquisition_time_s   # [s] predicted slew time to acquire, from header.stamp
float64 time_to_set_s        # [s] until the source sets below the elevation limit (inf: never)
float64 keyhole_start_s      # [s] from header.stamp to the start of an infeasible window (NaN: none)
float64 keyhole_end_s        # [s] from header.stamp to its end (NaN: none)
string pointing_model        # version of the pointing model applied to the commands ('' none)
string[] pointing_terms      # its non-zero TPOINT terms (vla_ephemeris.pointing_model) ...
float64[] pointing_terms_rad # ... and their values [rad]
bool on_source               # measured: TRACKING or STOPPED, both axes following the stream, both
                             # encoders within on_source_tolerance_rad of the command (1 Hz)
