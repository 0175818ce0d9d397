"""The `managed_controller` node in its own process, brought up by the test process the way a
lifecycle manager does it: `<node>/get_state` and `<node>/change_state` (lifecycle_msgs).

The probe plays the robot (a robot standing still, or the simulator in lockstep) and records
cmd_vel and ~/state; the node must publish nothing but a zero Twist until it is active.
"""

from __future__ import annotations

import math
import signal
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from geometry_msgs.msg import PoseStamped, Twist
from lifecycle_client import LifecycleClient, Transition
from nav_msgs.msg import Odometry
from ros_probe import LATCHED, NodeProcess, Probe, executable, ros_arguments
from standing_robot import StandingRobot, is_zero
from std_msgs.msg import String

from pronav_ros.cli.launcher import (
    controller_parameters_for,
    simulator_parameters_for,
    start_node,
    write_parameters_file,
)
from pronav_ros.controller_params import NODE_NAME
from sim_node.world import load_world

pytestmark = pytest.mark.dds
ROOT = Path(__file__).resolve().parents[2]
STATE_TOPIC = f"/{NODE_NAME}/state"
WAIT = 20.0  # seconds: bound on every wait, never asserted on
QUIET = 0.5  # seconds of inputs during which nothing may be published


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain)
    yield probe
    probe.close()


@pytest.fixture
def start_managed(dds_env: dict[str, str], tmp_path: Path) -> Iterator[Callable[[], NodeProcess]]:
    started: list[NodeProcess] = []

    def start() -> NodeProcess:
        node = NodeProcess(
            "managed_controller",
            [executable("managed_controller"), *ros_arguments({"control_frequency": 0.0})],
            dds_env,
            tmp_path / f"managed_controller{len(started)}.log",
        )
        started.append(node)
        return node

    yield start
    for node in started:
        node.stop()


def last_state(states: list[String]) -> str | None:
    return states[-1].data if states else None


