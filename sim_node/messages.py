"""Engine values <-> ROS messages for the simulator node: pure functions, no node, no state."""

from __future__ import annotations

import array
import json
import math

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, PoseWithCovarianceStamped, Quaternion, Twist, TwistStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import ColorRGBA, Header, String
from visualization_msgs.msg import Marker, MarkerArray

from pronav_core.types import Command, Pose2D, Scan, Velocity
from pronav_ros.conversions import ConversionError, yaw_from_quaternion
from sim_node.engine import CollisionEvent
from sim_node.world import World

OBSTACLE_HEIGHT = 0.5  # metres: how tall RViz draws the obstacles
OBSTACLE_COLOR = ColorRGBA(r=0.55, g=0.55, b=0.6, a=0.9)


def seconds_to_time(seconds: float) -> Time:
    """Sim seconds as builtin_interfaces/Time (nanosecond resolution)."""
    nanoseconds = round(seconds * 1e9)
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def yaw_to_quaternion(yaw: float) -> Quaternion:
    """A rotation by yaw about z (REP-103)."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def odometry_message(
    pose: Pose2D, velocity: Velocity, stamp: Time, frame: str, child_frame: str
) -> Odometry:
    """nav_msgs/Odometry: pose in `frame`, twist (v forward, w about z) in `child_frame`."""
    message = Odometry()
    message.header = Header(stamp=stamp, frame_id=frame)
    message.child_frame_id = child_frame
    message.pose.pose.position.x = pose.x
    message.pose.pose.position.y = pose.y
    message.pose.pose.orientation = yaw_to_quaternion(pose.yaw)
    message.twist.twist.linear.x = velocity.v
    message.twist.twist.angular.z = velocity.w
    return message


def scan_message(scan: Scan, stamp: Time, frame: str, scan_time: float) -> LaserScan:
    """sensor_msgs/LaserScan with the engine's REP-117 ranges (+inf no return, -inf too close)."""
    ranges = np.ascontiguousarray(scan.ranges, dtype=np.float32)
    return LaserScan(
        header=Header(stamp=stamp, frame_id=frame),
        angle_min=scan.angle_min,
        angle_max=scan.angle_min + scan.angle_increment * (ranges.size - 1),
        angle_increment=scan.angle_increment,
        time_increment=0.0,
        scan_time=scan_time,
        range_min=scan.range_min,
        range_max=scan.range_max,
        ranges=array.array("f", ranges.tobytes()),
    )


def collision_message(event: CollisionEvent) -> String:
    """A collision as std_msgs/String holding JSON: robot, time (s), x, y (m), obstacle."""
    return String(data=json.dumps({
        "robot": event.robot, "time": event.time, "x": event.x, "y": event.y,
        "obstacle": event.obstacle,
    }))


def twist_to_command(message: Twist | TwistStamped) -> Command:
    """cmd_vel as the unicycle command: linear.x = v, angular.z = w; non-finite is refused."""
    twist = message.twist if isinstance(message, TwistStamped) else message
    v, w = twist.linear.x, twist.angular.z
    if not math.isfinite(v):
        raise ConversionError("linear.x", v, "not a finite number")
    if not math.isfinite(w):
        raise ConversionError("angular.z", w, "not a finite number")
    return Command(float(v), float(w))


def initial_pose_to_pose(message: PoseWithCovarianceStamped, frame: str) -> Pose2D:
    """An initial pose (as RViz's "2D Pose Estimate" sends it) in `frame` (or no frame)."""
    if message.header.frame_id not in ("", frame):
        raise ConversionError("header.frame_id", message.header.frame_id,
                              f"initial poses must be in the odometry frame '{frame}'")
    pose = message.pose.pose
    for name, value in (("pose.position.x", pose.position.x), ("pose.position.y", pose.position.y)):
        if not math.isfinite(value):
            raise ConversionError(name, value, "not a finite number")
    yaw = yaw_from_quaternion(pose.orientation, "pose.orientation")
    return Pose2D(float(pose.position.x), float(pose.position.y), yaw)


def obstacle_markers(world: World, frame: str, stamp: Time) -> MarkerArray:
    """The world's obstacles for RViz: a cylinder per circle, a closed outline per polygon.

    The first marker (DELETEALL) clears what an earlier world left.
    """
    markers = [Marker(header=Header(stamp=stamp, frame_id=frame), action=Marker.DELETEALL)]
    for index, (x, y, radius) in enumerate(world.circles.tolist()):
        marker = Marker(header=Header(stamp=stamp, frame_id=frame), ns="circles", id=index,
                        type=Marker.CYLINDER, action=Marker.ADD, color=OBSTACLE_COLOR,
                        lifetime=Duration())
        marker.pose.position = Point(x=x, y=y, z=0.5 * OBSTACLE_HEIGHT)
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = 2.0 * radius
        marker.scale.z = OBSTACLE_HEIGHT
        markers.append(marker)
    for index, polygon in enumerate(world.polygons):
        marker = Marker(header=Header(stamp=stamp, frame_id=frame), ns="polygons", id=index,
                        type=Marker.LINE_STRIP, action=Marker.ADD, color=OBSTACLE_COLOR)
        marker.pose.orientation.w = 1.0
        marker.scale.x = 0.05
        closed = np.vstack((polygon, polygon[:1])).tolist()
        marker.points = [Point(x=px, y=py, z=0.0) for px, py in closed]
        markers.append(marker)
    return MarkerArray(markers=markers)
