"""rosbag2 recording core (pure: no rclpy): topic selection, message definitions, writer.

The recorder node (:mod:`vla_bringup.recorder_node`) discovers topics, subscribes with
``raw=True`` and hands the serialized CDR bytes to :class:`BagRecorder`, which writes a
rosbag2 directory (metadata.yaml version 9 + one MCAP or sqlite3 file) with the
``rosbags`` library. Every connection carries its message definition (``ros2msg`` text
with its dependencies, the format ``ros2 bag record`` writes) and RIHS01 type hash, so
``ros2 bag``, Foxglove, the ``mcap`` tools and ``rosbags`` can decode the bag. Custom
types (vla_interfaces) are registered from their .msg files with
``rosbags.typesys.get_types_from_msg``.
"""

from __future__ import annotations

import collections
import logging
import os
import pathlib
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore

_LOG = logging.getLogger(__name__)

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
DEFAULT_EXCLUDE = ('/rosout', '/parameter_events')
_TYPE_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*/msg/[A-Za-z_][A-Za-z0-9_]*$')
# the largest ROS 2 QoS duration, as ros2 bag writes "infinite" durations
_QOS_INFINITE = QosTime(2147483647, 4294967295)


class BagExistsError(FileExistsError):
    """The output bag path exists already: the recorder never overwrites a bag."""


# ------------------------------------------------------------------ message definitions


