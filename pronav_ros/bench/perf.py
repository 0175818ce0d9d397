"""`pronav bench --perf`: how fast the navigator, the engine and the nodes are, machine noted.

Parts (each reports the median and the 99th percentile where it samples):
- navigator: the navigator's work per control step (observing the step's new scan plus the
  step), both avoidance modes, scans of 360, 1081 and 2000 beams, closed loop in a seeded
  clutter of 300 circles (sim_node.perf.clutter_world), four goals; NAVIGATOR_RUNS runs of
  every case, taken in turn: the median is the median of the runs' medians (a burst of a busy
  host moves one run, not the figure), the 99th percentile is over all samples;
- engine: one engine step plus a 1081-beam scan against 300 circles (sim_node.perf), and among
  25 moving circles (sim_node.perf.moving_world), measured in turn in the same run: the moving
  figure's median over the static one's is reported beside it;
- latency: odometry-to-cmd_vel over DDS of the real `controller` node (control_frequency 0,
  1081-beam scans arriving every other odometry, the clutter world's robot driven by its
  commands, a new goal sent before each is reached) and, interleaved in the same run, of a bare
  rclpy relay (pronav_ros.bench.relay); a probe publishes one odometry, waits for the answer,
  then publishes the scan of that instant (a laser publishes at the end of its sweep, after the
  odometry of its stamp) and idles to the next period of ODOMETRY_RATE; the ratio of the
  medians;
- lockstep: `simulator` (real_time_factor 0) and `controller` processes over DDS, the forest
  world's goal sent on goal_pose, sim time over wall time from the goal to REACHED or FAILED,
  LOCKSTEP_RUNS runs (the world reset before each): the median and the lowest;
- barn: wall time of the whole BARN suite (300 worlds) with the default controller and workers;
- dynabarn: the same for the DynaBARN suite (60 worlds of moving cylinders).
The DDS parts run on a private ROS_DOMAIN_ID (pronav_ros.cli.launcher), never on the user's.
"""

from __future__ import annotations

import dataclasses
import math
import os
import platform
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from pronav_core.controllers import DEFAULT_CONTROLLER, config_for_robot
from pronav_core.navigation.navigator import Navigator
from pronav_core.types import Command, FloatArray, Goal, Observation, StepResult
from pronav_ros.bench.runner import default_workers, run_bench
from pronav_ros.bench.suites import Case, barn_suite, dynabarn_suite
from sim_node import perf as engine_perf
from sim_node.engine import Engine
from sim_node.episode import run_episode

PARTS = ("navigator", "engine", "latency", "lockstep", "barn", "dynabarn")
ENGINE_MOVING_CIRCLES = 25
ENGINE_RUNS = 3  # static and moving measured in turn, each median the median of runs
NAVIGATOR_BEAMS = (360, 1081, 2000)
NAVIGATOR_MODES = ("paper", "family")
NAVIGATOR_GOALS = (Goal(-15.0, 0.0), Goal(14.0, 14.0), Goal(0.0, -15.0), Goal(-12.0, 12.0))
NAVIGATOR_TIMEOUT = 30.0  # s of sim time per goal
NAVIGATOR_RUNS = 3
LATENCY_SAMPLES = 1000
LATENCY_WARMUP = 50
ODOMETRY_RATE = 100.0  # Hz of the probe's odometry (robots publish it at 20-100 Hz)
ANSWER_TIMEOUT = 1.0  # s a probe waits for a cmd_vel before it counts a loss
LOCKSTEP_WORLD = engine_perf.WORLDS_DIR / "forest.yaml"
LOCKSTEP_WALL_LIMIT = 300.0  # s per run
LOCKSTEP_RUNS = 5
LOCKSTEP_POLL = 0.05  # wall seconds between two looks of the probe at the lockstep loop
DRAIN_CALLS = 8


class PerfError(RuntimeError):
    """A DDS measurement could not run: a node did not start, discover or answer."""


def machine() -> dict[str, Any]:
    """CPU model, cores, Python, numpy and platform of this machine."""
    model = platform.processor() or "unknown"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {
        "cpu": model,
        "cores": os.cpu_count(),
        "usable_cores": usable,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
    }


