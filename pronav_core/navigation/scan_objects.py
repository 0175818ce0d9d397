"""A scan to round objects for tracking: segments of returns, each one's circle and whether it
may be an object at all.

Segments. The valid returns in beam order are cut where two consecutive returns are farther apart
than `segment_gap` or a beam without a return lies between them (a full-circle scan is cut
cyclically, so an object across the seam stays whole). Unlike `scan_processing`, which cuts walls
into short pieces for the avoidance, a segment here is never cut by length: a 1 m cylinder is one
segment, a wall is one long segment.

Open ends (`_closed`). A segment is open at an end when the beam beyond that end may hide more
of it. That beam lies outside the fan, or says nothing (NaN, or a finite value outside the valid
range). Or it returns closer than the end by more than `occlusion_margin` (an occluder in
front). Or it has no return while the end lies within `range_margin` of range_max (the object
may go on beyond the range). An open segment is a partial view: a piece of wall seen between two
pillars, a cylinder half behind another or cut by the edge of the fan. Its centre would slide as
the view changes, so it is never a measurement.

Circle of a segment (`_kasa_fit`). The centroid of the visible arc lies in front of the true
centre; a circle fit does not have that bias. The algebraic (Kasa) fit of the returns, centred
on their centroid (u_i, v_i, z_i = u_i^2 + v_i^2), minimizes sum (z_i - 2 a u_i - 2 b v_i - c)^2,
whose normal equations are

    [S_uu S_uv] [a]   1 [S_uz]
    [S_uv S_vv] [b] = - [S_vz],   c = S_z / n,   r^2 = a^2 + b^2 + c,                  (K)
                      2

with S the sums over the segment: the centre is the centroid plus (a, b). Its roughness is the
RMS of the algebraic residuals e_i = z_i - 2 a u_i - 2 b v_i - c divided by 2 r. For small
residuals, e_i / (2 r) is the distance of return i from the circle. The residuals of a least
squares solution are orthogonal to u, v and 1, so sum e_i^2 = S_zz - c S_z - 2 (a S_uz + b S_vz).
The same sums give it, without a second pass over the returns.

Candidates. A segment may be an object when it has at least `min_points` returns, a bounding-box
diagonal of at most `max_object_size`, no open end, and looks round. With `fit_min_points`
returns or more, its fit must give a radius within [min_radius, max_radius], a centre behind the
arc (farther from the laser than the centroid) and a roughness within `fit_tolerance`. Shorter
segments (small or far objects) take the enclosing circle of their bounding box. Walls, boxes and
objects merged with a neighbour are therefore not candidates: they are static by nature for the
tracker, and their pieces never make tracks that slide along them.

Partial views. An open segment that would otherwise be a candidate and has a circle fit is a
partial view. Its fit still places the centre well when it finds the object's radius, which the
tracker checks against the track's own. So the tracker may use it to follow a known object
that is partly hidden, never to start one.

Compiled (`pronav_core.compiled`): passes along the returns and the segments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from pronav_core.compiled import kernel, kernel_step, read_only, record
from pronav_core.navigation.scan_processing import beam_directions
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
    first return), counts, extents (bounding-box diagonal, m) and open_ends. Then centres
    (m, 2) and radii of its circle (the fit's where fitted, else the bounding box's), fitted,
    and roughness (NaN where no fit exists). Last, candidate (may be an object) and partial
    (a partial view), as the module doc tells.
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


def full_circle(scan: Scan) -> bool:
    """Whether the fan closes on itself: the beam after the last one is the first."""
    increment = abs(scan.angle_increment)
    return increment * scan.ranges.size >= TWO_PI - 0.5 * increment


def scan_segments(scan: Scan, config: ObjectGeometry) -> ScanSegments:
    """Cut a scan into segments, fit each one's circle and say which may be objects (module doc).

    The ranges are REP-117 (-inf, too close, read as range_min, as scan_processing does); the
    returns, centres and radii come out in the laser frame.
    """
    return segments_of(scan, segment_limits(config))


def segment_limits(config: ObjectGeometry) -> np.ndarray:
    """The one _SEGMENT_LIMITS record of `config`, for `segments_of`."""
    return record(
        _SEGMENT_LIMITS,
        segment_gap=config.segment_gap,
        occlusion_margin=config.occlusion_margin,
        range_margin=config.range_margin,
        min_points=config.min_points,
        max_object_size=config.max_object_size,
        min_radius=config.min_radius,
        max_radius=config.max_radius,
        fit_min_points=config.fit_min_points,
        fit_tolerance=config.fit_tolerance,
    )


def segments_of(scan: Scan, limits: np.ndarray) -> ScanSegments:
    """scan_segments for the `limits` of a configuration (`segment_limits`)."""
    ranges = np.require(scan.ranges, np.float64)
    cos_beam, sin_beam = beam_directions(scan.angle_min, scan.angle_increment, ranges.size)
    view = record(
        _SCAN_RANGE,
        range_min=scan.range_min,
        range_max=scan.range_max,
        full_circle=full_circle(scan),
    )
    return ScanSegments(*_segments(ranges, cos_beam, sin_beam, view, limits))


_FLOATS = read_only("float64")

_SCAN_RANGE = np.dtype(
    [("range_min", np.float64), ("range_max", np.float64), ("full_circle", np.bool_)]
)
"""The scan's range limits, and whether its fan is a full circle."""