def interface_search_dirs(package: str, extra: Sequence[pathlib.Path] = ()) -> list[pathlib.Path]:
    """Directories that may hold ``<package>``'s .msg files, most specific first.

    ``share/<package>/msg`` under every AMENT_PREFIX_PATH entry (the colcon install), then
    the source tree ``src/<package>/msg`` next to this package, then ``extra``.
    """
    dirs = [pathlib.Path(p) / 'share' / package / 'msg'
            for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    dirs.append(pathlib.Path(__file__).resolve().parents[2] / package / 'msg')
    dirs.extend(pathlib.Path(e) for e in extra)
    return [d for d in dirs if d.is_dir()]


def find_msg_files(package: str, extra: Sequence[pathlib.Path] = ()) -> dict[str, pathlib.Path]:
    """Map ``package/msg/Type`` to its .msg file (first search directory wins)."""
    found: dict[str, pathlib.Path] = {}
    for d in interface_search_dirs(package, extra):
        for f in sorted(d.glob('*.msg')):
            found.setdefault(f'{package}/msg/{f.stem}', f)
    return found


def register_package(typestore, package: str, extra: Sequence[pathlib.Path] = ()) -> list[str]:
    """Register every .msg of ``package`` in ``typestore``; return the type names."""
    files = find_msg_files(package, extra)
    types: dict = {}
    for name, path in files.items():
        types.update(get_types_from_msg(path.read_text(), name))
    if types:
        typestore.register(types)
    return sorted(files)


def make_typestore(packages: Iterable[str] = ('vla_interfaces',),
                   extra: Sequence[pathlib.Path] = ()):
    """A ROS 2 Jazzy rosbags Typestore with the given interface packages registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for package in packages:
        if not register_package(store, package, extra):
            _LOG.warning('no .msg files found for %s', package)
    return store


def ensure_type(typestore, msgtype: str, extra: Sequence[pathlib.Path] = ()) -> str | None:
    """Make ``msgtype`` and its dependencies known to ``typestore``.

    Returns None when the type is usable, else a reason in words. Unknown packages are
    looked up in the AMENT_PREFIX_PATH share directories (then ``extra``), a few levels
    of dependencies deep.
    """
    if not _TYPE_RE.match(msgtype):
        return f'{msgtype!r} is not a ROS 2 message type name (pkg/msg/Type)'
    for _ in range(8):
        try:
            typestore.generate_msgdef(msgtype, ros_version=2)
            typestore.hash_rihs01(msgtype)
            return None
        except (KeyError, TypesysError) as exc:
            found = re.search(r"([A-Za-z0-9_]+/msg/[A-Za-z0-9_]+)", str(exc))
            missing = found.group(1) if found else msgtype
            package = missing.split('/')[0]
            if not register_package(typestore, package, extra):
                return f'no message definition found for {missing} (package {package})'
    return f'could not resolve the dependencies of {msgtype}'


# ------------------------------------------------------------------ topic selection


def select_topics(discovered: Iterable[tuple[str, Sequence[str]]], include: Sequence[str],
                  exclude: Sequence[str] = DEFAULT_EXCLUDE) -> tuple[dict[str, str], list[str]]:
    """Choose the topics to record from a graph discovery result.

    Parameters
    ----------
    discovered : iterable of (topic, [types])
        ``Node.get_topic_names_and_types()`` output (fully qualified names).
    include : sequence of str
        Fully qualified topics to record; empty means every discovered topic.
    exclude : sequence of str
        Topics never recorded (applied after ``include``).

    Returns
    -------
    (dict, list)
        {topic: type} to record, and warnings in words (multiple types on one topic).
    """
    wanted = set(include)
    chosen: dict[str, str] = {}
    warnings: list[str] = []
    for topic, types in discovered:
        if topic in exclude or (wanted and topic not in wanted):
            continue
        types = list(types)
        if not types:
            continue
        if len(types) > 1:
            warnings.append(f'{topic} has several types {types}: recording {types[0]}')
        chosen[topic] = types[0]
    return chosen, warnings


def subscription_qos(offered: Sequence[tuple[int, int]]) -> tuple[bool, bool]:
    """(reliable, transient_local) for a subscription matching every publisher.

    ``offered`` holds (reliability, durability) enum values of the publishers (ROS
    numbering: reliability 1 RELIABLE, 2 BEST_EFFORT; durability 1 TRANSIENT_LOCAL,
    2 VOLATILE). A RELIABLE subscription does not match a BEST_EFFORT publisher and a
    TRANSIENT_LOCAL one does not match a VOLATILE publisher, so ask for the strong policy
    only when every publisher offers it (ros2 bag's adaptive QoS rule).
    """
    if not offered:
        return True, False
    reliable = all(r == QosReliability.RELIABLE.value for r, _ in offered)
    transient = all(d == QosDurability.TRANSIENT_LOCAL.value for _, d in offered)
    return reliable, transient


def _qos_time(ns: int) -> QosTime:
    if ns < 0 or ns >= 2 ** 62:
        return _QOS_INFINITE
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return _QOS_INFINITE if sec > 2147483647 else QosTime(sec, nsec)


def make_qos(history: int, depth: int, reliability: int, durability: int, deadline_ns: int,
             lifespan_ns: int, liveliness: int, lease_ns: int) -> Qos:
    """A rosbags Qos (offered_qos_profiles entry) from ROS enum values and durations [ns]."""
    return Qos(QosHistory(history), int(depth), QosReliability(reliability),
               QosDurability(durability), _qos_time(deadline_ns), _qos_time(lifespan_ns),
               QosLiveliness(liveliness), _qos_time(lease_ns), False)


def offered_qos(q) -> Qos:
    """The rosbags Qos of an rclpy QoSProfile (a publisher's offered profile)."""
    return make_qos(q.history.value, q.depth, q.reliability.value, q.durability.value,
                    q.deadline.nanoseconds, q.lifespan.nanoseconds, q.liveliness.value,
                    q.liveliness_lease_duration.nanoseconds)


def needs_second_subscription(subscribed: tuple[bool, bool],
                              offered: Sequence[tuple[int, int]]) -> bool:
    """Whether a subscription made (reliable, transient_local) = ``subscribed`` misses a
    publisher now offering ``offered`` (as :func:`subscription_qos`): one that joined
    later with a looser reliability or durability. ros2 bag warns and does not record
    it; the recorder records it through a second, looser subscription."""
    reliable, transient = subscription_qos(offered)
    return (subscribed[0] and not reliable) or (subscribed[1] and not transient)


class Deduplicator:
    """The messages of a topic taken through two subscriptions, each written once: a
    message is known by its key (its bytes, with its source timestamp where known) for
    ``window_ns`` after it was first taken (the two subscriptions deliver the same message
    microseconds to milliseconds apart)."""

    def __init__(self, window_ns: int = 5_000_000_000):
        self.window_ns = window_ns
        self._order: collections.deque = collections.deque()   # (taken ns, key)
        self._keys: set = set()

    def first(self, key, now_ns: int) -> bool:
        """True the first time ``key`` is taken within the window (then remembered)."""
        order, keys = self._order, self._keys
        while order and now_ns - order[0][0] > self.window_ns:
            keys.discard(order.popleft()[1])
        if key in keys:
            return False
        keys.add(key)
        order.append((now_ns, key))
        return True


# ------------------------------------------------------------------ writer


@dataclass
class TopicRecord:
    """One recorded topic: its rosbags connection and message count."""

    msgtype: str
    connection: object
    count: int = 0


class BagRecorder:
    """Write serialized messages to a new rosbag2 directory (version 9).

    Parameters
    ----------
    path : str or pathlib.Path
        Bag directory to create; must not exist.
    typestore : rosbags Typestore
        Types known for message definitions (see :func:`make_typestore`).
    storage : str
        'mcap' (Jazzy's default) or 'sqlite3'.

    Raises
    ------
    BagExistsError
        If ``path`` exists (file or directory): nothing is overwritten.
    ValueError
        If ``storage`` is unknown.
    """

    def __init__(self, path, typestore, storage: str = 'mcap'):
        if storage not in STORAGES:
            raise ValueError(f'storage={storage!r}: must be one of {sorted(STORAGES)}')
        self.path = pathlib.Path(path)
        if self.path.exists():
            raise BagExistsError(f'bag {self.path} exists already; refusing to overwrite it '
                                 '(choose another bag_path or remove it)')
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.typestore = typestore
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
        self._writer.open()
        self.topics: dict[str, TopicRecord] = {}
        self.closed = False

    def add_topic(self, topic: str, msgtype: str, offered_qos: Sequence[Qos] = ()) -> str | None:
        """Add a connection for ``topic``; None on success (or already there), else a reason.

        The message definition and RIHS01 hash are generated from the typestore, which
        is extended from the .msg files when ``msgtype`` is unknown.
        """
        if self.closed:
            return 'the bag is closed'
        known = self.topics.get(topic)
        if known is not None:
            if known.msgtype != msgtype:
                return f'{topic} is recorded as {known.msgtype}; ignoring type {msgtype}'
            return None
        reason = ensure_type(self.typestore, msgtype)
        if reason is not None:
            return reason
        conn = self._writer.add_connection(topic, msgtype, typestore=self.typestore,
                                           offered_qos_profiles=list(offered_qos))
        self.topics[topic] = TopicRecord(msgtype, conn)
        return None

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        """Append one serialized (CDR) message received at ``timestamp_ns`` [ns]."""
        if self.closed:
            return
        rec = self.topics[topic]
        self._writer.write(rec.connection, int(timestamp_ns), bytes(data))
        rec.count += 1

    @property
    def message_count(self) -> int:
        """Messages written so far (all topics)."""
        return sum(r.count for r in self.topics.values())

    def flush(self) -> None:
        """Put every message written so far on disk (MCAP: close the pending chunk).

        rosbags' MCAP writer keeps a chunk in memory until it holds 1 MiB; a recorder
        killed with SIGKILL loses that chunk. Called every ``flush_period_s`` by the node,
        this bounds the loss to that period; :func:`reindex` recovers the rest. sqlite3:
        commit (rosbags' writer commits at its close only, so a SIGKILL lost the whole bag:
        review finding).
        """
        storage = getattr(self._writer, 'storage', None)
        if self.closed or storage is None:
            return
        if hasattr(storage, 'conn'):                       # sqlite3
            storage.conn.commit()
        elif hasattr(storage, 'close_chunk'):              # mcap
            if storage.chunk.bio.tell():
                storage.close_chunk()
            storage.bio.flush()

    def close(self) -> None:
        """Flush the storage and write metadata.yaml (idempotent)."""
        if not self.closed:
            self.closed = True
            self._writer.close()


# ------------------------------------------------------------------ recovery


def _complete_records(f, name):
    """The records of a cut MCAP stream ``f``, in order, up to the cut (where reading
    fails: inside the last chunk). Only reading ends here: an error writing the new bag
    (a full disk) is the caller's, and fails the reindex."""
    from mcap.exceptions import McapError
    from mcap.stream_reader import StreamReader

    records = iter(StreamReader(f).records)
    while True:
        try:
            rec = next(records)
        except StopIteration:
            return
        except (McapError, EOFError, ValueError, OSError) as exc:
            _LOG.info('%s: stream ends at the cut (%s)', name, type(exc).__name__)
            return
        yield rec


def _mcap_contents(source):
    """(topic, msgtype, offered QoS) at their channel and (topic, log time, data) per
    message, in file order, of a cut MCAP file."""
    from mcap.records import Channel, Message, Schema

    schemas: dict[int, str] = {}
    topics: dict[int, str] = {}
    with open(source, 'rb') as f:
        for rec in _complete_records(f, source):
            if isinstance(rec, Schema):
                schemas[rec.id] = rec.name
            elif isinstance(rec, Channel):
                topics[rec.id] = rec.topic
                yield 'topic', (rec.topic, schemas.get(rec.schema_id, ''),
                                parse_qos(rec.metadata.get('offered_qos_profiles', '')))
            elif isinstance(rec, Message) and rec.channel_id in topics:
                yield 'message', (topics[rec.channel_id], rec.log_time, rec.data)


def _sqlite3_contents(source):
    """As :func:`_mcap_contents`, of a sqlite3 bag file whose writer was killed: the rows
    committed at its last flush."""
    import sqlite3

    conn = sqlite3.connect(f'file:{source}?mode=ro', uri=True)
    try:
        names = {}
        for tid, name, msgtype, offered in conn.execute(
                'SELECT id, name, type, offered_qos_profiles FROM topics ORDER BY id'):
            names[tid] = name
            yield 'topic', (name, msgtype, parse_qos(offered))
        for tid, stamp, data in conn.execute(
                'SELECT topic_id, timestamp, data FROM messages ORDER BY id'):
            if tid in names:
                yield 'message', (names[tid], stamp, data)
    finally:
        conn.close()


_CONTENTS = {'.mcap': ('mcap', _mcap_contents), '.db3': ('sqlite3', _sqlite3_contents)}


def reindex(bag_path, typestore=None) -> dict[str, int]:
    """Recover a bag whose recorder was killed (``ros2 bag reindex``): no metadata.yaml,
    an MCAP without summary or a sqlite3 file without its metadata. Returns the messages
    recovered per topic.

    MCAP: every complete record of the file is read in order (the ``mcap`` stream reader;
    it stops at the cut, inside the last chunk, which is lost). sqlite3: the rows the
    writer committed (at each flush). The messages, and each topic's offered QoS
    profiles, are written into a new bag file of the same storage with its metadata.yaml
    beside the bag. Only once that is whole does it take the cut file's name, the cut
    file being kept as ``<name>.mcap.cut`` (``.db3.cut``; nothing is deleted): a reindex
    that fails (a full disk) leaves the bag as it was, to be tried again.

    Raises
    ------
    ValueError
        The bag has its metadata.yaml (nothing to recover) or not one bag file.
    """
    import shutil
    import tempfile

    bag = pathlib.Path(bag_path)
    if (bag / 'metadata.yaml').exists():
        raise ValueError(f'{bag} has its metadata.yaml: nothing to reindex')
    files = sorted(f for suffix in _CONTENTS for f in bag.glob('*' + suffix))
    if len(files) != 1:
        raise ValueError(f'{bag}: expected one .mcap or .db3 file, found {len(files)}')
    source = files[0]
    storage, contents = _CONTENTS[source.suffix]
    store = typestore or make_typestore()
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory(dir=bag.parent) as tmp:
        out = BagRecorder(pathlib.Path(tmp) / bag.name, store, storage)
        try:
            for kind, item in contents(source):
                if kind == 'topic':
                    reason = out.add_topic(*item)
                    if reason is not None:
                        _LOG.warning('%s not recovered: %s', item[0], reason)
                elif item[0] in out.topics:
                    out.write(*item)
                    counts[item[0]] = counts.get(item[0], 0) + 1
        finally:
            out.close()
        source.rename(source.with_suffix(source.suffix + '.cut'))
        for item in out.path.iterdir():
            shutil.move(str(item), str(bag / item.name))
    return counts


def main(argv=None) -> int:
    """``python -m vla_bringup.recorder reindex BAG``: recover a bag cut by SIGKILL."""
    import argparse
    import sys
    ap = argparse.ArgumentParser(prog='python -m vla_bringup.recorder')
    sub = ap.add_subparsers(dest='command', required=True)
    sub.add_parser('reindex', help='rebuild metadata.yaml and the MCAP summary of a cut '
                   'bag').add_argument('bag')
    args = ap.parse_args(argv)
    try:
        counts = reindex(args.bag)
    except (OSError, ValueError) as exc:
        print(f'reindex: {exc}', file=sys.stderr)
        return 2
    print(f'{args.bag}: {sum(counts.values())} messages recovered on {len(counts)} topics')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
