"""A scan to round objects for tracking: segments of returns, each one's circle and whether it
may be an object at all.

Segments. The valid returns in beam order are cut where two consecutive returns are farther apart
than `segment_gap` or a beam without a return lies between them (a full-circle scan is cut
cyclically, so an object across the seam stays whole). Unlike `scan_processing`, which cuts walls
into short pieces for the avoidance, a segment here is never cut by length: a 1 m cylinder is one
segment, a wall is one long segment.

Open ends. A segment is open at an end when the beam beyond that end may hide more of it: that
beam lies outside the fan, says nothing (NaN, or a finite value outside the valid range), or
returns closer than the end by more than `occlusion_margin` (an occluder in front), or it has no
return while the end lies within `range_margin` of range_max (the object may go on beyond the
range). An open segment is a partial view: a piece of wall seen between two pillars, a cylinder
half behind another or cut by the edge of the fan. Its centre would slide as the view changes, so
it is never a measurement.

Circle of a segment. The centroid of the visible arc lies in front of the true centre; a circle
fit does not have that bias. The algebraic (Kasa) fit of the returns, centred on their centroid
(u_i, v_i, z_i = u_i^2 + v_i^2), minimizes sum (z_i - 2 a u_i - 2 b v_i - c)^2, whose normal
equations are

    [S_uu S_uv] [a]   1 [S_uz]
    [S_uv S_vv] [b] = - [S_vz],   c = S_z / n,   r^2 = a^2 + b^2 + c,                  (K)
                      2

with S the sums over the segment: the centre is the centroid plus (a, b). Its roughness is the
RMS of the algebraic residuals e_i = z_i - 2 a u_i - 2 b v_i - c divided by 2 r (for small
residuals, e_i / (2 r) is the distance of return i from the circle). As the residuals of a least
squares solution are orthogonal to u, v and 1, sum e_i^2 = S_zz - c S_z - 2 (a S_uz + b S_vz):
the same sums give it, without a second pass over the returns.

Candidates. A segment may be an object when it has at least `min_points` returns, a bounding-box
diagonal of at most `max_object_size`, no open end, and looks round: with `fit_min_points`
returns or more, its fit must give a radius within [min_radius, max_radius], a centre behind the
arc (farther from the laser than the centroid) and a roughness within `fit_tolerance`; shorter
segments (small or far objects) take the enclosing circle of their bounding box. Walls, boxes and
objects merged with a neighbour are therefore not candidates: they are static by nature for the
tracker, and their pieces never make tracks that slide along them.

Partial views. An open segment that would otherwise be a candidate and has a circle fit is a
partial view: its fit still places the centre well when it finds the object's radius (which the
tracker checks against the track's own), so the tracker may use it to follow a known object
that is partly hidden, never to start one.

Vectorized over returns and segments: no Python loop.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from pronav_core.types import BoolArray, FloatArray, Scan

IntArray = NDArray[np.intp]
TWO_PI = 2.0 * math.pi


class ObjectGeometry(Protocol):
    """The configuration values the segmentation reads (TrackerConfig has them)."""

    @property
    def segment_gap(self) -> float: ...

    @property
    def min_points(self) -> int: ...

    @property
    def max_object_size(self) -> float: ...

    @property
    def min_radius(self) -> float: ...

    @property
    def max_radius(self) -> float: ...

    @property
    def fit_min_points(self) -> int: ...

    @property
    def fit_tolerance(self) -> float: ...

    @property
    def occlusion_margin(self) -> float: ...

    @property
    def range_margin(self) -> float: ...


@dataclass(frozen=True)
class ScanSegments:
    """The segments of one scan and their circles, in the laser frame (x along angle 0).

    Per valid return (k, in beam order from the first return of a segment): points (2, k) its
    position (rows x and y) and beam its beam index. Per segment (m): starts (index of its
    first return), counts, extents (bounding-box diagonal, m), open_ends, centres (m, 2) and
    radii of its circle (the fit's where fitted, else the bounding box's), fitted, roughness
    (NaN where no fit exists), candidate (may be an object: module doc), partial (a partial
    view: module doc).
    """

    points: FloatArray
    beam: IntArray
    starts: IntArray
    counts: IntArray
    extents: FloatArray
    open_ends: BoolArray
    centres: FloatArray
    radii: FloatArray
    fitted: BoolArray
    roughness: FloatArray
    candidate: BoolArray
    partial: BoolArray

    @classmethod
    def empty(cls) -> ScanSegments:
        """No return, no segment."""
        index = np.empty(0, dtype=np.intp)
        flags = np.empty(0, dtype=bool)
        values = np.empty(0)
        return cls(
            np.empty((2, 0)), index, index, index, values, flags, np.empty((0, 2)), values, flags,
            values, flags, flags,
        )  # fmt: skip

    @property
    def x(self) -> FloatArray:
        """The returns' x (k,), laser frame."""
        row: FloatArray = self.points[0]
        return row

    @property
    def y(self) -> FloatArray:
        """The returns' y (k,), laser frame."""
        row: FloatArray = self.points[1]
        return row

    def per_return(self, flags: BoolArray) -> BoolArray:
        """Per-segment flags (m,) spread over the segments' returns (k,)."""
        spread: BoolArray = np.repeat(flags, self.counts)
        return spread


