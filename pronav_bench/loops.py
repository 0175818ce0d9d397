"""Closed loops over DDS: the `simulator` and `controller` processes, one robot or a fleet.

- lockstep: the simulator in lockstep (real_time_factor 0) and one controller on the forest
  world, its goal sent on goal_pose. It gives sim time over wall time from the goal to REACHED
  or FAILED, over LOCKSTEP_RUNS runs (the world reset before each), and the CPU each process
  used per sim second. A first run warms the nodes up (the kernels' first calls, the first
  goal's allocations) and is kept in the figures apart, not counted.
  The probe keeps out of the loop's way. It listens to no controller's diagnostics once the
  loop is up: a listener makes a controller publish them at every step (the recorder's case).
  It reads the newest /clock (best effort, depth 1) only every POLL wall seconds, not at each
  step, and once more on seeing REACHED or FAILED. The wall time ends at the source timestamp
  of that state (when the controller published it), so the probe's POLL does not count. An
  idle controller leaves the simulator at real time, so the sim time counts at most POLL too
  many sim seconds.
- fleet: one simulator with the ten robots of worlds/fleet10.yaml and ten controller processes
  (namespaced /r1 ... /r10, sim time, control_frequency 0).
  In lockstep it gives the real-time factor from the goals until every robot ended (sent once
  every controller had odometry), the median of FLEET_LOCKSTEP_RUNS runs from the start. It
  lists the robots the simulator reported touching something and the controllers that went
  STALE meanwhile (a slow loop must not make any). Then each robot is sent back to its start
  and the simulator killed: every controller must go STALE (a dead simulator is still caught).
  At real time (a new simulator, real_time_factor 1) a sample is each odometry message's answer
  while its robot drives: the first cmd_vel of its robot sent after it. Both are timed by their
  DDS source timestamps (when the simulator and the controller published them, on this
  machine's clock). So the probe's own delays and the order in which it takes two topics'
  messages do not count; one not answered before the next odometry counts as later than a step.
  Both phases give the CPU per robot and sim second of the simulator and of a controller.

The nodes run on the executor chosen (PRONAV_EXECUTOR, pronav_ros.node_runner).
"""

from __future__ import annotations

import math
import signal
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from std_srvs.srv import Empty

from pronav_bench import engine_perf
from pronav_bench.dds import PerfError, Probe, cpu_seconds, probe_session, with_executor
from pronav_bench.perf import stats
from pronav_core.types import Goal
from pronav_ros.cli import launcher
from pronav_ros.diagnostics import diagnostics_values, inputs_fresh
from pronav_ros.parameters import ParameterValue
from sim_node.world import World, load_world

LOCKSTEP_WORLD = engine_perf.WORLDS_DIR / "forest.yaml"
LOCKSTEP_RUNS = 5
LOCKSTEP_WALL_LIMIT = 300.0  # s per run
FLEET_WORLD = engine_perf.WORLDS_DIR / "fleet10.yaml"
FLEET_WALL_LIMIT = 300.0  # s of a lockstep run
FLEET_LOCKSTEP_RUNS = 3
FLEET_REAL_TIME = 20.0  # s of sim (and wall) time of the real-time phase
FLEET_KILL_WAIT = 10.0  # wall s the probe waits for every controller to see a killed simulator
SETTLE_AGE = 0.5  # s of node (sim) time: inputs this fresh at every controller before goals
POLL = 0.05  # wall seconds between two looks of the probe at a lockstep loop
ENDED = ("REACHED", "FAILED")
DRIVING = ("ALIGNING", "TRACKING", "AVOIDING")  # states in which every odometry is answered
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
NEWEST = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def goal_message(goal: Goal) -> PoseStamped:
    """A goal in the odometry frame, as RViz's "2D Goal Pose" sends it."""
    message = PoseStamped()
    message.header.frame_id = "odom"
    message.pose.position.x, message.pose.position.y = goal.x, goal.y
    message.pose.orientation.w = 1.0
    return message


