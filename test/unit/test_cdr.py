"""The CDR packed by pronav_ros.cdr reads back, through rclpy's own deserializer, to the message
built from the same values, and is as long as rclpy's serialization of it (the padding bytes
alone may differ: CDR leaves them undefined, and rmw writes whatever memory held); the odometry
and the scans it reads are what rclpy's deserializer gives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from hypothesis import given
from hypothesis import strategies as st
from nav_msgs.msg import Odometry, Path
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage

from pronav_core.types import Pose2D
from pronav_ros import cdr
from pronav_ros.conversions import (
    ConversionError,
    odometry_fields,
    scan_fields,
    transform_message,
    yaw_from_quaternion,
)

STAMP = Time(sec=1_797_000_000, nanosec=123_456_789)
texts = st.text(max_size=12)  # non-ASCII (UTF-8 bytes) and NUL (the end of a C string) included


@pytest.mark.parametrize("frame", ["odom", "map", "o", "abc", "robot_12/odom"])
def test_a_plan_packs_to_a_path_whose_poses_share_its_header_and_face_along_it(
    frame: str,
) -> None:
    """Frames of every length modulo 8 move the padding; 0 and 1 poses are the edge cases."""
    for plan in (
        np.empty((0, 2)),
        np.array([[1.5, -2.0]]),
        np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]),
        np.random.default_rng(7).normal(size=(17, 2)),
    ):
        data = cdr.path(plan, STAMP, frame)
        built = Path(header=Header(stamp=STAMP, frame_id=frame))
        built.poses = [PoseStamped(header=built.header) for _ in plan]
        for pose, (x, y) in zip(built.poses, plan.tolist(), strict=True):
            pose.pose.position.x, pose.pose.position.y = x, y
        assert len(data) == len(serialize_message(built))
        sent = deserialize_message(data, Path)
        assert sent.header == built.header and len(sent.poses) == len(plan)
        assert all(p.header == built.header for p in sent.poses)
        assert [p.pose.position for p in sent.poses] == [p.pose.position for p in built.poses]
        steps = np.arctan2(*np.diff(plan, axis=0)[:, ::-1].T).tolist()
        expected = [*steps, steps[-1]] if steps else [0.0] * len(plan)
        faced = [yaw_from_quaternion(p.pose.orientation) for p in sent.poses]
        assert faced == pytest.approx(expected, abs=1e-12)
        assert all(p.pose.orientation.x == p.pose.orientation.y == 0.0 for p in sent.poses)
        assert all(
            math.isclose(p.pose.orientation.w, math.cos(0.5 * yaw))
            for p, yaw in zip(sent.poses, expected, strict=True)
        )


@given(
    st.integers(0, 3),
    texts,
    texts,
    st.lists(st.tuples(texts, texts), max_size=40),
    st.integers(0, 2**31 - 1),
    st.integers(0, 999_999_999),
)
def test_diagnostics_pack_to_the_array_of_one_status_built_from_them(
    level: int, name: str, message: str, pairs: list[tuple[str, str]], sec: int, nanosec: int
) -> None:
    stamp = Time(sec=sec, nanosec=nanosec)
    data = cdr.diagnostic_array(stamp, level, name, message, pairs)
    status = DiagnosticStatus(
        level=bytes([level]),
        name=name,
        message=message,
        hardware_id=name,
        values=[KeyValue(key=key, value=value) for key, value in pairs],
    )
    built = DiagnosticArray(header=Header(stamp=stamp), status=[status])
    sent = serialize_message(built)  # a string ends at its first NUL, as rclpy sends it
    assert len(data) == len(sent)
    assert deserialize_message(data, DiagnosticArray) == deserialize_message(sent, DiagnosticArray)


@pytest.mark.parametrize("frame", ["base_link", "b", "ab", "abc", "robot_12/base_link", ""])
def test_a_command_packs_to_forward_speed_and_yaw_rate(frame: str) -> None:
    """Frames of every length modulo 8 move the padding before the stamped twist's doubles."""
    for v, w in ((0.3, -0.7), (0.0, 0.0), (-0.0, 1e-300), (1.0, math.pi)):
        built = Twist()
        built.linear.x, built.angular.z = v, w
        data = cdr.twist(v, w)
        assert len(data) == len(serialize_message(built))
        assert deserialize_message(data, Twist) == built
        stamped = TwistStamped(header=Header(stamp=STAMP, frame_id=frame), twist=built)
        data = cdr.twist_stamped(v, w, STAMP, frame)
        assert len(data) == len(serialize_message(stamped))
        assert deserialize_message(data, TwistStamped) == stamped


