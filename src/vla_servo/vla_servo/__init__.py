"""Per-axis type-2 servos (rate loop inside a digital position loop) and the supervisor.

The supervisor owns the modes and interlocks of VLA spec 3.2.
"""
