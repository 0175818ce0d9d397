"""Summaries of bench runs per controller: a markdown table, JSON, and PNG plots.

Rates are over all runs of a controller; time, path ratio, clearance and smoothness are means
over its successful runs (a failed run has no traversal time to compare); BARN scores are means
over all worlds (a failed run scores 0), with the current (2 OT) and pre-2026 (4 OT) clips.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Circle, Polygon

from pronav_ros.bench.runner import RunRecord
from pronav_ros.bench.suites import Case
from sim_node import barn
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
            )
        )
    return summaries


def _cell(value: float | None, digits: int, percent: bool = False) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return f"{100.0 * value:.{digits}f} %" if percent else f"{value:.{digits}f}"


def markdown_table(summaries: Sequence[Summary]) -> str:
    """The summaries as a markdown table (BARN score columns only when the suite has OT)."""
    with_score = any(s.score is not None for s in summaries)
    header = [
        "controller",
        "runs",
        "success",
        "collision",
        "timeout",
        "time (s)",
        "path / ref",
        "min clearance (m)",
        "mean abs w (rad/s)",
    ]
    if with_score:
        header += ["score (2 OT)", "score (4 OT, pre-2026)"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for s in summaries:
        row = [
            s.controller,
            str(s.runs),
            _cell(s.success_rate, 1, True),
            _cell(s.collision_rate, 1, True),
            _cell(s.timeout_rate, 1, True),
            _cell(s.mean_time, 2),
            _cell(s.mean_path_ratio, 3),
            _cell(s.mean_min_clearance, 3),
            _cell(s.mean_abs_w, 3),
        ]
        if with_score:
            row += [_cell(s.score, 4), _cell(s.score_pre_2026, 4)]
        lines.append("| " + " | ".join(row) + " |")
    errors = [f"{s.controller}: {s.errors}" for s in summaries if s.errors]
    if errors:
        lines.append("")
        lines.append("Runs that raised an error (counted as failures): " + ", ".join(errors))
    return "\n".join(lines) + "\n"


def _draw_world(axes: Axes, case: Case) -> None:
    for x, y, r in case.world.circles:
        axes.add_patch(Circle((x, y), r, color="0.25", linewidth=0))
    for polygon in case.world.polygons:
        axes.add_patch(Polygon(np.asarray(polygon), closed=True, color="0.45", linewidth=0))
    spec = case.world.robot()
    axes.plot(spec.pose.x, spec.pose.y, "o", color="black", markersize=4)
    if spec.goal is not None:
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
    spec = case.world.robot()
    points = [np.array([[spec.pose.x, spec.pose.y]])]
    if spec.goal is not None:
        points.append(np.array([[spec.goal.x, spec.goal.y]]))
    points += [path for path in paths if path.size]
    if case.world.circles.size:
        points.append(case.world.circles[:, :2])
    points += [np.asarray(p) for p in case.world.polygons]
    allpoints = np.vstack(points)
    low, high = allpoints.min(axis=0) - 0.7, allpoints.max(axis=0) + 0.7
    return float(low[0]), float(high[0]), float(low[1]), float(high[1])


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
    picked = [cases[int(i)] for i in np.unique(np.linspace(0, len(cases) - 1, max_worlds).round())]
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
            colour = COLOURS.get(record.controller)
            if record.path.size == 0:
                continue
            (line,) = axes.plot(
                record.path[:, 0],
                record.path[:, 1],
                color=colour,
                linewidth=1.2,
                label=record.controller,
            )
            if not record.success:
                marker = "x" if record.collision else "s"
                axes.plot(
                    record.path[-1, 0],
                    record.path[-1, 1],
                    marker,
                    color=line.get_color(),
                    markersize=7,
                    markerfacecolor="none",
                )
        x0, x1, y0, y1 = _view(case, [record.path for record in shown])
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


def plot_rates(summaries: Sequence[Summary], path: Path, title: str) -> None:
    """Stacked bars of success, collision and timeout rates per controller (and BARN score)."""
    with_score = any(s.score is not None for s in summaries)
    figure, axes_list = plt.subplots(
        1, 2 if with_score else 1, figsize=(13 if with_score else 7.5, 4.0), squeeze=False
    )
    axes = axes_list[0, 0]
    names = [s.controller for s in summaries]
    x = np.arange(len(names))
    bottom = np.zeros(len(names))
    for label, values, colour in (
        ("success", [s.success_rate for s in summaries], "tab:green"),
        ("collision", [s.collision_rate for s in summaries], "tab:red"),
        ("timeout / stuck", [s.timeout_rate for s in summaries], "tab:gray"),
    ):
        axes.bar(x, values, bottom=bottom, color=colour, label=label)
        bottom += np.asarray(values)
    for xi, s in zip(x, summaries, strict=True):
        axes.text(
            xi,
            s.success_rate / 2.0,
            f"{100 * s.success_rate:.0f}%",
            ha="center",
            va="center",
            fontsize=8,
            color="white",
        )
    axes.set_xticks(x, names, rotation=20, fontsize=8)
    axes.set_ylim(0.0, 1.0)
    axes.set_ylabel("fraction of runs")
    axes.set_title(title)
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    if with_score:
        axes = axes_list[0, 1]
        width = 0.38
        axes.bar(
            x - width / 2,
            [s.score or 0.0 for s in summaries],
            width,
            label="score, 2 OT clip (best 0.5)",
            color="tab:blue",
        )
        axes.bar(
            x + width / 2,
            [s.score_pre_2026 or 0.0 for s in summaries],
            width,
            label="score, 4 OT clip (best 0.25)",
            color="tab:purple",
        )
        axes.set_xticks(x, names, rotation=20, fontsize=8)
        axes.set_ylabel("mean BARN score")
        axes.set_title("BARN score")
        axes.legend(fontsize=8)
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
