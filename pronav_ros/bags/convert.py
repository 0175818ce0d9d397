"""Core values as rosbags messages, laid out as the simulator and controller nodes publish them.

rosbags message classes take every field (no defaults), so each builder spells the whole message.
Frames follow REP-105: poses, goals and plans in `odom`, the robot (and its laser) `base_link`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from pronav_core.types import Command, FloatArray, Goal, NavState, Pose2D, Scan, Velocity
from pronav_ros.bags import topics
from pronav_ros.bags.writer import typestore
from pronav_ros.diagnostics import STATE_LEVELS, diagnostic_pairs

ODOM_FRAME = "odom"
BASE_FRAME = "base_link"
DIAGNOSTICS_NAME = f"{topics.CONTROLLER_NODE}: navigation"
"""The name of the controller's diagnostic status, as the node gives it."""


def _types() -> Any:
    return typestore().types


def stamp(time_ns: int) -> Any:
    """builtin_interfaces/Time of a time in nanoseconds."""
    return _types()["builtin_interfaces/msg/Time"](
        sec=time_ns // 1_000_000_000, nanosec=time_ns % 1_000_000_000
    )


def seconds_to_ns(time: float) -> int:
    """Nanoseconds of a time in seconds, rounded to the nearest (as rclpy's Time does)."""
    return round(time * 1e9)


def _header(time_ns: int, frame: str) -> Any:
    return _types()["std_msgs/msg/Header"](stamp=stamp(time_ns), frame_id=frame)


def _vector(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Any:
    return _types()["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def _pose(x: float, y: float, yaw: float) -> Any:
    types = _types()
    return types["geometry_msgs/msg/Pose"](
        position=types["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
        orientation=types["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw)
        ),
    )


def odometry(time_ns: int, pose: Pose2D, velocity: Velocity) -> Any:
    """nav_msgs/Odometry: pose in `odom`, body twist (v, w) in `base_link`, no covariance."""
    types = _types()
    covariance = np.zeros(36, dtype=np.float64)
    return types[topics.ODOMETRY_TYPE](
        header=_header(time_ns, ODOM_FRAME),
        child_frame_id=BASE_FRAME,
        pose=types["geometry_msgs/msg/PoseWithCovariance"](
            pose=_pose(pose.x, pose.y, pose.yaw), covariance=covariance
        ),
        twist=types["geometry_msgs/msg/TwistWithCovariance"](
            twist=twist(Command(velocity.v, velocity.w)), covariance=covariance.copy()
        ),
    )


def laser_scan(time_ns: int, scan: Scan, scan_time: float) -> Any:
    """sensor_msgs/LaserScan of a core Scan in `base_link` (ranges as float32, as on the wire)."""
    count = scan.ranges.size
    return _types()[topics.SCAN_TYPE](
        header=_header(time_ns, BASE_FRAME),
        angle_min=float(scan.angle_min),
        angle_max=float(scan.angle_min + scan.angle_increment * (count - 1)),
        angle_increment=float(scan.angle_increment),
        time_increment=0.0,
        scan_time=float(scan_time),
        range_min=float(scan.range_min),
        range_max=float(scan.range_max),
        ranges=np.asarray(scan.ranges, dtype=np.float32),
        intensities=np.zeros(0, dtype=np.float32),
    )


def goal_pose(time_ns: int, goal: Goal) -> Any:
    """geometry_msgs/PoseStamped of a goal in `odom` (as RViz's "2D Goal Pose" sends it)."""
    return _types()[topics.POSE_TYPE](
        header=_header(time_ns, ODOM_FRAME), pose=_pose(goal.x, goal.y, 0.0)
    )


def twist(command: Command) -> Any:
    """geometry_msgs/Twist of a unicycle command: linear.x = v, angular.z = w."""
    return _types()[topics.TWIST_TYPE](linear=_vector(x=command.v), angular=_vector(z=command.w))


def clock(time_ns: int) -> Any:
    """rosgraph_msgs/Clock."""
    return _types()[topics.CLOCK_TYPE](clock=stamp(time_ns))


def string(text: str) -> Any:
    """std_msgs/String."""
    return _types()[topics.STRING_TYPE](data=text)


def path(time_ns: int, plan: FloatArray) -> Any:
    """nav_msgs/Path of a plan (k, 2) in `odom`, each pose facing along the path."""
    types = _types()
    points = np.asarray(plan, dtype=np.float64).reshape(-1, 2)
    steps = np.diff(points, axis=0)
    yaws = np.arctan2(steps[:, 1], steps[:, 0])
    yaws = np.append(yaws, yaws[-1]) if yaws.size else np.zeros(points.shape[0])
    header = _header(time_ns, ODOM_FRAME)
    poses = [
        types[topics.POSE_TYPE](header=header, pose=_pose(x, y, yaw))
        for (x, y), yaw in zip(points.tolist(), yaws.tolist(), strict=True)
    ]
    return types[topics.PATH_TYPE](header=header, poses=poses)


def diagnostics(
    time_ns: int, state: NavState, message: str, values: Mapping[str, float | str]
) -> Any:
    """diagnostic_msgs/DiagnosticArray of a navigator step, as the controller node writes it
    (`pronav_ros.diagnostics`: the state first, floats exactly)."""
    types = _types()
    pairs = [
        types["diagnostic_msgs/msg/KeyValue"](key=key, value=text)
        for key, text in diagnostic_pairs(state, values)
    ]
    status = types["diagnostic_msgs/msg/DiagnosticStatus"](
        level=STATE_LEVELS[state],
        name=DIAGNOSTICS_NAME,
        message=message,
        hardware_id=DIAGNOSTICS_NAME,
        values=pairs,
    )
    return types[topics.DIAGNOSTICS_TYPE](header=_header(time_ns, ""), status=[status])
