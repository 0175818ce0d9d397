"""ROS messages of a run as Foxglove messages (foxglove-sdk's `foxglove.messages`), for the viewer.

One function per message kind, each a pure conversion:
- LaserScan -> LaserScan, Odometry -> the robot's PoseInFrame;
- TFMessage (/tf, /tf_static) -> FrameTransforms, as they are (Foxglove's 3D panel places the
  scan through them);
- Path -> PosesInFrame, PoseStamped -> PoseInFrame;
- MarkerArray -> SceneUpdate: the marker types our nodes publish (cylinders, cubes, spheres,
  line strips and lists, texts); DELETE and DELETEALL become deletions;
- the small messages (state, command, diagnostics) -> JSON objects for Foxglove's plot and
  state panels.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from foxglove import messages as fm
from geometry_msgs.msg import Pose, PoseStamped, Twist
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import LaserScan
from std_msgs.msg import ColorRGBA, String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

LINE_TYPES = {
    Marker.LINE_STRIP: fm.LinePrimitiveLineType.LineStrip,
    Marker.LINE_LIST: fm.LinePrimitiveLineType.LineList,
}


def timestamp(stamp: Time) -> fm.Timestamp:
    """A header stamp as a Foxglove Timestamp."""
    return fm.Timestamp(stamp.sec, stamp.nanosec)


def pose(msg: Pose) -> fm.Pose:
    p, q = msg.position, msg.orientation
    return fm.Pose(
        position=fm.Vector3(x=p.x, y=p.y, z=p.z),
        orientation=fm.Quaternion(x=q.x, y=q.y, z=q.z, w=q.w),
    )


def color(msg: ColorRGBA) -> fm.Color:
    return fm.Color(r=msg.r, g=msg.g, b=msg.b, a=msg.a)


def laser_scan(msg: LaserScan) -> fm.LaserScan:
    """The scan in its own frame, beams from angle_min in steps of angle_increment (Foxglove
    spreads the ranges evenly from start_angle to end_angle, both included)."""
    count = len(msg.ranges)
    end = msg.angle_min + msg.angle_increment * max(count - 1, 0)
    return fm.LaserScan(
        timestamp=timestamp(msg.header.stamp),
        frame_id=msg.header.frame_id,
        pose=fm.Pose(orientation=fm.Quaternion(w=1.0)),
        start_angle=msg.angle_min,
        end_angle=end,
        ranges=list(msg.ranges),
        intensities=list(msg.intensities),
    )


def odometry_pose(msg: Odometry) -> fm.PoseInFrame:
    """The robot's pose in the odometry frame."""
    return fm.PoseInFrame(
        timestamp=timestamp(msg.header.stamp),
        frame_id=msg.header.frame_id,
        pose=pose(msg.pose.pose),
    )


def frame_transforms(msg: TFMessage) -> fm.FrameTransforms:
    """The transforms of /tf or /tf_static, each parent -> child at its own stamp."""
    transforms = []
    for stamped in msg.transforms:
        t, q = stamped.transform.translation, stamped.transform.rotation
        transforms.append(
            fm.FrameTransform(
                timestamp=timestamp(stamped.header.stamp),
                parent_frame_id=stamped.header.frame_id,
                child_frame_id=stamped.child_frame_id,
                translation=fm.Vector3(x=t.x, y=t.y, z=t.z),
                rotation=fm.Quaternion(x=q.x, y=q.y, z=q.z, w=q.w),
            )
        )
    return fm.FrameTransforms(transforms=transforms)


def merged_transforms(kept: TFMessage | None, new: TFMessage) -> TFMessage:
    """Every static transform heard so far, one per child frame, the newest kept (several
    publishers of /tf_static each latch only their own)."""
    by_child = {t.child_frame_id: t for t in (kept.transforms if kept is not None else [])}
    by_child.update((t.child_frame_id, t) for t in new.transforms)
    return TFMessage(transforms=list(by_child.values()))


def path(msg: Path) -> fm.PosesInFrame:
    """A predicted path (42) as poses in its frame."""
    return fm.PosesInFrame(
        timestamp=timestamp(msg.header.stamp),
        frame_id=msg.header.frame_id,
        poses=[pose(stamped.pose) for stamped in msg.poses],
    )


def pose_stamped(msg: PoseStamped) -> fm.PoseInFrame:
    return fm.PoseInFrame(
        timestamp=timestamp(msg.header.stamp), frame_id=msg.header.frame_id, pose=pose(msg.pose)
    )


def marker_id(marker: Marker) -> str:
    return f"{marker.ns}/{marker.id}"


def _size(marker: Marker) -> fm.Vector3:
    return fm.Vector3(x=marker.scale.x, y=marker.scale.y, z=marker.scale.z)


