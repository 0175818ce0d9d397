"""Message <-> core conversions of both nodes: pure functions, no node, no state.

Controller side: incoming messages become `pronav_core.types` values or raise `ConversionError`.
The error names the field, the bad value and why it is refused, so the node can log each cause once
and keep running. Outgoing core results become messages for RViz and the robot base. Simulator
side: the engine's state (`sim_node`) becomes odometry, scans, collision reports and obstacle
markers, and its inputs (cmd_vel, initialpose) become engine values.
"""

from __future__ import annotations

import array
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import (
    Point,
    PoseStamped,
    PoseWithCovarianceStamped,
    Quaternion,
    TransformStamped,
    Twist,
    TwistStamped,
)
from nav_msgs.msg import Odometry
from numpy.typing import ArrayLike, NDArray
from sensor_msgs.msg import LaserScan
from std_msgs.msg import ColorRGBA, Header, String
from visualization_msgs.msg import Marker, MarkerArray

from pronav_core.transforms import Transform, heading, multiply, normalized
from pronav_core.types import Command, FloatArray, Goal, Pose2D, Scan, Velocity
from sim_node.engine import CollisionEvent
from sim_node.world import LaserMountSpec, World

QUATERNION_NORM_TOLERANCE = 1e-2
"""|q| may differ from 1 by this much (float32 rounding in drivers); more is a broken source."""
MAX_SCAN_BEAMS = 20_000
"""Longest scan accepted; real planar lasers have a few thousand beams."""
MAX_COORDINATE = 1e6
"""Largest |x| or |y| (m) accepted for a pose or a goal: beyond it float64 steps exceed 1e-10 m
and such a value is a unit or frame error upstream, not a place to drive to."""


class ConversionError(ValueError):
    """A message field that cannot become a core value: the field, its value and the reason.

    `cause` ("field: reason") identifies the kind of fault regardless of the value, so that the
    node logs each cause once, not once per message; a reason that quotes a measured value
    names its cause without it (`cause=`).
    """

    def __init__(self, field: str, value: object, reason: str, *, cause: str | None = None) -> None:
        # float32 fields: 7 significant digits, so 0.01 is not shown as 0.009999999776482582
        shown = repr(float(f"{value:.7g}")) if isinstance(value, float) else repr(value)
        super().__init__(f"{field} = {shown}: {reason}")
        self.field = field
        self.value = value
        self.reason = reason
        self._cause = reason if cause is None else cause

    @property
    def cause(self) -> str:
        return f"{self.field}: {self._cause}"


def stamp_to_seconds(stamp: Time) -> float:
    """A builtin_interfaces/Time as seconds."""
    return seconds(stamp.sec, stamp.nanosec)


def seconds(sec: int, nanosec: int) -> float:
    """A builtin_interfaces/Time's fields as seconds."""
    return float(sec) + 1e-9 * float(nanosec)


def _finite(field: str, value: float) -> float:
    if not math.isfinite(value):
        raise ConversionError(field, value, "not a finite number")
    return float(value)


def _coordinate(field: str, value: float) -> float:
    if abs(_finite(field, value)) > MAX_COORDINATE:
        raise ConversionError(field, value, f"beyond {MAX_COORDINATE:g} m from the frame origin")
    return float(value)


def yaw_from_quaternion(q: Quaternion, field: str = "orientation") -> float:
    """The yaw (rad, counter-clockwise about z, REP-103) of a unit quaternion.

    Refuses non-finite components and a norm away from 1 by more than QUATERNION_NORM_TOLERANCE
    (a zero quaternion is no rotation at all; a norm of 2 is a broken source, not a rotation).
    """
    return _yaw((q.x, q.y, q.z, q.w), field)


