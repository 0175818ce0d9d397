"""Summaries of bench runs per controller: a markdown table, JSON, and PNG plots.

Rates are over all runs of a controller. Time, path ratio, clearance and smoothness are means
over its successful runs (a failed run has no traversal time to compare). BARN scores are means
over all worlds (a failed run scores 0), with the current (2 OT) and pre-2026 (4 OT) clips.
Among moving obstacles collisions split into at fault (the robot moved toward what it touched)
and not. With several robots per world, success and robot-robot collisions are also counted per
robot (over every driven robot of every run). Suites with groups (DynaBARN's levels, the fleets'
and the crowds' kinds) get a table per group too.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Circle, Polygon

from pronav_bench import barn
from pronav_bench.runner import RunRecord
from pronav_bench.suites import Case
from sim_node.episode import EpisodeResult
from sim_node.world import World

COLOURS = {
    "pronav": "tab:blue",
    "pronav-family": "tab:blue",
    "pronav-paper": "tab:cyan",
    "pure-pursuit": "tab:gray",
    "potential-field": "tab:orange",
    "dwa": "tab:red",
}


@dataclass(frozen=True)
class Summary:
    """Aggregate measures of one controller over a suite."""

    controller: str
    runs: int
    success_rate: float
    collision_rate: float
    timeout_rate: float
    errors: int
    mean_time: float  # s, successful runs
    mean_path_ratio: float | None  # successful runs with a reference
    mean_min_clearance: float  # m, successful runs
    mean_abs_w: float  # rad/s, successful runs
    score: float | None  # BARN, 2 OT clip
    score_pre_2026: float | None  # BARN, 4 OT clip
    mean_wall_time: float  # s per run
    collision_at_fault_rate: float | None = None  # runs whose first robot collided at fault
    robots: int | None = None  # driven robots over all runs
    all_robots_success_rate: float | None = None  # runs in which every driven robot succeeded
    robot_success_rate: float | None = None  # over the driven robots
    robot_any_collision_rate: float | None = None  # driven robots that collided
    robot_collision_rate: float | None = None  # driven robots that drove into another robot
    robot_timeout_rate: float | None = None  # driven robots that neither arrived nor collided
    robot_mean_min_clearance: float | None = None  # m, over the successful robots

    def as_json(self) -> dict[str, object]:
        return {name: _finite_or_none(getattr(self, name)) for name in self.__dataclass_fields__}


def _finite_or_none(value: object) -> object:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_ready(value: object) -> object:
    """`value` with every NaN or infinite float replaced by None (strict JSON has neither)."""
    if isinstance(value, dict):
        return {key: json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(item) for item in value]
    return _finite_or_none(value)


def _mean(values: Sequence[float | None]) -> float:
    kept = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.mean(kept)) if kept else math.nan


def summarize(records: Sequence[RunRecord], controllers: Sequence[str]) -> list[Summary]:
    """One Summary per controller, in the order given."""
    summaries = []
    for name in controllers:
        runs = [r for r in records if r.controller == name]
        if not runs:
            continue
        ok = [r for r in runs if r.success]
        n = len(runs)
        has_score = all(r.optimal_time is not None for r in runs)
        ratios = [r.path_ratio for r in ok if r.path_ratio is not None]
        summaries.append(
            Summary(
                controller=name,
                runs=n,
                success_rate=len(ok) / n,
                collision_rate=sum(r.collision for r in runs) / n,
                timeout_rate=sum(r.timeout for r in runs) / n,
                errors=sum(r.error is not None for r in runs),
                mean_time=_mean([r.time for r in ok]),
                mean_path_ratio=_mean(ratios) if ratios else None,
                mean_min_clearance=_mean([r.min_clearance for r in ok]),
                mean_abs_w=_mean([r.mean_abs_w for r in ok]),
                score=_mean([r.score(barn.SCORE_LOWER_CLIP) for r in runs]) if has_score else None,
                score_pre_2026=(
                    _mean([r.score(barn.SCORE_LOWER_CLIP_PRE_2026) for r in runs])
                    if has_score
                    else None
                ),
                mean_wall_time=_mean([r.wall_time for r in runs]),
                **_robot_rates(runs),
            )
        )
    return summaries


def _robot_rates(runs: Sequence[RunRecord]) -> dict[str, Any]:
    """The at-fault rate of the runs and the per-robot rates over every driven robot."""
    robots = [robot for run in runs for robot in run.robots]
    count = len(robots)

    def share(key: str) -> float | None:
        return sum(bool(robot[key]) for robot in robots) / count if count else None

    clearances = [float(r["min_clearance"]) for r in robots if r["success"]]  # type: ignore[arg-type]
    return {
        "collision_at_fault_rate": sum(r.collision_at_fault for r in runs) / len(runs),
        "robots": count,
        "all_robots_success_rate": (
            sum(bool(r.robots) and all(bool(x["success"]) for x in r.robots) for r in runs)
            / len(runs)
        ),
        "robot_success_rate": share("success"),
        "robot_any_collision_rate": share("collision"),
        "robot_collision_rate": share("robot_collision"),
        "robot_timeout_rate": (
            sum(not (r["success"] or r["collision"]) for r in robots) / count if count else None
        ),
        "robot_mean_min_clearance": _mean(clearances) if clearances else None,
    }


def summarize_groups(
    records: Sequence[RunRecord], controllers: Sequence[str]
) -> dict[str, list[Summary]]:
    """Summaries per group of cases, in order of first appearance (empty without groups)."""
    groups = dict.fromkeys(r.group for r in records if r.group is not None)
    return {
        group: summarize([r for r in records if r.group == group], controllers) for group in groups
    }


TABLE_OPTIONS: dict[str, dict[str, bool]] = {
    "dynabarn": {"fault": True, "pre_2026": False},
    "crowd": {"fault": True},
    "crowd-tune": {"fault": True},
    "fleet": {"fleet": True},
    "robots": {"fault": True},
}
"""Columns of a suite's table beyond the common ones (markdown_table's options)."""


def _cell(value: float | None, digits: int, percent: bool = False) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return f"{100.0 * value:.{digits}f} %" if percent else f"{value:.{digits}f}"


def _columns(fault: bool, fleet: bool, score: bool, pre_2026: bool) -> list[str]:
    if fleet:
        return [
            "runs",
            "robots",
            "all at goal",
            "robot success",
            "robot collisions",
            "robot-robot collisions",
            "robot timeouts",
            "min clearance (m)",
        ]
    header = ["runs", "success", "collision"]
    if fault:
        header += ["at fault", "not at fault"]
    header += ["timeout", "time (s)", "path / ref", "min clearance (m)", "mean abs w (rad/s)"]
    if score:
        header += ["score (2 OT)"] + (["score (4 OT, pre-2026)"] if pre_2026 else [])
    return header


def _row(s: Summary, fault: bool, fleet: bool, score: bool, pre_2026: bool) -> list[str]:
    if fleet:
        return [
            str(s.runs),
            "-" if s.robots is None else str(s.robots),
            _cell(s.all_robots_success_rate, 1, True),
            _cell(s.robot_success_rate, 1, True),
            _cell(s.robot_any_collision_rate, 1, True),
            _cell(s.robot_collision_rate, 1, True),
            _cell(s.robot_timeout_rate, 1, True),
            _cell(s.robot_mean_min_clearance, 3),
        ]
    row = [str(s.runs), _cell(s.success_rate, 1, True), _cell(s.collision_rate, 1, True)]
    if fault:
        at_fault = s.collision_at_fault_rate
        not_at_fault = None if at_fault is None else s.collision_rate - at_fault
        row += [_cell(at_fault, 1, True), _cell(not_at_fault, 1, True)]
    row += [
        _cell(s.timeout_rate, 1, True),
        _cell(s.mean_time, 2),
        _cell(s.mean_path_ratio, 3),
        _cell(s.mean_min_clearance, 3),
        _cell(s.mean_abs_w, 3),
    ]
    if score:
        row += [_cell(s.score, 4)] + ([_cell(s.score_pre_2026, 4)] if pre_2026 else [])
    return row


def markdown_table(
    summaries: Sequence[Summary],
    *,
    fault: bool = False,
    fleet: bool = False,
    pre_2026: bool = True,
) -> str:
    """The summaries as a markdown table (BARN score columns only when the suite has OT).

    - fault: collisions split into at fault and not.
    - fleet: the rates over every driven robot in place of the first robot's: runs in which all
      reached their goals, success, collisions, robot-robot collisions, timeouts, mean minimum
      clearance of the robots that succeeded.
    - pre_2026: the score with the 4 OT clip beside the 2 OT one.
    """
    score = any(s.score is not None for s in summaries)
    header = ["controller", *_columns(fault, fleet, score, pre_2026)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for s in summaries:
        row = [s.controller, *_row(s, fault, fleet, score, pre_2026)]
        lines.append("| " + " | ".join(row) + " |")
    errors = [f"{s.controller}: {s.errors}" for s in summaries if s.errors]
    if errors:
        lines.append("")
        lines.append("Runs that raised an error (counted as failures): " + ", ".join(errors))
    return "\n".join(lines) + "\n"


def group_table(
    groups: Mapping[str, Sequence[Summary]],
    *,
    fault: bool = False,
    fleet: bool = False,
    pre_2026: bool = True,
) -> str:
    """Summaries per group (DynaBARN's levels, the fleets' kinds), a row per group and
    controller, as markdown (columns as markdown_table's)."""
    score = any(s.score is not None for rows in groups.values() for s in rows)
    header = ["group", "controller", *_columns(fault, fleet, score, pre_2026)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for group, rows in groups.items():
        for s in rows:
            cells = [group, s.controller, *_row(s, fault, fleet, score, pre_2026)]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _draw_world(axes: Axes, case: Case) -> None:
    """Obstacles (moving circles at t = 0, faint, with their keyframe tracks dashed), every
    robot's start and goal region, the reference path."""
    for x, y, r in case.world.circles:
        axes.add_patch(Circle((x, y), r, color="0.25", linewidth=0))
    for circle in case.world.moving_circles:
        track = circle.track
        axes.plot(track.points[:, 0], track.points[:, 1], "--", color="0.6", linewidth=0.6)
        axes.add_patch(Circle(track.at(0.0), circle.radius, color="0.35", alpha=0.35, linewidth=0))
    for polygon in case.world.polygons:
        axes.add_patch(Polygon(np.asarray(polygon), closed=True, color="0.45", linewidth=0))
    for spec in case.world.robots:
        axes.plot(spec.pose.x, spec.pose.y, "o", color="black", markersize=4)
        if spec.goal is None:
            continue
        axes.add_patch(
            Circle(
                (spec.goal.x, spec.goal.y),
                case.world.goal_tolerance,
                fill=False,
                color="green",
                linewidth=1.0,
            )
        )
    if case.reference_path.size:
        axes.plot(
            case.reference_path[:, 0], case.reference_path[:, 1], ":", color="green", linewidth=0.8
        )


def _view(case: Case, paths: Sequence[np.ndarray]) -> tuple[float, float, float, float]:
    """Axis limits showing start, goal, the paths and every obstacle."""
    points = []
    for spec in case.world.robots:
        points.append(np.array([[spec.pose.x, spec.pose.y]]))
        if spec.goal is not None:
            points.append(np.array([[spec.goal.x, spec.goal.y]]))
    points += [path for path in paths if path.size]
    if case.world.circles.size:
        points.append(case.world.circles[:, :2])
    points += [circle.track.points for circle in case.world.moving_circles]
    points += [np.asarray(p) for p in case.world.polygons]
    allpoints = np.vstack(points)
    low, high = allpoints.min(axis=0) - 0.7, allpoints.max(axis=0) + 0.7
    return float(low[0]), float(high[0]), float(low[1]), float(high[1])


def plotted_cases(cases: Sequence[Case], max_worlds: int = 12) -> list[Case]:
    """The worlds `plot_paths` shows: at most `max_worlds`, evenly picked."""
    return [cases[int(i)] for i in np.unique(np.linspace(0, len(cases) - 1, max_worlds).round())]


def _draw_record(axes: Axes, record: RunRecord) -> None:
    """A run's paths, one per robot; a cross where one collided, a square where one stopped."""
    colour = COLOURS.get(record.controller)
    outcomes = [(bool(robot["success"]), bool(robot["collision"])) for robot in record.robots] or [
        (record.success, record.collision)
    ]
    paths = record.robot_paths or (record.path,)
    for index, (robot_path, (success, collision)) in enumerate(zip(paths, outcomes, strict=False)):
        if robot_path.size == 0:
            continue
        (line,) = axes.plot(
            robot_path[:, 0],
            robot_path[:, 1],
            color=colour,
            linewidth=1.2,
            label=record.controller if index == 0 else None,
        )
        if not success:
            axes.plot(
                robot_path[-1, 0],
                robot_path[-1, 1],
                "x" if collision else "s",
                color=line.get_color(),
                markersize=7,
                markerfacecolor="none",
            )


def plot_paths(
    cases: Sequence[Case],
    records: Sequence[RunRecord],
    controllers: Sequence[str],
    path: Path,
    max_worlds: int = 12,
) -> None:
    """A grid of worlds (evenly picked, at most `max_worlds`) with every controller's path.

    A cross marks a collision, a square a run that timed out or failed where it stopped.
    """
    picked = plotted_cases(cases, max_worlds)
    by_key = {(r.world, r.controller): r for r in records}
    x0, x1, y0, y1 = _view(picked[0], [])
    aspect = min(max((x1 - x0) / (y1 - y0), 0.3), 2.0)  # panel width over height
    columns = min(3 if len(picked) <= 6 else 4 if aspect > 0.6 else 6, len(picked))
    rows = math.ceil(len(picked) / columns)
    width = 4.0 * aspect + 0.6
    figure, axes_grid = plt.subplots(
        rows, columns, figsize=(width * columns, 4.0 * rows), squeeze=False
    )
    for axes, case in zip(axes_grid.ravel(), picked, strict=False):
        _draw_world(axes, case)
        shown = [by_key[(case.name, c)] for c in controllers if (case.name, c) in by_key]
        for record in shown:
            _draw_record(axes, record)
        x0, x1, y0, y1 = _view(
            case, [path for record in shown for path in (record.robot_paths or (record.path,))]
        )
        axes.set_xlim(x0, x1)
        axes.set_ylim(y0, y1)
        axes.set_aspect("equal")
        axes.set_title(case.name, fontsize=9)
        axes.tick_params(labelsize=7)
    for axes in axes_grid.ravel()[len(picked) :]:
        axes.axis("off")
    handles, labels = axes_grid.ravel()[0].get_legend_handles_labels()
    if handles:
        figure.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=9)
    figure.tight_layout(rect=(0.0, 0.04, 1.0, 1.0))
    figure.savefig(path, dpi=90)
    plt.close(figure)


def plot_group_rates(
    groups: Mapping[str, Sequence[Summary]], path: Path, label: str, **options: bool
) -> None:
    """plot_rates with a bar per group and controller (`group`, or `group: controller` when
    the groups have several), side by side."""
    several = any(len(rows) > 1 for rows in groups.values())
    bars = [
        dataclasses.replace(row, controller=f"{group}: {row.controller}" if several else group)
        for group, rows in groups.items()
        for row in rows
    ]
    plot_rates(bars, path, f"{label}: per group", **options)


Stack = tuple[str, list[float], str]
"""One layer of a stacked bar: label, a rate per controller, colour."""


def _rate_stacks(summaries: Sequence[Summary], fault: bool, fleet: bool) -> list[Stack]:
    """The layers of plot_rates' bars, success first (over every robot in a fleet)."""
    if fleet:
        return [
            ("robots at goal", [s.robot_success_rate or 0.0 for s in summaries], "tab:green"),
            ("robot collisions", [s.robot_any_collision_rate or 0.0 for s in summaries], "tab:red"),
            ("robot timeouts", [s.robot_timeout_rate or 0.0 for s in summaries], "tab:gray"),
        ]
    stacks: list[Stack] = [("success", [s.success_rate for s in summaries], "tab:green")]
    if fault:
        at_fault = [s.collision_at_fault_rate or 0.0 for s in summaries]
        stacks += [
            ("collision, at fault", at_fault, "tab:red"),
            (
                "collision, not at fault",
                [s.collision_rate - a for s, a in zip(summaries, at_fault, strict=True)],
                "lightcoral",
            ),
        ]
    else:
        stacks.append(("collision", [s.collision_rate for s in summaries], "tab:red"))
    stacks.append(("timeout / stuck", [s.timeout_rate for s in summaries], "tab:gray"))
    return stacks


def _plot_stacks(axes: Axes, names: Sequence[str], stacks: Sequence[Stack]) -> None:
    """Stacked bars, the first layer's rate written inside it."""
    x = np.arange(len(names))
    bottom = np.zeros(len(names))
    for label, values, colour in stacks:
        axes.bar(x, values, bottom=bottom, color=colour, label=label)
        bottom += np.asarray(values)
    for index, rate in enumerate(stacks[0][1]):
        axes.text(
            float(index),
            rate / 2.0,
            f"{100 * rate:.0f}%",
            ha="center",
            va="center",
            fontsize=8,
            color="white",
        )
    axes.set_xticks(x, names, rotation=20 if len(names) <= 5 else 35, fontsize=8, ha="right")
    axes.set_ylim(0.0, 1.0)


def _plot_scores(axes: Axes, summaries: Sequence[Summary], pre_2026: bool) -> None:
    """The mean BARN score per controller, beside it the 4 OT score with `pre_2026`."""
    names = [s.controller for s in summaries]
    x = np.arange(len(names))
    width = 0.38 if pre_2026 else 0.6
    axes.bar(
        x - width / 2 if pre_2026 else x,
        [s.score or 0.0 for s in summaries],
        width,
        label="score, 2 OT clip (best 0.5)",
        color="tab:blue",
    )
    if pre_2026:
        axes.bar(
            x + width / 2,
            [s.score_pre_2026 or 0.0 for s in summaries],
            width,
            label="score, 4 OT clip (best 0.25)",
            color="tab:purple",
        )
    axes.set_xticks(x, names, rotation=20 if len(names) <= 5 else 35, fontsize=8, ha="right")
    axes.set_ylabel("mean BARN score")
    axes.set_title("BARN score")
    axes.legend(fontsize=8)


def plot_rates(
    summaries: Sequence[Summary],
    path: Path,
    title: str,
    *,
    fault: bool = False,
    fleet: bool = False,
    pre_2026: bool = True,
) -> None:
    """Stacked bars of success, collision and timeout rates per controller (and BARN score).

    Options as markdown_table's: fault splits the collisions into at fault and not; fleet
    stacks the rates over every driven robot; pre_2026 adds the 4 OT score bars.
    """
    with_score = any(s.score is not None for s in summaries)
    figure, axes_list = plt.subplots(
        1, 2 if with_score else 1, figsize=(13 if with_score else 7.5, 4.0), squeeze=False
    )
    axes = axes_list[0, 0]
    _plot_stacks(axes, [s.controller for s in summaries], _rate_stacks(summaries, fault, fleet))
    axes.set_ylabel("fraction of robots" if fleet else "fraction of runs")
    axes.set_title(title)
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    if with_score:
        _plot_scores(axes_list[0, 1], summaries, pre_2026)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def plot_run(world: World, result: EpisodeResult, title: str, path: Path) -> None:
    """One run: obstacles, start, goal region and the path, coloured by speed."""
    case = Case(title, world)
    figure, axes = plt.subplots(figsize=(7.0, 6.0))
    _draw_world(axes, case)
    trajectory = result.trajectory
    points = axes.scatter(trajectory.x, trajectory.y, c=trajectory.v, s=4, cmap="viridis")
    figure.colorbar(points, ax=axes, label="v (m/s)", shrink=0.7)
    if result.collision_event is not None:
        axes.plot(
            result.collision_event.x, result.collision_event.y, "x", color="red", markersize=10
        )
    x0, x1, y0, y1 = _view(case, [np.column_stack((trajectory.x, trajectory.y))])
    axes.set_xlim(x0, x1)
    axes.set_ylim(y0, y1)
    axes.set_aspect("equal")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(title, fontsize=10)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
