"""Obstacles (Section 6.1, (45)-(49)) and the polar histogram (51)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pronav_core.paper.closed_form import closed_form_paths
from pronav_core.paper.histogram import free_directions, obstacle_histogram, sector_histogram
from pronav_core.paper.kinematics import line_of_sight
from pronav_core.paper.obstacles import (
    Circles,
    ObstacleError,
    centre_rates,
    enclosing_circle,
    inflate,
    law_on_collision_course,
    on_collision_course,
    path_clearance,
    tangent_cones,
    tangent_point_rates,
    threatening,
)

clusters = arrays(
    np.float64, st.tuples(st.integers(1, 12), st.just(2)), elements=st.floats(-10.0, 10.0)
)


def brute_force_enclosing_radius(points: np.ndarray) -> float:
    """Smallest of the circles through 2 or 3 of the points that contain all of them."""
    best = math.inf
    unique = np.unique(points, axis=0)
    if len(unique) == 1:
        return 0.0
    candidates = []
    for p, q in itertools.combinations(unique, 2):
        candidates.append(((p + q) / 2, np.hypot(*(p - q)) / 2))
    for p, q, s in itertools.combinations(unique, 3):
        b, c = q - p, s - p
        det = 2 * (b[0] * c[1] - b[1] * c[0])
        if abs(det) > 1e-9:
            offset = np.array([c[1] * (b @ b) - b[1] * (c @ c), b[0] * (c @ c) - c[0] * (b @ b)])
            candidates.append((p + offset / det, np.hypot(*(offset / det))))
    for centre, radius in candidates:
        if np.all(np.hypot(*(unique - centre).T) <= radius * (1 + 1e-9) + 1e-9):
            best = min(best, radius)
    return best


@settings(max_examples=60, deadline=None)
@given(points=clusters)
def test_enclosing_circle_is_the_smallest_circle_containing_the_cluster(
    points: np.ndarray,
) -> None:
    centre, radius = enclosing_circle(points)
    assert np.all(np.hypot(*(points - centre).T) <= radius + 1e-7 * max(1.0, radius))
    assert radius == pytest.approx(brute_force_enclosing_radius(points), rel=1e-7, abs=1e-9)


def test_enclosing_circle_of_an_arc_of_scan_points() -> None:
    beams = np.linspace(-0.6, 0.6, 400)
    arc = np.column_stack([5.0 - np.cos(beams), np.sin(beams)])  # near side of a unit circle
    centre, radius = enclosing_circle(arc)
    assert radius == pytest.approx(math.sin(0.6))
    assert centre[1] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ObstacleError, match="none"):
        enclosing_circle(np.empty((0, 2)))


def test_inflate_adds_the_robot_radius_and_refuses_negative_margins() -> None:
    circles = Circles.from_array([[1.0, 2.0, 0.5], [3.0, 4.0, 0.0]])
    np.testing.assert_allclose(inflate(circles, 0.2).radii, [0.7, 0.2])
    with pytest.raises(ObstacleError, match=r"-0\.1"):
        inflate(circles, -0.1)
    with pytest.raises(ObstacleError, match=r"-1\.0"):
        Circles(np.zeros((1, 2)), np.array([-1.0]))


def test_tangent_cone_46_bounds_the_lines_that_touch_the_circle() -> None:
    circles = Circles.from_array([[10.0, 0.0, 5.0], [0.0, 3.0, 1.0], [0.0, 0.0, 2.0]])
    low, high = tangent_cones([0.0, 0.0], circles)
    np.testing.assert_allclose(low[:2], [-math.pi / 6, math.pi / 2 - math.asin(1 / 3)])
    np.testing.assert_allclose(high[:2], [math.pi / 6, math.pi / 2 + math.asin(1 / 3)])
    assert high[2] - low[2] == pytest.approx(2 * math.pi)  # the robot is inside the third
    # a ray along a cone edge is tangent: its distance to the centre is the radius
    for angle in (low[0], high[0]):
        assert abs(10.0 * math.sin(angle)) == pytest.approx(5.0)


def test_collision_course_47_48_compares_headings_modulo_2pi() -> None:
    low, high = np.array([3.0]), np.array([3.5])  # a cone straddling pi
    assert on_collision_course(3.2 - 2 * math.pi, low, high)[0]
    assert not on_collision_course(2.9, low, high)[0]
    blocked = on_collision_course(np.array([[3.2], [0.0]]), low, high)
    assert blocked.shape == (2, 1) and blocked[0, 0] and not blocked[1, 0]
    # (48): with N = 3, a = 0 and sigma_GR = 1.1 the heading is 3.3: blocked; a = 1 leaves it
    assert law_on_collision_course(1.1, 3.0, 0.0, low, high)[0]
    assert not law_on_collision_course(1.1, 3.0, 1.0, low, high)[0]


def test_centre_and_tangent_point_rates_45_46_tell_approach_from_retreat() -> None:
    circles = Circles.from_array([[10.0, 0.0, 2.0], [-10.0, 0.0, 2.0]])
    r_dot, sigma_dot = centre_rates([0.0, 0.0], 0.0, circles, 1.0)
    np.testing.assert_allclose(r_dot, [-1.0, 1.0])
    np.testing.assert_allclose(sigma_dot, [0.0, 0.0], atol=1e-12)
    edge_r_dot, edge_sigma_dot = tangent_point_rates([0.0, 0.0], 0.0, circles, 1.0)
    assert edge_r_dot.shape == (2, 2)
    half = math.asin(0.2)
    np.testing.assert_allclose(edge_r_dot[0], [-math.cos(half)] * 2)
    tangent_range = math.sqrt(96.0)
    np.testing.assert_allclose(
        edge_sigma_dot[0], [-math.sin(half) / tangent_range, math.sin(half) / tangent_range]
    )


def test_threatening_needs_both_the_course_and_the_active_region() -> None:
    circles = Circles.from_array([[5.0, 0.0, 1.0], [20.0, 0.0, 1.0], [0.0, 5.0, 1.0]])
    np.testing.assert_array_equal(threatening([0.0, 0.0], 0.0, circles, 10.0), [True, False, False])


def test_path_clearance_detects_a_candidate_path_through_an_obstacle() -> None:
    sigma0, r0 = math.pi, 10.0  # start (10, 0), goal (0, 0) as Fig. 11
    paths = closed_form_paths(r0, sigma0, [1.0, 3.25, 2.0], [0.0, 35 * math.pi / 180, 0.0], 200)
    circles = Circles.from_array([[5.5, 0.0, 1.5]])
    clearance = path_clearance(paths + np.array([0.0, 0.0]), circles)
    assert clearance[0] == pytest.approx(-1.5)  # the straight line runs through the centre
    assert clearance[1] > 0.0
    assert clearance[2] == -math.inf  # x0 = pi: singular, no path
    assert np.all(path_clearance(paths, Circles.empty()) == math.inf)


def test_obstacle_histogram_51_counts_the_cones_holding_the_heading() -> None:
    circles = Circles.from_array([[10.0, 0.0, 2.0], [10.0, 1.0, 2.0], [0.0, 10.0, 2.0]])
    low, high = tangent_cones([0.0, 0.0], circles)
    p = obstacle_histogram(0.0, low, high)
    np.testing.assert_array_equal(p, [1, 1, 0])
    assert int(p.sum()) == 2


def test_sector_histogram_leaves_free_exactly_the_directions_no_cone_overlaps() -> None:
    circles = Circles.from_array([[10.0, 0.0, 2.0], [0.0, 10.0, 2.0], [-40.0, 0.0, 2.0]])
    histogram = sector_histogram([0.0, 0.0], circles, sectors=360, active_range=20.0)
    assert histogram.counts.shape == (360,)
    free = free_directions(histogram)
    low, high = tangent_cones([0.0, 0.0], circles)
    blocked_by_near = on_collision_course(
        free[:, None], low[:2] - 0.5 * histogram.width, high[:2] + 0.5 * histogram.width
    )
    assert not np.any(blocked_by_near)
    assert free.size == 360 - int(histogram.counts.astype(bool).sum())
    assert np.any(np.abs(free - math.pi) < 0.01)  # the far obstacle is outside the region
    half = math.degrees(math.asin(0.2))
    assert int(histogram.counts.astype(bool).sum()) in range(
        2 * int(2 * half), 2 * int(2 * half) + 6
    )


def test_sector_histogram_counts_overlapping_obstacles_twice() -> None:
    circles = Circles.from_array([[10.0, 0.0, 2.0], [12.0, 0.5, 2.0]])
    histogram = sector_histogram([0.0, 0.0], circles, sectors=72)
    r, sigma = line_of_sight([0.0, 0.0], circles.centres)
    assert r.shape == (2,) and sigma.shape == (2,)
    ahead = int(np.argmin(np.abs(histogram.centres - 0.01)))
    assert histogram.counts[ahead] == 2
