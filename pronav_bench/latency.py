"""Odometry-to-cmd_vel latency over DDS: the `controller` node beside a bare rclpy relay.

A probe drives the clutter world's robot (engine_perf.clutter_world: 300 circles, a 1081-beam
laser) by the controller's commands. It talks to two processes: the real `controller`
(control_frequency 0: it answers every odometry message) and a bare rclpy relay
(pronav_bench.relay: a zero Twist per odometry, the floor of Python and DDS). At each odometry
instant (ODOMETRY_RATE) the probe publishes the odometry to both, in turn (which first
alternates), each answered before the next: the time to the answer is the sample.

The laser is on its own clock, as a laser driver or Gazebo publishes: scans at SCAN_RATE,
stamped with their own times, published when they fall due whatever the odometry does. The two
phases drift, so a scan falls anywhere between two odometry messages and leads the latest one
by up to an odometry period. A new goal is sent before each is reached, so every odometry is
answered. Both processes run on the executor chosen (PRONAV_EXECUTOR).

RUNS runs, each with processes of its own. The figures are the medians and 99th percentiles of
both over every run. A ratio is the median of the runs' ratios: a 2-core host's speed moves
from one run to the next, the ratio of one run least.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

from pronav_bench import engine_perf
from pronav_bench.dds import PerfError, Probe, probe_session, with_executor
from pronav_bench.perf import stats
from pronav_core.types import STOP, Command, Goal
from pronav_ros.cli import launcher
from pronav_ros.conversions import odometry_message, scan_message
from sim_node.engine import Engine

SAMPLES = 1000
RUNS = 3
WARMUP = 50
ODOMETRY_RATE = 100.0  # Hz of the probe's odometry (robots publish it at 20-100 Hz)
SCAN_RATE = 40.0 * 1.013  # Hz of its laser: about 40 Hz, off a round ratio so the phase drifts
BEAMS = 1081
ANSWER_TIMEOUT = 1.0  # s a probe waits for a cmd_vel before it counts a loss
GOALS = (Goal(-15.0, 0.0), Goal(14.0, 14.0), Goal(0.0, -15.0), Goal(-12.0, 12.0))
NEXT_GOAL_RANGE = 3.0  # m: the next goal is sent this far before the current one
KEYS = ("controller", "relay")
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


@dataclass
class _Answers:
    """The commands one process has sent the probe: how many, and the latest."""

    count: int = 0
    last: Command = STOP

    def on_twist(self, message: Twist) -> None:
        self.count += 1
        self.last = Command(message.linear.x, message.angular.z)


@dataclass
class _Samples:
    """Answer times (s) per process, and the odometry messages that got none in time."""

    times: dict[str, list[float]] = dataclasses.field(default_factory=lambda: {k: [] for k in KEYS})
    losses: dict[str, int] = dataclasses.field(default_factory=lambda: dict.fromkeys(KEYS, 0))

    def record(self, key: str, answered: bool, elapsed: float) -> None:
        if answered:
            self.times[key].append(elapsed)
        else:
            self.losses[key] += 1


class LatencyProbe:
    """The probe's side of the measurement: the simulated robot, the topics, the two clocks."""

    def __init__(self, probe: Probe) -> None:
        world = engine_perf.clutter_world(beams=BEAMS, circles=300)
        robot = dataclasses.replace(world.robot(), goal=GOALS[0])
        self.engine = Engine(dataclasses.replace(world, robots=(robot,)))
        self.probe = probe
        node = probe.node
        self.answers = {key: _Answers() for key in KEYS}
        self.states: list[str] = []
        self.odometry: dict[str, Publisher] = {
            "controller": node.create_publisher(Odometry, "odom", RELIABLE),
            "relay": node.create_publisher(Odometry, "/relay/odom", RELIABLE),
        }
        self.scan = node.create_publisher(LaserScan, "scan", qos_profile_sensor_data)
        self.goal = node.create_publisher(PoseStamped, "goal_pose", RELIABLE)
        node.create_subscription(Twist, "cmd_vel", self.answers["controller"].on_twist, RELIABLE)
        node.create_subscription(Twist, "/relay/cmd_vel", self.answers["relay"].on_twist, RELIABLE)
        node.create_subscription(String, "/pronav_controller/state", self._on_state, LATCHED)
        self._goal_index = -1

    def _on_state(self, message: String) -> None:
        self.states.append(message.data)

    def discovered(self) -> bool:
        """Whether both processes subscribe and publish what the probe uses."""
        node = self.probe.node
        return bool(
            all(publisher.get_subscription_count() > 0 for publisher in self.odometry.values())
            and self.scan.get_subscription_count() > 0
            and self.goal.get_subscription_count() > 0
            and node.count_publishers("cmd_vel") > 0
            and node.count_publishers("/relay/cmd_vel") > 0
        )

    def _stamp(self) -> Time:
        return self.probe.node.get_clock().now().to_msg()

    def ping(self, key: str, message: Odometry) -> tuple[bool, float]:
        """Publish one odometry message to `key` and spin until its answer: (answered, s)."""
        answers = self.answers[key]
        before = answers.count
        start = time.perf_counter()
        self.odometry[key].publish(message)
        answered = self.probe.spin_until(lambda: answers.count > before, ANSWER_TIMEOUT)
        return answered, time.perf_counter() - start

    def odometry_instant(self, index: int, samples: _Samples, record: bool) -> None:
        """The odometry of now to both processes in turn, each answered before the next."""
        message = odometry_message(
            self.engine.pose(), self.engine.velocity(), self._stamp(), "odom", "base_link"
        )
        order = KEYS if index % 2 == 0 else KEYS[::-1]
        for key in order:
            answered, elapsed = self.ping(key, message)
            if record:
                samples.record(key, answered, elapsed)
        self.engine.step({"robot": self.answers["controller"].last}, 1.0 / ODOMETRY_RATE)
        self._next_goal_if_near()

    def publish_scan(self) -> None:
        """The laser's scan of now, stamped now: its own clock."""
        self.scan.publish(scan_message(self.engine.scan(), self._stamp(), "base_link", 0.025))

    def _next_goal_if_near(self) -> None:
        """The next goal before the current one is reached, so every odometry is answered."""
        pose = self.engine.pose()
        goal = GOALS[self._goal_index % len(GOALS)]
        if self._goal_index >= 0 and math.hypot(goal.x - pose.x, goal.y - pose.y) >= (
            NEXT_GOAL_RANGE
        ):
            return
        self._goal_index += 1
        goal = GOALS[self._goal_index % len(GOALS)]
        message = PoseStamped()
        message.header.frame_id = "odom"
        message.header.stamp = self._stamp()
        message.pose.position.x, message.pose.position.y = goal.x, goal.y
        message.pose.orientation.w = 1.0
        self.goal.publish(message)

    def run(self, count: int, warmup: int) -> _Samples:
        """`warmup` + `count` odometry instants at ODOMETRY_RATE, scans at SCAN_RATE between."""
        samples = _Samples()
        start = time.perf_counter()
        odometry_period, scan_period = 1.0 / ODOMETRY_RATE, 1.0 / SCAN_RATE
        next_odometry, next_scan = start, start + 0.5 * scan_period
        index = 0
        self.publish_scan()  # a scan before the goal and the first odometry: no STALE start
        self.probe.spin_for(0.1)
        self._next_goal_if_near()
        while index < warmup + count:
            now = time.perf_counter()
            if now >= next_scan:
                self.publish_scan()
                next_scan += scan_period
            elif now >= next_odometry:
                self.odometry_instant(index, samples, record=index >= warmup)
                index += 1
                next_odometry += odometry_period
            else:
                self.probe.spin_until(
                    lambda: False, max(min(next_odometry, next_scan) - time.perf_counter(), 0.0)
                )
        return samples