class MessageInfo(TypedDict):
    """What rclpy passes a subscription callback of two arguments besides the message (the
    nanoseconds on the system clock)."""

    source_timestamp: int
    received_timestamp: int


WATCH_EXECUTOR = "single"
"""A LoopProbe's executor: rclpy's EventsExecutor passes no message info (a callback of two
arguments fails), and states and answers are timed by their source timestamps."""


@dataclass
class RobotWatch:
    """What the probe sees of one robot: its controller's states (and when), its goal topic."""

    name: str
    prefix: str  # "" for a lone robot, "/<name>" in a fleet
    states: list[tuple[float, str]] = field(default_factory=list)  # published at (s, time.time)
    odometry_sent: list[tuple[int, bool]] = field(default_factory=list)  # ns, robot driving
    commands_sent: list[int] = field(default_factory=list)  # ns
    inputs: dict[str, str] = field(default_factory=dict)  # the latest diagnostics' values
    collisions: list[str] = field(default_factory=list)  # the simulator's reports, in order

    def on_state(self, message: String, info: MessageInfo) -> None:
        self.states.append((1e-9 * info["source_timestamp"], message.data))

    def on_collision(self, message: String) -> None:
        self.collisions.append(message.data)

    def on_diagnostics(self, message: DiagnosticArray) -> None:
        self.inputs = diagnostics_values(message)

    def on_odometry(self, message: Odometry, info: MessageInfo) -> None:
        del message
        self.odometry_sent.append((info["source_timestamp"], self.state() in DRIVING))

    def on_command(self, message: Twist, info: MessageInfo) -> None:
        del message
        self.commands_sent.append(info["source_timestamp"])

    def answers(self) -> tuple[list[float], int]:
        """The seconds from each odometry sent while driving to its robot's first command sent
        after it, and how many odometry messages had none before the next was sent."""
        odometry = sorted(self.odometry_sent)
        commands = np.sort(np.asarray(self.commands_sent, dtype=np.int64))
        answers, late = [], 0
        for index, (sent, driving) in enumerate(odometry):
            if not driving:
                continue
            following = odometry[index + 1][0] if index + 1 < len(odometry) else math.inf
            first = int(np.searchsorted(commands, sent, side="right"))
            if first < commands.size and commands[first] < following:
                answers.append(1e-9 * float(commands[first] - sent))
            else:
                late += 1
        return answers, late

    def state(self) -> str:
        return self.states[-1][1] if self.states else ""

    def ended_since(self, mark: int) -> bool:
        return self.ended_at(mark) is not None

    def ended_at(self, mark: int) -> float | None:
        """When the first REACHED or FAILED since `mark` was published (None: not yet)."""
        return next((when for when, state in self.states[mark:] if state in ENDED), None)

    def stale_since(self, mark: int) -> list[float]:
        return [when for when, state in self.states[mark:] if state == "STALE"]


