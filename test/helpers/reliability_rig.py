"""Helpers of the reliability tests (not collected): what arrived when, safe commands, log counts.

The node under test runs in its own process (pronav_ros.cli.launcher.NodeProcess, its stdout and
stderr in a log file); the probe (ros_probe.Probe) is a real rclpy node of the test process.
Waits are bounded (`spin_until`) and never asserted on; the only timed assertions are the
timeouts the issue names (odom_timeout, cmd_timeout, progress_timeout, the SIGKILL bound), each
with the margin stated beside it.
"""

from __future__ import annotations

import math
import signal
import subprocess
import threading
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
            msg_type, topic, lambda msg: self.items.append(Arrival(msg, time.monotonic())), qos
        )

    def __len__(self) -> int:
        return len(self.items)

    @property
    def last(self) -> Message | None:
        return self.items[-1].message if self.items else None

    def since(self, mark: int) -> list[Message]:
        return [item.message for item in self.items[mark:]]


def unsafe_commands(
    commands: list[Twist], linear_speed: float, max_angular_speed: float
) -> list[str]:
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


class Child:
    """A child process whose output lines are collected, with their arrival time, as they come."""

    def __init__(self, command: list[str], env: dict[str, str]) -> None:
        self.process = subprocess.Popen(
            command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        self.lines: list[tuple[float, str]] = []
        self._lock = threading.Lock()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            with self._lock:
                self.lines.append((time.monotonic(), line.rstrip("\n")))

    def output(self) -> list[str]:
        with self._lock:
            return [line for _, line in self.lines]

    def wait_for(self, accept: Callable[[str], bool], timeout: float) -> str:
        """The first line that `accept`s (waiting up to `timeout` s); AssertionError if none."""
        deadline = time.monotonic() + timeout
        seen = 0
        while time.monotonic() < deadline:
            lines = self.output()
            for line in lines[seen:]:
                if accept(line):
                    return line
            seen = len(lines)
            if self.process.poll() is not None and len(self.output()) == seen:
                break
            time.sleep(0.02)
        tail = "\n".join(self.output()[-20:])
        raise AssertionError(f"expected line never came (exit {self.process.poll()}):\n{tail}")

    def stop(self, sig: int = signal.SIGINT, timeout: float = 15.0) -> int:
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode
