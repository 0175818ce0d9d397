"""The closed form (42), the final LOS angle (Section 5), path length, time and the reach verdict
(Propositions 1-3) against a numerical integration of (1) under (19)
(test/helpers/pn_integration.py).

Tolerances, and why:
- On the path (42): each integrated point's distance to the curve (42), normal to it and divided
  by its range, must be below 1e-6. In the log-polar coordinates (ln r, sigma), which are
  conformal to the plane scaled by r, that distance is |F| |sin x| / M for
  F = M ln(r / r0) - ln(sin x / sin x0), x = M sigma + a. DOP853 at rtol 1e-11 accumulates
  relative errors near 1e-8 over the hundreds of thousandfold zooms that small M needs.
- Final LOS: the integration stops when x is within 1e-7 of an equilibrium 2 pi m, which leaves
  sigma within 1e-7 / M of its limit; allowed: 1e-7 / M + 1e-6.
- Length and time: integrated time plus the range left (the rest of the way is a straight
  approach within 1e-7 rad) against the closed form, relative 1e-7.
- Polyline: a 4000-vertex closed_form_path is within 2e-3 r0 * peak range ratio of every
  integrated point. The allowance is the polyline's chord error: a path that winds several
  times around the goal (branches of sigma0 +- 2 pi) showed 2.2e-3 r0 with 400 vertices, and
  chord error falls as 1 / vertices**2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from pn_integration import integrate_law, unwrapped_los

from pronav_core.angles import wrap_to_2pi, wrap_to_pi
from pronav_core.errors import DegenerateGeometryError, NavigationConstantError
from pronav_core.paper.closed_form import (
    Reach,
    closed_form_path,
    closed_form_paths,
    closed_form_range,
    deviated_pursuit_time,
    final_los_angle,
    initial_offset,
    path_length,
    peak_range_ratio,
    pursuit_time,
    reachability,
    reaches_goal,
    singular_start,
    time_to_goal,
)
from pronav_core.paper.kinematics import line_of_sight

SETTLE = 1e-7
coordinates = st.floats(-50.0, 50.0, allow_nan=False)
navigation_constants = st.floats(1.05, 6.0)
deviations = st.floats(-math.pi / 2, math.pi / 2, exclude_min=True, exclude_max=True)


def curve_distance(
    r: np.ndarray, sigma: np.ndarray, r0: float, sigma0: float, N: float, a: float
) -> np.ndarray:
    """Distance / r of points (r, sigma) to the curve (42), normal to it (module doc)."""
    M = N - 1.0
    x, x0 = M * sigma + a, M * sigma0 + a
    residual = M * np.log(r / r0) - np.log(np.sin(x) / np.sin(x0))
    distance: np.ndarray = np.abs(residual * np.sin(x) / M)
    return distance


def segment_distance(points: np.ndarray, polyline: np.ndarray, chunk: int = 256) -> np.ndarray:
    """Distance of each point (k, 2) to a polyline (m, 2).

    Points go in chunks: a long run (tens of thousands of samples) against every segment at once
    would need gigabytes.
    """
    start, step = polyline[:-1][None], np.diff(polyline, axis=0)[None]
    length2 = np.sum(step * step, -1)
    safe_length2 = np.where(length2 > 0.0, length2, 1.0)
    distance = np.empty(len(points))
    for first in range(0, len(points), chunk):
        offset = points[first : first + chunk, None] - start
        along = np.clip(np.sum(offset * step, -1) / safe_length2, 0.0, 1.0)
        distance[first : first + chunk] = np.min(
            np.hypot(*np.moveaxis(offset - along[..., None] * step, -1, 0)), axis=1
        )
    return distance


@settings(max_examples=30, deadline=None)
@given(
    start=st.tuples(coordinates, coordinates),
    goal=st.tuples(coordinates, coordinates),
    N=navigation_constants,
    a=deviations,
    branch=st.integers(-1, 1),
    speed=st.floats(0.2, 3.0),
)
def test_closed_form_path_final_los_length_and_reach_agree_with_integration(
    start: tuple[float, float],
    goal: tuple[float, float],
    N: float,
    a: float,
    branch: int,
    speed: float,
) -> None:
    r0, sigma_atan = (float(q) for q in line_of_sight(start, goal))
    assume(r0 > 1.0)
    sigma0 = float(wrap_to_2pi(sigma_atan)) + 2.0 * math.pi * branch
    peak = float(peak_range_ratio(sigma0, N, a))
    assume(peak < 1e3)  # nearer the singular start the integration itself loses accuracy
    x0 = float(initial_offset(sigma0, N, a))
    # sin x0 = 0 is a straight start (test_pure_pursuit... covers it). Near it, the float64
    # rounding of theta0 = N sigma0 + a (~1e-15 rad) moves sin x0 by 1e-15 / |sin x0| relative,
    # and the length follows (ln r0 / r_peak = ln(sin x0) / M): rel=1e-7 needs |sin x0| > 1e-6.
    assume(abs(math.sin(x0)) > 1e-6)

    assert reachability(sigma0, N, a) is Reach.REACHES
    run = integrate_law(r0, sigma0, N, a, v=speed, settle=SETTLE)
    assert run.settled, "the integration did not converge to the goal"

    sigma = unwrapped_los(run, N, a)
    measured_sigma = np.arctan2(-run.xy[:, 1], -run.xy[:, 0])
    assert np.max(np.abs(wrap_to_pi(sigma - measured_sigma))) < 1e-7
    assert np.max(curve_distance(run.r, sigma, r0, sigma0, N, a)) < 1e-6

    final = float(final_los_angle(sigma0, N, a))
    assert abs(sigma[-1] - final) < SETTLE / (N - 1.0) + 1e-6

    r_end = float(run.r[-1])
    assert speed * run.t[-1] + r_end == pytest.approx(
        float(path_length(r0, sigma0, N, a)), rel=1e-7
    )
    assert run.t[-1] + r_end / speed == pytest.approx(
        float(time_to_goal(r0, sigma0, N, a, speed)), rel=1e-7
    )

    polyline = closed_form_path(start, goal, N, a, sigma0, samples=4000)
    assert np.allclose(polyline[0], start) and np.allclose(polyline[-1], goal)
    assert np.max(segment_distance(run.xy + np.asarray(goal), polyline)) < 2e-3 * r0 * peak
    assert 0.9 * r0 * peak < float(np.max(run.r)) < (1.0 + 1e-6) * r0 * peak  # solver steps


@settings(max_examples=30, deadline=None)
@given(sigma0=st.floats(0.0, 2.0 * math.pi, exclude_max=True), N=navigation_constants, a=deviations)
def test_polyline_vertices_lie_on_42_in_order_from_start_to_final_los(
    sigma0: float, N: float, a: float
) -> None:
    assume(float(peak_range_ratio(sigma0, N, a)) < 1e6)
    assume(abs(math.sin(float(initial_offset(sigma0, N, a)))) > 1e-6)  # straight: tested below
    r0 = 2.0
    path = closed_form_paths(r0, sigma0, [N], [a], samples=64)[0]
    r = np.hypot(path[:, 0], path[:, 1])
    sigma = sigma0 + np.concatenate(
        [[0.0], np.cumsum(wrap_to_pi(np.diff(np.arctan2(-path[:, 1], -path[:, 0]))))]
    )
    interior = r > 1e-250  # not the goal itself, nor ranges that underflowed on the way to it
    interior[0] = False
    assert np.all(curve_distance(r[interior], sigma[interior], r0, sigma0, N, a) < 1e-9)
    step = np.diff(sigma[:-1])
    assert np.all(step * np.sign(step.sum()) >= -1e-12), "the LOS angle must move one way"
    assert r[0] == pytest.approx(r0) and r[-1] == 0.0
    final = float(final_los_angle(sigma0, N, a))
    assert abs(sigma[-2] - sigma0) < abs(final - sigma0) + 1e-12
    assert np.sum(np.hypot(*np.diff(path, axis=0).T)) <= float(path_length(r0, sigma0, N, a))


@settings(max_examples=20, deadline=None)
@given(a=st.floats(-math.pi, math.pi), sigma0=st.floats(0.0, 2.0 * math.pi, exclude_max=True))
def test_pursuit_reaches_iff_cos_a_positive_as_integration_shows(a: float, sigma0: float) -> None:
    """Propositions 1 and 2 with (28), (29): N = 1 reaches iff cos a > 0, at r0 / (v cos a)."""
    assume(abs(math.cos(a)) > 0.05)
    r0, speed = 3.0, 0.5
    verdict = bool(reaches_goal(sigma0, 1.0, a))
    assert verdict == (math.cos(a) > 0.0)
    if verdict:
        run = integrate_law(r0, sigma0, 1.0, a, v=speed, max_segments=12)
        assert run.r[-1] < 1e-11 * r0
        assert run.t[-1] == pytest.approx(float(deviated_pursuit_time(r0, a, speed)), rel=1e-7)
        assert float(time_to_goal(r0, sigma0, 1.0, a, speed)) == pytest.approx(
            float(deviated_pursuit_time(r0, a, speed))
        )
        assert reachability(sigma0, 1.0, a) is Reach.REACHES
    else:
        run = integrate_law(r0, sigma0, 1.0, a, v=speed, duration=20.0)
        assert np.all(np.diff(run.r) >= 0.0) and run.r[-1] > r0
        assert reachability(sigma0, 1.0, a) is Reach.RECEDES
        assert math.isinf(float(path_length(r0, sigma0, 1.0, a)))


def test_pure_pursuit_and_starts_at_an_equilibrium_are_straight_lines() -> None:
    """Proposition 1 and (28); N > 1 with x0 = 2 pi n (sigma0 = 0, a = 0) goes straight too."""
    run = integrate_law(4.0, 0.7, 1.0, 0.0, v=2.0, max_segments=12)
    assert run.t[-1] == pytest.approx(float(pursuit_time(4.0, 2.0)), rel=1e-9)
    assert float(final_los_angle(0.7, 1.0, 0.0)) == 0.7
    pursuit = closed_form_path((0.0, 0.0), (3.0, 4.0), 1.0, 0.0, samples=16)
    assert np.allclose(pursuit[:, 0] * 4.0 - pursuit[:, 1] * 3.0, 0.0)
    straight = closed_form_path((0.0, 0.0), (5.0, 0.0), 2.5, 0.0, samples=16)
    assert np.all(straight[:, 1] == 0.0) and np.all(np.diff(straight[:, 0]) >= 0.0)
    for path, goal in ((pursuit, (3.0, 4.0)), (straight, (5.0, 0.0))):
        assert np.allclose(path[0], 0.0) and np.allclose(path[-1], goal)
    assert float(path_length(5.0, 0.0, 2.5, 0.0)) == 5.0
    with pytest.raises(DegenerateGeometryError, match="not the LOS angle"):
        closed_form_path((0.0, 0.0), (5.0, 0.0), 2.5, 0.0, sigma0=1.0)


def test_singular_start_heads_straight_away_for_ever() -> None:
    """Proposition 3's exception: from (50, 0) to (50, 50) with N = 3, a = 0, x0 = pi."""
    sigma0, N, a = math.pi / 2, 3.0, 0.0
    assert bool(singular_start(sigma0, N, a))
    assert reachability(sigma0, N, a) is Reach.SINGULAR
    assert not bool(reaches_goal(sigma0, N, a))
    assert math.isnan(float(final_los_angle(sigma0, N, a)))
    assert math.isinf(float(path_length(50.0, sigma0, N, a)))
    assert np.all(np.isnan(closed_form_paths(50.0, sigma0, [N], [a], 16)))
    run = integrate_law(50.0, sigma0, N, a, duration=100.0)
    assert run.r[-1] == pytest.approx(150.0, rel=1e-9)
    assert np.allclose(unwrapped_los(run, N, a), sigma0, atol=1e-9)


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_starts_either_side_of_the_singular_one_reach_the_goal_of_their_basin(side: float) -> None:
    """x0 = pi -+ 1e-3: basins of 0 and 2 pi (Fig. 5); the integration settles where predicted."""
    N, a = 3.0, 0.0
    sigma0 = (math.pi + side * 1e-3) / (N - 1.0)
    assert bool(reaches_goal(sigma0, N, a))
    final = float(final_los_angle(sigma0, N, a))
    assert final == pytest.approx((0.0 if side < 0 else 2.0 * math.pi) / (N - 1.0))
    run = integrate_law(1.0, sigma0, N, a, settle=SETTLE)
    assert run.settled
    assert unwrapped_los(run, N, a)[-1] == pytest.approx(final, abs=1e-6)
    peak = float(peak_range_ratio(sigma0, N, a))
    assert 0.9 * peak < float(np.max(run.r)) < (1.0 + 1e-6) * peak  # max over solver steps


@pytest.mark.parametrize(
    ("x0", "expected"),
    [
        (0.3, "-a/M"),
        (math.pi - 0.01, "-a/M"),
        (math.pi + 0.01, "(2pi-a)/M"),
        (2.0 * math.pi, "(2pi-a)/M"),
    ],
)
def test_final_los_follows_section_5_for_x0_in_0_2pi(x0: float, expected: str) -> None:
    N, a = 2.5, 0.4
    M = N - 1.0
    sigma0 = (x0 - a) / M
    assert float(initial_offset(sigma0, N, a)) == pytest.approx(x0)
    want = -a / M if expected == "-a/M" else (2.0 * math.pi - a) / M
    assert float(final_los_angle(sigma0, N, a)) == pytest.approx(want)


def test_vectorized_paths_match_one_candidate_at_a_time() -> None:
    rng = np.random.default_rng(7)
    N = np.concatenate([[1.0, 1.0, 1.0, 3.0], rng.uniform(1.05, 6.0, 40)])
    a = np.concatenate([[0.0, 0.5, 2.0, math.pi - 2.0 * 1.2], rng.uniform(-1.5, 1.5, 40)])
    r0, sigma0 = 7.0, 1.2
    paths = closed_form_paths(r0, sigma0, N, a, samples=50)
    assert paths.shape == (44, 50, 2)
    for row, (n_i, a_i) in enumerate(zip(N, a, strict=True)):
        single = closed_form_paths(r0, sigma0, [n_i], [a_i], samples=50)[0]
        np.testing.assert_array_equal(paths[row], single)
    reaching = reaches_goal(sigma0, N, a)
    assert not reaching[2] and not reaching[3]  # N = 1, a = 2 recedes; x0 = pi is singular
    assert np.all(np.isnan(paths[~reaching]))
    assert np.all(paths[reaching, -1] == 0.0)
    assert np.allclose(paths[reaching, 0], -r0 * np.array([math.cos(sigma0), math.sin(sigma0)]))


def test_closed_form_range_is_nan_off_the_branch() -> None:
    assert float(closed_form_range(math.pi / 6, 2.0, math.pi / 2, 3.0, -math.pi / 3)) == 0.0
    assert math.isnan(float(closed_form_range(0.0, 2.0, math.pi / 2, 3.0, -math.pi / 3)))


def test_navigation_constant_below_one_is_refused_with_its_value() -> None:
    with pytest.raises(NavigationConstantError, match=r"N = 0\.5"):
        final_los_angle(0.0, [2.0, 0.5], 0.0)
