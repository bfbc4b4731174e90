"""The ``ros2 run vla_bringup ...`` node executables (setup.py console_scripts): each imports
its node inside vla_common.entry's guard, so that a Ctrl-C during the imports ends the
process with 0 (ros2 launch's stop in its first seconds)."""

from vla_common.entry import console

recorder = console('vla_bringup.recorder_node:main')
foxglove_bridge = console('vla_bringup.foxglove_bridge_node:main')
antenna_container = console('vla_bringup.container:main')
