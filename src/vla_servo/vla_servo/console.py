"""The ``ros2 run vla_servo ...`` node executables (setup.py console_scripts): each imports
its node inside vla_common.entry's guard, so that a Ctrl-C during the imports ends the
process with 0 (ros2 launch's stop in its first seconds)."""

from vla_common.entry import console

axis_servo = console('vla_servo.servo_node:main')
supervisor = console('vla_servo.supervisor_node:main')
