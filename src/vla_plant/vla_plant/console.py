"""The ``ros2 run vla_plant ...`` node executables (setup.py console_scripts): each imports
its node inside vla_common.entry's guard, so that a Ctrl-C during the imports ends the
process with 0 (ros2 launch's stop in its first seconds)."""

from vla_common.entry import console

plant = console('vla_plant.plant_node:main')
sim_clock = console('vla_plant.sim_clock_node:main')