def stats(samples: FloatArray) -> dict[str, float]:
    """Median, 99th percentile, mean (ms) and the sample count of durations in seconds."""
    ms = np.asarray(samples, dtype=np.float64) * 1e3
    return {
        "median_ms": float(np.median(ms)),
        "p99_ms": float(np.percentile(ms, 99)),
        "mean_ms": float(np.mean(ms)),
        "samples": int(ms.size),
    }


class _Timed:
    """A controller whose every control step is timed: observing a new scan plus the step
    (perf_counter around the inner calls only)."""

    def __init__(self, inner: Navigator) -> None:
        self.inner = inner
        self.samples: list[float] = []
        self._observing = 0.0

    def reset(self) -> None:
        self.inner.reset()

    def observe_scan(self, observation: Observation) -> None:
        start = time.perf_counter()
        self.inner.observe_scan(observation)
        self._observing = time.perf_counter() - start

    def step(self, observation: Observation) -> StepResult:
        start = time.perf_counter()
        result = self.inner.step(observation)
        self.samples.append(time.perf_counter() - start + self._observing)
        self._observing = 0.0
        return result


def navigator_step(beams: int, mode: str) -> FloatArray:
    """Seconds per navigator step over closed-loop runs to NAVIGATOR_GOALS in the clutter world."""
    world = engine_perf.clutter_world(beams=beams, circles=300)
    limits = world.robot_limits()
    timed = _Timed(Navigator(config_for_robot(limits, mode)))
    for goal in NAVIGATOR_GOALS:
        robot = dataclasses.replace(world.robot(), goal=goal)
        run_episode(dataclasses.replace(world, robots=(robot,), timeout=NAVIGATOR_TIMEOUT), timed)
    return np.asarray(timed.samples)


def navigator_figures(runs: int = NAVIGATOR_RUNS) -> dict[str, dict[str, dict[str, Any]]]:
    """Per mode and beam count: stats over all samples of `runs` runs of navigator_step, with
    the median of the runs' medians as median_ms (module doc) and the runs' medians."""
    cases = [(mode, beams) for mode in NAVIGATOR_MODES for beams in NAVIGATOR_BEAMS]
    samples: dict[tuple[str, int], list[FloatArray]] = {case: [] for case in cases}
    for _ in range(runs):  # each case's runs spread over the whole measurement
        for mode, beams in cases:
            samples[mode, beams].append(navigator_step(beams, mode))
    figures: dict[str, dict[str, dict[str, Any]]] = {mode: {} for mode in NAVIGATOR_MODES}
    for (mode, beams), run_samples in samples.items():
        run_medians = [float(np.median(run)) * 1e3 for run in run_samples]
        figures[mode][str(beams)] = {
            **stats(np.concatenate(run_samples)),
            "median_ms": float(np.median(run_medians)),
            "run_medians_ms": run_medians,
        }
    return figures


@contextmanager
def _dds_session(env: Mapping[str, str], domain: int, name: str) -> Iterator[Any]:
    """An rclpy context and node of this process on `domain`, discovery kept to this machine."""
    import rclpy
    from rclpy.context import Context
    from rclpy.utilities import try_shutdown

    saved = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE")
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node(name, context=context)
    try:
        yield node
    finally:
        node.destroy_node()
        try_shutdown(context=context)
        if saved is None:
            os.environ.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
        else:
            os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = saved


def _spin_until(executor: Any, done: Any, timeout: float) -> bool:
    deadline = time.perf_counter() + timeout
    while not done():
        remaining = deadline - time.perf_counter()
        if remaining <= 0.0:
            return False
        executor.spin_once(timeout_sec=min(remaining, 0.05))
    return True


