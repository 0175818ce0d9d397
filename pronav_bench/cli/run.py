"""`pronav run WORLD.yaml`: one ROS-free closed-loop run in the simulator's engine.

    pronav run worlds/fig11_rectangle.yaml --controller dwa --json --plot run.png --bag bags/run

Every robot of the world that has a goal is driven, each by its own controller. The outcome of
the first is printed (success, collision, timeout, time, path length, clearance, smoothness), and
of every driven robot (`robots` in --json). --plot draws the first robot's path; --bag records
the first robot's run as the recorder node records a live one. A bag that exists already is
refused (exit status 2) unless --force replaces it. Exit status 0 when every driven robot
succeeded, 1 when one failed, 2 on a bad world file, controller name or bag folder.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path
from typing import Any

from pronav_bench.runner import robot_results
from pronav_core.controllers import CONTROLLERS, DEFAULT_CONTROLLER, make_controller
from pronav_core.navigation.navigator import Navigator
from pronav_core.types import Controller
from pronav_ros.bags.errors import BagError
from sim_node.episode import EpisodeError, EpisodeResult, run_episode
from sim_node.world import World, WorldFileError, load_world


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "run",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("world", help="world file (YAML)")
    parser.add_argument(
        "--controller",
        default=DEFAULT_CONTROLLER,
        choices=sorted(CONTROLLERS),
        help=f"controller to run (default {DEFAULT_CONTROLLER})",
    )
    parser.add_argument(
        "--control-rate",
        type=float,
        default=20.0,
        help="control steps per second of sim time (default 20)",
    )
    parser.add_argument("--json", action="store_true", help="print the outcome as JSON")
    parser.add_argument("--plot", metavar="FILE.png", help="draw the path into this PNG")
    parser.add_argument("--bag", metavar="DIR", help="record the run as a rosbag2 bag (MCAP)")
    parser.add_argument(
        "--force", action="store_true", help="replace the bag at --bag DIR if there is one"
    )
    parser.set_defaults(func=main)


USER_ERRORS = (WorldFileError, EpisodeError, BagError)
"""A bad world file, a run the engine refuses, a bag folder that cannot be written."""


def clear_bag_folder(folder: Path, force: bool) -> None:
    """Make way for a new bag at `folder`: nothing there, or with `force` a bag (a folder with a
    metadata.yaml, or an empty one) removed; anything else is a BagError."""
    if not folder.exists():
        return
    if not force:
        raise BagError(f"{folder}: exists already (--force replaces it)")
    if not folder.is_dir() or not (
        (folder / "metadata.yaml").is_file() or not any(folder.iterdir())
    ):
        raise BagError(f"{folder}: not a bag (no metadata.yaml): not replacing it")
    shutil.rmtree(folder)


def outcome(result: EpisodeResult, controller: str, world: str) -> dict[str, Any]:
    """The JSON of a run: outcome and measures."""
    event = result.collision_event
    return {
        "world": world,
        "controller": controller,
        "success": result.success,
        "collision": result.collision,
        "timeout": result.timeout,
        "time": result.time,
        "path_length": result.path_length,
        "min_clearance": result.min_clearance,
        "mean_abs_w": result.mean_abs_w,
        "final_state": result.final_state,
        "collision_with": None if event is None else event.obstacle,
        "collision_at_fault": result.collision_at_fault,
        "robots": list(robot_results(result)),
    }


def _controllers(world: World, name: str) -> dict[str, Controller]:
    """A fresh controller `name` for every robot of the world that has a goal."""
    return {
        spec.name: make_controller(name, world.robot_limits(spec))
        for spec in world.robots
        if spec.goal is not None
    }


def _run(
    world: World, controllers: dict[str, Controller], args: argparse.Namespace
) -> EpisodeResult:
    if not args.bag:
        return run_episode(world, controllers, control_rate=args.control_rate)
    clear_bag_folder(Path(args.bag), args.force)
    from pronav_ros.bags.episode import EpisodeBagWriter  # rosbags only when a bag is asked for

    first = next(iter(controllers))
    controller = controllers[first]
    config = controller.config if isinstance(controller, Navigator) else None
    with EpisodeBagWriter(args.bag, config, world_file=str(Path(args.world).resolve())) as writer:
        result = run_episode(
            world,
            {**controllers, first: writer.wrap(controller)},
            control_rate=args.control_rate,
            on_step=writer.on_step,
        )
        writer.set_outcome(outcome(result, args.controller, args.world))
    return result


def _plot(world: World, result: EpisodeResult, title: str, path: str) -> None:
    from pronav_bench.report import plot_run  # matplotlib only when a plot is asked for

    plot_run(world, result, title, Path(path))


def main(args: argparse.Namespace) -> int:
    try:
        world = load_world(args.world)
    except WorldFileError as error:
        print(f"pronav run: {error}", file=sys.stderr)
        return 2
    controllers = _controllers(world, args.controller)
    if not controllers:
        print(f"pronav run: {args.world}: no robot has a goal", file=sys.stderr)
        return 2
    try:
        result = _run(world, controllers, args)
    except EpisodeError as error:
        print(f"pronav run: {error}", file=sys.stderr)
        return 2
    report = outcome(result, args.controller, args.world)
    if args.plot:
        verdict = "success" if result.success else "collision" if result.collision else "timeout"
        _plot(
            world,
            result,
            f"{Path(args.world).stem}: {args.controller}, {verdict} in {result.time:.1f} s",
            args.plot,
        )
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        verdict = "SUCCESS" if result.success else "COLLISION" if result.collision else "TIMEOUT"
        print(
            f"{verdict} {args.controller} on {args.world}: time {result.time:.2f} s, path "
            f"{result.path_length:.2f} m, min clearance {result.min_clearance:.3f} m, mean |w| "
            f"{result.mean_abs_w:.3f} rad/s, final state {result.final_state}"
        )
        if result.collision_event is not None:
            print(f"  collided with {result.collision_event.obstacle}")
        if len(result.robots) > 1:
            for robot in result.robots:
                state = (
                    "success" if robot.success else "collision" if robot.collision else "timeout"
                )
                print(f"  robot {robot.robot}: {state} at {robot.time:.2f} s")
    return 0 if all(robot.success for robot in result.robots) else 1
