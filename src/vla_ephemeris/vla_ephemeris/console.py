"""The ``ros2 run vla_ephemeris ...`` node executables (setup.py console_scripts): each imports
its node inside vla_common.entry's guard, so that a Ctrl-C during the imports ends the
process with 0 (ros2 launch's stop in its first seconds)."""

from vla_common.entry import console

ephemeris = console('vla_ephemeris.ephemeris_node:main')
array_controller = console('vla_ephemeris.array_node:main')