def latency(samples: int = LATENCY_SAMPLES) -> dict[str, Any]:
    """Odometry-to-cmd_vel latency of the controller node and of a bare relay, interleaved."""
    from geometry_msgs.msg import PoseStamped, Twist
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import (
        DurabilityPolicy,
        QoSProfile,
        ReliabilityPolicy,
        qos_profile_sensor_data,
    )
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String

    from pronav_ros.cli import launcher
    from pronav_ros.conversions import odometry_message, scan_message

    world = engine_perf.clutter_world(beams=1081, circles=300)
    goals = NAVIGATOR_GOALS
    world = dataclasses.replace(world, robots=(dataclasses.replace(world.robot(), goal=goals[0]),))
    engine = Engine(world)
    parameters = launcher.controller_parameters_for(world)
    parameters.update(use_sim_time=False, control_frequency=0.0)
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
    )
    with launcher.private_domain() as domain, tempfile.TemporaryDirectory() as logs:
        env = launcher.domain_environment(domain)
        controller = launcher.start_node("controller", parameters, env, Path(logs))
        relay = launcher.NodeProcess(
            "relay",
            [sys.executable, "-m", "pronav_ros.bench.relay", "--ros-args", "-r", "__ns:=/relay"],
            env,
            Path(logs) / "relay.log",
        )
        try:
            with _dds_session(env, domain, "pronav_perf_probe") as node:
                answers = {"controller": 0, "relay": 0}
                last: dict[str, Command] = {}
                states: list[str] = []

                def on_command(key: str) -> Any:
                    def callback(message: Twist) -> None:
                        answers[key] += 1
                        last[key] = Command(message.linear.x, message.angular.z)

                    return callback

                odom_pub = node.create_publisher(Odometry, "odom", reliable)
                relay_pub = node.create_publisher(Odometry, "/relay/odom", reliable)
                scan_pub = node.create_publisher(LaserScan, "scan", qos_profile_sensor_data)
                goal_pub = node.create_publisher(PoseStamped, "goal_pose", reliable)
                node.create_subscription(Twist, "cmd_vel", on_command("controller"), reliable)
                node.create_subscription(Twist, "/relay/cmd_vel", on_command("relay"), reliable)
                node.create_subscription(
                    String, "/pronav_controller/state", lambda m: states.append(m.data), latched
                )
                executor = SingleThreadedExecutor(context=node.context)
                executor.add_node(node)

                def discovered() -> bool:
                    return bool(
                        odom_pub.get_subscription_count() > 0
                        and relay_pub.get_subscription_count() > 0
                        and scan_pub.get_subscription_count() > 0
                        and goal_pub.get_subscription_count() > 0
                        and node.count_publishers("cmd_vel") > 0
                        and node.count_publishers("/relay/cmd_vel") > 0
                    )

                if not _spin_until(executor, discovered, 30.0):
                    raise PerfError(
                        "controller or relay not discovered within 30 s:\n"
                        + controller.log()[-2000:]
                        + relay.log()[-2000:]
                    )

                def stamp() -> Any:
                    return node.get_clock().now().to_msg()

                pose_msg = PoseStamped()
                pose_msg.header.frame_id = "odom"
                pose_msg.pose.orientation.w = 1.0
                goal_index = -1
                timings: dict[str, list[float]] = {"controller": [], "relay": []}
                losses = {"controller": 0, "relay": 0}
                for index in range(samples + LATENCY_WARMUP):
                    period_end = time.perf_counter() + 1.0 / ODOMETRY_RATE
                    now = stamp()
                    odometry = odometry_message(
                        engine.pose(), engine.velocity(), now, "odom", "base_link"
                    )
                    order = ("controller", "relay") if index % 2 == 0 else ("relay", "controller")
                    for key in order:
                        publisher = odom_pub if key == "controller" else relay_pub
                        before = answers[key]
                        start = time.perf_counter()
                        publisher.publish(odometry)
                        answered = _spin_until(
                            executor, lambda k=key, b=before: answers[k] > b, ANSWER_TIMEOUT
                        )
                        elapsed = time.perf_counter() - start
                        if index >= LATENCY_WARMUP:
                            if answered:
                                timings[key].append(elapsed)
                            else:
                                losses[key] += 1
                    if index % 2 == 0:
                        scan_pub.publish(scan_message(engine.scan(), now, "base_link", 0.025))
                    # The next goal before this one is reached, so every odometry is answered.
                    pose = engine.pose()
                    goal = goals[goal_index % len(goals)]
                    if goal_index < 0 or math.hypot(goal.x - pose.x, goal.y - pose.y) < 3.0:
                        goal_index += 1
                        goal = goals[goal_index % len(goals)]
                        pose_msg.header.stamp = now
                        pose_msg.pose.position.x, pose_msg.pose.position.y = goal.x, goal.y
                        goal_pub.publish(pose_msg)
                    engine.step(
                        {"robot": last.get("controller", Command(0.0, 0.0))}, 1.0 / ODOMETRY_RATE
                    )
                    _spin_until(executor, lambda: False, period_end - time.perf_counter())
        finally:
            controller_status = controller.stop()
            relay.stop()
    if not timings["controller"] or not timings["relay"]:
        raise PerfError(f"no answers (losses {losses}); controller exit {controller_status}")
    ctrl = stats(np.asarray(timings["controller"]))
    bare = stats(np.asarray(timings["relay"]))
    return {
        "controller": ctrl,
        "relay": bare,
        "losses": losses,
        "ratio_median": ctrl["median_ms"] / bare["median_ms"],
        "ratio_p99": ctrl["p99_ms"] / bare["p99_ms"],
        "controller_states": sorted(set(states)),
        "beams": 1081,
    }


