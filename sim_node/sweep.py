"""Exact first contact of a disc moving along a unicycle arc with circles and segments.

Over one step the unicycle (1) with constant (v, w) moves its centre, in the robot's start frame,
by d(s) = (sin s, 1 - cos s) / kappa. Here l = v t is the signed arc length, kappa = w / v the
curvature and s = kappa l the turn. The half-angle substitution is u = 2 tan(s / 2) / kappa (u -> l
as kappa -> 0). Contact with a point feature (a circle grown by the robot radius, or a polygon
vertex) is then a quadratic in u, and so is contact with the offset lines of a polygon edge. Each
is solved in a cancellation-free form; l = 2 atan(kappa u / 2) / kappa. The same formulas cover the
straight line (kappa = 0) and every curvature without a switch. Features are in world coordinates;
a sweep must turn less than pi (the engine sweeps at most pi / 2 at a time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pronav_core.types import FloatArray

CONTACT_TOLERANCE = 1e-9  # metres: a disc this close to an obstacle is touching it


@dataclass(frozen=True)
class Motion:
    """A disc of `radius` starting at (x, y, yaw), moving with constant (v, w) for `duration`."""

    x: float
    y: float
    yaw: float
    v: float
    w: float
    duration: float
    radius: float

    def at(self, t: float) -> tuple[float, float, float]:
        """Pose after time t of the exact integration of (1).

        Written as p0 + v t sinc(w t / 2) (cos, sin)(yaw + w t / 2), the arc's chord, which is
        exact for every w and has no cancellation as w -> 0.
        """
        half_turn = 0.5 * self.w * t
        sinc = math.sin(half_turn) / half_turn if abs(half_turn) > 1e-6 else 1.0 - half_turn**2 / 6
        chord = self.v * t * sinc
        return (
            self.x + chord * math.cos(self.yaw + half_turn),
            self.y + chord * math.sin(self.yaw + half_turn),
            self.yaw + self.w * t,
        )

    def positions(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Centre positions at times t (vectorized `at`)."""
        half_turn = 0.5 * self.w * t
        chord = self.v * t * np.sinc(half_turn / math.pi)
        return (
            self.x + chord * np.cos(self.yaw + half_turn),
            self.y + chord * np.sin(self.yaw + half_turn),
        )

    def to_robot_frame(self, vectors: FloatArray) -> FloatArray:
        """World vectors (n, 2) expressed in the start frame of the robot."""
        cos_yaw, sin_yaw = math.cos(self.yaw), math.sin(self.yaw)
        result: FloatArray = np.column_stack(
            (
                cos_yaw * vectors[:, 0] + sin_yaw * vectors[:, 1],
                -sin_yaw * vectors[:, 0] + cos_yaw * vectors[:, 1],
            )
        )
        return result

    def times_of(self, u: FloatArray) -> FloatArray:
        """Times t in [0, duration] of half-angle parameters u (2, n); inf outside or unsolved."""
        curvature = self.w / self.v
        with np.errstate(all="ignore"):  # NaN and inf roots are filtered out below
            z = 0.5 * curvature * u
            atan_ratio = np.where(np.abs(z) < 1e-8, 1.0, np.arctan(z) / z)  # atan(z) / z
            times = u * atan_ratio / self.v
        times[~np.isfinite(times) | (times < 0.0) | (times > self.duration)] = np.inf
        result: FloatArray = times
        return result


def _quadratic_roots(a: FloatArray, b: FloatArray, c: FloatArray) -> FloatArray:
    """Both real roots of a u^2 + b u + c = 0 per column, (2, n); NaN where none or degenerate.

    The form q = -(b + sign(b) sqrt(b^2 - 4 a c)) / 2, roots q / a and c / q, loses no digits
    when a is tiny (a nearly straight motion) or c is tiny (a start near contact).
    """
    discriminant = b * b - 4.0 * a * c
    real = discriminant >= 0.0
    q = -0.5 * (b + np.copysign(np.sqrt(np.where(real, discriminant, 0.0)), b))
    with np.errstate(all="ignore"):
        roots = np.stack([q / a, c / q])
    roots[:, ~real] = np.nan
    result: FloatArray = roots
    return result


