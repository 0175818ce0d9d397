"""`pronav replay` places goals and scans through a bag's recorded /tf_static, as the node does.

A ROS-free run (goal and scans in the robot's own frames) is written again as a robot with TF
would have recorded it: the goal in `map` with a static `map -> odom` that is no identity (a
half turn and a shift, exact in floating point), and the scans of a laser mounted upside down
(its beams mirrored, in frame `laser` under a static `base_link -> laser` of roll pi). Through
the recorded transforms the replay gives the run's commands; without them it cannot.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import Navigator
from pronav_ros.bags import topics
from pronav_ros.bags.episode import EpisodeBagWriter
from pronav_ros.bags.reader import Bag, read_bag
from pronav_ros.bags.replay import replay
from pronav_ros.bags.writer import BagWriter, serialize, typestore
from sim_node.episode import run_episode
from sim_node.world import world_from_dict

WORLD = {
    "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.2},
    "goal": {"x": 4.0, "y": 0.5},
    # angles exact in float32 (-3.125 by 0.078125): the mirrored scan's written angles are too
    "laser": {"beams": 81, "fov": 6.25, "range_min": 0.05, "range_max": 5.0, "rate": 10.0},
    "timeout": 30.0,
    "obstacles": [{"type": "circle", "x": 2.0, "y": 0.3, "radius": 0.5}],
}
SHIFT = (2.0, 1.0)  # map -> odom: this translation and a half turn (quaternion z = 1)


@pytest.fixture(scope="module")
def run_bag(tmp_path_factory: pytest.TempPathFactory) -> Bag:
    path = tmp_path_factory.mktemp("tf_replay") / "run"
    config = NavigatorConfig()
    with EpisodeBagWriter(path, config) as writer:
        result = run_episode(
            world_from_dict(WORLD), writer.wrap(Navigator(config)), on_step=writer.on_step
        )
    assert result.success
    return read_bag(path)


def _transform(parent: str, child: str, x: float, y: float, rotation: tuple[float, ...]) -> Any:
    types = typestore().types
    return types["geometry_msgs/msg/TransformStamped"](
        header=types["std_msgs/msg/Header"](
            stamp=types["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=parent
        ),
        child_frame_id=child,
        transform=types["geometry_msgs/msg/Transform"](
            translation=types["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.2),
            rotation=types["geometry_msgs/msg/Quaternion"](
                x=rotation[0], y=rotation[1], z=rotation[2], w=rotation[3]
            ),
        ),
    )


def with_tf(bag: Bag, path: Path, *, transforms: bool) -> Bag:
    """`bag` as a robot with TF records it (module doc); `transforms`: /tf_static recorded."""
    types = typestore().types
    writer = BagWriter(path)
    writer.open()
    for summary in bag.topics.values():
        writer.add_topic(summary.name, summary.msgtype, list(summary.offered_qos))
    if transforms:
        writer.add_topic(
            topics.TF_STATIC, topics.TF_TYPE, [topics.qos(depth=1, transient_local=True)]
        )
        static = types["tf2_msgs/msg/TFMessage"](
            transforms=[
                _transform("map", "odom", *SHIFT, (0.0, 0.0, 1.0, 0.0)),
                _transform("base_link", "laser", 0.0, 0.0, (1.0, 0.0, 0.0, 0.0)),  # roll pi
            ]
        )
        writer.write(topics.TF_STATIC, bag.messages[0].timestamp, serialize(static, topics.TF_TYPE))
    for message in bag.messages:
        msg = message.message
        if message.topic == topics.GOAL:
            position = msg.pose.position
            # odom <- map: p_odom = SHIFT - p_map (a half turn), so p_map = SHIFT - p_odom
            msg = dataclasses.replace(
                msg,
                header=dataclasses.replace(msg.header, frame_id="map"),
                pose=dataclasses.replace(
                    msg.pose,
                    position=dataclasses.replace(
                        position, x=SHIFT[0] - position.x, y=SHIFT[1] - position.y
                    ),
                ),
            )
        elif message.topic == topics.SCAN:
            # an upside-down laser sees the beam at robot angle a at -a: reversed order
            last = msg.angle_min + msg.angle_increment * (len(msg.ranges) - 1)
            msg = dataclasses.replace(
                msg,
                header=dataclasses.replace(msg.header, frame_id="laser"),
                angle_min=-last,
                angle_max=-msg.angle_min,
                ranges=msg.ranges[::-1].copy(),
            )
        writer.write(message.topic, message.timestamp, serialize(msg, message.msgtype))
    writer.close()
    return read_bag(path)


def test_a_goal_in_map_and_an_upside_down_laser_replay_through_the_recorded_transforms(
    run_bag: Bag, tmp_path: Path
) -> None:
    assert replay(run_bag).comparison.passed  # the run as recorded, for reference
    result = replay(with_tf(run_bag, tmp_path / "tf", transforms=True))
    assert result.refused_inputs == ()
    assert result.comparison.passed, result.comparison.diff_table()
    assert result.comparison.max_difference <= 1e-9


def test_without_the_recorded_transforms_the_goal_is_never_placed_and_the_scans_are_refused(
    run_bag: Bag, tmp_path: Path
) -> None:
    result = replay(with_tf(run_bag, tmp_path / "no_tf", transforms=False))
    assert not result.comparison.passed
    assert result.navigator_steps == 0  # held still: the goal waits for odom <- map
    assert any("no transform base_link <- laser" in refusal for refusal in result.refused_inputs)
