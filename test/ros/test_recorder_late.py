"""A recorder started after the goal was sent, over real DDS: a latched goal is still recorded;
a volatile one is missing, and the recorder, the bag's metadata and `pronav replay` say so."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
from child_process import Child
from goal_sender import GOAL_X, GOAL_Y

from pronav_ros.bags import topics
from pronav_ros.bags.reader import read_bag
from pronav_ros.cli.replay import EXIT_INCOMPLETE_BAG

pytestmark = [pytest.mark.dds]

MATCH_TIME = 1.0
"""Seconds from the recorder's subscription to its stop: a latched goal arrives on matching."""
PRONAV = str(Path(sys.executable).with_name("pronav"))
SENDER = [sys.executable, str(Path(__file__).parents[1] / "helpers" / "goal_sender.py")]


def record_after_goal(bag: Path, env: dict[str, str], *, latched: bool) -> Child:
    """Send a goal, then start a recorder, stop it once it records goal_pose; its output."""
    sender = Child([*SENDER, *(["--latched"] if latched else [])], env)
    try:
        sender.wait_for(lambda line: line == "sent")
        recorder = Child(
            [
                sys.executable,
                "-m",
                "pronav_ros.recorder_node",
                "--ros-args",
                "-p",
                f"output:={bag}",
            ],
            env,
        )
        recorder.wait_for(lambda line: "recording /goal_pose" in line)
        time.sleep(MATCH_TIME)
        recorder.stop()
        recorder.wait_for(lambda line: "closed " in line)
        assert recorder.process.returncode == 0, "\n".join(recorder.drain())
        return recorder
    finally:
        sender.stop()


def test_a_recorder_started_after_a_latched_goal_still_records_it(
    tmp_path: Path, dds_env: dict[str, str]
) -> None:
    bag_path = tmp_path / "bag"
    recorder = record_after_goal(bag_path, dds_env, latched=True)
    goals = read_bag(bag_path).on(topics.GOAL)
    assert len(goals) == 1, "\n".join(recorder.drain())
    position = goals[0].message.pose.position
    assert (position.x, position.y) == (GOAL_X, GOAL_Y)
    assert not any("nothing recorded on /goal_pose" in line for line in recorder.drain())


def test_a_volatile_goal_sent_before_the_recorder_is_missing_and_said_to_be(
    tmp_path: Path, dds_env: dict[str, str]
) -> None:
    bag_path = tmp_path / "bag"
    recorder = record_after_goal(bag_path, dds_env, latched=False)
    output = "\n".join(recorder.drain())
    assert "nothing recorded on /goal_pose: subscribed at t = " in output, output
    bag = read_bag(bag_path)
    assert bag.on(topics.GOAL) == []
    assert topics.GOAL in json.loads(bag.custom_data[topics.EMPTY_TOPICS_KEY])
    assert topics.GOAL in json.loads(bag.custom_data[topics.SUBSCRIBED_KEY])
    replay = subprocess.run(
        [PRONAV, "replay", str(bag_path), "--json"],
        capture_output=True,
        text=True,
        env=dds_env,
        timeout=120,
    )
    assert replay.returncode == EXIT_INCOMPLETE_BAG, replay.stdout + replay.stderr
    assert (
        "no /goal_pose message (the goal): the recorder subscribed to it at t = " in replay.stderr
    )
    assert topics.GOAL in json.loads(replay.stdout)["missing"]
    assert "Traceback" not in replay.stderr
