"""The `viewer` node serving a live run to a plain WebSocket client of the Foxglove protocol.

Simulator and controller run in lockstep on the demo world, the viewer beside them; the test
connects as Foxglove would (subprotocol foxglove.sdk.v1), reads serverInfo and the advertised
channels, subscribes, sends the world's goal from the probe and decodes what arrives: each
decoded message is compared with the ROS message the probe received at the same stamp.
"""

from __future__ import annotations

import math
import os
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from foxglove_client import FoxgloveClient, Received
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_probe import LATCHED, Probe
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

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
WORLD = ROOT / "worlds" / "demo.yaml"
WAIT = 60.0  # wall seconds: bounds on waits, never asserted on
SCHEMAS = {
    "/scan": "foxglove.LaserScan",
    "/odom": "foxglove.PoseInFrame",
    "/tf": "foxglove.FrameTransforms",
    "/tf_static": "foxglove.FrameTransforms",
    "/goal_pose": "foxglove.PoseInFrame",
    "/cmd_vel": "pronav.Command",
    f"/{NODE_NAME}/state": "pronav.State",
    f"/{NODE_NAME}/plan": "foxglove.PosesInFrame",
    f"/{NODE_NAME}/subgoal": "foxglove.PoseInFrame",
    f"/{NODE_NAME}/histogram": "foxglove.SceneUpdate",
    f"/{NODE_NAME}/obstacles": "foxglove.SceneUpdate",
    f"/{NODE_NAME}/diagnostics": "pronav.Diagnostics",
    "/obstacles": "foxglove.SceneUpdate",
}


def free_port() -> int:
    with socket.socket() as probe_socket:
        probe_socket.bind(("127.0.0.1", 0))
        return int(probe_socket.getsockname()[1])


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain)
    yield probe
    probe.close()


def seconds(stamp: Any) -> tuple[int, int]:
    """(sec, nanosec) of a ROS stamp or a protobuf Timestamp."""
    return (stamp.sec, stamp.nanosec) if hasattr(stamp, "nanosec") else (stamp.seconds, stamp.nanos)


class Session:
    """The client and the probe, served in turn."""

    def __init__(self, client: FoxgloveClient, probe: Probe) -> None:
        self.client = client
        self.probe = probe
        self.received: dict[str, list[Any]] = {}

    def run_until(self, done: Callable[[], bool], timeout: float = WAIT) -> bool:
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                return False
            item: Received | None = self.client.receive(timeout=0.01)
            if item is not None:
                self.received.setdefault(item.topic, []).append(item.message)
            self.probe.executor.spin_once(timeout_sec=0.0)
        return True

    def of(self, topic: str) -> list[Any]:
        return self.received.get(topic, [])


def test_the_viewer_serves_the_run_to_a_foxglove_client_that_decodes_it(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path
) -> None:
    world = load_world(WORLD)
    goal = world.robot().goal
    assert goal is not None
    sensor = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
    scans: list[LaserScan] = probe.record(LaserScan, "/scan", sensor)
    odometry: list[Odometry] = probe.record(Odometry, "/odom", 1000)
    states: list[String] = probe.record(String, f"/{NODE_NAME}/state", LATCHED)
    goal_pub = probe.publisher(PoseStamped, "/goal_pose")
    port = free_port()
    params = write_parameters_file(
        tmp_path / "controller.yaml", NODE_NAME, controller_parameters_for(world)
    )
    nodes: list[NodeProcess] = [
        start_node("viewer", {"port": port, "use_sim_time": True}, dds_env, tmp_path),
        start_node("controller", {}, dds_env, tmp_path, params),
        start_node("simulator", simulator_parameters_for(WORLD), dds_env, tmp_path),
    ]
    client = FoxgloveClient(f"ws://127.0.0.1:{port}")
    try:
        client.open()
        session = Session(client, probe)
        assert client.connection.subprotocol == "foxglove.sdk.v1"
        assert session.run_until(lambda: set(SCHEMAS) <= set(client.topics()))
        assert client.server_info["name"] == "pronav"
        assert {
            topic: channel.schema_name
            for topic, channel in client.topics().items()
            if topic in SCHEMAS
        } == SCHEMAS
        client.subscribe(sorted(set(SCHEMAS) - {"/goal_pose"}))

        # the world, latched by the simulator: two cylinders and a closed outline
        assert session.run_until(lambda: bool(session.of("/obstacles")))
        [world_update] = session.of("/obstacles")[-1:]
        assert [deletion.type for deletion in world_update.deletions] == [1]  # All
        entities = {entity.id: entity for entity in world_update.entities}
        assert sorted(entities) == ["circles/0", "circles/1", "polygons/0"]
        for index, (x, y, radius) in enumerate(world.circles.tolist()):
            [cylinder] = entities[f"circles/{index}"].cylinders
            assert (cylinder.pose.position.x, cylinder.pose.position.y) == (x, y)
            assert cylinder.size.x == pytest.approx(2.0 * radius)
        [outline] = entities["polygons/0"].lines
        assert len(outline.points) == len(world.polygons[0]) + 1

        # the controller's state, then the goal from the probe and the run to REACHED
        assert session.run_until(lambda: bool(session.of(f"/{NODE_NAME}/state")) and bool(states))
        assert session.run_until(lambda: goal_pub.get_subscription_count() > 0)
        message = PoseStamped()
        message.header.frame_id = "odom"
        message.pose.position.x, message.pose.position.y = goal.x, goal.y
        message.pose.orientation.w = 1.0
        goal_pub.publish(message)
        state_topic = f"/{NODE_NAME}/state"
        assert session.run_until(
            lambda: any(item["data"] == "REACHED" for item in session.of(state_topic))
        )
        seen = [item["data"] for item in session.of(state_topic)]
        assert "TRACKING" in seen and seen[-1] == "REACHED"

        # every scan served is the one the simulator published at that stamp
        served_scans = session.of("/scan")
        by_stamp = {seconds(scan.header.stamp): scan for scan in scans}
        matched = [
            (served, by_stamp[seconds(served.timestamp)])
            for served in served_scans
            if seconds(served.timestamp) in by_stamp
        ]
        assert len(matched) > 50
        for served, scan in matched:
            assert served.frame_id == scan.header.frame_id
            assert served.start_angle == pytest.approx(scan.angle_min)
            assert served.end_angle == pytest.approx(
                scan.angle_min + scan.angle_increment * (len(scan.ranges) - 1)
            )
            assert list(served.ranges) == pytest.approx(list(scan.ranges))
        assert any(math.isfinite(value) for value in matched[-1][0].ranges)

        # the simulator's /tf as published: odom -> base_link, following the odometry
        poses = {seconds(item.header.stamp): item.pose.pose.position for item in odometry}
        transforms = [item.transforms[0] for item in session.of("/tf")]
        assert {(t.parent_frame_id, t.child_frame_id) for t in transforms} == {
            ("odom", "base_link")
        }
        followed = [
            (t.translation, poses[seconds(t.timestamp)])
            for t in transforms
            if seconds(t.timestamp) in poses
        ]
        assert len(followed) > 50
        assert all((a.x, a.y) == (b.x, b.y) for a, b in followed)
        last = followed[-1][0]
        assert math.hypot(last.x - goal.x, last.y - goal.y) <= world.goal_tolerance + 0.05

        # the plan, the histogram, the commands and the diagnostics came as well
        assert any(len(plan.poses) > 2 for plan in session.of(f"/{NODE_NAME}/plan"))
        assert any(update.entities for update in session.of(f"/{NODE_NAME}/histogram"))
        commands = session.of("/cmd_vel")
        assert max(item["linear"] for item in commands) > 0.5
        stop = {"linear": 0.0, "angular": 0.0}  # may come after the state: another channel
        assert session.run_until(lambda: commands[-1] == stop)
        values = session.of(f"/{NODE_NAME}/diagnostics")[-1]["values"]
        assert isinstance(values["odometry_age"], float)
    finally:
        client.close()
        statuses = [node.stop() for node in nodes]
    assert statuses == [0, 0, 0], "\n".join(node.log() for node in nodes)


