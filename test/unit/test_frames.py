"""pronav_ros.frames on a real tf2 BufferCore (no node): goals placed in odom, the laser's mount."""

from __future__ import annotations

import math

import pytest
import tf2_py as tf2
from geometry_msgs.msg import PoseStamped, TransformStamped

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.supervisor import ControlSupervisor, Instant, SupervisorTiming
from pronav_core.types import Goal, Pose2D
from pronav_ros.conversions import seconds_to_time
from pronav_ros.frames import (
    Frames,
    GoalPlacement,
    MissingTransformError,
    ScanPlacement,
    apply_placement,
)


def stamped(
    parent: str,
    child: str,
    x: float = 0.0,
    y: float = 0.0,
    yaw: float = 0.0,
    stamp: float = 0.0,
    roll: float = 0.0,
) -> TransformStamped:
    message = TransformStamped()
    message.header.frame_id = parent
    message.header.stamp = seconds_to_time(stamp)
    message.child_frame_id = child
    message.transform.translation.x, message.transform.translation.y = x, y
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    rotation = message.transform.rotation
    rotation.x, rotation.y, rotation.z, rotation.w = sr * cy, -sr * sy, cr * sy, cr * cy
    return message


def goal_message(x: float, y: float, frame: str, stamp: float = 0.0) -> PoseStamped:
    message = PoseStamped()
    message.header.frame_id = frame
    message.header.stamp = seconds_to_time(stamp)
    message.pose.position.x, message.pose.position.y = x, y
    message.pose.orientation.w = 1.0
    return message


@pytest.fixture
def buffer() -> tf2.BufferCore:
    return tf2.BufferCore()


def frames(buffer: tf2.BufferCore | None) -> Frames:
    return Frames(buffer, "odom", "base_link", 0.1)


def test_a_goal_in_odom_needs_no_transform_and_no_buffer() -> None:
    placement = GoalPlacement(frames(None), 0.5, 1.0).receive(goal_message(3.0, 4.0, "odom"))
    assert placement.goal == Goal(3.0, 4.0, 0.0) and placement.missing is None


def test_a_goal_in_map_is_placed_by_the_static_map_to_odom(buffer: tf2.BufferCore) -> None:
    buffer.set_transform_static(stamped("map", "odom", 2.0, 1.0, 0.5 * math.pi), "test")
    placement = GoalPlacement(frames(buffer), 0.5, 1.0).receive(goal_message(1.0, -1.0, "map"))
    # odom <- map is the inverse: (1, -1) in map is a quarter turn back of (-1, -2): (-2, 1)
    assert placement.goal is not None and placement.missing is None
    assert placement.goal.x == pytest.approx(-2.0) and placement.goal.y == pytest.approx(1.0)


def test_a_goal_whose_frame_tf_lacks_waits_naming_the_pair(buffer: tf2.BufferCore) -> None:
    goals = GoalPlacement(frames(buffer), 0.5, 1.0)
    placement = goals.receive(goal_message(1.0, 0.0, "map"))
    assert placement.goal is None and placement.missing is not None
    assert placement.missing.pair == "odom <- map"
    assert placement.missing.reason.startswith("no transform odom <- map: ")
    again = goals.refresh(0.1)  # still missing
    assert again is not None and again.goal is None and again.missing is not None
    buffer.set_transform_static(stamped("odom", "map", 1.0), "test")
    placed = goals.refresh(0.2)
    assert placed is not None and placed.first and placed.goal == Goal(2.0, 0.0, 0.0)
    assert goals.refresh(0.3) is None  # a static transform does not change


def test_a_goal_in_map_follows_map_to_odom_and_a_jump_is_noted(buffer: tf2.BufferCore) -> None:
    buffer.set_transform(stamped("odom", "map", 0.0, 0.0, 0.0, stamp=10.0), "test")
    buffer.set_transform(stamped("odom", "base_link", 0.0, 0.0, 0.0, stamp=10.0), "test")
    goals = GoalPlacement(frames(buffer), 0.5, 1.0)
    first = goals.receive(goal_message(4.0, 0.0, "map", stamp=10.0))
    assert first.goal == Goal(4.0, 0.0, 0.0)
    assert goals.refresh(10.05) is None  # the same transform: nothing to do
    buffer.set_transform(stamped("odom", "map", 0.1, 0.0, 0.0, stamp=10.1), "test")
    corrected = goals.refresh(10.1)
    assert corrected is not None and corrected.goal is not None and corrected.notes == ()
    assert corrected.goal.x == pytest.approx(4.1)
    buffer.set_transform(stamped("odom", "map", 1.1, 0.0, 0.0, stamp=10.2), "test")
    jumped = goals.refresh(10.2)
    assert jumped is not None and jumped.goal is not None
    assert jumped.goal.x == pytest.approx(5.1)
    assert len(jumped.notes) == 1 and "jumped: the goal moves 1.000 m" in jumped.notes[0]
    old = goals.refresh(11.5)  # no map -> odom since 10.2 s
    assert old is not None and old.missing is not None and old.goal == jumped.goal
    assert old.missing.reason == "transform odom <- map is 1.30 s old (transform_timeout 1 s)"
    assert old.missing.since == pytest.approx(10.2)
    buffer.set_transform(stamped("odom", "map", 1.1, 0.0, 0.0, stamp=11.6), "test")
    back = goals.refresh(11.6)  # the same transform, fresh again: said, so the robot goes on
    assert back is not None and back.missing is None and back.goal == jumped.goal
    assert goals.refresh(11.65) is None


