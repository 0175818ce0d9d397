"""`pronav bench --soak HOURS`: the controller and the simulator in lockstep for HOURS of sim time.

The world is worlds/soak.yaml: a walled arena with still posts and circles that loop through
their keyframes. Whenever the controller's state is REACHED or FAILED the probe sends a new goal,
drawn (seeded) in the arena away from the posts. A goal without either within OUTCOME_TIMEOUT
of sim time counts as unended, and the next one is sent. Every SAMPLE_PERIOD of sim time the
probe notes the sim and wall time, the resident memory of both processes, the goals so far and
the length of both logs. At the end it reads the logs for any traceback or exception.

Bars:

- every goal ends (REACHED or FAILED is announced);
- no exception;
- at most LOG_LINES_PER_GOAL lines per goal in each log after the first sim minute (a REACHED
  line per goal is normal, a flood grows with the steps);
- the controller's resident memory at most RSS_GROWTH_LIMIT_MB above its value after the first
  sim minute;
- at most one collision with the robot at fault (moving toward what it touched) per
  GOALS_PER_FAULT goals.

The figures go to --json, the memory curve to --out DIR/soak_rss.png (docs/reliability.md shows
both).
"""

from __future__ import annotations

import json
import math
import re
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from tqdm import tqdm

from pronav_bench import engine_perf
from pronav_bench.dds import PerfError, Probe, probe_session, resident_mb, with_executor
from pronav_bench.loops import goal_message, start_nodes
from pronav_core.types import Goal
from pronav_ros.cli import launcher
from sim_node.world import World, load_world

SOAK_WORLD = engine_perf.WORLDS_DIR / "soak.yaml"
SAMPLE_PERIOD = 60.0  # s of sim time between two samples
ARENA = 6.5  # m: goals are drawn in [-ARENA, ARENA]^2
GOAL_CLEARANCE = 1.0  # m between a goal and a still post's edge
RSS_GROWTH_LIMIT_MB = 10.0
LOG_LINES_PER_GOAL = 3.0  # each log, after the first sim minute
GOALS_PER_FAULT = 500  # at most one collision with the robot at fault per this many goals
OUTCOME_TIMEOUT = 300.0  # s of sim time: far beyond the navigator's progress_timeout
SEED = 14
POLL = 0.05
ERROR_PATTERN = re.compile(r"Traceback|Exception|exception|Error:")
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
NEWEST = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


@dataclass
class SoakProbe:
    """The probe: the newest /clock, the controller's state, the goals sent and how they ended."""

    probe: Probe
    world: World
    clock: float = math.nan
    state: str = ""
    states_seen: int = 0
    outcomes: dict[str, int] = field(
        default_factory=lambda: {"REACHED": 0, "FAILED": 0, "unended": 0}
    )
    goals_sent: int = 0
    sent_at: float = math.nan  # the sim time of the newest goal
    collisions: dict[str, int] = field(default_factory=lambda: {"all": 0, "at fault": 0})

    def __post_init__(self) -> None:
        node = self.probe.node
        node.create_subscription(Clock, "/clock", self._on_clock, NEWEST)
        node.create_subscription(String, "/pronav_controller/state", self._on_state, LATCHED)
        node.create_subscription(String, "collision", self._on_collision, RELIABLE)
        self.goal = node.create_publisher(PoseStamped, "goal_pose", RELIABLE)
        self._rng = np.random.default_rng(SEED)
        self._waiting = True  # for the first goal, or after an end

    def _on_clock(self, message: Clock) -> None:
        self.clock = message.clock.sec + 1e-9 * message.clock.nanosec

    def _on_state(self, message: String) -> None:
        self.state = message.data
        self.states_seen += 1
        if message.data in self.outcomes and not self._waiting:
            self.outcomes[message.data] += 1
            self._waiting = True

    def _on_collision(self, message: String) -> None:
        self.collisions["all"] += 1
        self.collisions["at fault"] += bool(json.loads(message.data)["robot_at_fault"])

    def ready(self) -> bool:
        return math.isfinite(self.clock) and self.goal.get_subscription_count() > 0

    def random_goal(self) -> Goal:
        """A point of the arena at least GOAL_CLEARANCE from every still post."""
        circles = self.world.circles
        while True:
            x, y = self._rng.uniform(-ARENA, ARENA, size=2)
            if circles.shape[0] == 0 or np.all(
                np.hypot(circles[:, 0] - x, circles[:, 1] - y) - circles[:, 2] > GOAL_CLEARANCE
            ):
                return Goal(float(x), float(y))

    def next_goal_if_ended(self) -> None:
        if not self._waiting and self.clock - self.sent_at > OUTCOME_TIMEOUT:
            self.outcomes["unended"] += 1
            self._waiting = True
        if self._waiting:
            self.sent_at = self.clock
            self.goal.publish(goal_message(self.random_goal()))
            self.goals_sent += 1
            self._waiting = False


