"""The physical antenna: dual-motor drive, gear train, structure, wind gusts, brakes, stow pins, limit switches, 17-bit encoders."""
