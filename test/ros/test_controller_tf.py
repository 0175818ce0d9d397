"""The controller and TF over real DDS: goals in `map`, transforms that are missing, the laser's
mount from /tf_static, each node in its own process.

Transforms come from a helper process with tf2_ros's broadcasters (test/helpers/tf_publisher.py:
/tf_static transient local, as robot_state_publisher and a static_transform_publisher send them).
The robot is the project's simulator in lockstep sim time, or the probe standing in for one.
"""

from __future__ import annotations

import math
import signal
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from ros_probe import LATCHED, NodeProcess, Probe, executable, ros_arguments
from standing_robot import StandingRobot, is_zero
from std_msgs.msg import String

from pronav_ros import diagnostics
from pronav_ros.cli.launcher import (
    controller_parameters_for,
    simulator_parameters_for,
    start_node,
    write_parameters_file,
)
from pronav_ros.controller_params import NODE_NAME
from sim_node.world import load_world

pytestmark = pytest.mark.dds
STATE_TOPIC = f"/{NODE_NAME}/state"
TF_PUBLISHER = Path(__file__).resolve().parents[1] / "helpers" / "tf_publisher.py"
WAIT = 30.0  # wall seconds: bound on every wait, never asserted on
# map -> odom: 2 m along x, 1 m along y, a quarter turn (a localization that is no identity)
MAP_TO_ODOM = ("map", "odom", "2.0", "1.0", "0.0", "0.0", "0.0", str(0.5 * math.pi))


def map_to_odom(x: float, y: float) -> tuple[float, float]:
    """A point of `map` in `odom` under MAP_TO_ODOM (p_map = R p_odom + t: its inverse)."""
    return y - 1.0, 2.0 - x


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain, "tf_probe")
    yield probe
    probe.close()


@pytest.fixture
def processes(dds_env: dict[str, str], tmp_path: Path) -> Iterator[Callable[..., NodeProcess]]:
    """Start a node process (name, command); every one is stopped at the end."""
    started: list[NodeProcess] = []

    def start(name: str, command: list[str]) -> NodeProcess:
        node = NodeProcess(name, command, dds_env, tmp_path / f"{name}{len(started)}.log")
        started.append(node)
        return node

    yield start
    for node in started:
        node.stop()


def tf_publisher(start: Callable[..., NodeProcess], *statics: tuple[str, ...]) -> NodeProcess:
    command = [sys.executable, str(TF_PUBLISHER)]
    for static in statics:
        command += ["--static", *static]
    return start("tf_publisher", command)


def last_state(states: list[String]) -> str | None:
    return states[-1].data if states else None


