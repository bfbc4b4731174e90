"""The ``recorder`` node: records the graph's topics into a rosbag2 (MCAP) directory.

Parameters (all read-only; see ``config/recorder.yaml``):
  bag_path (string)            output directory; '' -> ``bags/vla_<UTC date-time>``
  topics (string[])            topics to record (relative names resolve in the node's
                               namespace); [''] or [] -> every discovered topic
  exclude_topics (string[])    never recorded (default /rosout, /parameter_events)
  storage (string)             'mcap' (default) or 'sqlite3'
  discovery_period_s (double)  [s] how often the graph is searched for new topics
  queue_depth (int)            subscription history depth per topic
  shutdown_drain_s (double)    [s] after SIGINT/SIGTERM keep taking messages for at most
                               this long (less once none arrive for 0.25 s), then close
  flush_period_s (double)      [s] how often the bag is put on disk: a recorder killed
                               with SIGKILL loses at most this much (recover the bag with
                               ``python -m vla_bringup.recorder reindex BAG``)
  take_period_s (double)       [s] live: the subscriptions are taken in batches this
                               often; 0 (and always in sim time): one callback a message

Timestamps: one clock for the whole bag. Live, each message is stamped with the time DDS
received it (the message info's ``received_timestamp``, the system clock: the node's clock
without sim time). The subscriptions then belong to a second node that no executor spins
(``<name>_reader``), and a timer takes whatever they hold every ``take_period_s``: the
executor's per-message dispatch, most of the recorder's CPU, is paid once a batch. In sim
time there is no receipt time on the sim clock, so each message is stamped with the node's
clock in its own callback, and the messages that arrive before the first /clock are held
and written stamped with the first sim time, so a sim-time bag never mixes the wall clock
in (its metadata duration is the run's).

Subscriptions are created with ``raw=True`` (serialized CDR, no deserialisation) using
the type found by discovery, and are never destroyed: when a node of the graph is
restarted its new publisher matches the same subscription, so recording continues.

Shutdown: rclpy's default signal handler shuts the context down at once, dropping
messages already delivered to the DDS reader but not yet taken. ``main`` therefore
installs its own SIGINT/SIGTERM handler, drains the subscriptions, closes the bag
(writing the MCAP summary and metadata.yaml), and only then shuts rclpy down.
"""

from __future__ import annotations

import bisect
import importlib
import signal
import sys
import threading
import time

import rclpy
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from vla_bringup import recorder as core
from vla_common.spin import make_executor, spin_slice


def new_topics(node: Node, include, exclude, known):
    """The selected topics (``core.select_topics``) that have a publisher and that
    ``known(topic, msgtype)`` does not know: (topic, msgtype, publisher infos) each. A topic
    with only subscribers so far has no QoS to match: it comes again on a later call."""
    chosen, warnings = core.select_topics(node.get_topic_names_and_types(), include, exclude)
    for w in warnings:
        node.get_logger().warning(w, throttle_duration_sec=30.0)
    for topic, msgtype in chosen.items():
        if not known(topic, msgtype):
            infos = node.get_publishers_info_by_topic(topic)
            if infos:
                yield topic, msgtype, infos


def matching_profile(infos, depth: int) -> QoSProfile:
    """A KEEP_LAST ``depth`` subscription profile that matches every offered publisher
    (reliable / transient local only when all offer it: ``core.subscription_qos``)."""
    reliable, transient = core.subscription_qos(
        [(i.qos_profile.reliability.value, i.qos_profile.durability.value) for i in infos])
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE)


def import_message_class(msgtype: str):
    """The rclpy message class of ``pkg/msg/Type`` (raises ImportError/AttributeError)."""
    package, _, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


# sim time: messages held for the first /clock at most (then the wall clock stamps them)
HELD_MAX = 100000
# discoveries between two looks at the publishers of the topics recorded (a publisher
# that joined later with a looser QoS): about once a second at the default period
SECOND_LOOK_EVERY = 10