def full_circle(scan: Scan) -> bool:
    """Whether the fan closes on itself: the beam after the last one is the first."""
    increment = abs(scan.angle_increment)
    return increment * scan.ranges.size >= TWO_PI - 0.5 * increment


@functools.lru_cache(maxsize=8)
def beam_directions(
    angle_min: float, angle_increment: float, beams: int
) -> tuple[FloatArray, FloatArray]:
    """cos and sin of every beam's angle in the laser frame (read-only, kept per geometry)."""
    angles = angle_min + angle_increment * np.arange(beams, dtype=np.float64)
    cos_beam, sin_beam = np.cos(angles), np.sin(angles)
    cos_beam.flags.writeable = sin_beam.flags.writeable = False
    return cos_beam, sin_beam


def returns(scan: Scan) -> BoolArray:
    """Mask of the beams that show an object: scan_processing.valid_beams' rule (REP-117,
    range_min <= r <= range_max, or -inf), in three comparisons for a finite range_max."""
    ranges = scan.ranges
    shown: BoolArray = ((ranges >= scan.range_min) & (ranges <= scan.range_max)) | (
        ranges == -np.inf
    )
    return shown


def segment_starts(
    points: FloatArray, beam: IntArray, gap: float, circle: int
) -> tuple[IntArray, int]:
    """Indices of the returns (points (2, k) in beam order) that start a segment, and a shift.

    A segment starts where the previous return is farther than `gap` or not on the previous
    beam. On a full circle of `circle` beams (0: the fan is not one) the first return may
    continue the last one's segment: the shift (> 0) is then the index of the first true start,
    and the returns must be rolled by it (the starts are given after the roll).
    """
    steps = points[:, 1:] - points[:, :-1]
    steps *= steps
    inner = (steps[0] + steps[1] > gap * gap) | (beam[1:] - beam[:-1] != 1)
    breaks = inner.nonzero()[0]
    starts = np.empty(breaks.size + 1, dtype=np.intp)
    starts[0] = 0
    np.add(breaks, 1, out=starts[1:])
    if circle and breaks.size and beam[0] == 0 and beam[-1] == circle - 1:
        seam_x, seam_y = points[:, 0] - points[:, -1]
        if seam_x * seam_x + seam_y * seam_y <= gap * gap:
            shift = int(starts[1])
            starts[1:-1] = starts[2:] - shift
            return starts[:-1], shift
    return starts, 0


def _open_ends(
    scan: Scan, valid: BoolArray, ranges: FloatArray, beam: IntArray, ends: IntArray,
    config: ObjectGeometry,
) -> BoolArray:  # fmt: skip
    """Per segment, whether the beam just beyond either end may hide more of it (module doc).

    ends (2 m): the first returns of the m segments, then their last returns. An end is closed
    when the beam beyond it is in the fan and either returns no closer than the end (less
    occlusion_margin) or has no return while the end is not at the edge of the range.
    """
    beams = scan.ranges.size
    half = ends.size // 2
    outward = beam[ends]
    outward[:half] -= 1
    outward[half:] += 1
    end_ranges = ranges[ends]
    inside = None
    if full_circle(scan):
        outward %= beams
    else:
        inside = (outward >= 0) & (outward < beams)
        np.maximum(outward, 0, out=outward)
        np.minimum(outward, beams - 1, out=outward)
    beyond = scan.ranges[outward]
    closed = valid[outward] & (
        np.maximum(beyond, scan.range_min) >= end_ranges - config.occlusion_margin
    )
    closed |= (beyond == np.inf) & (end_ranges <= scan.range_max - config.range_margin)
    if inside is not None:
        closed &= inside
    result: BoolArray = ~(closed[:half] & closed[half:])
    return result