def test_a_goal_ahead_of_the_robot_is_placed_once_at_its_stamp(buffer: tf2.BufferCore) -> None:
    for time, x in ((1.0, 0.0), (2.0, 1.0), (3.0, 2.0)):
        buffer.set_transform(stamped("odom", "base_link", x, 0.0, 0.5 * math.pi, stamp=time), "t")
    goals = GoalPlacement(frames(buffer), 0.5, 1.0)
    placement = goals.receive(goal_message(2.0, 0.0, "base_link", stamp=2.0))
    # at 2 s the robot was at (1, 0) facing +y: 2 m ahead is (1, 2)
    assert placement.goal is not None and placement.notes == ()
    assert placement.goal.x == pytest.approx(1.0) and placement.goal.y == pytest.approx(2.0)
    buffer.set_transform(stamped("odom", "base_link", 3.0, 0.0, 0.0, stamp=4.0), "t")
    assert goals.refresh(4.0) is None  # it does not run ahead of the robot


def test_a_stamp_the_buffer_does_not_hold_takes_the_latest_with_a_note(
    buffer: tf2.BufferCore,
) -> None:
    buffer.set_transform(stamped("odom", "map", 1.0, stamp=5.0), "test")
    buffer.set_transform(stamped("odom", "map", 1.0, stamp=6.0), "test")
    placement = GoalPlacement(frames(buffer), 0.5, 1.0).receive(
        goal_message(1.0, 0.0, "map", stamp=9.0)
    )
    assert placement.goal == Goal(2.0, 0.0, 0.0)
    assert len(placement.notes) == 1 and "at 9.000 s is not held" in placement.notes[0]


def test_a_static_mount_is_looked_up_once_and_an_upside_down_one_is_mirrored(
    buffer: tf2.BufferCore,
) -> None:
    buffer.set_transform_static(stamped("base_link", "laser", 0.1, 0.0, roll=math.pi), "test")
    tf = frames(buffer)
    mount = tf.laser_mount("laser", 3.0)
    assert mount.mirrored and (mount.pose.x, mount.pose.y) == pytest.approx((0.1, 0.0))
    buffer.clear()
    assert tf.laser_mount("laser", 4.0) is mount  # kept: no lookup per scan
    assert tf.laser_mount("base_link", 4.0).pose == Pose2D(0.0, 0.0, 0.0)


def test_a_tilted_or_missing_mount_is_refused_and_told_to_the_supervisor_until_a_scan_is_placed(
    buffer: tf2.BufferCore,
) -> None:
    buffer.set_transform_static(stamped("base_link", "tilted", roll=0.5), "test")
    supervisor = ControlSupervisor(NavigatorConfig(), SupervisorTiming(transform_timeout=0.3))
    scans = ScanPlacement(frames(buffer))
    now = Instant.on_one_clock(1.0)
    with pytest.raises(MissingTransformError, match=r"laser tilted 0\.500 rad"):
        scans.mount(supervisor, "tilted", 1.0, now)
    with pytest.raises(MissingTransformError, match="no transform base_link <- laser"):
        scans.mount(supervisor, "laser", 1.0, now)
    later = Instant.on_one_clock(1.5)
    assert supervisor.stale_reason(later) == "no odometry received yet"
    assert scans.missing_pair == "base_link <- laser"
    scans.mount(supervisor, "base_link", 1.5, later)
    assert scans.missing_pair is None


def test_a_placement_reaches_the_supervisor_as_the_goal_it_places(
    buffer: tf2.BufferCore,
) -> None:
    supervisor = ControlSupervisor(NavigatorConfig(), SupervisorTiming(transform_timeout=0.3))
    goals = GoalPlacement(frames(buffer), 0.5, 0.3)
    now = Instant.on_one_clock(1.0)
    message = goal_message(1.0, 0.0, "map")
    apply_placement(supervisor, goals, goals.receive(message), now, message)
    assert supervisor.has_goal and supervisor.goal is None
    buffer.set_transform_static(stamped("odom", "map", 1.0), "test")
    later = Instant.on_one_clock(1.1)
    response = apply_placement(supervisor, goals, goals.refresh(1.1), later)
    assert [notice.cause for notice in response.notices] == ["new"]
    assert supervisor.goal == Goal(2.0, 0.0, 0.0)
