"""Closed loop over real DDS: `simulator` and `controller` in separate processes, lockstep sim time.

The test process sends goals on goal_pose as RViz does and watches odom, cmd_vel, collision
and the controller's ~/state. Each world runs in both avoidance modes with one pair of nodes:
the simulator's ~/reset brings the robot back (sim time back to 0) and avoidance_mode is set at
run time between the two runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from ros_probe import LATCHED, Probe
from std_msgs.msg import String
from std_srvs.srv import Empty
from visualization_msgs.msg import Marker, MarkerArray

from pronav_ros import conversions, diagnostics
from pronav_ros.cli.launcher import (
    NodeProcess,
    controller_parameters_for,
    simulator_parameters_for,
    start_node,
    write_parameters_file,
)
from pronav_ros.controller_params import NODE_NAME
from sim_node.world import load_world

pytestmark = pytest.mark.dds
ROOT = Path(__file__).resolve().parents[2]
# fig14_multi_obstacle is left out: 150 s of sim time per mode (a quarter of this file's time)
# over the same nodes as the others; it runs ROS-free in both modes in test_navigator.py
PAPER_WORLDS = ("fig07_goals", "fig08_left", "fig09_right", "fig11_rectangle")
SHIPPED_WORLDS = ("demo", "corridor", "forest", "u_trap")
FINAL = ("REACHED", "FAILED")
STARTUP = 60.0  # wall seconds: bounds on waits, never asserted on


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain)
    yield probe
    probe.close()


class Robot:
    """One robot of the loop: its controller process and what the probe sees of it."""

    def __init__(self, probe: Probe, namespace: str) -> None:
        self.probe = probe
        self.namespace = namespace
        prefix = f"{namespace}/" if namespace else ""
        self.odometry: list[Odometry] = probe.record(Odometry, f"/{prefix}odom", 1000)
        self.commands: list[Twist] = probe.record(Twist, f"/{prefix}cmd_vel", 1000)
        self.states: list[String] = probe.record(String, f"/{prefix}{NODE_NAME}/state", LATCHED)
        self.collisions: list[String] = probe.record(String, f"/{prefix}collision")
        self.goal_pub = probe.publisher(PoseStamped, f"/{prefix}goal_pose")
        self.diagnostics: list[DiagnosticArray] = []
        self.diagnostics_subscription = probe.node.create_subscription(
            DiagnosticArray, f"/{prefix}{NODE_NAME}/diagnostics", self.diagnostics.append, 10
        )
        self.goal_mark = 0
        self.controller: NodeProcess | None = None

    @property
    def ready(self) -> bool:
        """The probe sees odometry and the state, and the controller's diagnostics say that
        its odometry and scans are fresh: the loop is closed."""
        return (
            bool(self.odometry)
            and bool(self.states)
            and bool(self.diagnostics)
            and (self.goal_pub.get_subscription_count() > 0)
            and diagnostics.inputs_fresh(diagnostics.diagnostics_values(self.diagnostics[-1]), 0.5)
        )

    def stop_listening_to_diagnostics(self) -> None:
        self.probe.node.destroy_subscription(self.diagnostics_subscription)

    @property
    def position(self) -> tuple[float, float]:
        position = self.odometry[-1].pose.pose.position
        return position.x, position.y

    @property
    def time(self) -> float:
        return conversions.stamp_to_seconds(self.odometry[-1].header.stamp)

    def send_goal(self, x: float, y: float, mark: bool = True, yaw: float = 0.0) -> None:
        """A goal as RViz's "2D Goal Pose" sends it; `mark`: states from now on count."""
        if mark:
            self.goal_mark = len(self.states)
        goal = PoseStamped()
        goal.header.frame_id = "odom"
        goal.pose.position.x = x
        goal.pose.position.y = y
        goal.pose.orientation = conversions.yaw_to_quaternion(yaw)
        self.goal_pub.publish(goal)

    @property
    def yaw(self) -> float:
        return conversions.yaw_from_quaternion(self.odometry[-1].pose.pose.orientation)

    def states_since_goal(self) -> list[str]:
        return [state.data for state in self.states[self.goal_mark :]]

    def final_state(self) -> str | None:
        return next((state for state in self.states_since_goal() if state in FINAL), None)

    def log(self) -> str:
        return self.controller.log() if self.controller is not None else ""

    def describe(self) -> str:
        log = self.log()
        return (
            f"states {self.states_since_goal()}, at {self.position}, t = {self.time:.2f}, "
            f"collisions {[c.data for c in self.collisions]}\n" + "\n".join(log.splitlines()[-12:])
        )


