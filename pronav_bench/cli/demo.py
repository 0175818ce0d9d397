"""`pronav demo [WORLD]`: simulator, controller and recorder over DDS, one goal, a summary, a PNG.

The three nodes run as separate processes on a private DDS domain (pronav_ros.cli.launcher), in
lockstep sim time (the simulator's real_time_factor 0, the controller answering every odometry
message). The demo sends the world's goal on `goal_pose` as RViz's "2D Goal Pose" does
(PoseStamped in frame odom) and waits for REACHED or FAILED on the controller's ~/state. Then it
stops every node with SIGINT (the controller sends its zero Twist, the recorder closes its bag),
prints what happened and draws it. With --foxglove the viewer node serves the run to Foxglove
(ws://127.0.0.1:PORT, layout config/foxglove_layout.json) and the simulator runs at real time, so
that the run can be watched. A world of several robots (worlds/two_robots.yaml,
worlds/fleet10.yaml) runs a namespaced controller per robot instead (pronav_bench.cli.fleet_demo).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import try_shutdown
from std_msgs.msg import String

from pronav_core.navigation.config import AVOIDANCE_MODES
from pronav_core.types import NavState, Pose2D
from pronav_ros import conversions, diagnostics
from pronav_ros.cli.launcher import (
    CONTROLLER_NODE,
    LauncherError,
    NodeProcess,
    controller_parameters_for,
    domain_environment,
    find_executable,
    private_domain,
    simulator_parameters_for,
    start_node,
    write_parameters_file,
)
from pronav_ros.recorder_node import NODE_NAME as RECORDER_NODE
from pronav_ros.simulator_node import NODE_NAME as SIMULATOR_NODE
from sim_node.engine import Engine
from sim_node.world import World, WorldFileError, load_world

DEFAULT_WORLD = Path("worlds/demo.yaml")
DEFAULT_OUTPUT = Path("bags/demo")
STATE_TOPIC = f"/{CONTROLLER_NODE}/state"
SUBGOAL_TOPIC = f"/{CONTROLLER_NODE}/subgoal"
DIAGNOSTICS_TOPIC = f"/{CONTROLLER_NODE}/diagnostics"
SUBSCRIBERS = {
    "/goal_pose": (CONTROLLER_NODE,),
    "/odom": (CONTROLLER_NODE,),
    "/scan": (CONTROLLER_NODE,),
    "/cmd_vel": (SIMULATOR_NODE,),
}
"""The nodes that must subscribe to a topic before the goal is sent."""
RECORDED_TOPICS = ("/goal_pose", "/odom", "/scan", "/cmd_vel", DIAGNOSTICS_TOPIC)
"""Topics the recorder must be on before the goal is sent, so the bag replays from its start
(a recorder that subscribed late misses the goal or the first commands)."""
SETTLING_STEPS = 2
"""Simulator steps to wait, once every subscription is in the graph, before the goal is sent."""
FRESH = 0.5
"""Inputs younger than this (s) on the controller's diagnostics: the loop is closed."""
STARTUP_TIMEOUT = 60.0
"""Wall seconds for every node to come up (imports, discovery) before the demo gives up."""
FOXGLOVE_PORT = 8765
"""Default port of the viewer's Foxglove WebSocket server (--foxglove)."""
WATCHED_REAL_TIME_FACTOR = 1.0
"""The simulator's real_time_factor with --foxglove: a lockstep run is over in seconds."""
STATE_COLOURS = {
    "ALIGNING": "tab:purple",
    "TRACKING": "tab:blue",
    "AVOIDING": "tab:orange",
    "STALE": "tab:gray",
    "REACHED": "tab:green",
    "FAILED": "tab:red",
    "IDLE": "tab:gray",
}


class DemoError(RuntimeError):
    """The demo could not run: a node did not start or died, or the world has no goal."""


@dataclass
class Observed:
    """What the demo's own node saw of the run (odometry in sim time, states, subgoals)."""

    times: list[float] = field(default_factory=list)
    xy: list[tuple[float, float]] = field(default_factory=list)
    states_at_samples: list[str] = field(default_factory=list)
    states: list[str] = field(default_factory=list)
    subgoals: list[tuple[float, float]] = field(default_factory=list)

    @property
    def state(self) -> str | None:
        return self.states[-1] if self.states else None


