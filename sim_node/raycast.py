"""Exact ray casting of a laser fan against circles and line segments.

A fan is `beams` rays from `origin` at world angles angle_min + i * angle_increment. Each function
returns, per beam, the distance to the nearest intersection not farther than max_range, or +inf.
Circles are culled by distance and, when many are near, by angle. A beam outside the tangent cone
of a circle (bearing -+ asin(r / d), as in the paper's (45)(46)) cannot hit it. Only the (beam,
circle) pairs inside each cone are intersected. The result is exact either way, the work
proportional to the pairs.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from pronav_core.types import FloatArray
from sim_node.geometry import distance_to_circles, distance_to_segments

TWO_PI = 2.0 * math.pi
DENSE_PAIRS = 4096  # fewer (beam, circle) pairs than this are all intersected, without culling


@functools.lru_cache(maxsize=16)
def beam_directions(angle_increment: float, beams: int) -> tuple[FloatArray, FloatArray]:
    """cos and sin of i * angle_increment: each beam's direction in the frame of the first beam."""
    angles = angle_increment * np.arange(beams)
    cos_beam, sin_beam = np.cos(angles), np.sin(angles)
    cos_beam.flags.writeable = sin_beam.flags.writeable = False
    return cos_beam, sin_beam


def _to_fan_frame(x: FloatArray, y: FloatArray, angle_min: float) -> tuple[FloatArray, FloatArray]:
    """World vector components in the frame whose x axis is the first beam (at angle_min)."""
    cos_min, sin_min = math.cos(angle_min), math.sin(angle_min)
    return cos_min * x + sin_min * y, cos_min * y - sin_min * x


def cast_circles(
    origin: FloatArray,
    angle_min: float,
    angle_increment: float,
    beams: int,
    circles: FloatArray,
    max_range: float,
    gaps: FloatArray | None = None,
) -> FloatArray:
    """Range along each beam to the nearest of the circles (n, 3: x, y, r); +inf if none.

    gaps, if given, are the distances from the origin to each circle's boundary (as
    geometry.distance_to_circles gives them), saving their computation. A beam that starts
    inside a circle returns 0.
    """
    ranges = np.full(beams, np.inf)
    if circles.shape[0] == 0:
        return ranges
    if gaps is None:
        gaps = np.hypot(circles[:, 0] - origin[0], circles[:, 1] - origin[1]) - circles[:, 2]
    near = np.flatnonzero(gaps <= max_range)
    if near.size == 0:
        return ranges
    radii = circles[near, 2]
    distances = gaps[near] + radii
    offset_x, offset_y = _to_fan_frame(
        circles[near, 0] - origin[0], circles[near, 1] - origin[1], angle_min
    )
    count = radii.size
    cos_beam, sin_beam = beam_directions(angle_increment, beams)
    if beams * count <= DENSE_PAIRS:
        along = np.outer(cos_beam, offset_x) + np.outer(sin_beam, offset_y)
        return _nearest_circle_hits(along, distances * distances - radii * radii, max_range)
    inside = distances <= radii
    half_width = np.arcsin(np.minimum(radii / np.maximum(distances, 1e-300), 1.0))
    bearing = np.mod(np.arctan2(offset_y, offset_x), TWO_PI)
    # cone [bearing - h, bearing + h] and its copies 2 pi either side; one beam of margin
    shifts = np.array([0.0, -TWO_PI, TWO_PI])[:, None]
    low = np.ceil((bearing - half_width + shifts) / angle_increment).astype(np.intp) - 1
    high = np.floor((bearing + half_width + shifts) / angle_increment).astype(np.intp) + 1
    low[0, inside], high[0, inside] = 0, beams - 1
    low[1:, inside], high[1:, inside] = 0, -1
    low, high = np.maximum(low, 0).ravel(), np.minimum(high, beams - 1).ravel()
    counts = np.maximum(high - low + 1, 0)
    total = int(counts.sum())
    if total == 0:
        return ranges
    circle_of_pair = np.repeat(np.tile(np.arange(count), 3), counts)
    first_pair = np.cumsum(counts) - counts
    beam_of_pair = np.arange(total) - np.repeat(first_pair - low, counts)
    along = (
        cos_beam[beam_of_pair] * offset_x[circle_of_pair]
        + sin_beam[beam_of_pair] * offset_y[circle_of_pair]
    )
    gap = distances[circle_of_pair] ** 2 - radii[circle_of_pair] ** 2
    hit_range = _nearest_circle_hits(along, gap, max_range)
    hit = np.isfinite(hit_range)
    np.minimum.at(ranges, beam_of_pair[hit], hit_range[hit])
    return ranges


def _nearest_circle_hits(along: FloatArray, gap: FloatArray, max_range: float) -> FloatArray:
    """Nearest hit per row (or per element of a 1-d input) of rays with circles; inf if none.

    along: distance along the ray to the foot of the centre; gap: |centre - origin|^2 - r^2.
    The ray meets the circle where t^2 - 2 along t + gap = 0.
    """
    discriminant = along * along - gap
    root = np.sqrt(np.maximum(discriminant, 0.0))
    hit_range = np.maximum(along - root, 0.0)
    missed = (discriminant < 0.0) | (along + root < 0.0) | (hit_range > max_range)
    hit_range[missed] = np.inf
    result: FloatArray = hit_range.min(axis=1) if hit_range.ndim == 2 else hit_range
    return result