_SEGMENT_LIMITS = np.dtype(
    [
        ("segment_gap", np.float64),
        ("occlusion_margin", np.float64),
        ("range_margin", np.float64),
        ("min_points", np.int64),
        ("max_object_size", np.float64),
        ("min_radius", np.float64),
        ("max_radius", np.float64),
        ("fit_min_points", np.int64),
        ("fit_tolerance", np.float64),
    ]
)
"""The ObjectGeometry values, as the kernels take them."""

_SEGMENTS = {"Range": _SCAN_RANGE, "Limits": _SEGMENT_LIMITS}


@kernel_step("(float64, float64, float64)")
def _is_valid(r: float, range_min: float, range_max: float) -> bool:
    """Whether a beam's range is a return: within the range limits, or -inf (too close)."""
    return (r >= range_min and r <= range_max) or r == -np.inf


@kernel_step(f"({_FLOATS}, {_FLOATS}, {_FLOATS}, float64, float64)")
def _valid_returns(
    scan_ranges: FloatArray,
    cos_beam: FloatArray,
    sin_beam: FloatArray,
    range_min: float,
    range_max: float,
) -> tuple[IntArray, FloatArray, FloatArray, FloatArray]:
    """The beams of the valid returns, their ranges (-inf read as range_min) and their points'
    x and y (compiled)."""
    beams = scan_ranges.size
    valid = np.empty(beams, dtype=np.bool_)
    for i in range(beams):
        valid[i] = _is_valid(scan_ranges[i], range_min, range_max)
    found = np.flatnonzero(valid)
    count = found.size
    along = np.empty(count)
    x, y = np.empty(count), np.empty(count)
    for i in range(count):
        along[i] = max(scan_ranges[found[i]], range_min)
        x[i], y[i] = along[i] * cos_beam[found[i]], along[i] * sin_beam[found[i]]
    return found, along, x, y


@kernel_step("(int64[:], float64[:], float64[:], float64)")
def _breaks(found: IntArray, x: FloatArray, y: FloatArray, gap: float) -> BoolArray:
    """Where a segment starts: the previous return is farther than `gap` or not on the beam
    before (compiled; the first return is left to the caller)."""
    count = found.size
    breaks = np.zeros(count, dtype=np.bool_)
    for i in range(1, count):
        step_x, step_y = x[i] - x[i - 1], y[i] - y[i - 1]
        breaks[i] = step_x * step_x + step_y * step_y > gap * gap or found[i] - found[i - 1] != 1
    return breaks


