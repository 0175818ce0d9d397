"""The command-record protocol: what the controller publishes with each command, so that a bag
replays in cause order.

With every command the node adds to its `~/diagnostics` values (`record_values`): the command's
number, its trigger and value, and when it answered. Also the header stamps and receipts of the
odometry, scan and goal it answered, and how many messages of each it has taken. `pronav replay`
reads them back (`command_record`) and feeds each recorded command exactly those inputs at those
instants. Floats are written exactly (`pronav_ros.diagnostics` uses repr).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from pronav_core.navigation.supervisor import AnsweredInputs, ControlOutput, Instant, Trigger
from pronav_core.types import Command
from pronav_ros.conversions import ConversionError

COMMAND_SEQUENCE = "command_sequence"
"""Diagnostics key of a command's number: 1 for the node's first command, then one more each."""
ANSWERED_STAMP_KEYS = {"odometry": "odometry_stamp", "scan": "scan_stamp", "goal": "goal_stamp"}
"""Diagnostics keys of the header stamps (s) of the inputs a command answered."""
RECEIVED_KEYS = {"odometry": "odometry_received", "scan": "scan_received", "goal": "goal_received"}
"""Diagnostics keys of when the node received the inputs a command answered (instant_text)."""
RECEIVED_COUNT_KEYS = {"odometry": "odometry_count", "scan": "scan_count", "goal": "goal_count"}
"""Diagnostics keys of how many messages of each input the node had taken by the command. A
node that falls behind drops the oldest messages of a full queue, which a recorder still has:
a replay feeds only as many as the node took."""
COMMAND_TIME = "command_time"
"""Diagnostics key of when the node answered (instant_text): with the receipts, what decided
the inputs' ages, which a recorder's own receipt times do not tell (it may lag, or batch)."""


@dataclass(frozen=True)
class CommandRecord:
    """What the diagnostics published with a command say about it: its number, its trigger,
    its value, the state, when it was given, the inputs it answered (header stamps and
    receipts), and all the values published with it."""

    sequence: int
    trigger: Trigger
    command: Command
    state: str
    time: Instant
    answered: AnsweredInputs
    values: Mapping[str, str]
    """Every value published with the command (the navigator's diagnostics among them)."""
    taken: Mapping[str, int] | None = None
    """How many messages of each input ("odometry", "scan", "goal") the node had taken."""


def record_values(
    sequence: int, output: ControlOutput, taken: Mapping[str, int] | None = None
) -> dict[str, float | str]:
    """The diagnostics values of a published command (see CommandRecord).

    A replay pairs each recorded cmd_vel with the inputs it answered by them, whatever order a
    recorder received the topics in. `taken`: the node's count of each input's messages.
    Floats are written exactly (diagnostics.value_text uses repr)."""
    values: dict[str, float | str] = {
        COMMAND_SEQUENCE: str(sequence),
        "command_trigger": output.trigger.value,
        "command_v": float(output.command.v),
        "command_w": float(output.command.w),
        COMMAND_TIME: instant_text(output.time),
    }
    for name, key in ANSWERED_STAMP_KEYS.items():
        stamp = getattr(output.answered, name)
        if stamp is not None:
            values[key] = float(stamp)
            values[RECEIVED_KEYS[name]] = instant_text(getattr(output.answered, f"{name}_received"))
    for name, count in (taken or {}).items():
        values[RECEIVED_COUNT_KEYS[name]] = str(count)
    return values


def instant_text(instant: Instant) -> str:
    """An Instant as diagnostics text, exactly: "NODE STEADY"."""
    return f"{instant.node!r} {instant.steady!r}"


def instant_of_text(text: str) -> Instant:
    """The Instant of instant_text (ValueError when the text is not two numbers)."""
    node, steady = text.split()
    return Instant(float(node), float(steady))


def parse_record(values: Mapping[str, str]) -> CommandRecord | None:
    """The CommandRecord in diagnostics values; None when they were not published with a command.

    Raises ConversionError when a record is there but broken."""
    if COMMAND_SEQUENCE not in values:
        return None
    key = COMMAND_SEQUENCE
    try:
        sequence = int(values[key])
        key = "command_trigger"
        trigger = Trigger(values[key])
        key = "command_v"
        command = Command(float(values[key]), float(values["command_w"]))
        key = "state"
        state = values[key]
        key = COMMAND_TIME
        time = instant_of_text(values[key])
        stamps: dict[str, float | None] = {}
        receipts: dict[str, Instant | None] = {}
        for name, stamp_key in ANSWERED_STAMP_KEYS.items():
            key = stamp_key
            stamps[name] = float(values[key]) if key in values else None
            key = RECEIVED_KEYS[name]
            receipts[key] = None if stamps[name] is None else instant_of_text(values[key])
        taken: dict[str, int] | None = None
        if all(key in values for key in RECEIVED_COUNT_KEYS.values()):
            taken = {}
            for name, count_key in RECEIVED_COUNT_KEYS.items():
                key = count_key
                taken[name] = int(values[key])
    except (KeyError, ValueError) as error:
        raise ConversionError(
            key, values.get(key), f"not a command record: {error!r}", cause="broken command record"
        ) from None
    answered = AnsweredInputs(
        stamps["odometry"],
        stamps["scan"],
        stamps["goal"],
        receipts["odometry_received"],
        receipts["scan_received"],
        receipts["goal_received"],
    )
    return CommandRecord(sequence, trigger, command, state, time, answered, dict(values), taken)
