"""`pronav demo` of a world with several robots: one simulator, a namespaced controller each.

The simulator serves robot K under /K (odom, scan, cmd_vel, goal_pose, collision). A `controller`
process per robot runs in that namespace (`-r __ns:=/K`, sim time, control_frequency 0). All run
in lockstep on a private DDS domain (pronav_bench.loops.start_nodes, as `pronav bench --perf`
measures a fleet). Every robot's goal is sent once every controller sees fresh inputs; the demo
waits until each robot has ended (REACHED or FAILED), or the world's timeout of sim time, prints a
line per robot and draws every path. No bag is recorded: the recorder records one robot's topics.
A robot that touched anything (an obstacle, another robot) is a COLLISION, whatever its controller
says after: in the summary, the figure and the exit status.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import numpy as np
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from pronav_bench.cli.demo import DemoError, path_length, progress
from pronav_bench.dds import Probe, probe_session
from pronav_bench.loops import ENDED, RELIABLE, WATCH_EXECUTOR, LoopProbe, Nodes, start_nodes
from pronav_ros.cli import launcher
from sim_node.world import World

STARTUP_TIMEOUT = 60.0  # wall s for every node to come up and every controller to see inputs


@dataclass
class RobotRun:
    """What the demo saw of one robot: its odometry path and the collisions it was part of."""

    xy: list[tuple[float, float]] = field(default_factory=list)
    collisions: list[str] = field(default_factory=list)

    def on_odometry(self, message: Odometry) -> None:
        position = message.pose.pose.position
        self.xy.append((position.x, position.y))

    def on_collision(self, message: String) -> None:
        event = json.loads(message.data)
        self.collisions.append(f"{event['obstacle']} at t = {event['time']:.2f} s")

    def path_length(self) -> float:
        return path_length(np.asarray(self.xy, dtype=np.float64).reshape(-1, 2))


@dataclass(frozen=True)
class FleetResult:
    """Each robot's final state and run, the sim and wall time from the goals to the end."""

    states: dict[str, str]
    runs: dict[str, RobotRun]
    sim_time: float
    wall_time: float
    figure: Path
    logs: Path

    def outcome(self, name: str) -> str:
        """COLLISION when the robot touched anything, else its controller's final state."""
        return "COLLISION" if self.runs[name].collisions else self.states[name]

    @property
    def collided(self) -> list[str]:
        """The robots that touched anything, in world order."""
        return [name for name in self.states if self.runs[name].collisions]

    @property
    def succeeded(self) -> bool:
        """Every robot reached its goal without touching anything."""
        return all(self.outcome(name) == "REACHED" for name in self.states)


def _watch_robots(probe: Probe, names: Sequence[str]) -> dict[str, RobotRun]:
    """A RobotRun per robot, fed by its odometry and collision topics."""
    runs = {name: RobotRun() for name in names}
    for name, run in runs.items():
        probe.node.create_subscription(Odometry, f"/{name}/odom", run.on_odometry, RELIABLE)
        probe.node.create_subscription(String, f"/{name}/collision", run.on_collision, RELIABLE)
    return runs


def _drive_all(
    probe: Probe,
    loop: LoopProbe,
    nodes: Nodes,
    runs: Mapping[str, RobotRun],
    world: World,
    limits: tuple[float, float],
) -> tuple[dict[str, str], float, float]:
    """Send every goal; spin until each robot ended or collided, or a timeout.

    `limits` are when the demo started (perf_counter) and its wall-time limit. Returns each
    robot's final state, the sim time and the wall time taken.
    """
    started, wall_limit = limits
    marks = loop.marks()
    sim_start, wall_start = loop.clock, time.perf_counter()
    goals = {spec.name: spec.goal for spec in world.robots if spec.goal is not None}
    loop.send_goals(goals)
    progress(f"nodes up in {wall_start - started:.1f} s; {len(goals)} goals sent")
    while not (
        all(
            runs[name].collisions or watch.ended_since(marks[name])
            for name, watch in loop.robots.items()
        )
        or loop.clock - sim_start > world.timeout
        or time.perf_counter() - wall_start > wall_limit
    ):
        probe.spin_for(0.1)
        _check_alive(nodes)
    sim_time, wall_time = loop.clock - sim_start, time.perf_counter() - wall_start
    progress(f"robots ended after {wall_time:.1f} s; stopping the nodes")
    # a robot that collided and has not ended: the state its controller is in
    states = {
        name: next(
            (s for _, s in watch.states[marks[name] :] if s in ENDED),
            watch.state() if runs[name].collisions else "TIMEOUT",
        )
        for name, watch in loop.robots.items()
    }
    return states, sim_time, wall_time


