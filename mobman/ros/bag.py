"""rosbag2 files (SQLite or MCAP) read and written with the ``rosbags`` library (pure Python, no ROS needed).

Messages are deserialised with the type definitions the bag carries (or
ROS 2 Humble's when it carries none). Every failure of the library is a
:class:`mobman.errors.ScenarioError` naming the bag; a missing ``rosbags``
is a :class:`mobman.errors.DependencyError` saying how to install it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from mobman.errors import DependencyError, ScenarioError, shown

STORAGES = ("sqlite3", "mcap")
"""rosbag2 storage plugins mobman writes: SQLite (the ROS 2 Humble default) and MCAP (Iron and later)."""
BAG_VERSION: Literal[8, 9] = 8
"""rosbag2 metadata version written (read by Humble and later)."""


def _rosbags() -> Any:
    try:
        import rosbags  # noqa: F401
    except ImportError as exc:
        raise DependencyError(f"ROS 2 bags need the rosbags package ({exc}): pip install 'mobman[ros]'") from exc
    return rosbags


def typestore() -> Any:
    """The ROS 2 Humble message types (the bag's own definitions take precedence when reading)."""
    _rosbags()
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


@dataclass(frozen=True)
class BagMessage:
    """One message: its topic, the bag's receive time [s since the epoch] and the deserialised message."""

    topic: str
    received: float
    message: Any


def stamp_seconds(stamp: Any) -> float:
    """A builtin_interfaces Time or Duration as seconds."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def split_seconds(t: float) -> tuple[int, int]:
    """Seconds as (sec, nanosec), nanosec in [0, 1e9), rounded to the nearest nanosecond."""
    ns = int(round(t * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def bag_topics(path: str | Path) -> dict[str, str]:
    """{topic: message type} of a bag."""
    _rosbags()
    from rosbags.highlevel import AnyReader

    with _opened(path, AnyReader) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


class _opened:
    def __init__(self, path: str | Path, reader_class: Any) -> None:
        self.path = Path(path)
        self.reader_class = reader_class

    def __enter__(self) -> Any:
        where = shown(str(self.path))
        if not self.path.exists():
            raise ScenarioError(f"cannot read bag {where}: no such file or directory")
        try:
            self.reader = self.reader_class([self.path], default_typestore=typestore())
            self.reader.open()
        except Exception as exc:  # the library's many error types: one line naming the bag
            raise ScenarioError(f"cannot read bag {where}: {str(exc).splitlines()[0] if str(exc) else exc!r}") from exc
        return self.reader

    def __exit__(self, *exc: object) -> None:
        self.reader.close()


def read_messages(path: str | Path, wanted: Mapping[str, Sequence[str]]) -> dict[str, list[BagMessage]]:
    """The messages of each wanted topic, in the bag's order.

    ``wanted``: {topic: accepted message types, e.g. ("sensor_msgs/msg/JointState",)}. A topic the bag does
    not have, or of another type, is a :class:`ScenarioError` listing the bag's topics.
    """
    _rosbags()
    from rosbags.highlevel import AnyReader

    where = shown(str(path))
    out: dict[str, list[BagMessage]] = {topic: [] for topic in wanted}
    with _opened(path, AnyReader) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for topic, accepted in wanted.items():
            if topic not in types:
                listed = ", ".join(f"{t} ({types[t]})" for t in sorted(types)) or "none"
                raise ScenarioError(f"bag {where} has no topic {topic} ({' or '.join(accepted)}); its topics: {listed}")
            if types[topic] not in accepted:
                raise ScenarioError(f"bag {where}: topic {topic} carries {types[topic]}, not {' or '.join(accepted)}")
        connections = [c for c in reader.connections if c.topic in wanted]
        try:
            for connection, received, raw in reader.messages(connections=connections):
                message = reader.deserialize(raw, connection.msgtype)
                out[connection.topic].append(BagMessage(connection.topic, received * 1e-9, message))
        except Exception as exc:
            raise ScenarioError(f"cannot read bag {where}: {str(exc).splitlines()[0] if str(exc) else exc!r}") from exc
    return out


@dataclass(frozen=True)
class Outgoing:
    """A message to write: topic, type, bag time [s] and the message built from :func:`typestore`'s types."""

    topic: str
    msgtype: str
    time: float
    message: Any


def write_bag(path: str | Path, messages: Iterable[Outgoing], storage: str = "sqlite3") -> None:
    """A new rosbag2 directory at ``path`` holding ``messages`` (``storage``: "sqlite3" or "mcap").

    The bag is written to a sibling temporary directory and renamed into place, so ``path`` holds a whole
    bag or nothing. An existing ``path`` is refused (rosbag2 never overwrites a bag).
    """
    _rosbags()
    import shutil
    import tempfile

    from rosbags.rosbag2 import StoragePlugin, Writer

    if storage not in STORAGES:
        raise ScenarioError(f"bag storage must be one of {', '.join(STORAGES)}, got {storage!r}")
    target = Path(path)
    if target.exists():
        raise ScenarioError(f"{shown(str(target))} exists already: a bag is written only where nothing is")
    target.parent.mkdir(parents=True, exist_ok=True)
    store = typestore()
    plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    inner = staging / target.name
    try:
        with Writer(inner, version=BAG_VERSION, storage_plugin=plugin) as writer:
            connections: dict[str, Any] = {}
            for item in messages:
                if item.topic not in connections:
                    connections[item.topic] = writer.add_connection(item.topic, item.msgtype, typestore=store)
                if not math.isfinite(item.time) or item.time < 0:
                    raise ScenarioError(f"{item.topic}: bag time {item.time} s is not a time since the epoch")
                raw = store.serialize_cdr(item.message, item.msgtype)
                writer.write(connections[item.topic], int(round(item.time * 1e9)), raw)
        inner.rename(target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
