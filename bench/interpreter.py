"""This machine's interpreter speed, printed beside each benchmark's figures.

The virtual machine's speed drifts by up to 2x within an hour (measured: a plain Python
loop took 52 ns an iteration at one hour and 98 at the next, the machine idle both
times), so a benchmark's CPU figures are comparable between runs only with this number.
"""

import time


def ns_per_loop(repeats: int = 5) -> float:
    """ns of CPU per iteration of a plain Python loop, best of ``repeats`` million."""
    best = float('inf')
    for _ in range(repeats):
        t0 = time.process_time()
        s = 0
        for i in range(1_000_000):
            s += i
        best = min(best, time.process_time() - t0)
    return best * 1e3
