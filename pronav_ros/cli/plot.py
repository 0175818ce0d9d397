"""`pronav plot BAG --out FILE.png`: what happened in a recorded run, as in the paper's figures.

Top left: the path with the obstacles (from the world file the bag names, else the scanned
points), the goal, the intermediary goals and the predicted paths (42) at the state switches.
Top right: the LOS angle sigma and the range r against time (as the paper's Fig. 9).
Bottom: the polar histogram (51) of the scanned obstacles in the active region at chosen times
(as Fig. 15), with the goal's LOS and the robot's heading.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from pronav_core.navigation.avoidance import polar_histogram, tangent_cones
from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.scan_processing import scan_obstacles, scan_points
from pronav_ros.bags import topics
from pronav_ros.bags.errors import BagError
from pronav_ros.bags.reader import Bag, read_bag
from pronav_ros.bags.run_data import RecordedRun, StampedScan

USER_ERRORS = (BagError,)
"""A bag that is missing, truncated or does not decode."""

EXIT_BAD_BAG = 2
HISTOGRAM_DIRECTIONS = 360
MAX_SCAN_POINTS = 20_000


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "plot",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    parser.add_argument("bag", help="bag directory (with metadata.yaml)")
    parser.add_argument(
        "--out", required=True, type=Path, metavar="FILE.png", help="PNG file to write"
    )
    parser.add_argument(
        "--times",
        type=float,
        nargs="+",
        metavar="T",
        help="times (s from the bag's start) of the polar histograms "
        "(default: the first switches to AVOIDING, else mid-run)",
    )
    parser.add_argument(
        "--world",
        metavar="WORLD.yaml",
        help="world file for the obstacles (default: the one the bag names)",
    )
    parser.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    try:
        bag = read_bag(args.bag)
    except BagError as error:
        print(f"pronav plot: error: {error}", file=sys.stderr)
        return EXIT_BAD_BAG
    recorded = RecordedRun.from_bag(bag)
    if recorded.odom_time.size == 0:
        print(f"pronav plot: error: {args.bag}: no {topics.ODOM} messages to plot", file=sys.stderr)
        return EXIT_BAD_BAG
    figure = plot_run(bag, recorded, args.times, args.world)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")
    return 0


def _config(bag: Bag) -> NavigatorConfig:
    parameters = bag.parameters(topics.CONTROLLER_NODE)
    try:
        return NavigatorConfig.from_parameters(parameters) if parameters else NavigatorConfig()
    except (TypeError, ValueError):
        return NavigatorConfig()


def _histogram_times(recorded: RecordedRun, times: list[float] | None) -> list[float]:
    if times:
        return times[:4]
    avoiding = [time for time, state in recorded.states[1:] if state == "AVOIDING"]
    return avoiding[:3] or [float(recorded.odom_time[recorded.odom_time.size // 2])]


def plot_run(
    bag: Bag, recorded: RecordedRun, times: list[float] | None, world_file: str | None
) -> Figure:
    """The figure of a recorded run (see the module doc)."""
    config = _config(bag)
    chosen = _histogram_times(recorded, times)
    figure = Figure(figsize=(14, 10), layout="constrained")
    top, bottom = cast(Any, figure.subfigures(2, 1, height_ratios=[1.5, 1.0]))
    path_axes, los_axes = top.subplots(1, 2, width_ratios=[1.2, 1.0])
    polar_axes = bottom.subplots(1, len(chosen), subplot_kw={"projection": "polar"}, squeeze=False)[
        0
    ]
    world = world_file or recorded.world_file
    _draw_path(path_axes, recorded, world, chosen)
    _draw_los(los_axes, recorded)
    for axes, time in zip(polar_axes, chosen, strict=True):
        _draw_histogram(axes, recorded, config, time)
    figure.suptitle(f"{bag.path.name}: {recorded.outcome_text()}")
    return figure


def _world_path(world_file: str | None) -> Path | None:
    """The world file named by the bag, else one of that name in ./worlds (a bag recorded
    elsewhere names a path of its machine)."""
    if not world_file:
        return None
    for candidate in (Path(world_file), Path("worlds") / Path(world_file).name):
        if candidate.is_file():
            return candidate
    return None


def _draw_obstacles(axes: Axes, world_file: str | None, recorded: RecordedRun) -> str:
    path = _world_path(world_file)
    if path is not None:
        from sim_node.world import WorldFileError, load_world  # the simulator's own reader

        try:
            world = load_world(path)
        except WorldFileError:
            world = None
        if world is not None:
            for x, y, radius in world.circles:
                axes.add_patch(Circle((x, y), radius, color="0.55"))
            for points in world.polygons:
                axes.add_patch(Polygon(points, closed=True, color="0.55"))
            return f"obstacles of {path}"
    clouds = []
    for stamped in recorded.scans:
        points = scan_points(stamped.scan)
        c, s = math.cos(stamped.pose.yaw), math.sin(stamped.pose.yaw)
        clouds.append(
            np.column_stack(
                (
                    stamped.pose.x + c * points[:, 0] - s * points[:, 1],
                    stamped.pose.y + s * points[:, 0] + c * points[:, 1],
                )
            )
        )
    cloud = np.vstack(clouds) if clouds else np.empty((0, 2))
    if cloud.shape[0] > MAX_SCAN_POINTS:
        cloud = cloud[:: cloud.shape[0] // MAX_SCAN_POINTS + 1]
    axes.scatter(cloud[:, 0], cloud[:, 1], s=1, color="0.45", label="scanned points")
    return "obstacles as scanned"


def _draw_path(
    axes: Axes, recorded: RecordedRun, world_file: str | None, chosen: list[float]
) -> None:
    source = _draw_obstacles(axes, world_file, recorded)
    axes.plot(recorded.x, recorded.y, color="tab:blue", lw=2, label="robot path")
    axes.plot(recorded.x[0], recorded.y[0], "o", color="tab:blue", ms=9, zorder=5, label="start")
    goals = np.unique(
        np.column_stack((recorded.goal_x, recorded.goal_y))[np.isfinite(recorded.goal_x)], axis=0
    )
    axes.plot(goals[:, 0], goals[:, 1], "*", color="tab:red", ms=16, label="goal")
    subgoals = np.array([(goal.x, goal.y) for _, goal in recorded.subgoals]).reshape(-1, 2)
    # the node publishes the goal itself as ~/subgoal outside avoidance: not an intermediary one
    at_goal = (
        np.hypot(subgoals[:, None, 0] - goals[None, :, 0], subgoals[:, None, 1] - goals[None, :, 1])
        < 1e-6
    ).any(axis=1)
    if (~at_goal).any():
        axes.plot(
            subgoals[~at_goal, 0],
            subgoals[~at_goal, 1],
            "x",
            color="tab:orange",
            ms=5,
            alpha=0.6,
            label="intermediary goals",
        )
    plan_times = np.array([time for time, _ in recorded.plans])
    labelled = False
    for switch in recorded.switches():
        index = int(np.searchsorted(plan_times, switch - 1e-9))
        if index >= plan_times.size:
            continue
        plan = recorded.plans[index][1]
        axes.plot(
            plan[:, 0],
            plan[:, 1],
            "--",
            color="tab:green",
            lw=1,
            label=None if labelled else "predicted path at a switch",
        )
        labelled = True
    for time in chosen:
        at = _odom_index(recorded, time)
        axes.plot(recorded.x[at], recorded.y[at], "s", color="tab:purple", ms=5, zorder=4)
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(f"path ({source}); squares: histogram times")
    axes.legend(loc="best", fontsize=8)
    axes.grid(True, alpha=0.3)


def _draw_los(axes: Axes, recorded: RecordedRun) -> None:
    r, sigma = recorded.line_of_sight()
    finite = np.isfinite(sigma)
    unwrapped = np.full_like(sigma, np.nan)
    unwrapped[finite] = np.unwrap(sigma[finite])
    axes.plot(recorded.odom_time, np.degrees(unwrapped), color="tab:blue")
    axes.set_xlabel("time (s)")
    axes.set_ylabel("LOS angle sigma (deg)", color="tab:blue")
    range_axes = axes.twinx()
    range_axes.plot(recorded.odom_time, r, color="tab:red")
    range_axes.set_ylabel("range r (m)", color="tab:red")
    for switch in recorded.switches():
        axes.axvline(switch, color="0.6", ls=":", lw=1)
    axes.set_title("LOS angle and range (Fig. 9); dotted: state switches")
    axes.grid(True, alpha=0.3)


def _odom_index(recorded: RecordedRun, time: float) -> int:
    index = int(np.searchsorted(recorded.odom_time, time, side="right")) - 1
    return min(max(index, 0), recorded.odom_time.size - 1)


def _scan_at(recorded: RecordedRun, time: float) -> StampedScan | None:
    before = [stamped for stamped in recorded.scans if stamped.time <= time + 1e-9]
    return before[-1] if before else (recorded.scans[0] if recorded.scans else None)


def _state_at(recorded: RecordedRun, time: float) -> str:
    before = [state for at, state in recorded.states if at <= time + 1e-9]
    return before[-1] if before else "?"


def _draw_histogram(axes: Any, recorded: RecordedRun, config: NavigatorConfig, time: float) -> None:
    directions = np.linspace(-math.pi, math.pi, HISTOGRAM_DIRECTIONS, endpoint=False)
    stamped = _scan_at(recorded, time)
    at = _odom_index(recorded, time)
    histogram = np.zeros_like(directions)
    if stamped is not None:
        obstacles = scan_obstacles(stamped.scan, stamped.pose, config)
        robot = np.array([stamped.pose.x, stamped.pose.y])
        angle, half, distance = tangent_cones(robot, obstacles.centres, obstacles.radii)
        active = distance - obstacles.radii < config.active_region
        histogram = polar_histogram(directions, angle[active], half[active])
    width = 2.0 * math.pi / HISTOGRAM_DIRECTIONS
    axes.bar(
        directions, histogram, width=width, color="tab:red", alpha=0.7, label="P (obstacle cones)"
    )
    top = max(float(histogram.max()), 1.0)
    axes.set_ylim(0.0, top * 1.15)
    _, sigma = recorded.line_of_sight()
    if math.isfinite(sigma[at]):
        axes.plot([sigma[at]] * 2, [0.0, top * 1.1], color="tab:blue", lw=2, label="goal LOS")
    axes.plot([recorded.yaw[at]] * 2, [0.0, top * 1.1], color="tab:green", lw=2, label="heading")
    axes.set_title(
        f"polar histogram (51), t = {time:.2f} s ({_state_at(recorded, time)})", fontsize=9
    )
    axes.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.25, -0.2))
