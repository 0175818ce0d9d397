"""The simulator's /tf and /tf_static over real DDS: a tf2_ros listener in another process looks
them up and finds the odometry, the laser's mount and the localization's correction; the
recorder keeps /tf_static latched in its bag; the controller, through TF, reaches a goal in map
in the true world while the odometry drifts."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from ros_probe import LATCHED, NodeProcess, Probe, executable, ros_arguments
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String
from std_srvs.srv import Empty
from tf2_msgs.msg import TFMessage
from tf2_ros import Buffer, TransformListener

from pronav_core.types import Command
from pronav_ros import diagnostics
from pronav_ros.bags import topics
from pronav_ros.bags.reader import read_bag
from pronav_ros.cli.launcher import (
    controller_parameters_for,
    simulator_parameters_for,
    start_node,
    write_parameters_file,
)
from pronav_ros.controller_params import NODE_NAME as CONTROLLER
from pronav_ros.conversions import stamp_to_seconds, yaw_from_quaternion
from sim_node.engine import Engine
from sim_node.world import load_world

pytestmark = pytest.mark.dds

WORLD = """\
robot: {x: 1.0, y: -0.5, yaw: 0.3, radius: 0.25}
laser:
  beams: 90
  range_max: 8.0
  rate: 10.0
  mount: {x: 0.1, y: 0.05, z: 0.15, roll: 3.141592653589793}
dynamics: {odometry_drift: {v: 0.05, yaw_per_metre: 0.02}}
localization: {rate: 4.0, delay: 0.1}
obstacles:
  - {type: circle, x: 1.0, y: 2.0, radius: 0.5}