def test_a_goal_in_map_is_reached_where_a_static_map_to_odom_puts_it(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path
) -> None:
    world_file = tmp_path / "open.yaml"
    world_file.write_text(
        yaml.safe_dump(
            {
                "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.2},
                "goal": {"x": 1.0, "y": 0.0},
                "laser": {"beams": 360, "range_max": 10.0, "rate": 20.0},
                "limits": {"v_max": 1.0, "w_max": 2.0, "a_max": 2.0, "alpha_max": 4.0},
                "timeout": 60.0,
                "goal_tolerance": 0.2,
                "obstacles": [],
            }
        )
    )
    odometry = probe.record(Odometry, "/odom", 1000)
    states = probe.record(String, STATE_TOPIC, LATCHED)
    fresh: list[DiagnosticArray] = []
    probe.node.create_subscription(DiagnosticArray, f"/{NODE_NAME}/diagnostics", fresh.append, 10)
    goal_pub = probe.publisher(PoseStamped, "/goal_pose")
    world = load_world(world_file)
    params = write_parameters_file(
        tmp_path / "controller.yaml", NODE_NAME, controller_parameters_for(world), ""
    )
    nodes = [
        NodeProcess(
            "tf_publisher",
            [sys.executable, str(TF_PUBLISHER), "--static", *MAP_TO_ODOM],
            dds_env,
            tmp_path / "tf_publisher.log",
        ),
        start_node("controller", {}, dds_env, tmp_path, params),
        start_node("simulator", simulator_parameters_for(world_file), dds_env, tmp_path),
    ]
    try:
        assert probe.spin_until(
            lambda: (
                bool(odometry)
                and bool(fresh)
                and goal_pub.get_subscription_count() > 0
                and diagnostics.inputs_fresh(diagnostics.diagnostics_values(fresh[-1]), 0.5)
            ),
            WAIT,
        ), "\n".join(node.log()[-1500:] for node in nodes)
        goal = PoseStamped()
        goal.header.frame_id = "map"  # stamp 0: the latest transform, as RViz's tool sends it
        goal.pose.position.x, goal.pose.position.y = 1.0, -1.0
        goal.pose.orientation.w = 1.0
        mark = len(states)
        goal_pub.publish(goal)
        assert probe.spin_until(
            lambda: any(s.data in ("REACHED", "FAILED") for s in states[mark:]), 2.0 * WAIT
        ), "\n".join(node.log()[-1500:] for node in nodes)
        assert [s.data for s in states[mark:]][-1] == "REACHED"
        position = odometry[-1].pose.pose.position
        target = map_to_odom(1.0, -1.0)  # (-2, 1) in odom: where TF puts the goal
        assert math.hypot(position.x - target[0], position.y - target[1]) <= 0.2 + 0.05
        assert math.hypot(position.x - 1.0, position.y + 1.0) > 3.0  # not the map numbers
        assert "goal (-2.000, 1.000) accepted" in nodes[1].log()
    finally:
        for node in nodes:
            node.stop()


