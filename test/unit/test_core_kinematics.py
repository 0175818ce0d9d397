"""Angles, kinematics (1), (2), (17), (18), (22), the law (19), (23), the initial conditions (35),
(38) and the continuity switch (54)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import trapezoid

from pronav_core.angles import LosTracker, wrap_to_2pi, wrap_to_pi
from pronav_core.errors import DegenerateGeometryError, NavigationConstantError
from pronav_core.paper.kinematics import (
    integrate_unicycle,
    line_of_sight,
    pn_relative_rates,
    relative_rates,
    unicycle_rates,
)
from pronav_core.paper.law import (
    constant_for_deviation,
    continuity_deviation,
    deviation_for_constant,
    pn_heading,
    pn_turn_rate,
    switching_heading,
)

angles = st.floats(-50.0, 50.0)


@given(angle=angles)
def test_wrap_to_pi_lands_in_half_open_interval_and_keeps_the_direction(angle: float) -> None:
    wrapped = float(wrap_to_pi(angle))
    assert -math.pi < wrapped <= math.pi
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-9)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-9)
    assert 0.0 <= float(wrap_to_2pi(angle)) < 2.0 * math.pi


def test_wrap_to_pi_maps_minus_pi_to_pi() -> None:
    assert float(wrap_to_pi(-math.pi)) == math.pi
    np.testing.assert_allclose(wrap_to_pi([3 * math.pi, -0.5]), [math.pi, -0.5])


@settings(max_examples=50)
@given(start=angles, steps=st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=30))
def test_los_tracker_follows_sigma_continuously_across_pi(start: float, steps: list[float]) -> None:
    tracker = LosTracker()
    assert tracker.sigma is None
    true = start
    assert tracker.update(float(wrap_to_pi(start))) == pytest.approx(float(wrap_to_pi(start)))
    offset = float(wrap_to_pi(start)) - start
    for step in steps:
        true += step
        assert tracker.update(float(wrap_to_pi(true))) == pytest.approx(true + offset, abs=1e-9)
    tracker.reset(7.0)
    assert tracker.update(7.0 - 2.0 * math.pi + 0.1) == pytest.approx(7.1)


def test_line_of_sight_2_is_vectorized_and_measured_robot_to_goal() -> None:
    robots = np.array([[20.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    r, sigma = line_of_sight(robots, [20.0, 20.0])
    np.testing.assert_allclose(r, [20.0, math.hypot(20, 20), math.hypot(19, 19)])
    np.testing.assert_allclose(sigma, [math.pi / 2, math.pi / 4, math.pi / 4])


@given(x=st.floats(-10, 10), y=st.floats(-10, 10), theta=angles, v=st.floats(0.1, 2.0))
def test_relative_rates_17_18_are_the_time_derivatives_of_2(
    x: float, y: float, theta: float, v: float
) -> None:
    goal = np.array([3.0, -2.0])
    r, sigma = line_of_sight([x, y], goal)
    if float(r) < 0.5:
        return
    r_dot, sigma_dot = relative_rates(theta, sigma, r, v)
    dt = 1e-6
    xdot, ydot, _ = unicycle_rates(theta, v, 0.0)
    r_next, sigma_next = line_of_sight([x + float(xdot) * dt, y + float(ydot) * dt], goal)
    assert float(r_dot) == pytest.approx(float(r_next - r) / dt, abs=1e-4)
    assert float(sigma_dot) == pytest.approx(float(wrap_to_pi(sigma_next - sigma)) / dt, abs=1e-4)


@given(sigma=angles, r=st.floats(0.1, 100.0), N=st.floats(1.0, 6.0), a=st.floats(-3.0, 3.0))
def test_pn_relative_rates_22_are_17_18_under_the_law_19(
    sigma: float, r: float, N: float, a: float
) -> None:
    law = relative_rates(pn_heading(sigma, N, a), sigma, r, 1.5)
    np.testing.assert_allclose(pn_relative_rates(sigma, r, N, a, 1.5), law, atol=1e-12)


def test_law_19_and_turn_rate_23() -> None:
    assert float(pn_heading(math.pi / 2, 3.0, -math.pi / 4)) == pytest.approx(5 * math.pi / 4)
    assert float(pn_turn_rate(0.2, 3.0)) == pytest.approx(0.6)
    np.testing.assert_allclose(pn_heading([0.0, 1.0], [2.0, 3.0], 0.5), [0.5, 3.5])


@given(theta=angles, v=st.floats(0.0, 2.0), w=st.floats(-3.0, 3.0), dt=st.floats(0.001, 1.0))
def test_integrate_unicycle_is_the_exact_solution_of_1(
    theta: float, v: float, w: float, dt: float
) -> None:
    x, y, heading = integrate_unicycle(1.0, 2.0, theta, v, w, dt)
    fine = np.linspace(0.0, dt, 20001)
    headings = theta + w * fine
    xdot, ydot, _ = unicycle_rates(headings, v, w)
    assert float(x) == pytest.approx(1.0 + trapezoid(xdot, fine), abs=1e-7)
    assert float(y) == pytest.approx(2.0 + trapezoid(ydot, fine), abs=1e-7)
    assert float(heading) == pytest.approx(theta + w * dt)


@given(theta0=angles, sigma0=st.floats(0.1, 6.0), N=st.floats(1.0, 8.0))
def test_35_solved_for_a_then_for_n_gives_back_a_heading_equal_to_theta0(
    theta0: float, sigma0: float, N: float
) -> None:
    unwrapped = float(deviation_for_constant(theta0, sigma0, N))
    assert N * sigma0 + unwrapped == pytest.approx(theta0, abs=1e-12)
    a = float(wrap_to_pi(unwrapped))
    assert -math.pi < a <= math.pi
    assert math.cos(N * sigma0 + a - theta0) == pytest.approx(1.0)
    N_back = float(constant_for_deviation(theta0, sigma0, a))
    assert 1.0 <= N_back < 1.0 + 2.0 * math.pi / sigma0 + 1e-9
    assert math.cos(N_back * sigma0 + a - theta0) == pytest.approx(1.0)
    assert N_back <= N + 1e-9


def test_35_refuses_degenerate_inputs() -> None:
    with pytest.raises(DegenerateGeometryError, match="sigma0 = 0"):
        constant_for_deviation(1.0, 0.0, 0.5)
    with pytest.raises(NavigationConstantError, match=r"N = 0\.5"):
        constant_for_deviation(1.0, 1.0, 0.5, n_min=0.5)


def test_38_takes_sigma_in_0_2pi_unless_given() -> None:
    # LOS from (30, 0) to (20, -1) is about -174 deg, i.e. 186 deg in [0, 2 pi)
    sigma = math.atan2(-1.0, -10.0) + 2 * math.pi
    assert float(switching_heading((30.0, 0.0), (20.0, -1.0), 2.0, 0.0)) == pytest.approx(
        float(wrap_to_pi(2 * sigma))
    )
    assert float(switching_heading((30.0, 0.0), (20.0, -1.0), 2.5, 0.1, sigma=1.0)) == (
        pytest.approx(2.6)
    )


@given(
    N0=st.floats(1.0, 6.0),
    sigma0=angles,
    a0=st.floats(-3.0, 3.0),
    N1=st.floats(1.0, 6.0),
    sigma1=angles,
)
def test_54_keeps_the_heading_continuous_at_the_switch(
    N0: float, sigma0: float, a0: float, N1: float, sigma1: float
) -> None:
    a1 = float(continuity_deviation(N0, sigma0, a0, N1, sigma1))
    assert float(pn_heading(sigma1, N1, a1)) == pytest.approx(
        float(pn_heading(sigma0, N0, a0)), abs=1e-9
    )