def lockstep(world_file: Path = LOCKSTEP_WORLD, runs: int = LOCKSTEP_RUNS) -> dict[str, Any]:
    """Sim time over wall time of simulator + controller over DDS in lockstep, goal to the end.

    `runs` runs of the world's goal, the world reset (~/reset) before each; the median and the
    lowest factor. The probe keeps out of the loop's way: it reads the newest /clock (best
    effort, depth 1) only every LOCKSTEP_POLL wall seconds instead of waking for each step, and
    once more on seeing REACHED or FAILED, which the simulator follows with one more step (the
    controller's final zero): the sim time counts at most that step too many.
    """
    from geometry_msgs.msg import PoseStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String
    from std_srvs.srv import Empty

    from pronav_ros.cli import launcher
    from sim_node.world import load_world

    world = load_world(world_file)
    goal = world.robot().goal
    if goal is None:
        raise PerfError(f"{world_file}: the lockstep world needs a goal")
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
    )
    newest = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
    results: list[dict[str, Any]] = []
    with launcher.private_domain() as domain, tempfile.TemporaryDirectory() as logs:
        env = launcher.domain_environment(domain)
        simulator = launcher.start_node(
            "simulator", launcher.simulator_parameters_for(world_file), env, Path(logs)
        )
        controller = launcher.start_node(
            "controller", launcher.controller_parameters_for(world), env, Path(logs)
        )
        try:
            with _dds_session(env, domain, "pronav_perf_lockstep") as node:
                clock = {"sim": math.nan}
                states: list[str] = []

                def on_clock(message: Clock) -> None:
                    clock["sim"] = message.clock.sec + 1e-9 * message.clock.nanosec

                node.create_subscription(Clock, "/clock", on_clock, newest)
                node.create_subscription(
                    String, "/pronav_controller/state", lambda m: states.append(m.data), latched
                )
                goal_pub = node.create_publisher(PoseStamped, "goal_pose", reliable)
                reset = node.create_client(Empty, "/pronav_simulator/reset")
                executor = SingleThreadedExecutor(context=node.context)
                executor.add_node(node)
                ready = _spin_until(
                    executor,
                    lambda: (
                        goal_pub.get_subscription_count() > 0
                        and math.isfinite(clock["sim"])
                        and reset.service_is_ready()
                    ),
                    30.0,
                )
                if not ready:
                    raise PerfError(
                        "simulator or controller not up within 30 s:\n"
                        + simulator.log()[-2000:]
                        + controller.log()[-2000:]
                    )
                message = PoseStamped()
                message.header.frame_id = "odom"
                message.pose.position.x, message.pose.position.y = goal.x, goal.y
                message.pose.orientation.w = 1.0
                for _ in range(runs):
                    if not _spin_until(executor, reset.call_async(Empty.Request()).done, 10.0):
                        raise PerfError("the simulator did not reset within 10 s")
                    clock["sim"] = math.nan
                    _spin_until(executor, lambda: clock["sim"] < 1.0, 10.0)
                    seen = len(states)
                    sim_start = clock["sim"]
                    wall_start = time.perf_counter()
                    goal_pub.publish(message)

                    def ended(seen: int = seen) -> bool:
                        return any(state in ("REACHED", "FAILED") for state in states[seen:])

                    while not ended() and time.perf_counter() - wall_start < LOCKSTEP_WALL_LIMIT:
                        time.sleep(LOCKSTEP_POLL)
                        _drain(executor)
                    wall = time.perf_counter() - wall_start
                    _drain(executor)
                    sim = clock["sim"] - sim_start
                    results.append(
                        {
                            "final_state": states[-1] if ended() else "",
                            "sim_time_s": sim,
                            "wall_time_s": wall,
                            "real_time_factor": sim / wall,
                        }
                    )
        finally:
            controller.stop()
            simulator.stop()
    factors = [run["real_time_factor"] for run in results]
    return {
        "world": str(world_file.name),
        "runs": results,
        "finished": all(run["final_state"] for run in results),
        "final_state": ",".join(sorted({run["final_state"] for run in results})),
        "sim_time_s": sum(run["sim_time_s"] for run in results),
        "wall_time_s": sum(run["wall_time_s"] for run in results),
        "real_time_factor": float(np.median(factors)),
        "lowest_factor": min(factors),
    }


