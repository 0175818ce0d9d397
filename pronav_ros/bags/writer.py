"""A rosbag2 bag (MCAP, metadata version 9) written in parts, so that a killed writer loses little.

rosbags' Writer keeps an MCAP file readable only after `close()` (footer and summary come last)
and its context manager aborts, losing the bag, on any exception, KeyboardInterrupt included.
BagWriter therefore opens and closes explicitly. It splits a recording into parts of
`split_seconds`, measured on the steady clock while writing. Part k is written by a Writer of its
own. Once closed, its `<bag>_<k>.mcap` file moves into the bag directory and the bag's
`metadata.yaml` is rewritten (atomically) to list every closed part, as rosbag2 lays out a split
bag. The bag is thus a valid rosbag2 bag after every split. A SIGKILL loses the open part only: the
messages received in the last `split_seconds`, plus the recorder's split check period and the time
a part takes to close. A kill during a close loses that part too. Its unfinished file stays in
`<bag>/<bag>_<k>/` and the reader reports it.
"""

from __future__ import annotations

import functools
import os
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

import yaml
from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import (
    CompressionFormat,
    CompressionMode,
    StoragePlugin,
    Writer,
    WriterError,
)
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from pronav_ros.bags.errors import BagError

METADATA_FILE = "metadata.yaml"
# libyaml's safe loader and dumper where PyYAML has them: a part closes while messages queue, and
# the pure-Python ones take most of that time.
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
SAFE_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
BAG_VERSION: Final = 9  # rosbag2 metadata version of ROS 2 Jazzy
NEVER = 2**63 - 1  # rosbags' starting time of a bag without messages


@functools.cache
def typestore() -> Typestore:
    """The ROS 2 Jazzy message types (rosbags' Stores.ROS2_JAZZY), built once."""
    return get_typestore(Stores.ROS2_JAZZY)


def serialize(message: object, msgtype: str) -> bytes:
    """CDR bytes of a rosbags message, as rclpy's serialize_message would give them."""
    return bytes(typestore().serialize_cdr(message, msgtype))


@dataclass(frozen=True)
class _Topic:
    name: str
    msgtype: str
    offered_qos: tuple[Qos, ...]


@dataclass
class _OpenPart:
    name: str
    writer: Writer
    opened_at: float
    connections: dict[str, Connection] = field(default_factory=dict)