def _yaw(components: tuple[float, float, float, float], field: str) -> float:
    """yaw_from_quaternion of the components (x, y, z, w)."""
    x, y, z, w = components
    isfinite = math.isfinite  # plain arithmetic: this runs in every odometry's answer
    if not (isfinite(x) and isfinite(y) and isfinite(z) and isfinite(w)):
        raise ConversionError(field, components, "quaternion with a non-finite component")
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        # the cause leaves the norm out: a drifting norm is logged once, not once per message
        kind = "zero" if norm <= QUATERNION_NORM_TOLERANCE else "non-unit"
        raise ConversionError(
            field, components, f"quaternion norm {norm:.6g} is not 1", cause=f"{kind} quaternion"
        )
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class OdometryFields(NamedTuple):
    """What the navigator reads of a nav_msgs/Odometry, however it was read: from a message
    (`odometry_fields`: rclpy's or a bag's) or from its CDR bytes (`cdr.read_odometry`)."""

    stamp: float
    """header.stamp, s."""
    frame_id: str
    """header.frame_id: the frame of the pose."""
    x: float
    y: float
    """pose.pose.position.x and .y."""
    orientation: tuple[float, float, float, float]
    """pose.pose.orientation as (x, y, z, w)."""
    v: float
    w: float
    """twist.twist.linear.x and .angular.z (the child frame's)."""


def odometry_fields(msg: Odometry) -> OdometryFields:
    """The fields the navigator reads of nav_msgs/Odometry."""
    pose, twist = msg.pose.pose, msg.twist.twist
    q = pose.orientation
    return OdometryFields(
        stamp_to_seconds(msg.header.stamp),
        msg.header.frame_id,
        pose.position.x,
        pose.position.y,
        (q.x, q.y, q.z, q.w),
        twist.linear.x,
        twist.angular.z,
    )


def odometry_to_state(msg: Odometry, odometry_frame: str) -> tuple[Pose2D, Velocity]:
    """Pose and velocity of nav_msgs/Odometry, refused unless it is in `odometry_frame`."""
    return fields_to_state(odometry_fields(msg), odometry_frame)


def fields_to_state(odometry: OdometryFields, odometry_frame: str) -> tuple[Pose2D, Velocity]:
    """The planar pose (x, y, yaw) and the body velocity (forward v, yaw rate w) of odometry,
    refused unless it is in `odometry_frame`."""
    if odometry.frame_id != odometry_frame:
        raise ConversionError(
            "header.frame_id",
            odometry.frame_id,
            f"odometry must be in odom_frame '{odometry_frame}'",
        )
    pose = Pose2D(
        x=_coordinate("pose.position.x", odometry.x),
        y=_coordinate("pose.position.y", odometry.y),
        yaw=_yaw(odometry.orientation, "pose.orientation"),
    )
    return pose, Velocity(
        v=_finite("twist.linear.x", odometry.v), w=_finite("twist.angular.z", odometry.w)
    )


@dataclass(frozen=True)
class LaserMount:
    """Where the scans come from: their frame and the laser's planar mount in the robot frame
    (`pronav_core.transforms.planar_mount` of TF's robot frame <- scan frame); mirrored: the
    laser is upside down, its beam at angle a points at -a from its heading."""

    frame: str
    pose: Pose2D
    mirrored: bool = False


class ScanFields(NamedTuple):
    """What the navigator reads of a sensor_msgs/LaserScan, however it was read: from a message
    (`scan_fields`: rclpy's or a bag's) or from its CDR bytes (`cdr.read_scan`)."""

    stamp: float
    """header.stamp, s."""
    frame_id: str
    angle_min: float
    angle_max: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: NDArray[np.floating[Any]] | Sequence[float]
    """The ranges as sent (float32)."""
    time_increment: float = 0.0
    """s between two beams (0: not given)."""


MAX_SWEEP = 1.0
"""Longest time (s) a scan's beams may span (time_increment times the beams less one); real
lasers sweep in 0.01 to 0.2 s."""


def scan_fields(msg: LaserScan) -> ScanFields:
    """The fields the navigator reads of sensor_msgs/LaserScan."""
    return ScanFields(
        stamp_to_seconds(msg.header.stamp),
        msg.header.frame_id,
        msg.angle_min,
        msg.angle_max,
        msg.angle_increment,
        msg.range_min,
        msg.range_max,
        msg.ranges,
        msg.time_increment,
    )


