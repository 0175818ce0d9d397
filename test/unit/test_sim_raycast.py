"""Laser ray casting: known answers, and properties against a brute-force reference."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_node.geometry import PolygonSet, distance_to_circles, distance_to_segments
from sim_node.raycast import cast_circles, cast_segments

ORIGIN = np.zeros(2)
SQUARE = np.array([[4.0, -2.0], [7.0, -2.0], [7.0, 2.0], [4.0, 2.0]])


def square_edges() -> tuple[np.ndarray, np.ndarray]:
    polygons = PolygonSet([SQUARE])
    return polygons.starts, polygons.ends


def brute_force_circles(origin, angles, circles):
    """Every beam against every circle, no culling: the reference."""
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    rel = circles[:, :2] - origin
    along = d @ rel.T
    gap = np.sum(rel**2, axis=1) - circles[:, 2] ** 2
    disc = along**2 - gap
    root = np.sqrt(np.maximum(disc, 0.0))
    hit = (disc >= 0) & (along + root >= 0)
    return np.where(hit, np.maximum(along - root, 0.0), np.inf).min(axis=1)


def test_beam_straight_at_a_circle_returns_the_distance_to_its_near_side():
    circles = np.array([[5.0, 0.0, 1.0]])
    ranges = cast_circles(ORIGIN, -0.1, 0.1, 3, circles, 10.0)
    angle = 0.1
    expected_side = 5.0 * math.cos(angle) - math.sqrt(1.0 - 25.0 * math.sin(angle) ** 2)
    np.testing.assert_allclose(ranges, [expected_side, 4.0, expected_side], rtol=1e-12)


def test_beam_outside_the_tangent_cone_misses():
    circles = np.array([[5.0, 0.0, 1.0]])
    tangent = math.asin(1.0 / 5.0)
    ranges = cast_circles(ORIGIN, tangent + 1e-6, 0.1, 5, circles, 10.0)
    assert np.all(np.isinf(ranges))


def test_circle_beyond_range_max_gives_no_return():
    circles = np.array([[20.0, 0.0, 1.0]])
    assert np.isinf(cast_circles(ORIGIN, -0.01, 0.01, 3, circles, 10.0)).all()
    np.testing.assert_allclose(cast_circles(ORIGIN, -0.01, 0.01, 3, circles, 30.0)[1], 19.0)


def test_circle_behind_a_full_circle_fan_is_seen_across_the_wrap():
    beams = 360
    increment = 2.0 * math.pi / beams
    circles = np.array([[-5.0, 0.0, 1.0]])
    ranges = cast_circles(ORIGIN, -math.pi, increment, beams, circles, 10.0)
    np.testing.assert_allclose(ranges[0], 4.0)
    assert np.isfinite(ranges[-1]) and np.isfinite(ranges[1])
    assert np.isinf(ranges[beams // 2])


def test_origin_inside_a_circle_gives_zero_range_on_every_beam():
    circles = np.array([[0.5, 0.0, 1.0]])
    np.testing.assert_array_equal(cast_circles(ORIGIN, -math.pi, 0.5, 12, circles, 10.0), 0.0)


def test_nearest_of_two_circles_on_one_beam_wins():
    circles = np.array([[8.0, 0.0, 1.0], [3.0, 0.0, 0.5]])
    assert cast_circles(ORIGIN, 0.0, 0.1, 1, circles, 10.0)[0] == 2.5


def test_square_face_and_corner_ranges():
    starts, ends = square_edges()
    corner = math.atan2(2.0, 4.0)
    ranges = cast_segments(ORIGIN, 0.0, corner, 2, starts, ends, 10.0)
    np.testing.assert_allclose(ranges, [4.0, math.hypot(4.0, 2.0)], rtol=1e-12)
    assert np.isinf(cast_segments(ORIGIN, corner + 1e-6, 0.1, 3, starts, ends, 10.0)).all()


def test_segment_beyond_range_max_gives_no_return():
    starts, ends = square_edges()
    assert np.isinf(cast_segments(ORIGIN, 0.0, 0.1, 1, starts, ends, 3.9)).all()


coordinate = st.floats(-10.0, 10.0)
circle_strategy = st.tuples(coordinate, coordinate, st.floats(0.05, 3.0))


@settings(max_examples=150, deadline=None)
@given(
    circles=st.lists(circle_strategy, min_size=1, max_size=12),
    origin=st.tuples(coordinate, coordinate),
    angle_min=st.floats(-math.pi, math.pi),
    beams=st.integers(1, 400),
    max_range=st.floats(0.5, 30.0),
)
def test_culled_cast_equals_every_beam_against_every_circle(
    circles, origin, angle_min, beams, max_range
):
    circles = np.array(circles)
    origin = np.array(origin)
    increment = 2.0 * math.pi / beams
    ranges = cast_circles(origin, angle_min, increment, beams, circles, max_range)
    angles = angle_min + increment * np.arange(beams)
    # grazing beams may round either way: bracket the answer by circles 1e-9 m smaller and larger
    grown, shrunk = circles.copy(), circles.copy()
    grown[:, 2] += 1e-9
    shrunk[:, 2] -= 1e-9
    nearest_possible = brute_force_circles(origin, angles, grown)
    farthest_possible = brute_force_circles(origin, angles, shrunk)
    nearest_possible[nearest_possible > max_range + 1e-9] = np.inf
    farthest_possible[farthest_possible > max_range - 1e-9] = np.inf
    assert (np.isfinite(ranges) | np.isinf(farthest_possible)).all(), "a hit was missed"
    assert (np.isinf(ranges) | np.isfinite(nearest_possible)).all(), "a hit was invented"
    both = np.isfinite(ranges) & np.isfinite(farthest_possible)
    assert (ranges[both] <= farthest_possible[both] + 1e-9).all()
    hits = np.isfinite(ranges)
    assert (ranges[hits] >= nearest_possible[hits] - 1e-9).all()


def points_before_hits(origin, angle_min, increment, ranges, max_range, samples=200):
    """Points along each beam from the origin up to (not including) its range, (beams, samples, 2),
    and the end point of each beam."""
    reach = np.where(np.isfinite(ranges), ranges, max_range)
    angles = angle_min + increment * np.arange(ranges.size)
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    fractions = np.linspace(0.0, 1.0, samples, endpoint=False)
    points = origin + (reach[:, None, None] * fractions[None, :, None]) * directions[:, None, :]
    return points, origin + reach[:, None] * directions


def gap_to_circles(points, circles):
    """Distance from each point (..., 2) to the nearest circle boundary (negative inside)."""
    offsets = points[..., None, :] - circles[:, :2]
    return (np.hypot(offsets[..., 0], offsets[..., 1]) - circles[:, 2]).min(axis=-1)


@settings(max_examples=100, deadline=None)
@given(
    circles=st.lists(circle_strategy, min_size=1, max_size=8),
    origin=st.tuples(coordinate, coordinate),
    angle_min=st.floats(-math.pi, math.pi),
)
def test_a_beam_never_passes_through_a_circle_and_stops_on_the_nearest(circles, origin, angle_min):
    circles = np.array(circles)
    origin = np.array(origin)
    if distance_to_circles(origin, circles).min() <= 0.0:
        return  # the laser is inside an obstacle: range 0, covered above
    beams, max_range = 64, 25.0
    increment = 2 * math.pi / beams
    ranges = cast_circles(origin, angle_min, increment, beams, circles, max_range)
    before, ends = points_before_hits(origin, angle_min, increment, ranges, max_range)
    assert (gap_to_circles(before, circles) > -1e-9).all(), "a beam passes through a circle"
    hits = np.isfinite(ranges)
    assert (np.abs(gap_to_circles(ends[hits], circles)) < 1e-7).all(), "range is not on a circle"


def inside_any(points, polygons: PolygonSet):
    """Whether each point (k, 2) lies inside any of the polygons (even-odd rule, vectorized)."""
    px, py = points[:, :1], points[:, 1:]
    (x0, y0), (x1, y1) = polygons.starts.T, polygons.ends.T
    straddles = (y0 > py) != (y1 > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        crossings = straddles & (x0 + (py - y0) * (x1 - x0) / (y1 - y0) > px)
    owners = np.eye(polygons.count, dtype=int)[polygons.owner]
    return ((crossings.astype(int) @ owners) % 2 == 1).any(axis=1)


polygon_strategy = st.tuples(
    coordinate, coordinate, st.floats(0.2, 4.0), st.floats(0.2, 4.0), st.floats(-math.pi, math.pi)
)


def rectangle(cx, cy, width, height, angle):
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [width / 2, height / 2]
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return corners @ rotation.T + [cx, cy]


@settings(max_examples=100, deadline=None)
@given(
    shapes=st.lists(polygon_strategy, min_size=1, max_size=5),
    origin=st.tuples(coordinate, coordinate),
    angle_min=st.floats(-math.pi, math.pi),
)
def test_a_beam_never_passes_through_a_polygon_and_stops_on_its_boundary(shapes, origin, angle_min):
    polygons = PolygonSet([rectangle(*shape) for shape in shapes])
    origin = np.array(origin)
    if polygons.signed_distance(origin) <= 1e-6:
        return
    beams, max_range = 48, 25.0
    increment = 2 * math.pi / beams
    ranges = cast_segments(
        origin, angle_min, increment, beams, polygons.starts, polygons.ends, max_range
    )
    before, ends = points_before_hits(origin, angle_min, increment, ranges, max_range)
    assert not inside_any(before.reshape(-1, 2), polygons).any(), "a beam passes through"
    hits = np.isfinite(ranges)
    for end in ends[hits]:
        assert distance_to_segments(end, polygons.starts, polygons.ends).min() < 1e-7