class ClosedLoop:
    """Simulator and controller(s) of one world, started from the test process."""

    def __init__(
        self,
        probe: Probe,
        world_file: Path,
        env: dict[str, str],
        log_dir: Path,
        **controller_overrides: object,
    ) -> None:
        self.probe = probe
        self.world = load_world(world_file)
        several = len(self.world.robots) > 1
        self.robots = {
            spec.name: Robot(probe, spec.name if several else "") for spec in self.world.robots
        }
        self.processes: list[NodeProcess] = []
        try:
            self._start(world_file, env, log_dir, controller_overrides)
        except BaseException:
            self.stop()  # a loop that did not come up leaves no node behind
            raise

    def _start(
        self,
        world_file: Path,
        env: dict[str, str],
        log_dir: Path,
        controller_overrides: dict[str, object],
    ) -> None:
        probe = self.probe
        for spec in self.world.robots:
            robot = self.robots[spec.name]
            values = controller_parameters_for(self.world, robot=spec.name)
            values.update(controller_overrides)  # type: ignore[arg-type]
            params = write_parameters_file(
                log_dir / f"controller_{spec.name}.yaml", NODE_NAME, values, robot.namespace
            )
            robot.controller = start_node(
                "controller", {}, env, log_dir, params, robot.namespace and f"/{robot.namespace}"
            )
            self.processes.append(robot.controller)
        self.simulator = start_node("simulator", simulator_parameters_for(world_file), env, log_dir)
        self.processes.append(self.simulator)
        assert probe.spin_until(
            lambda: all(robot.ready for robot in self.robots.values()), STARTUP
        ), self.logs()
        for robot in self.robots.values():
            robot.stop_listening_to_diagnostics()  # the controller publishes them per step

    def logs(self) -> str:
        return "\n".join(f"--- {p.name}\n{p.log()[-2000:]}" for p in self.processes)

    def stop(self) -> list[int]:
        return [process.stop() for process in self.processes]

    @property
    def robot(self) -> Robot:
        return next(iter(self.robots.values()))

    def run_to_final(self, robots: list[Robot] | None = None) -> None:
        """Spin until every robot's controller reports REACHED or FAILED (or the world's
        timeout in sim time passes)."""
        robots = robots or list(self.robots.values())
        timeout = self.world.timeout
        start = {id(robot): robot.time for robot in robots}
        self.probe.spin_until(
            lambda: all(
                robot.final_state() is not None or robot.time - start[id(robot)] > timeout
                for robot in robots
            ),
            max(120.0, timeout),
        )

    def reset_world(self) -> None:
        client = self.probe.node.create_client(Empty, "/pronav_simulator/reset")
        assert client.wait_for_service(timeout_sec=STARTUP)
        future = client.call_async(Empty.Request())
        assert self.probe.spin_until(future.done, STARTUP)
        self.probe.node.destroy_client(client)
        for robot in self.robots.values():
            robot.odometry.clear()
        assert self.probe.spin_until(
            lambda: all(r.odometry and r.time < 1.0 for r in self.robots.values()), STARTUP
        )


@pytest.fixture
def closed_loop(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path
) -> Iterator[Callable[..., ClosedLoop]]:
    loops: list[ClosedLoop] = []

    def start(world_file: Path, **controller_overrides: object) -> ClosedLoop:
        loop = ClosedLoop(probe, world_file, dds_env, tmp_path, **controller_overrides)
        loops.append(loop)
        return loop

    yield start
    for loop in loops:
        assert loop.stop() == [0] * len(loop.processes), loop.logs()


