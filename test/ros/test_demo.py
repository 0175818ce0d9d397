"""`pronav demo` as `make demo` runs it: three node processes, a summary, a PNG and a bag.

The demo reserves its own ROS_DOMAIN_ID from the same lock pool as the dds_domain fixture.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

ROOT = Path(__file__).resolve().parents[2]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def summary_field(output: str, name: str) -> str:
    line = next(line for line in output.splitlines() if line.strip().startswith(name))
    return line.strip()[len(name) :].strip()


def assert_progress_before_the_summary(output: str, goal_sent: str) -> None:
    """The demo tells each phase as it comes: nodes starting, up and the goal sent, the goal's
    end and the nodes stopping, the figure drawn; then the summary."""
    lines = [line for line in output.splitlines() if line.startswith("pronav demo: ")]
    phases = ("starting ", f"; {goal_sent}", " s; stopping the nodes", "nodes stopped; drawing")
    assert len(lines) == len(phases) + 1, output
    for line, phase in zip(lines, phases, strict=False):
        assert phase in line, output
    assert "nodes up in " in lines[1], output


@pytest.mark.dds
@pytest.mark.slow
def test_demo_reaches_the_goal_and_leaves_a_summary_a_figure_and_a_bag(tmp_path: Path) -> None:
    pronav = Path(sys.executable).parent / "pronav"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    finished = subprocess.run(
        [str(pronav), "demo", "worlds/demo.yaml", "--output", str(tmp_path)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=240,
    )
    output = finished.stdout
    assert finished.returncode == 0, output + finished.stderr
    assert_progress_before_the_summary(output, "goal (18, 0) sent")
    assert summary_field(output, "result") == "REACHED"
    assert summary_field(output, "collisions") == "none"
    assert float(summary_field(output, "path length").split()[0]) > 18.0  # start to goal: 18 m
    assert float(summary_field(output, "min clearance").split()[0]) > 0.0

    figure = Path(summary_field(output, "figure"))
    assert figure.read_bytes()[:8] == PNG_MAGIC

    bag = Path(summary_field(output, "bag"))
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([bag], default_typestore=typestore) as reader:
        counts = {connection.topic: connection.msgcount for connection in reader.connections}
        states: list[str] = [
            reader.deserialize(raw, connection.msgtype).data  # type: ignore[attr-defined]
            for connection, _, raw in reader.messages()
            if connection.topic == "/pronav_controller/state"
        ]
        commands: list[Any] = [
            reader.deserialize(raw, connection.msgtype)
            for connection, _, raw in reader.messages()
            if connection.topic == "/cmd_vel"
        ]
    assert counts["/odom"] > 100 and counts["/scan"] > 100 and counts["/goal_pose"] == 1
    assert states[-1] == "REACHED"
    assert (commands[-1].linear.x, commands[-1].angular.z) == (0.0, 0.0)
    assert max(command.linear.x for command in commands) > 0.5

    # each command paired with the inputs it answered: the live bag replays exactly
    replayed = subprocess.run(
        [str(pronav), "replay", str(bag), "--json"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert replayed.returncode == 0, replayed.stdout + replayed.stderr
    assert json.loads(replayed.stdout)["paired_commands"] > 100


def refused_demo(world_text: str, folder: Path) -> str:
    """`pronav demo` of a world it cannot run: exit status 2; what it printed."""
    world = folder / "world.yaml"
    world.write_text(world_text)
    finished = subprocess.run(
        [str(Path(sys.executable).parent / "pronav"), "demo", str(world), "--output", str(folder)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert finished.returncode == 2, finished.stdout + finished.stderr
    assert "Traceback" not in finished.stderr and len(finished.stderr.splitlines()) == 1
    return finished.stderr


def test_demo_with_a_world_without_goal_says_so(tmp_path: Path) -> None:
    output = refused_demo("robot: {x: 0.0, y: 0.0, yaw: 0.0}\n", tmp_path)
    assert "the world has no goal to send" in output


@pytest.mark.dds
@pytest.mark.slow
def test_demo_of_two_robots_runs_a_controller_each_and_both_reach_their_goals(
    tmp_path: Path,
) -> None:
    """worlds/two_robots.yaml: their straight paths cross; a namespaced controller per robot."""
    pronav = Path(sys.executable).parent / "pronav"
    finished = subprocess.run(
        [str(pronav), "demo", "worlds/two_robots.yaml", "--output", str(tmp_path)],
        cwd=ROOT,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
        capture_output=True,
        text=True,
        timeout=240,
    )
    output = finished.stdout
    assert finished.returncode == 0, output + finished.stderr
    assert_progress_before_the_summary(output, "2 goals sent")
    for robot in ("r1", "r2"):
        line = summary_field(output, robot)
        assert line.startswith("REACHED") and line.endswith("no collision"), line
        assert float(line.split("path ")[1].split(" m")[0]) > 11.0  # start to goal: 11.7 m
    assert Path(summary_field(output, "figure")).read_bytes()[:8] == PNG_MAGIC
    assert len(list(tmp_path.glob("*/logs/*_controller.log"))) == 2


OVERTAKEN_FLEET = """\
# r1 is overtaken from behind, again and again, by a circle of 1.5 m at 4 m/s (no robot outruns
# or dodges it: a contact not at fault) whenever the goals are sent; r2 drives far away, untouched.
robots:
  - {name: r1, x: 0.0, y: 0.0, yaw: 0.0, goal: {x: 8.0, y: 0.0}}
  - {name: r2, x: 0.0, y: 30.0, yaw: 0.0, goal: {x: 4.0, y: 30.0}}
timeout: 30.0
obstacles:
  - {type: circle, radius: 1.5, keyframes: [[0, -5.0, 0.0], [4, 11.0, 0.0]], loop: true}
"""


@pytest.mark.dds
@pytest.mark.slow
def test_a_fleet_robot_that_touched_anything_is_a_collision_and_the_demo_fails_naming_it(
    tmp_path: Path,
) -> None:
    world = tmp_path / "overtaken.yaml"
    world.write_text(OVERTAKEN_FLEET)
    pronav = str(Path(sys.executable).parent / "pronav")
    finished = subprocess.run(
        [pronav, "demo", str(world), "--output", str(tmp_path)],
        cwd=ROOT,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
        capture_output=True,
        text=True,
        timeout=240,
    )
    output = finished.stdout
    assert finished.returncode == 1, output + finished.stderr
    assert summary_field(output, "r1").startswith("COLLISION"), output
    assert summary_field(output, "r2").startswith("REACHED"), output
    assert summary_field(output, "collisions") == "r1 touched"
    assert finished.stderr.strip().splitlines()[-1] == "pronav demo: collision: r1"


def test_demo_of_robots_one_without_a_goal_says_which(tmp_path: Path) -> None:
    output = refused_demo(
        "robots:\n"
        "  - {name: r1, x: 0.0, y: 0.0, yaw: 0.0, goal: {x: 3.0, y: 0.0}}\n"
        "  - {name: r2, x: 0.0, y: 2.0, yaw: 0.0}\n",
        tmp_path,
    )
    assert "robots without a goal: r2" in output
