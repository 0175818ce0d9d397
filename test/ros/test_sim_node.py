"""The simulator node over real DDS, in its own process: real time, lockstep, robots, errors,
moving obstacles and a base that answers late."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.qos import qos_profile_sensor_data
from ros_probe import LATCHED, NodeProcess, Probe, executable, ros_arguments
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String
from std_srvs.srv import Empty
from visualization_msgs.msg import MarkerArray

from pronav_core.types import Command
from pronav_ros.conversions import stamp_to_seconds, yaw_from_quaternion
from sim_node.engine import Engine
from sim_node.world import load_world

pytestmark = pytest.mark.dds

WORLD = """\
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 5.0, y: 0.0}
laser: {beams: 36, range_max: 8.0, rate: 10.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
obstacles:
  - {type: circle, x: 2.0, y: 0.0, radius: 0.5}
  - {type: polygon, points: [[-3, -1], [-2, -1], [-2, 1], [-3, 1]]}
"""


@pytest.fixture
def world_file(tmp_path: Path) -> Path:
    path = tmp_path / "world.yaml"
    path.write_text(WORLD)
    return path


@pytest.fixture
def probe(dds_domain: int):
    probe = Probe(dds_domain, "sim_probe")
    yield probe
    probe.close()


def start_simulator(
    world_file: Path, env: dict[str, str], tmp_path: Path, **parameters: object
) -> NodeProcess:
    command = [
        executable("simulator"),
        str(world_file),
        *ros_arguments({"step_rate": 20.0, **parameters}),
    ]  # type: ignore[dict-item]
    return NodeProcess("simulator", command, env, tmp_path / "simulator.log")


def twist(v: float, w: float = 0.0) -> Twist:
    message = Twist()
    message.linear.x, message.angular.z = v, w
    return message


def test_real_time_odometry_scan_and_clock_follow_cmd_vel(world_file, dds_env, probe, tmp_path):
    simulator = start_simulator(world_file, dds_env, tmp_path, real_time_factor=1.0)
    try:
        odometry = probe.record(Odometry, "odom")
        scans = probe.record(LaserScan, "scan", qos_profile_sensor_data)
        clocks = probe.record(Clock, "/clock", qos_profile_sensor_data)
        markers = probe.record(MarkerArray, "obstacles", LATCHED)
        commands = probe.publisher(Twist, "cmd_vel")
        assert probe.wait_for_subscribers([commands]), simulator.log()
        assert probe.spin_until(lambda: odometry and scans and clocks and markers, 20.0)
        start = stamp_to_seconds(odometry[-1].header.stamp)
        moving = lambda: odometry and stamp_to_seconds(odometry[-1].header.stamp) > start + 1.0  # noqa: E731
        while not moving():
            commands.publish(twist(0.4))
            probe.spin_for(0.05)
            assert simulator.running(), simulator.log()
        last = odometry[-1]
        assert (last.header.frame_id, last.child_frame_id) == ("odom", "base_link")
        assert last.twist.twist.linear.x == pytest.approx(0.4)
        assert 0.1 < last.pose.pose.position.x < 1.0
        stamps = [stamp_to_seconds(m.clock) for m in clocks]
        assert all(b > a for a, b in itertools.pairwise(stamps))
        assert all(round((b - a) / 0.05) >= 1 for a, b in itertools.pairwise(stamps))
        steps = [stamp_to_seconds(m.header.stamp) / 0.05 for m in odometry]
        assert all(abs(step - round(step)) < 1e-6 for step in steps)
        scan = scans[-1]
        assert len(scan.ranges) == 36 and scan.header.frame_id == "base_link"
        at_scan = next(m for m in odometry if m.header.stamp == scan.header.stamp)
        ahead = scan.ranges[18]  # beam 18 of 36 looks straight ahead (angle 0)
        assert scan.angle_min + 18 * scan.angle_increment == pytest.approx(0.0, abs=1e-6)
        assert ahead == pytest.approx(1.5 - at_scan.pose.pose.position.x, abs=1e-5)
        assert math.isinf(scan.ranges[9])  # straight right: nothing within 8 m
        assert [m.ns for m in markers[-1].markers[1:]] == ["circles", "polygons"]
        # commands stop: after cmd_timeout (0.5 s sim) the robot is brought to rest
        stopped_at = len(odometry)
        assert probe.spin_until(
            lambda: odometry[-1].twist.twist.linear.x == 0.0 and len(odometry) > stopped_at, 20.0
        )
        still = odometry[-1]
        assert stamp_to_seconds(still.header.stamp) - stamp_to_seconds(last.header.stamp) >= 0.5
    finally:
        assert simulator.stop() == 0, simulator.log()


def test_lockstep_steps_once_per_answer_exactly_as_the_engine(world_file, dds_env, probe, tmp_path):
    simulator = start_simulator(
        world_file, dds_env, tmp_path, real_time_factor=0.0, lockstep_timeout=30.0
    )
    try:
        odometry = probe.record(Odometry, "odom")
        clocks = probe.record(Clock, "/clock", qos_profile_sensor_data)
        collisions = probe.record(String, "collision")
        commands = probe.publisher(Twist, "cmd_vel")
        assert probe.wait_for_subscribers([commands]), simulator.log()
        reset = probe.node.create_client(Empty, "/pronav_simulator/reset")
        assert reset.wait_for_service(timeout_sec=20.0)
        # the first odometry may have gone out before we listened: reset to hear t = 0 again
        assert probe.spin_until(reset.call_async(Empty.Request()).done, 10.0)
        assert probe.spin_until(lambda: odometry, 10.0)
        probe.spin_for(0.3)
        assert {stamp_to_seconds(m.header.stamp) for m in odometry} == {0.0}
        odometry.clear()
        plan = [Command(1.0, 0.3 * math.sin(k / 5.0)) for k in range(60)]
        for command in plan:  # one answer per odometry message
            answered = len(odometry)
            commands.publish(twist(command.v, command.w))
            assert probe.spin_until(lambda n=answered: len(odometry) > n, 10.0), simulator.log()
        probe.spin_for(0.5)  # no answer: lockstep must not step on its own
        assert len(odometry) == len(plan)
        engine = Engine(load_world(world_file))
        for command in plan:
            engine.step({"robot": command}, 0.05)
        last = odometry[-1]
        assert stamp_to_seconds(last.header.stamp) == pytest.approx(engine.time, abs=1e-9)
        assert stamp_to_seconds(clocks[-1].clock) == pytest.approx(engine.time, abs=1e-9)
        pose = engine.pose()
        assert last.pose.pose.position.x == pose.x and last.pose.pose.position.y == pose.y
        assert yaw_from_quaternion(last.pose.pose.orientation) == pytest.approx(pose.yaw)
        # the robot drove into the circle at (2, 0): one collision event, robot stopped
        assert engine.collision_count() == 1
        assert probe.spin_until(lambda: collisions, 5.0)
        event = json.loads(collisions[0].data)
        assert event["robot"] == "robot" and event["obstacle"].startswith("circle 0")
        assert event["robot_at_fault"] is True
        assert last.twist.twist.linear.x == 0.0
        # an initial pose (RViz's "2D Pose Estimate") puts the robot there, at rest
        initial = PoseWithCovarianceStamped()
        initial.header.frame_id = "odom"
        initial.pose.pose.position.x, initial.pose.pose.position.y = -1.0, 0.5
        orientation = initial.pose.pose.orientation
        orientation.z, orientation.w = math.sin(0.5), math.cos(0.5)
        poses = probe.publisher(PoseWithCovarianceStamped, "initialpose")
        assert probe.wait_for_subscribers([poses])
        poses.publish(initial)
        probe.spin_for(0.3)
        count = len(odometry)
        commands.publish(twist(0.0))
        assert probe.spin_until(lambda: len(odometry) > count, 10.0)
        placed = odometry[-1].pose.pose
        assert (placed.position.x, placed.position.y) == (-1.0, 0.5)
        assert yaw_from_quaternion(placed.orientation) == pytest.approx(1.0)
        # reset: back to the start at time 0
        count = len(odometry)
        assert probe.spin_until(reset.call_async(Empty.Request()).done, 10.0)
        assert probe.spin_until(lambda: len(odometry) > count, 10.0)
        assert stamp_to_seconds(odometry[-1].header.stamp) == 0.0
        assert odometry[-1].pose.pose.position.x == 0.0
    finally:
        assert simulator.stop() == 0, simulator.log()


def test_several_robots_have_their_own_namespaces_and_see_each_other(dds_env, probe, tmp_path):
    world_file = Path(__file__).resolve().parents[2] / "worlds" / "two_robots.yaml"
    simulator = start_simulator(world_file, dds_env, tmp_path, real_time_factor=0.0)
    try:
        odometry = {name: probe.record(Odometry, f"/{name}/odom") for name in ("r1", "r2")}
        scans = {
            name: probe.record(LaserScan, f"/{name}/scan", qos_profile_sensor_data)
            for name in ("r1", "r2")
        }
        commands = {name: probe.publisher(Twist, f"/{name}/cmd_vel") for name in ("r1", "r2")}
        assert probe.wait_for_subscribers(commands.values()), simulator.log()
        reset = probe.node.create_client(Empty, "/pronav_simulator/reset")
        assert reset.wait_for_service(timeout_sec=20.0)
        assert probe.spin_until(reset.call_async(Empty.Request()).done, 10.0)
        assert probe.spin_until(lambda: all(odometry.values()) and all(scans.values()), 10.0)
        assert odometry["r1"][-1].child_frame_id == "r1/base_link"
        assert odometry["r2"][-1].header.frame_id == "odom"
        assert scans["r2"][-1].header.frame_id == "r2/base_link"
        assert odometry["r1"][-1].pose.pose.position.y == -3.0
        assert odometry["r2"][-1].pose.pose.position.y == 3.0
        # r2 is 6 m from r1, at bearing 90 deg - 0.54 rad in r1's frame: a return at 5.75 m
        scan = scans["r1"][-1]
        beam = round((math.pi / 2 - 0.5404195 - scan.angle_min) / scan.angle_increment)
        assert scan.ranges[beam] == pytest.approx(5.75, abs=0.02)
        # lockstep waits for both robots: r1's answer alone does not step
        count = len(odometry["r1"])
        commands["r1"].publish(twist(0.5))
        probe.spin_for(0.5)
        assert len(odometry["r1"]) == count
        commands["r2"].publish(twist(0.5))
        assert probe.spin_until(lambda: len(odometry["r1"]) > count, 10.0)
        assert stamp_to_seconds(odometry["r1"][-1].header.stamp) == pytest.approx(0.05)
    finally:
        assert simulator.stop() == 0, simulator.log()


def test_lockstep_waits_no_more_for_a_standing_robot_that_missed_its_answer_but_for_a_moving_one(
    dds_env, probe, tmp_path
):
    world_file = Path(__file__).resolve().parents[2] / "worlds" / "two_robots.yaml"
    simulator = start_simulator(
        world_file, dds_env, tmp_path, real_time_factor=0.0, lockstep_timeout=5.0
    )
    try:
        odometry = {name: probe.record(Odometry, f"/{name}/odom") for name in ("r1", "r2")}
        commands = {name: probe.publisher(Twist, f"/{name}/cmd_vel") for name in ("r1", "r2")}
        assert probe.wait_for_subscribers(commands.values()), simulator.log()
        reset = probe.node.create_client(Empty, "/pronav_simulator/reset")
        assert reset.wait_for_service(timeout_sec=20.0)
        assert probe.spin_until(reset.call_async(Empty.Request()).done, 10.0)
        assert probe.spin_until(lambda: bool(odometry["r1"]), 10.0)

        def stamp() -> float:
            return stamp_to_seconds(odometry["r1"][-1].header.stamp)

        # r2 (told nothing: a controller without a goal, say) never answers: one step after
        # lockstep_timeout
        commands["r1"].publish(twist(0.5))
        assert probe.spin_until(lambda: stamp() == pytest.approx(0.05), 15.0)
        # from then on r1's answer alone steps, well within lockstep_timeout (5 s)
        for step in (2, 3, 4):
            commands["r1"].publish(twist(0.5))
            assert probe.spin_until(lambda s=step: stamp() == pytest.approx(0.05 * s), 2.5)
        # r2 answers again: it is waited for again, r1's answer alone no longer steps
        commands["r2"].publish(twist(0.0))
        commands["r1"].publish(twist(0.5))
        assert probe.spin_until(lambda: stamp() == pytest.approx(0.25), 2.5)
        commands["r1"].publish(twist(0.5))
        probe.spin_for(0.5)
        assert stamp() == pytest.approx(0.25)
        commands["r2"].publish(twist(0.0))
        assert probe.spin_until(lambda: stamp() == pytest.approx(0.30), 2.5)
        # r1, told to move, now misses its answer: a step after lockstep_timeout, and still
        # r1 is waited for (a slow controller holds the loop), r2's answers alone do not step
        commands["r2"].publish(twist(0.0))
        assert probe.spin_until(lambda: stamp() == pytest.approx(0.35), 15.0)
        commands["r2"].publish(twist(0.0))
        probe.spin_for(2.5)
        assert stamp() == pytest.approx(0.35)
    finally:
        assert simulator.stop() == 0, simulator.log()


def test_lockstep_beside_an_idle_controller_runs_at_real_time_until_a_goal_comes(
    dds_env, probe, tmp_path
):
    """sim.launch.py's pair before a goal: the controller, idle, answers nothing. After the
    first lockstep_timeout (1 s) no robot is waited for, and the world steps at real time
    (it crawled at a step per lockstep_timeout: 0.55 s of sim time in 12 s)."""
    world_file = Path(__file__).resolve().parents[2] / "worlds" / "demo.yaml"
    simulator = start_simulator(world_file, dds_env, tmp_path, real_time_factor=0.0)
    controller = NodeProcess(
        "controller",
        [
            executable("controller"),
            *ros_arguments({"use_sim_time": True, "control_frequency": 0.0}),
        ],
        dds_env,
        tmp_path / "controller.log",
    )
    try:
        clocks = probe.record(Clock, "/clock", qos_profile_sensor_data)
        assert probe.spin_until(lambda: "ready" in controller.log() and bool(clocks), 60.0)
        probe.spin_for(2.0)  # past the first lockstep_timeout
        start = clocks[-1].clock.sec + clocks[-1].clock.nanosec * 1e-9
        probe.spin_for(5.0)
        advanced = clocks[-1].clock.sec + clocks[-1].clock.nanosec * 1e-9 - start
        assert 2.0 < advanced < 6.0, advanced  # 5 s of wall time; a loaded machine steps later
    finally:
        assert controller.stop() == 0, controller.log()
        assert simulator.stop() == 0, simulator.log()


MOVING_WORLD = """\
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 6.0, y: 0.0}
laser: {beams: 36, range_max: 8.0, rate: 10.0, dropouts: [[1.0, 1.5]], sweep_time: 0.05}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
dynamics: {command_latency: 0.07, response_time: 0.1, odometry_noise: {v: 0.02, w: 0.03}}
obstacles:
  - {type: circle, radius: 0.4, keyframes: [[0, 3, -3], [3, 3, 3]], loop: true}
  - {type: circle, x: -3.0, y: 2.0, radius: 0.3, velocity: [0.5, 0.0]}
  - {type: circle, x: 2.0, y: 2.5, radius: 0.3}