def test_a_lifecycle_manager_brings_it_up_and_only_the_active_node_drives(
    probe: Probe, start_managed: Callable[[], NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel")
    states = probe.record(String, STATE_TOPIC, LATCHED)
    node = start_managed()
    robot = StandingRobot(probe, wait=False)
    manager = LifecycleClient(probe, NODE_NAME)
    graph = probe.node
    assert manager.state() == "unconfigured"
    assert graph.count_publishers("/cmd_vel") == 0
    robot.send_goal(5.0, 0.0)
    probe.spin_for(QUIET)

    assert manager.change(Transition.TRANSITION_CONFIGURE)
    assert manager.state() == "inactive"
    assert probe.spin_until(lambda: graph.count_publishers("/cmd_vel") == 1, WAIT)
    assert graph.count_subscribers("/odom") == 0
    robot.send_goal(5.0, 0.0)
    probe.spin_for(QUIET)
    assert commands == [] and states == []

    assert manager.change(Transition.TRANSITION_ACTIVATE)
    assert manager.state() == "active"
    assert probe.spin_until(lambda: last_state(states) == "IDLE", WAIT)
    assert probe.spin_until(lambda: graph.count_subscribers("/goal_pose") == 1, WAIT)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(
        lambda: bool(commands) and commands[-1].linear.x > 0.0 and last_state(states) == "TRACKING",
        WAIT,
    )

    assert manager.change(Transition.TRANSITION_DEACTIVATE)
    assert manager.state() == "inactive"
    assert probe.spin_until(lambda: is_zero(commands[-1]) and last_state(states) == "IDLE", WAIT)
    stopped = len(commands)
    probe.spin_for(QUIET)
    assert len(commands) == stopped  # the odometry goes on: nothing answers it
    assert graph.count_subscribers("/odom") == 0

    # active again: the goal was dropped on deactivate, a new one is needed
    assert manager.change(Transition.TRANSITION_ACTIVATE)
    assert probe.spin_until(lambda: graph.count_subscribers("/goal_pose") == 1, WAIT)
    probe.spin_for(QUIET)
    assert len(commands) == stopped
    robot.send_goal(0.0, 5.0)
    assert probe.spin_until(lambda: len(commands) > stopped and not is_zero(commands[-1]), WAIT)

    assert manager.change(Transition.TRANSITION_DEACTIVATE)
    assert manager.change(Transition.TRANSITION_CLEANUP)
    assert manager.state() == "unconfigured"
    assert is_zero(commands[-1])
    assert probe.spin_until(lambda: graph.count_publishers("/cmd_vel") == 0, WAIT)

    assert manager.change(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
    assert manager.state() == "finalized"
    assert node.running()
    assert node.stop() == 0
    log = node.log()
    for transition in ("configure", "activate", "deactivate", "cleanup", "shutdown"):
        assert f"{transition}: done" in log


def test_transitions_out_of_order_are_refused_and_leave_the_state_as_it_was(
    probe: Probe, start_managed: Callable[[], NodeProcess]
) -> None:
    node = start_managed()
    manager = LifecycleClient(probe, NODE_NAME)
    assert not manager.change(Transition.TRANSITION_ACTIVATE)
    assert not manager.change(Transition.TRANSITION_ACTIVATE)
    assert not manager.change(Transition.TRANSITION_DEACTIVATE)
    assert manager.state() == "unconfigured"
    assert manager.change(Transition.TRANSITION_CONFIGURE)
    assert not manager.change(Transition.TRANSITION_CONFIGURE)
    assert manager.state() == "inactive"
    assert node.running()
    refusal = f"transition '{Transition.TRANSITION_ACTIVATE}' refused: not offered in state"
    assert node.log().count(refusal) == 1


def test_sigterm_while_active_sends_a_zero_twist_and_exits_cleanly(
    probe: Probe, start_managed: Callable[[], NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel")
    node = start_managed()
    robot = StandingRobot(probe, wait=False)
    manager = LifecycleClient(probe, NODE_NAME)
    assert manager.change(Transition.TRANSITION_CONFIGURE)
    assert manager.change(Transition.TRANSITION_ACTIVATE)
    assert probe.spin_until(lambda: probe.node.count_subscribers("/goal_pose") == 1, WAIT)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(lambda: bool(commands) and commands[-1].linear.x > 0.0, WAIT)
    robot.sending_odometry = robot.sending_scans = False  # the last command: the shutdown's
    probe.spin_for(0.1)
    driving = len(commands)
    assert node.stop(signal.SIGTERM) == 0
    assert probe.spin_until(lambda: len(commands) > driving, WAIT)
    assert is_zero(commands[-1])


def test_the_managed_controller_drives_the_simulated_robot_to_its_goal_once_active(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path
) -> None:
    world_path = ROOT / "worlds" / "demo.yaml"
    world = load_world(world_path)
    goal = world.robot().goal
    assert goal is not None
    odometry = probe.record(Odometry, "/odom", 1000)
    commands = probe.record(Twist, "/cmd_vel", 1000)
    states = probe.record(String, STATE_TOPIC, LATCHED)
    goal_pub = probe.publisher(PoseStamped, "/goal_pose")
    params = write_parameters_file(
        tmp_path / "controller.yaml", NODE_NAME, controller_parameters_for(world)
    )
    nodes = [
        start_node("simulator", simulator_parameters_for(world_path), dds_env, tmp_path),
        start_node("managed_controller", {}, dds_env, tmp_path, params),
    ]
    try:
        manager = LifecycleClient(probe, NODE_NAME)

        def send_goal() -> None:
            message = PoseStamped()
            message.header.frame_id = "odom"
            message.pose.position.x = goal.x
            message.pose.position.y = goal.y
            message.pose.orientation.w = 1.0
            goal_pub.publish(message)

        assert probe.spin_until(lambda: len(odometry) > 2, WAIT)
        assert manager.change(Transition.TRANSITION_CONFIGURE)
        send_goal()
        probe.spin_for(QUIET)
        start = odometry[-1].pose.pose.position
        assert commands == [] and (start.x, start.y) == (world.robot().pose.x, world.robot().pose.y)

        assert manager.change(Transition.TRANSITION_ACTIVATE)
        assert probe.spin_until(lambda: probe.node.count_subscribers("/goal_pose") == 1, WAIT)
        assert probe.spin_until(lambda: last_state(states) == "IDLE", WAIT)
        send_goal()
        assert probe.spin_until(lambda: last_state(states) in ("REACHED", "FAILED"), 120.0)
        assert last_state(states) == "REACHED"
        end = odometry[-1].pose.pose.position
        assert math.hypot(end.x - goal.x, end.y - goal.y) <= world.goal_tolerance + 0.05
        assert manager.change(Transition.TRANSITION_DEACTIVATE)
        assert is_zero(commands[-1])
    finally:
        statuses = [node.stop() for node in reversed(nodes)]
    assert statuses == [0, 0], "\n".join(node.log() for node in nodes)
