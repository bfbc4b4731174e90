"""Names of the graph's /diagnostics statuses, defined once (supervisor and servos)."""


def diagnostic_hardware_id(namespace: str, axis: str) -> str:
    """Return the hardware_id of an axis' drive: the antenna's namespace and the axis.

    ``/ea01``, ``az`` -> ``ea01/az_drive``; the root namespace gives ``az_drive``, so the
    statuses of several antennas on the global /diagnostics stay apart.
    """
    antenna = namespace.strip('/')
    return f'{antenna}/{axis}_drive' if antenna else f'{axis}_drive'