def _drain(executor: Any) -> None:
    """Run the callbacks that are ready now, without waiting: the probe has two subscriptions
    (the newest /clock, the state) and a service client, so DRAIN_CALLS spins cover them."""
    for _ in range(DRAIN_CALLS):
        executor.spin_once(timeout_sec=0.0)


def engine_figures(runs: int = ENGINE_RUNS) -> dict[str, dict[str, Any]]:
    """The engine step plus a 1081-beam scan among 300 still circles and among 25 moving ones,
    `runs` runs of each in turn; the moving median over the static one in the same run."""
    static: list[FloatArray] = []
    moving: list[FloatArray] = []
    for _ in range(runs):
        static.append(engine_perf.measure_engine_step(1081, 300))
        moving.append(engine_perf.measure_engine_step(1081, moving=ENGINE_MOVING_CIRCLES))

    def figure(samples: list[FloatArray]) -> dict[str, Any]:
        run_medians = [float(np.median(run)) * 1e3 for run in samples]
        return {
            **stats(np.concatenate(samples)),
            "median_ms": float(np.median(run_medians)),
            "run_medians_ms": run_medians,
        }

    still, motion = figure(static), figure(moving)
    return {
        "engine_step": {**still, "beams": 1081, "circles": 300},
        "engine_moving_step": {
            **motion,
            "beams": 1081,
            "moving_circles": ENGINE_MOVING_CIRCLES,
            "ratio_to_static": motion["median_ms"] / still["median_ms"],
        },
    }


def barn_wall_time(workers: int | None = None, progress: bool = True) -> dict[str, Any]:
    """Wall time of the whole BARN suite with the default controller and workers."""
    return suite_wall_time(barn_suite(), workers, progress)


def dynabarn_wall_time(workers: int | None = None, progress: bool = True) -> dict[str, Any]:
    """Wall time of the whole DynaBARN suite with the default controller and workers."""
    return suite_wall_time(dynabarn_suite(), workers, progress)


def suite_wall_time(
    cases: list[Case], workers: int | None = None, progress: bool = True
) -> dict[str, Any]:
    """Wall time of a suite with the default controller and `workers` (default: per core)."""
    count = workers or default_workers()
    start = time.perf_counter()
    records = run_bench(cases, [DEFAULT_CONTROLLER], workers=count, progress=progress)
    wall = time.perf_counter() - start
    return {
        "controller": DEFAULT_CONTROLLER,
        "worlds": len(cases),
        "workers": count,
        "wall_time_s": wall,
        "success_rate": sum(r.success for r in records) / len(records),
    }


