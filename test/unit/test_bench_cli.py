"""`pronav run` and `pronav bench`: outputs, on small worlds; the suites; the ROS-free perf
parts on small cases."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from pronav_bench import perf
from pronav_bench.suites import RANDOM_DENSITIES, load_suite, random_suite, random_world
from pronav_ros.cli import main

RUN_KEYS = {"success", "collision", "timeout", "time", "path_length", "min_clearance", "mean_abs_w"}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def write_world(path: Path, obstacles: list[dict[str, object]]) -> Path:
    world = {
        "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.25},
        "goal": {"x": 4.0, "y": 0.0},
        "laser": {"beams": 180, "range_max": 6.0},
        "limits": {"v_max": 1.0, "w_max": 2.0, "a_max": 2.0, "alpha_max": 4.0},
        "timeout": 20.0,
        "obstacles": obstacles,
    }
    path.write_text(yaml.safe_dump(world))
    return path


@pytest.fixture
def tiny_suite(tmp_path: Path) -> Path:
    folder = tmp_path / "worlds"
    folder.mkdir()
    write_world(folder / "open.yaml", [])
    write_world(folder / "post.yaml", [{"type": "circle", "x": 2.0, "y": 0.1, "radius": 0.4}])
    (folder / "notes.txt").write_text("not a world")
    return folder


def test_run_json_has_the_outcome_keys(
    tiny_suite: Path, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    plot = tmp_path / "run.png"
    status = main(
        [
            "run",
            str(tiny_suite / "open.yaml"),
            "--controller",
            "pure-pursuit",
            "--json",
            "--plot",
            str(plot),
        ]
    )
    report = json.loads(capsys.readouterr().out)
    assert set(report) >= RUN_KEYS
    assert status == 0 and report["success"] is True and report["collision"] is False
    assert 3.5 < report["path_length"] < 4.5
    assert plot.read_bytes()[:8] == PNG_MAGIC


def test_run_exits_1_when_the_run_fails_and_2_on_a_bad_world(
    tiny_suite: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", str(tiny_suite / "post.yaml"), "--controller", "pure-pursuit"]) == 1
    assert "TIMEOUT" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles: [{type: circle, x: 1, y: 1, radius: -1}]\n")
    assert main(["run", str(bad)]) == 2
    assert "radius" in capsys.readouterr().err


def test_run_records_a_bag(tiny_suite: Path, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    assert (
        main(["run", str(tiny_suite / "open.yaml"), "--controller", "pronav", "--bag", str(bag)])
        == 0
    )
    assert (bag / "metadata.yaml").is_file()
    assert list(bag.glob("*.mcap"))


def test_bench_on_a_folder_writes_table_json_and_plots(
    tiny_suite: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    result = tmp_path / "bench.json"
    status = main(
        [
            "bench",
            "--suite",
            str(tiny_suite),
            "--controller",
            "pure-pursuit",
            "dwa",
            "--workers",
            "2",
            "--json",
            str(result),
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert status == 0
    printed = capsys.readouterr().out
    assert "| controller | runs | success |" in printed and "| dwa | 2 |" in printed
    document = json.loads(result.read_text())
    assert document["worlds"] == 2 and document["controllers"] == ["pure-pursuit", "dwa"]
    summary = {row["controller"]: row for row in document["summary"]}
    for row in summary.values():
        assert row["runs"] == 2
        assert row["success_rate"] + row["collision_rate"] + row["timeout_rate"] == 1.0
    assert summary["dwa"]["success_rate"] == 1.0  # goes around the post
    assert summary["pure-pursuit"]["success_rate"] == 0.5  # stops before it
    assert {run["world"] for run in document["runs"]} == {"open", "post"}
    assert all(
        run["reference_length"] == pytest.approx(3.75, abs=0.05)  # to the goal region
        for run in document["runs"]
        if run["world"] == "open"
    )
    assert (out / "worlds.md").read_text().startswith("| controller |")
    for name in ("worlds_paths.png", "worlds_rates.png"):
        assert (out / name).read_bytes()[:8] == PNG_MAGIC


def test_bench_merge_measures_one_controller_again_and_keeps_the_others(
    tiny_suite: Path, tmp_path: Path
) -> None:
    result = tmp_path / "bench.json"
    common = ["bench", "--suite", str(tiny_suite), "--json", str(result), "--no-progress"]
    assert main([*common, "--controller", "pure-pursuit", "dwa", "--workers", "1"]) == 0
    before = json.loads(result.read_text())
    out = tmp_path / "out"
    merge = [*common, "--controller", "dwa", "--merge", "--out", str(out), "--workers", "1"]
    assert main(merge) == 0
    after = json.loads(result.read_text())
    assert after["controllers"] == ["pure-pursuit", "dwa"]

    def outcomes(document: dict[str, Any]) -> list[dict[str, Any]]:
        return [{**row, "mean_wall_time": None} for row in document["summary"]]

    assert outcomes(after) == outcomes(before)  # dwa again from the same seeds, pursuit kept
    kept = [run for run in after["runs"] if run["controller"] == "pure-pursuit"]
    assert kept == [run for run in before["runs"] if run["controller"] == "pure-pursuit"]
    assert (out / "worlds_paths.png").read_bytes()[:8] == PNG_MAGIC
    other = tmp_path / "other.json"
    other.write_text(json.dumps({**before, "worlds": 3}))
    refused = ["bench", "--suite", str(tiny_suite), "--json", str(other), "--merge"]
    assert main([*refused, "--controller", "dwa", "--no-progress", "--workers", "1"]) == 2


def test_bench_refuses_an_unknown_suite_and_controller(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["bench", "--suite", str(tmp_path / "nowhere")]) == 2
    assert "not a known suite" in capsys.readouterr().err
    assert main(["bench", "--suite", "paper", "--controller", "teb"]) == 2
    assert "unknown controller teb" in capsys.readouterr().err


def test_random_suite_is_seeded_solvable_and_covers_every_density() -> None:
    first = random_suite(seed=3, per_density=1)
    again = random_suite(seed=3, per_density=1)
    assert len(first) == len(RANDOM_DENSITIES)
    assert [case.name for case in first] == [case.name for case in again]
    for a, b in zip(first, again, strict=True):
        assert np.array_equal(a.world.circles, b.world.circles)
    assert not np.array_equal(
        random_world("forest", 0.1, 1).circles, random_world("forest", 0.1, 2).circles
    )
    assert all(
        case.reference_length is not None and case.reference_length >= 13.75 for case in first
    )


def test_named_suites_load() -> None:
    barn = load_suite("barn")
    assert len(barn) == 300 and barn[0].optimal_time is not None
    paper = load_suite("paper")
    assert len(paper) >= 4 and all(case.world.robot().goal is not None for case in paper)


def test_perf_navigator_and_engine_parts_report_what_they_measured(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(perf, "NAVIGATOR_BEAMS", (90,))  # small cases of the same code
    monkeypatch.setattr(perf, "NAVIGATOR_GOALS", perf.NAVIGATOR_GOALS[:1])
    monkeypatch.setattr(perf, "NAVIGATOR_TIMEOUT", 2.0)
    figures_file = tmp_path / "perf.json"
    assert (
        main(
            [
                "bench",
                "--perf",
                "--parts",
                "navigator,engine",
                "--json",
                str(figures_file),
                "--no-progress",
            ]
        )
        == 0
    )
    figures = json.loads(figures_file.read_text())
    assert set(figures) == {
        "machine",
        "navigator_step",
        "navigator_engine_step",
        "engine_step",
        "engine_moving_step",
    }
    in_runs = figures["navigator_engine_step"]  # the engine measured in each navigator run
    assert len(in_runs["run_medians_ms"]) == perf.NAVIGATOR_RUNS
    assert in_runs["median_ms"] == float(np.median(in_runs["run_medians_ms"])) > 0.0
    for mode in perf.NAVIGATOR_MODES:
        case = figures["navigator_step"][mode]["90"]
        assert len(case["run_medians_ms"]) == perf.NAVIGATOR_RUNS
        assert case["median_ms"] == float(np.median(case["run_medians_ms"])) > 0.0
        assert case["p99_ms"] >= min(case["run_medians_ms"])
        assert case["samples"] >= perf.NAVIGATOR_RUNS * 30  # 2 s of 20 Hz control per run
    assert figures["engine_step"]["samples"] > 0
    moving = figures["engine_moving_step"]
    assert moving["moving_circles"] == 25 and len(moving["run_medians_ms"]) == perf.ENGINE_RUNS
    assert moving["ratio_to_static"] == moving["median_ms"] / figures["engine_step"]["median_ms"]
    table = capsys.readouterr().out
    assert "| family | 90 |" in table and "engine step + scan" in table
    assert "| engine step, in the same runs | 1081 |" in table
    assert "25 moving circles" in table


def test_the_navigators_floor_is_a_step_with_few_beams_and_nothing_in_sight(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(perf, "NAVIGATOR_GOALS", perf.NAVIGATOR_GOALS[:1])
    monkeypatch.setattr(perf, "NAVIGATOR_TIMEOUT", 2.0)
    floor = perf.navigator_floor(runs=2)
    assert floor["open_beams"] == perf.FLOOR_BEAMS
    assert len(floor["open_run_medians_ms"]) == len(floor["clutter_run_medians_ms"]) == 2
    assert floor["ratio"] == floor["open_median_ms"] / floor["clutter_median_ms"] > 0.0
    table = perf.markdown({"machine": perf.machine(), "navigator_floor": floor}, with_bars=False)
    assert f"| {perf.FLOOR_BEAMS} beams, no obstacle |" in table
