"""The controller's first start: from exec to its first command computed from a goal.

A fresh `colcon build` of this package goes into a workspace of its own in a temporary folder.
The installed `controller` is then started twice as `ros2 run pronav_ros controller` starts it
(the environment of install/setup.bash, the executable from the ament index's prefix): the first
start after the build and the second. A probe node of this process plays a robot at rest
(odometry and an empty scan at 50 Hz) and sends a goal once the controller subscribes. The time
is from the exec to the first cmd_vel that is not zero.

In the same run, a bare rclpy node (a subscription and a publisher, nothing imported beyond
rclpy and the messages) is timed from its exec to its first answer to odometry. That is the
floor of any Python node, against which the controller's start is given as a ratio.
`pronav bench --perf startup`; the test test/ros/test_first_start.py.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pronav_bench.dds import PerfError, cpu_seconds, probe_session
from pronav_ros.cli.launcher import domain_environment, private_domain

PACKAGE = "pronav_ros"
SOURCE = Path(__file__).resolve().parents[1]
"""The package's source tree (setup.py, package.xml), the one this module was imported from."""
BUILD_TIMEOUT = 1800.0
START_TIMEOUT = 300.0
GOAL = (3.0, 1.0)
BARE_NODE = """
import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry

rclpy.init()
node = rclpy.create_node("bare_node")
publisher = node.create_publisher(Twist, "cmd_vel", 10)
command = Twist()
command.linear.x = 0.1
node.create_subscription(Odometry, "odom", lambda _: publisher.publish(command), 10)
rclpy.spin(node)
"""
"""A node that answers every odometry with a command: rclpy's own start, without the controller."""


def colcon_build(root: Path, source: Path = SOURCE) -> tuple[Path, float]:
    """`colcon build` of `source` alone into build/, install/ and log/ under `root`: the install
    folder and the build's wall time (s)."""
    colcon = Path(sys.executable).with_name("colcon")
    command = [
        str(colcon if colcon.exists() else "colcon"),
        "--log-base",
        str(root / "log"),
        "build",
        "--base-paths",
        str(source),
        "--build-base",
        str(root / "build"),
        "--install-base",
        str(root / "install"),
    ]
    began = time.perf_counter()
    done = subprocess.run(
        command, cwd=root, capture_output=True, text=True, timeout=BUILD_TIMEOUT, check=False
    )
    if done.returncode != 0:
        raise PerfError(f"colcon build failed:\n{done.stdout}{done.stderr}")
    return root / "install", time.perf_counter() - began


def sourced_environment(install: Path, base: Mapping[str, str]) -> dict[str, str]:
    """`base` as install/setup.bash leaves it (without the caller's ROS paths before it)."""
    clean = {
        key: value
        for key, value in base.items()
        if key not in ("AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH", "PYTHONPATH")
    }
    sourced = subprocess.run(
        ["bash", "-c", f"source {install / 'setup.bash'} && env -0"],
        env=clean,
        capture_output=True,
        timeout=60,
        check=True,
    )
    return dict(entry.split("=", 1) for entry in sourced.stdout.decode().split("\0") if entry)