class LoopProbe:
    """The probe of a closed loop: the newest /clock, each robot's states and goal publisher,
    and (on request) each robot's odometry and commands; each controller's diagnostics only
    while settling."""

    def __init__(self, probe: Probe, world: World, fleet: bool) -> None:
        self.probe = probe
        node = probe.node
        self.clock = math.nan
        node.create_subscription(Clock, "/clock", self._on_clock, NEWEST)
        self.robots: dict[str, RobotWatch] = {}
        self.goals = {}
        for spec in world.robots:
            prefix = f"/{spec.name}" if fleet else ""
            watch = RobotWatch(spec.name, prefix)
            self.robots[spec.name] = watch
            node.create_subscription(
                String,
                f"{prefix}/pronav_controller/state",
                watch.on_state,  # type: ignore[arg-type]
                LATCHED,
            )
            node.create_subscription(String, f"{prefix}/collision", watch.on_collision, RELIABLE)
            # latched, as every goal pronav's tools send: a late subscriber still gets it
            self.goals[spec.name] = node.create_publisher(
                PoseStamped, f"{prefix}/goal_pose", LATCHED
            )
        self.reset = node.create_client(Empty, "/pronav_simulator/reset")

    def _on_clock(self, message: Clock) -> None:
        self.clock = message.clock.sec + 1e-9 * message.clock.nanosec

    def watch_commands(self) -> None:
        """Subscribe to every robot's odometry and cmd_vel (the real-time phase's answers).

        rclpy passes the message info to a callback of two arguments; its annotation names the
        one-argument form only, hence the ignores."""
        node = self.probe.node
        for watch in self.robots.values():
            node.create_subscription(
                Odometry,
                f"{watch.prefix}/odom",
                watch.on_odometry,  # type: ignore[arg-type]
                RELIABLE,
            )
            node.create_subscription(
                Twist,
                f"{watch.prefix}/cmd_vel",
                watch.on_command,  # type: ignore[arg-type]
                RELIABLE,
            )

    def ready(self) -> bool:
        return math.isfinite(self.clock) and all(
            publisher.get_subscription_count() > 0 for publisher in self.goals.values()
        )

    def settle(self, timeout: float) -> bool:
        """Wait until every controller's diagnostics (each second without a goal) show an
        odometry message and a scan younger than SETTLE_AGE: a goal then finds none without
        them (STALE: no scan received yet). The probe listens to the diagnostics meanwhile
        only: with a goal and a listener a controller publishes them at every step (the
        recorder's case), work that is not the loop's."""
        node = self.probe.node
        subscriptions = [
            node.create_subscription(
                DiagnosticArray,
                f"{watch.prefix}/pronav_controller/diagnostics",
                watch.on_diagnostics,
                RELIABLE,
            )
            for watch in self.robots.values()
        ]
        try:
            return self.probe.spin_until(
                lambda: all(inputs_fresh(w.inputs, SETTLE_AGE) for w in self.robots.values()),
                timeout,
            )
        finally:
            for subscription in subscriptions:
                node.destroy_subscription(subscription)

    def send_goals(self, goals: Mapping[str, Goal]) -> float:
        """Publish each robot's goal; when the first went out (s, time.time)."""
        sent = time.time()
        for name, goal in goals.items():
            self.goals[name].publish(goal_message(goal))
        return sent

    def marks(self) -> dict[str, int]:
        return {name: len(watch.states) for name, watch in self.robots.items()}

    def collided_since(self, marks: Mapping[str, int]) -> list[str]:
        """The robots the simulator reported touching something since `marks` (collision_marks)."""
        return [name for name, watch in self.robots.items() if watch.collisions[marks[name] :]]

    def collision_marks(self) -> dict[str, int]:
        return {name: len(watch.collisions) for name, watch in self.robots.items()}

    def all_ended(self, marks: Mapping[str, int]) -> bool:
        return all(watch.ended_since(marks[name]) for name, watch in self.robots.items())

    def run_until_ended(
        self, marks: Mapping[str, int], sent: float, wall_limit: float
    ) -> tuple[float, float]:
        """Look every POLL s until every robot ended (or `wall_limit`): (sim s, wall s).

        The wall time runs from `sent` (send_goals) to the last robot's end as its controller
        published it, not to when the probe looked."""
        sim_start = self.clock
        while not self.all_ended(marks) and time.time() - sent < wall_limit:
            time.sleep(POLL)
            self.probe.drain()
        self.probe.drain()
        ends = [watch.ended_at(marks[name]) for name, watch in self.robots.items()]
        known = [end for end in ends if end is not None]
        wall = max(known) - sent if len(known) == len(ends) else time.time() - sent
        return self.clock - sim_start, wall


@dataclass
class Nodes:
    """The loop's processes: the simulator and a controller per robot."""

    simulator: launcher.NodeProcess
    controllers: dict[str, launcher.NodeProcess]

    def cpu(self) -> tuple[float, float]:
        """CPU seconds used so far: the simulator's, all controllers' together."""
        return cpu_seconds(self.simulator.process.pid), sum(
            cpu_seconds(process.process.pid) for process in self.controllers.values()
        )

    def logs(self) -> str:
        return "".join(
            process.log()[-1500:] for process in (self.simulator, *self.controllers.values())
        )

    def stop(self) -> None:
        for process in self.controllers.values():
            process.stop()
        self.simulator.stop()