def point_contact_times(motion: Motion, centres: FloatArray, reach: FloatArray) -> FloatArray:
    """Earliest time the centre comes within `reach` (n,) of each point (n, 2); inf if never.

    A circle obstacle of radius r has reach r + radius, a polygon vertex reach radius.
    |o + d(s)|^2 = reach^2, o the start offset from the point in the robot frame, becomes
    (1 + kappa o_y + kappa^2 c0 / 4) u^2 + 2 o_x u + c0 = 0 with c0 = |o|^2 - reach^2.
    """
    if centres.shape[0] == 0 or motion.v == 0.0:
        return np.full(centres.shape[0], np.inf)
    offsets = motion.to_robot_frame(np.array([motion.x, motion.y]) - centres)
    curvature = motion.w / motion.v
    c0 = np.einsum("ij,ij->i", offsets, offsets) - reach * reach
    a = 1.0 + curvature * offsets[:, 1] + 0.25 * curvature * curvature * c0
    roots = _quadratic_roots(a, 2.0 * offsets[:, 0], c0)
    result: FloatArray = motion.times_of(roots).min(axis=0)
    return result


def edge_contact_times(motion: Motion, starts: FloatArray, ends: FloatArray) -> FloatArray:
    """Earliest time the disc touches the interior of each segment (m, 2) -> (m, 2); inf if never.

    The signed distance h0 + n . d(s) to the edge's line equals +-radius when
    ((h0 -+ R) kappa^2 / 4 + n_y kappa / 2) u^2 + n_x u + (h0 -+ R) = 0 (n in the robot frame);
    a root counts when the contact point lies within the segment. Contact with the segment's
    end points is found by point_contact_times on the vertices.
    """
    count = starts.shape[0]
    if count == 0 or motion.v == 0.0:
        return np.full(count, np.inf)
    edges = ends - starts
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    unit = edges / lengths[:, None]
    normal = np.column_stack((-unit[:, 1], unit[:, 0]))
    offset = (motion.x - starts[:, 0]) * normal[:, 0] + (motion.y - starts[:, 1]) * normal[:, 1]
    normal_robot = motion.to_robot_frame(normal)
    curvature = motion.w / motion.v
    times = []
    for side in (motion.radius, -motion.radius):
        c = offset - side
        a = 0.25 * curvature * curvature * c + 0.5 * curvature * normal_robot[:, 1]
        times.append(motion.times_of(_quadratic_roots(a, normal_robot[:, 0], c)))
    all_times = np.concatenate(times)
    finite = np.isfinite(all_times)
    x, y = motion.positions(np.where(finite, all_times, 0.0))
    along = (x - starts[:, 0]) * unit[:, 0] + (y - starts[:, 1]) * unit[:, 1]
    all_times[finite & ((along < 0.0) | (along > lengths))] = np.inf
    result: FloatArray = all_times.min(axis=0)
    return result


ADVANCEMENT_ITERATIONS = 1000  # conservative advancement: a safety net, far above what it needs


def moving_point_contact_times(
    motion: Motion,
    start: FloatArray,
    end: FloatArray,
    centres: FloatArray,
    velocities: FloatArray,
    reach: FloatArray,
) -> FloatArray:
    """Earliest time in [start_i, end_i] the disc's centre comes within reach_i of point i
    moving at constant velocity (n, 2) from centres (n, 2) at start_i; inf if never.

    Times are relative to the start of `motion`. A point already within reach at start_i is
    met at start_i. With the robot at rest or driving straight (v = 0 or w = 0) the relative
    motion is linear and the contact time closed-form; on an arc, conservative advancement
    (moving_arc_contact_times).
    """
    if centres.shape[0] == 0:
        return np.empty(0)
    if motion.v == 0.0 or motion.w == 0.0:
        return _linear_contact_times(motion, start, end, centres, velocities, reach)
    return moving_arc_contact_times(motion, start, end, centres, velocities, reach)


