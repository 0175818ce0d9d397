"""Bags without DDS: split writing, complete reading, damage detected, exact replay, tools."""

from __future__ import annotations

import dataclasses
import importlib.metadata
import json
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import Navigator
from pronav_core.types import Observation, StepResult
from pronav_ros.bags import topics
from pronav_ros.bags.episode import EpisodeBagWriter
from pronav_ros.bags.errors import BagError
from pronav_ros.bags.reader import read_bag
from pronav_ros.bags.replay import DEFAULT_TOLERANCE, replay
from pronav_ros.bags.writer import BagWriter, serialize, typestore
from pronav_ros.cli import main as pronav
from sim_node.episode import run_episode
from sim_node.world import world_from_dict

REPO = Path(__file__).resolve().parents[2]
REFERENCE_BAGS = sorted(REPO.glob("bags/reference/*/"))
LAST_BITS = ("numpy", "scipy", "numba", "llvmlite")
"""The libraries whose rounding the navigator's last bits depend on."""


def pinned_environment() -> bool:
    """Whether LAST_BITS are installed at requirements.txt's versions, the reference bags'."""
    pins = dict(
        line.split("==")
        for line in (REPO / "requirements.txt").read_text().splitlines()
        if "==" in line and not line.startswith("#")
    )
    return all(importlib.metadata.version(name) == pins[name] for name in LAST_BITS)


WORLD = {
    "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.2},
    "goal": {"x": 6.0, "y": 0.5},
    "laser": {"beams": 90, "fov": 6.28, "range_min": 0.05, "range_max": 5.0, "rate": 10.0},
    "timeout": 40.0,
    "obstacles": [{"type": "circle", "x": 3.0, "y": 0.3, "radius": 0.6}],
}


class FakeClock:
    """The writer's steady clock, advanced by hand."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def write_chatter(path: Path, count: int, *, close: bool = True, compress: bool = True) -> None:
    """`count` std_msgs/String messages "0", "1", ... 0.1 s apart, in parts of 1 s."""
    clock = FakeClock()
    writer = BagWriter(path, split_seconds=1.0, clock=clock, compress=compress)
    writer.open()
    writer.add_topic("/chatter", topics.STRING_TYPE, [topics.LATCHED_QOS])
    string = typestore().types[topics.STRING_TYPE]
    for index in range(count):
        clock.now = 0.1 * index
        writer.write(
            "/chatter", index * 100_000_000, serialize(string(data=str(index)), topics.STRING_TYPE)
        )
    if close:
        writer.close()


def test_the_bag_tools_and_their_commands_never_import_rclpy() -> None:
    modules = [
        "pronav_ros.bags." + name
        for name in (
            "convert",
            "episode",
            "errors",
            "reader",
            "replay",
            "run_data",
            "topics",
            "writer",
        )
    ]
    modules += ["pronav_ros.cli.replay", "pronav_ros.cli.plot", "pronav_ros.cli.bag_info"]
    code = (
        "import importlib, sys\n"
        f"for name in {modules!r}: importlib.import_module(name)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy'))"
    )
    output = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert output.strip() == "[]"


def test_a_split_bag_is_one_rosbag2_bag_that_anyreader_reads_whole(tmp_path: Path) -> None:
    write_chatter(tmp_path / "bag", 45)
    files = sorted(path.name for path in (tmp_path / "bag").glob("*.mcap"))
    assert files == [f"bag_{index}.mcap" for index in range(5)]
    with AnyReader([tmp_path / "bag"]) as reader:
        texts = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()]
        assert reader.message_count == 45
        qos = reader.topics["/chatter"].connections[0].ext.offered_qos_profiles
    assert texts == [str(index) for index in range(45)]
    assert qos == [topics.LATCHED_QOS]


def test_a_killed_writer_leaves_its_closed_parts_readable(tmp_path: Path) -> None:
    write_chatter(tmp_path / "bag", 25, close=False)  # as after SIGKILL: part 2 never closed
    bag = read_bag(tmp_path / "bag")
    assert [m.message.data for m in bag.messages] == [str(index) for index in range(20)]
    assert [path.name for path in bag.unfinished_parts] == ["bag_2"]


def test_a_truncated_bag_is_a_clear_error_and_exit_status_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    write_chatter(tmp_path / "bag", 25)
    damaged = tmp_path / "bag" / "bag_1.mcap"
    damaged.write_bytes(damaged.read_bytes()[:-40])
    with pytest.raises(BagError, match="truncated or corrupt"):
        read_bag(tmp_path / "bag")
    for command in ("replay", "bag-info", "plot"):
        extra = ["--out", str(tmp_path / "x.png")] if command == "plot" else []
        assert pronav([command, str(tmp_path / "bag"), *extra]) == 2
        assert "truncated or corrupt" in capsys.readouterr().err


def test_a_bag_damaged_in_the_middle_never_reads_back_silently_short(tmp_path: Path) -> None:
    write_chatter(tmp_path / "bag", 10, compress=False)
    storage = tmp_path / "bag" / "bag_0.mcap"
    data = bytearray(storage.read_bytes())
    payload = data.index(b"\x02\x00\x00\x005\x00")  # CDR string "5": length 2, "5\0"
    data[payload - 4 - 31] = 0x80  # that message's record opcode: an unknown record, skipped
    storage.write_bytes(bytes(data))
    with AnyReader([tmp_path / "bag"]) as reader:
        assert sum(1 for _ in reader.messages()) == 9  # rosbags alone: one short, no error
    with pytest.raises(BagError, match="read 9 of the 10 messages"):
        read_bag(tmp_path / "bag")


@pytest.fixture(scope="module")
def episode_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A ROS-free run recorded by EpisodeBagWriter, its controller wrapped (exact replay)."""
    path = tmp_path_factory.mktemp("episode") / "run"
    config = NavigatorConfig()
    with EpisodeBagWriter(path, config, world_file="worlds/none.yaml") as writer:
        result = run_episode(
            world_from_dict(WORLD), writer.wrap(Navigator(config)), on_step=writer.on_step
        )
        writer.set_outcome({"success": result.success, "time": result.time})
    assert result.success
    return path