def scan_segments(scan: Scan, config: ObjectGeometry) -> ScanSegments:
    """Cut a scan into segments, fit each one's circle and say which may be objects (module doc).

    The ranges are REP-117 (-inf, too close, read as range_min, as scan_processing does); the
    returns, centres and radii come out in the laser frame.
    """
    valid = returns(scan)
    beam = valid.nonzero()[0]
    count = beam.size
    if count == 0:
        return ScanSegments.empty()
    ranges = np.maximum(scan.ranges[beam], scan.range_min)  # -inf -> range_min
    cos_beam, sin_beam = beam_directions(scan.angle_min, scan.angle_increment, scan.ranges.size)
    points = np.empty((2, count))
    np.multiply(ranges, cos_beam[beam], out=points[0])
    np.multiply(ranges, sin_beam[beam], out=points[1])
    circle = scan.ranges.size if full_circle(scan) else 0
    starts, shift = segment_starts(points, beam, config.segment_gap, circle)
    if shift:
        points = np.roll(points, -shift, axis=1)
        beam, ranges = np.roll(beam, -shift), np.roll(ranges, -shift)
    ends = np.empty(2 * starts.size, dtype=np.intp)
    half = starts.size
    ends[:half] = starts
    ends[half:-1] = starts[1:] - 1
    ends[-1] = count - 1
    counts = ends[half:] - starts + 1
    low = np.minimum.reduceat(points, starts, axis=1)
    high = np.maximum.reduceat(points, starts, axis=1)
    size = high - low
    size *= size
    extents = np.sqrt(size[0] + size[1])
    open_ends = _open_ends(scan, valid, ranges, beam, ends, config)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        centres, radii, roughness, fitted = _circles(points, starts, counts, config)
        boxes = ~fitted
        if boxes.any():
            low += high
            low *= 0.5
            np.copyto(centres, low, where=boxes)
            np.copyto(radii, 0.5 * extents, where=boxes)
        np.maximum(radii, config.min_radius, out=radii)
        np.minimum(radii, config.max_radius, out=radii)
        round_enough = fitted & (roughness <= config.fit_tolerance)
        usable = (counts >= config.min_points) & (extents <= config.max_object_size)
        candidate = usable & ~open_ends & ((counts < config.fit_min_points) | round_enough)
        partial = usable & open_ends & round_enough
    return ScanSegments(
        points, beam, starts, counts, extents, open_ends, centres.T, radii, fitted,
        roughness, candidate, partial,
    )  # fmt: skip


def _circles(
    points: FloatArray, starts: IntArray, counts: IntArray, config: ObjectGeometry
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
    """Circle (K) per segment of the returns (2, k): centres (2, m), radii, roughness, and
    whether the fit holds (fit_min_points, a radius in [min_radius, max_radius], the centre
    behind the arc).

    Degenerate segments (one return, collinear returns) give non-finite values; the caller
    ignores floating-point warnings.
    """
    means = np.add.reduceat(points, starts, axis=1) / counts
    u, v = points - np.repeat(means, counts, axis=1)
    products = np.empty((6, points.shape[1]))
    uu, uv, vv, uz, vz, zz = products
    np.multiply(u, u, out=uu)
    np.multiply(u, v, out=uv)
    np.multiply(v, v, out=vv)
    z = uu + vv
    np.multiply(u, z, out=uz)
    np.multiply(v, z, out=vz)
    np.multiply(z, z, out=zz)
    suu, suv, svv, suz, svz, szz = np.add.reduceat(products, starts, axis=1)
    sz = suu + svv
    det = 2.0 * (suu * svv - suv * suv)
    a = (svv * suz - suv * svz) / det
    b = (suu * svz - suv * suz) / det
    c = sz / counts
    offset = a * a + b * b
    radii = np.sqrt(offset + c)
    residual = szz - c * sz - 2.0 * (a * suz + b * svz)
    roughness = np.sqrt(np.maximum(residual, 0.0) / counts) / (2.0 * radii)
    # |centroid + (a, b)| > |centroid|: the centre lies behind the arc, seen from the laser
    behind = 2.0 * (means[0] * a + means[1] * b) + offset > 0.0
    fitted = (
        (counts >= config.fit_min_points)
        & (radii >= config.min_radius)
        & (radii <= config.max_radius)
        & behind
    )
    centres = np.empty((2, starts.size))
    np.add(means[0], a, out=centres[0])
    np.add(means[1], b, out=centres[1])
    return centres, radii, roughness, fitted
