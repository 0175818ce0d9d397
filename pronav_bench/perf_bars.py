"""The bars of the performance issue (14) against the figures of `pronav bench --perf`.

Each row is (bar, measured figure with the ratio of the same run beside it, verdict). Printed
at the end of `pronav bench --perf` and on docs/benchmarks.md (pronav_bench.docs); a part
not measured gives no row.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Mapping
from typing import Any

from pronav_core.navigation.config import NavigatorConfig

Row = tuple[str, str, str]
LATENCY_MEDIAN_RATIO = 1.2  # controller / bare relay, medians
LATENCY_P99_RATIO = 1.5  # controller / bare relay, 99th percentiles
LOCKSTEP_FACTOR = 50.0  # x real time, median of the runs
FLEET_FACTOR = 2.0  # x real time, ten robots in lockstep on 2 cores
FLEET_ANSWER_MS = 50.0  # p99 of every robot's odometry -> cmd_vel at real time
NAVIGATOR_STEP_MS = 0.4  # median, 1081 beams, default mode
NAVIGATOR_ENGINE_RATIO = 3.5  # navigator step / engine step, medians
NAVIGATOR_MOVING_RATIO = 1.5  # among 25 moving circles / the still clutter (issue 11)
NAVIGATOR_MOVING_KEY = "1081, 25 moving"
FIRST_START_S = 5.0  # exec -> first command, first start after a fresh colcon build (issue 27)
SECOND_START_S = 2.5  # the same, median of the later starts


def verdict(ok: bool) -> str:
    """`met` or a bold `not met`."""
    return "met" if ok else "**not met**"


def by_executor(section: Mapping[str, Any] | None) -> dict[str, Any]:
    """A per-executor section of the figures ({executor: figures}); a file written before
    executors were measured holds one executor's figures, the single-threaded one's."""
    if section is None:
        return {}
    if "runs" in section or "controller" in section:
        return {"single": dict(section)}
    return dict(section)


def performance_bars(figures: Mapping[str, Any]) -> list[Row]:
    """The rows of every part `figures` (perf.json) holds."""
    return [
        *navigator_bars(figures),
        *latency_bars(figures),
        *lockstep_bars(figures),
        *fleet_bars(figures),
        *startup_bars(figures),
    ]


def navigator_bars(figures: Mapping[str, Any]) -> list[Row]:
    """The navigator step, 1081 beams, default mode, its ratio to the engine step and its ratio
    among moving circles, each ratio the median of the ratios of the same runs (perf.py)."""
    default_mode = NavigatorConfig().avoidance_mode
    steps = figures.get("navigator_step", {}).get(default_mode, {})
    step = steps.get("1081")
    if step is None:
        return []
    rows = [
        (
            f"navigator step, 1081 beams, {default_mode} mode: median <= {NAVIGATOR_STEP_MS:g} ms",
            f"{step['median_ms']:.3f} ms (p99 {step['p99_ms']:.3f} ms)",
            verdict(step["median_ms"] <= NAVIGATOR_STEP_MS),
        )
    ]
    engine = figures.get("navigator_engine_step")
    if engine is not None:
        ratio = same_run_ratio(step, engine)
        rows.append(
            (
                f"navigator step / engine step (1081 beams), medians of the same runs: <= "
                f"{NAVIGATOR_ENGINE_RATIO:g}",
                f"{ratio:.2f} ({step['median_ms']:.3f} / {engine['median_ms']:.3f} ms)",
                verdict(ratio <= NAVIGATOR_ENGINE_RATIO),
            )
        )
    moving = steps.get(NAVIGATOR_MOVING_KEY)
    if moving is not None:
        ratio = same_run_ratio(moving, step)
        rows.append(
            (
                f"navigator step among 25 moving circles / in the still clutter (1081 beams), "
                f"medians of the same runs: <= {NAVIGATOR_MOVING_RATIO:g}",
                f"{ratio:.2f} ({moving['median_ms']:.3f} / {step['median_ms']:.3f} ms)",
                verdict(ratio <= NAVIGATOR_MOVING_RATIO),
            )
        )
    return rows


def same_run_ratio(numerator: Mapping[str, Any], denominator: Mapping[str, Any]) -> float:
    """The median over runs of the ratio of two figures' medians in each run (their
    run_medians_ms, in the order of the runs)."""
    ratios = [
        a / b
        for a, b in zip(numerator["run_medians_ms"], denominator["run_medians_ms"], strict=True)
    ]
    return float(statistics.median(ratios))


def latency_bars(figures: Mapping[str, Any]) -> list[Row]:
    """Controller over bare relay, medians and p99s, per executor: the median of the runs'
    ratios (latency.py), beside the figures over all runs and each run's ratio."""
    rows: list[Row] = []
    for executor, s in by_executor(figures.get("latency")).items():
        runs = len(s.get("run_ratios_median", [None]))
        for key, name, limit in (
            ("median", "medians", LATENCY_MEDIAN_RATIO),
            ("p99", "p99s", LATENCY_P99_RATIO),
        ):
            ratio = s[f"ratio_{key}"]
            each = ", ".join(f"{r:.2f}" for r in s.get(f"run_ratios_{key}", []))
            rows.append(
                (
                    f"odom -> cmd_vel, controller / bare relay, scans on their own clock "
                    f"({executor} executor), {name}"
                    f"{f', median of {runs} runs' if runs > 1 else ''}: <= {limit:g}",
                    f"{ratio:.2f} ({s['controller'][f'{key}_ms']:.3f} / "
                    f"{s['relay'][f'{key}_ms']:.3f} ms{f'; runs {each}' if runs > 1 else ''})",
                    verdict(ratio <= limit),
                )
            )
    return rows


