"""The PNGs of docs/paper/: Figs. 7, 8, 9, 11, 13, 14 and 15 regenerated (matplotlib, Agg).

In every path figure: the closed form (42) solid, the integrated law dashed, closed-loop runs of
the navigator in the simulator dotted; a circle marks the start, a star the goal.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle

from pronav_bench.paper import closed_loop, figures, tables
from pronav_bench.paper.closed_loop import Run
from pronav_bench.paper.figures import ClosedFormFacts
from pronav_core.types import FloatArray
from sim_node.world import World

DPI = 100
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink")


def _figure(width: float, height: float) -> Figure:
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Figure, folder: Path, name: str) -> Path:
    path = folder / name
    figure.savefig(path, dpi=DPI, metadata={"Software": None})
    return path


def _plane(axes: Axes, title: str, limits: tuple[float, float, float, float] | None = None) -> None:
    if limits is None:
        axes.set_aspect("equal", adjustable="datalim")
    else:
        axes.set_aspect("equal", adjustable="box")
        axes.set_xlim(limits[0], limits[1])
        axes.set_ylim(limits[2], limits[3])
    axes.grid(True, linewidth=0.4, alpha=0.6)
    axes.set_xlabel("x")
    axes.set_ylabel("y")
    axes.set_title(title, fontsize=10)


def _ends(axes: Axes, start: Sequence[float], goals: Sequence[Sequence[float]]) -> None:
    axes.plot([start[0]], [start[1]], "o", color="black", markersize=5)
    for goal in goals:
        axes.plot([goal[0]], [goal[1]], "*", color="black", markersize=9)


def _path(axes: Axes, path: FloatArray, colour: str, style: str, label: str | None) -> None:
    width = {"-": 1.6, "--": 1.2, ":": 2.0}[style]
    axes.plot(path[:, 0], path[:, 1], style, color=colour, linewidth=width, label=label)


def _world(axes: Axes, world: World) -> None:
    for x, y, r in world.circles:
        axes.add_patch(Circle((x, y), r, color="0.35", linewidth=0))
    for polygon in world.polygons:
        axes.add_patch(Polygon(np.asarray(polygon), closed=True, color="0.5", linewidth=0))


def plot_fig7(facts: ClosedFormFacts, runs: Mapping[str, Run], folder: Path) -> Path:
    """Fig. 7: three goals, N = 3, a = 0, from the origin."""
    figure = _figure(6.4, 5.6)
    axes = figure.add_subplot()
    for colour, goal in zip(COLOURS, facts.fig7, strict=False):
        name = f"G({goal.goal[0]:.0f}, {goal.goal[1]:.0f})"
        _path(axes, goal.closed, colour, "-", f"{name} closed form, a = 0")
        _path(axes, goal.integrated.xy, colour, "--", f"{name} integrated from 132.57°")
        _path(axes, runs[f"fig07_goal_{goal.goal[0]:.0f}"].xy, colour, ":", f"{name} navigator")
    _ends(axes, figures.FIG7_START, [goal.goal for goal in facts.fig7])
    _plane(axes, "Fig. 7: N = 3, a = 0, start (0, 0), three goals")
    axes.legend(fontsize=7, loc="lower right")
    return _save(figure, folder, "fig07.png")


def plot_fig8(facts: ClosedFormFacts, runs: Mapping[str, Run], folder: Path) -> Path:
    """Fig. 8: the symmetric detours a = -pi/3 (left) and +pi/3 (right)."""
    figure = _figure(5.6, 6.0)
    axes = figure.add_subplot()
    pairs = (
        (facts.fig8.left, "fig08_left", "a = −π/3"),
        (facts.fig8.right, "fig09_right", "a = +π/3"),
    )
    for colour, (detour, key, name) in zip(COLOURS, pairs, strict=False):
        _path(axes, detour.closed, colour, "-", f"{name} ({detour.side}) closed form")
        _path(axes, detour.integrated.xy, colour, "--", f"{name} integrated")
        _path(axes, runs[key].xy, colour, ":", f"{name} navigator")
    _ends(axes, figures.FIG8_START, [figures.FIG8_GOAL])
    _plane(axes, "Fig. 8: N = 3, goal (20, 20), start (20, 0)")
    axes.legend(fontsize=7, loc="lower center")
    return _save(figure, folder, "fig08.png")


def plot_fig9(facts: ClosedFormFacts, runs: Mapping[str, Run], folder: Path) -> Path:
    """Fig. 9: the LOS angle against time for both detours."""
    figure = _figure(6.4, 4.2)
    axes = figure.add_subplot()
    pairs = (
        (facts.fig8.left, "fig08_left", "a = −π/3"),
        (facts.fig8.right, "fig09_right", "a = +π/3"),
    )
    for colour, (detour, key, name) in zip(COLOURS, pairs, strict=False):
        axes.plot(
            detour.closed_time,
            np.degrees(detour.closed_sigma),
            "-",
            color=colour,
            linewidth=1.6,
            label=f"{name} closed form",
        )
        axes.plot(
            detour.integrated.t,
            np.degrees(detour.integrated.sigma),
            "--",
            color=colour,
            linewidth=1.2,
            label=f"{name} integrated",
        )
        done = runs[key]
        sigma = figures.los_angles(done.xy, figures.FIG8_GOAL, math.pi / 2)
        axes.plot(
            done.result.trajectory.t,
            np.degrees(sigma),
            ":",
            color=colour,
            linewidth=2.0,
            label=f"{name} navigator",
        )
    for final in (30.0, 150.0):
        axes.axhline(final, color="0.5", linewidth=0.8)
    axes.set_xlabel("t (speed 1)")
    axes.set_ylabel("LOS angle σ (deg)")
    axes.grid(True, linewidth=0.4, alpha=0.6)
    axes.set_title("Fig. 9: LOS angle over time (final values 30° and 150°)", fontsize=10)
    axes.legend(fontsize=7, loc="center right")
    return _save(figure, folder, "fig09.png")


def _rectangle(axes: Axes) -> None:
    (x_lo, y_lo), (x_hi, y_hi) = figures.FIG11_RECTANGLE
    axes.add_patch(Rectangle((x_lo, y_lo), x_hi - x_lo, y_hi - y_lo, color="0.5", linewidth=0))


def plot_fig11(facts: ClosedFormFacts, runs: Mapping[str, Run], folder: Path) -> Path:
    """Fig. 11: closed form and integration (left), closed-loop runs (right)."""
    figure = _figure(11.0, 5.0)
    closed_axes, loop_axes = figure.subplots(1, 2)
    for colour, case in zip(COLOURS, facts.fig11, strict=False):
        name = f"a = {case.a_deg:+.0f}°, σ0 = {'−' if case.sigma0 < 0 else ''}π"
        _path(closed_axes, case.closed, colour, "-", f"{name} closed form")
        _path(closed_axes, case.integrated.xy, colour, "--", f"{name} integrated")
    labels = {
        "fig11_left": "a = +35° (odom)",
        "fig11_right_paper_branch": "a = −35° (odom, σ0 = π)",
        "fig11_right_mirrored": "x0 = −80° (start): the mirror",
        "fig11_potential_field": "potential field",
    }
    for colour, (key, label) in zip(COLOURS, labels.items(), strict=False):
        done = runs[key]
        _path(loop_axes, done.xy, colour, ":", f"{label}: {_outcome(done)}")
        if not done.result.success:
            loop_axes.plot(*done.xy[-1], "s", color=colour, markerfacecolor="none", markersize=8)
    for axes, title in (
        (closed_axes, "Fig. 11, N = 3.25: closed form and integration"),
        (loop_axes, "Fig. 11: closed-loop runs in the simulator"),
    ):
        _rectangle(axes)
        _ends(axes, figures.FIG11_START, [figures.FIG11_GOAL])
        _plane(axes, title, (-1.0, 11.0, -4.5, 4.5))
        axes.legend(fontsize=7, loc="lower left")
    return _save(figure, folder, "fig11.png")


def _outcome(done: Run) -> str:
    result = done.result
    if result.success:
        return f"reached in {result.time:.1f} s"
    if result.collision:
        return "collision"
    left = math.hypot(done.goal.x - result.trajectory.x[-1], done.goal.y - result.trajectory.y[-1])
    return f"timed out {left:.1f} from the goal"


def plot_fig13(facts: ClosedFormFacts, runs: Mapping[str, Run], folder: Path) -> Path:
    """Fig. 13: the paths through B0..B5 of Tables 1, 2 (and the printed N of B5)."""
    figure = _figure(7.6, 6.4)
    axes = figure.add_subplot()
    colours = dict(zip([row.point for row in tables.PRINTED], COLOURS, strict=False))
    for path in facts.fig13:
        colour = "black" if path.paper else colours[path.point]
        key = f"fig13_{path.point}" + ("_paper" if path.paper else "")
        label = f"{path.point}: N = {path.N:.4f}" + (" (printed)" if path.paper else "")
        _path(axes, path.closed, colour, "--" if path.paper else "-", label)
        _path(axes, runs[key].xy, colour, ":", None)
    for row in tables.PRINTED:
        axes.plot(*row.xy, "D", color=colours[row.point], markersize=6)
        axes.annotate(row.point, row.xy, textcoords="offset points", xytext=(4, 4), fontsize=8)
    axes.plot(*figures.FIG13_CENTRE, "+", color="0.3", markersize=10)
    _ends(axes, tables.START, [tables.GOAL])
    _plane(axes, "Fig. 13: through B_i with N from (50), a = 0 (dotted: navigator)")
    axes.legend(fontsize=7, loc="upper left")
    return _save(figure, folder, "fig13.png")


def plot_fig14(runs: Mapping[str, Run], folder: Path) -> Path:
    """Fig. 14: online deviation among obstacles, both avoidance modes, the final closed form."""
    paper, family = runs["fig14_paper"], runs["fig14_family"]
    figure = _figure(7.0, 7.0)
    axes = figure.add_subplot()
    _world(axes, paper.world)
    for colour, done, name in (
        (COLOURS[0], paper, "Section 6.3 (avoidance_mode paper)"),
        (COLOURS[1], family, "default navigator (family)"),
    ):
        _path(axes, done.xy, colour, "-", f"{name}: {_outcome(done)}")
        subgoals = np.array(sorted({s.subgoal for s in done.steps if s.subgoal is not None}))
        if subgoals.size:
            axes.plot(subgoals[:, 0], subgoals[:, 1], ".", color=colour, markersize=3)
    plan = closed_loop.final_phase_plan(paper)
    if plan is not None:
        _path(axes, plan[1], "black", "--", "closed form (42) after the last subgoal")
    goal = paper.goal
    _ends(axes, (paper.world.robot().pose.x, paper.world.robot().pose.y), [(goal.x, goal.y)])
    _plane(axes, "Fig. 14: start (0, 0), goal (100, 100); obstacle layout ours")
    axes.legend(fontsize=7, loc="upper left")
    return _save(figure, folder, "fig14.png")


def plot_fig15(runs: Mapping[str, Run], folder: Path) -> Path:
    """Fig. 15: the polar histogram (51) at subgoal choices of Fig. 14's Section 6.3 run."""
    done = runs["fig14_paper"]
    shown = [done.choices[i] for i in closed_loop.shown_choices(len(done.choices))]
    figure = _figure(12.0, 5.6)
    grid = figure.add_gridspec(2, 3)
    map_axes = figure.add_subplot(grid[:, 0])
    _world(map_axes, done.world)
    map_axes.plot(done.xy[:, 0], done.xy[:, 1], "-", color="tab:blue", linewidth=1.2)
    for index, choice in enumerate(shown):
        colour = COLOURS[(index + 2) % len(COLOURS)]
        for (x, y), r in zip(choice.circles.centres, choice.circles.radii, strict=True):
            map_axes.add_patch(Circle((x, y), r, fill=False, color=colour, linewidth=0.6))
        map_axes.plot(*choice.robot, "o", color=colour, markersize=4)
        map_axes.plot(*choice.subgoal, "x", color=colour, markersize=7)
        map_axes.annotate(f"{index + 1}", choice.subgoal, xytext=(3, 3), textcoords="offset points")
    robots = np.array([c.robot for c in shown] + [c.subgoal for c in shown])
    centre = 0.5 * (robots.min(axis=0) + robots.max(axis=0))
    half_width = 0.5 * float(np.ptp(robots[:, 0])) + 2.0
    half = np.array([half_width, max(0.5 * float(np.ptp(robots[:, 1])) + 2.0, 1.4 * half_width)])
    low, high = centre - half, centre + half  # a tall box, as tall as the panel
    _plane(map_axes, "robot (o), G1 (x), scanned circles", (low[0], high[0], low[1], high[1]))
    for index, choice in enumerate(shown):
        axes = figure.add_subplot(grid[index // 2, 1 + index % 2])
        colour = COLOURS[(index + 2) % len(COLOURS)]
        centres = np.degrees(choice.histogram.centres)
        axes.bar(
            centres,
            choice.histogram.counts,
            width=math.degrees(choice.histogram.width),
            color="0.55",
        )
        axes.axvline(
            math.degrees(choice.goal_los),
            color="black",
            linestyle="--",
            linewidth=1.0,
            label="LOS to the goal",
        )
        axes.axvline(
            math.degrees(choice.direction),
            color=colour,
            linewidth=2.0,
            label=f"G1: P = {choice.chosen_count}",
        )
        axes.set_xlim(-180.0, 180.0)
        axes.set_xticks(np.arange(-180, 181, 60))
        axes.set_xlabel("direction (deg)")
        axes.set_ylabel("P")
        axes.set_title(f"{index + 1}: t = {choice.time:.2f} s", fontsize=9)
        axes.legend(fontsize=7, loc="upper left")
    figure.suptitle("Fig. 15: polar histogram P (51) where Section 6.3 picks G1", fontsize=10)
    return _save(figure, folder, "fig15.png")


def write_plots(facts: ClosedFormFacts, runs: Mapping[str, Run], folder: Path) -> list[Path]:
    """Every PNG of the page into `folder`."""
    folder.mkdir(parents=True, exist_ok=True)
    return [
        plot_fig7(facts, runs, folder),
        plot_fig8(facts, runs, folder),
        plot_fig9(facts, runs, folder),
        plot_fig11(facts, runs, folder),
        plot_fig13(facts, runs, folder),
        plot_fig14(runs, folder),
        plot_fig15(runs, folder),
    ]