def test_a_ros_free_run_replays_bit_for_bit_through_the_core(episode_bag: Path) -> None:
    outcome = replay(read_bag(episode_bag))
    assert outcome.navigator_steps == len(outcome.comparison.steps) > 100
    assert outcome.comparison.max_difference == 0.0
    assert outcome.defaulted_parameters == ()


def test_replay_fails_with_a_diff_when_the_controller_behaves_otherwise(episode_bag: Path) -> None:
    def changed(config: NavigatorConfig) -> Navigator:
        return Navigator(dataclasses.replace(config, linear_speed=0.8 * config.linear_speed))

    comparison = replay(read_bag(episode_bag), make_controller=changed).comparison
    assert not comparison.passed
    assert comparison.max_difference > 1e-3
    assert comparison.value_mismatches  # the navigator's values recorded with the commands
    table = comparison.diff_table(limit=3).splitlines()
    assert table[0].split()[:3] == ["time", "(s)", "v"]
    assert table[4].startswith("... and") and table[4].endswith("more")
    assert table[5].split()[:3] == ["time", "(s)", "value"]
    assert len(table) == 10 and table[-1].endswith("more values")


class _OneCountOtherwise(Navigator):
    """A navigator whose count of feasible paths is one less at its 20th step, the command
    untouched: what a near tie decided the other way on another library version looks like."""

    steps = 0

    def step(self, observation: Observation) -> StepResult:
        result = super().step(observation)
        self.steps += 1
        if self.steps != 20:
            return result
        feasible = float(result.diagnostics["feasible"])
        return dataclasses.replace(
            result, diagnostics={**result.diagnostics, "feasible": feasible - 1.0}
        )


@pytest.fixture(scope="module")
def near_tie_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The run of episode_bag recorded with _OneCountOtherwise: as if on another version."""
    path = tmp_path_factory.mktemp("near_tie") / "run"
    config = NavigatorConfig()
    with EpisodeBagWriter(path, config, world_file="worlds/none.yaml") as writer:
        run_episode(
            world_from_dict(WORLD),
            writer.wrap(_OneCountOtherwise(config)),
            on_step=writer.on_step,
        )
    return path


def test_a_value_decided_otherwise_where_the_command_agrees_is_a_near_tie_not_a_failure(
    near_tie_bag: Path,
) -> None:
    bag = read_bag(near_tie_bag)
    comparison = replay(bag).comparison
    assert comparison.passed
    [tie] = comparison.near_ties
    assert tie.key == "feasible" and float(tie.replayed) == float(tie.recorded) + 1.0
    assert comparison.near_tie_margin == 0.0  # the commands agree exactly there
    assert comparison.as_dict()["near_ties"] == 1
    strict = replay(bag, strict=True).comparison
    assert not strict.passed and strict.value_mismatches == (tie,)


def test_replay_exact_fails_on_a_value_the_default_reports_as_a_near_tie(
    near_tie_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert pronav(["replay", str(near_tie_bag)]) == 0
    assert "near ties: 1 values at 1 commands" in capsys.readouterr().out
    assert pronav(["replay", str(near_tie_bag), "--exact"]) == 1


def test_bag_info_names_topics_counts_and_outcome(
    episode_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert pronav(["bag-info", str(episode_bag), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    counts = {topic["name"]: (topic["type"], topic["count"]) for topic in info["topics"]}
    assert counts[topics.ODOM][0] == topics.ODOMETRY_TYPE
    assert counts[topics.ODOM][1] == counts[topics.CMD_VEL][1] == counts[topics.CLOCK][1]
    assert counts[topics.CONTROLLER_PARAMETERS] == (topics.STRING_TYPE, 1)
    assert info["outcome"].startswith("success")
    assert info["world_file"] == "worlds/none.yaml"


def test_plot_writes_a_png(episode_bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "run.png"
    assert pronav(["plot", str(episode_bag), "--out", str(out), "--times", "1.0", "4.0"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_there_are_reference_bags() -> None:
    assert len(REFERENCE_BAGS) >= 2, "run `make bags`"


@pytest.mark.parametrize("bag", REFERENCE_BAGS, ids=[path.name for path in REFERENCE_BAGS])
def test_reference_bag_replays_within_tolerance_through_the_core(
    bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Exactly with the libraries the bags were made with; elsewhere (`make test-os`) within
    tolerance, the near ties printed."""
    exact = pinned_environment()
    status = pronav(["replay", str(bag), "--json", *(["--exact"] if exact else [])])
    result = json.loads(capsys.readouterr().out)
    print(f"{bag.name}: exact {exact}, near ties {result['near_ties']}")
    assert status == 0, f"{bag.name}: the controller changed; if intended, run `make bags`"
    assert result["max_difference"] <= (0.0 if exact else DEFAULT_TOLERANCE)
    assert result["navigator_steps"] > 100
