"""Message <-> core conversions of the controller node: accepted values and refused ones."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Quaternion
from hypothesis import given
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header
from visualization_msgs.msg import Marker

from pronav_core.transforms import Transform, planar_mount
from pronav_core.types import Goal, NavState, Pose2D, Scan, Velocity
from pronav_ros import conversions, diagnostics
from pronav_ros.conversions import ConversionError
from sim_node.engine import CollisionEvent
from sim_node.world import world_from_dict


def yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def odometry(x: float = 1.0, y: float = 2.0, yaw: float = 0.5, frame: str = "odom") -> Odometry:
    msg = Odometry()
    msg.header.frame_id = frame
    msg.pose.pose.position.x = x
    msg.pose.pose.position.y = y
    msg.pose.pose.orientation = yaw_quaternion(yaw)
    msg.twist.twist.linear.x = 0.4
    msg.twist.twist.angular.z = -0.2
    return msg


def laser_scan(count: int = 5, angle_min: float = -1.0, increment: float = 0.5) -> LaserScan:
    return LaserScan(
        angle_min=angle_min,
        angle_max=angle_min + increment * (count - 1),
        angle_increment=increment,
        range_min=0.1,
        range_max=10.0,
        ranges=[1.0, math.inf, -math.inf, math.nan, 20.0][:count] + [2.0] * max(count - 5, 0),
    )


@given(st.floats(-math.pi + 1e-9, math.pi - 1e-9))
def test_yaw_of_a_planar_rotation_is_recovered(yaw: float) -> None:
    assert conversions.yaw_from_quaternion(yaw_quaternion(yaw)) == pytest.approx(yaw, abs=1e-9)


@pytest.mark.parametrize(
    "components",
    [
        (0.0, 0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0, 2.0),
        (math.nan, 0.0, 0.0, 1.0),
        (0.0, 0.0, math.inf, 1.0),
    ],
)
def test_broken_quaternions_are_refused_with_their_value(components: tuple[float, ...]) -> None:
    x, y, z, w = components
    with pytest.raises(ConversionError, match="quaternion") as raised:
        conversions.yaw_from_quaternion(Quaternion(x=x, y=y, z=z, w=w))
    assert raised.value.value == components


def test_odometry_gives_pose_and_velocity_in_its_frame() -> None:
    pose, velocity = conversions.odometry_to_state(odometry(), "odom")
    assert (pose.x, pose.y) == (1.0, 2.0)
    assert pose.yaw == pytest.approx(0.5)
    assert velocity.v == pytest.approx(0.4) and velocity.w == pytest.approx(-0.2)


@pytest.mark.parametrize(
    ("msg", "field"),
    [
        (odometry(x=math.nan), "pose.position.x"),
        (odometry(y=math.inf), "pose.position.y"),
        (odometry(x=1e9), "pose.position.x"),
        (odometry(frame="map"), "header.frame_id"),
    ],
)
def test_bad_odometry_is_refused_naming_the_field(msg: Odometry, field: str) -> None:
    with pytest.raises(ConversionError) as raised:
        conversions.odometry_to_state(msg, "odom")
    assert raised.value.field == field


def test_non_finite_odometry_twist_is_refused() -> None:
    msg = odometry()
    msg.twist.twist.angular.z = math.nan
    with pytest.raises(ConversionError, match=r"twist\.angular\.z"):
        conversions.odometry_to_state(msg, "odom")


def test_scan_keeps_rep117_values_and_geometry() -> None:
    scan = conversions.scan_to_core(laser_scan())
    assert scan.angle_min == -1.0 and scan.angle_increment == 0.5
    assert scan.ranges[0] == 1.0 and scan.ranges[1] == math.inf and scan.ranges[2] == -math.inf
    assert math.isnan(scan.ranges[3])
    np.testing.assert_allclose(scan.angles, [-1.0, -0.5, 0.0, 0.5, 1.0])


def test_scan_in_another_frame_than_the_lasers_is_refused_and_carries_the_mount() -> None:
    mount = conversions.LaserMount("base_scan", Pose2D(0.2, 0.0, math.pi))  # looking backwards
    msg = laser_scan()
    msg.header.frame_id = "base_link"
    with pytest.raises(ConversionError, match="scans must be in frame 'base_scan'"):
        conversions.scan_to_core(msg, mount)
    msg.header.frame_id = "base_scan"
    scan = conversions.scan_to_core(msg, mount)
    assert scan.mount == mount.pose
    # beam 0: 1 m along -1 rad of the laser, which sits 0.2 m ahead of the robot, turned round
    np.testing.assert_allclose(
        scan.points(scan.ranges[:1], scan.angles[:1]),
        [[0.2 - math.cos(1.0), math.sin(1.0)]],
        atol=1e-12,
    )
    assert scan.fov == pytest.approx((-1.0 + math.pi, 1.0 + math.pi))
    assert conversions.scan_to_core(msg).mount == Pose2D(0.0, 0.0, 0.0)  # no mount, no check


def _one_return(angle: float, count: int = 360) -> LaserScan:
    """A full-turn scan from -pi with a single return, 1 m away along `angle` (laser frame)."""
    increment = 2.0 * math.pi / count
    ranges = [math.inf] * count
    ranges[round((angle + math.pi) / increment)] = 1.0
    return LaserScan(
        header=Header(frame_id="laser"),
        angle_min=-math.pi,
        angle_max=-math.pi + increment * (count - 1),
        angle_increment=increment,
        range_min=0.1,
        range_max=10.0,
        ranges=ranges,
    )


def _return_points(scan: Scan) -> np.ndarray:
    returns = np.isfinite(scan.ranges)
    return scan.points(scan.ranges[returns], scan.angles[returns])


def test_an_obstacle_on_the_left_seen_by_an_upside_down_laser_stays_on_the_left() -> None:
    # roll pi: the laser's y axis points to the robot's right, so it sees the robot's left
    # at -pi/2; taken as an upright laser's, the obstacle would be on the right
    transform = Transform((0.1, 0.0, 0.3), (1.0, 0.0, 0.0, 0.0))
    planar = planar_mount(transform, 0.1)
    mount = conversions.LaserMount("laser", planar.pose, planar.mirrored)
    scan = conversions.scan_to_core(_one_return(-0.5 * math.pi), mount)
    np.testing.assert_allclose(_return_points(scan), [[0.1, 1.0]], atol=1e-9)
    assert scan.angle_increment > 0.0 and scan.ranges.size == 360
    upright = conversions.LaserMount("laser", planar.pose)
    upright_points = _return_points(conversions.scan_to_core(_one_return(-0.5 * math.pi), upright))
    np.testing.assert_allclose(upright_points, [[0.1, -1.0]], atol=1e-9)


def test_an_upside_down_laser_facing_backwards_sees_ahead_left_where_it_is() -> None:
    # pitch pi: x backwards, y left, z down; ahead-left of the robot (+x, +y) is the laser's
    # (-x, +y): its angle 3 pi / 4
    planar = planar_mount(Transform((-0.2, 0.05, 0.2), (0.0, 1.0, 0.0, 0.0)), 0.1)
    mount = conversions.LaserMount("laser", planar.pose, planar.mirrored)
    scan = conversions.scan_to_core(_one_return(0.75 * math.pi), mount)
    ((x, y),) = _return_points(scan)
    assert x == pytest.approx(-0.2 - math.cos(0.75 * math.pi), abs=1e-9)
    assert y == pytest.approx(0.05 + math.sin(0.75 * math.pi), abs=1e-9)
    assert x > 0.0 and y > 0.0
    # a full circle, mirrored, still starts behind the robot (a real laser's habits)
    assert abs(math.remainder(scan.fov[0], 2.0 * math.pi)) == pytest.approx(math.pi)


def test_a_goal_in_another_frame_is_placed_by_the_transform_to_the_odometry_frame() -> None:
    map_to_odom = Transform(
        (1.0, -2.0, 0.0), (0.0, 0.0, math.sin(0.25 * math.pi), math.cos(0.25 * math.pi))
    )
    goal = conversions.goal_from_pose(goal_pose(3.0, 0.0, frame="map"), "odom", map_to_odom)
    assert goal.x == pytest.approx(1.0) and goal.y == pytest.approx(1.0)
    far = Transform((9.9e5, 0.0, 0.0))
    with pytest.raises(ConversionError, match=r"pose\.position\.x in 'odom'.*beyond"):
        conversions.goal_from_pose(goal_pose(2e4, 0.0, frame="map"), "odom", far)


def test_scan_whose_angle_max_excludes_the_last_beam_is_accepted() -> None:
    msg = laser_scan()
    msg.angle_max = msg.angle_min + msg.angle_increment * 5
    assert conversions.scan_to_core(msg).ranges.size == 5


def _with(msg: LaserScan, **changes: object) -> LaserScan:
    for name, value in changes.items():
        setattr(msg, name, value)
    return msg


@pytest.mark.parametrize(
    ("msg", "field"),
    [
        (_with(laser_scan(), angle_increment=0.0), "angle_increment"),
        (_with(laser_scan(), angle_increment=math.inf), "angle_increment"),
        (_with(laser_scan(), angle_min=math.nan), "angle_min"),
        (_with(laser_scan(), range_max=0.05), "range_max"),
        (_with(laser_scan(), range_min=-1.0), "range_min"),
        (_with(laser_scan(), ranges=[]), "ranges"),
        (_with(laser_scan(), ranges=[1.0] * 9), "len(ranges)"),
        (_with(laser_scan(), ranges=[1.0] * 3), "len(ranges)"),
        (
            laser_scan(count=conversions.MAX_SCAN_BEAMS + 1, angle_min=-3.0, increment=1e-4),
            "len(ranges)",
        ),
    ],
)
def test_inconsistent_scans_are_refused_naming_the_field(msg: LaserScan, field: str) -> None:
    with pytest.raises(ConversionError) as raised:
        conversions.scan_to_core(msg)
    assert raised.value.field == field
    assert field in str(raised.value)


def goal_pose(x: float, y: float, frame: str = "odom") -> PoseStamped:
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x = x
    msg.pose.position.y = y
    msg.pose.orientation.w = 1.0
    return msg


def test_goal_in_the_odometry_frame_is_accepted() -> None:
    assert conversions.goal_from_pose(goal_pose(3.0, -4.0), "odom") == Goal(3.0, -4.0, 0.0)


def test_a_goal_orientation_becomes_the_goal_heading() -> None:
    message = goal_pose(1.0, 2.0)
    message.pose.orientation = conversions.yaw_to_quaternion(2.5)
    goal = conversions.goal_from_pose(message, "odom")
    assert goal.yaw == pytest.approx(2.5, abs=1e-12)
    message.pose.orientation = conversions.yaw_to_quaternion(-3.0)
    assert conversions.goal_from_pose(message, "odom").yaw == pytest.approx(-3.0, abs=1e-12)


def test_a_goal_with_an_all_zero_orientation_has_no_heading() -> None:
    message = goal_pose(1.0, 2.0)
    message.pose.orientation.w = 0.0
    assert conversions.goal_from_pose(message, "odom") == Goal(1.0, 2.0, None)


@pytest.mark.parametrize("w", [2.0, math.nan])
def test_a_goal_whose_orientation_is_no_rotation_is_refused(w: float) -> None:
    message = goal_pose(1.0, 2.0)
    message.pose.orientation.w = w
    with pytest.raises(ConversionError, match=r"pose\.orientation"):
        conversions.goal_from_pose(message, "odom")


def test_a_subgoal_is_published_with_its_heading() -> None:
    pose = conversions.goal_to_pose(Goal(1.0, 2.0, 1.0), conversions.seconds_to_time(0.0), "odom")
    assert conversions.yaw_from_quaternion(pose.pose.orientation) == pytest.approx(1.0)


def test_goal_in_another_frame_is_refused_saying_which_frame_is_expected() -> None:
    with pytest.raises(ConversionError, match=r"'map'.*'odom' or one TF transforms") as raised:
        conversions.goal_from_pose(goal_pose(3.0, -4.0, frame="map"), "odom")
    assert raised.value.cause == raised.value.field + ": " + raised.value.reason


@pytest.mark.parametrize(("x", "y"), [(math.nan, 0.0), (0.0, -math.inf), (2e6, 0.0)])
def test_goal_that_is_not_a_place_is_refused(x: float, y: float) -> None:
    with pytest.raises(ConversionError, match=r"pose\.position"):
        conversions.goal_from_pose(goal_pose(x, y), "odom")


def test_histogram_rays_are_red_where_blocked_and_green_where_free() -> None:
    markers = conversions.histogram_to_markers(
        np.array([0.0, math.pi / 2]),
        np.array([2.0, 0.0]),
        Pose2D(1.0, 1.0, 0.0),
        2.0,
        odometry().header.stamp,
        "odom",
    )
    (marker,) = markers.markers
    assert marker.type == Marker.LINE_LIST and len(marker.points) == 4
    assert (marker.points[1].x, marker.points[1].y) == (3.0, 1.0)
    assert marker.points[3].x == pytest.approx(1.0) and marker.points[3].y == 3.0
    assert marker.colors[0] == conversions.BLOCKED_COLOUR
    assert marker.colors[2] == conversions.FREE_COLOUR
    empty = conversions.histogram_to_markers(
        np.empty(0), np.empty(0), Pose2D(0, 0, 0), 1.0, odometry().header.stamp, "odom"
    )
    assert empty.markers[0].action == Marker.DELETE


def test_diagnostics_carry_state_level_and_values_exactly() -> None:
    data = diagnostics.serialized_diagnostics(
        "ctl",
        NavState.FAILED,
        "FAILED: no progress",
        {"N": 3.0, "a": 0.1, "mode": "paper"},
        odometry().header.stamp,
    )
    array = deserialize_message(data, DiagnosticArray)
    assert array.header.stamp == odometry().header.stamp
    (status,) = array.status
    assert (status.name, status.hardware_id, status.message) == (
        "ctl",
        "ctl",
        "FAILED: no progress",
    )
    assert status.level == DiagnosticStatus.ERROR
    values = {kv.key: kv.value for kv in status.values}
    assert values == {"state": "FAILED", "N": "3.0", "a": "0.1", "mode": "paper"}
    assert float(values["a"]) == 0.1


@given(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=50),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
)
def test_any_scan_either_converts_or_is_refused_with_a_conversion_error(
    ranges: list[float],
    angle_min: float,
    angle_max: float,
    increment: float,
    range_min: float,
    range_max: float,
) -> None:
    msg = LaserScan(ranges=ranges)
    for name, value in (
        ("angle_min", angle_min),
        ("angle_max", angle_max),
        ("angle_increment", increment),
        ("range_min", range_min),
        ("range_max", range_max),
    ):
        try:
            setattr(msg, name, value)
        except (AssertionError, ValueError):
            return  # not a float32 the message can carry
    try:
        scan = conversions.scan_to_core(msg)
    except ConversionError:
        return
    assert scan.ranges.size == len(ranges) > 0
    assert np.all(np.isfinite(scan.angles)) and scan.angle_increment > 0


@given(
    st.tuples(*[st.floats(allow_nan=True, allow_infinity=True)] * 4),
    st.tuples(*[st.floats(allow_nan=True, allow_infinity=True)] * 2),
)
def test_any_odometry_either_converts_to_finite_values_or_is_refused(
    quaternion: tuple[float, float, float, float],
    position: tuple[float, float],
) -> None:
    msg = Odometry()
    msg.header.frame_id = "odom"
    msg.pose.pose.orientation = Quaternion(
        x=quaternion[0], y=quaternion[1], z=quaternion[2], w=quaternion[3]
    )
    msg.pose.pose.position.x, msg.pose.pose.position.y = position
    try:
        pose, velocity = conversions.odometry_to_state(msg, "odom")
    except ConversionError:
        return
    assert all(math.isfinite(value) for value in (pose.x, pose.y, pose.yaw, velocity.v))
    assert -math.pi <= pose.yaw <= math.pi


def test_moving_circles_become_markers_of_their_own_and_a_json_of_true_states():
    world = world_from_dict(
        {
            "obstacles": [
                {"type": "circle", "x": 5.0, "y": 0.0, "radius": 1.0},
                {"type": "circle", "x": 3.0, "y": 3.0, "radius": 0.3, "velocity": [0.0, -1.0]},
            ]
        }
    )
    moving = np.array([[3.0, 1.0, 0.3]])
    markers = conversions.obstacle_markers(
        world, "odom", conversions.seconds_to_time(2.0), moving
    ).markers
    assert [m.ns for m in markers[1:]] == ["circles", "moving_circles"]
    assert (markers[2].pose.position.x, markers[2].pose.position.y) == (3.0, 1.0)
    assert markers[2].scale.x == pytest.approx(0.6)
    assert [
        m.ns
        for m in conversions.obstacle_markers(
            world, "odom", conversions.seconds_to_time(0.0)
        ).markers[1:]
    ] == ["circles"]
    states = json.loads(
        conversions.obstacle_states_message(2.0, moving, np.array([[0.0, -1.0]])).data
    )
    assert states == {
        "time": 2.0,
        "obstacles": [{"id": 0, "x": 3.0, "y": 1.0, "vx": 0.0, "vy": -1.0, "radius": 0.3}],
    }
    event = CollisionEvent(1.5, 0.0, 0.0, "moving circle 0", "robot", robot_at_fault=False)
    assert json.loads(conversions.collision_message(event).data)["robot_at_fault"] is False


def test_a_refilled_odometry_message_equals_a_new_one_of_the_same_state() -> None:
    message = conversions.odometry_message(
        Pose2D(1.0, 2.0, 0.5), Velocity(0.3, -0.1), conversions.seconds_to_time(1.0), "odom", "r1"
    )
    pose, velocity, stamp = Pose2D(-3.0, 4.5, -2.9), Velocity(0.8, 1.2), 7.25
    conversions.refill_odometry(message, pose, velocity, conversions.seconds_to_time(stamp))
    fresh = conversions.odometry_message(
        pose, velocity, conversions.seconds_to_time(stamp), "odom", "r1"
    )
    assert message == fresh
    assert conversions.odometry_to_state(message, "odom") == (pose, velocity)


def test_a_refilled_scan_message_equals_a_new_one_of_the_same_laser() -> None:
    angles = dict(angle_min=-math.pi, angle_increment=math.pi / 4, range_min=0.1, range_max=5.0)
    first = Scan(
        ranges=np.array([1.0, math.inf, 2.0, -math.inf, 0.5, 3.0, math.nan, 4.0]), **angles
    )
    second = Scan(ranges=np.array([4.0, 3.0, math.inf, 0.2, 0.3, -math.inf, 1.0, 2.0]), **angles)
    message = conversions.scan_message(first, conversions.seconds_to_time(1.0), "laser", 0.05)
    conversions.refill_scan(message, second, conversions.seconds_to_time(2.0))
    fresh = conversions.scan_message(second, conversions.seconds_to_time(2.0), "laser", 0.05)
    assert message == fresh
    np.testing.assert_array_equal(np.asarray(message.ranges), second.ranges.astype(np.float32))
