"""Benchmark: does a SIGKILLed peer stall the survivors' publish()? Per DDS transport.

Two rclpy processes exchange three std_msgs/Header topics at 1 kHz each way (the victim
answers on its own topics); the victim is killed with SIGKILL at a random time and the
survivor times every publish() for two more seconds. Over FastDDS' shared memory a victim
killed while its listener holds its port's interprocess mutex leaves it locked, and each
writer to the port then blocks for FastDDS' compiled 1 s lock timeout; over UDPv4 nothing
waits on a dead reader. The transports' environments are the graph's
(vla_bringup.graph.dds_environment, on ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).

    tools/vla-env python bench/bench_kill_stall.py --kills 40      # about 8 min

Prints, per transport, the kills, how many stalled a publish() for more than 0.5 s, and
the longest stall; the ratio is the stall rate against shared memory's in the same run.
"""

import argparse
import os
import random
import signal
import subprocess
import sys
import time

from vla_bringup.graph import DDS_TRANSPORTS, dds_environment

NODE = r'''
import sys, time, rclpy
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data as Q
from std_msgs.msg import Header
role, duration_s = sys.argv[1], float(sys.argv[2])
rclpy.init()
node = Node(role)
out, inp = ('x', 'y') if role == 'survivor' else ('y', 'x')
pubs = [node.create_publisher(Header, f'{out}{k}', Q) for k in range(3)]
for k in range(3):
    node.create_subscription(Header, f'{inp}{k}', lambda m: None, Q)
msg = Header(frame_id='az')
worst = [0.0]
def tick():
    for p in pubs:
        t0 = time.monotonic()
        p.publish(msg)
        worst[0] = max(worst[0], time.monotonic() - t0)
node.create_timer(0.001, tick)
end = time.monotonic() + duration_s
while time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.05)
print(f'WORST {worst[0]:.3f}', flush=True)
'''

STALL_S = 0.5       # [s] a publish() longer than this is a stall (the lock waits 1 s)


def one_kill(env: dict, domain: int) -> float:
    """Start victim and survivor, kill the victim at a random time; the survivor's
    longest publish() [s]."""
    env = dict(env, ROS_DOMAIN_ID=str(domain))
    victim = subprocess.Popen([sys.executable, '-c', NODE, 'victim', '60'], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.3)
    survivor = subprocess.Popen([sys.executable, '-c', NODE, 'survivor', '6'], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    time.sleep(3.0 + random.random())
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    out, _ = survivor.communicate(timeout=30)
    for line in out.splitlines():
        if line.startswith('WORST'):
            return float(line.split()[1])
    return float('nan')


def main(argv=None) -> int:
    """Run the kills per transport and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--kills', type=int, default=40, help='kills per transport')
    parser.add_argument('--transports', default=','.join(reversed(DDS_TRANSPORTS)))
    args = parser.parse_args(argv)
    base = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    for name in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_BUILTIN_TRANSPORTS'):
        base.pop(name, None)
    domain0 = 60 + os.getpid() % 40
    rows = []
    for transport in [t for t in args.transports.split(',') if t]:
        env = {**base, **dds_environment(transport, base)}
        worst = [one_kill(env, domain0 + k % 10) for k in range(args.kills)]
        stalled = sum(w > STALL_S for w in worst)
        rows.append((transport, len(worst), stalled, max(worst)))
        print(f'{transport}: {stalled} of {len(worst)} kills stalled publish() > {STALL_S} s '
              f'(longest {max(worst):.3f} s)', flush=True)
    ref = next((r for r in rows if r[0] == 'shm'), None)
    print(f"\n{'transport':<10}{'kills':>6}{'stalled':>9}{'rate':>7}{'ratio':>7}{'longest s':>11}")
    for transport, n, stalled, longest in rows:
        rate = stalled / n
        ratio = rate / (ref[2] / ref[1]) if ref and ref[2] else float('nan')
        print(f'{transport:<10}{n:>6}{stalled:>9}{rate:>7.3f}{ratio:>7.2f}{longest:>11.3f}')
    print('(ratio: stall rate against shared memory in this run)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