"""
ROOT = Path(__file__).resolve().parents[2]
STEP = 0.05
WAIT = 20.0  # wall seconds: bounds on waits, never asserted on


@pytest.fixture
def world_file(tmp_path: Path) -> Path:
    path = tmp_path / "world.yaml"
    path.write_text(WORLD)
    return path


@pytest.fixture
def probe(dds_domain: int):
    probe = Probe(dds_domain, "tf_probe")
    yield probe
    probe.close()


def start(name: str, command: list[str], env: dict[str, str], tmp_path: Path) -> NodeProcess:
    return NodeProcess(name, command, env, tmp_path / f"{name}.log")


def simulator_command(world_file: Path, **parameters: object) -> list[str]:
    values = {"step_rate": 1.0 / STEP, "laser_frame": "laser", **parameters}
    return [executable("simulator"), str(world_file), *ros_arguments(values)]  # type: ignore[arg-type]


def twist(command: Command) -> Twist:
    message = Twist()
    message.linear.x, message.angular.z = command.v, command.w
    return message


def latest(buffer: Buffer, parent: str, child: str) -> int:
    """The stamp (ns) of the latest transform parent <- child the buffer holds; -1 if none."""
    if not buffer.can_transform(parent, child, Time()):
        return -1
    return Time.from_msg(buffer.lookup_transform(parent, child, Time()).header.stamp).nanoseconds


def yaw_of(transform) -> float:
    return yaw_from_quaternion(transform.transform.rotation)


def test_a_tf2_listener_in_another_process_finds_odometry_mount_and_correction(
    world_file, dds_env, probe, tmp_path
):
    simulator = start(
        "simulator",
        simulator_command(world_file, real_time_factor=0.0, lockstep_timeout=30.0),
        dds_env,
        tmp_path,
    )
    try:
        odometry = probe.record(Odometry, "odom")
        commands = probe.publisher(Twist, "cmd_vel")
        assert probe.wait_for_subscribers([commands]), simulator.log()
        reset = probe.node.create_client(Empty, "/pronav_simulator/reset")
        assert reset.wait_for_service(timeout_sec=WAIT)
        # listen from t = 0: a reset publishes the start again (the mount is latched anyway)
        buffer = Buffer()
        TransformListener(buffer, probe.node)
        assert probe.spin_until(reset.call_async(Empty.Request()).done, WAIT)
        assert probe.spin_until(lambda: odometry, WAIT)
        probe.spin_for(0.3)
        odometry.clear()
        plan = [Command(0.8, 0.6 * math.sin(k / 6.0)) for k in range(40)]
        for command in plan:  # lockstep: one step per answer
            answered = len(odometry)
            commands.publish(twist(command))
            assert probe.spin_until(lambda n=answered: len(odometry) > n, WAIT), simulator.log()
        probe.spin_for(0.5)
        assert len(odometry) == len(plan)

        # base_link <- laser: the world's mount, upside down (roll pi)
        mount = buffer.lookup_transform("base_link", "laser", Time())
        t, q = mount.transform.translation, mount.transform.rotation
        assert (t.x, t.y, t.z) == pytest.approx((0.1, 0.05, 0.15))
        assert (q.x, q.y, q.z, q.w) == pytest.approx((1.0, 0.0, 0.0, 0.0), abs=1e-12)

        # odom <- base_link at each odometry's stamp: the odometry itself
        for message in odometry:
            stamp = Time.from_msg(message.header.stamp)
            looked_up = buffer.lookup_transform("odom", "base_link", stamp)
            position = message.pose.pose.position
            translation = looked_up.transform.translation
            assert (translation.x, translation.y) == (position.x, position.y)
            assert yaw_of(looked_up) == pytest.approx(
                yaw_from_quaternion(message.pose.pose.orientation)
            )

        # map <- odom, composed with the odometry, is the truth (the ROS-free engine's, driven
        # by the same commands) at each correction's instant: 0, 0.25, ... released 0.1 s later
        engine = Engine(load_world(world_file))
        truth = {0.0: engine.pose()}
        for command in plan:
            engine.step({"robot": command}, STEP)
            truth[round(engine.time, 9)] = engine.pose()
        assert engine.odometry()[0] != engine.pose()  # the odometry drifted
        checked = 0
        # the last released at 1.85 <= 2.0 s; stamp 0 would ask tf2 for the latest
        for instant in (0.25 * k for k in range(1, 8)):
            stamp = Time(nanoseconds=round(instant * 1e9))
            correction = buffer.lookup_transform("map", "odom", stamp)
            assert stamp_to_seconds(correction.header.stamp) == pytest.approx(instant)
            in_map = buffer.lookup_transform("map", "base_link", stamp)
            true = truth[round(instant, 9)]
            translation = in_map.transform.translation
            assert (translation.x, translation.y) == pytest.approx((true.x, true.y), abs=1e-9)
            assert math.remainder(yaw_of(in_map) - true.yaw, 2 * math.pi) == pytest.approx(
                0.0, abs=1e-9
            )
            checked += 1
        assert checked == 7
        latest = buffer.lookup_transform("map", "odom", Time())
        assert stamp_to_seconds(latest.header.stamp) == pytest.approx(1.75)
        assert math.hypot(latest.transform.translation.x, latest.transform.translation.y) > 0.01
    finally:
        assert simulator.stop() == 0, simulator.log()


def test_a_late_recorder_keeps_tf_static_latched_and_records_tf_with_the_odometry(
    world_file, dds_env, probe, tmp_path
):
    simulator = start(
        "simulator", simulator_command(world_file, real_time_factor=1.0), dds_env, tmp_path
    )
    recorder = None
    bag_path = tmp_path / "bag"
    try:
        static = probe.record(TFMessage, "/tf_static", LATCHED)
        dynamic = probe.record(TFMessage, "/tf", 100)
        assert probe.spin_until(lambda: static and dynamic, WAIT), simulator.log()
        # the recorder starts after the mount went out: transient local brings it still
        recorder = start(
            "recorder",
            [
                executable("recorder"),
                *ros_arguments({"output": str(bag_path)}),
            ],
            dds_env,
            tmp_path,
        )
        subscribed = ("recording /tf_static", "recording /tf ", "recording /odom")
        assert probe.spin_until(lambda: all(line in recorder.log() for line in subscribed), WAIT), (
            recorder.log()
        )
        count = len(dynamic)
        assert probe.spin_until(lambda: len(dynamic) > count + 60, WAIT), simulator.log()
        assert recorder.running(), recorder.log()
        assert recorder.stop() == 0, recorder.log()
    finally:
        if recorder is not None and recorder.running():
            recorder.stop()
        assert simulator.stop() == 0, simulator.log()
    bag = read_bag(bag_path)
    [offered] = bag.topics[topics.TF_STATIC].offered_qos
    # (the graph gives no depth: DDS discovery does not carry it)
    assert (offered.durability.name, offered.reliability.name) == ("TRANSIENT_LOCAL", "RELIABLE")
    assert bag.topics[topics.TF_STATIC].msgtype == topics.TF_TYPE
    [latched] = [m.message for m in bag.on(topics.TF_STATIC)]
    [mount] = latched.transforms
    assert (mount.header.frame_id, mount.child_frame_id) == ("base_link", "laser")
    assert mount.transform.rotation.x == pytest.approx(1.0)
    [tf_offered] = bag.topics[topics.TF].offered_qos
    assert tf_offered.durability.name == "VOLATILE"
    recorded = [m.message for m in bag.on(topics.TF)]
    frames = {(t.header.frame_id, t.child_frame_id) for m in recorded for t in m.transforms}
    assert frames == {("odom", "base_link"), ("map", "odom")}
    odometry = {
        (m.message.header.stamp.sec, m.message.header.stamp.nanosec): m.message
        for m in bag.on(topics.ODOM)
    }
    followed = [
        (t, odometry[(t.header.stamp.sec, t.header.stamp.nanosec)])
        for m in recorded
        for t in m.transforms
        if t.child_frame_id == "base_link"
        and (t.header.stamp.sec, t.header.stamp.nanosec) in odometry
    ]
    assert len(followed) > 40
    for transform, message in followed:
        position = message.pose.pose.position
        assert (transform.transform.translation.x, transform.transform.translation.y) == (
            position.x,
            position.y,
        )


@contextmanager
def closed_loop(
    world_file: Path, probe: Probe, dds_env: dict[str, str], tmp_path: Path, frame: str
) -> Iterator[tuple[Callable[[], str], list[Odometry]]]:
    """Controller and simulator (lockstep) on `world_file`, the world's goal sent in `frame`
    once the controller's inputs are fresh, waited for until REACHED; gives the nodes' logs and
    the odometry received, then stops the nodes."""
    world = load_world(world_file)
    goal = world.robot().goal
    assert goal is not None
    odometry = probe.record(Odometry, "/odom", 1000)
    states = probe.record(String, f"/{CONTROLLER}/state", LATCHED)
    fresh: list[DiagnosticArray] = []
    probe.node.create_subscription(DiagnosticArray, f"/{CONTROLLER}/diagnostics", fresh.append, 10)
    goal_pub = probe.publisher(PoseStamped, "/goal_pose")
    params = write_parameters_file(
        tmp_path / "controller.yaml", CONTROLLER, controller_parameters_for(world)
    )
    nodes = [
        start_node("controller", {}, dds_env, tmp_path, params),
        start_node("simulator", simulator_parameters_for(world_file), dds_env, tmp_path),
    ]
    logs = lambda: "\n".join(node.log()[-1500:] for node in nodes)  # noqa: E731
    try:
        assert probe.spin_until(
            lambda: (
                bool(odometry)
                and bool(fresh)
                and goal_pub.get_subscription_count() > 0
                and diagnostics.inputs_fresh(diagnostics.diagnostics_values(fresh[-1]), 0.5)
            ),
            2 * WAIT,
        ), logs()
        message = PoseStamped()
        message.header.frame_id = frame  # stamp 0: the latest transform, as RViz sends it
        message.pose.position.x, message.pose.position.y = goal.x, goal.y
        message.pose.orientation.w = 1.0
        mark = len(states)
        goal_pub.publish(message)
        assert probe.spin_until(
            lambda: any(s.data in ("REACHED", "FAILED") for s in states[mark:]), 6 * WAIT
        ), logs()
        assert [s.data for s in states[mark:]][-1] == "REACHED", logs()
        yield logs, odometry
    finally:
        for node in nodes:
            node.stop()


def test_a_goal_in_map_is_reached_in_the_true_world_while_the_odometry_drifts_5_percent(
    dds_env, probe, tmp_path
):
    """worlds/drift_localization.yaml in lockstep: the controller follows the goal in map
    through the simulator's map -> odom corrections; at rest, a correction made after the stop
    puts map <- base_link on the truth, which ends within goal tolerance of the goal."""
    world_file = ROOT / "worlds" / "drift_localization.yaml"
    world = load_world(world_file)
    assert world.dynamics.odometry_drift_v == 0.05 and world.localization is not None
    goal = world.robot().goal
    assert goal is not None
    buffer = Buffer()
    TransformListener(buffer, probe.node)
    with closed_loop(world_file, probe, dds_env, tmp_path, "map") as (logs, odometry):
        stopped = odometry[-1].header.stamp
        # a correction sampled after the stop (2 per s, 0.1 s late): the truth at rest
        after = Time.from_msg(stopped).nanoseconds + 10**8
        assert probe.spin_until(lambda: latest(buffer, "map", "odom") > after, 2 * WAIT), logs()
        true = buffer.lookup_transform("map", "base_link", Time()).transform.translation
        miss = math.hypot(true.x - goal.x, true.y - goal.y)
        reported = odometry[-1].pose.pose.position  # the drifting odometry, read as if map
        drifted = math.hypot(reported.x - goal.x, reported.y - goal.y)
        assert miss <= world.goal_tolerance
        assert drifted > 0.4  # the odometry alone is that far off: the corrections placed it


def test_an_upside_down_laser_steers_the_robot_around_its_pillar_on_the_free_side(
    dds_env, probe, tmp_path
):
    """worlds/upside_down_laser.yaml in lockstep: the scans come mirrored in frame laser
    (roll pi on /tf_static); the pillar stands left of the line, the robot passes it right."""
    world_file = ROOT / "worlds" / "upside_down_laser.yaml"
    scans = probe.record(LaserScan, "/scan", qos_profile_sensor_data)
    with closed_loop(world_file, probe, dds_env, tmp_path, "odom") as (_, odometry):
        assert scans and scans[-1].header.frame_id == "laser"
        path = [(m.pose.pose.position.x, m.pose.pose.position.y) for m in odometry]
        beside = min(path, key=lambda point: abs(point[0] - 5.0))  # abreast of (5, 0.4)
        assert beside[1] < -0.5
        assert math.hypot(path[-1][0] - 10.0, path[-1][1]) <= 0.25


def test_each_robot_of_a_localized_fleet_has_its_own_odometry_frame_under_one_map(
    dds_env, probe, tmp_path
):
    world_file = tmp_path / "fleet.yaml"
    world_file.write_text(
        "robots:\n  - {name: r1, x: 0.0}\n  - {name: r2, x: 2.0}\n"
        "laser: {beams: 36, mount: {x: 0.1}}\n"
        "dynamics: {odometry_drift: {v: 0.05}}\n"
        "localization: {rate: 5.0, delay: 0.0}\n"
    )
    simulator = start(
        "simulator", simulator_command(world_file, real_time_factor=1.0), dds_env, tmp_path
    )
    try:
        static = probe.record(TFMessage, "/tf_static", LATCHED)
        dynamic = probe.record(TFMessage, "/tf", 100)
        odometry = probe.record(Odometry, "/r2/odom")

        def pairs(messages):
            return {(t.header.frame_id, t.child_frame_id) for m in messages for t in m.transforms}

        expected = {("r1/odom", "r1/base_link"), ("r2/odom", "r2/base_link")}
        expected |= {("map", "r1/odom"), ("map", "r2/odom")}
        assert probe.spin_until(lambda: static and odometry and pairs(dynamic) >= expected, WAIT), (
            simulator.log()
        )
        assert pairs(dynamic) == expected
        assert pairs(static) == {("r1/base_link", "r1/laser"), ("r2/base_link", "r2/laser")}
        assert odometry[-1].header.frame_id == "r2/odom"
    finally:
        assert simulator.stop() == 0, simulator.log()
