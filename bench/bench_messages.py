"""Benchmark of rclpy's cost per message here, and what one antenna's messages cost.

    tools/vla-env python bench/bench_messages.py [--seconds 4]

One process, one timer at 500 Hz, measured as CPU time of the whole process (DDS threads
included) per timer tick:

- ``tick``: the timer alone (the executor's wake and dispatch);
- ``publish``: the tick publishes one AxisSensors with no reader;
- ``1 reader`` / ``2 readers``: the same with one or two subscriptions in the process
  (the composed layout: FastDDS' intra-process delivery);
- ``reader in another process``: one subscription in a second process (one process per
  node, UDPv4 as the graph's default); the CPU of both processes.

Each case runs on the EventsExecutor (the graph's) and on rclpy's SingleThreadedExecutor,
the baseline in the same run (ratio = events / single).

From the unit costs it prints what one antenna's messages cost with no work in any
callback, from the graph's wiring per 50 Hz position-loop sample (WIRING below: timers,
publishes, deliveries; README "Topics"): the part of the graph's CPU that a change of the
message structure (fewer, larger messages) moves and no optimisation inside the callbacks
does. The unit costs are those of an executor that sleeps between ticks (each tick pays a
wake); a saturated one (sim time free-running) shares wakes, so there the figure is an
upper bound. Compare with bench_graph.py's CPU of the same layout.
"""

import argparse
import multiprocessing as mp
import os
import time

SAMPLE_HZ = 50.0          # position-loop sample rate (plant publish_rate_hz)
TICK_HZ = 500.0           # the bench's timer

# One antenna per 50 Hz sample, from the nodes' wiring (live time, no recorder):
# timers: plant tick 1, supervisor 20 Hz 0.4, ephemeris 20 Hz 0.4, GREE fault check 10 Hz
# 0.2; publishes: az/el sensors 2, plant/truth 1, joint_states 1, az/el drive_command 2,
# az/el servo_status 2, gree/reading 1, pointing_command 0.4 (20 Hz); deliveries: sensors to
# each servo and to the supervisor 4, truth to the GREE 1, drive commands to the plant 2,
# pointing to both servos 0.8. In sim time add /clock: 1 publish, 6 deliveries (a reader
# per node).
WIRING = {'live': (2.0, 9.4, 7.8), 'sim time': (2.0, 10.4, 13.8)}


def _case(kind: str, readers: int, seconds: float, remote: bool, ready=None) -> float:
    """CPU s per tick of one case (this process; ``remote``: a reader process as well)."""
    import rclpy
    from rclpy.task import Future
    from vla_common.spin import make_executor, spin_slice
    from vla_interfaces.msg import AxisSensors
    from vla_plant.qos import SENSOR_QOS

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('bench_pub', context=ctx)
    pub = node.create_publisher(AxisSensors, 'bench_sensors', SENSOR_QOS) if (
        readers or remote or kind != 'tick') else None
    got = [0]
    for i in range(readers):
        node.create_subscription(AxisSensors, 'bench_sensors',
                                 lambda m: got.__setitem__(0, got[0] + 1), SENSOR_QOS)
    msg = AxisSensors()
    node.create_timer(1.0 / TICK_HZ, (lambda: pub.publish(msg)) if pub else (lambda: None))
    ex = make_executor('events' if kind.startswith('events') else 'single', context=ctx)
    ex.add_node(node)
    child = None
    try:
        if remote:
            q = mp.get_context('spawn').Queue()
            child = mp.get_context('spawn').Process(target=_reader, args=(q, seconds + 4.0))
            child.start()
            q.get(timeout=60.0)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            spin_slice(ex, 0.25, Future())
        c0, w0 = time.process_time(), time.monotonic()
        cc0 = _child_cpu(child)
        while time.monotonic() < w0 + seconds:
            spin_slice(ex, 0.25, Future())
        cpu = time.process_time() - c0 + _child_cpu(child) - cc0
        ticks = (time.monotonic() - w0) * TICK_HZ
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        if child is not None:
            child.join(timeout=10.0)
    return cpu / ticks


def _reader(q, seconds: float) -> None:
    import rclpy
    from rclpy.task import Future
    from vla_common.spin import make_executor, spin_slice
    from vla_interfaces.msg import AxisSensors
    from vla_plant.qos import SENSOR_QOS
    rclpy.init()
    node = rclpy.create_node('bench_reader')
    node.create_subscription(AxisSensors, 'bench_sensors', lambda m: None, SENSOR_QOS)
    ex = make_executor('events')
    ex.add_node(node)
    q.put(os.getpid())
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        spin_slice(ex, 0.25, Future())
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown()


def _child_cpu(child) -> float:
    if child is None:
        return 0.0
    try:
        with open(f'/proc/{child.pid}/stat') as f:
            fields = f.read().rsplit(')', 1)[1].split()
    except OSError:
        return 0.0
    return sum(int(v) for v in fields[11:13]) / os.sysconf('SC_CLK_TCK')


def main(argv=None):
    """Measure every case on both executors; print the unit costs and one antenna's."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--seconds', type=float, default=4.0)
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('FASTDDS_BUILTIN_TRANSPORTS', 'UDPv4')
    cases = [('tick', 0, False), ('publish', 0, False), ('1 reader', 1, False),
             ('2 readers', 2, False), ('reader in another process', 0, True)]
    us = {}
    print(f'CPU us per {TICK_HZ:.0f} Hz timer tick (process CPU, DDS threads included)')
    print(f'{"case":28s} {"events":>8s} {"single":>8s} {"ratio":>6s}')
    for name, readers, remote in cases:
        row = {k: 1e6 * _case(k, readers, args.seconds, remote) for k in ('events', 'single')}
        us[name] = row
        print(f'{name:28s} {row["events"]:8.1f} {row["single"]:8.1f} '
              f'{row["events"] / row["single"]:6.2f}')
    for k in ('events', 'single'):
        tick = us['tick'][k]
        pub = us['publish'][k] - tick
        deliver = us['1 reader'][k] - us['publish'][k]
        remote = us['reader in another process'][k] - us['publish'][k]
        print(f'\n{k}: tick {tick:.0f} us, publish {pub:.0f} us, delivery in the process '
              f'{deliver:.0f} us (second reader {us["2 readers"][k] - us["1 reader"][k]:.0f}),'
              f' to another process {remote:.0f} us (both sides)')
        for mode, (ticks, pubs, dels) in WIRING.items():
            cost = SAMPLE_HZ * 1e-6 * (ticks * tick + pubs * pub + dels * deliver)
            line = (f'  messages of one antenna, {mode}, composed: {cost:.3f} CPU-s/s '
                    f'({ticks:g} ticks, {pubs:g} publishes, {dels:g} deliveries a sample)')
            if mode == 'sim time':
                line += f' (one core: {1.0 / cost:.1f}x real time)'
            print(line)


if __name__ == '__main__':
    main()