"""


def test_a_moving_world_with_a_late_base_steps_exactly_as_the_ros_free_engine(
    dds_env, probe, tmp_path
):
    world_file = tmp_path / "moving.yaml"
    world_file.write_text(MOVING_WORLD)
    simulator = start_simulator(
        world_file, dds_env, tmp_path, real_time_factor=0.0, lockstep_timeout=30.0, seed=3
    )
    try:
        odometry = probe.record(Odometry, "odom")
        scans = probe.record(LaserScan, "scan", qos_profile_sensor_data)
        states = probe.record(String, "/pronav_simulator/obstacle_states")
        markers = probe.record(MarkerArray, "obstacles", LATCHED)
        commands = probe.publisher(Twist, "cmd_vel")
        assert probe.wait_for_subscribers([commands]), simulator.log()
        reset = probe.node.create_client(Empty, "/pronav_simulator/reset")
        assert reset.wait_for_service(timeout_sec=20.0)
        assert probe.spin_until(reset.call_async(Empty.Request()).done, 10.0)
        assert probe.spin_until(lambda: odometry and scans and states, 10.0)
        probe.spin_for(0.3)
        for recorded in (odometry, scans, states):
            recorded.clear()  # from here on: t = 0 again, every message once
        assert probe.spin_until(reset.call_async(Empty.Request()).done, 10.0)
        assert probe.spin_until(lambda: odometry and scans and states, 10.0)
        plan = [Command(1.0, 0.6 * math.sin(k / 7.0)) for k in range(50)]
        for command in plan:
            answered = len(odometry)
            commands.publish(twist(command.v, command.w))
            assert probe.spin_until(lambda n=answered: len(odometry) > n, 10.0), simulator.log()
        probe.spin_for(0.5)
        # the ROS-free engine, stepped with the same commands, scanning at the same instants
        engine = Engine(load_world(world_file), seed=3)
        expected_odometry = [engine.odometry()]
        expected_scans = {0.0: engine.scan().ranges}
        for command in plan:
            engine.step({"robot": command}, 0.05)
            expected_odometry.append(engine.odometry())
            now = round(engine.time, 9)
            if round(now / 0.1, 6).is_integer() and not 1.0 <= now < 1.5:
                expected_scans[now] = engine.scan().ranges
        assert len(odometry) == len(expected_odometry)
        for message, (pose, velocity) in zip(odometry, expected_odometry, strict=True):
            assert message.pose.pose.position.x == pose.x
            assert message.pose.pose.position.y == pose.y
            assert yaw_from_quaternion(message.pose.pose.orientation) == pytest.approx(pose.yaw)
            assert message.twist.twist.linear.x == velocity.v
            assert message.twist.twist.angular.z == velocity.w
        assert engine.odometry()[0] != engine.pose()  # the noise made the odometry drift
        stamps = [round(stamp_to_seconds(m.header.stamp), 9) for m in scans]
        assert stamps == sorted(expected_scans)  # none in the dropout [1.0, 1.5)
        for message in scans:
            expected = expected_scans[round(stamp_to_seconds(message.header.stamp), 9)]
            np.testing.assert_allclose(np.asarray(message.ranges), expected, rtol=1e-6)
        # the true states at the laser's rate (also in the dropout), as the engine has them
        last = json.loads(states[-1].data)
        assert [round(json.loads(m.data)["time"], 9) for m in states] == [
            round(0.1 * k, 9) for k in range(26)
        ]
        circles, velocities = engine.moving_obstacles(last["time"])
        assert [o["id"] for o in last["obstacles"]] == [0, 1]
        for state, circle, velocity in zip(last["obstacles"], circles, velocities, strict=True):
            assert (state["x"], state["y"], state["radius"]) == pytest.approx(tuple(circle))
            assert (state["vx"], state["vy"]) == pytest.approx(tuple(velocity))
        moving = [m for m in markers[-1].markers if m.ns == "moving_circles"]
        assert [m.ns for m in markers[-1].markers[1:]].count("circles") == 1
        np.testing.assert_allclose(
            [(m.pose.position.x, m.pose.position.y) for m in moving], circles[:, :2], atol=1e-9
        )
    finally:
        assert simulator.stop() == 0, simulator.log()


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (
            "obstacles:\n  - {type: circle, x: 5.0, y: 0.0, radius: -1.0}\n",
            "obstacles[0].radius = -1.0 must be > 0",
        ),
        ("robot: {x: 0.0, y: 0.0}\nlaser: {beems: 10}\n", "laser.beems is not a known key"),
        (
            "obstacles:\n  - {type: circle, radius: 0.3, keyframes: [[0, 5, 0], [0, 6, 0]]}\n",
            "obstacles[0].keyframes[1].t = 0.0 must be > the time before it, 0.0",
        ),
        (
            "obstacles:\n  - {type: circle, radius: 0.3, keyframes: [[0, 5, 0], [1, 6, 0]],"
            " loop: maybe}\n",
            "obstacles[0].loop = 'maybe' must be true or false",
        ),
        (
            "obstacles:\n  - {type: circle, x: 5, y: 0, radius: 0.3, velocity: [1]}\n",
            "obstacles[0].velocity = [1] must be a list [vx, vy]",
        ),
        ("goal: {x: 5, y: 0, velocity: [0, .nan]}\n", "goal.velocity.vy = nan must be finite"),
        ("laser: {dropouts: [[3.0, 2.0]]}\n", "laser.dropouts[0].t_end = 2.0 must be > t_start"),
        ("laser: {sweep_time: -1}\n", "laser.sweep_time = -1.0 must be >= 0"),
        ("dynamics: {lag: 0.1}\n", "dynamics.lag is not a known key"),
        (
            "dynamics: {odometry_noise: {w: -0.1}}\n",
            "dynamics.odometry_noise.w = -0.1 must be >= 0",
        ),
        ("laser: {mount: {pitch: 0.3}}\n", "laser.mount roll = 0.0, pitch = 0.3 tilt the scan"),
        (  # the scans in base_link could not say where the laser is: refused at start
            "laser: {mount: {x: 0.1, roll: 3.141592653589793}}\n",
            "the laser is mounted off the robot centre",
        ),
    ],
)
def test_a_bad_world_file_stops_the_node_with_a_clear_error(content, expected, dds_env, tmp_path):
    world_file = tmp_path / "bad.yaml"
    world_file.write_text(content)
    result = subprocess.run(
        [executable("simulator"), str(world_file)],
        env=dds_env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert f"{world_file}: {expected}" in result.stderr
    assert "Traceback" not in result.stderr + result.stdout


def test_an_unknown_parameter_stops_the_node_with_the_known_ones(world_file, dds_env, tmp_path):
    result = subprocess.run(
        [
            executable("simulator"),
            str(world_file),
            *ros_arguments({"step_rat": 20.0, "use_sim_time": False}),
        ],  # type: ignore[dict-item]
        env=dds_env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert "unknown parameter(s) step_rat; known: world_file, " in result.stderr
    assert "Traceback" not in result.stderr + result.stdout


def test_start_up_values_keep_their_table_descriptor_read_only_and_ranged(
    world_file, dds_env, probe, tmp_path
):
    """A value given at start-up is declared from the table: read-only stays read-only."""
    simulator = start_simulator(world_file, dds_env, tmp_path, seed=3, real_time_factor=1.0)
    try:
        assert probe.spin_until(lambda: "world " in simulator.log(), 20.0), simulator.log()
        refused = probe.set_parameters("pronav_simulator", [("seed", 4), ("step_rate", -1.0)])
        assert [result.successful for result in refused] == [False, False]
        assert probe.get_parameters("pronav_simulator", ["seed", "step_rate", "world_file"]) == [
            3,
            20.0,
            str(world_file),
        ]
    finally:
        assert simulator.stop() == 0, simulator.log()