class BagWriter:
    """A bag directory written in parts of `split_seconds` (None: one part until `close()`).

    compress: zstd-compressed MCAP chunks (rosbag2's storage compression, which `ros2 bag play`
    and Foxglove read); metadata.yaml then says no file or message compression, as rosbag2 does.

    Use: `open()`, `add_topic(...)` for each topic, `write(...)`, and `close()` in a `finally`
    (it is idempotent). `split_if_due()` closes the open part once it is `split_seconds` old;
    `write` calls it, and a recorder calls it from a timer too, so a quiet topic still splits.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        split_seconds: float | None = None,
        custom_data: Mapping[str, str] | None = None,
        compress: bool = True,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if split_seconds is not None and not split_seconds > 0.0:
            raise BagError(f"{path}: split_seconds = {split_seconds} must be > 0")
        self.path = Path(path)
        self.split_seconds = split_seconds
        self.custom_data = dict(custom_data or {})
        self.compress = compress
        self._clock = clock
        self._topics: dict[str, _Topic] = {}
        self._part: _OpenPart | None = None
        self._next_index = 0
        self._closed: list[tuple[str, dict[str, Any]]] = []  # part name, its bagfile information
        self._opened = False
        self._finished = False
        self.messages_written = 0

    # -- life cycle -------------------------------------------------------------------------

    def open(self) -> None:
        """Create the bag directory; an existing path is refused, never overwritten."""
        try:
            self.path.mkdir(parents=True)
        except FileExistsError:
            raise BagError(f"{self.path}: exists already, not overwriting") from None
        self._opened = True

    def close(self) -> None:
        """Close the open part and write the final metadata; safe to call more than once."""
        if not self._opened or self._finished:
            return
        if not self._closed and self._part is None:
            self._open_part()  # a bag without messages is still a bag, with its topics
        self._close_part()
        self._publish_closed_parts()
        self._finished = True

    @property
    def finished(self) -> bool:
        """close() has run: the bag is final."""
        return self._finished

    # -- writing ----------------------------------------------------------------------------

    def add_topic(self, topic: str, msgtype: str, offered_qos: Sequence[Qos] = ()) -> None:
        """Register a topic: its type (a ROS 2 Jazzy type) and the QoS its publishers offer."""
        if topic in self._topics:
            raise BagError(f"{self.path}: topic {topic} added twice")
        if msgtype not in typestore().types:
            raise BagError(f"{self.path}: {topic}: type {msgtype} is not a ROS 2 Jazzy type")
        entry = _Topic(topic, msgtype, tuple(offered_qos))
        self._topics[topic] = entry
        if self._part is not None:
            self._connect(self._part, entry)

    def set_custom_data(self, key: str, value: str) -> None:
        """Set a key of the bag's custom_data (metadata.yaml), from now on and in the open part."""
        self.custom_data[key] = value
        if self._part is not None:
            self._part.writer.set_custom_data(key, value)

    def has_topic(self, topic: str) -> bool:
        return topic in self._topics

    def write(self, topic: str, timestamp_ns: int, data: bytes | memoryview) -> None:
        """Append one serialized (CDR) message received at `timestamp_ns`."""
        if not self._opened or self._finished:
            raise BagError(f"{self.path}: not open for writing")
        if topic not in self._topics:
            raise BagError(f"{self.path}: {topic} was not added")
        self.split_if_due()
        part = self._part if self._part is not None else self._open_part()
        part.writer.write(part.connections[topic], timestamp_ns, data)
        self.messages_written += 1

    def split_if_due(self) -> bool:
        """Close the open part if it is `split_seconds` old; True when it did."""
        part = self._part
        if part is None or self.split_seconds is None:
            return False
        if self._clock() - part.opened_at < self.split_seconds:
            return False
        self._close_part()
        self._publish_closed_parts()
        return True

    @property
    def parts_closed(self) -> int:
        return len(self._closed)

    # -- parts ------------------------------------------------------------------------------

    def _open_part(self) -> _OpenPart:
        name = f"{self.path.name}_{self._next_index}"
        self._next_index += 1
        writer = Writer(self.path / name, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        if self.compress:
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for key, value in self.custom_data.items():
            writer.set_custom_data(key, value)
        try:
            writer.open()
        except WriterError as error:
            raise BagError(f"{self.path}: cannot open part {name}: {error}") from None
        part = _OpenPart(name, writer, self._clock())
        for entry in self._topics.values():
            self._connect(part, entry)
        self._part = part
        return part

    @staticmethod
    def _connect(part: _OpenPart, entry: _Topic) -> None:
        part.connections[entry.name] = part.writer.add_connection(
            entry.name,
            entry.msgtype,
            typestore=typestore(),
            offered_qos_profiles=list(entry.offered_qos),
        )

    def _close_part(self) -> None:
        part, self._part = self._part, None
        if part is None:
            return
        part.writer.close()
        information = _load_metadata(self.path / part.name)
        self._closed.append((part.name, information))

    def _publish_closed_parts(self) -> None:
        """Move closed parts' files into the bag and rewrite its metadata (idempotent)."""
        for name, _ in self._closed:
            source = self.path / name / f"{name}.mcap"
            if source.exists():
                os.replace(source, self.path / f"{name}.mcap")
        _write_metadata(self.path, _merge([information for _, information in self._closed]))
        for name, _ in self._closed:
            shutil.rmtree(self.path / name, ignore_errors=True)


def _load_metadata(path: Path) -> dict[str, Any]:
    with (path / METADATA_FILE).open(encoding="utf-8") as stream:
        loaded = yaml.load(stream, Loader=SAFE_LOADER)
    information: dict[str, Any] = loaded["rosbag2_bagfile_information"]
    return information


def _write_metadata(path: Path, information: Mapping[str, Any]) -> None:
    temporary = path / f"{METADATA_FILE}.tmp"
    with temporary.open("w", encoding="utf-8") as stream:
        yaml.dump(
            {"rosbag2_bagfile_information": dict(information)},
            stream,
            Dumper=SAFE_DUMPER,
            sort_keys=False,
            default_flow_style=False,
        )
        stream.flush()
        os.fsync(stream.fileno())
    os.replace(temporary, path / METADATA_FILE)


def _merge(parts: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The bagfile information of one bag made of the given parts' files, as rosbag2 lists them."""
    files = [entry for part in parts for entry in part["files"]]
    timed = [entry for entry in files if entry["message_count"] > 0]
    start = min((e["starting_time"]["nanoseconds_since_epoch"] for e in timed), default=NEVER)
    end = max(
        (
            e["starting_time"]["nanoseconds_since_epoch"] + e["duration"]["nanoseconds"]
            for e in timed
        ),
        default=NEVER,
    )
    topics: dict[tuple[str, str], dict[str, Any]] = {}
    for part in parts:
        for entry in part["topics_with_message_count"]:
            metadata = entry["topic_metadata"]
            key = (metadata["name"], metadata["type"])
            if key in topics:
                topics[key]["message_count"] += entry["message_count"]
            else:
                topics[key] = {"topic_metadata": metadata, "message_count": entry["message_count"]}
    custom: dict[str, str] = {}
    for part in parts:
        custom.update(part.get("custom_data") or {})
    first = parts[0]
    return {
        "version": first["version"],
        "storage_identifier": first["storage_identifier"],
        "relative_file_paths": [path for part in parts for path in part["relative_file_paths"]],
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(entry["message_count"] for entry in files),
        "topics_with_message_count": list(topics.values()),
        "compression_format": "",
        "compression_mode": "",
        "files": files,
        "custom_data": custom or None,
        "ros_distro": first.get("ros_distro", "rosbags"),
    }
