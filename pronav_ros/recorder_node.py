"""Node `recorder` (pronav_recorder): topics and node parameters to a rosbag2 bag (MCAP, v9).

Subscribes raw (serialized CDR, never deserialized) to each topic of `topics` once a publisher of
it appears in the graph (polled every `discovery_period`). The QoS is one the publishers' offered
QoS satisfies: reliable only if they all are, transient local likewise, as rosbag2 does. Each
topic's offered QoS is recorded in the bag. The parameters of each node of `parameter_nodes` are
stored as `<node>/parameters` (std_msgs/String, JSON; see `pronav_ros.bags.topics`), fetched when
the node appears and again after each of its /parameter_events, so that a bag replays with the
parameters the run had.

A message published before the recorder subscribed to its topic is not in the bag, unless its
publisher is transient local (latched), as the goals of `pronav demo` are. The bag's custom_data
says when each topic's subscription began (topics.SUBSCRIBED_KEY) and which topics received
nothing (topics.EMPTY_TOPICS_KEY); the recorder logs a warning for each of those when it closes.

The bag is closed properly on Ctrl-C (SIGINT), SIGTERM and shutdown. A SIGKILL cannot be caught:
the bag is written in parts of `split_seconds` (steady clock), each readable once closed. A SIGKILL
thus loses at most the messages of the last `split_seconds`, plus SPLIT_CHECK_PERIOD and the time a
part takes to close (pronav_ros.bags.writer).
"""

from __future__ import annotations

import functools
import importlib
import json
import sys
import time
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

import rclpy
from rcl_interfaces.msg import ParameterEvent
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_parameter_events,
)
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.topic_endpoint_info import TopicEndpointInfo
from rclpy.utilities import try_shutdown
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from pronav_ros.bags import topics
from pronav_ros.bags.convert import string
from pronav_ros.bags.errors import BagError
from pronav_ros.bags.writer import BagWriter, serialize
from pronav_ros.node_runner import spin_until_stopped, stop_on_signals
from pronav_ros.parameters import ParameterSpec, declare_parameters

NODE_NAME = "pronav_recorder"
SPLIT_CHECK_PERIOD = 0.1
"""Seconds between checks that the open part is `split_seconds` old (steady clock)."""
SPIN_PERIOD = 0.05
"""Wall seconds between checks of the stop request (Ctrl-C, SIGTERM)."""
SUBSCRIPTION_DEPTH = 10_000
"""Queue of each raw subscription: a recorder held up (a busy CPU, a part being closed) loses
nothing for seconds at 1000 messages per second. With 100, test_reliability_faults lost 3% of a
1200 msg/s load on a loaded machine."""


DEFAULT_TOPICS = (
    "odom",
    "scan",
    "goal_pose",
    "cmd_vel",
    topics.CLOCK,
    topics.TF,
    topics.TF_STATIC,
    topics.STATE,
    topics.PLAN,
    topics.SUBGOAL,
    topics.DIAGNOSTICS,
)
"""What the recorder subscribes to by default: what EpisodeBagWriter writes, the robot's own
topics relative (a namespace applies to them); the parameters topics come on top. The
controller's diagnostics say which inputs each command answered: `pronav replay` pairs them.
/tf_static is latched: its offered QoS (transient local) is recorded, so a player offers it so."""


RECORDER_PARAMETER_SPECS: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "topics",
        ",".join(DEFAULT_TOPICS),
        "Comma-separated topics to record; relative names resolve in the recorder's namespace",
        read_only=True,
    ),
    ParameterSpec(
        "parameter_nodes",
        ",".join(topics.PARAMETER_NODES),
        "Comma-separated nodes whose parameters are stored as <node>/parameters (JSON)",
        read_only=True,
    ),
    ParameterSpec(
        "output",
        "",
        "Bag directory to create; empty = bags/<YYYYmmdd_HHMMSS> under the working directory",
        read_only=True,
    ),
    ParameterSpec(
        "split_seconds",
        5.0,
        "Length (s, steady clock) of each part of the bag: a SIGKILL loses at most the last "
        "split_seconds + 0.1 s of messages, plus those that arrive while a part closes",
        minimum=0.1,
        maximum=3600.0,
        read_only=True,
    ),
    ParameterSpec(
        "discovery_period",
        0.5,
        "Seconds between looks at the graph for publishers of topics not yet subscribed",
        minimum=0.01,
        maximum=60.0,
        read_only=True,
    ),
    ParameterSpec(
        "compress",
        True,
        "zstd-compressed MCAP chunks (read by ros2 bag and Foxglove)",
        read_only=True,
    ),
)