@pytest.mark.slow
def test_pronav_demo_with_foxglove_serves_its_run_live(tmp_path: Path) -> None:
    """`pronav demo --foxglove --port P`: a client that connects while the nodes start sees
    the world, the scans and the state up to REACHED; the demo ends as usual."""
    port = free_port()
    demo = subprocess.Popen(
        [
            str(Path(sys.executable).parent / "pronav"),
            "demo",
            str(WORLD),
            "--output",
            str(tmp_path),
            "--foxglove",
            "--port",
            str(port),
        ],
        cwd=ROOT,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    client = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout=WAIT)
    received: dict[str, list[Any]] = {}

    def serve_until(done: Callable[[], bool]) -> bool:
        deadline = time.monotonic() + 2 * WAIT
        while not done() and time.monotonic() < deadline and demo.poll() is None:
            item = client.receive(timeout=0.05)
            if item is not None:
                received.setdefault(item.topic, []).append(item.message)
        return done()

    state_topic = f"/{NODE_NAME}/state"
    try:
        client.open()
        wanted = ["/obstacles", "/scan", state_topic]
        assert serve_until(lambda: set(wanted) <= set(client.topics()))
        client.subscribe(wanted)
        assert serve_until(
            lambda: any(item["data"] == "REACHED" for item in received.get(state_topic, []))
        )
    finally:
        client.close()
        output, _ = demo.communicate(timeout=120)
    assert demo.returncode == 0, output
    assert f"serving the run to Foxglove on ws://127.0.0.1:{port}" in output
    assert "result         REACHED" in output
    assert "TRACKING" in [item["data"] for item in received[state_topic]]
    assert len(received["/scan"]) > 100
    assert len(received["/obstacles"][-1].entities) == 3


def test_a_message_the_viewer_cannot_convert_is_not_served_and_logged_once(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path
) -> None:
    port = free_port()
    viewer = start_node("viewer", {"port": port}, dds_env, tmp_path)
    scan_pub = probe.publisher(
        LaserScan, "/scan", QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    )
    client = FoxgloveClient(f"ws://127.0.0.1:{port}")
    try:
        client.open()
        session = Session(client, probe)
        assert session.run_until(lambda: "/scan" in client.topics())
        client.subscribe(["/scan"])
        assert session.run_until(lambda: scan_pub.get_subscription_count() > 0)
        scan = LaserScan(angle_min=-1.0, angle_increment=0.5, range_max=5.0, ranges=[1.0] * 5)
        scan.header.frame_id = "base_link"
        scan.header.stamp.sec = -1  # before the epoch: no Foxglove timestamp

        def published_until(done: Callable[[], bool]) -> bool:
            """Best effort: publish until it shows (the first messages may be lost)."""
            for _ in range(200):
                scan_pub.publish(scan)
                if session.run_until(done, 0.1):
                    return True
            return False

        assert published_until(lambda: "/scan message not served" in viewer.log())
        scan.header.stamp.sec = 7
        assert published_until(lambda: bool(session.of("/scan")))
        assert [served.timestamp.seconds for served in session.of("/scan")] == [7] * len(
            session.of("/scan")
        )
        assert viewer.log().count("/scan message not served") == 1
        assert viewer.running()
    finally:
        client.close()
        assert viewer.stop() == 0