def start_simulator(
    world_file: Path, env: Mapping[str, str], logs: Path, **overrides: ParameterValue
) -> launcher.NodeProcess:
    return launcher.start_node(
        "simulator", {**launcher.simulator_parameters_for(world_file), **overrides}, env, logs
    )


def start_nodes(
    world_file: Path,
    world: World,
    env: Mapping[str, str],
    logs: Path,
    fleet: bool,
    avoidance_mode: str | None = None,
) -> Nodes:
    """The simulator (lockstep) and one controller per robot, namespaced in a fleet."""
    simulator = start_simulator(world_file, env, logs)
    controllers = {
        spec.name: launcher.start_node(
            "controller",
            launcher.controller_parameters_for(world, avoidance_mode, robot=spec.name),
            env,
            logs,
            namespace=f"/{spec.name}" if fleet else "",
        )
        for spec in world.robots
    }
    return Nodes(simulator, controllers)


def cpu_per_sim_second(
    before: tuple[float, float], after: tuple[float, float], sim: float, robots: int
) -> dict[str, float]:
    """CPU ms per sim second and robot of the simulator and of a controller between two reads."""
    simulator, controllers = (b - a for a, b in zip(before, after, strict=True))
    scale = 1e3 / (max(sim, 1e-9) * robots)
    return {
        "simulator_cpu_ms_per_sim_s_per_robot": simulator * scale,
        "controller_cpu_ms_per_sim_s": controllers * scale,
    }


# ------------------------------------------------------------------ one robot, lockstep
def lockstep(
    executor: str, world_file: Path = LOCKSTEP_WORLD, runs: int = LOCKSTEP_RUNS
) -> dict[str, Any]:
    """Sim time over wall time of simulator + controller in lockstep (module doc)."""
    world = load_world(world_file)
    goal = world.robot().goal
    if goal is None:
        raise PerfError(f"{world_file}: the lockstep world needs a goal")
    results: list[dict[str, Any]] = []
    with launcher.private_domain() as domain, tempfile.TemporaryDirectory() as logs:
        env = with_executor(launcher.domain_environment(domain), executor)
        nodes = start_nodes(world_file, world, env, Path(logs), fleet=False)
        try:
            with probe_session(env, domain, "pronav_perf_lockstep", WATCH_EXECUTOR) as probe:
                loop = LoopProbe(probe, world, fleet=False)
                if not probe.spin_until(
                    lambda: loop.ready() and loop.reset.service_is_ready(), 30.0
                ):
                    raise PerfError("simulator or controller not up within 30 s:\n" + nodes.logs())
                warmup = _lockstep_run(loop, nodes, goal)
                for _ in range(runs):
                    results.append(_lockstep_run(loop, nodes, goal))
        finally:
            nodes.stop()
    factors = [run["real_time_factor"] for run in results]
    sim = sum(run["sim_time_s"] for run in results)
    return {
        "executor": executor,
        "world": str(world_file.name),
        "warmup_run": warmup,
        "runs": results,
        "finished": all(run["final_state"] for run in results),
        "final_state": ",".join(sorted({run["final_state"] for run in results})),
        "sim_time_s": sim,
        "wall_time_s": sum(run["wall_time_s"] for run in results),
        "real_time_factor": float(np.median(factors)),
        "lowest_factor": min(factors),
        "simulator_cpu_ms_per_sim_s": float(
            np.sum([run["simulator_cpu_s"] for run in results]) * 1e3 / sim
        ),
        "controller_cpu_ms_per_sim_s": float(
            np.sum([run["controller_cpu_s"] for run in results]) * 1e3 / sim
        ),
    }


def _reset(loop: LoopProbe) -> None:
    """The simulator back to the world's start; returns once its clock has restarted."""
    probe = loop.probe
    if not probe.spin_until(loop.reset.call_async(Empty.Request()).done, 10.0):
        raise PerfError("the simulator did not reset within 10 s")
    loop.clock = math.nan
    probe.spin_until(lambda: loop.clock < 1.0, 10.0)