@dataclass(frozen=True)
class DemoResult:
    """The outcome of one demo run and where its files are."""

    result: str
    time: float
    path_length: float
    min_clearance: float
    collisions: list[str]
    bag: Path | None
    figure: Path
    logs: Path
    wall_time: float


class DemoMonitor:
    """The demo's own node on the private domain: sends the goal, watches the run."""

    def __init__(self, domain_id: int) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = Node(
            "pronav_demo",
            context=self.context,
            parameter_overrides=[Parameter("use_sim_time", value=True)],
        )
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.observed = Observed()
        self.goal: tuple[float, float] | None = None
        latched = QoSProfile(
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        # latched: a subscriber that matches late (a recorder, a viewer) still gets the goal
        self.goal_pub = self.node.create_publisher(PoseStamped, "goal_pose", latched)
        self.node.create_subscription(Odometry, "odom", self._on_odometry, 100)
        self.node.create_subscription(String, STATE_TOPIC, self._on_state, latched)
        self.node.create_subscription(PoseStamped, SUBGOAL_TOPIC, self._on_subgoal, 10)
        self.diagnostics_subscription = self.node.create_subscription(
            DiagnosticArray, DIAGNOSTICS_TOPIC, self._on_diagnostics, 10
        )
        self.diagnostics: dict[str, str] = {}
        self.collisions: list[str] = []
        self.node.create_subscription(String, "collision", self._on_collision, 10)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        try_shutdown(context=self.context)

    def _on_odometry(self, msg: Odometry) -> None:
        observed = self.observed
        observed.times.append(conversions.stamp_to_seconds(msg.header.stamp))
        observed.xy.append((msg.pose.pose.position.x, msg.pose.pose.position.y))
        observed.states_at_samples.append(observed.state or "IDLE")

    def _on_state(self, msg: String) -> None:
        self.observed.states.append(msg.data)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        self.diagnostics = diagnostics.diagnostics_values(msg)

    def _on_collision(self, msg: String) -> None:
        self.collisions.append(msg.data)

    def _on_subgoal(self, msg: PoseStamped) -> None:
        """Intermediary goals only: outside avoidance the subgoal is the goal itself."""
        point = (msg.pose.position.x, msg.pose.position.y)
        if point != self.goal and (
            not self.observed.subgoals or self.observed.subgoals[-1] != point
        ):
            self.observed.subgoals.append(point)

    def spin_until(
        self, done: Callable[[], bool], timeout: float, alive: Callable[[], None]
    ) -> bool:
        """Spin until done() (True) or `timeout` wall seconds (False); alive() may raise."""
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                return False
            alive()
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def send_goal(self, x: float, y: float) -> None:
        """The goal as RViz's "2D Goal Pose" sends it: PoseStamped in frame odom, now."""
        self.goal = (x, y)
        goal = PoseStamped()
        goal.header.frame_id = "odom"
        goal.header.stamp = self.node.get_clock().now().to_msg()
        goal.pose.position.x = x
        goal.pose.position.y = y
        goal.pose.orientation.w = 1.0
        self.goal_pub.publish(goal)


def subscribed(graph: Node, topic: str, names: Collection[str]) -> bool:
    """Every node of `names` has a subscription to `topic` in the graph."""
    present = {info.node_name for info in graph.get_subscriptions_info_by_topic(topic)}
    return set(names) <= present


def goal_matched(monitor: DemoMonitor) -> bool:
    """The goal's publisher has matched every subscription to goal_pose in the graph.

    A subscription is in the graph before the publisher has matched it: a goal sent then
    is lost to that subscriber (unless it is transient local and gets the latched goal)."""
    topic = monitor.goal_pub.topic_name
    expected = len(monitor.node.get_subscriptions_info_by_topic(topic))
    return monitor.goal_pub.get_subscription_count() >= expected > 0


def path_length(xy: np.ndarray) -> float:
    if xy.shape[0] < 2:
        return 0.0
    return float(np.hypot(*np.diff(xy, axis=0).T).sum())


def min_clearance(world: World, xy: np.ndarray) -> float:
    """Smallest distance (m) from the robot's disc to an obstacle along the odometry path."""
    engine = Engine(world)
    spec = world.robot()
    clearances = []
    for x, y in xy.tolist():
        engine.set_pose(spec.name, Pose2D(x, y, 0.0))
        clearances.append(engine.clearance(spec.name))
    return min(clearances, default=math.inf)


def draw_run(
    world: World, observed: Observed, result: DemoResult, world_name: str, mode: str
) -> Path:
    """PNG: obstacles, start, goal region, the path coloured by state, intermediary goals."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    from pronav_ros.cli.path_figure import save_world_figure, world_axes

    figure, axes = world_axes(world, (8.0, 6.0))
    spec = world.robot()
    axes.add_patch(Circle((spec.pose.x, spec.pose.y), spec.radius, fill=False, color="black"))
    if spec.goal is not None:
        axes.add_patch(
            Circle((spec.goal.x, spec.goal.y), world.goal_tolerance, alpha=0.3, color="tab:green")
        )
        axes.plot([spec.goal.x], [spec.goal.y], "*", color="tab:green", markersize=14)
    xy = np.asarray(observed.xy, dtype=np.float64).reshape(-1, 2)
    states = observed.states_at_samples
    for start in range(1, xy.shape[0]):
        colour = STATE_COLOURS.get(states[start], "black")
        axes.plot(
            xy[start - 1 : start + 1, 0],
            xy[start - 1 : start + 1, 1],
            color=colour,
            linewidth=2.0,
            solid_capstyle="round",
        )
    if observed.subgoals:
        subgoals = np.asarray(observed.subgoals)
        axes.plot(subgoals[:, 0], subgoals[:, 1], "x", color="tab:orange", markersize=6)
    handles = [
        Line2D([], [], color=STATE_COLOURS[name], linewidth=2.0, label=name)
        for name in ("ALIGNING", "TRACKING", "AVOIDING")
    ]
    handles.append(
        Line2D([], [], color="tab:orange", marker="x", linestyle="none", label="intermediary goal")
    )
    handles.append(Line2D([], [], color="tab:green", marker="*", linestyle="none", label="goal"))
    axes.legend(handles=handles, loc="best", fontsize="small")
    return save_world_figure(
        figure,
        axes,
        f"pronav demo: {world_name} ({mode}): {result.result} in {result.time:.1f} s, "
        f"path {result.path_length:.1f} m, clearance {result.min_clearance:.2f} m",
        result.figure,
    )


class Nodes:
    """The demo's node processes, stopped in the order that loses nothing."""

    def __init__(self) -> None:
        self.processes: dict[str, NodeProcess] = {}

    def check_alive(self) -> None:
        for name, process in self.processes.items():
            if not process.running():
                raise DemoError(
                    f"{name} exited with status {process.process.returncode}:\n"
                    + _tail(process.log())
                )

    def stop(self) -> dict[str, int]:
        """Controller first (zero Twist), then the recorder (bag closed), then the simulator."""
        order = ("controller", "recorder", "simulator", "viewer")
        return {name: self.processes[name].stop() for name in order if name in self.processes}


def progress(message: str) -> None:
    """A line of `pronav demo`'s progress, printed at once."""
    print(f"pronav demo: {message}", flush=True)


def _tail(text: str, lines: int = 15) -> str:
    return "\n".join(text.splitlines()[-lines:])


@dataclass
class _Drive:
    """How the drive to the goal ended: outcome, contacts, its sim times and wall time."""

    outcome: str
    collisions: list[str]
    start_time: float
    end_time: float
    wall_time: float


def _start_nodes(
    nodes: Nodes,
    world: World,
    world_path: Path,
    mode: str | None,
    run_dir: Path,
    env: dict[str, str],
    foxglove_port: int | None,
) -> bool:
    """Start the recorder (if installed), controller, viewer (with a port) and simulator.

    Returns whether the recorder runs.
    """
    logs = run_dir / "logs"
    params_file = write_parameters_file(
        logs / "controller.yaml", CONTROLLER_NODE, controller_parameters_for(world, mode)
    )
    recording = find_executable("recorder") is not None
    if recording:
        nodes.processes["recorder"] = start_node(
            "recorder", {"use_sim_time": True, "output": str(run_dir / "bag")}, env, logs
        )
    nodes.processes["controller"] = start_node("controller", {}, env, logs, params_file)
    simulator = simulator_parameters_for(world_path)
    if foxglove_port is not None:
        nodes.processes["viewer"] = start_node(
            "viewer", {"use_sim_time": True, "port": foxglove_port}, env, logs
        )
        simulator["real_time_factor"] = WATCHED_REAL_TIME_FACTOR
    nodes.processes["simulator"] = start_node("simulator", simulator, env, logs)
    return recording


def _wait_until_ready(monitor: DemoMonitor, nodes: Nodes, recording: bool, logs: Path) -> None:
    """Spin until the nodes publish, subscribe and match the goal; DemoError if they do not."""
    observed, graph = monitor.observed, monitor.node
    ready = monitor.spin_until(
        lambda: (
            bool(observed.times)
            and observed.state is not None
            and diagnostics.inputs_fresh(monitor.diagnostics, FRESH)
            and all(subscribed(graph, topic, names) for topic, names in SUBSCRIBERS.items())
            and (
                not recording
                or all(subscribed(graph, topic, (RECORDER_NODE,)) for topic in RECORDED_TOPICS)
            )
            and goal_matched(monitor)
        ),
        STARTUP_TIMEOUT,
        nodes.check_alive,
    )
    # a subscription is in the graph before its publishers have matched it: a few more
    # (idle, lockstep_timeout apart) simulator steps, and the recorder has every message
    seen = len(observed.times)
    ready = ready and monitor.spin_until(
        lambda: len(observed.times) >= seen + SETTLING_STEPS,
        STARTUP_TIMEOUT,
        nodes.check_alive,
    )
    if not ready:
        raise DemoError(f"the nodes did not come up within {STARTUP_TIMEOUT:g} s; logs in {logs}")


def _drive(
    monitor: DemoMonitor, nodes: Nodes, world: World, timeout: float | None, started: float
) -> _Drive:
    """Send the world's goal and spin until REACHED, FAILED, a collision or the timeout."""
    observed, goal = monitor.observed, world.robot().goal
    assert goal is not None  # run_demo refuses a world without one
    # with a goal the controller publishes diagnostics at every step: not needed here
    monitor.node.destroy_subscription(monitor.diagnostics_subscription)
    states_before = len(observed.states)
    start_time = observed.times[-1]
    wall_start = time.monotonic()
    monitor.send_goal(goal.x, goal.y)
    progress(f"nodes up in {wall_start - started:.1f} s; goal ({goal.x:g}, {goal.y:g}) sent")
    wall_timeout = timeout if timeout is not None else max(120.0, 2.0 * world.timeout)
    final = {NavState.REACHED.value, NavState.FAILED.value}
    monitor.spin_until(
        lambda: (
            any(state in final for state in observed.states[states_before:])
            or bool(monitor.collisions)
            or observed.times[-1] - start_time > world.timeout
        ),
        wall_timeout,
        nodes.check_alive,
    )
    reached = (state for state in observed.states[states_before:] if state in final)
    outcome = "COLLISION" if monitor.collisions else next(reached, "TIMEOUT")
    wall_time = time.monotonic() - wall_start
    progress(f"{outcome} after {wall_time:.1f} s; stopping the nodes")
    return _Drive(outcome, list(monitor.collisions), start_time, observed.times[-1], wall_time)


def run_demo(
    world_path: Path,
    mode: str | None,
    output: Path,
    timeout: float | None,
    foxglove_port: int | None = None,
) -> tuple[DemoResult, Observed, World]:
    """Run the world's robot to its goal over DDS; the result, what was seen and the world.

    With `foxglove_port` the viewer serves the run there and the simulator runs at real time.
    """
    world = load_world(world_path)
    if world.robot().goal is None:
        raise DemoError(f"{world_path}: the world has no goal to send")
    run_dir = output / f"{world_path.stem}_{datetime.now().strftime('%Y%m%d_%H%M%S')}"
    logs = run_dir / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    with private_domain() as domain_id:
        env = domain_environment(domain_id)
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        nodes = Nodes()
        monitor = DemoMonitor(domain_id)
        try:
            recording = _start_nodes(nodes, world, world_path, mode, run_dir, env, foxglove_port)
            progress(f"starting {', '.join(nodes.processes)} on ROS_DOMAIN_ID {domain_id}")
            _wait_until_ready(monitor, nodes, recording, logs)
            drive = _drive(monitor, nodes, world, timeout, started)
        finally:
            statuses = nodes.stop()
            monitor.close()
    observed, bag = monitor.observed, run_dir / "bag"
    xy = np.asarray(observed.xy, dtype=np.float64).reshape(-1, 2)
    result = DemoResult(
        result=drive.outcome,
        time=drive.end_time - drive.start_time,
        path_length=path_length(xy),
        min_clearance=min_clearance(world, xy),
        collisions=drive.collisions,
        bag=bag if recording and bag.exists() else None,
        figure=run_dir / f"{world_path.stem}.png",
        logs=logs,
        wall_time=drive.wall_time,
    )
    failed = {name: status for name, status in statuses.items() if status != 0}
    if failed:
        raise DemoError(f"nodes did not stop cleanly: {failed}; logs in {logs}")
    return result, observed, world


USER_ERRORS = (WorldFileError, DemoError, LauncherError)
"""A bad world file, nodes that did not start or stop."""


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "demo",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "world",
        nargs="?",
        type=Path,
        default=DEFAULT_WORLD,
        help=f"world file (default {DEFAULT_WORLD})",
    )
    parser.add_argument(
        "--mode",
        choices=AVOIDANCE_MODES,
        default=None,
        help="avoidance_mode of the controller (default: the navigator's)",
    )
    parser.add_argument(
        "--output",
        type=Path,
        default=DEFAULT_OUTPUT,
        help=f"folder for the run's bag, figure and logs (default {DEFAULT_OUTPUT})",
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="wall-clock seconds before giving up (default max(120, 2 x the world's timeout))",
    )
    parser.add_argument(
        "--foxglove",
        action="store_true",
        help="serve the run to Foxglove (the viewer node) and run the simulator at real time",
    )
    parser.add_argument(
        "--port",
        type=int,
        default=FOXGLOVE_PORT,
        help=f"port of the Foxglove WebSocket server with --foxglove (default {FOXGLOVE_PORT})",
    )
    parser.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    """Exit status 0 when the goal is REACHED (every robot's in a world of several), 1
    otherwise, 2 when the demo could not run."""
    port = args.port if args.foxglove else None
    if port is not None:
        print(
            f"pronav demo: serving the run to Foxglove on ws://127.0.0.1:{port} "
            "(layout: config/foxglove_layout.json)",
            flush=True,
        )
    try:
        world = load_world(args.world)
        if len(world.robots) > 1:
            if port is not None:
                raise DemoError("--foxglove shows one robot: a world of several has no view yet")
            # the fleet's probe (pronav_bench) is imported only for a fleet
            from pronav_bench.cli.fleet_demo import print_fleet, run_fleet_demo

            fleet = run_fleet_demo(args.world, world, args.mode, args.output, args.timeout)
            print_fleet(fleet, str(args.world))
            if fleet.collided:
                print(f"pronav demo: collision: {', '.join(fleet.collided)}", file=sys.stderr)
            return 0 if fleet.succeeded else 1
        result, observed, world = run_demo(
            args.world, args.mode, args.output, args.timeout, foxglove_port=port
        )
    except (WorldFileError, DemoError, LauncherError) as error:
        print(f"pronav demo: {error}", file=sys.stderr)
        return 2
    mode = args.mode or str(controller_parameters_for(world)["avoidance_mode"])
    progress(f"nodes stopped; drawing {result.figure.name}")
    draw_run(world, observed, result, str(args.world), mode)
    bag = str(result.bag) if result.bag is not None else "none (recorder not installed)"
    speedup = result.time / result.wall_time if result.wall_time > 0 else math.nan
    print(f"pronav demo: {args.world} (avoidance_mode {mode})")
    print(f"  result         {result.result}")
    print(
        f"  time           {result.time:.2f} s sim time, goal to {result.result} "
        f"({result.wall_time:.1f} s wall: {speedup:.1f}x real time)"
    )
    print(f"  path length    {result.path_length:.2f} m")
    print(f"  min clearance  {result.min_clearance:.3f} m")
    print(f"  collisions     {'; '.join(result.collisions) if result.collisions else 'none'}")
    print(f"  bag            {bag}")
    print(f"  figure         {result.figure}")
    print(f"  logs           {result.logs}")
    return 0 if result.result == NavState.REACHED.value else 1
