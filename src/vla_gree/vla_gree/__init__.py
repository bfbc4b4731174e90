"""Emulated JPL Gravity Referenced Elevation Encoder (GREE report, seed 003).

Pure core: params, dynamics (Eq. 1-5), friction (Eq. 8-9), motor (Eq. 6), sensors
(accelerometer, noise, drift, encoder, calibration), controller (Eq. 10-12), disturbances,
emulator (GreeEmulator).  Only gree_node.py imports rclpy.
"""
