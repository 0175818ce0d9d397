"""A live bag replays exactly although its recorder received topics out of cause order.

A closed-loop run of the navigator under the node's rules, its inputs given as a node takes them
(`NodeOrdered`: each scan to on_scan as it comes, just before the odometry of its instant, so
that it is placed forward from the previous odometry), is recorded in cause order; the test then
writes it again as a recorder of a live run can receive it: the goal after the first command it
answered, every other command after the next step's scan and odometry, and beside each command
the record the controller node publishes on ~/diagnostics (the stamps of the inputs it answered,
when the node received them and when it answered). With the records the replay pairs each
command with its inputs (difference 0); in bag order it cannot. A recorder whose odometry
subscription lags makes its receipt times say that scans were stale when the node found them
fresh: the records' receipts keep the replay exact.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import pytest

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.supervisor import (
    AnsweredInputs,
    ControlOutput,
    Instant,
    SupervisedController,
    SupervisorTiming,
    Trigger,
)
from pronav_core.types import Command, NavState
from pronav_ros import command_record, conversions
from pronav_ros.bags import topics
from pronav_ros.bags.episode import EpisodeBagWriter
from pronav_ros.bags.reader import Bag, BagMessage, read_bag
from pronav_ros.bags.replay import command_of, replay
from pronav_ros.bags.writer import BagWriter, serialize, typestore
from pronav_ros.diagnostics import diagnostics_values
from sim_node.episode import run_episode
from sim_node.world import world_from_dict

WORLD = {
    "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.2},
    "goal": {"x": 4.0, "y": 0.5},
    "laser": {"beams": 90, "fov": 6.28, "range_min": 0.05, "range_max": 5.0, "rate": 10.0},
    "timeout": 30.0,
    "obstacles": [{"type": "circle", "x": 2.0, "y": 0.3, "radius": 0.5}],
}
INPUTS = (topics.ODOM, topics.SCAN, topics.GOAL)


def node_ordered(config: NavigatorConfig) -> SupervisedController:
    """The navigator under the node's rules, each step's inputs given as the node's callbacks
    give them: a new goal, the new scan on its own, then the odometry, answered by a step."""
    return SupervisedController(config, SupervisorTiming(), scans_apart=True)


@pytest.fixture(scope="module")
def cause_order_bag(tmp_path_factory: pytest.TempPathFactory) -> Bag:
    path = tmp_path_factory.mktemp("pairing") / "run"
    config = NavigatorConfig()
    with EpisodeBagWriter(path, config) as writer:
        result = run_episode(
            world_from_dict(WORLD), writer.wrap(node_ordered(config)), on_step=writer.on_step
        )
    assert result.success
    return read_bag(path)


def diagnostics(time_ns: int, values: dict[str, float | str]) -> Any:
    """A rosbags DiagnosticArray as the node writes it (floats with repr)."""
    types = typestore().types
    pairs = [
        types["diagnostic_msgs/msg/KeyValue"](
            key=key, value=repr(value) if isinstance(value, float) else str(value)
        )
        for key, value in values.items()
    ]
    status = types["diagnostic_msgs/msg/DiagnosticStatus"](
        level=0, name="navigation", message="", hardware_id="", values=pairs
    )
    sec, nanosec = divmod(time_ns, 1_000_000_000)
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=""
    )
    return types[topics.DIAGNOSTICS_TYPE](header=header, status=[status])


def stamp(message: BagMessage) -> float:
    return conversions.stamp_to_seconds(message.message.header.stamp)


def untaken_odometry(before: BagMessage, after: BagMessage) -> tuple[int, str, Any]:
    """An odometry message between two, 5 cm off the path, that the node never took."""
    message = copy.deepcopy(after.message)
    middle_ns = (before.timestamp + after.timestamp) // 2
    seconds = (stamp(before) + stamp(after)) / 2.0
    message.header.stamp.sec = math.floor(seconds)
    message.header.stamp.nanosec = round((seconds - math.floor(seconds)) * 1e9)
    message.pose.pose.position.y += 0.05
    return (middle_ns, topics.ODOM, message)


def received_out_of_order(
    bag: Bag,
    path: Path,
    with_records: bool,
    odometry_lag: float = 0.0,
    stale_after: float | None = None,
    untaken_every: int = 0,
) -> Bag:
    """`bag` written again as a live recorder can receive it (see the module doc); with
    `odometry_lag` (s) the recorder receives odometry that much later than the node did, with
    `stale_after` (s) the run had that odom_timeout and scan_timeout. With `untaken_every` K,
    before every K-th odometry the recorder also has one the node never took (its queue full),
    half a step earlier and 5 cm off; the records count only what the node took."""
    latest: dict[str, float] = {}
    receipts: dict[str, Instant] = {}
    taken = {"odometry": 0, "scan": 0, "goal": 0}
    names = {topics.ODOM: "odometry", topics.SCAN: "scan", topics.GOAL: "goal"}
    previous_odometry: BagMessage | None = None
    steps: list[list[tuple[int, str, Any]]] = [[]]
    sequence = 0
    # the navigator's values the ROS-free run recorded after each command: the node publishes
    # them in the one diagnostics message that also carries the command's record
    navigator_values = [
        diagnostics_values(message.message) for message in bag.on(topics.DIAGNOSTICS)
    ]
    for message in bag.messages:
        if message.topic == topics.DIAGNOSTICS:
            continue
        entry = (message.timestamp, message.topic, message.message)
        if message.topic in INPUTS:
            latest[message.topic] = stamp(message)
            receipts[message.topic] = Instant.on_one_clock(message.time)
            taken[names[message.topic]] += 1
        if message.topic == topics.ODOM and untaken_every:
            if previous_odometry is not None and taken["odometry"] % untaken_every == 0:
                steps[-1].append(untaken_odometry(previous_odometry, message))
            previous_odometry = message
        if message.topic == topics.ODOM:
            entry = (message.timestamp + round(odometry_lag * 1e9), message.topic, message.message)
        if message.topic == topics.CONTROLLER_PARAMETERS and stale_after is not None:
            parameters = {
                **topics.parse_parameters_json(message.message.data),
                "odom_timeout": stale_after,
                "scan_timeout": stale_after,
            }
            text = topics.parameters_json(topics.CONTROLLER_NODE, parameters)
            entry = (
                message.timestamp,
                message.topic,
                typestore().types["std_msgs/msg/String"](data=text),
            )
        if message.topic == topics.CMD_VEL:
            sequence += 1
            steps[-1].append(entry)
            answered = AnsweredInputs(
                latest.get(topics.ODOM),
                latest.get(topics.SCAN),
                latest.get(topics.GOAL),
                receipts.get(topics.ODOM),
                receipts.get(topics.SCAN),
                receipts.get(topics.GOAL),
            )
            output = ControlOutput(
                command_of(message),
                NavState.TRACKING,
                NavState.TRACKING,
                "",
                Trigger.ODOMETRY,
                receipts[topics.ODOM],
                answered,
            )
            values: dict[str, float | str] = {
                **navigator_values[sequence - 1],
                **command_record.record_values(sequence, output, taken),
            }
            if with_records:
                steps[-1].append(
                    (message.timestamp, topics.DIAGNOSTICS, diagnostics(message.timestamp, values))
                )
            steps.append([])
        else:
            steps[-1].append(entry)
    order: list[tuple[int, str, Any]] = []
    held: list[tuple[int, str, Any]] = []
    goal_held: list[tuple[int, str, Any]] = []
    for index, step in enumerate(steps):
        for time_ns, topic, message in step:
            if topic == topics.GOAL and index == 0:
                goal_held.append((time_ns, topic, message))
            elif topic in (topics.CMD_VEL, topics.DIAGNOSTICS) and index % 2 == 1:
                held.append((time_ns, topic, message))
            else:
                if topic == topics.CMD_VEL:
                    order.extend((time_ns, t, m) for _, t, m in held)  # the next step's time
                    held = []
                order.append((time_ns, topic, message))
                if topic == topics.CMD_VEL and goal_held:
                    order.extend(goal_held)
                    goal_held = []
    order.extend(held)
    writer = BagWriter(path)
    writer.open()
    for summary in bag.topics.values():
        if summary.name != topics.DIAGNOSTICS or with_records:
            writer.add_topic(summary.name, summary.msgtype, list(summary.offered_qos))
    types = {summary.name: summary.msgtype for summary in bag.topics.values()}
    types[topics.DIAGNOSTICS] = topics.DIAGNOSTICS_TYPE
    for time_ns, topic, message in order:
        writer.write(topic, time_ns, serialize(message, types[topic]))
    writer.close()
    return read_bag(path)


def test_commands_paired_with_the_inputs_they_answered_replay_exactly_out_of_order(
    cause_order_bag: Bag, tmp_path: Path
) -> None:
    jumbled = received_out_of_order(cause_order_bag, tmp_path / "live", with_records=True)
    commands = len(jumbled.on(topics.CMD_VEL))
    received = [
        message.topic for message in jumbled.messages if message.topic != topics.DIAGNOSTICS
    ]
    assert commands > 50 and received != [message.topic for message in cause_order_bag.messages]
    outcome = replay(jumbled)
    assert outcome.paired_commands == commands
    assert outcome.comparison.max_difference == 0.0, outcome.comparison.diff_table()
    assert outcome.navigator_steps == commands


def test_without_the_records_the_same_bag_replays_in_bag_order_and_differs(
    cause_order_bag: Bag, tmp_path: Path
) -> None:
    jumbled = received_out_of_order(cause_order_bag, tmp_path / "live", with_records=False)
    outcome = replay(jumbled)
    assert outcome.paired_commands == 0
    assert outcome.comparison.max_difference > 1e-3
    assert len(outcome.comparison.mismatches) > len(outcome.comparison.steps) // 4


def test_receipts_in_the_records_keep_a_replay_exact_when_the_recorder_received_late(
    cause_order_bag: Bag, tmp_path: Path
) -> None:
    lag, timeout = 0.6, 0.5
    late = received_out_of_order(
        cause_order_bag, tmp_path / "late", with_records=True, odometry_lag=lag, stale_after=timeout
    )
    assert late.parameters(topics.CONTROLLER_NODE)["scan_timeout"] == timeout
    # at the recorder's receipt times, a scan is older than scan_timeout when its odometry
    # comes: a replay at those times would stop the robot the node drove
    odometry = [message.time for message in late.on(topics.ODOM)]
    scans = [message.time for message in late.on(topics.SCAN)]
    assert odometry[-1] - max(time for time in scans if time <= odometry[-1]) > timeout
    outcome = replay(late)
    assert outcome.paired_commands == len(late.on(topics.CMD_VEL))
    assert outcome.comparison.max_difference == 0.0, outcome.comparison.diff_table()
    states = {step.state for step in outcome.comparison.steps}
    assert "TRACKING" in states and "STALE" not in states


def test_inputs_the_node_never_took_are_not_fed_by_its_counts(
    cause_order_bag: Bag, tmp_path: Path
) -> None:
    # a node behind its inputs loses the oldest messages of a full queue; the recorder has them
    dropped = received_out_of_order(
        cause_order_bag, tmp_path / "dropped", with_records=True, untaken_every=4
    )
    extra = len(dropped.on(topics.ODOM)) - len(cause_order_bag.on(topics.ODOM))
    assert extra > 10
    outcome = replay(dropped)
    assert outcome.untaken_inputs == extra
    assert outcome.comparison.max_difference == 0.0, outcome.comparison.diff_table()
    assert outcome.navigator_steps == len(dropped.on(topics.CMD_VEL))


def test_without_counts_the_inputs_the_node_never_took_change_the_replay(
    cause_order_bag: Bag, tmp_path: Path
) -> None:
    dropped = received_out_of_order(
        cause_order_bag, tmp_path / "dropped", with_records=True, untaken_every=4
    )
    path = tmp_path / "uncounted"
    writer = BagWriter(path)
    writer.open()
    for summary in dropped.topics.values():
        writer.add_topic(summary.name, summary.msgtype, list(summary.offered_qos))
    for message in dropped.messages:
        body = message.message
        if message.topic == topics.DIAGNOSTICS:
            values = {
                key: value
                for key, value in diagnostics_values(body).items()
                if key not in command_record.RECEIVED_COUNT_KEYS.values()
            }
            body = diagnostics(message.timestamp, values)
        writer.write(message.topic, message.timestamp, serialize(body, message.msgtype))
    writer.close()
    outcome = replay(read_bag(path))
    assert outcome.untaken_inputs == 0
    assert outcome.comparison.max_difference > 0.0


def test_a_command_record_reads_back_as_written() -> None:
    output = ControlOutput(
        Command(0.25, -1.0 / 3.0),
        NavState.STALE,
        NavState.TRACKING,
        "scan old",
        Trigger.WATCHDOG,
        Instant(12.75, 1012.5 + 1e-9),
        AnsweredInputs(
            12.05, 11.95, None, Instant(12.06, 1011.8125), Instant(0.1 + 0.2, 1011.7), None
        ),
    )
    values = command_record.record_values(7, output, {"odometry": 40, "scan": 21, "goal": 1})
    written = {
        key: repr(value) if isinstance(value, float) else value for key, value in values.items()
    }
    published = {"state": "STALE", **written}
    record = command_record.parse_record(published)
    assert record == command_record.CommandRecord(
        7,
        Trigger.WATCHDOG,
        output.command,
        "STALE",
        output.time,
        output.answered,
        published,
        {"odometry": 40, "scan": 21, "goal": 1},
    )
    assert command_record.parse_record({"state": "IDLE", "odometry_age": "0.1"}) is None
    with pytest.raises(conversions.ConversionError, match="command_v"):
        command_record.parse_record({**written, "state": "STALE", "command_v": "fast"})
    with pytest.raises(conversions.ConversionError, match="scan_received"):
        command_record.parse_record({**written, "state": "STALE", "scan_received": "12.0"})
    assert math.isfinite(float(written["odometry_stamp"]))
