"""Central-computer pointing: source to az/el with rates and accelerations, cable wrap, zenith keyhole and slew planning."""
