"""The predetermined-path solver (50): N through a point B, real passages only, smallest first."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from pronav_core.angles import wrap_to_2pi
from pronav_core.errors import DegenerateGeometryError
from pronav_core.paper.closed_form import closed_form_range, final_los_angle, peak_range_ratio
from pronav_core.paper.predetermined import Side, constants_through_point


@settings(max_examples=25, deadline=None)
@given(
    sigma0=st.floats(0.0, 2.0 * math.pi, exclude_max=True),
    N=st.floats(1.3, 6.0),
    a=st.floats(-1.5, 1.5),
    fraction=st.floats(0.15, 0.85),
)
def test_a_point_taken_on_a_path_gives_back_its_navigation_constant(
    sigma0: float, N: float, a: float, fraction: float
) -> None:
    assume(float(peak_range_ratio(sigma0, N, a)) < 1e3)
    final = float(final_los_angle(sigma0, N, a))
    assume(abs(final - sigma0) > 1e-3)
    sigma_b = sigma0 + fraction * (final - sigma0)
    r_b = float(closed_form_range(sigma_b, 10.0, sigma0, N, a))
    goal = np.array([1.0, -2.0])
    start = goal - 10.0 * np.array([math.cos(sigma0), math.sin(sigma0)])
    through = goal - r_b * np.array([math.cos(sigma_b), math.sin(sigma_b)])
    roots = constants_through_point(start, goal, through, a, sigma0=sigma0, n_min=1.05)
    found = [root for root in roots if abs(root.N - N) < 1e-6]
    assert found, f"N = {N} not among {[root.N for root in roots]}"
    assert found[0].sigma_through == pytest.approx(sigma_b, abs=1e-6)
    assert found[0].side is (Side.LEFT if final < sigma0 else Side.RIGHT)
    assert [root.N for root in roots] == sorted(root.N for root in roots)
    for root in roots:  # each root really passes through B on its own path
        assert float(closed_form_range(root.sigma_through, 10.0, sigma0, root.N, a)) == (
            pytest.approx(r_b, rel=1e-6)
        )
        low, high = sorted((sigma0, root.final_los))
        assert low < root.sigma_through < high


def test_roots_of_50_past_the_final_los_are_discarded() -> None:
    """B behind the start on the LOS: (50) has roots but no path sweeps back to sigma0."""
    assert constants_through_point((50.0, 0.0), (50.0, 50.0), (50.0, -10.0)) == []


def test_straight_start_passes_through_points_on_the_segment_only() -> None:
    roots = constants_through_point((0.0, 0.0), (10.0, 0.0), (4.0, 0.0))
    assert [(root.side, root.path_length) for root in roots] == [(Side.STRAIGHT, 10.0)]
    assert constants_through_point((0.0, 0.0), (10.0, 0.0), (4.0, 0.5)) == []


def test_degenerate_points_are_refused() -> None:
    with pytest.raises(DegenerateGeometryError, match="differ from goal"):
        constants_through_point((0.0, 0.0), (1.0, 1.0), (1.0, 1.0))


def test_default_branch_is_atan2_in_0_2pi() -> None:
    start, goal, through = (50.0, 0.0), (50.0, 50.0), (60.0, 25.0)
    default = constants_through_point(start, goal, through)
    explicit = constants_through_point(start, goal, through, sigma0=float(wrap_to_2pi(math.pi / 2)))
    assert [root.N for root in default] == [root.N for root in explicit]
    other_branch = constants_through_point(start, goal, through, sigma0=math.pi / 2 - 2 * math.pi)
    assert [root.N for root in other_branch] != [root.N for root in default]