def scan_time_of(fields: ScanFields) -> float:
    """When the scan was taken (s): its middle beam's time, header.stamp being its first beam's
    (sensor_msgs/LaserScan) and time_increment the time from beam to beam (the stamp itself
    when time_increment is 0); ConversionError when the beams would span more than MAX_SWEEP."""
    increment = _finite("time_increment", fields.time_increment)
    sweep = increment * (len(fields.ranges) - 1)
    if abs(sweep) > MAX_SWEEP:
        raise ConversionError(
            "time_increment",
            increment,
            f"its {len(fields.ranges)} beams would span {sweep:.3g} s (more than {MAX_SWEEP} s)",
            cause="time_increment too long",
        )
    return fields.stamp + 0.5 * sweep


def scan_to_core(msg: LaserScan, mount: LaserMount | None = None) -> Scan:
    """sensor_msgs/LaserScan as a core Scan (`fields_to_scan`)."""
    return fields_to_scan(scan_fields(msg), mount)


def fields_to_scan(fields: ScanFields, mount: LaserMount | None = None) -> Scan:
    """A laser scan's fields as a core Scan, its ranges kept as REP-117 defines them.

    With a mount, a scan in any frame other than mount.frame is refused. The Scan then carries
    the mount's pose. A mirrored mount's scan becomes the scan of an upright laser at that pose:
    its beams in reverse order, angle_min the negated last angle. The core thus sees every return
    where it is. Without a mount (a ROS-free run's own messages) the laser sits at the robot's
    origin and the frame is not checked.

    The geometry must be consistent (`_checked_geometry`). A negative angle_increment (a
    clockwise laser) is turned into the same beams counter-clockwise. Drivers' habits are read
    as REP-117's (`_rep117_ranges`). A scan without a single usable beam says nothing about the
    surroundings and is refused.
    """
    if mount is not None and fields.frame_id != mount.frame:
        raise ConversionError(
            "header.frame_id", fields.frame_id, f"scans must be in frame '{mount.frame}'"
        )
    angle_min, increment, range_min, range_max = _checked_geometry(fields)
    count = len(fields.ranges)
    ranges = _rep117_ranges(fields, range_min, range_max)
    if increment < 0.0:  # the same beams, counter-clockwise from the last one
        angle_min, increment, ranges = angle_min + increment * (count - 1), -increment, ranges[::-1]
    if mount is not None and mount.mirrored:  # an upright laser's beams at the mount's pose
        angle_min, ranges = -(angle_min + increment * (count - 1)), ranges[::-1]
    if count * increment >= FULL_TURN - FULL_TURN_TOLERANCE:
        angle_min, ranges = _seam_behind(angle_min, increment, ranges, mount)
    ranges = np.ascontiguousarray(ranges)
    ranges.setflags(write=False)
    if mount is None:
        return Scan(angle_min, increment, range_min, range_max, ranges)
    return Scan(angle_min, increment, range_min, range_max, ranges, mount.pose)