def measure(
    parts: Sequence[str], *, workers: int | None = None, progress: bool = True
) -> dict[str, Any]:
    """The figures of the given PARTS, with the machine."""
    figures: dict[str, Any] = {"machine": machine()}
    if "navigator" in parts:
        figures["navigator_step"] = navigator_figures()
    if "engine" in parts:
        figures.update(engine_figures())
    if "latency" in parts:
        figures["latency"] = latency()
    if "lockstep" in parts:
        figures["lockstep"] = lockstep()
    if "barn" in parts:
        figures["barn_suite"] = barn_wall_time(workers, progress)
    if "dynabarn" in parts:
        figures["dynabarn_suite"] = dynabarn_wall_time(workers, progress)
    return figures


def markdown(figures: Mapping[str, Any]) -> str:
    """The figures as markdown: the machine, then one table per part measured."""
    m = figures["machine"]
    lines = [
        f"Machine: {m['cpu']}, {m['cores']} cores ({m['usable_cores']} usable), "
        f"Python {m['python']}, numpy {m['numpy']}, {m['platform']}",
        "",
    ]
    if "navigator_step" in figures:
        lines += [
            "| navigator step | beams | median (ms) | runs' medians (ms) | p99 (ms) | samples |",
            "|---|---|---|---|---|---|",
        ]
        for mode, by_beams in figures["navigator_step"].items():
            for beams, s in by_beams.items():
                runs = ", ".join(f"{median:.3f}" for median in s["run_medians_ms"])
                lines.append(
                    f"| {mode} | {beams} | {s['median_ms']:.3f} | {runs} | "
                    f"{s['p99_ms']:.3f} | {s['samples']} |"
                )
        lines.append("")
    if "engine_step" in figures:
        s = figures["engine_step"]
        lines += [
            "| engine step + scan | median (ms) | p99 (ms) | samples |",
            "|---|---|---|---|",
            f"| {s['beams']} beams, {s['circles']} circles | {s['median_ms']:.3f} | "
            f"{s['p99_ms']:.3f} | {s['samples']} |",
        ]
        if "engine_moving_step" in figures:
            m = figures["engine_moving_step"]
            lines.append(
                f"| {m['beams']} beams, {m['moving_circles']} moving circles | "
                f"{m['median_ms']:.3f} ({m['ratio_to_static']:.2f} x the still clutter) | "
                f"{m['p99_ms']:.3f} | {m['samples']} |"
            )
        lines.append("")
    if "latency" in figures:
        s = figures["latency"]
        lines += [
            "| odom -> cmd_vel over DDS | median (ms) | p99 (ms) | samples | lost |",
            "|---|---|---|---|---|",
        ]
        for key in ("controller", "relay"):
            lines.append(
                f"| {key} | {s[key]['median_ms']:.3f} | {s[key]['p99_ms']:.3f} | "
                f"{s[key]['samples']} | {s['losses'][key]} |"
            )
        lines += [
            f"| ratio controller / relay | {s['ratio_median']:.2f} | {s['ratio_p99']:.2f} | | |",
            "",
        ]
    if "lockstep" in figures:
        s = figures["lockstep"]
        factors = ", ".join(f"{run['real_time_factor']:.1f}" for run in s["runs"])
        lines += [
            "| lockstep closed loop over DDS | runs | sim time (s) | wall time (s) | "
            "real-time factor: median (lowest) | per run | end |",
            "|---|---|---|---|---|---|---|",
            f"| {s['world']} | {len(s['runs'])} | {s['sim_time_s']:.1f} | "
            f"{s['wall_time_s']:.1f} | {s['real_time_factor']:.1f} "
            f"({s['lowest_factor']:.1f}) | {factors} | {s['final_state']} |",
            "",
        ]
    for key, title in (("barn_suite", "BARN suite"), ("dynabarn_suite", "DynaBARN suite")):
        if key not in figures:
            continue
        s = figures[key]
        lines += [
            f"| {title} | worlds | workers | wall time (s) | success |",
            "|---|---|---|---|---|",
            f"| {s['controller']} | {s['worlds']} | {s['workers']} | "
            f"{s['wall_time_s']:.1f} | {100 * s['success_rate']:.1f} % |",
            "",
        ]
    return "\n".join(lines)
