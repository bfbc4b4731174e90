"""The multi-host test's probe (run inside a network namespace by test_multi_host.py):
put every antenna in remote position, command the subarray through the array controller,
wait for it on source; print one JSON line of what happened."""

import json
import math
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String
from vla_interfaces.msg import Source
from vla_interfaces.srv import SetMode, SetSubarraySource

from vla_bringup.demo_node import spin_until
from vla_ephemeris import qos


def main(namespaces, subarray):
    rclpy.init()
    node = rclpy.create_node('mh_probe')
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    out = {'events': []}
    t0 = time.monotonic()
    node.create_subscription(String, '/array/events',
                             lambda m: out['events'].append([time.monotonic() - t0, m.data]),
                             qos.COMMAND)
    array = node.create_client(SetSubarraySource, '/array/set_source')
    modes = [node.create_client(SetMode, f'{ns}/set_mode') for ns in namespaces]
    out['discovered'] = spin_until(ex, lambda: array.service_is_ready() and all(
        c.service_is_ready() for c in modes), 90.0)
    out['discovered_s'] = time.monotonic() - t0

    def call(client, request):
        f = client.call_async(request)
        spin_until(ex, f.done, 10.0)
        return f.result()

    for c in modes:
        deadline = time.monotonic() + 30.0
        r = call(c, SetMode.Request(axis=2, mode=6, requester=0))
        while (r is None or not r.success) and time.monotonic() < deadline:
            spin_until(ex, lambda: False, 0.5)
            r = call(c, SetMode.Request(axis=2, mode=6, requester=0))
    t_cmd = time.monotonic()
    r = call(array, SetSubarraySource.Request(subarray=subarray, source=Source(
        name='near', frame=Source.FRAME_AZEL, az_rad=0.0, el_rad=math.radians(88.0))))
    out['answer_s'] = time.monotonic() - t_cmd
    out['accepted'] = list(r.accepted) if r else []
    out['on_source'] = spin_until(ex, lambda: any('every antenna on source' in e for _, e in
                                                  out['events']), 120.0)
    out['on_source_s'] = time.monotonic() - t_cmd
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == '__main__':
    main(sys.argv[2].split(','), sys.argv[1])