finite = st.floats(allow_nan=False, width=64)


@given(
    frames=st.lists(st.tuples(texts, texts), max_size=4),
    data=st.data(),
)
def test_planar_transforms_pack_to_a_tf_message_of_each_childs_pose(frames, data) -> None:
    """Frame names of every length (non-ASCII, NUL) move the padding before each transform."""
    poses = [
        data.draw(st.tuples(finite, finite, st.floats(-10.0, 10.0))) for _ in range(len(frames))
    ]
    packed = cdr.planar_transforms(STAMP, frames, poses)
    built = TFMessage(
        transforms=[
            transform_message(parent, child, STAMP, Pose2D(x, y, yaw))
            for (parent, child), (x, y, yaw) in zip(frames, poses, strict=True)
        ]
    )
    assert len(packed) == len(serialize_message(built))
    assert deserialize_message(packed, TFMessage) == deserialize_message(
        serialize_message(built), TFMessage
    )


@given(
    frame=texts,
    child_frame=texts,
    stamp=st.tuples(st.integers(-(2**31), 2**31 - 1), st.integers(0, 2**32 - 1)),
    values=st.lists(finite, min_size=85, max_size=85),
)
def test_odometry_reads_to_the_fields_of_the_message_rclpy_builds_from_its_bytes(
    frame: str, child_frame: str, stamp: tuple[int, int], values: list[float]
) -> None:
    """Frames of any length (the padding before the doubles), NUL and non-ASCII included, and
    any finite values, covariances too: the fields read are those of rclpy's message."""
    pose, pose_covariance, twist, twist_covariance = (
        values[:7],
        values[7:43],
        values[43:49],
        values[49:],
    )
    message = Odometry(header=Header(stamp=Time(sec=stamp[0], nanosec=stamp[1]), frame_id=frame))
    message.child_frame_id = child_frame
    position, orientation = message.pose.pose.position, message.pose.pose.orientation
    position.x, position.y, position.z = pose[:3]
    orientation.x, orientation.y, orientation.z, orientation.w = pose[3:]
    message.pose.covariance = pose_covariance
    linear, angular = message.twist.twist.linear, message.twist.twist.angular
    linear.x, linear.y, linear.z, angular.x, angular.y, angular.z = twist
    message.twist.covariance = twist_covariance
    data = serialize_message(message)
    assert cdr.read_odometry(data) == odometry_fields(deserialize_message(data, Odometry))


def test_bytes_that_are_no_odometry_are_refused_with_a_conversion_error() -> None:
    """Every truncation, another encapsulation and a frame that is not UTF-8: a ConversionError
    (the node logs the rejection), never another exception."""
    message = Odometry(header=Header(stamp=STAMP, frame_id="odom"))
    message.child_frame_id = "base_link"
    data = serialize_message(message)
    for end in range(len(data)):
        with pytest.raises(ConversionError):
            cdr.read_odometry(data[:end])
    for encapsulation in (b"\x00\x00\x00\x00", b"\x00\x07\x00\x00", b"\x01\x00\x00\x00"):
        with pytest.raises(ConversionError, match="not little-endian XCDR1"):
            cdr.read_odometry(encapsulation + data[4:])
    not_utf8 = data.replace(b"odom", b"od\xffm")
    with pytest.raises(ConversionError, match="not UTF-8"):
        cdr.read_odometry(not_utf8)
    assert cdr.read_odometry(data).frame_id == "odom"