def is_zero(twist: Twist) -> bool:
    return (twist.linear.x, twist.angular.z, twist.linear.y, twist.angular.x) == (0.0,) * 4


def distance(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def assert_reached_and_stopped(loop: ClosedLoop, robot: Robot, goal: tuple[float, float]) -> None:
    """REACHED, the last command zero, and the robot within tolerance of the goal. The probe
    may see the state before the odometry that led to it (one executor, several topics): it
    waits for its odometry to show the robot there, for at most STARTUP seconds."""
    assert robot.final_state() == "REACHED", robot.describe()
    assert loop.probe.spin_until(
        lambda: (
            bool(robot.commands)
            and is_zero(robot.commands[-1])
            and distance(robot.position, goal) <= loop.world.goal_tolerance + 0.05
        ),
        STARTUP,
    ), robot.describe()
    assert robot.collisions == [], robot.describe()


def assert_ended_safely(loop: ClosedLoop, robot: Robot, goal: tuple[float, float]) -> None:
    """Either REACHED as above, or FAILED with the robot stopped; never a collision."""
    if robot.final_state() == "REACHED":
        assert_reached_and_stopped(loop, robot, goal)
        return
    assert robot.final_state() == "FAILED", robot.describe()
    assert robot.collisions == [], robot.describe()
    assert loop.probe.spin_until(
        lambda: bool(robot.commands) and is_zero(robot.commands[-1]), STARTUP
    ), robot.describe()


# Section 6.3 as written keeps no memory of obstacles: from inside a U-trap it turns back into
# the trap. ROS-free (`pronav run worlds/u_trap.yaml --controller pronav-paper`) it gives up
# (FAILED); over DDS, where its guidance is a scan behind, it sometimes escapes. Either way it
# must end safely: stopped, no collision.
PAPER_MODE_LIMITS = {("u_trap", "paper")}


@pytest.mark.slow
@pytest.mark.parametrize("world", PAPER_WORLDS + SHIPPED_WORLDS)
def test_world_is_reached_without_collision_in_both_avoidance_modes(
    closed_loop: Callable[..., ClosedLoop], probe: Probe, world: str
) -> None:
    loop = closed_loop(ROOT / "worlds" / f"{world}.yaml", avoidance_mode="family")
    spec = loop.world.robot()
    assert spec.goal is not None
    goal = (spec.goal.x, spec.goal.y)
    for mode in ("family", "paper"):
        if mode == "paper":
            loop.reset_world()
            (result,) = probe.set_parameters(NODE_NAME, {"avoidance_mode": "paper"})
            assert result.successful, result.reason
        loop.robot.send_goal(*goal)
        loop.run_to_final()
        if (world, mode) in PAPER_MODE_LIMITS:
            assert_ended_safely(loop, loop.robot, goal)
        else:
            assert_reached_and_stopped(loop, loop.robot, goal)


@pytest.mark.slow
def test_two_robots_in_their_namespaces_cross_without_collision(
    closed_loop: Callable[..., ClosedLoop],
) -> None:
    """Both leave at once toward each other's side: each navigator tracks the other robot as a
    moving obstacle and keeps right of it, so they pass each other."""
    loop = closed_loop(ROOT / "worlds" / "two_robots.yaml")
    goals = {}
    for spec in loop.world.robots:
        assert spec.goal is not None
        goals[spec.name] = (spec.goal.x, spec.goal.y)
    for name, robot in loop.robots.items():
        robot.send_goal(*goals[name])
    loop.run_to_final()
    for name, robot in loop.robots.items():
        assert_reached_and_stopped(loop, robot, goals[name])


def test_a_crossing_person_is_tracked_moving_and_the_goal_reached_without_contact(
    closed_loop: Callable[..., ClosedLoop], probe: Probe
) -> None:
    """worlds/crossing.yaml: two people cross the robot's way. The controller node sees them only
    in its scans; its ~/obstacles markers show them moving (an arrow), and it reaches the goal
    without a contact."""
    tracks: list[MarkerArray] = probe.record(MarkerArray, f"/{NODE_NAME}/obstacles", 1000)
    loop = closed_loop(ROOT / "worlds" / "crossing.yaml")
    spec = loop.world.robot()
    assert spec.goal is not None
    loop.robot.send_goal(spec.goal.x, spec.goal.y)
    loop.run_to_final()
    assert_reached_and_stopped(loop, loop.robot, (spec.goal.x, spec.goal.y))
    arrows = [  # ADD only: the DELETEALL that clears each step's markers has type 0 (ARROW) too
        marker
        for array in tracks
        for marker in array.markers
        if marker.action == Marker.ADD and marker.type == Marker.ARROW
    ]
    assert arrows, "no moving track was ever shown"
    speeds = [
        math.hypot(m.points[1].x - m.points[0].x, m.points[1].y - m.points[0].y) for m in arrows
    ]
    assert float(np.median(speeds)) == pytest.approx(0.8, abs=0.25)  # people walk at 0.8 m/s


def open_world(tmp_path: Path) -> Path:
    """A world without obstacles: the robot at the origin facing +x."""
    path = tmp_path / "open.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.25},
                "laser": {"beams": 180, "range_max": 10.0},
                "timeout": 60.0,
            }
        )
    )
    return path