def _linear_contact_times(
    motion: Motion,
    start: FloatArray,
    end: FloatArray,
    centres: FloatArray,
    velocities: FloatArray,
    reach: FloatArray,
) -> FloatArray:
    """The smallest tau >= 0 with |d + u tau| = reach, d the relative position at start_i and
    u the relative velocity: tau = c / (-b + sqrt(b^2 - a c)), a = |u|^2, b = d . u,
    c = |d|^2 - reach^2 (the smaller root without cancellation), when b < 0."""
    heading = np.array([math.cos(motion.yaw), math.sin(motion.yaw)]) * motion.v
    robot_at_start = np.array([motion.x, motion.y]) + np.outer(start, heading)
    d = centres - robot_at_start
    u = velocities - heading
    a = np.einsum("ij,ij->i", u, u)
    b = np.einsum("ij,ij->i", d, u)
    c = np.einsum("ij,ij->i", d, d) - reach * reach
    discriminant = b * b - a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = c / (-b + np.sqrt(np.maximum(discriminant, 0.0)))
    inside = c <= 0.0
    tau[inside] = 0.0
    meets = inside | ((b < 0.0) & (discriminant >= 0.0))
    times = start + tau
    times[~meets | ~(times <= end)] = np.inf
    result: FloatArray = times
    return result


def moving_arc_contact_times(
    motion: Motion,
    start: FloatArray,
    end: FloatArray,
    centres: FloatArray,
    velocities: FloatArray,
    reach: FloatArray,
) -> FloatArray:
    """moving_point_contact_times for a robot on an arc, by conservative advancement.

    With f(t) = |c(t) - p(t)| - reach the gap, two lower bounds hold while f >= 0: the gap
    closes no faster than |v| + |u_i| (robot speed plus point speed), so f(t + s) >= f - (|v| +
    |u_i|) s; and f'' >= -|v w| (the only acceleration is the robot's centripetal one), so
    f(t + s) >= f + f' s - |v w| s^2 / 2. Each iteration advances t by the larger of the two
    first zeros of the bounds, which the gap cannot reach before; it stops at f <= 1e-9 m
    (CONTACT_TOLERANCE: the contact) or past end_i (none). The contact is never skipped; in the
    worst case (not converged after ADVANCEMENT_ITERATIONS) it is reported early, where it is.
    """
    count = centres.shape[0]
    times = start.astype(np.float64, copy=True)
    found = np.full(count, np.inf)
    bound = abs(motion.v) + np.hypot(velocities[:, 0], velocities[:, 1])
    curvature_bound = abs(motion.v * motion.w)
    active = np.ones(count, dtype=bool)
    for _ in range(ADVANCEMENT_ITERATIONS):
        index = np.flatnonzero(active)
        if index.size == 0:
            return found
        t = times[index]
        x, y = motion.positions(t)
        rx = centres[index, 0] + velocities[index, 0] * (t - start[index]) - x
        ry = centres[index, 1] + velocities[index, 1] * (t - start[index]) - y
        distance = np.hypot(rx, ry)
        gap = distance - reach[index]
        touching = gap <= CONTACT_TOLERANCE
        found[index[touching]] = t[touching]
        heading = motion.yaw + motion.w * t
        closing_x = velocities[index, 0] - motion.v * np.cos(heading)
        closing_y = velocities[index, 1] - motion.v * np.sin(heading)
        slope = (rx * closing_x + ry * closing_y) / distance
        with np.errstate(divide="ignore", invalid="ignore"):
            first_order = gap / bound[index]
            second_order = (
                2.0 * gap / (np.sqrt(slope * slope + 2.0 * curvature_bound * gap) - slope)
            )
        advance = np.fmax(first_order, np.nan_to_num(second_order, nan=0.0, posinf=np.inf))
        times[index] = t + advance
        active[index[touching | ~(times[index] <= end[index])]] = False
    found[active] = times[active]  # not converged: reported where the advancement stands
    return found
