# One antenna of the array as the array controller last heard it (an entry of
# ArrayStatus.antennas): from its latched antenna_status and source_status, and the answer
# to the last source the array controller sent it.

string ns                    # graph namespace of the antenna, e.g. /ea01
string subarray              # the subarray it belongs to
bool responding              # an antenna_status (1 Hz and on change) within stale_after_s
string source                # name of the track in force ('' none)
uint8 source_state           # SourceStatus.STATE_*
bool on_source               # responding, its SourceStatus.on_source (measured), both
                             # axes in remote position
uint8 az_mode                # AxisStatus.MODE_*
uint8 el_mode
uint32 az_interlocks         # AxisStatus.INTERLOCK_* bits
uint32 el_interlocks
uint8 stow_state             # AntennaStatus.STOW_*
uint8 stow_causes            # AntennaStatus.STOW_CAUSE_* bits
string stow_reason
bool stow_release_allowed
float64 az_error_rad         # [rad] its servo's tracking error, command minus measured, as
float64 el_error_rad         #   its last /diagnostics (1 Hz) said (NaN: none heard)
float64 time_to_set_s        # [s] until its source sets, from now (inf: never; NaN: no source)
bool last_accepted           # the antenna accepted the last source the array sent it
string message               # why not (its reason), or its last transition, in words