def cast_segments(
    origin: FloatArray,
    angle_min: float,
    angle_increment: float,
    beams: int,
    starts: FloatArray,
    ends: FloatArray,
    max_range: float,
    distances: FloatArray | None = None,
) -> FloatArray:
    """Range along each beam to the nearest segment starts[i] -> ends[i] (m, 2); +inf if none.

    distances, if given, are the distances from the origin to each segment (as
    geometry.distance_to_segments gives them), saving their computation.
    """
    if starts.shape[0] == 0:
        return np.full(beams, np.inf)
    if distances is None:
        distances = distance_to_segments(origin, starts, ends)
    near = np.flatnonzero(distances <= max_range)
    if near.size == 0:
        return np.full(beams, np.inf)
    start_x, start_y = _to_fan_frame(
        starts[near, 0] - origin[0], starts[near, 1] - origin[1], angle_min
    )
    edge_x, edge_y = _to_fan_frame(
        ends[near, 0] - starts[near, 0], ends[near, 1] - starts[near, 1], angle_min
    )
    cos_beam, sin_beam = beam_directions(angle_increment, beams)
    # origin + t d = start + s e  =>  t = (p x e) / (d x e), s = (p x d) / (d x e), p = start - o;
    # a parallel beam (d x e = 0) gives inf or nan, which the comparisons below refuse
    denominator = np.outer(cos_beam, edge_y) - np.outer(sin_beam, edge_x)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = (start_x * edge_y - start_y * edge_x) / denominator
        s = (np.outer(sin_beam, start_x) - np.outer(cos_beam, start_y)) / denominator
    t[~((t >= 0.0) & (t <= max_range) & (s >= 0.0) & (s <= 1.0))] = np.inf
    result: FloatArray = t.min(axis=1)
    return result


def cast_rays(
    origins: FloatArray,
    angles: FloatArray,
    circles: FloatArray,
    beam_circles: FloatArray | None,
    starts: FloatArray,
    ends: FloatArray,
    max_range: float,
) -> FloatArray:
    """Range along each ray i, from its own origin (b, 2) at its own world angle (b,), to the
    nearest obstacle. The obstacles are the circles (n, 3, the same for every ray), the ray's own
    circles beam_circles[i] (b, k, 3; None for none) and the segments starts -> ends (m, 2). +inf
    if none is within max_range.

    Every (ray, obstacle) pair is intersected (the beams of a laser sweeping while it moves);
    circles and segments farther than max_range from every origin are left out first.
    """
    count = origins.shape[0]
    ranges = np.full(count, np.inf)
    if count == 0:
        return ranges
    cos_ray, sin_ray = np.cos(angles), np.sin(angles)
    spread = float(np.max(np.hypot(*(origins - origins[0]).T)))
    reach = max_range + spread
    if circles.shape[0]:
        gaps = distance_to_circles(origins[0], circles)
        near = circles[gaps <= reach]
        if near.shape[0]:
            offset_x = near[None, :, 0] - origins[:, 0:1]
            offset_y = near[None, :, 1] - origins[:, 1:2]
            along = cos_ray[:, None] * offset_x + sin_ray[:, None] * offset_y
            gap = offset_x * offset_x + offset_y * offset_y - near[None, :, 2] ** 2
            ranges = np.minimum(ranges, _nearest_circle_hits(along, gap, max_range))
    if beam_circles is not None and beam_circles.shape[1]:
        offset_x = beam_circles[:, :, 0] - origins[:, 0:1]
        offset_y = beam_circles[:, :, 1] - origins[:, 1:2]
        along = cos_ray[:, None] * offset_x + sin_ray[:, None] * offset_y
        gap = offset_x * offset_x + offset_y * offset_y - beam_circles[:, :, 2] ** 2
        ranges = np.minimum(ranges, _nearest_circle_hits(along, gap, max_range))
    if starts.shape[0]:
        near_edges = distance_to_segments(origins[0], starts, ends) <= reach
        if near_edges.any():
            s0, e0 = starts[near_edges], ends[near_edges]
            edge_x, edge_y = e0[:, 0] - s0[:, 0], e0[:, 1] - s0[:, 1]
            start_x = s0[None, :, 0] - origins[:, 0:1]
            start_y = s0[None, :, 1] - origins[:, 1:2]
            denominator = cos_ray[:, None] * edge_y - sin_ray[:, None] * edge_x
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                t = (start_x * edge_y - start_y * edge_x) / denominator
                s = (start_x * sin_ray[:, None] - start_y * cos_ray[:, None]) / denominator
            t[~((t >= 0.0) & (t <= max_range) & (s >= 0.0) & (s <= 1.0))] = np.inf
            ranges = np.minimum(ranges, t.min(axis=1))
    return ranges