class RecorderNode(Node):
    """Discover topics and write every received message to a rosbag2 directory."""

    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        self.declare_parameter('bag_path', '', ParameterDescriptor(
            description='output rosbag2 directory; empty: bags/vla_<UTC date-time>',
            read_only=True))
        self.declare_parameter('topics', [''], ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING_ARRAY, read_only=True,
            description='topics to record; empty list or [""]: every discovered topic'))
        self.declare_parameter('exclude_topics', list(core.DEFAULT_EXCLUDE),
                               ParameterDescriptor(
                                   type=ParameterType.PARAMETER_STRING_ARRAY,
                                   read_only=True, description='topics never recorded'))
        self.declare_parameter('storage', 'mcap', ParameterDescriptor(
            description="storage plugin: 'mcap' or 'sqlite3'", read_only=True))
        # 0.1 s, as ros2 bag record's topic polling: a new topic's first messages are
        # lost until its subscription (review finding: up to 1.4 s of each at 1 s)
        self.declare_parameter('discovery_period_s', 0.1, ParameterDescriptor(
            description='[s] period of the graph discovery', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.05, to_value=60.0)]))
        self.declare_parameter('queue_depth', 1000, ParameterDescriptor(
            description='[messages] subscription history depth per topic', read_only=True,
            integer_range=[IntegerRange(from_value=1, to_value=100000)]))
        self.declare_parameter('shutdown_drain_s', 2.0, ParameterDescriptor(
            description='[s] longest drain after a shutdown signal', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=10.0)]))
        self.declare_parameter('flush_period_s', 0.5, ParameterDescriptor(
            description='[s] the bag is put on disk this often (the most a SIGKILL loses)',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.05, to_value=10.0)]))
        self.declare_parameter('take_period_s', 0.05, ParameterDescriptor(
            description='[s] live: take the subscriptions in batches this often, each '
            'message stamped with its DDS receipt; 0 (and in sim time): a callback each',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0)]))

        path = self.get_parameter('bag_path').value or time.strftime(
            'bags/vla_%Y%m%d_%H%M%S', time.gmtime())
        storage = self.get_parameter('storage').value
        self._include = [self.resolve_topic_name(t)
                         for t in self.get_parameter('topics').value if t]
        self._exclude = [self.resolve_topic_name(t)
                         for t in self.get_parameter('exclude_topics').value if t]
        self._depth = self.get_parameter('queue_depth').value
        self.drain_s = self.get_parameter('shutdown_drain_s').value

        self.bag = core.BagRecorder(path, core.make_typestore(), storage)   # raises if exists
        self._sim_time = bool(self.get_parameter('use_sim_time').value)
        self._held = []          # sim time: (topic, data) received before the first /clock
        self._pending = []       # live, batched: (receipt, topic, data) held for the next take
        self._last_take_ns = 0   # system clock at the last take's start
        self._subs = {}
        self._subscribed_qos = {}    # topic: (reliable, transient_local) of its subscription
        # a topic with a later publisher its subscription cannot match (a looser QoS): a
        # second subscription, and each message written once (review finding: such a
        # publisher's messages were not recorded at all, and no word said so)
        self._second = {}
        self._dedupe: dict[str, core.Deduplicator] = {}
        self._discoveries = 0
        self._refused: set[str] = set()
        # the bag could not be written (a full disk, a read-only directory): recording
        # stops, and main exits 1 saying so (review finding: a traceback, a bag no reader
        # could open and no word of how to recover it)
        self.write_error: OSError | None = None
        self.lost_count = 0
        self.last_receive_monotonic = time.monotonic()
        take_period_s = self.get_parameter('take_period_s').value
        # live and batched: the subscriptions on a node no executor spins (none of its
        # global remappings: they would rename it to this node's name)
        self._reader = None if self._sim_time or take_period_s <= 0.0 else Node(
            f'{self.get_name()}_reader', namespace=self.get_namespace(), context=self.context,
            use_global_arguments=False, start_parameter_services=False, enable_rosout=False)
        self.get_logger().info(f'recording into {self.bag.path} ({storage}); topics: '
                               f'{self._include or "all"}')
        self.discover()
        # discovery and flush run on the steady clock: a sim clock that has not started, or
        # stands still, must not stop them (the first messages come before the first /clock)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._timer = self.create_timer(self.get_parameter('discovery_period_s').value,
                                        self.discover, clock=steady)
        self._flush_timer = self.create_timer(self.get_parameter('flush_period_s').value,
                                              self._flush, clock=steady)
        if self._reader is not None:
            self._take_timer = self.create_timer(take_period_s, self.take_all, clock=steady)

    def discover(self) -> None:
        """Subscribe to every selected topic not yet recorded (called periodically); about
        once a second, look for later publishers the subscriptions cannot match."""
        known = (lambda t, m: t in self._subs or (t, m) in self._refused)
        for topic, msgtype, infos in new_topics(self, self._include, self._exclude, known):
            try:
                self._subscribe(topic, msgtype, infos)
            except Exception as exc:   # noqa: BLE001 - a bad topic must not stop recording
                self._refused.add((topic, msgtype))
                self.get_logger().error(f'not recording {topic} ({msgtype}): {exc}')
        self._discoveries += 1
        if self._discoveries % SECOND_LOOK_EVERY == 0:
            for topic in [t for t in self._subs if t not in self._second]:
                infos = self.get_publishers_info_by_topic(topic)
                if core.needs_second_subscription(self._subscribed_qos[topic], [
                        (i.qos_profile.reliability.value, i.qos_profile.durability.value)
                        for i in infos]):
                    self._subscribe_second(topic, infos)

    def _subscribe(self, topic: str, msgtype: str, infos) -> None:
        offered = [core.offered_qos(i.qos_profile) for i in infos]
        reason = self.bag.add_topic(topic, msgtype, offered)
        if reason is not None:
            raise ValueError(reason)
        qos = matching_profile(infos, self._depth)
        self._subs[topic] = self._raw_subscription(topic, msgtype, qos)
        self._subscribed_qos[topic] = (qos.reliability == ReliabilityPolicy.RELIABLE,
                                       qos.durability == DurabilityPolicy.TRANSIENT_LOCAL)
        self.get_logger().info(f'recording {topic} [{msgtype}]')

    def _raw_subscription(self, topic: str, msgtype: str, qos: QoSProfile):
        if self._reader is None:
            return self.create_subscription(
                import_message_class(msgtype), topic,
                lambda data, t=topic: self._on_message(t, data), qos, raw=True)
        # taken by take_all; the callback is never called
        return self._reader.create_subscription(
            import_message_class(msgtype), topic, lambda _: None, qos, raw=True)

    def _subscribe_second(self, topic: str, infos) -> None:
        qos = matching_profile(infos, self._depth)
        self._dedupe[topic] = core.Deduplicator()
        self._second[topic] = self._raw_subscription(topic, self.bag.topics[topic].msgtype,
                                                     qos)
        self.get_logger().warning(
            f'{topic}: a publisher joined with a QoS the subscription cannot match '
            f'({qos.reliability.name.lower()}, {qos.durability.name.lower()}): recording it '
            'through a second subscription, each message once (metadata.yaml keeps the QoS '
            'offered when the topic was first recorded)')

    def take_all(self, final: bool = False) -> None:
        """Live, batched: write every message the subscriptions hold, in the order DDS
        received them, each stamped with its receipt [ns, system clock].

        A message received during the take, on a topic already drained, waits for the next
        one; so those received after the take began wait with it, and the file's log times
        never step back from one take to the next (but where the system clock does).
        ``final``: write everything (the bag closes)."""
        if self._reader is None:
            return
        began_ns = time.time_ns()
        # the system clock stepped back: what waits would wait until it came back
        final = final or began_ns < self._last_take_ns
        self._last_take_ns = began_ns
        batch, self._pending = self._pending, []
        for topic, sub in list(self._subs.items()) + list(self._second.items()):
            dedupe = self._dedupe.get(topic)
            while True:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, True)
                if got is None:
                    break
                data, info = got
                received = info.get('received_timestamp') or time.time_ns()
                if dedupe is None or dedupe.first(
                        (info.get('source_timestamp'), bytes(data)), received):
                    batch.append((received, topic, data))
        if not batch:
            return
        batch.sort(key=lambda m: m[0])
        cut = len(batch) if final else bisect.bisect_left(batch, began_ns, key=lambda m: m[0])
        self._pending = batch[cut:]
        for stamp_ns, topic, data in batch[:cut]:
            self._write(topic, stamp_ns, data)
        self.last_receive_monotonic = time.monotonic()

    def _on_message(self, topic: str, data: bytes) -> None:
        self.last_receive_monotonic = time.monotonic()
        dedupe = self._dedupe.get(topic)
        if dedupe is not None and not dedupe.first(bytes(data), time.monotonic_ns()):
            return
        stamp_ns = self.get_clock().now().nanoseconds
        if stamp_ns <= 0:
            if self._sim_time and len(self._held) < HELD_MAX:
                self._held.append((topic, bytes(data)))   # until the first /clock
                return
            stamp_ns = time.time_ns()     # wall time: no sim clock, or too long without
        if self._held:
            self._write_held(stamp_ns)
        self._write(topic, stamp_ns, data)

    def _write(self, topic: str, stamp_ns: int, data) -> None:
        """Write one message, unless the bag can no longer be written (then count it)."""
        if self.write_error is not None:
            self.lost_count += 1
            return
        try:
            self.bag.write(topic, stamp_ns, data)
        except OSError as exc:
            self._failed(exc)
            self.lost_count += 1

    def _flush(self) -> None:
        if self.write_error is None:
            try:
                self.bag.flush()
            except OSError as exc:
                self._failed(exc)

    def _failed(self, exc: OSError) -> None:
        self.write_error = exc
        self.get_logger().error(
            f'cannot write {self.bag.path}: {exc.strerror or exc}; recording stops. What '
            f'reached the disk is kept: once there is room, python -m vla_bringup.recorder '
            f'reindex {self.bag.path} (if it has no metadata.yaml)')

    def _write_held(self, stamp_ns: int) -> None:
        """Write the messages held before the first /clock, stamped ``stamp_ns``."""
        held, self._held = self._held, []
        for topic, data in held:
            self._write(topic, stamp_ns, data)
        self.get_logger().info(f'{len(held)} messages received before the first /clock '
                               'written at its time')

    def drain(self, executor, quiet_s: float = 0.25) -> None:
        """Take queued messages after a shutdown request.

        Stops when nothing arrived for ``quiet_s`` [s] (the graph has stopped; 0.25 s
        covers a DDS reliable retransmission, heartbeat 0.1 s) or, with publishers still
        running, after ``shutdown_drain_s``: every message sent before the signal is in
        transit for far less than that on one host.
        """
        start = time.monotonic()
        quiet_since = start
        quiet_s = min(quiet_s, self.drain_s)
        while time.monotonic() - start < self.drain_s:
            before = self.bag.message_count
            executor.spin_once(timeout_sec=0.02)
            self.take_all()
            now = time.monotonic()
            if self.bag.message_count != before:
                quiet_since = now
            elif now - quiet_since >= quiet_s:
                break

    def destroy_node(self):
        """Close the bag (flush + metadata) before the node goes."""
        if self._held:            # the sim clock never started: the only clock is the wall
            self.get_logger().warning('no /clock came: messages stamped with the wall clock')
            self._write_held(time.time_ns())
        self.take_all(final=True)
        try:
            self.bag.close()
        except OSError as exc:
            if self.write_error is None:
                self._failed(exc)
            self.get_logger().error(f'bag not closed: {exc.strerror or exc}')
        else:
            self.get_logger().info(f'bag closed: {self.bag.path}, {self.bag.message_count} '
                                   f'messages on {len(self.bag.topics)} topics')
        if self.lost_count:
            self.get_logger().error(f'{self.lost_count} messages received after the bag '
                                    'could not be written are not recorded')
        if self._reader is not None:
            self._reader.destroy_node()
            self._reader = None
        return super().destroy_node()


def main(args=None):
    """Run the recorder until SIGINT/SIGTERM, then drain and close the bag."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    node = None
    try:
        node = RecorderNode()
        executor = make_executor()
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok() and node.write_error is None:
            spin_slice(executor, 0.1)
        if rclpy.ok() and node.write_error is None:
            node.drain(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # A SIGINT/SIGTERM that shuts the context down while the executor takes a message
        # surfaces as RuntimeError from rclpy (seen in Jazzy): clean if the context is down.
        if rclpy.ok():
            raise
    except core.BagExistsError as exc:
        print(f'recorder: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:
        if node is not None:
            raise
        print(f'recorder: cannot create the bag: {exc}', file=sys.stderr)   # at the start
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if node is not None and node.write_error is not None:
        print(f'recorder: cannot write the bag: {node.write_error.strerror or node.write_error}',
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
