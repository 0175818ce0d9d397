"""`pronav replay` refuses a bag that lacks what a replay needs, naming it, with its own status."""

from __future__ import annotations

import json
from collections.abc import Collection, Mapping
from pathlib import Path

import pytest

from pronav_ros.bags import topics
from pronav_ros.bags.errors import IncompleteBagError
from pronav_ros.bags.reader import read_bag
from pronav_ros.bags.replay import check_replayable
from pronav_ros.bags.writer import BagWriter, serialize
from pronav_ros.cli import main as pronav
from pronav_ros.cli.replay import EXIT_INCOMPLETE_BAG

REFERENCE = Path(__file__).resolve().parents[2] / "bags" / "reference" / "demo"


def copy_bag(
    destination: Path,
    *,
    drop: Collection[str] = (),
    custom_data: Mapping[str, str] | None = None,
) -> Path:
    """The reference demo bag rewritten without the topics of `drop`, with more custom data."""
    source = read_bag(REFERENCE)
    writer = BagWriter(destination, custom_data={**source.custom_data, **(custom_data or {})})
    writer.open()
    for summary in source.topics.values():
        if summary.name not in drop:
            writer.add_topic(summary.name, summary.msgtype, summary.offered_qos)
    for message in source.messages:
        if message.topic not in drop:
            writer.write(
                message.topic, message.timestamp, serialize(message.message, message.msgtype)
            )
    writer.close()
    return destination


def recorder_metadata(subscribed: Mapping[str, int]) -> dict[str, str]:
    """custom_data as the recorder writes it: when each subscription began (ns)."""
    return {topics.SUBSCRIBED_KEY: json.dumps(dict(subscribed))}


def test_the_reference_bag_rewritten_whole_still_replays(tmp_path: Path) -> None:
    assert pronav(["replay", str(copy_bag(tmp_path / "bag"))]) == 0


@pytest.mark.parametrize(
    ("topic", "words"),
    [
        (topics.GOAL, "no /goal_pose message (the goal)"),
        (topics.SCAN, "no /scan message (scans)"),
        (topics.ODOM, "no /odom message (odometry)"),
        (topics.CMD_VEL, "no /cmd_vel message (the recorded commands)"),
        (topics.CONTROLLER_PARAMETERS, "the controller's parameters"),
    ],
)
def test_a_bag_without_an_input_is_refused_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], topic: str, words: str
) -> None:
    bag = copy_bag(tmp_path / "bag", drop={topic})
    assert pronav(["replay", str(bag), "--json"]) == EXIT_INCOMPLETE_BAG
    output = capsys.readouterr()
    assert words in output.err and output.err.count("\n") == 1
    assert json.loads(output.out)["missing"] == [topic]


def test_every_missing_input_is_named_at_once(tmp_path: Path) -> None:
    bag = read_bag(copy_bag(tmp_path / "bag", drop={topics.GOAL, topics.SCAN}))
    with pytest.raises(IncompleteBagError) as refused:
        check_replayable(bag)
    assert refused.value.missing == (topics.GOAL, topics.SCAN)


def test_a_recorders_bag_without_its_goal_says_when_the_recorder_subscribed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    subscribed = recorder_metadata({topics.GOAL: 2_500_000_000})
    bag = copy_bag(tmp_path / "bag", drop={topics.GOAL}, custom_data=subscribed)
    assert pronav(["replay", str(bag)]) == EXIT_INCOMPLETE_BAG
    assert "the recorder subscribed to it at t = 2.500 s" in capsys.readouterr().err


def test_a_recorders_bag_that_never_subscribed_to_the_goal_says_so(tmp_path: Path) -> None:
    subscribed = recorder_metadata({topics.ODOM: 0})
    bag = read_bag(copy_bag(tmp_path / "bag", drop={topics.GOAL}, custom_data=subscribed))
    with pytest.raises(IncompleteBagError, match="never subscribed to it"):
        check_replayable(bag)


def test_a_recorders_bag_without_command_records_is_refused(tmp_path: Path) -> None:
    # the reference bag is a ROS-free run's: its diagnostics carry no command records, which
    # its bag order makes unneeded; a recorder's bag needs them to pair commands with inputs
    subscribed = recorder_metadata({topics.DIAGNOSTICS: 0})
    bag = read_bag(copy_bag(tmp_path / "bag", custom_data=subscribed))
    with pytest.raises(IncompleteBagError) as refused:
        check_replayable(bag)
    assert refused.value.missing == (topics.DIAGNOSTICS,)
    assert "no command records on /pronav_controller/diagnostics" in str(refused.value)
