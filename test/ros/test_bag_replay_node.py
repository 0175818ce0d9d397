"""The reference bags through a live `controller` node over DDS: recorded inputs published as
a robot's drivers do (each step's scan, then its odometry), the node's commands recorded and
compared step by step with the core's replay of the same inputs in the same order (the
supervisor and navigator the node wraps), with a readable diff when they differ. That the core
reproduces the recorded commands is test/unit/test_bags.py's."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import rclpy
import yaml
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rcl_interfaces.srv import GetParameters
from rclpy.client import Client
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import LaserScan

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.types import Command
from pronav_ros.bags import topics
from pronav_ros.bags.reader import Bag, BagMessage, read_bag
from pronav_ros.bags.replay import DEFAULT_TOLERANCE, command_of, compare, replay
from pronav_ros.bags.writer import serialize

pytestmark = [pytest.mark.dds, pytest.mark.slow]

REFERENCE_BAGS = sorted(Path(__file__).resolve().parents[2].glob("bags/reference/*/"))
NODE_PARAMETERS = {item.name for item in dataclasses.fields(NavigatorConfig)} | {
    "control_frequency"
}
SETTLE_TIME = 1.0  # s after matching: until the node's best-effort scan reader matched us too
ANSWER_TIMEOUT = 10.0
STARTUP = 60.0  # wall seconds for the node to start and match: a bound on a wait, not a figure


def recorded_steps(bag: Bag) -> list[tuple[list[BagMessage], Command]]:
    """Each recorded command with the inputs that came since the previous one."""
    steps, inputs = [], []
    for message in bag.messages:
        if message.topic in (topics.ODOM, topics.SCAN, topics.GOAL):
            inputs.append(message)
        elif message.topic == topics.CMD_VEL:
            steps.append((inputs, command_of(message)))
            inputs = []
    return steps


@pytest.fixture
def context(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Context]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    context = Context()
    rclpy.init(context=context, domain_id=dds_domain)
    yield context
    rclpy.shutdown(context=context)


def start_controller(bag: Bag, tmp_path: Path, env: dict[str, str]) -> subprocess.Popen[str]:
    parameters = bag.parameters(topics.CONTROLLER_NODE) or {}
    values = {name: value for name, value in parameters.items() if name in NODE_PARAMETERS}
    values["control_frequency"] = 0.0  # a step on every odometry message, as recorded
    # inputs age by the wall clock here, at the pace of this test: never STALE because of it
    values["odom_timeout"] = values["scan_timeout"] = 60.0
    params_file = tmp_path / "controller.yaml"
    params_file.write_text(yaml.safe_dump({"pronav_controller": {"ros__parameters": values}}))
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pronav_ros.controller_node",
            "--ros-args",
            "--params-file",
            str(params_file),
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def barrier(executor: Executor, client: Client) -> None:
    """A service round trip to the node: its executor takes ready subscriptions (the scan or
    goal just sent) before services, so once answered it is in, before this step's odometry."""
    future = client.call_async(GetParameters.Request(names=[]))
    executor.spin_until_future_complete(future, timeout_sec=ANSWER_TIMEOUT)
    assert future.done(), "the controller node did not answer a parameter request"


@pytest.mark.parametrize("bag_path", REFERENCE_BAGS, ids=[path.name for path in REFERENCE_BAGS])
def test_reference_bag_replays_through_the_live_controller_node(
    bag_path: Path, tmp_path: Path, dds_env: dict[str, str], context: Context
) -> None:
    bag = read_bag(bag_path)
    steps = recorded_steps(bag)
    controller = start_controller(bag, tmp_path, dds_env)
    node = Node("bag_player", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    answers: list[Command] = []
    node.create_subscription(
        Twist,
        "cmd_vel",
        lambda twist: answers.append(Command(twist.linear.x, twist.angular.z)),
        100,
    )
    parameters = node.create_client(GetParameters, "/pronav_controller/get_parameters")
    publishers = {
        topics.ODOM: node.create_publisher(Odometry, "odom", QoSProfile(depth=10)),
        topics.SCAN: node.create_publisher(LaserScan, "scan", qos_profile_sensor_data),
        topics.GOAL: node.create_publisher(PoseStamped, "goal_pose", QoSProfile(depth=10)),
    }
    try:
        deadline = time.monotonic() + STARTUP
        while (
            min(p.get_subscription_count() for p in publishers.values()) == 0
            or node.count_publishers("cmd_vel") == 0
            or not parameters.service_is_ready()
        ):
            assert controller.poll() is None, controller.communicate()[1]
            assert time.monotonic() < deadline, "the controller node never connected"
            executor.spin_once(timeout_sec=0.05)
        executor.spin_once(timeout_sec=SETTLE_TIME)
        for index, (inputs, _) in enumerate(steps):
            # in bag order (a moving goal, the scan, then the odometry the node answers), each
            # input in before the next: the order the core's replay gives them; but the first
            # goal after the first odometry (a goal before any odometry is a STALE zero)
            ordered = sorted(inputs, key=lambda m: m.topic == topics.GOAL) if index == 0 else inputs
            for message in ordered:
                publishers[message.topic].publish(serialize(message.message, message.msgtype))
                if message.topic != topics.ODOM:
                    barrier(executor, parameters)
            deadline = time.monotonic() + ANSWER_TIMEOUT
            while len(answers) <= index:
                assert time.monotonic() < deadline, f"no command answered step {index}"
                executor.spin_once(timeout_sec=0.05)
    finally:
        controller.terminate()
        controller.wait(timeout=10)
        executor.shutdown()
        node.destroy_node()
    # The node takes each scan on its own, before the odometry of its instant (placed forward
    # from the previous odometry); the core replays the bag so, and the node must match it.
    core = replay(bag, scans_apart=True)
    expected = [step.replayed for step in core.comparison.steps]
    assert len(expected) == len(steps)
    times = [inputs[-1].time - bag.start if inputs else 0.0 for inputs, _ in steps]
    comparison = compare(times, expected, answers[: len(steps)], DEFAULT_TOLERANCE)
    assert comparison.passed, (
        f"{bag_path.name}: the controller node's commands differ from the core's replay of "
        f"its inputs in the node's order (max {comparison.max_difference:.3g}):\n"
        + comparison.diff_table()
    )