def soak(hours: float, executor: str, progress: bool = True) -> dict[str, Any]:
    """The soak run (module doc); its figures and the memory curve."""
    world = load_world(SOAK_WORLD)
    target = hours * 3600.0
    samples: list[dict[str, float]] = []
    with launcher.private_domain() as domain, tempfile.TemporaryDirectory() as folder:
        logs = Path(folder)
        env = with_executor(launcher.domain_environment(domain), executor)
        nodes = start_nodes(SOAK_WORLD, world, env, logs, fleet=False)
        controller = nodes.controllers[world.robot().name]
        try:
            with probe_session(env, domain, "pronav_soak") as probe:
                watch = SoakProbe(probe, world)
                if not probe.spin_until(watch.ready, 30.0):
                    raise PerfError("simulator or controller not up within 30 s:\n" + nodes.logs())
                wall_start, sim_start = time.perf_counter(), watch.clock
                bar = tqdm(total=round(target), unit="sim s", disable=not progress)
                next_sample = sim_start
                while watch.clock - sim_start < target:
                    watch.next_goal_if_ended()
                    time.sleep(POLL)
                    probe.drain()
                    if not (nodes.simulator.running() and controller.running()):
                        raise PerfError("a node died during the soak:\n" + nodes.logs())
                    if watch.clock >= next_sample:
                        samples.append(
                            {
                                "sim_time_s": watch.clock - sim_start,
                                "wall_time_s": time.perf_counter() - wall_start,
                                "controller_rss_mb": resident_mb(controller.process.pid),
                                "simulator_rss_mb": resident_mb(nodes.simulator.process.pid),
                                "goals": watch.goals_sent,
                                "controller_log_lines": len(controller.log().splitlines()),
                                "simulator_log_lines": len(nodes.simulator.log().splitlines()),
                            }
                        )
                        next_sample += SAMPLE_PERIOD
                    bar.n = min(round(watch.clock - sim_start), bar.total)
                    bar.refresh()
                bar.close()
                wall = time.perf_counter() - wall_start
                sim = watch.clock - sim_start
        finally:
            nodes.stop()
        controller_log, simulator_log = controller.log(), nodes.simulator.log()
    return figures(
        hours,
        executor,
        (sim, wall),
        samples,
        (watch.goals_sent, watch.outcomes),
        watch.collisions,
        (controller_log, simulator_log),
    )


def figures(
    hours: float,
    executor: str,
    times: tuple[float, float],
    samples: list[dict[str, float]],
    goals: tuple[int, dict[str, int]],
    collisions: dict[str, int],
    logs: tuple[str, str],
) -> dict[str, Any]:
    """The soak's figures and bars from its (sim, wall) seconds, samples, goals (sent, how
    they ended), the collisions the simulator announced and the (controller, simulator) logs."""
    sim, wall = times
    goals_sent, outcomes = goals
    controller_log, simulator_log = logs
    after_first = [s for s in samples if s["sim_time_s"] >= SAMPLE_PERIOD]
    memory = [s["controller_rss_mb"] for s in after_first]
    growth = max(memory) - memory[0] if memory else math.nan
    logs_now = {"controller": controller_log, "simulator": simulator_log}
    lines = {name: len(log.splitlines()) for name, log in logs_now.items()}
    errors = [
        line for line in (controller_log + simulator_log).splitlines() if ERROR_PATTERN.search(line)
    ]
    per_hour = {name: count / max(sim / 3600.0, 1e-9) for name, count in lines.items()}
    per_goal = math.nan
    if after_first:
        first = after_first[0]
        goals_after = max(goals_sent - first["goals"], 1)
        per_goal = max((lines[name] - first[f"{name}_log_lines"]) / goals_after for name in lines)
    return {
        "hours": hours,
        "executor": executor,
        "world": SOAK_WORLD.name,
        "sim_time_s": sim,
        "wall_time_s": wall,
        "real_time_factor": sim / wall,
        "goals_sent": goals_sent,
        "outcomes": outcomes,
        "collisions": collisions,
        "log_lines": lines,
        "log_lines_per_sim_hour": per_hour,
        "log_lines_per_goal_after_first_minute": per_goal,
        "error_lines": errors[:20],
        "controller_rss_growth_mb": growth,
        "bars": {
            "every goal ends": outcomes.get("unended", 0) == 0,
            "no exception": not errors,
            f"log <= {LOG_LINES_PER_GOAL:g} lines per goal after the first minute": bool(
                per_goal <= LOG_LINES_PER_GOAL
            ),
            f"controller RSS growth after the first minute <= {RSS_GROWTH_LIMIT_MB:g} MB": bool(
                growth <= RSS_GROWTH_LIMIT_MB
            ),
            f"at fault <= 1 collision per {GOALS_PER_FAULT} goals": bool(
                collisions["at fault"] * GOALS_PER_FAULT <= goals_sent
            ),
        },
        "samples": samples,
    }


def plot_rss(result: dict[str, Any], path: Path) -> None:
    """The resident memory of both processes over sim time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    samples = result["samples"]
    hours = [s["sim_time_s"] / 3600.0 for s in samples]
    figure, axis = plt.subplots(figsize=(8, 4))
    axis.plot(hours, [s["controller_rss_mb"] for s in samples], label="controller")
    axis.plot(hours, [s["simulator_rss_mb"] for s in samples], label="simulator")
    axis.set_xlabel("sim time (h)")
    axis.set_ylabel("resident memory (MB)")
    axis.set_title(
        f"soak: {result['sim_time_s'] / 3600.0:.2f} h of sim time in "
        f"{result['wall_time_s'] / 60.0:.1f} min, {result['goals_sent']} goals; controller "
        f"+{result['controller_rss_growth_mb']:.1f} MB after the first minute",
        fontsize=9,
    )
    axis.grid(True, alpha=0.3)
    axis.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def markdown(result: dict[str, Any]) -> str:
    """The soak's figures as a markdown table, bars marked met or not met."""
    lines = [
        f"Soak on `{result['world']}` ({result['executor']} executor): "
        f"{result['sim_time_s'] / 3600.0:.2f} h of sim time in "
        f"{result['wall_time_s'] / 60.0:.1f} min of wall time "
        f"({result['real_time_factor']:.1f} x real time), {result['goals_sent']} goals "
        f"({result['outcomes']['REACHED']} reached, {result['outcomes']['FAILED']} failed, "
        f"{result['outcomes'].get('unended', 0)} unended); {result['collisions']['all']} "
        f"collisions in the simulator, {result['collisions']['at fault']} with the robot at "
        "fault (moving toward what it touched).",
        "",
        "| bar | measured | |",
        "|---|---|---|",
    ]
    measured = {
        "every goal ends": f"{result['outcomes'].get('unended', 0)} unended",
        "no exception": f"{len(result['error_lines'])} error lines",
        "log": f"{result['log_lines_per_goal_after_first_minute']:.2f} lines per goal (the "
        "busier log); "
        + ", ".join(f"{name} {rate:.0f}" for name, rate in result["log_lines_per_sim_hour"].items())
        + " lines per sim hour",
        "controller RSS": f"+{result['controller_rss_growth_mb']:.2f} MB",
        "at fault": f"{result['collisions']['at fault']} in {result['goals_sent']} goals",
    }
    for bar, met in result["bars"].items():
        key = next(k for k in measured if bar.startswith(k) or k in bar)
        lines.append(f"| {bar} | {measured[key]} | {'met' if met else '**not met**'} |")
    return "\n".join(lines) + "\n"
