"""Benchmark of the axis servo: loop-cycle cost and live loop-period jitter.

    tools/vla-env python bench/bench_servo.py [--seconds 10]

1. Cost of one AxisLoop.step (remote position, rate loop + every 4th position update) per
   axis, against (a) a plain numpy 2-state update of the same discrete compensator per
   sample and (b) scipy.signal.dlsim of the same compensator over the whole record (per
   sample). Ratios > 1 mean AxisLoop costs more than the baseline.
2. Live jitter: a 200 Hz AxisSensors publisher in a separate process feeds a live az_servo
   (SingleThreadedExecutor, wall clock); the servo's callback arrival intervals are
   reported as p50 / p99 / max and the callback's own run time as p50 / p99.
"""

import argparse
import multiprocessing as mp
import os
import time

import numpy as np
from scipy import signal

from vla_servo.axis_loop import (AxisLoop, AxisLoopParams, compensator_coefficients,
                                 MODE_REMOTE_POSITION)


def bench_cycle(axis: str, n: int = 20000) -> dict:
    """Return microseconds per sample of AxisLoop.step and of the two baselines."""
    p = AxisLoopParams.for_axis(axis)
    loop = AxisLoop(p)
    rng = np.random.default_rng(1)
    pos = 1e-5 * rng.standard_normal(n)
    tach = 1e-6 * rng.standard_normal(n)
    t0 = time.perf_counter()
    for k in range(n):
        loop.step(MODE_REMOTE_POSITION, 0.0, 0.0, 0.0, pos[k], tach[k], 0.005)
    t_loop = (time.perf_counter() - t0) / n
    c = compensator_coefficients(p)
    # Same compensator as a 2-state discrete state space (integrator + lag section).
    a = np.array([[1.0, 0.0], [0.0, c.af]])
    b = np.array([[2.0 * c.gi], [(1.0 + c.af) * c.gf]])
    cc = np.array([[1.0, 1.0]])
    d = np.array([[c.gi + c.gf]])
    x = np.zeros((2, 1))
    e = -pos
    t0 = time.perf_counter()
    for k in range(n):
        u = cc @ x + d * e[k]
        x = a @ x + b * e[k]
    t_np = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    signal.dlsim((a, b, cc, d, c.period_s), e)
    t_dlsim = (time.perf_counter() - t0) / n
    del u
    return {'loop_us': 1e6 * t_loop, 'numpy_us': 1e6 * t_np, 'dlsim_us': 1e6 * t_dlsim}


def _publisher(domain: int, stop) -> None:
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    import rclpy
    from vla_interfaces.msg import AxisSensors

    from vla_servo import qos
    rclpy.init()
    node = rclpy.create_node('bench_sensors')
    pub = node.create_publisher(AxisSensors, 'az/sensors', qos.SENSORS)

    def tick():
        m = AxisSensors()
        m.header.stamp = node.get_clock().now().to_msg()
        pub.publish(m)
    node.create_timer(0.005, tick)
    while not stop.is_set():
        rclpy.spin_once(node, timeout_sec=0.05)
    node.destroy_node()
    rclpy.shutdown()


def bench_jitter(seconds: float) -> dict:
    """Run a live servo fed at 200 Hz; return interval and callback-time percentiles."""
    domain = 10 + os.getpid() % 90
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from vla_servo.servo_node import ServoNode

    arrivals, runs = [], []

    class TimedServo(ServoNode):
        def _on_sensors(self, msg):
            t0 = time.perf_counter()
            arrivals.append(t0)
            super()._on_sensors(msg)
            runs.append(time.perf_counter() - t0)

    rclpy.init()
    node = TimedServo(axis='az')
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    ctx = mp.get_context('spawn')
    stop = ctx.Event()
    proc = ctx.Process(target=_publisher, args=(domain, stop))
    proc.start()
    try:
        start = time.monotonic()
        while not arrivals and time.monotonic() - start < 15.0:
            ex.spin_once(timeout_sec=0.05)
        end = time.monotonic() + seconds + 1.0     # + 1 s for the skipped start-up samples
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
    finally:
        stop.set()
        proc.join(timeout=10)
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown()
    iv = np.diff(np.array(arrivals[200:])) * 1e3     # skip discovery / start-up
    rt = np.array(runs[200:]) * 1e6
    if len(iv) < 10:
        return {'samples': len(iv)}
    return {'samples': int(len(iv)), 'rate_hz': 1e3 / float(np.mean(iv)),
            'p50_ms': float(np.percentile(iv, 50)), 'p99_ms': float(np.percentile(iv, 99)),
            'max_ms': float(np.max(iv)), 'cb_p50_us': float(np.percentile(rt, 50)),
            'cb_p99_us': float(np.percentile(rt, 99))}


def main() -> None:
    """Run both benchmarks and print the numbers and ratios."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=10.0, help='live jitter run [s]')
    args = ap.parse_args()
    for axis in ('az', 'el'):
        r = bench_cycle(axis)
        print(f'{axis} loop cycle: AxisLoop.step {r["loop_us"]:.2f} us; numpy 2-state update '
              f'{r["numpy_us"]:.2f} us (ratio {r["loop_us"] / r["numpy_us"]:.2f}); '
              f'scipy dlsim {r["dlsim_us"]:.3f} us/sample (ratio '
              f'{r["loop_us"] / r["dlsim_us"]:.1f}); budget 5000 us at 200 Hz '
              f'({100 * r["loop_us"] / 5000:.2f} % used)')
    j = bench_jitter(args.seconds)
    if 'p50_ms' not in j:
        print(f'live jitter: only {j["samples"]} samples received (discovery failed?)')
        return
    print(f'live az_servo fed at 200 Hz for {args.seconds:g} s: {j["samples"]} intervals, '
          f'{j["rate_hz"]:.1f} Hz; period p50 {j["p50_ms"]:.3f} ms p99 {j["p99_ms"]:.3f} ms '
          f'max {j["max_ms"]:.3f} ms (nominal 5 ms); callback p50 {j["cb_p50_us"]:.0f} us '
          f'p99 {j["cb_p99_us"]:.0f} us')


if __name__ == '__main__':
    main()