def _lines(marker: Marker) -> dict[str, list[Any]]:
    points = [fm.Point3(x=p.x, y=p.y, z=p.z) for p in marker.points]
    colors = [color(c) for c in marker.colors] if len(marker.colors) == len(points) else None
    line = fm.LinePrimitive(
        type=LINE_TYPES[marker.type],
        pose=pose(marker.pose),
        thickness=marker.scale.x,
        points=points,
        color=color(marker.color),
        colors=colors,
    )
    return {"lines": [line]}


PRIMITIVES: dict[int, Callable[[Marker], dict[str, list[Any]]]] = {
    Marker.CYLINDER: lambda m: {
        "cylinders": [
            fm.CylinderPrimitive(
                pose=pose(m.pose),
                size=_size(m),
                bottom_scale=1.0,
                top_scale=1.0,
                color=color(m.color),
            )
        ]
    },
    Marker.CUBE: lambda m: {
        "cubes": [fm.CubePrimitive(pose=pose(m.pose), size=_size(m), color=color(m.color))]
    },
    Marker.SPHERE: lambda m: {
        "spheres": [fm.SpherePrimitive(pose=pose(m.pose), size=_size(m), color=color(m.color))]
    },
    Marker.LINE_STRIP: _lines,
    Marker.LINE_LIST: _lines,
    Marker.TEXT_VIEW_FACING: lambda m: {
        "texts": [
            fm.TextPrimitive(
                pose=pose(m.pose),
                billboard=True,
                font_size=m.scale.z,
                color=color(m.color),
                text=m.text,
            )
        ]
    },
}
"""Marker type -> the SceneEntity primitives that draw it."""


@dataclass(frozen=True)
class Drawn:
    """A SceneUpdate and the marker types it could not draw (left out)."""

    update: fm.SceneUpdate
    skipped: tuple[int, ...]


def scene_update(msg: MarkerArray) -> Drawn:
    """The markers as a SceneUpdate (entity id "ns/id"); the marker types it cannot draw are
    left out and named."""
    deletions = []
    entities = []
    skipped = []
    for marker in msg.markers:
        stamp = timestamp(marker.header.stamp)
        if marker.action == Marker.DELETEALL:
            deletions.append(
                fm.SceneEntityDeletion(timestamp=stamp, type=fm.SceneEntityDeletionType.All)
            )
        elif marker.action == Marker.DELETE:
            deletions.append(fm.SceneEntityDeletion(timestamp=stamp, id=marker_id(marker)))
        elif marker.type in PRIMITIVES:
            lifetime = marker.lifetime
            entities.append(
                fm.SceneEntity(
                    timestamp=stamp,
                    frame_id=marker.header.frame_id,
                    id=marker_id(marker),
                    lifetime=fm.Duration(lifetime.sec, lifetime.nanosec)
                    if lifetime.sec or lifetime.nanosec
                    else None,
                    frame_locked=marker.frame_locked,
                    **PRIMITIVES[marker.type](marker),
                )
            )
        else:
            skipped.append(marker.type)
    return Drawn(fm.SceneUpdate(deletions=deletions, entities=entities), tuple(skipped))


def _number_or_text(value: str) -> float | str:
    """A diagnostics value as a number when it reads as a finite one (for the plot panel)."""
    try:
        number = float(value)
    except ValueError:
        return value
    return number if math.isfinite(number) else value


def diagnostics(msg: DiagnosticArray) -> dict[str, Any]:
    """The first status: its name, level, message and key-value pairs (numbers as numbers)."""
    if not msg.status:
        return {"name": "", "level": 0, "message": "", "values": {}}
    status = msg.status[0]
    return {
        "name": status.name,
        "level": int.from_bytes(status.level, "little")
        if isinstance(status.level, bytes)
        else int(status.level),
        "message": status.message,
        "values": {item.key: _number_or_text(item.value) for item in status.values},
    }


def state(msg: String) -> dict[str, str]:
    """The controller's state: {"data": "TRACKING"}, as std_msgs/String reads."""
    return {"data": msg.data}


def twist(msg: Twist) -> dict[str, float]:
    """A velocity command: linear (m/s) and angular (rad/s) speeds."""
    return {"linear": msg.linear.x, "angular": msg.angular.z}


JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "state": {
        "type": "object",
        "title": "pronav.State",
        "properties": {"data": {"type": "string"}},
    },
    "command": {
        "type": "object",
        "title": "pronav.Command",
        "properties": {"linear": {"type": "number"}, "angular": {"type": "number"}},
    },
    "diagnostics": {
        "type": "object",
        "title": "pronav.Diagnostics",
        "properties": {
            "name": {"type": "string"},
            "level": {"type": "integer"},
            "message": {"type": "string"},
            "values": {"type": "object"},
        },
    },
}
"""JSON schemas of the viewer's JSON channels."""
