"""A plain WebSocket client of the Foxglove protocol (subprotocol foxglove.sdk.v1), as Foxglove
itself talks to a live server: it reads `serverInfo` and `advertise`, subscribes to channels
and decodes the binary message frames, protobuf ones with the schema the server advertised
(a FileDescriptorSet, base64) and JSON ones as JSON."""

from __future__ import annotations

import base64
import json
import struct
import time
from contextlib import ExitStack
from dataclasses import dataclass
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from websockets.sync.client import ClientConnection, connect

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01
"""Opcode of a binary frame carrying a message: u8 op, u32 subscription id, u64 log time."""
MESSAGE_HEADER = struct.Struct("<BIQ")

__all__ = ["Channel", "FoxgloveClient", "Received", "decoded", "message_class"]


@dataclass(frozen=True)
class Channel:
    id: int
    topic: str
    encoding: str
    schema_name: str
    schema: str


@dataclass(frozen=True)
class Received:
    topic: str
    log_time: int
    message: Any
    """A protobuf message object, or the decoded JSON value."""


class FoxgloveClient:
    """One connection to a Foxglove WebSocket server."""

    def __init__(self, url: str, timeout: float = 20.0) -> None:
        self.url = url
        self.timeout = timeout
        self._stack = ExitStack()
        self.server_info: dict[str, Any] = {}
        self.channels: dict[int, Channel] = {}
        self._subscriptions: dict[int, Channel] = {}
        self._decoders: dict[int, Any] = {}

    def open(self) -> None:
        """Connect, retrying for `timeout` seconds while the server is still starting."""
        deadline = time.monotonic() + self.timeout
        while True:
            try:
                self.connection: ClientConnection = self._stack.enter_context(
                    connect(self.url, subprotocols=[SUBPROTOCOL])
                )
                return
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)

    def close(self) -> None:
        self._stack.close()

    def receive(self, timeout: float) -> Received | None:
        """Handle one frame: a control message updates what is known (None is returned), a
        message frame is decoded; None also when nothing came within `timeout` seconds."""
        try:
            frame = self.connection.recv(timeout=timeout)
        except TimeoutError:
            return None
        if isinstance(frame, str):
            self._control(json.loads(frame))
            return None
        op, subscription, log_time = MESSAGE_HEADER.unpack_from(frame)
        assert op == MESSAGE_DATA, f"unexpected binary opcode {op}"
        channel = self._subscriptions[subscription]
        payload = frame[MESSAGE_HEADER.size :]
        if channel.encoding == "json":
            return Received(channel.topic, log_time, json.loads(payload))
        return Received(channel.topic, log_time, self._decode(channel, payload))

    def _control(self, message: dict[str, Any]) -> None:
        if message["op"] == "serverInfo":
            self.server_info = message
        elif message["op"] == "advertise":
            for item in message["channels"]:
                self.channels[item["id"]] = Channel(
                    item["id"], item["topic"], item["encoding"], item["schemaName"], item["schema"]
                )
        elif message["op"] == "unadvertise":
            for channel_id in message["channelIds"]:
                self.channels.pop(channel_id, None)

    def topics(self) -> dict[str, Channel]:
        return {channel.topic: channel for channel in self.channels.values()}

    def subscribe(self, topics: list[str]) -> None:
        """Subscribe to the advertised channels of `topics` (subscription id = channel id)."""
        by_topic = self.topics()
        wanted = [by_topic[topic] for topic in topics]
        self.connection.send(
            json.dumps(
                {
                    "op": "subscribe",
                    "subscriptions": [
                        {"id": channel.id, "channelId": channel.id} for channel in wanted
                    ],
                }
            )
        )
        self._subscriptions.update({channel.id: channel for channel in wanted})

    def _decode(self, channel: Channel, payload: bytes) -> Any:
        """A protobuf message of the channel's schema (a base64 FileDescriptorSet)."""
        decoder = self._decoders.get(channel.id)
        if decoder is None:
            decoder = message_class(channel.schema_name, base64.b64decode(channel.schema))
            self._decoders[channel.id] = decoder
        return decoder.FromString(payload)


def message_class(name: str, descriptor_set: bytes) -> Any:
    """The protobuf message class `name` described by a serialized FileDescriptorSet."""
    files = descriptor_pb2.FileDescriptorSet.FromString(descriptor_set)
    pool = descriptor_pool.DescriptorPool()
    for file in files.file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(name))


def decoded(message: Any) -> Any:
    """A foxglove-sdk message (opaque) as the protobuf message its encoding holds."""
    schema = type(message).get_schema()
    return message_class(schema.name, bytes(schema.data)).FromString(message.encode())