@kernel_step(f"({_FLOATS}, {_FLOATS}, {_FLOATS}, Range, Limits)", **_SEGMENTS)
def _returns(
    scan_ranges: FloatArray,
    cos_beam: FloatArray,
    sin_beam: FloatArray,
    view: np.ndarray,
    limits: np.ndarray,
) -> tuple[FloatArray, IntArray, FloatArray, IntArray]:
    """The valid returns in segment order: points (2, k), beams and ranges; and the segments'
    starts (compiled: a full circle is rolled so that its seam joins its segment)."""
    scan, limit = view[0], limits[0]
    found, along, x, y = _valid_returns(
        scan_ranges, cos_beam, sin_beam, scan.range_min, scan.range_max
    )
    count = found.size
    breaks = _breaks(found, x, y, limit.segment_gap)
    shift = 0  # on a full circle, the first return may continue the last one's segment
    beams = scan_ranges.size
    if scan.full_circle and count > 1 and found[0] == 0 and found[-1] == beams - 1:
        seam_x, seam_y = x[0] - x[-1], y[0] - y[-1]
        if (
            breaks.any()
            and seam_x * seam_x + seam_y * seam_y <= limit.segment_gap * limit.segment_gap
        ):
            shift = np.flatnonzero(breaks)[0]  # the first true start comes first
    points = np.empty((2, count))
    beam = np.empty(count, dtype=np.intp)
    ranges = np.empty(count)
    is_start = np.empty(count, dtype=np.bool_)
    for j in range(count):
        i = (j + shift) % count
        beam[j], ranges[j], points[0, j], points[1, j] = found[i], along[i], x[i], y[i]
        is_start[j] = j == 0 or breaks[i]
    return points, beam, ranges, np.flatnonzero(is_start)


@kernel_step("(float64[:, :], intp, intp)")
def _box(
    points: FloatArray, first: int, end: int
) -> tuple[float, float, float, float, float, float]:
    """The bounding box (low x, high x, low y, high y) of the returns first to end - 1 (points
    (2, k)) and the sums of their x and y (compiled)."""
    low_x = high_x = points[0, first]
    low_y = high_y = points[1, first]
    sum_x = sum_y = 0.0
    for k in range(first, end):
        px, py = points[0, k], points[1, k]
        low_x, high_x = min(low_x, px), max(high_x, px)
        low_y, high_y = min(low_y, py), max(high_y, py)
        sum_x += px
        sum_y += py
    return low_x, high_x, low_y, high_y, sum_x, sum_y


@kernel_step(f"({_FLOATS}, intp[:], float64[:], intp, intp, Range, Limits)", **_SEGMENTS)
def _closed(
    scan_ranges: FloatArray,
    beam: IntArray,
    ranges: FloatArray,
    first: int,
    end: int,
    view: np.ndarray,
    limits: np.ndarray,
) -> bool:
    """Whether both ends of the segment of returns first to end - 1 are closed (module doc).

    An end is closed when the beam beyond it is in the fan and returns no closer than the end
    (less occlusion_margin), or nothing while the end is not at the edge of the range
    (compiled).
    """
    scan, limit = view[0], limits[0]
    beams = scan_ranges.size
    closed = True
    for k, outward in ((first, beam[first] - 1), (end - 1, beam[end - 1] + 1)):
        if scan.full_circle:
            outward %= beams
        elif outward < 0 or outward >= beams:
            closed = False
            continue
        beyond = scan_ranges[outward]
        valid = _is_valid(beyond, scan.range_min, scan.range_max)
        closed = closed and (
            (valid and max(beyond, scan.range_min) >= ranges[k] - limit.occlusion_margin)
            or (beyond == np.inf and ranges[k] <= scan.range_max - limit.range_margin)
        )
    return closed


@kernel_step("(float64[:, :], intp, intp, float64, float64)")
def _kasa_fit(
    points: FloatArray, first: int, end: int, mean_x: float, mean_y: float
) -> tuple[float, float, float, float, bool]:
    """The circle fit (K) of the returns first to end - 1 about their centroid (mean_x, mean_y).

    Returns the centre's offset (a, b) from the centroid, the radius, the roughness and whether
    the centre lies behind the arc, seen from the laser. Without a circle (one return, or
    collinear returns) the radius and roughness are NaN (compiled).
    """
    n = end - first
    suu = suv = svv = suz = svz = szz = 0.0
    for k in range(first, end):
        u, v = points[0, k] - mean_x, points[1, k] - mean_y
        z = u * u + v * v
        suu += u * u
        suv += u * v
        svv += v * v
        suz += u * z
        svz += v * z
        szz += z * z
    sz = suu + svv
    det = 2.0 * (suu * svv - suv * suv)
    radius = rough = math.nan
    a = b = 0.0
    behind = False
    if det != 0.0:
        a = (svv * suz - suv * svz) / det
        b = (suu * svz - suv * suz) / det
        c = sz / n
        offset = a * a + b * b
        radius = math.sqrt(offset + c)
        residual = szz - c * sz - 2.0 * (a * suz + b * svz)
        if radius > 0.0:
            rough = math.sqrt(max(residual, 0.0) / n) / (2.0 * radius)
        # |centroid + (a, b)| > |centroid|: the centre lies behind the arc, seen from the laser
        behind = 2.0 * (mean_x * a + mean_y * b) + offset > 0.0
    return a, b, radius, rough, behind