def test_a_string_whose_last_byte_is_not_the_nul_is_refused() -> None:
    """The frame's length counts its NUL: a string whose counted last byte is another is no
    CDR string (rosbags refuses it too), in odometry and scans alike."""
    odometry = Odometry(header=Header(stamp=STAMP, frame_id="odom"))
    odometry.child_frame_id = "base_link"
    scan = LaserScan(header=Header(stamp=STAMP, frame_id="laser"))
    for read, data, frame in (
        (cdr.read_odometry, serialize_message(odometry), b"odom"),
        (cdr.read_odometry, serialize_message(odometry), b"base_link"),
        (cdr.read_scan, serialize_message(scan), b"laser"),
    ):
        unterminated = data.replace(frame + b"\x00", frame + b"!", 1)
        assert len(unterminated) == len(data)
        with pytest.raises(ConversionError, match="not the NUL"):
            read(unterminated)
        read(data)


float32s = st.floats(width=32)  # NaN and +-inf included: REP-117 ranges


@given(
    frame=texts,
    stamp=st.tuples(st.integers(-(2**31), 2**31 - 1), st.integers(0, 2**32 - 1)),
    numbers=st.lists(float32s, min_size=7, max_size=7),
    ranges=st.lists(float32s, max_size=40),
    intensities=st.lists(float32s, max_size=40),
)
def test_a_scan_reads_to_the_fields_of_the_message_rclpy_builds_from_its_bytes(
    frame: str,
    stamp: tuple[int, int],
    numbers: list[float],
    ranges: list[float],
    intensities: list[float],
) -> None:
    """Frames of any length (the padding before the floats), any values and any lengths of
    ranges and intensities: the fields read are those of rclpy's message, the ranges equal to
    the bit (NaN where it is NaN)."""
    message = LaserScan(header=Header(stamp=Time(sec=stamp[0], nanosec=stamp[1]), frame_id=frame))
    (
        message.angle_min, message.angle_max, message.angle_increment, message.time_increment,
        message.scan_time, message.range_min, message.range_max,
    ) = numbers  # fmt: skip
    message.ranges, message.intensities = ranges, intensities
    data = serialize_message(message)
    read = cdr.read_scan(data)
    built = scan_fields(deserialize_message(data, LaserScan))
    np.testing.assert_array_equal(np.asarray(read.ranges), np.asarray(built.ranges))
    assert read.stamp == built.stamp and read.frame_id == built.frame_id
    np.testing.assert_array_equal(read[2:7], built[2:7])  # NaN equal to NaN
    np.testing.assert_array_equal(read.time_increment, built.time_increment)


def test_bytes_that_are_no_scan_are_refused_with_a_conversion_error() -> None:
    """Every truncation (the intensities' too), another encapsulation and a frame that is not
    UTF-8: a ConversionError, never another exception."""
    message = LaserScan(header=Header(stamp=STAMP, frame_id="laser"))
    message.ranges, message.intensities = [1.0, 2.0, math.inf], [0.5, 0.5, 0.5]
    data = serialize_message(message)
    for end in range(len(data)):
        with pytest.raises(ConversionError):
            cdr.read_scan(data[:end])
    for encapsulation in (b"\x00\x00\x00\x00", b"\x00\x07\x00\x00", b"\x01\x00\x00\x00"):
        with pytest.raises(ConversionError, match="not little-endian XCDR1"):
            cdr.read_scan(encapsulation + data[4:])
    with pytest.raises(ConversionError, match="not UTF-8"):
        cdr.read_scan(data.replace(b"laser", b"la\xffer"))
    read = cdr.read_scan(data)
    assert read.frame_id == "laser" and list(read.ranges) == [1.0, 2.0, math.inf]
