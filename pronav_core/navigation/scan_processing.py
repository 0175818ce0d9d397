"""Laser scan to obstacles (Section 6.1): valid beams -> points -> clusters -> inflated circles.

Compiled (`pronav_core.compiled`): one pass along the beams, then one along the clusters. A scan
is in the robot frame (REP-117 ranges); the circles come out in the odometry frame, inflated by
robot_radius + safety_margin so that the robot is a point vehicle for (45)-(48).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from pronav_core.compiled import kernel, kernel_step, read_only, record
from pronav_core.types import LASER_AT_ORIGIN, BoolArray, FloatArray, Pose2D, Scan

WRAP_TOLERANCE = 1e-6
"""rad: a field of view this far past +-pi is read as within it (float32's -pi is below -pi);
one farther (a laser turned on its mount) is read modulo 2 pi."""


class ScanGeometry(Protocol):
    """The configuration values the scan processing reads (NavigatorConfig has them)."""

    @property
    def cluster_gap(self) -> float: ...

    @property
    def cluster_size(self) -> float: ...

    @property
    def inflation(self) -> float: ...


@dataclass(frozen=True)
class ScanObstacles:
    """What one scan says about the obstacles around the robot.

    origin: the robot's pose when the scan was taken; "robot frame" below is the robot frame
    at that pose (`points_from` re-expresses the returns at a later pose).
    points: valid returns (k, 2) in the robot frame; centres (m, 2) in the odometry frame,
    local_centres (m, 2) the same in the robot frame, and radii (m,) of the enclosing circles,
    inflated; raw_radii (m,): before inflation.
    """

    origin: Pose2D
    points: FloatArray
    centres: FloatArray
    local_centres: FloatArray
    radii: FloatArray
    raw_radii: FloatArray
    fov: tuple[float, float]  # robot-frame directions (rad) of the first and last beam
    range_max: float
    angle_increment: float = 0.0
    free_ranges: FloatArray = field(default_factory=lambda: np.empty(0))
    """Per beam, how far the scan saw free space: the range of a return, range_max for no
    return (+inf), 0 where the beam says nothing (NaN) or the object is too close (-inf)."""
    mount: Pose2D = LASER_AT_ORIGIN
    """The laser's pose in the robot frame (Scan.mount)."""

    def laser_pose(self) -> Pose2D:
        """The laser's pose in the odometry frame when the scan was taken."""
        origin, mount = self.origin, self.mount
        cos_yaw, sin_yaw = math.cos(origin.yaw), math.sin(origin.yaw)
        return Pose2D(
            origin.x + cos_yaw * mount.x - sin_yaw * mount.y,
            origin.y + sin_yaw * mount.x + cos_yaw * mount.y,
            origin.yaw + mount.yaw,
        )

    def points_from(self, pose: Pose2D) -> FloatArray:
        """The returns in the robot frame at `pose`: the robot has moved since the scan when
        steps reuse it (the scan's obstacles stay where they were in the odometry frame)."""
        if pose == self.origin:
            return self.points
        cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
        dx, dy = self.origin.x - pose.x, self.origin.y - pose.y
        turn = self.origin.yaw - pose.yaw
        return _moved(
            self.points,
            cos_yaw * dx + sin_yaw * dy,
            -sin_yaw * dx + cos_yaw * dy,
            math.cos(turn),
            math.sin(turn),
        )

    def fov_from(self, pose: Pose2D) -> tuple[float, float]:
        """The field of view (rad) in the robot frame at `pose`."""
        turn = self.origin.yaw - pose.yaw
        return (self.fov[0] + turn, self.fov[1] + turn)


@kernel("(float64[:, :], float64, float64, float64, float64)")
def _moved(
    points: FloatArray, shift_x: float, shift_y: float, cos_turn: float, sin_turn: float
) -> FloatArray:
    """Points (k, 2) turned by the angle of (cos_turn, sin_turn), then shifted (compiled)."""
    moved = np.empty_like(points)
    for k in range(points.shape[0]):
        x, y = points[k, 0], points[k, 1]
        moved[k, 0] = shift_x + cos_turn * x - sin_turn * y
        moved[k, 1] = shift_y + sin_turn * x + cos_turn * y
    return moved


def beam_ranges(scan: Scan) -> FloatArray:
    """The ranges with -inf read as range_min: REP-117's -inf is an object closer than
    range_min, so it is there at the latest (NaN stays invalid, +inf stays free)."""
    return np.where(np.isneginf(scan.ranges), scan.range_min, scan.ranges)


def valid_beams(scan: Scan) -> np.ndarray:
    """Mask of the beams that show an object (REP-117): range_min <= r <= range_max, or -inf."""
    ranges = beam_ranges(scan)
    with np.errstate(invalid="ignore"):
        return np.isfinite(ranges) & (ranges >= scan.range_min) & (ranges <= scan.range_max)


def scan_points(scan: Scan) -> FloatArray:
    """The returns (-inf at range_min) as points (k, 2) in the robot frame, in beam order."""
    mask = valid_beams(scan)
    return scan.points(beam_ranges(scan)[mask], scan.angles[mask])


def cluster_starts(
    points: FloatArray, beam_index: np.ndarray, gap: float, size: float
) -> np.ndarray:
    """Indices where a new cluster begins, for points (k, 2) in beam order.

    A cluster ends where two consecutive returns are farther apart than `gap` or an invalid
    beam lies between them. A cluster whose chain of points grows longer than `size` is cut
    into pieces of at most `size`, so that its enclosing circle stays tight.
    """
    return _cluster_starts(points, np.asarray(beam_index, dtype=np.int64), float(gap), float(size))


@kernel("(float64[:, :], int64[:], float64, float64)")
def _cluster_starts(
    points: FloatArray, beam_index: np.ndarray, gap: float, size: float
) -> np.ndarray:
    """cluster_starts in one pass along the beams (compiled)."""
    count = points.shape[0]
    starts = np.empty(count, dtype=np.int64)
    found = 0
    chain = cluster_chain = 0.0
    piece = 0.0
    for i in range(count):
        if i == 0:
            broken = True
        else:
            step = math.hypot(points[i, 0] - points[i - 1, 0], points[i, 1] - points[i - 1, 1])
            broken = step > gap or beam_index[i] - beam_index[i - 1] > 1
            if not broken:
                chain += step  # the chain's length from the scan's first return, as a cumsum
        if broken:
            cluster_chain = chain
        previous, piece = piece, math.floor((chain - cluster_chain) / size)
        if broken or piece != previous:
            starts[found] = i
            found += 1
    return starts[:found]


def enclosing_circles(points: FloatArray, starts: np.ndarray) -> tuple[FloatArray, FloatArray]:
    """An enclosing circle per cluster (centre at the middle of the bounding box).

    Not the minimal circle, but it encloses every point, and for the short clusters made by
    `cluster_starts` it is within a few per cent of it.
    """
    return _enclosing_circles(points, np.asarray(starts, dtype=np.int64))


@kernel("(float64[:, :], int64[:])")
def _enclosing_circles(points: FloatArray, starts: np.ndarray) -> tuple[FloatArray, FloatArray]:
    """enclosing_circles, cluster by cluster (compiled)."""
    clusters = starts.size
    centres = np.empty((clusters, 2))
    radii = np.empty(clusters)
    for c in range(clusters):
        first = starts[c]
        last = starts[c + 1] if c + 1 < clusters else points.shape[0]
        low_x, low_y = points[first, 0], points[first, 1]
        high_x, high_y = low_x, low_y
        for i in range(first + 1, last):
            low_x, high_x = min(low_x, points[i, 0]), max(high_x, points[i, 0])
            low_y, high_y = min(low_y, points[i, 1]), max(high_y, points[i, 1])
        centres[c, 0], centres[c, 1] = 0.5 * (low_x + high_x), 0.5 * (low_y + high_y)
        radius = 0.0
        for i in range(first, last):
            radius = max(
                radius, math.hypot(points[i, 0] - centres[c, 0], points[i, 1] - centres[c, 1])
            )
        radii[c] = radius
    return centres, radii


def scan_obstacles(
    scan: Scan, pose: Pose2D, config: ScanGeometry, moving_beams: BoolArray | None = None
) -> ScanObstacles:
    """Scan to inflated obstacle circles in the odometry frame (Section 6.1); `pose` is the
    robot's pose when the scan was taken, the laser at scan.mount on it.

    moving_beams: beams whose returns belong to moving obstacles (the tracker's): they are left
    out of the points and circles, which hold what stands still, but the space before them
    still counts as seen free (free_ranges).
    """
    mount = scan.mount
    cos_beam, sin_beam = beam_directions(scan.angle_min, scan.angle_increment, scan.ranges.size)
    points, odom, centres, radii, raw_radii, free_ranges = _obstacles(
        np.require(scan.ranges, np.float64),
        np.zeros(0, dtype=bool) if moving_beams is None else np.require(moving_beams, bool),
        cos_beam,
        sin_beam,
        record(
            _OBSTACLE_FRAMES,
            range_min=scan.range_min,
            range_max=scan.range_max,
            mounted=mount != LASER_AT_ORIGIN,
            mount_x=mount.x,
            mount_y=mount.y,
            mount_cos=math.cos(mount.yaw),
            mount_sin=math.sin(mount.yaw),
            cluster_gap=config.cluster_gap,
            cluster_size=config.cluster_size,
            inflation=config.inflation,
            pose_x=pose.x,
            pose_y=pose.y,
            pose_cos=math.cos(pose.yaw),
            pose_sin=math.sin(pose.yaw),
        ),
    )
    return ScanObstacles(
        pose,
        points,
        odom,
        centres,
        radii,
        raw_radii,
        scan.fov,
        scan.range_max,
        scan.angle_increment,
        free_ranges,
        mount,
    )


@functools.lru_cache(maxsize=8)
def beam_directions(
    angle_min: float, angle_increment: float, beams: int
) -> tuple[FloatArray, FloatArray]:
    """cos and sin of every beam's angle in the laser frame (read-only, kept per geometry): the
    values Scan.points computes for those angles."""
    angles = angle_min + angle_increment * np.arange(beams, dtype=np.float64)
    cos_beam, sin_beam = np.cos(angles), np.sin(angles)
    cos_beam.flags.writeable = sin_beam.flags.writeable = False
    return cos_beam, sin_beam


_FLOATS = read_only("float64")

_OBSTACLE_FRAMES = np.dtype(
    [
        ("range_min", np.float64),
        ("range_max", np.float64),
        ("mounted", np.bool_),
        ("mount_x", np.float64),
        ("mount_y", np.float64),
        ("mount_cos", np.float64),
        ("mount_sin", np.float64),
        ("cluster_gap", np.float64),
        ("cluster_size", np.float64),
        ("inflation", np.float64),
        ("pose_x", np.float64),
        ("pose_y", np.float64),
        ("pose_cos", np.float64),
        ("pose_sin", np.float64),
    ]
)
"""What `_obstacles` reads besides the beams: the scan's range limits, the laser's mount on the
robot, the clusters' gap and size, the inflation and the robot's pose (cos and sin of yaws)."""


@kernel_step(f"({_FLOATS}, {read_only('boolean')}, float64, float64)")
def _free_ranges(
    scan_ranges: FloatArray, moving_beams: BoolArray, range_min: float, range_max: float
) -> tuple[FloatArray, np.ndarray, int]:
    """Per beam how far it saw free space (ScanObstacles.free_ranges), and the beams whose
    returns are kept (valid, not moving): an array and how many of it hold them (compiled)."""
    beams = scan_ranges.size
    free_ranges = np.zeros(beams)
    kept = np.empty(beams, dtype=np.int64)
    count = 0
    for i in range(beams):
        r = scan_ranges[i]
        if r == -np.inf:
            r = range_min
        if math.isfinite(r) and range_min <= r <= range_max:
            free_ranges[i] = r
            if moving_beams.size == 0 or not moving_beams[i]:
                kept[count] = i
                count += 1
        elif r == np.inf:
            free_ranges[i] = range_max
    return free_ranges, kept, count


@kernel_step(f"({_FLOATS}, int64[:], {_FLOATS}, {_FLOATS}, Frames)", Frames=_OBSTACLE_FRAMES)
def _robot_frame_points(
    scan_ranges: FloatArray,
    kept: np.ndarray,
    cos_beam: FloatArray,
    sin_beam: FloatArray,
    frames: np.ndarray,
) -> FloatArray:
    """The returns of the `kept` beams (-inf at range_min) in the robot frame (compiled)."""
    frame = frames[0]
    points = np.empty((kept.size, 2))
    for j in range(kept.size):
        i = kept[j]
        r = max(scan_ranges[i], frame.range_min)
        x, y = r * cos_beam[i], r * sin_beam[i]
        if frame.mounted:
            x, y = (
                frame.mount_x + frame.mount_cos * x - frame.mount_sin * y,
                frame.mount_y + frame.mount_sin * x + frame.mount_cos * y,
            )
        points[j, 0], points[j, 1] = x, y
    return points


@kernel(
    f"({_FLOATS}, {read_only('boolean')}, {_FLOATS}, {_FLOATS}, Frames)", Frames=_OBSTACLE_FRAMES
)
def _obstacles(
    scan_ranges: FloatArray,
    moving_beams: BoolArray,
    cos_beam: FloatArray,
    sin_beam: FloatArray,
    frames: np.ndarray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """scan_obstacles' returns, clusters, circles and free ranges, in one pass along the beams.

    Returns the points (robot frame), the circles' centres in the odometry frame and in the
    robot frame, their inflated and raw radii, and the free ranges (compiled; moving_beams
    empty: none).
    """
    frame = frames[0]
    free_ranges, kept, count = _free_ranges(
        scan_ranges, moving_beams, frame.range_min, frame.range_max
    )
    points = _robot_frame_points(scan_ranges, kept[:count], cos_beam, sin_beam, frames)
    if count == 0:
        return points, np.empty((0, 2)), np.empty((0, 2)), np.empty(0), np.empty(0), free_ranges
    starts = _cluster_starts(points, kept[:count], frame.cluster_gap, frame.cluster_size)
    centres, raw_radii = _enclosing_circles(points, starts)
    odom = np.empty_like(centres)
    for c in range(centres.shape[0]):
        odom[c, 0] = frame.pose_x + frame.pose_cos * centres[c, 0] - frame.pose_sin * centres[c, 1]
        odom[c, 1] = frame.pose_y + frame.pose_sin * centres[c, 0] + frame.pose_cos * centres[c, 1]
    return points, odom, centres, raw_radii + frame.inflation, raw_radii, free_ranges
