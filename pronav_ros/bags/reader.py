"""Every message of a bag, or a BagError: never a silently short read.

rosbags raises ReaderError on a truncated sqlite3 or MCAP file, but an MCAP file damaged in the
middle can read back short without a word. read_bag therefore counts what it read, topic by topic,
against the counts of the bag's own metadata. Every failure becomes a BagError naming the bag and
the reason: missing or broken metadata, unreadable storage, a message that does not decode, a count
that differs.
"""

from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Qos
from rosbags.rosbag2 import ReaderError

from pronav_ros.bags.errors import BagError
from pronav_ros.bags.topics import PARAMETERS_SUFFIX, parse_parameters_json
from pronav_ros.bags.writer import METADATA_FILE, SAFE_LOADER, typestore


@dataclass(frozen=True)
class BagMessage:
    """One decoded message: topic, type, the bag's (receive) time in ns, the rosbags message."""

    topic: str
    msgtype: str
    timestamp: int
    message: Any

    @property
    def time(self) -> float:
        """The bag time in seconds."""
        return self.timestamp * 1e-9


@dataclass(frozen=True)
class TopicSummary:
    """A topic of the bag: type, message count (the bag's own) and the QoS offered."""

    name: str
    msgtype: str
    count: int
    offered_qos: tuple[Qos, ...]


@dataclass(frozen=True)
class Bag:
    """A bag read whole: its topics, its messages and its custom data.

    messages are in time order, at equal times in the order they were written (the order the
    recorder received them: with sim-time stamps many messages share a time).

    unfinished_parts lists part directories a killed writer left behind (their messages are
    not in the bag; see BagWriter).
    """

    path: Path
    topics: dict[str, TopicSummary]
    messages: tuple[BagMessage, ...]
    custom_data: dict[str, str]
    unfinished_parts: tuple[Path, ...]

    @property
    def start(self) -> float:
        return self.messages[0].time if self.messages else 0.0

    @property
    def duration(self) -> float:
        return self.messages[-1].time - self.messages[0].time if self.messages else 0.0

    def on(self, topic: str) -> list[BagMessage]:
        """The messages of one topic, in time order."""
        return [message for message in self.messages if message.topic == topic]

    def parameters(self, node: str) -> dict[str, Any] | None:
        """The first parameters stored for `node` (`<node>/parameters`), None if none are."""
        messages = self.on(f"{node}{PARAMETERS_SUFFIX}")
        if not messages:
            return None
        try:
            return parse_parameters_json(messages[0].message.data)
        except ValueError as error:
            raise BagError(f"{self.path}: {node}{PARAMETERS_SUFFIX}: {error}") from None


def unfinished_parts(path: Path) -> tuple[Path, ...]:
    """Part directories of a bag whose writer was killed before closing them."""
    if not path.is_dir():
        return ()
    return tuple(
        sorted(
            entry
            for entry in path.iterdir()
            if entry.is_dir() and entry.name.startswith(f"{path.name}_")
        )
    )


def read_bag(path: str | Path, topics: Collection[str] | None = None) -> Bag:
    """Read every message of the bag at `path` (only `topics`, if given), checked complete.

    Raises BagError when the bag is missing, its metadata is broken, its storage is truncated
    or corrupt, a message does not decode, or the number of messages read on any topic differs
    from the count the bag's metadata holds.
    """
    path = Path(path)
    if not (path / METADATA_FILE).is_file():
        hint = " (a writer killed before its first split leaves none)" if path.is_dir() else ""
        raise BagError(f"{path}: not a rosbag2 bag: no {METADATA_FILE}{hint}")
    try:
        custom_data = _custom_data(path)
        with AnyReader([path], default_typestore=typestore()) as reader:
            connections = [c for c in reader.connections if topics is None or c.topic in topics]
            expected = Counter[str]()
            for connection in connections:
                expected[connection.topic] += connection.msgcount
            summaries = _summaries(reader, topics)
            messages = _decoded(reader, connections, path)
            total = reader.message_count
    except BagError:
        raise
    except (AnyReaderError, ReaderError) as error:
        raise BagError(f"{path}: unreadable (truncated or corrupt?): {error}") from None
    except Exception as error:  # rosbags' parsers fail in many ways on damage
        raise BagError(f"{path}: unreadable (corrupt?): {type(error).__name__}: {error}") from None
    if topics is None and len(messages) != total:
        raise BagError(f"{path}: read {len(messages)} of the {total} messages the bag holds")
    _check_counts(path, expected, messages)
    order = sorted(range(len(messages)), key=lambda index: (messages[index].timestamp, index))
    return Bag(
        path=path,
        topics=summaries,
        messages=tuple(messages[index] for index in order),
        custom_data=custom_data,
        unfinished_parts=unfinished_parts(path),
    )


def _summaries(reader: AnyReader, topics: Collection[str] | None) -> dict[str, TopicSummary]:
    return {
        topic: TopicSummary(
            topic,
            info.msgtype or "",
            info.msgcount,
            tuple(
                itertools.chain.from_iterable(
                    getattr(c.ext, "offered_qos_profiles", ()) for c in info.connections
                )
            ),
        )
        for topic, info in reader.topics.items()
        if topics is None or topic in topics
    }


def _decoded(reader: AnyReader, connections: list[Any], path: Path) -> list[BagMessage]:
    """Every message of `connections` decoded, in storage order; BagError on one that does not."""
    messages: list[BagMessage] = []
    for connection, timestamp, raw in reader.messages(connections=connections):
        try:
            message = reader.deserialize(raw, connection.msgtype)
        except Exception as error:  # any decoding failure is corruption
            raise BagError(
                f"{path}: message {len(messages)} on {connection.topic} at "
                f"{timestamp} ns does not decode as {connection.msgtype}: {error}"
            ) from None
        messages.append(BagMessage(connection.topic, connection.msgtype, timestamp, message))
    return messages


def _check_counts(path: Path, expected: Counter[str], messages: list[BagMessage]) -> None:
    """BagError when fewer messages were read on a topic than the metadata counts."""
    read = Counter(message.topic for message in messages)
    short = {topic: count for topic, count in expected.items() if read[topic] != count}
    if short:
        detail = ", ".join(
            f"{topic} {read[topic]} of {count}" for topic, count in sorted(short.items())
        )
        raise BagError(f"{path}: read fewer messages than the bag holds (corrupt?): {detail}")


def _custom_data(path: Path) -> dict[str, str]:
    try:
        with (path / METADATA_FILE).open(encoding="utf-8") as stream:
            information = yaml.load(stream, Loader=SAFE_LOADER)["rosbag2_bagfile_information"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as error:
        raise BagError(f"{path}: broken {METADATA_FILE}: {error}") from None
    custom = information.get("custom_data") or {}
    return {str(key): str(value) for key, value in custom.items()}