@kernel_step(
    f"({_FLOATS}, float64[:, :], intp[:], float64[:], intp[:], Range, Limits)", **_SEGMENTS
)
def _segment_circles(
    scan_ranges: FloatArray,
    points: FloatArray,
    beam: IntArray,
    ranges: FloatArray,
    starts: IntArray,
    view: np.ndarray,
    limits: np.ndarray,
) -> tuple[
    IntArray, FloatArray, BoolArray, FloatArray, FloatArray, BoolArray, FloatArray, BoolArray,
    BoolArray,
]:  # fmt: skip
    """Per segment its ScanSegments fields from counts to partial: its box, its open ends and
    its circle (K), and whether it may be an object (compiled)."""
    limit = limits[0]
    segments, count = starts.size, points.shape[1]
    counts = np.empty(segments, dtype=np.intp)
    extents, radii, roughness = np.empty(segments), np.empty(segments), np.empty(segments)
    centres = np.empty((segments, 2))
    open_ends, fitted = np.empty(segments, dtype=np.bool_), np.empty(segments, dtype=np.bool_)
    candidate, partial = np.empty(segments, dtype=np.bool_), np.empty(segments, dtype=np.bool_)
    for s in range(segments):
        first = starts[s]
        end = starts[s + 1] if s + 1 < segments else count
        n = end - first
        counts[s] = n
        low_x, high_x, low_y, high_y, sum_x, sum_y = _box(points, first, end)
        extents[s] = math.sqrt((high_x - low_x) ** 2 + (high_y - low_y) ** 2)
        closed = _closed(scan_ranges, beam, ranges, first, end, view, limits)
        open_ends[s] = not closed
        mean_x, mean_y = sum_x / n, sum_y / n
        a, b, radius, rough, behind = _kasa_fit(points, first, end, mean_x, mean_y)
        fit = n >= limit.fit_min_points and limit.min_radius <= radius <= limit.max_radius
        fit = fit and behind
        if fit:
            centres[s, 0], centres[s, 1] = mean_x + a, mean_y + b
        else:  # the enclosing circle of the bounding box
            centres[s, 0], centres[s, 1] = 0.5 * (low_x + high_x), 0.5 * (low_y + high_y)
            radius = 0.5 * extents[s]
        radii[s] = min(max(radius, limit.min_radius), limit.max_radius)
        fitted[s] = fit
        roughness[s] = rough
        round_enough = fit and rough <= limit.fit_tolerance
        usable = n >= limit.min_points and extents[s] <= limit.max_object_size
        candidate[s] = usable and closed and (n < limit.fit_min_points or round_enough)
        partial[s] = usable and not closed and round_enough
    return (
        counts, extents, open_ends, centres, radii, fitted, roughness, candidate, partial,
    )  # fmt: skip


@kernel(f"({_FLOATS}, {_FLOATS}, {_FLOATS}, Range, Limits)", **_SEGMENTS)
def _segments(
    scan_ranges: FloatArray,
    cos_beam: FloatArray,
    sin_beam: FloatArray,
    view: np.ndarray,
    limits: np.ndarray,
) -> tuple[
    FloatArray, IntArray, IntArray, IntArray, FloatArray, BoolArray, FloatArray, FloatArray,
    BoolArray, FloatArray, BoolArray, BoolArray,
]:  # fmt: skip
    """The fields of ScanSegments, in their order: the returns, then the segments (compiled)."""
    points, beam, along, starts = _returns(scan_ranges, cos_beam, sin_beam, view, limits)
    counts, extents, open_ends, centres, radii, fitted, roughness, candidate, partial = (
        _segment_circles(scan_ranges, points, beam, along, starts, view, limits)
    )
    return (
        points, beam, starts, counts, extents, open_ends, centres, radii, fitted, roughness,
        candidate, partial,
    )  # fmt: skip