def _lockstep_run(loop: LoopProbe, nodes: Nodes, goal: Goal) -> dict[str, Any]:
    """One run: reset, the goal, until REACHED or FAILED."""
    _reset(loop)
    marks = loop.marks()
    before = nodes.cpu()
    (name,) = loop.robots
    sent = loop.send_goals({name: goal})
    sim, wall = loop.run_until_ended(marks, sent, LOCKSTEP_WALL_LIMIT)
    after = nodes.cpu()
    watch = loop.robots[name]
    return {
        "final_state": watch.state() if watch.ended_since(marks[name]) else "",
        "sim_time_s": sim,
        "wall_time_s": wall,
        "real_time_factor": sim / wall,
        "simulator_cpu_s": after[0] - before[0],
        "controller_cpu_s": after[1] - before[1],
    }


# ------------------------------------------------------------------ a fleet
def fleet(executor: str, world_file: Path = FLEET_WORLD) -> dict[str, Any]:
    """A fleet in lockstep, a killed simulator, then at real time (module doc)."""
    world = load_world(world_file)
    goals = {spec.name: spec.goal for spec in world.robots if spec.goal is not None}
    starts = {spec.name: Goal(spec.pose.x, spec.pose.y) for spec in world.robots}
    with launcher.private_domain() as domain, tempfile.TemporaryDirectory() as folder:
        logs = Path(folder)
        env = with_executor(launcher.domain_environment(domain), executor)
        nodes = start_nodes(world_file, world, env, logs, fleet=True)
        try:
            with probe_session(env, domain, "pronav_perf_fleet", WATCH_EXECUTOR) as probe:
                loop = LoopProbe(probe, world, fleet=True)
                if not probe.spin_until(loop.ready, 60.0) or not loop.settle(60.0):
                    raise PerfError("fleet not up within 60 s:\n" + nodes.logs())
                figures = {"executor": executor, "world": world_file.name, "robots": len(goals)}
                figures["lockstep"] = _fleet_lockstep(loop, nodes, goals)
                figures["killed_simulator"] = _fleet_kill(loop, nodes, starts)
                nodes.simulator = start_simulator(
                    world_file, env, logs, real_time_factor=1.0, lockstep_timeout=0.1
                )
                figures["real_time"] = _fleet_real_time(loop, nodes, goals)
        finally:
            nodes.stop()
    return figures


def _fleet_lockstep(loop: LoopProbe, nodes: Nodes, goals: Mapping[str, Goal]) -> dict[str, Any]:
    """FLEET_LOCKSTEP_RUNS runs from the world's start: the median real-time factor (a 2-core
    host's speed varies by half from one run to the next), the controllers that went STALE in
    any, the CPU over all of them."""
    runs = []
    for _ in range(FLEET_LOCKSTEP_RUNS):
        _reset(loop)
        runs.append(_fleet_lockstep_run(loop, nodes, goals))
    stale = {name for run in runs for name in run["stale"]}
    reasons = sorted(
        {
            f"{name}: {line.split('STALE: ', 1)[1][:80]}"
            for name, process in nodes.controllers.items()
            for line in process.log().splitlines()
            if "STALE: " in line
        }
    )
    sim = sum(run["sim_time_s"] for run in runs)
    factors = [run["real_time_factor"] for run in runs]
    used = tuple(sum(run[key] for run in runs) for key in ("simulator_cpu_s", "controllers_cpu_s"))
    return {
        "runs": [{key: value for key, value in run.items() if key != "stale"} for run in runs],
        "sim_time_s": sim,
        "wall_time_s": sum(run["wall_time_s"] for run in runs),
        "real_time_factor": float(np.median(factors)),
        "lowest_factor": min(factors),
        "final_states": runs[-1]["final_states"],
        "collided_robots": sum(len(run["collided"]) for run in runs),
        "stale_controllers": len(stale),
        "stale_reasons": reasons,
        **cpu_per_sim_second((0.0, 0.0), (used[0], used[1]), sim, len(goals)),
    }


