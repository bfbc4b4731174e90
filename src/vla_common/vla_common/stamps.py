"""Message stamps as seconds: one conversion for every node."""


def stamp_s(stamp) -> float:
    """[s] of a builtin_interfaces/Time (``header.stamp``)."""
    return stamp.sec + 1e-9 * stamp.nanosec


def stamp_ns(stamp) -> int:
    """[ns] of a builtin_interfaces/Time, exact (for comparing stamps with each other)."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec
