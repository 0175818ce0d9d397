"""Exact ray casting of a laser fan against circles and line segments.

A fan is `beams` rays from `origin` at world angles angle_min + i * angle_increment. Each function
returns, per beam, the distance to the nearest intersection not farther than max_range, or +inf.
Circles are culled by distance and, when many are near, by angle: a beam outside the tangent cone
of a circle (bearing -+ asin(r / d), as in the paper's (45)(46)) cannot hit it, so only the
(beam, circle) pairs inside each cone are intersected. The result is exact either way, the work
proportional to the pairs.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from pronav_core.types import FloatArray

TWO_PI = 2.0 * math.pi
DENSE_PAIRS = 4096  # fewer (beam, circle) pairs than this are all intersected, without culling


@functools.lru_cache(maxsize=16)
def beam_directions(angle_increment: float, beams: int) -> tuple[FloatArray, FloatArray]:
    """cos and sin of i * angle_increment: each beam's direction in the frame of the first beam."""
    angles = angle_increment * np.arange(beams)
    cos_beam, sin_beam = np.cos(angles), np.sin(angles)
    cos_beam.flags.writeable = sin_beam.flags.writeable = False
    return cos_beam, sin_beam


def _to_fan_frame(vectors: FloatArray, angle_min: float) -> FloatArray:
    """World vectors (n, 2) in the frame whose x axis is the first beam (rotated by angle_min)."""
    cos_min, sin_min = math.cos(angle_min), math.sin(angle_min)
    result: FloatArray = np.column_stack((
        cos_min * vectors[:, 0] + sin_min * vectors[:, 1],
        -sin_min * vectors[:, 0] + cos_min * vectors[:, 1],
    ))
    return result


def cast_circles(
    origin: FloatArray, angle_min: float, angle_increment: float, beams: int,
    circles: FloatArray, max_range: float,
) -> FloatArray:
    """Range along each beam to the nearest of the circles (n, 3: x, y, r); +inf if none.

    A beam that starts inside a circle returns 0.
    """
    ranges = np.full(beams, np.inf)
    if circles.shape[0] == 0:
        return ranges
    offsets = circles[:, :2] - origin
    distances = np.hypot(offsets[:, 0], offsets[:, 1])
    near = distances - circles[:, 2] <= max_range
    if not near.any():
        return ranges
    offsets = _to_fan_frame(offsets[near], angle_min)
    distances, radii = distances[near], circles[near, 2]
    count = radii.size
    cos_beam, sin_beam = beam_directions(angle_increment, beams)
    if beams * count <= DENSE_PAIRS:
        along = np.outer(cos_beam, offsets[:, 0]) + np.outer(sin_beam, offsets[:, 1])
        return _nearest_circle_hits(along, distances * distances - radii * radii, max_range)
    inside = distances <= radii
    half_width = np.arcsin(np.minimum(radii / np.maximum(distances, 1e-300), 1.0))
    bearing = np.mod(np.arctan2(offsets[:, 1], offsets[:, 0]), TWO_PI)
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
    along = (cos_beam[beam_of_pair] * offsets[circle_of_pair, 0]
             + sin_beam[beam_of_pair] * offsets[circle_of_pair, 1])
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
    origin: FloatArray, angle_min: float, angle_increment: float, beams: int,
    starts: FloatArray, ends: FloatArray, max_range: float,
) -> FloatArray:
    """Range along each beam to the nearest segment starts[i] -> ends[i] (m, 2); +inf if none."""
    ranges = np.full(beams, np.inf)
    if starts.shape[0] == 0:
        return ranges
    edges = ends - starts
    relative = starts - origin
    along = np.clip(
        -np.einsum("ij,ij->i", relative, edges) / np.einsum("ij,ij->i", edges, edges), 0.0, 1.0
    )
    closest = relative + along[:, None] * edges
    near = np.hypot(closest[:, 0], closest[:, 1]) <= max_range
    if not near.any():
        return ranges
    relative = _to_fan_frame(relative[near], angle_min)
    edges = _to_fan_frame(edges[near], angle_min)
    cos_beam, sin_beam = beam_directions(angle_increment, beams)
    dx, dy = cos_beam[:, None], sin_beam[:, None]
    # origin + t d = start + s e  =>  t = (p x e) / (d x e), s = (p x d) / (d x e), p = start - o
    denominator = dx * edges[:, 1] - dy * edges[:, 0]
    p_cross_e = relative[:, 0] * edges[:, 1] - relative[:, 1] * edges[:, 0]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = p_cross_e / denominator
        s = (relative[:, 0] * dy - relative[:, 1] * dx) / denominator
    valid = (denominator != 0.0) & (t >= 0.0) & (s >= 0.0) & (s <= 1.0) & (t <= max_range)
    result: FloatArray = np.where(valid, t, np.inf).min(axis=1)
    return result