def run_fleet_demo(
    world_path: Path, world: World, mode: str | None, output: Path, timeout: float | None
) -> FleetResult:
    """Every robot of the world to its goal over DDS (module doc)."""
    missing = [spec.name for spec in world.robots if spec.goal is None]
    if missing:
        raise DemoError(f"{world_path}: robots without a goal: {', '.join(missing)}")
    run_dir = output / f"{world_path.stem}_{datetime.now().strftime('%Y%m%d_%H%M%S')}"
    logs = run_dir / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    wall_limit = timeout if timeout is not None else max(120.0, 2.0 * world.timeout)
    started = time.perf_counter()
    with launcher.private_domain() as domain:
        env = launcher.domain_environment(domain)
        progress(
            f"starting the simulator and {len(world.robots)} controllers on ROS_DOMAIN_ID {domain}"
        )
        nodes = start_nodes(world_path, world, env, logs, fleet=True, avoidance_mode=mode)
        try:
            with probe_session(env, domain, "pronav_fleet_demo", WATCH_EXECUTOR) as probe:
                loop = LoopProbe(probe, world, fleet=True)
                runs = _watch_robots(probe, [spec.name for spec in world.robots])
                if not (
                    probe.spin_until(loop.ready, STARTUP_TIMEOUT) and loop.settle(STARTUP_TIMEOUT)
                ):
                    _check_alive(nodes)
                    raise DemoError(
                        f"the nodes did not come up within {STARTUP_TIMEOUT:g} s; logs in {logs}"
                    )
                states, sim_time, wall_time = _drive_all(
                    probe, loop, nodes, runs, world, (started, wall_limit)
                )
        finally:
            nodes.stop()
    result = FleetResult(
        states, runs, sim_time, wall_time, run_dir / f"{world_path.stem}.png", logs
    )
    progress(f"nodes stopped; drawing {result.figure.name}")
    draw_fleet(world, result, str(world_path), mode)
    return result


def _check_alive(nodes: Nodes) -> None:
    for name, process in {"simulator": nodes.simulator, **nodes.controllers}.items():
        if not process.running():
            raise DemoError(
                f"{name} exited with status {process.process.returncode}:\n"
                + "\n".join(process.log().splitlines()[-15:])
            )


def draw_fleet(world: World, result: FleetResult, world_name: str, mode: str | None) -> Path:
    """PNG: obstacles, each robot's start, goal and path in a colour of its own."""
    from matplotlib.patches import Circle

    from pronav_ros.cli.path_figure import save_world_figure, world_axes

    figure, axes = world_axes(world, (8.0, 7.0))
    colours = [f"C{index % 10}" for index in range(len(world.robots))]
    for spec, colour in zip(world.robots, colours, strict=True):
        axes.add_patch(Circle((spec.pose.x, spec.pose.y), spec.radius, fill=False, color=colour))
        if spec.goal is not None:
            axes.plot([spec.goal.x], [spec.goal.y], "*", color=colour, markersize=12)
        xy = np.asarray(result.runs[spec.name].xy, dtype=np.float64).reshape(-1, 2)
        state = result.outcome(spec.name)
        axes.plot(xy[:, 0], xy[:, 1], color=colour, linewidth=1.8, label=f"{spec.name}: {state}")
    axes.legend(loc="best", fontsize="small")
    reached = sum(result.outcome(name) == "REACHED" for name in result.states)
    collided = result.collided
    touching = f"{len(collided)} collided ({', '.join(collided)})" if collided else "no collision"
    return save_world_figure(
        figure,
        axes,
        f"pronav demo: {world_name} ({mode or 'default mode'}): {reached} of "
        f"{len(result.states)} robots reached in {result.sim_time:.1f} s, {touching}",
        result.figure,
    )


def print_fleet(result: FleetResult, world_name: str) -> None:
    speedup = result.sim_time / result.wall_time if result.wall_time > 0 else math.nan
    print(f"pronav demo: {world_name}, {len(result.states)} robots")
    print(
        f"  time           {result.sim_time:.2f} s sim time, goals to the last end "
        f"({result.wall_time:.1f} s wall: {speedup:.1f}x real time)"
    )
    for name, state in result.states.items():
        run = result.runs[name]
        if run.collisions:
            touched = f"{'; '.join(run.collisions)} (controller: {state})"
            print(f"  {name:<14} COLLISION, path {run.path_length():.2f} m, {touched}")
        else:
            print(f"  {name:<14} {state}, path {run.path_length():.2f} m, no collision")
    collided = result.collided
    print(f"  collisions     {', '.join(collided) + ' touched' if collided else 'none'}")
    print(f"  figure         {result.figure}")
    print(f"  logs           {result.logs}")
