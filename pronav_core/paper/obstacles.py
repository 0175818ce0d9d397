"""Obstacles as circles (Section 6.1): enclosing circle, inflation, tangent cones (45)-(46) and
the collision course (47)-(49).

Frame: one plane frame for robot, goal and circles (the odometry frame on a robot); cone angles
are LOS angles from the robot, radians counter-clockwise from the x axis, sigma_lo < sigma_hi
and not wrapped (sigma_i from atan2, +- the half-angle). Vectorized over circles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.angles import wrap_to_pi
from pronav_core.errors import PronavError
from pronav_core.paper.kinematics import line_of_sight, relative_rates
from pronav_core.paper.law import pn_heading
from pronav_core.types import BoolArray, FloatArray

_CONTAINS_TOLERANCE = 1e-9


class ObstacleError(PronavError):
    """Circles or points of the wrong shape or with negative radii."""


@dataclass(frozen=True)
class Circles:
    """Obstacle circles F_i: centres (n, 2) in the plane frame and radii d (n,)."""

    centres: FloatArray
    radii: FloatArray

    def __post_init__(self) -> None:
        centres = np.asarray(self.centres, dtype=np.float64).reshape(-1, 2)
        radii = np.asarray(self.radii, dtype=np.float64).reshape(-1)
        if centres.shape[0] != radii.shape[0]:
            raise ObstacleError(f"{centres.shape[0]} centres but {radii.shape[0]} radii")
        if np.any(~(radii >= 0.0)):
            raise ObstacleError(f"radius {radii[~(radii >= 0.0)][0]} must be >= 0")
        object.__setattr__(self, "centres", centres)
        object.__setattr__(self, "radii", radii)

    def __len__(self) -> int:
        return int(self.radii.shape[0])

    @classmethod
    def empty(cls) -> Circles:
        """No obstacles."""
        return cls(np.empty((0, 2)), np.empty(0))

    @classmethod
    def from_array(cls, circles: ArrayLike) -> Circles:
        """From an (n, 3) array of x, y, radius rows (the world files' layout)."""
        rows = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
        return cls(rows[:, :2], rows[:, 2])


def _diameter_circle(p: FloatArray, q: FloatArray) -> tuple[FloatArray, float]:
    return 0.5 * (p + q), 0.5 * float(np.hypot(*(p - q)))


def _circumcircle(p: FloatArray, q: FloatArray, s: FloatArray) -> tuple[FloatArray, float]:
    """Circle through three points; for (nearly) collinear ones, the widest diameter circle."""
    b, c = q - p, s - p
    det = 2.0 * (b[0] * c[1] - b[1] * c[0])
    scale = max(float(np.dot(b, b)), float(np.dot(c, c)))
    if abs(det) <= 1e-12 * scale:
        pairs = ((p, q), (p, s), (q, s))
        return max((_diameter_circle(u, w) for u, w in pairs), key=lambda circle: circle[1])
    bb, cc = float(np.dot(b, b)), float(np.dot(c, c))
    offset = np.array([c[1] * bb - b[1] * cc, b[0] * cc - c[0] * bb]) / det
    return p + offset, float(np.hypot(*offset))


def _first_outside(points: FloatArray, centre: FloatArray, radius: float, start: int) -> int:
    """Index >= start of the first point outside the circle, or -1."""
    distance = np.hypot(*(points[start:] - centre).T)
    outside = np.flatnonzero(distance > radius + _CONTAINS_TOLERANCE * max(1.0, radius))
    return start + int(outside[0]) if outside.size else -1


def enclosing_circle(points: ArrayLike) -> tuple[FloatArray, float]:
    """Smallest circle C_i enclosing a point cluster (k, 2), Section 6.1: (centre (2,), radius).

    Welzl's incremental algorithm on a shuffled copy (fixed seed: deterministic); each pass finds
    the next point outside the current circle with one vectorized test, so the Python loop runs
    over circle updates (a few), not over points.
    """
    cloud = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if cloud.shape[0] == 0:
        raise ObstacleError("enclosing_circle needs at least one point, got none")
    if not np.all(np.isfinite(cloud)):
        raise ObstacleError("enclosing_circle got a non-finite point")
    cloud = cloud[np.random.default_rng(0).permutation(cloud.shape[0])]
    centre, radius = cloud[0].copy(), 0.0
    i = _first_outside(cloud, centre, radius, 1)
    while i >= 0:
        centre, radius = cloud[i].copy(), 0.0
        j = _first_outside(cloud[:i], centre, radius, 0)
        while j >= 0:
            centre, radius = _diameter_circle(cloud[i], cloud[j])
            k = _first_outside(cloud[:j], centre, radius, 0)
            while k >= 0:
                centre, radius = _circumcircle(cloud[i], cloud[j], cloud[k])
                k = _first_outside(cloud[:j], centre, radius, k + 1)
            j = _first_outside(cloud[:i], centre, radius, j + 1)
        i = _first_outside(cloud, centre, radius, i + 1)
    return centre, radius


def inflate(circles: Circles, margin: float) -> Circles:
    """Circle F_i: C_i enlarged by the robot radius (plus any safety margin), Section 6.1."""
    if margin < 0.0:
        raise ObstacleError(f"inflation margin {margin} must be >= 0")
    return Circles(circles.centres, circles.radii + margin)


def tangent_cones(robot_xy: ArrayLike, circles: Circles) -> tuple[FloatArray, FloatArray]:
    """The cone of collision of each circle, Fig. 6: sigma_i -+ asin(d / r_i) = (sigma_i1,
    sigma_i2), the LOS angles of the tangent points A0, A1 (46). A robot inside a circle gets the
    whole turn sigma_i -+ pi. Returns (sigma_lo, sigma_hi), each (n,).
    """
    r, sigma = line_of_sight(robot_xy, circles.centres)
    with np.errstate(divide="ignore", invalid="ignore"):
        half = np.where(r > circles.radii, np.arcsin(np.minimum(circles.radii / r, 1.0)), math.pi)
    return sigma - half, sigma + half


def centre_rates(
    robot_xy: ArrayLike, heading: float, circles: Circles, v: float
) -> tuple[FloatArray, FloatArray]:
    """(45): r_i' and sigma_i' of the LOS robot -> centre of F_i for heading theta
    (theta = N sigma_GR + a under the law). Negative r_i' means approaching. Each (n,).
    """
    r, sigma = line_of_sight(robot_xy, circles.centres)
    return relative_rates(heading, sigma, r, v)


def tangent_point_rates(
    robot_xy: ArrayLike, heading: float, circles: Circles, v: float
) -> tuple[FloatArray, FloatArray]:
    """(46): r_ik' and sigma_ik' of the LOS robot -> tangent points A0 (k = 1), A1 (k = 2),
    at range sqrt(r_i^2 - d^2) along sigma_i1, sigma_i2. Each (n, 2); NaN for a robot inside.
    """
    r, _ = line_of_sight(robot_xy, circles.centres)
    with np.errstate(invalid="ignore"):
        tangent_range = np.sqrt(r**2 - circles.radii**2)
    low, high = tangent_cones(robot_xy, circles)
    sigma = np.stack([low, high], axis=-1)
    return relative_rates(heading, sigma, tangent_range[:, None], v)


def on_collision_course(heading: ArrayLike, sigma_lo: ArrayLike, sigma_hi: ArrayLike) -> BoolArray:
    """(47): the heading lies in the cone [sigma_i1, sigma_i2] (compared modulo 2 pi).

    Broadcasts: e.g. headings (m, 1) against cones (n,) give (m, n). Boolean array.
    """
    low, high = np.asarray(sigma_lo, dtype=np.float64), np.asarray(sigma_hi, dtype=np.float64)
    centre, half = 0.5 * (low + high), 0.5 * (high - low)
    inside: BoolArray = np.abs(wrap_to_pi(np.asarray(heading, dtype=np.float64) - centre)) <= half
    return inside


def law_on_collision_course(
    sigma_goal: ArrayLike, N: ArrayLike, a: ArrayLike, sigma_lo: ArrayLike, sigma_hi: ArrayLike
) -> BoolArray:
    """(48): under the law the heading is N sigma_GR + a, so the course is blocked when it lies in
    the cone. (49) asks for (N, a) making this false while the obstacle is near."""
    return on_collision_course(pn_heading(sigma_goal, N, a), sigma_lo, sigma_hi)


def threatening(
    robot_xy: ArrayLike, heading: float, circles: Circles, active_range: float
) -> BoolArray:
    """Section 6.3 (iii): on a collision course (47) with a circle whose edge is closer than
    active_range (r_i - d < r0): the trigger of the obstacle avoidance mode. Boolean (n,)."""
    r, _ = line_of_sight(robot_xy, circles.centres)
    low, high = tangent_cones(robot_xy, circles)
    near: BoolArray = (r - circles.radii < active_range) & on_collision_course(heading, low, high)
    return near


def path_clearance(paths: ArrayLike, circles: Circles) -> FloatArray:
    """Smallest distance from each polyline of `paths` (n, k, 2) to the edge of any circle,
    negative when a path cuts into one: (n,). inf without circles; -inf for NaN paths (the
    rows closed_form_paths gives for candidates that do not reach the goal).
    """
    lines = np.asarray(paths, dtype=np.float64)
    if len(circles) == 0:
        return np.full(lines.shape[0], np.inf)
    start, step = lines[:, :-1, None, :], np.diff(lines, axis=1)[:, :, None, :]
    to_centre = circles.centres[None, None, :, :] - start
    length2 = np.sum(step * step, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        along = np.clip(np.sum(to_centre * step, axis=-1) / length2, 0.0, 1.0)
    along = np.where(length2 > 0.0, along, 0.0)
    gap = to_centre - along[..., None] * step
    clearance = np.hypot(gap[..., 0], gap[..., 1]) - circles.radii
    smallest: FloatArray = np.min(clearance, axis=(1, 2))
    return np.where(np.isnan(smallest), -np.inf, smallest)