def lockstep_bars(figures: Mapping[str, Any]) -> list[Row]:
    """The lockstep loop per executor, with the executors' ratio of the same run."""
    sections = by_executor(figures.get("lockstep"))
    rows: list[Row] = []
    single = sections.get("single")
    for executor, s in sections.items():
        versus = ""
        if single is not None and executor != "single":
            versus = f"; {s['real_time_factor'] / single['real_time_factor']:.2f} x single's"
        rows.append(
            (
                f"lockstep closed loop ({executor} executor), median of "
                f"{len(s['runs'])} runs: >= {LOCKSTEP_FACTOR:g} x real time",
                f"{s['real_time_factor']:.1f} x (lowest {s['lowest_factor']:.1f} x{versus})",
                verdict(s["real_time_factor"] >= LOCKSTEP_FACTOR),
            )
        )
    return rows


def fleet_bars(figures: Mapping[str, Any]) -> list[Row]:
    """The fleet: lockstep factor, no STALE in lockstep, a killed simulator caught, answers."""
    fleet = figures.get("fleet")
    if fleet is None:
        return []
    lock, killed, real = fleet["lockstep"], fleet["killed_simulator"], fleet["real_time"]
    cores = figures["machine"]["usable_cores"]
    answers = real["answers"]
    return [
        (
            f"fleet of {fleet['robots']} in lockstep on {cores} cores, median of "
            f"{len(lock['runs'])} runs: >= {FLEET_FACTOR:g} x real time",
            f"{lock['real_time_factor']:.2f} x (lowest {lock['lowest_factor']:.2f} x; "
            f"{lock['sim_time_s']:.1f} s sim in {lock['wall_time_s']:.1f} s wall)",
            verdict(lock["real_time_factor"] >= FLEET_FACTOR),
        ),
        (
            "fleet in lockstep: no controller STALE",
            f"{lock['stale_controllers']} of {fleet['robots']} STALE",
            verdict(lock["stale_controllers"] == 0),
        ),
        (
            "fleet, simulator killed: every driving controller STALE",
            f"{killed['stale']} of {killed['driving']} "
            f"(the last {killed['stale_after_s_max']:.2f} s after the kill)",
            verdict(killed["driving"] > 0 and killed["stale"] == killed["driving"]),
        ),
        (
            f"fleet at real time: every robot's command within {FLEET_ANSWER_MS:g} ms of its "
            "odometry (p99)",
            f"worst robot's p99 {real['worst_robot_p99_ms']:.1f} ms (all robots: median "
            f"{answers.get('median_ms', math.nan):.1f}, p99 "
            f"{answers.get('p99_ms', math.nan):.1f} ms; p99 / step period "
            f"{answers.get('p99_ms', math.nan) / FLEET_ANSWER_MS:.2f})",
            verdict(real["worst_robot_p99_ms"] <= FLEET_ANSWER_MS),
        ),
    ]


def markdown(rows: list[Row]) -> list[str]:
    """The rows as a markdown table (nothing when there are none)."""
    if not rows:
        return []
    return [
        "| bar | measured | |",
        "|---|---|---|",
        *(f"| {bar} | {value} | {ok} |" for bar, value, ok in rows),
        "",
    ]


def startup_bars(figures: Mapping[str, Any]) -> list[Row]:
    """The controller's first start after a fresh colcon build, and the median of the later ones.

    A start's time moves with DDS discovery from run to run: the later starts' bar is on their
    median, each of them listed beside it.
    """
    startup = figures.get("startup")
    if startup is None:
        return []
    first, *later = startup["starts"]
    first_ratio, *later_ratios = startup["ratios"]
    rows = [
        (
            f"fresh colcon build, first start: exec -> first command <= {FIRST_START_S:g} s",
            f"{first['first_command_s']:.2f} s ({first_ratio:.2f} x a bare rclpy node's answer)",
            verdict(first["first_command_s"] <= FIRST_START_S),
        )
    ]
    if later:
        seconds = [run["first_command_s"] for run in later]
        median = statistics.median(seconds)
        each = ", ".join(f"{value:.2f}" for value in seconds)
        rows.append(
            (
                f"fresh colcon build, later starts (median of {len(later)}): "
                f"exec -> first command <= {SECOND_START_S:g} s",
                f"{median:.2f} s ({statistics.median(later_ratios):.2f} x a bare rclpy node's "
                f"answer; each: {each} s)",
                verdict(median <= SECOND_START_S),
            )
        )
    return rows