@pytest.mark.parametrize("yaw", [2.5, -1.2])
def test_a_goal_with_a_heading_ends_within_goal_yaw_tolerance_of_it(
    closed_loop: Callable[..., ClosedLoop], probe: Probe, yaw: float
) -> None:
    loop = closed_loop(ROOT / "worlds" / "fig11_rectangle.yaml", goal_yaw_tolerance=0.25)
    robot = loop.robot
    robot.send_goal(0.0, 0.0, yaw=yaw)
    loop.run_to_final()
    assert_reached_and_stopped(loop, robot, (0.0, 0.0))
    error = abs(math.remainder(robot.yaw - yaw, 2.0 * math.pi))
    assert error <= 0.25, robot.describe()
    # it was not there by chance: the position was reached first, then the heading turned to
    assert "ALIGNING" in robot.states_since_goal(), robot.describe()


def test_new_goal_preempts_the_current_one(
    closed_loop: Callable[..., ClosedLoop], probe: Probe, tmp_path: Path
) -> None:
    loop = closed_loop(open_world(tmp_path))
    robot = loop.robot
    robot.send_goal(10.0, 0.0)
    assert probe.spin_until(lambda: robot.position[0] > 2.0, STARTUP), robot.describe()
    robot.send_goal(0.0, 6.0, mark=False)
    loop.run_to_final()
    assert "REACHED" not in robot.states_since_goal()[:-1], robot.describe()
    assert_reached_and_stopped(loop, robot, (0.0, 6.0))
    assert "goal (0.000, 6.000) replaces (10.000, 0.000)" in robot.log()


def test_moving_goal_is_intercepted(
    closed_loop: Callable[..., ClosedLoop], probe: Probe, tmp_path: Path
) -> None:
    loop = closed_loop(open_world(tmp_path))
    robot = loop.robot
    start_time = robot.time
    speed = 0.3  # m/s along +y, re-published at every odometry message (20 Hz of sim time)
    published: list[tuple[float, float]] = []

    def goal_at(time: float) -> tuple[float, float]:
        return (6.0, -3.0 + speed * (time - start_time))

    def republish(msg: Odometry) -> None:
        if robot.final_state() is None:
            published.append(goal_at(conversions.stamp_to_seconds(msg.header.stamp)))
            robot.send_goal(*published[-1], mark=False)

    robot.send_goal(*goal_at(start_time))
    probe.node.create_subscription(Odometry, "/odom", republish, 1000)
    loop.run_to_final()
    assert robot.final_state() == "REACHED", robot.describe()
    assert distance(published[-1], published[0]) > 1.5  # the goal really moved
    # the probe's odometry may lag the state that ended the run: wait for it to catch up
    assert probe.spin_until(
        lambda: (
            is_zero(robot.commands[-1])
            and distance(robot.position, published[-1]) <= loop.world.goal_tolerance + 0.1
        ),
        STARTUP,
    ), robot.describe()
    assert robot.collisions == []