def _checked_geometry(fields: ScanFields) -> tuple[float, float, float, float]:
    """(angle_min, angle_increment, range_min, range_max), or a ConversionError.

    Angles must be finite, angle_increment != 0 and 0 <= range_min < range_max. There must be
    between 1 and MAX_SCAN_BEAMS ranges. Their count must be the angles' span
    (angle_max - angle_min) / angle_increment + 1, give or take one beam. Drivers differ on
    whether angle_max is included.
    """
    angle_min = _finite("angle_min", fields.angle_min)
    angle_max = _finite("angle_max", fields.angle_max)
    increment = _finite("angle_increment", fields.angle_increment)
    if increment == 0.0:
        raise ConversionError("angle_increment", increment, "must not be 0")
    range_min = _finite("range_min", fields.range_min)
    range_max = _finite("range_max", fields.range_max)
    if range_min < 0.0:
        raise ConversionError("range_min", range_min, "must be >= 0")
    if range_max <= range_min:
        raise ConversionError(
            "range_max",
            range_max,
            f"must be > range_min = {range_min:.7g}",
            cause="range_max <= range_min",
        )
    count = len(fields.ranges)
    if count == 0:
        raise ConversionError("ranges", "[]", "empty scan")
    if count > MAX_SCAN_BEAMS:
        raise ConversionError("len(ranges)", count, f"more than {MAX_SCAN_BEAMS} beams")
    spanned = (angle_max - angle_min) / increment + 1.0
    # float32 angles: 2 pi / (2 pi / 360) + 1 is 361.000004 (hls_lfcd_lds_driver's LDS-01)
    if abs(count - spanned) > 1.0 + 1e-3 + 1e-6 * count:
        raise ConversionError(
            "len(ranges)",
            count,
            f"angles [{angle_min:.6g}, {angle_max:.6g}] by {increment:.6g} "
            f"span {spanned:.1f} beams",
            cause="ranges and angles disagree in length",
        )
    return angle_min, increment, range_min, range_max


def _rep117_ranges(fields: ScanFields, range_min: float, range_max: float) -> FloatArray:
    """The ranges in float64 as REP-117 reads them; a ConversionError if none is usable.

    A range of 0 or less (no return, for many drivers) is NaN. One equal to range_max (no
    return, for others) is +inf. NaN and +-inf ranges are kept: the navigator uses valid beams
    only. A usable beam is +-inf or a finite value within [range_min, range_max].
    """
    sent = np.asarray(fields.ranges, dtype=np.float32)
    ranges = sent.astype(np.float64)
    with np.errstate(invalid="ignore", over="ignore"):  # a range_max beyond float32: no clamp
        # no return (LDS-01 and many drivers send 0), never an object at the laser; -inf stays
        ranges[np.isfinite(sent) & (sent <= 0.0)] = np.nan
        ranges[sent == np.float32(range_max)] = np.inf  # no return, clamped to range_max
        usable = np.isinf(ranges) | ((ranges >= range_min) & (ranges <= range_max))
    if not usable.any():
        raise ConversionError(
            "ranges",
            f"{len(fields.ranges)} beams",
            "no usable beam: every range is NaN or outside [range_min, range_max]",
        )
    return ranges


FULL_TURN = 2.0 * math.pi
FULL_TURN_TOLERANCE = 1e-4
"""rad: a scan whose beams cover a full turn less this is a full circle (float32 falls short)."""


def _seam_behind(
    angle_min: float, increment: float, ranges: FloatArray, mount: LaserMount | None
) -> tuple[float, FloatArray]:
    """A full circle's beams turned to start behind the robot, as the simulator's do. The scan's
    first and last beams are neighbours: an object across them is split in two (the obstacles'
    clusters, the tracker's segments). That is harmless behind, not ahead."""
    behind = -math.pi - (mount.pose.yaw if mount is not None else 0.0)  # laser frame
    shift = round((behind - angle_min) / increment) % ranges.size
    start = angle_min + shift * increment
    start -= FULL_TURN * math.floor((start - behind) / FULL_TURN + 0.5)
    return start, np.roll(ranges, -shift)


