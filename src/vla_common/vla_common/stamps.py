"""Message stamps as seconds: one conversion for every node."""


def stamp_s(stamp) -> float:
    """[s] of a builtin_interfaces/Time (``header.stamp``)."""
    return stamp.sec + 1e-9 * stamp.nanosec
