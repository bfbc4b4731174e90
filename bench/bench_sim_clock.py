"""Benchmark of /clock in a composed process: a subscription per node against one shared.

    tools/vla-env python bench/bench_sim_clock.py [--nodes 6] [--seconds 3] [--rounds 3]

One process, ``--nodes`` rclpy nodes with ``use_sim_time`` (one composed antenna has 6) on
one EventsExecutor, and a timer publishing /clock at 500 Hz (one antenna free-running at
10x sim time publishes about 550 a second). CPU time of the whole process (DDS threads
included) per /clock message, for:

- ``per node``: rclpy's default, each node's TimeSource with its own /clock subscription
  (the baseline, in the same run);
- ``shared``: ``vla_common.spin.share_sim_clock``, as ``run_nodes`` composes them: one
  subscription, every node's clock attached to it.

The cases alternate ``--rounds`` times in one process run (this machine's speed drifts by
a third within an hour: compare the cases of one run), and every node's clock is checked
to have followed the last message. Prints each round and the ratio shared / per node.
"""

import argparse
import time

TICK_HZ = 500.0


def _case(shared: bool, n_nodes: int, seconds: float) -> float:
    """CPU s per /clock message of one case."""
    import rclpy
    from rclpy.parameter import Parameter
    from rclpy.task import Future
    from rosgraph_msgs.msg import Clock
    from vla_common.spin import make_executor, share_sim_clock, spin_slice

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    sim = [Parameter('use_sim_time', value=True)]
    nodes = [rclpy.create_node(f'sim_{i}', context=ctx, parameter_overrides=sim)
             for i in range(n_nodes)]
    source = rclpy.create_node('clock_source', context=ctx)
    owner = None
    if shared:
        for node in nodes:
            owner = share_sim_clock(node, owner)
    pub = source.create_publisher(Clock, '/clock', 1)
    sent = {'ns': 0}

    def tick():
        sent['ns'] += 20_000_000            # a 20 ms sample of sim time per message
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(sent['ns'], 1_000_000_000)
        pub.publish(msg)
    source.create_timer(1.0 / TICK_HZ, tick)
    ex = make_executor('events', context=ctx)
    for node in nodes + [source]:
        ex.add_node(node)
    try:
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            spin_slice(ex, 0.25, Future())
        c0, n0 = time.process_time(), sent['ns']
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            spin_slice(ex, 0.25, Future())
        cpu = time.process_time() - c0
        ticks = (sent['ns'] - n0) / 20_000_000
        spin_slice(ex, 0.1, Future())
        lag = [sent['ns'] - n.get_clock().now().nanoseconds for n in nodes]
        if max(lag) > 100_000_000:
            raise RuntimeError(f'a sim clock did not follow /clock (lag {max(lag)} ns)')
    finally:
        ex.shutdown()
        for node in nodes + [source]:
            node.destroy_node()
        ctx.try_shutdown()
    return cpu / max(ticks, 1.0)


def main() -> None:
    """Run the cases alternately; print a line per round and the ratio."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--nodes', type=int, default=6)
    ap.add_argument('--seconds', type=float, default=3.0)
    ap.add_argument('--rounds', type=int, default=3)
    args = ap.parse_args()
    got = {False: [], True: []}
    for r in range(args.rounds):
        for shared in (False, True):
            got[shared].append(_case(shared, args.nodes, args.seconds))
        print(f'round {r + 1}: per node {got[False][-1] * 1e6:7.1f} us, '
              f'shared {got[True][-1] * 1e6:7.1f} us of CPU per /clock message')
    per_node, shared = min(got[False]), min(got[True])
    print(f'{args.nodes} sim-time nodes in one process, best of {args.rounds}: per node '
          f'{per_node * 1e6:.1f} us, shared {shared * 1e6:.1f} us per /clock message; '
          f'ratio shared / per node {shared / per_node:.2f}; saved '
          f'{(per_node - shared) * 1e6 / max(args.nodes - 1, 1):.1f} us per delivery')


if __name__ == '__main__':
    main()
