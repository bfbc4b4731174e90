"""Central-computer pointing: source to az/el with rates and accelerations.

Cable wrap, zenith keyhole and slew planning; pure cores beside ephemeris_node.py.
"""