def goal_from_pose(
    msg: PoseStamped, odometry_frame: str, to_odometry: Transform | None = None
) -> Goal:
    """geometry_msgs/PoseStamped (RViz's "2D Goal Pose") as a Goal in the odometry frame.

    A goal in `odometry_frame` is taken as it is; one in another frame needs `to_odometry`,
    the transform odometry frame <- the goal's frame (TF's, looked up by the node), and is
    refused without it. The orientation's yaw is the heading to end with; the navigator turns to
    it when its goal_yaw_tolerance is below pi. It is turned into the odometry frame with the
    position. An all-zero quaternion means no heading; one that is not a rotation (non-finite,
    norm not 1) is refused."""
    x = _coordinate("pose.position.x", msg.pose.position.x)
    y = _coordinate("pose.position.y", msg.pose.position.y)
    q = msg.pose.orientation
    unset = q.x == 0.0 and q.y == 0.0 and q.z == 0.0 and q.w == 0.0
    yaw = None if unset else yaw_from_quaternion(q, "pose.orientation")
    frame = msg.header.frame_id
    if frame == odometry_frame:
        return Goal(x=x, y=y, yaw=yaw)
    if to_odometry is None:
        raise ConversionError(
            "header.frame_id",
            frame,
            f"goals must be in the odometry frame '{odometry_frame}' or one TF transforms to it",
        )
    z = _finite("pose.position.z", msg.pose.position.z)
    gx, gy, _ = to_odometry.apply((x, y, z))
    if yaw is not None:
        yaw = heading(multiply(to_odometry.rotation, normalized((q.x, q.y, q.z, q.w))))
    return Goal(
        x=_coordinate(f"pose.position.x in '{odometry_frame}'", gx),
        y=_coordinate(f"pose.position.y in '{odometry_frame}'", gy),
        yaw=yaw,
    )


def goal_to_pose(goal: Goal, stamp: Time, frame: str) -> PoseStamped:
    """A goal (the navigator's intermediary goal) as geometry_msgs/PoseStamped."""
    pose = PoseStamped(header=Header(stamp=stamp, frame_id=frame))
    pose.pose.position.x = float(goal.x)
    pose.pose.position.y = float(goal.y)
    pose.pose.orientation = yaw_to_quaternion(0.0 if goal.yaw is None else goal.yaw)
    return pose


FREE_COLOUR = ColorRGBA(r=0.1, g=0.8, b=0.2, a=0.6)
BLOCKED_COLOUR = ColorRGBA(r=0.9, g=0.1, b=0.1, a=0.8)
HISTOGRAM_NAMESPACE = "pronav_histogram"


def histogram_to_markers(
    directions: ArrayLike,
    blocked: ArrayLike,
    pose: Pose2D,
    length: float,
    stamp: Time,
    frame: str,
) -> MarkerArray:
    """The polar histogram (51) as rays from the robot: red where blocked, green where free.

    directions: sector directions (rad) in the odometry frame; blocked: the histogram value of
    each sector (> 0: some obstacle cone covers it). One LINE_LIST marker, so RViz replaces it
    at every step; an empty histogram deletes it.
    """
    marker = Marker(header=Header(stamp=stamp, frame_id=frame), ns=HISTOGRAM_NAMESPACE, id=0)
    marker.pose.orientation.w = 1.0
    angles = np.asarray(directions, dtype=np.float64).ravel()
    if angles.size == 0:
        marker.action = Marker.DELETE
        return MarkerArray(markers=[marker])
    marker.type = Marker.LINE_LIST
    marker.action = Marker.ADD
    marker.scale.x = 0.02
    ends = np.column_stack(
        (pose.x + length * np.cos(angles), pose.y + length * np.sin(angles))
    ).tolist()
    origin = Point(x=float(pose.x), y=float(pose.y), z=0.0)
    is_blocked = (np.asarray(blocked, dtype=np.float64).ravel() > 0.0).tolist()
    for (x, y), sector_blocked in zip(ends, is_blocked, strict=True):
        colour = BLOCKED_COLOUR if sector_blocked else FREE_COLOUR
        marker.points.extend((origin, Point(x=x, y=y, z=0.0)))
        marker.colors.extend((colour, colour))
    return MarkerArray(markers=[marker])


TRACKED_NAMESPACE = "pronav_tracks"
STILL_TRACK_COLOUR = ColorRGBA(r=0.3, g=0.5, b=0.9, a=0.5)
MOVING_TRACK_COLOUR = ColorRGBA(r=0.95, g=0.5, b=0.1, a=0.8)
TRACK_HEIGHT = 0.1  # metres: how tall RViz draws a tracked disc