def test_a_missing_transform_stops_the_robot_naming_the_pair_and_it_drives_once_tf_has_it(
    probe: Probe, processes: Callable[..., NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel", 1000)
    states = probe.record(String, STATE_TOPIC, LATCHED)
    controller = processes(
        "controller",
        [
            executable("controller"),
            *ros_arguments({"control_frequency": 0.0, "transform_timeout": 0.3}),
        ],
    )
    robot = StandingRobot(probe)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(
        lambda: bool(commands) and commands[-1].linear.x > 0.0 and last_state(states) == "TRACKING",
        WAIT,
    ), controller.log()

    lines = len(controller.log().splitlines())
    robot.send_goal(1.0, -1.0, frame="map")  # no localization yet: no map -> odom
    assert probe.spin_until(lambda: last_state(states) == "STALE", WAIT), controller.log()
    assert probe.spin_until(lambda: is_zero(commands[-1]), WAIT)
    stale = [line for line in controller.log().splitlines()[lines:] if "STALE:" in line]
    assert len(stale) == 1 and "no transform odom <- map" in stale[0], stale
    assert "IDLE" in [s.data for s in states]  # held still while it waited for transform_timeout
    mark = len(commands)
    probe.spin_for(0.5)
    assert all(is_zero(command) for command in commands[mark:])
    assert controller.log().count("waits for its transform") == 1

    tf_publisher(processes, MAP_TO_ODOM)  # localization comes up
    assert probe.spin_until(
        lambda: last_state(states) in ("TRACKING", "ALIGNING") and not is_zero(commands[-1]),
        WAIT,
    ), controller.log()
    assert "goal (-2.000, 1.000) accepted" in controller.log()
    assert "resuming" in controller.log()
    assert controller.running()


def test_the_laser_mount_comes_from_tf_and_a_tilted_laser_is_refused_naming_the_pair(
    probe: Probe, processes: Callable[..., NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel", 1000)
    states = probe.record(String, STATE_TOPIC, LATCHED)
    tf_publisher(
        processes,
        ("base_link", "laser", "0.1", "0.0", "0.2", str(math.pi), "0.0", "0.0"),  # upside down
        ("base_link", "tilted", "0.1", "0.0", "0.2", "0.5", "0.0", "0.0"),
    )
    controller = processes(
        "controller",
        [
            executable("controller"),
            *ros_arguments({"control_frequency": 0.0, "scan_timeout": 0.3}),
        ],
    )
    fresh: list[DiagnosticArray] = []
    probe.node.create_subscription(DiagnosticArray, f"/{NODE_NAME}/diagnostics", fresh.append, 10)
    robot = StandingRobot(probe)
    robot.scan.header.frame_id = "laser"
    # scans that came before the node had /tf_static were refused: wait for placed ones
    assert probe.spin_until(
        lambda: (
            bool(fresh) and diagnostics.inputs_fresh(diagnostics.diagnostics_values(fresh[-1]), 0.2)
        ),
        WAIT,
    ), controller.log()
    mark = len(states)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(
        lambda: bool(commands) and commands[-1].linear.x > 0.0 and last_state(states) == "TRACKING",
        WAIT,
    ), controller.log()
    assert "STALE" not in [s.data for s in states[mark:]]

    robot.scan.header.frame_id = "tilted"
    assert probe.spin_until(lambda: last_state(states) == "STALE", WAIT), controller.log()
    assert probe.spin_until(lambda: is_zero(commands[-1]), WAIT)
    log = controller.log()
    assert (
        log.count("scan message refused: transform base_link <- tilted refused: laser tilted") == 1
    )
    stale = [line for line in log.splitlines() if "STALE:" in line]
    assert len(stale) == 1 and "base_link <- tilted" in stale[0], stale

    robot.scan.header.frame_id = "laser"
    assert probe.spin_until(
        lambda: last_state(states) == "TRACKING" and commands[-1].linear.x > 0.0, WAIT
    ), controller.log()
    assert controller.running()


def test_a_goal_in_map_whose_transform_stops_coming_stops_the_robot_until_it_comes_back(
    probe: Probe, processes: Callable[..., NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel", 1000)
    states = probe.record(String, STATE_TOPIC, LATCHED)
    controller = processes(
        "controller",
        [
            executable("controller"),
            # inputs may pause while the probe waits for a process: only the transform ages
            *ros_arguments(
                {
                    "control_frequency": 0.0,
                    "transform_timeout": 0.3,
                    "odom_timeout": 3.0,
                    "scan_timeout": 3.0,
                }
            ),
        ],
    )
    localization = ["--moving", "map", "odom", "-1.0", "0.0", "0.0"]  # on /tf at 20 Hz
    publisher = processes("tf_publisher", [sys.executable, str(TF_PUBLISHER), *localization])
    robot = StandingRobot(probe)
    robot.send_goal(3.0, 0.0, frame="map")  # (4, 0) in odom
    assert probe.spin_until(
        lambda: bool(commands) and commands[-1].linear.x > 0.0 and last_state(states) == "TRACKING",
        WAIT,
    ), controller.log()
    assert "goal (4.000, 0.000) accepted" in controller.log()
    # (a goal sent before the node had the first /tf may have waited for it: STALE, resumed)
    lines = len(controller.log().splitlines())

    publisher.stop(signal.SIGKILL)  # the localization dies: its latest map -> odom grows old
    assert probe.spin_until(lambda: last_state(states) == "STALE", WAIT), controller.log()
    assert probe.spin_until(lambda: is_zero(commands[-1]), WAIT)
    stale = [line for line in controller.log().splitlines()[lines:] if "STALE:" in line]
    assert len(stale) == 1 and "transform odom <- map is " in stale[0], stale
    assert "s old (transform_timeout 0.3 s)" in stale[0], stale

    processes("tf_publisher", [sys.executable, str(TF_PUBLISHER), *localization])
    assert probe.spin_until(
        lambda: last_state(states) in ("TRACKING", "ALIGNING") and commands[-1].linear.x > 0.0,
        WAIT,
    ), controller.log()
    assert controller.running()