def _names(text: str) -> list[str]:
    return [name.strip() for name in text.split(",") if name.strip()]


def _duration(nanoseconds: int) -> QosTime:
    return QosTime(sec=nanoseconds // 1_000_000_000, nsec=nanoseconds % 1_000_000_000)


def offered_qos(info: TopicEndpointInfo) -> Qos:
    """A publisher's offered QoS (from the graph) as rosbag2 records it."""
    profile = info.qos_profile
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_duration(profile.deadline.nanoseconds),
        lifespan=_duration(profile.lifespan.nanoseconds),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_duration(profile.liveliness_lease_duration.nanoseconds),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def subscription_qos(publishers: Sequence[TopicEndpointInfo]) -> QoSProfile:
    """A QoS every publisher's offer satisfies: reliable or transient local only if all are."""
    reliable = all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers)
    latched = all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=SUBSCRIPTION_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def message_class(msgtype: str) -> Any:
    """The rclpy message class of a type name such as nav_msgs/msg/Odometry."""
    package, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def default_output(now: datetime | None = None) -> Path:
    return Path("bags") / (now or datetime.now()).strftime("%Y%m%d_%H%M%S")


class _ParameterSource:
    """The parameters of one remote node: fetched once it is up, updated from its events."""

    def __init__(self, recorder: RecorderNode, node: str) -> None:
        self.node = node
        self.topic = f"{node}{topics.PARAMETERS_SUFFIX}"
        self.values: dict[str, Any] | None = None
        self._recorder = recorder
        self._client = AsyncParameterClient(recorder, node)
        self._pending = False

    def poll(self) -> None:
        if self.values is None and not self._pending and self._client.services_are_ready():
            self._pending = True
            self._client.list_parameters(callback=self._listed)

    def _listed(self, future: Future) -> None:
        result = future.result()
        if result is None:
            self._pending = False
            return
        names = list(result.result.names)  # type: ignore[attr-defined]
        self._client.get_parameters(names, callback=lambda f: self._got(names, f))

    def _got(self, names: list[str], future: Future) -> None:
        self._pending = False
        result = future.result()
        if result is None:
            return
        values = result.values  # type: ignore[attr-defined]
        self.values = {
            name: parameter_value_to_python(value)
            for name, value in zip(names, values, strict=True)
        }
        self._recorder.store_parameters(self)

    def on_event(self, event: ParameterEvent) -> None:
        if self.values is None:
            return
        for parameter in (*event.new_parameters, *event.changed_parameters):
            self.values[parameter.name] = parameter_value_to_python(parameter.value)
        for parameter in event.deleted_parameters:
            self.values.pop(parameter.name, None)
        self._recorder.store_parameters(self)