def ros2_run_path(env: Mapping[str, str], executable: str) -> Path:
    """What `ros2 run pronav_ros <executable>` executes in the environment `env`."""
    query = (
        "from ament_index_python.packages import get_package_prefix; "
        f"print(get_package_prefix({PACKAGE!r}))"
    )
    prefix = subprocess.run(
        [sys.executable, "-c", query],
        env=dict(env),
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout.strip()
    return Path(prefix) / "lib" / PACKAGE / executable


class _RestingRobot:
    """A probe's robot at rest: odometry and an empty scan at 50 Hz, and a goal on demand."""

    def __init__(self, node: Any) -> None:
        from geometry_msgs.msg import PoseStamped, Twist
        from nav_msgs.msg import Odometry
        from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
        from sensor_msgs.msg import LaserScan

        self.node = node
        self.odom_pub = node.create_publisher(Odometry, "odom", 10)
        self.scan_pub = node.create_publisher(LaserScan, "scan", qos_profile_sensor_data)
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.goal_pub = node.create_publisher(PoseStamped, "goal_pose", reliable)
        self.odometry = Odometry()
        self.odometry.header.frame_id = "odom"
        self.odometry.child_frame_id = "base_link"
        self.odometry.pose.pose.orientation.w = 1.0
        self.scan = LaserScan(
            angle_min=-math.pi,
            angle_max=math.pi - math.pi / 180,
            angle_increment=math.pi / 180,
            range_min=0.05,
            range_max=10.0,
            ranges=[math.inf] * 360,
        )
        self.scan.header.frame_id = "base_link"
        self.commands: list[tuple[float, float, float]] = []  # (time, v, w)
        node.create_subscription(Twist, "cmd_vel", self._on_command, 10)
        node.create_timer(0.02, self._publish)

    def _on_command(self, message: Any) -> None:
        self.commands.append((time.perf_counter(), message.linear.x, message.angular.z))

    def _publish(self) -> None:
        stamp = self.node.get_clock().now().to_msg()
        self.odometry.header.stamp = stamp
        self.scan.header.stamp = stamp
        self.odom_pub.publish(self.odometry)
        self.scan_pub.publish(self.scan)

    def send_goal(self) -> None:
        from geometry_msgs.msg import PoseStamped

        message = PoseStamped()
        message.header.frame_id = "odom"
        message.header.stamp = self.node.get_clock().now().to_msg()
        message.pose.position.x, message.pose.position.y = GOAL
        message.pose.orientation.w = 1.0
        self.goal_pub.publish(message)

    def first_moving(self) -> tuple[float, float, float] | None:
        """The first command that is not zero: (time, v, w)."""
        return next(((at, v, w) for at, v, w in self.commands if v != 0.0 or w != 0.0), None)


def _stop(process: subprocess.Popen[str]) -> str:
    """Terminate `process` (killed if it lingers 30 s); its output."""
    process.terminate()
    try:
        output, _ = process.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        process.kill()
        output, _ = process.communicate()
    return output


def time_to_first_command(
    command: Sequence[str], env: Mapping[str, str], domain: int, goal: bool = True
) -> dict[str, Any]:
    """Start `command` on `domain`; time its subscription to odometry and its first command.

    Times are in seconds after the exec; the first command is the first cmd_vel that is not
    zero. Also the CPU time used by then (`cpu_s`, the measure a loaded machine distorts
    least), the commands published before the goal was sent (`before_goal`), and the stops
    between the goal and that command (`stops_before`). A controller whose inputs are not
    all in yet answers STALE with a zero. With `goal`, a goal is sent once the process
    subscribes to goal_pose (a controller); without it, the odometry alone is answered (the
    bare node).
    """
    with probe_session(env, domain, "startup_probe") as probe:
        robot = _RestingRobot(probe.node)
        began = time.perf_counter()
        process = subprocess.Popen(
            list(command),
            env=dict(env),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        subscribed = goal_sent = math.nan
        try:

            def answered() -> bool:
                nonlocal subscribed, goal_sent
                if process.poll() is not None:
                    return True
                if math.isnan(subscribed) and robot.odom_pub.get_subscription_count() > 0:
                    subscribed = time.perf_counter() - began
                if goal and math.isnan(goal_sent) and robot.goal_pub.get_subscription_count() > 0:
                    robot.send_goal()
                    goal_sent = time.perf_counter() - began
                return robot.first_moving() is not None

            probe.spin_until(answered, START_TIMEOUT)
            cpu = cpu_seconds(process.pid)
        finally:
            output = _stop(process)
        first = robot.first_moving()
        if first is None:
            raise PerfError(
                f"{command[0]} gave no command within {START_TIMEOUT:.0f} s "
                f"(exit {process.returncode}):\n{output[-2000:]}"
            )
        times = [at - began for at, _, _ in robot.commands]
        return {
            "subscribed_s": subscribed,
            "goal_sent_s": goal_sent,
            "first_command_s": first[0] - began,
            "cpu_s": cpu,
            "first_command": [first[1], first[2]],
            "before_goal": sum(1 for at in times if at < goal_sent),
            "stops_before": sum(1 for at in times if goal_sent <= at < first[0] - began),
        }


def first_start(starts: int = 5) -> dict[str, Any]:
    """A fresh colcon build, then `starts` starts of its controller, each between two bare nodes.

    The bare nodes' mean is the ratios' denominator.
    """
    with tempfile.TemporaryDirectory(prefix="pronav_first_start_") as folder:
        root = Path(folder)
        install, build_s = colcon_build(root)
        with private_domain() as domain:
            env = sourced_environment(install, domain_environment(domain))
            controller = [str(ros2_run_path(env, "controller"))]
            bare = [sys.executable, "-c", BARE_NODE]
            bare_runs = [time_to_first_command(bare, env, domain, goal=False)]
            runs = []
            for _ in range(starts):
                runs.append(time_to_first_command(controller, env, domain))
                bare_runs.append(time_to_first_command(bare, env, domain, goal=False))
    bare_s = [run["first_command_s"] for run in bare_runs]
    bare_mean = sum(bare_s) / len(bare_s)
    return {
        "build_s": build_s,
        "starts": runs,
        "bare_node_s": bare_s,
        "bare_node_cpu_s": [run["cpu_s"] for run in bare_runs],
        "ratios": [run["first_command_s"] / bare_mean for run in runs],
        "cpu_count": os.cpu_count(),
    }


def markdown(figures: Mapping[str, Any]) -> list[str]:
    """The first-start figures as a markdown table."""
    bare = ", ".join(f"{seconds:.2f}" for seconds in figures["bare_node_s"])
    lines = [
        "| controller after a fresh colcon build | subscribed (s) | first command (s) | "
        "x a bare rclpy node's first answer | CPU by then (s) |",
        "|---|---|---|---|---|",
    ]
    for index, (run, ratio) in enumerate(zip(figures["starts"], figures["ratios"], strict=True)):
        name = {0: "first start", 1: "second start"}.get(index, f"start {index + 1}")
        lines.append(
            f"| {name} | {run['subscribed_s']:.2f} | {run['first_command_s']:.2f} | "
            f"{ratio:.2f} | {run['cpu_s']:.2f} |"
        )
    bare_cpu = ", ".join(f"{seconds:.2f}" for seconds in figures["bare_node_cpu_s"])
    lines += [
        f"| bare rclpy node, before and after each start | | {bare} | 1 | {bare_cpu} |",
        f"| the colcon build itself | | {figures['build_s']:.1f} | | |",
        "",
    ]
    return lines