def latency(executor: str, samples: int = SAMPLES, runs: int = RUNS) -> dict[str, Any]:
    """Odometry-to-cmd_vel latency of the controller and a bare relay on `executor`, interleaved,
    `runs` times (module doc): stats of each, their ratios, the losses and the controller's
    states."""
    measured = [_run(executor, samples) for _ in range(runs)]
    states = sorted({state for _, run_states in measured for state in run_states})
    return summary([result for result, _ in measured], executor, states)


def _run(executor: str, samples: int) -> tuple[_Samples, list[str]]:
    """One run with processes of its own: the samples and the states the controller took."""
    parameters = launcher.controller_parameters_for(engine_perf.clutter_world(beams=BEAMS))
    parameters.update(use_sim_time=False, control_frequency=0.0)
    with launcher.private_domain() as domain, tempfile.TemporaryDirectory() as logs:
        env = with_executor(launcher.domain_environment(domain), executor)
        controller = launcher.start_node("controller", parameters, env, Path(logs))
        relay = launcher.NodeProcess(
            "relay",
            [sys.executable, "-m", "pronav_bench.relay", "--ros-args", "-r", "__ns:=/relay"],
            env,
            Path(logs) / "relay.log",
        )
        try:
            with probe_session(env, domain, "pronav_perf_probe") as probe:
                measured = LatencyProbe(probe)
                if not probe.spin_until(measured.discovered, 30.0):
                    raise PerfError(
                        "controller or relay not discovered within 30 s:\n"
                        + controller.log()[-2000:]
                        + relay.log()[-2000:]
                    )
                result = measured.run(samples, WARMUP)
                states = sorted(set(measured.states))
        finally:
            controller_status = controller.stop()
            relay.stop()
    if not all(result.times.values()):
        raise PerfError(f"no answers (losses {result.losses}); controller exit {controller_status}")
    return result, states


def summary(results: Sequence[_Samples], executor: str, states: list[str]) -> dict[str, Any]:
    """The figures of the runs: each process's stats over all of them with each run's median
    and p99, and the median over the runs of each run's ratio of medians and of p99s."""
    figures: dict[str, Any] = {}
    for key in KEYS:
        runs = [stats(np.asarray(result.times[key])) for result in results]
        figures[key] = {
            **stats(np.concatenate([result.times[key] for result in results])),
            "run_medians_ms": [run["median_ms"] for run in runs],
            "run_p99s_ms": [run["p99_ms"] for run in runs],
        }
    ctrl, bare = figures["controller"], figures["relay"]
    ratios = {
        kind: [a / b for a, b in zip(ctrl[f"run_{kind}s_ms"], bare[f"run_{kind}s_ms"], strict=True)]
        for kind in ("median", "p99")
    }
    return {
        "executor": executor,
        "controller": ctrl,
        "relay": bare,
        "losses": {key: sum(result.losses[key] for result in results) for key in KEYS},
        "ratio_median": statistics.median(ratios["median"]),
        "ratio_p99": statistics.median(ratios["p99"]),
        "run_ratios_median": ratios["median"],
        "run_ratios_p99": ratios["p99"],
        "controller_states": states,
        "beams": BEAMS,
        "odometry_rate_hz": ODOMETRY_RATE,
        "scan_rate_hz": SCAN_RATE,
        "scans": "own clock",
    }