class RecorderNode(Node):
    """Records topics raw, and node parameters as JSON, into a bag written in parts."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        values = declare_parameters(self, RECORDER_PARAMETER_SPECS)
        self._wanted = [self.resolve_topic_name(name) for name in _names(str(values["topics"]))]
        output = str(values["output"]) or str(default_output())
        self._bag = BagWriter(
            output, split_seconds=float(values["split_seconds"]), compress=bool(values["compress"])
        )
        self._bag.open()
        self._recording: dict[str, Any] = {}
        self._subscribed_at: dict[str, int] = {}
        self._received: dict[str, int] = dict.fromkeys(self._wanted, 0)
        self._sources = {
            node: _ParameterSource(self, node) for node in _names(str(values["parameter_nodes"]))
        }
        if self._sources:
            self.create_subscription(
                ParameterEvent, "/parameter_events", self._on_event, qos_profile_parameter_events
            )
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(float(values["discovery_period"]), self._discover, clock=steady)
        self.create_timer(SPLIT_CHECK_PERIOD, self._bag.split_if_due, clock=steady)
        self._started = time.monotonic()
        self.get_logger().info(
            f"recording {', '.join(self._wanted)} and the parameters of "
            f"{', '.join(self._sources) or 'no node'} to {output} "
            f"(parts of {self._bag.split_seconds:g} s)"
        )
        self._discover()

    @property
    def bag_path(self) -> Path:
        return self._bag.path

    def _discover(self) -> None:
        for topic in self._wanted:
            if topic in self._recording:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            msgtype = publishers[0].topic_type
            try:
                self._bag.add_topic(topic, msgtype, [offered_qos(p) for p in publishers])
                cls = message_class(msgtype)
            except (BagError, ImportError, AttributeError, ValueError) as error:
                self.get_logger().error(f"cannot record {topic}: {error}", once=True)
                continue
            self._recording[topic] = self.create_subscription(
                cls,
                topic,
                functools.partial(self._record, topic),
                subscription_qos(publishers),
                raw=True,
            )
            self._subscribed_at[topic] = self.get_clock().now().nanoseconds
            self._bag.set_custom_data(topics.SUBSCRIBED_KEY, json.dumps(self._subscribed_at))
            self.get_logger().info(f"recording {topic} ({msgtype})")
        for source in self._sources.values():
            source.poll()

    def _record(self, topic: str, data: bytes) -> None:
        self._bag.write(topic, self.get_clock().now().nanoseconds, data)
        self._received[topic] += 1

    def _on_event(self, event: ParameterEvent) -> None:
        source = self._sources.get(event.node)
        if source is not None:
            source.on_event(event)

    def store_parameters(self, source: _ParameterSource) -> None:
        """Write the current parameters of a node to `<node>/parameters`."""
        assert source.values is not None
        if not self._bag.has_topic(source.topic):
            self._bag.add_topic(source.topic, topics.STRING_TYPE, [topics.LATCHED_QOS])
        text = topics.parameters_json(source.node, source.values)
        self._bag.write(
            source.topic,
            self.get_clock().now().nanoseconds,
            serialize(string(text), topics.STRING_TYPE),
        )

    def close(self) -> None:
        """Close the bag (idempotent): every message received so far is in it.

        Each asked-for topic that received nothing is logged and listed in the bag's metadata."""
        if self._bag.finished:
            return
        empty = [topic for topic, count in self._received.items() if count == 0]
        if empty:
            self._bag.set_custom_data(topics.EMPTY_TOPICS_KEY, json.dumps(empty))
        for topic in empty:
            if topic in self._subscribed_at:
                since = self._subscribed_at[topic] / 1e9
                why = (
                    f"subscribed at t = {since:.3f} s; anything published before is not in the bag"
                )
            else:
                why = "no publisher appeared"
            self.get_logger().warning(f"nothing recorded on {topic}: {why}")
        self._bag.close()
        self.get_logger().info(
            f"closed {self._bag.path}: {self._bag.messages_written} messages in "
            f"{time.monotonic() - self._started:.1f} s, {self._bag.parts_closed} parts"
        )


def main(args: list[str] | None = None) -> int:
    """Entry point of `recorder`: record until Ctrl-C or SIGTERM, then close the bag and exit.

    As in the other nodes, rclpy's signal handlers are off (`pronav_ros.node_runner`): they shut
    the context down under a spinning executor, which then raises instead of returning."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals()
    try:
        node = RecorderNode()
    except (ValueError, BagError) as error:
        print(f"{NODE_NAME}: {error}", file=sys.stderr)
        try_shutdown()
        return 2
    return spin_until_stopped(node, stop, SPIN_PERIOD, last_word=node.close)


if __name__ == "__main__":
    sys.exit(main())
