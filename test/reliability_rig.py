"""Helpers of the reliability tests (not collected): what arrived when, safe commands, log counts.

The node under test runs in its own process (pronav_ros.launcher.NodeProcess, its stdout and
stderr in a log file); the probe (ros_probe.Probe) is a real rclpy node of the test process.
Waits are bounded (`spin_until`) and never asserted on; the only timed assertions are the
timeouts the issue names (odom_timeout, cmd_timeout, progress_timeout, the SIGKILL bound), each
with the margin stated beside it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from geometry_msgs.msg import Twist
from ros_probe import NodeProcess, Probe

from pronav_ros.conversions import stamp_to_seconds

Message = TypeVar("Message")

DRIVING = ("ALIGNING", "TRACKING", "AVOIDING")
"""States in which the controller commands motion toward a goal."""


@dataclass(frozen=True)
class Arrival(Generic[Message]):
    """A message and the time.monotonic() at which the probe's callback had it."""

    message: Message
    time: float


class Arrivals(Generic[Message]):
    """Every message of one topic with its arrival time, in arrival order."""

    def __init__(self, probe: Probe, msg_type: Any, topic: str, qos: Any = 1000) -> None:
        self.items: list[Arrival[Message]] = []
        probe.node.create_subscription(
            msg_type, topic, lambda msg: self.items.append(Arrival(msg, time.monotonic())), qos)

    def __len__(self) -> int:
        return len(self.items)

    @property
    def last(self) -> Message | None:
        return self.items[-1].message if self.items else None

    def since(self, mark: int) -> list[Message]:
        return [item.message for item in self.items[mark:]]


def is_zero(twist: Twist) -> bool:
    return (twist.linear.x, twist.linear.y, twist.linear.z,
            twist.angular.x, twist.angular.y, twist.angular.z) == (0.0,) * 6


def unsafe_commands(commands: list[Twist], linear_speed: float,
                    max_angular_speed: float) -> list[str]:
    """Why each command is not a safe unicycle command: a non-finite or out-of-limit value, a
    reverse speed, or a component a unicycle does not have (empty list: all are safe)."""
    problems = []
    for index, twist in enumerate(commands):
        v, w = twist.linear.x, twist.angular.z
        others = (twist.linear.y, twist.linear.z, twist.angular.x, twist.angular.y)
        if not (math.isfinite(v) and math.isfinite(w)):
            problems.append(f"#{index}: non-finite ({v}, {w})")
        elif not 0.0 <= v <= linear_speed + 1e-9:
            problems.append(f"#{index}: v = {v} outside [0, {linear_speed}]")
        elif abs(w) > max_angular_speed + 1e-9:
            problems.append(f"#{index}: |w| = {abs(w)} > {max_angular_speed}")
        elif any(others):
            problems.append(f"#{index}: non-unicycle components {others}")
    return problems


def log_count(node: NodeProcess, fragment: str) -> int:
    """Lines of the node's log that contain `fragment`."""
    return sum(fragment in line for line in node.log().splitlines())


def wait_for_log(probe: Probe, node: NodeProcess, fragment: str, timeout: float) -> bool:
    return probe.spin_until(lambda: log_count(node, fragment) > 0, timeout)


def odometry_time(message: Any) -> float:
    return stamp_to_seconds(message.header.stamp)


def first_index(items: list[Any], accept: Callable[[Any], bool], start: int = 0) -> int | None:
    return next((index for index in range(start, len(items)) if accept(items[index])), None)
