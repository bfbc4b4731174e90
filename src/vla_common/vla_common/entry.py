"""A process's entry: a SIGINT while the node's modules still import ends it with 0.

A node process spends its first seconds importing (rclpy, numpy, numba and the compiled
kernels: 1.2-1.6 s for the plant and the GREE here, longer under load) before
``run_nodes`` installs its signal handling. A Ctrl-C in that window raised
KeyboardInterrupt in the import, outside any handler, and the process died of SIGINT (exit
-2). :func:`run` imports the entry point inside a guard instead; this module itself
imports nothing heavy. (A signal in the interpreter's own start, before any of this code
runs, still kills it: measured 1 in 40 stops during start.)

    python -c "import sys; from vla_common.entry import run; \\
               sys.exit(run('vla_plant.plant_node:main'))" --ros-args ...

The ``ros2 run`` executables (setup.py console_scripts) go through the same guard: each
package's ``console`` module names them with :func:`console`.

Before the import it also limits the numerical libraries' thread pools to one thread
(:data:`NATIVE_THREAD_VARIABLES`, unless the environment sets them): see
:func:`one_native_thread`.
"""

import importlib
import os
import signal
from typing import Callable

# The thread-pool sizes of OpenBLAS (numpy's and scipy's BLAS), OpenMP and MKL.
NATIVE_THREAD_VARIABLES = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')


def one_native_thread(environ=os.environ) -> None:
    """Set each of NATIVE_THREAD_VARIABLES to 1 where ``environ`` does not set it.

    A node's matrices are small, and OpenBLAS' pool (a thread per core) busy-waits for its
    workers: with a graph's processes on every core a worker is often descheduled, and the
    caller spins. Measured here: a 12 x 12 expm took 2.3x the CPU quiet and 5.8x beside
    three busy processes; in four antennas' containers on two cores the GREE's matrix
    exponentials took 10 ms each and starved the plant and servos in its process past
    the supervisor's 0.1 s sensor deadline. Read by the libraries when they load, so it
    must run before numpy is imported.
    """
    for name in NATIVE_THREAD_VARIABLES:
        environ.setdefault(name, '1')


def run(target: str) -> int:
    """Import ``module:function`` and return what calling it returns; 0 when a SIGINT or
    SIGTERM arrives during the import (nothing had started yet).

    A signal that lands inside a C extension's initialisation (rclpy's pybind11 module)
    surfaces as ImportError "initialization failed": that is a stop too when a signal came.
    """
    module, _, function = target.partition(':')
    one_native_thread()
    signals = []

    def stop(signum, frame):
        signals.append(signum)
        raise KeyboardInterrupt

    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        main = getattr(importlib.import_module(module), function)
    except KeyboardInterrupt:
        return 0
    except ImportError:
        if signals:
            return 0
        raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if signals:
        return 0
    return main()


def console(target: str) -> Callable[[], int]:
    """Return a console-script entry point that runs ``module:function`` through
    :func:`run` (the import guarded)."""
    def entry() -> int:
        return run(target)
    entry.__doc__ = f'Run {target} with its import guarded (vla_common.entry.run).'
    entry.target = target
    return entry
