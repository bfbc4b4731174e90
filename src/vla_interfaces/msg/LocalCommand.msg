# A command from the local control unit (spec 3.2.2.1-3.2.2.2) on `local/command`, for one
# axis only: a command for one axis never moves the other. `axis` and `command` are
# required (their zero defaults are refused), so no field left at its default commands;
# hence the axes are numbered from 1 here (AxisStatus numbers them from 0).

uint8 AXIS_NONE = 0
uint8 AXIS_AZ = 1
uint8 AXIS_EL = 2
uint8 COMMAND_NONE = 0
uint8 COMMAND_RATE = 1               # rate_rad_s: used in MODE_LOCAL_RATE
uint8 COMMAND_POSITION = 2           # position_rad: used in MODE_LOCAL_POSITION

std_msgs/Header header               # stamp 0: taken as now; else its age must be within
                                     # +-local_command_timeout_s (a delayed command is refused)
uint8 axis                           # AXIS_AZ or AXIS_EL
uint8 command                        # COMMAND_RATE or COMMAND_POSITION
float64 rate_rad_s                   # [rad/s] |rate| <= 20 deg/min
float64 position_rad                 # [rad] unwrapped axis angle, within travel
