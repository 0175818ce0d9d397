"""`pronav run` and `pronav bench` with moving obstacles and several robots: the new suites,
the per-robot JSON, the at-fault split and the per-group tables."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from pronav_bench import barn, docs, dynabarn, report
from pronav_bench.runner import RunRecord, run_bench
from pronav_bench.suites import (
    FLEET_SIZES,
    REAL_DYNAMICS,
    barn_real_suite,
    corridor_world,
    dynabarn_suite,
    fleet_suite,
    load_suite,
    swap_world,
)
from pronav_ros.cli import main

ROBOT_KEYS = {"name", "success", "collision", "robot_collision", "time", "path_length"}


def write(path: Path, world: dict[str, object]) -> Path:
    path.write_text(yaml.safe_dump(world))
    return path


def test_run_json_reports_every_robot_and_the_fault_of_a_collision(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    world = write(
        tmp_path / "two.yaml",
        {
            "robots": [
                {"name": "left", "x": 0.0, "y": 0.0, "goal": {"x": 3.0, "y": 0.0}},
                {"name": "idle", "x": 0.0, "y": 3.0},
                {"name": "right", "x": 0.0, "y": -2.0, "goal": {"x": 3.0, "y": -2.0}},
            ],
            "timeout": 20.0,
        },
    )
    status = main(["run", str(world), "--controller", "pure-pursuit", "--json"])
    document = json.loads(capsys.readouterr().out)
    assert status == 0
    assert [robot["name"] for robot in document["robots"]] == ["left", "right"]
    assert all(set(robot) >= ROBOT_KEYS | {"min_clearance"} for robot in document["robots"])
    assert all(robot["success"] for robot in document["robots"])
    assert document["collision_at_fault"] is False


def test_a_robot_hit_while_waiting_is_a_collision_not_at_fault(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # pure pursuit stops before an obstacle ahead and waits: a circle comes from behind
    world = write(
        tmp_path / "hit.yaml",
        {
            "goal": {"x": 6.0, "y": 0.0},
            "obstacles": [
                {"type": "circle", "x": 1.5, "y": 0.0, "radius": 0.3},
                {"type": "circle", "x": -6.0, "y": 0.0, "radius": 0.4, "velocity": [0.5, 0.0]},
            ],
            "timeout": 30.0,
        },
    )
    assert main(["run", str(world), "--controller", "pure-pursuit", "--json"]) == 1
    document = json.loads(capsys.readouterr().out)
    assert document["collision"] is True and document["collision_at_fault"] is False
    assert document["collision_with"].startswith("moving circle 0")
    [robot] = document["robots"]
    assert robot["collision"] and not robot["robot_collision"]


def test_dynabarn_suite_has_its_levels_task_and_moving_cylinders() -> None:
    cases = dynabarn_suite()
    assert [case.name for case in cases[:2]] == ["dynabarn_00", "dynabarn_01"]
    assert len(cases) == 60 and cases[-1].name == "dynabarn_59"
    assert [sum(case.group == level for case in cases) for level in dynabarn.LEVELS] == [20] * 3
    data = json.loads((dynabarn.data_dir() / "dynabarn.json").read_text())
    for case, entry in zip(cases, data["worlds"], strict=True):
        assert len(case.world.moving_circles) == len(entry["obstacles"])
    world = cases[0].world
    assert case.optimal_time == 10.0 and len(world.polygons) == 3
    first = data["worlds"][0]["obstacles"][0]
    track = world.moving_circles[0].track
    assert track.end == "loop" and world.moving_circles[0].radius == 0.5
    assert track.at(first["keyframes"][1][0]) == pytest.approx(tuple(first["keyframes"][1][1:]))
    period = first["period"]
    assert track.at(period + 1e-6) == pytest.approx(tuple(first["keyframes"][0][1:]), abs=1e-4)
    spec = world.robot()
    assert (spec.pose.x, spec.pose.y, spec.goal) == (11.0, 0.0, spec.goal)
    assert world.goal_tolerance == 1.0 and world.timeout == 100.0
    assert world.laser == barn.LASER
    # the score: success * 10 / clip(AT, 20, 80)
    scores = barn.score([True, True, True, False], [15.0, 40.0, 95.0, 30.0], 10.0)
    np.testing.assert_allclose(scores, [0.5, 0.25, 0.125, 0.0])


def test_barn_real_is_barn_on_a_base_that_answers_late() -> None:
    [case] = barn_real_suite([7])
    [ideal] = load_suite("barn")[7:8]
    world = case.world
    np.testing.assert_array_equal(world.circles, ideal.world.circles)
    assert case.optimal_time == ideal.optimal_time and case.seed == 7
    assert world.dynamics == REAL_DYNAMICS
    assert (world.dynamics.command_latency, world.dynamics.response_time) == (0.1, 0.1)
    assert (world.limits.a_max, world.limits.alpha_max) == (2.0, 6.0)
    assert world.laser.noise_std == 0.02
    assert (world.dynamics.odometry_noise_v, world.dynamics.odometry_noise_w) == (0.02, 0.02)


def test_fleet_worlds_swap_places_across_the_circle_and_stream_through_the_corridor() -> None:
    cases = fleet_suite()
    kinds = [f"swap {n}" for n in FLEET_SIZES] + ["corridor"]
    assert list(dict.fromkeys(case.group for case in cases)) == kinds
    for count in FLEET_SIZES:
        world = swap_world(count, seed=11)
        assert len(world.robots) == count
        for spec in world.robots:
            assert math.hypot(spec.pose.x, spec.pose.y) == pytest.approx(4.0)
            assert spec.goal is not None
            assert (spec.goal.x, spec.goal.y) == (-spec.pose.x, -spec.pose.y)
    assert [r.pose for r in swap_world(4, 3).robots] == [r.pose for r in swap_world(4, 3).robots]
    assert swap_world(4, 3).robots[0].pose != swap_world(4, 4).robots[0].pose
    corridor = corridor_world(5)
    assert len(corridor.robots) == 6 and len(corridor.polygons) == 4
    for spec in corridor.robots:
        assert spec.goal is not None and spec.goal.x * spec.pose.x < 0.0  # to the far end
        assert abs(spec.pose.y) < 2.0 - spec.radius


def test_a_fleet_run_drives_every_robot_and_counts_them(tmp_path: Path) -> None:
    cases = [case for case in fleet_suite(per_kind=1) if case.group in ("swap 2", "swap 4")]
    records = run_bench(cases, ["pure-pursuit"], workers=1, progress=False)
    assert [len(record.robots) for record in records] == [2, 4]
    assert all(len(record.robot_paths) == len(record.robots) for record in records)
    [summary] = report.summarize(records, ["pure-pursuit"])
    assert summary.robots == 6
    robots = [robot for record in records for robot in record.robots]
    assert summary.robot_success_rate == sum(r["success"] for r in robots) / 6
    assert summary.robot_collision_rate == sum(r["robot_collision"] for r in robots) / 6
    table = report.markdown_table([summary], fleet=True)
    assert (
        "| robots | all at goal | robot success |" in table and "| pure-pursuit | 2 | 6 |" in table
    )
    groups = report.summarize_groups(records, ["pure-pursuit"])
    assert list(groups) == ["swap 2", "swap 4"]
    assert "| swap 4 | pure-pursuit | 1 | 4 |" in report.group_table(groups, fleet=True)
    report.plot_paths(cases, records, ["pure-pursuit"], tmp_path / "fleet.png")
    assert (tmp_path / "fleet.png").stat().st_size > 0


def test_a_fleets_robot_timeouts_are_counted_not_what_the_other_rates_leave() -> None:
    # 37 of 40 robots arrived, 3 collided: 1 - 37/40 - 3/40 is -4e-17, once printed "-0.0 %"
    robots = [
        {"success": k < 37, "collision": k >= 37, "robot_collision": k >= 37, "min_clearance": 0.2}
        for k in range(40)
    ]
    record = RunRecord("swap8", "pronav", False, True, False, 0.0, 0.0, 0.0, 0.0, "", 0.0)
    [summary] = report.summarize(
        [dataclasses.replace(record, robots=tuple(robots[k : k + 8])) for k in range(0, 40, 8)],
        ["pronav"],
    )
    assert summary.robot_timeout_rate == 0.0
    assert "| 92.5 % | 7.5 % | 7.5 % | 0.0 % |" in report.markdown_table([summary], fleet=True)
    waiting = [{**robots[0], "success": False}, *robots[1:8]]  # neither arrived nor collided
    [summary] = report.summarize([dataclasses.replace(record, robots=tuple(waiting))], ["pronav"])
    assert summary.robot_timeout_rate == 1 / 8


def test_the_fault_split_and_the_levels_table(tmp_path: Path) -> None:
    cases = [case for case in dynabarn_suite([0, 45])]
    records = run_bench(cases, ["pure-pursuit"], workers=2, progress=False)
    [summary] = report.summarize(records, ["pure-pursuit"])
    at_fault = sum(r.collision_at_fault for r in records) / 2
    assert summary.collision_at_fault_rate == at_fault
    table = report.markdown_table([summary], fault=True, pre_2026=False)
    assert "| at fault | not at fault |" in table and "pre-2026" not in table
    groups = report.summarize_groups(records, ["pure-pursuit"])
    assert list(groups) == ["easy", "hard"] and groups["hard"][0].runs == 1
    runs = [record.as_json() for record in records]
    assert [run["group"] for run in runs] == ["easy", "hard"]
    assert all(isinstance(run["collision_at_fault"], bool) for run in runs)


def test_the_benchmarks_page_gets_a_section_per_new_suite_from_small_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "bench"
    for suite in ("dynabarn", "fleet"):
        arguments = ["bench", "--suite", suite, "--controller", "pure-pursuit", "--limit", "2"]
        arguments += ["--workers", "2", "--no-progress", "--json", str(folder / f"{suite}.json")]
        assert main(arguments) == 0
    capsys.readouterr()
    (folder / "perf.json").write_text(
        json.dumps(
            {
                "machine": {
                    "cpu": "test",
                    "cores": 2,
                    "usable_cores": 2,
                    "python": "3",
                    "numpy": "2",
                    "platform": "test",
                },
                "engine_step": {
                    "median_ms": 0.1,
                    "p99_ms": 0.5,
                    "samples": 10,
                    "beams": 1081,
                    "circles": 300,
                },
                "engine_moving_step": {
                    "median_ms": 0.15,
                    "p99_ms": 0.6,
                    "samples": 10,
                    "beams": 1081,
                    "moving_circles": 25,
                    "ratio_to_static": 1.5,
                },
                "dynabarn_suite": {
                    "controller": "pronav",
                    "worlds": 60,
                    "workers": 2,
                    "wall_time_s": 150.0,
                    "success_rate": 0.4,
                },
            }
        )
    )
    page = docs.page(folder, tmp_path)
    dynabarn_section = page.split("## DynaBARN: 60 worlds of moving cylinders", 1)[1]
    dynabarn_section = dynabarn_section.split("\n## ", 1)[0]
    assert "2 worlds" in dynabarn_section and "| at fault | not at fault |" in dynabarn_section
    assert "| easy | pure-pursuit | 2 |" in dynabarn_section and "pre-2026" not in dynabarn_section
    fleet_section = page.split("## Fleets: robots among robots", 1)[1].split("\n## ", 1)[0]
    assert "| swap 2 | pure-pursuit | 2 | 4 |" in fleet_section
    assert "## BARN on a real robot\n\nNot run:" in page
    assert "| engine step, 25 moving circles + 1081-beam scan: median <= 0.3 ms | 0.150 ms" in page
    assert (
        "| DynaBARN suite (default controller, 2 cores) < 3 min | 2.5 min (2 workers) | met |"
        in page
    )
    assert "| 1081 beams, 25 moving circles | 0.150 (1.50 x the still clutter) |" in page
    assert "| DynaBARN suite | worlds | workers |" in page