def tracks_to_markers(tracks: FloatArray, stamp: Time, frame: str) -> MarkerArray:
    """The obstacles the controller tracks as RViz markers (StepResult.obstacles rows: x, y, vx,
    vy, radius, moving). A disc each, orange when it moves, blue when it stands still. The moving
    ones also get an arrow of the distance they cover in one second.

    The first marker (DELETEALL) clears the previous step's, so tracks that ended vanish."""
    header = Header(stamp=stamp, frame_id=frame)
    markers = [Marker(header=header, ns=TRACKED_NAMESPACE, action=Marker.DELETEALL)]
    rows = np.asarray(tracks, dtype=np.float64).reshape(-1, 6)
    for index, (x, y, vx, vy, radius, moving) in enumerate(rows.tolist()):
        disc = Marker(
            header=header,
            ns=TRACKED_NAMESPACE,
            id=2 * index,
            type=Marker.CYLINDER,
            action=Marker.ADD,
        )
        disc.color = MOVING_TRACK_COLOUR if moving else STILL_TRACK_COLOUR
        disc.pose.position = Point(x=x, y=y, z=0.5 * TRACK_HEIGHT)
        disc.pose.orientation.w = 1.0
        disc.scale.x = disc.scale.y = 2.0 * radius
        disc.scale.z = TRACK_HEIGHT
        markers.append(disc)
        if moving:
            arrow = Marker(
                header=header,
                ns=TRACKED_NAMESPACE,
                id=2 * index + 1,
                type=Marker.ARROW,
                action=Marker.ADD,
                color=MOVING_TRACK_COLOUR,
            )
            arrow.pose.orientation.w = 1.0
            arrow.points = [
                Point(x=x, y=y, z=TRACK_HEIGHT),
                Point(x=x + vx, y=y + vy, z=TRACK_HEIGHT),
            ]
            arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.05, 0.12, 0.12
            markers.append(arrow)
    return MarkerArray(markers=markers)


# ------------------------------------------------------------------ simulator

OBSTACLE_HEIGHT = 0.5  # metres: how tall RViz draws the obstacles
OBSTACLE_COLOR = ColorRGBA(r=0.55, g=0.55, b=0.6, a=0.9)
MOVING_COLOR = ColorRGBA(r=0.9, g=0.55, b=0.1, a=0.9)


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


def refill_odometry(message: Odometry, pose: Pose2D, velocity: Velocity, stamp: Time) -> None:
    """Write a new stamp, pose and velocity into an Odometry of odometry_message (frames kept):
    a publisher of one message per step reuses it, since rclpy serializes it at publish and
    building an Odometry costs more than filling one."""
    message.header.stamp = stamp
    position, orientation = message.pose.pose.position, message.pose.pose.orientation
    position.x, position.y = pose.x, pose.y
    orientation.z, orientation.w = math.sin(0.5 * pose.yaw), math.cos(0.5 * pose.yaw)
    twist = message.twist.twist
    twist.linear.x, twist.angular.z = velocity.v, velocity.w


def transform_message(parent: str, child: str, stamp: Time, pose: Pose2D) -> TransformStamped:
    """geometry_msgs/TransformStamped parent -> child: the child frame at `pose` in the parent."""
    message = TransformStamped()
    message.header = Header(stamp=stamp, frame_id=parent)
    message.child_frame_id = child
    message.transform.translation.x, message.transform.translation.y = pose.x, pose.y
    message.transform.rotation = yaw_to_quaternion(pose.yaw)
    return message


def mount_transform(
    parent: str, child: str, stamp: Time, mount: LaserMountSpec
) -> TransformStamped:
    """The laser's mount as the transform robot frame -> laser frame, in 3-D (roll, pitch too)."""
    message = TransformStamped()
    message.header = Header(stamp=stamp, frame_id=parent)
    message.child_frame_id = child
    translation, rotation = message.transform.translation, message.transform.rotation
    translation.x, translation.y, translation.z = mount.x, mount.y, mount.z
    rotation.x, rotation.y, rotation.z, rotation.w = mount.quaternion()
    return message


