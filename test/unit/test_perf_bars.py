"""The performance issue's bars (pronav_bench.perf_bars): a verdict that follows each figure,
no row for a part not measured, old single-executor files still read."""

from __future__ import annotations

from typing import Any

import pytest

from pronav_bench import perf_bars


def latency(controller_ms: float, relay_ms: float) -> dict[str, Any]:
    return {
        "controller": {"median_ms": controller_ms, "p99_ms": 4 * controller_ms},
        "relay": {"median_ms": relay_ms, "p99_ms": 4 * relay_ms},
        "ratio_median": controller_ms / relay_ms,
        "ratio_p99": controller_ms / relay_ms,
    }


def lockstep(factor: float) -> dict[str, Any]:
    return {"runs": [{}] * 5, "real_time_factor": factor, "lowest_factor": factor - 1.0}


def verdicts(rows: list[perf_bars.Row]) -> list[str]:
    return [ok for _, _, ok in rows]


def test_a_part_not_measured_gives_no_row() -> None:
    assert perf_bars.performance_bars({"machine": {"usable_cores": 2}}) == []
    assert perf_bars.markdown([]) == []


def test_each_executor_gets_its_latency_bars_met_or_not_by_its_own_ratios() -> None:
    rows = perf_bars.latency_bars(
        {"latency": {"events": latency(1.1, 1.0), "single": latency(1.6, 1.0)}}
    )
    assert [bar.split("(")[1].split(")")[0] for bar, _, _ in rows] == [
        "events executor",
        "events executor",
        "single executor",
        "single executor",
    ]
    assert verdicts(rows) == ["met", "met", "**not met**", "**not met**"]


def test_lockstep_bars_give_each_executor_against_the_single_one_of_the_same_run() -> None:
    rows = perf_bars.lockstep_bars(
        {"lockstep": {"events": lockstep(60.0), "single": lockstep(30.0)}}
    )
    assert verdicts(rows) == ["met", "**not met**"]
    assert "2.00 x single's" in rows[0][1]


def test_a_file_of_one_executor_is_read_as_the_single_threaded_one() -> None:
    assert list(perf_bars.by_executor(lockstep(21.0))) == ["single"]
    assert list(perf_bars.by_executor(latency(2.0, 1.0))) == ["single"]


def test_a_fleet_is_met_only_without_stale_in_lockstep_and_with_every_dead_simulator_seen() -> None:
    fleet = {
        "robots": 10,
        "lockstep": {
            "runs": [{}, {}, {}],
            "real_time_factor": 2.5,
            "lowest_factor": 2.1,
            "sim_time_s": 25.0,
            "wall_time_s": 10.0,
        },
        "killed_simulator": {"driving": 10, "stale": 10, "stale_after_s_max": 2.1},
        "real_time": {"worst_robot_p99_ms": 30.0, "answers": {"median_ms": 3.0, "p99_ms": 20.0}},
    }
    figures = {"machine": {"usable_cores": 2}, "fleet": fleet}
    fleet["lockstep"]["stale_controllers"] = 0
    assert verdicts(perf_bars.fleet_bars(figures)) == ["met"] * 4
    fleet["lockstep"]["stale_controllers"] = 1
    fleet["killed_simulator"]["stale"] = 9
    assert verdicts(perf_bars.fleet_bars(figures)) == ["met", "**not met**", "**not met**", "met"]


def test_the_navigators_ratios_are_the_medians_of_the_ratios_of_the_same_runs() -> None:
    """A host that slows down between the runs moves every figure of a run together: the
    ratio of each run counts, not the ratio of medians taken from different runs."""
    step = {"median_ms": 0.8, "p99_ms": 2.0, "run_medians_ms": [0.7, 0.8, 1.2]}
    moving = {"median_ms": 1.1, "run_medians_ms": [1.0, 1.1, 1.9]}
    engine = {"median_ms": 0.22, "run_medians_ms": [0.2, 0.22, 0.4]}
    figures = {
        "navigator_step": {"family": {"1081": step, "1081, 25 moving": moving}},
        "navigator_engine_step": engine,
    }
    rows = perf_bars.navigator_bars(figures)
    assert [row[1].split(" ")[0] for row in rows[1:]] == ["3.50", "1.43"]  # 0.7 / 0.2, 1.1 / 0.8
    assert verdicts(rows) == ["**not met**", "met", "met"]
    engine["run_medians_ms"] = [0.2, 0.2, 0.2]
    assert verdicts(perf_bars.navigator_bars(figures))[1] == "**not met**"  # 3.5, 4.0, 6.0


def test_a_latency_ratio_is_the_median_of_the_runs_ratios_beside_every_runs() -> None:
    from pronav_bench.latency import _Samples, summary

    runs = []
    for controller_ms, relay_ms in ((1.3, 1.0), (2.2, 2.0), (3.6, 3.0)):  # ratios 1.3, 1.1, 1.2
        run = _Samples()
        for k in range(100):
            run.record("controller", True, 1e-3 * controller_ms * (1.0 + 0.0001 * k))
            run.record("relay", True, 1e-3 * relay_ms * (1.0 + 0.0001 * k))
        run.record("relay", False, 1.0)
        runs.append(run)
    figures = summary(runs, "events", ["TRACKING"])
    assert figures["run_ratios_median"] == pytest.approx([1.3, 1.1, 1.2])
    assert figures["ratio_median"] == pytest.approx(1.2)  # not 2.2 / 2.0 of the pooled medians
    assert figures["controller"]["samples"] == 300 and figures["losses"]["relay"] == 3
    assert figures["relay"]["median_ms"] == pytest.approx(2.0, rel=0.01)
    [median, p99] = perf_bars.latency_bars({"latency": {"events": figures}})
    assert "medians, median of 3 runs: <= 1.2" in median[0] and "runs 1.30, 1.10, 1.20" in median[1]
    assert median[2] == "met" and p99[2] == "met"


def test_the_first_start_and_the_median_of_the_later_ones_each_meet_their_own_bar() -> None:
    def start(seconds: float) -> dict[str, Any]:
        return {"first_command_s": seconds}

    startup = {"starts": [start(4.0), start(2.4), start(3.9), start(2.6)], "ratios": [4, 2, 3, 2]}
    rows = perf_bars.startup_bars({"startup": startup})
    assert [bar.split(":")[0] for bar, _, _ in rows] == [
        "fresh colcon build, first start",
        "fresh colcon build, later starts (median of 3)",
    ]
    assert verdicts(rows) == ["met", "**not met**"]  # 4.0 <= 5 s; median 2.6 > 2.5 s
    assert "each: 2.40, 3.90, 2.60 s" in rows[1][1]
    faster = {"starts": [start(4.0), start(2.4), start(3.9), start(2.0)], "ratios": [4, 2, 3, 2]}
    assert verdicts(perf_bars.startup_bars({"startup": faster})) == ["met", "met"]
