"""Per-axis type-2 servos (rate loop inside a digital position loop) and the supervisor of the modes and interlocks of VLA spec 3.2."""