def _fleet_lockstep_run(loop: LoopProbe, nodes: Nodes, goals: Mapping[str, Goal]) -> dict[str, Any]:
    """The goals sent at once, until every robot ended."""
    marks, collision_marks = loop.marks(), loop.collision_marks()
    before = nodes.cpu()
    sent = loop.send_goals(goals)
    sim, wall = loop.run_until_ended(marks, sent, FLEET_WALL_LIMIT)
    after = nodes.cpu()
    return {
        "sim_time_s": sim,
        "wall_time_s": wall,
        "real_time_factor": sim / wall,
        "final_states": {name: w.state() for name, w in loop.robots.items()},
        "collided": loop.collided_since(collision_marks),
        "stale": [name for name, w in loop.robots.items() if w.stale_since(marks[name])],
        "simulator_cpu_s": after[0] - before[0],
        "controllers_cpu_s": after[1] - before[1],
    }


def _fleet_kill(loop: LoopProbe, nodes: Nodes, starts: Mapping[str, Goal]) -> dict[str, Any]:
    """Every robot back toward its start, then the simulator killed: of the robots driving
    then, which go STALE after the kill, and when."""
    loop.send_goals(starts)
    loop.probe.spin_for(2.0)
    driving = [name for name, w in loop.robots.items() if w.state() in DRIVING]
    marks = loop.marks()
    killed_at = time.time()
    nodes.simulator.process.send_signal(signal.SIGKILL)
    nodes.simulator.process.wait()
    nodes.simulator.stop()

    def all_stale() -> bool:
        return all(loop.robots[name].stale_since(marks[name]) for name in driving)

    loop.probe.spin_until(all_stale, FLEET_KILL_WAIT)
    delays = [
        loop.robots[name].stale_since(marks[name])[0] - killed_at
        for name in driving
        if loop.robots[name].stale_since(marks[name])
    ]
    return {
        "driving": len(driving),
        "stale": len(delays),
        "stale_after_s_max": max(delays, default=math.nan),
    }


def _fleet_real_time(loop: LoopProbe, nodes: Nodes, goals: Mapping[str, Goal]) -> dict[str, Any]:
    """The fleet at real time: every odometry's answer at the probe, CPU per sim second."""
    probe = loop.probe
    loop.clock = math.nan
    if not probe.spin_until(lambda: math.isfinite(loop.clock), 60.0):
        raise PerfError("the real-time simulator sent no /clock within 60 s:\n" + nodes.logs())
    loop.watch_commands()
    probe.spin_for(2.0)  # the goals of the kill phase end at once (the robots are at them)
    for watch in loop.robots.values():
        watch.odometry_sent.clear()
        watch.commands_sent.clear()
    marks = loop.marks()
    before, sim_start = nodes.cpu(), loop.clock
    loop.send_goals(goals)
    wall_start = time.perf_counter()
    while time.perf_counter() - wall_start < FLEET_REAL_TIME and not loop.all_ended(marks):
        probe.spin_for(0.1)
    after, sim = nodes.cpu(), loop.clock - sim_start
    probe.drain()  # what was sent before the end is counted
    by_robot = {name: watch.answers() for name, watch in loop.robots.items()}
    answers = [a for robot_answers, _ in by_robot.values() for a in robot_answers]
    late = sum(robot_late for _, robot_late in by_robot.values())
    per_robot_p99 = {
        name: float(np.percentile(robot_answers, 99)) * 1e3
        for name, (robot_answers, _) in by_robot.items()
        if robot_answers
    }
    return {
        "sim_time_s": sim,
        "answers": stats(np.asarray(answers)) if answers else {},
        "unanswered_before_next_odometry": late,
        "worst_robot_p99_ms": max(per_robot_p99.values(), default=math.nan),
        "final_states": {name: w.state() for name, w in loop.robots.items()},
        **cpu_per_sim_second(before, after, sim, len(goals)),
    }