def refill_scan(message: LaserScan, scan: Scan, stamp: Time) -> None:
    """Write a new stamp and ranges into a LaserScan of scan_message for the same laser (its
    angles and limits kept), as refill_odometry does for odometry."""
    message.header.stamp = stamp
    message.ranges = array.array("f", np.ascontiguousarray(scan.ranges, dtype=np.float32).tobytes())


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
    """A collision as std_msgs/String holding JSON: robot, time (s), x, y (m), obstacle and
    robot_at_fault (the robot was moving toward what it touched)."""
    return String(
        data=json.dumps(
            {
                "robot": event.robot,
                "time": event.time,
                "x": event.x,
                "y": event.y,
                "obstacle": event.obstacle,
                "robot_at_fault": event.robot_at_fault,
            }
        )
    )


def obstacle_states_message(time: float, circles: FloatArray, velocities: FloatArray) -> String:
    """The moving circles' true states as std_msgs/String holding JSON (for evaluation only):
    {"time": t, "obstacles": [{"id", "x", "y", "vx", "vy", "radius"}, ...]}, id the circle's
    index among the world's moving circles."""
    obstacles = [
        {"id": index, "x": x, "y": y, "vx": vx, "vy": vy, "radius": radius}
        for index, ((x, y, radius), (vx, vy)) in enumerate(
            zip(circles.tolist(), velocities.tolist(), strict=True)
        )
    ]
    return String(data=json.dumps({"time": time, "obstacles": obstacles}))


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
        raise ConversionError(
            "header.frame_id",
            message.header.frame_id,
            f"initial poses must be in the world frame '{frame}'",
        )
    pose = message.pose.pose
    for name, value in (("pose.position.x", pose.position.x), ("pose.position.y", pose.position.y)):
        if not math.isfinite(value):
            raise ConversionError(name, value, "not a finite number")
    yaw = yaw_from_quaternion(pose.orientation, "pose.orientation")
    return Pose2D(float(pose.position.x), float(pose.position.y), yaw)


def _cylinder(namespace: str, index: int, circle: list[float], header: Header) -> Marker:
    x, y, radius = circle
    marker = Marker(
        header=header,
        ns=namespace,
        id=index,
        type=Marker.CYLINDER,
        action=Marker.ADD,
        color=MOVING_COLOR if namespace == "moving_circles" else OBSTACLE_COLOR,
        lifetime=Duration(),
    )
    marker.pose.position = Point(x=x, y=y, z=0.5 * OBSTACLE_HEIGHT)
    marker.pose.orientation.w = 1.0
    marker.scale.x = marker.scale.y = 2.0 * radius
    marker.scale.z = OBSTACLE_HEIGHT
    return marker


def obstacle_markers(
    world: World, frame: str, stamp: Time, moving: FloatArray | None = None
) -> MarkerArray:
    """The world's obstacles for RViz: a cylinder per circle, a closed outline per polygon,
    and a cylinder per moving circle at `moving` (x, y, radius; namespace moving_circles).

    The first marker (DELETEALL) clears what an earlier world left.
    """
    markers = [Marker(header=Header(stamp=stamp, frame_id=frame), action=Marker.DELETEALL)]
    for index, circle in enumerate(world.circles.tolist()):
        markers.append(_cylinder("circles", index, circle, Header(stamp=stamp, frame_id=frame)))
    for index, polygon in enumerate(world.polygons):
        marker = Marker(
            header=Header(stamp=stamp, frame_id=frame),
            ns="polygons",
            id=index,
            type=Marker.LINE_STRIP,
            action=Marker.ADD,
            color=OBSTACLE_COLOR,
        )
        marker.pose.orientation.w = 1.0
        marker.scale.x = 0.05
        closed = np.vstack((polygon, polygon[:1])).tolist()
        marker.points = [Point(x=px, y=py, z=0.0) for px, py in closed]
        markers.append(marker)
    if moving is not None:
        for index, circle in enumerate(moving.tolist()):
            header = Header(stamp=stamp, frame_id=frame)
            markers.append(_cylinder("moving_circles", index, circle, header))
    return MarkerArray(markers=markers)
