"""Emulated JPL Gravity Referenced Elevation Encoder: nonlinear rotor/accelerometer dynamics, Dahl friction, PID null loop, noise."""
