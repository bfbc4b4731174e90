"""Names and levels of the graph's /diagnostics statuses, defined once (supervisor and
servos)."""

from vla_servo.axis_loop import MODE_EMERGENCY_OFF
from vla_servo.modes import INTERLOCK_EMERGENCY_OFF, INTERLOCK_STOW


def diagnostic_hardware_id(namespace: str, axis: str) -> str:
    """Return the hardware_id of an axis' drive: the antenna's namespace and the axis.

    ``/ea01``, ``az`` -> ``ea01/az_drive``; the root namespace gives ``az_drive``, so the
    statuses of several antennas on the global /diagnostics stay apart.
    """
    antenna = namespace.strip('/')
    return f'{antenna}/{axis}_drive' if antenna else f'{axis}_drive'


# DiagnosticStatus levels (diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR)
LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = 0, 1, 2


def diagnostic_level(mode: int, interlocks: int) -> int:
    """The /diagnostics level of an axis in ``mode`` with the ``interlocks`` bits.

    A fault (any interlock but the two below) is an ERROR. An emergency off is a WARN: a
    safe state someone chose, which holds the antenna until it is reset. A stowed axis
    (stow pin in: ``INTERLOCK_STOW``) is OK: the antenna's parking state, not a fault.
    """
    if interlocks & ~(INTERLOCK_STOW | INTERLOCK_EMERGENCY_OFF):
        return LEVEL_ERROR
    if mode == MODE_EMERGENCY_OFF or interlocks & INTERLOCK_EMERGENCY_OFF:
        return LEVEL_WARN
    return LEVEL_OK
