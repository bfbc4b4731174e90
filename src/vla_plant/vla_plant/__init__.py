"""The physical antenna: dual-motor drive, gear train, structure, wind gusts, brakes.

Also stow pins, limit switches and 17-bit encoders. Pure core: params, models, wind,
thermal, plant; ROS adapter: plant_node.
"""
