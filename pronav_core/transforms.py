"""Rigid transforms in 3-D and what a planar robot takes of them: a pose, a laser's mount.

A Transform maps points of a child frame into its parent (as a TF transform `parent <- child`
does): p_parent = rotation * p_child + translation, the rotation a unit quaternion (x, y, z, w).
The planar navigator lives in the x-y plane of the odometry frame; `planar_pose` and
`planar_mount` say what of a 3-D transform it uses and refuse what it cannot use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pronav_core.types import Pose2D

Vector = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]
"""(x, y, z, w), as geometry_msgs/Quaternion."""

IDENTITY_ROTATION: Quaternion = (0.0, 0.0, 0.0, 1.0)
NORM_TOLERANCE = 1e-2
"""|q| may differ from 1 by this much (float32 rounding); more is a broken source."""


class TransformError(ValueError):
    """A transform the planar navigator cannot use: not finite, not a rotation, too tilted."""


def normalized(q: Quaternion) -> Quaternion:
    """The unit quaternion of q; refuses non-finite components and a norm away from 1."""
    x, y, z, w = q
    if not all(math.isfinite(c) for c in q):
        raise TransformError(f"quaternion {q} has a non-finite component")
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if abs(norm - 1.0) > NORM_TOLERANCE:
        raise TransformError(f"quaternion norm {norm:.6g} is not 1")
    return (x / norm, y / norm, z / norm, w / norm)


def multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """The rotation a * b: b first, then a."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def rotate(q: Quaternion, v: Vector) -> Vector:
    """The vector v rotated by the unit quaternion q."""
    x, y, z, w = q
    vx, vy, vz = v
    # t = 2 (q_xyz x v); v' = v + w t + q_xyz x t
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


@dataclass(frozen=True)
class Transform:
    """A rigid transform `parent <- child`: translation (m) and unit rotation of the child."""

    translation: Vector = (0.0, 0.0, 0.0)
    rotation: Quaternion = IDENTITY_ROTATION

    @classmethod
    def checked(cls, translation: Vector, rotation: Quaternion) -> Transform:
        """A transform of message values: finite translation, rotation normalised."""
        if not all(math.isfinite(c) for c in translation):
            raise TransformError(f"translation {translation} has a non-finite component")
        return cls(tuple(float(c) for c in translation), normalized(rotation))  # type: ignore[arg-type]

    def apply(self, point: Vector) -> Vector:
        """A point of the child frame in the parent frame."""
        x, y, z = rotate(self.rotation, point)
        tx, ty, tz = self.translation
        return (x + tx, y + ty, z + tz)

    def compose(self, inner: Transform) -> Transform:
        """`self` after `inner`: for self = a <- b and inner = b <- c, the transform a <- c."""
        return Transform(self.apply(inner.translation), multiply(self.rotation, inner.rotation))


def heading(q: Quaternion) -> float:
    """The direction (rad, about z) of the rotated x axis projected on the x-y plane."""
    x, y, _ = rotate(q, (1.0, 0.0, 0.0))
    return math.atan2(y, x)


def tilt(q: Quaternion) -> float:
    """Angle (rad) between the rotated z axis and the vertical, up or down: 0 for a rotation
    about z alone, and 0 for one turned upside down (roll or pitch pi) too."""
    _, _, z = rotate(q, (0.0, 0.0, 1.0))
    return math.acos(min(abs(z), 1.0))


def planar_pose(transform: Transform) -> Pose2D:
    """The planar pose (x, y, heading of the x axis) of a transform's child in its parent."""
    x, y, _ = transform.translation
    return Pose2D(x, y, heading(transform.rotation))


@dataclass(frozen=True)
class PlanarMount:
    """A laser's place on the robot in the plane: its pose in the robot frame and whether it is
    upside down (its beam at angle a then points at -a from its heading: the scan is mirrored)."""

    pose: Pose2D
    mirrored: bool = False


def planar_mount(transform: Transform, max_tilt: float) -> PlanarMount:
    """The planar mount of a laser at `transform` (robot frame <- laser frame).

    Upright or upside down (the scan plane's normal along the robot's z, up or down) within
    `max_tilt` (rad); a laser tilted more sees the floor or over obstacles and is refused. The
    heading is the laser's x axis projected on the robot's plane; its height is not used."""
    angle = tilt(transform.rotation)
    if angle > max_tilt:
        raise TransformError(
            f"laser tilted {angle:.3f} rad from the robot's plane (max_laser_tilt "
            f"{max_tilt:g} rad): its beams do not scan the plane the robot moves in"
        )
    _, _, up = rotate(transform.rotation, (0.0, 0.0, 1.0))
    return PlanarMount(planar_pose(transform), mirrored=up < 0.0)
