"""The paper's own numbers: Example 1 and (38), Figs. 8/9, Fig. 11, Tables 1 and 2.

Where the paper and a numerical integration of (1) under (19) disagree, the integration decides;
each such place says so in a comment (Fig. 11's right detour, Table 2's B5).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from pn_integration import integrate_law, unwrapped_los

from pronav_core.paper.closed_form import closed_form_path, final_los_angle, path_length
from pronav_core.paper.kinematics import line_of_sight
from pronav_core.paper.law import (
    constant_for_deviation,
    deviation_for_constant,
    switching_heading,
)
from pronav_ros.cli import main as pronav

DEG = math.pi / 180.0


def integrated_path(
    start: tuple[float, float],
    goal: tuple[float, float],
    N: float,
    a: float,
    sigma0: float,
    fraction: float = 0.999,
    samples: int = 20001,
) -> np.ndarray:
    """Dense integrated path in the plane frame over `fraction` of the closed-form time."""
    r0 = float(line_of_sight(start, goal)[0])
    duration = fraction * float(path_length(r0, sigma0, N, a))
    run = integrate_law(r0, sigma0, N, a, duration=duration, dense_samples=samples)
    path: np.ndarray = run.xy + np.asarray(goal)
    return path


def distance_to_polyline(point: tuple[float, float], polyline: np.ndarray) -> float:
    start, step = polyline[:-1], np.diff(polyline, axis=0)
    offset = np.asarray(point) - start
    along = np.clip(np.sum(offset * step, 1) / np.sum(step * step, 1), 0.0, 1.0)
    return float(np.min(np.hypot(*(offset - along[:, None] * step).T)))


def rectangle_clearance(
    path: np.ndarray, low: tuple[float, float], high: tuple[float, float]
) -> float:
    """Smallest distance from the points of a path to an axis-aligned rectangle (0 inside)."""
    dx = np.maximum(np.maximum(low[0] - path[:, 0], path[:, 0] - high[0]), 0.0)
    dy = np.maximum(np.maximum(low[1] - path[:, 1], path[:, 1] - high[1]), 0.0)
    return float(np.min(np.hypot(dx, dy)))


def test_example_1_deviation_for_a_chosen_constant_37() -> None:
    """Robot (20, 0), theta0 = 225 deg, goal (20, 20), sigma0 = 90 deg: (36), (37)."""
    assert float(deviation_for_constant(225 * DEG, 90 * DEG, 3.0)) == pytest.approx(-math.pi / 4)
    assert float(deviation_for_constant(225 * DEG, 90 * DEG, 4.0)) == pytest.approx(
        -3 * math.pi / 4
    )
    assert float(constant_for_deviation(225 * DEG, 90 * DEG, -math.pi / 4)) == pytest.approx(3.0)
    assert float(constant_for_deviation(225 * DEG, 90 * DEG, -3 * math.pi / 4)) == pytest.approx(
        4.0
    )


@pytest.mark.parametrize("N", [3.0, 4.0])
def test_example_1_paths_start_with_the_robot_s_own_heading_and_reach_the_goal(N: float) -> None:
    a = float(deviation_for_constant(225 * DEG, 90 * DEG, N))
    run = integrate_law(20.0, 90 * DEG, N, a)
    assert math.cos(run.theta[0] - 225 * DEG) == pytest.approx(1.0)
    assert run.settled
    assert unwrapped_los(run, N, a)[-1] == pytest.approx(
        float(final_los_angle(90 * DEG, N, a)), abs=1e-6
    )


@pytest.mark.parametrize(("point", "heading"), [((10.0, 0.0), 2.21), ((6.0, 0.0), 1.92)])
def test_example_1_heading_to_reach_before_the_law_38(
    point: tuple[float, float], heading: float
) -> None:
    assert float(switching_heading(point, (20.0, 20.0), 2.0, 0.0)) == pytest.approx(
        heading, abs=0.005
    )


@pytest.mark.parametrize(("a", "final_deg"), [(-math.pi / 3, 30.0), (math.pi / 3, 150.0)])
def test_figs_8_9_final_los_of_the_symmetric_detours(a: float, final_deg: float) -> None:
    """Goal (20, 20), start (20, 0), N = 3: left detour 30 deg, right detour 150 deg."""
    assert float(final_los_angle(90 * DEG, 3.0, a)) == pytest.approx(final_deg * DEG)
    run = integrate_law(20.0, 90 * DEG, 3.0, a)
    assert run.settled
    assert unwrapped_los(run, 3.0, a)[-1] == pytest.approx(final_deg * DEG, abs=1e-6)


FIG_11_LOW, FIG_11_HIGH = (4.0, -2.0), (7.0, 2.0)


@pytest.mark.parametrize(("a_deg", "sigma0"), [(35.0, math.pi), (-35.0, -math.pi)])
def test_fig_11_both_detours_avoid_the_rectangle(a_deg: float, sigma0: float) -> None:
    """Goal (0, 0), start (10, 0), N = 3.25, a = +-35 deg, rectangle [4, 7] x [-2, 2].

    The paper's [0, 2 pi) convention gives sigma0 = pi for both. The integration shows that the
    mirror image of the left detour (a = +35 deg) needs the mirrored branch sigma0 = -pi; on
    sigma0 = pi, a = -35 deg starts 10 deg off the LOS and crosses the rectangle (next test).
    """
    start, goal, N, a = (10.0, 0.0), (0.0, 0.0), 3.25, a_deg * DEG
    closed = closed_form_path(start, goal, N, a, sigma0, samples=4000)
    integrated = integrated_path(start, goal, N, a, sigma0)
    for path in (closed, integrated):
        assert rectangle_clearance(path, FIG_11_LOW, FIG_11_HIGH) > 0.3
        assert np.hypot(*(path[-1] - goal)) < 0.05
    assert np.sign(np.mean(closed[:, 1])) == (-1.0 if a_deg > 0 else 1.0)  # left is south here


def test_fig_11_right_detour_on_the_paper_branch_crosses_the_rectangle() -> None:
    # Paper vs integration: with sigma0 = pi (atan2 in [0, 2 pi)) and a = -35 deg, x0 = 370 deg:
    # nearly straight at the goal, through the obstacle. The integration agrees with (42).
    start, goal, N, a = (10.0, 0.0), (0.0, 0.0), 3.25, -35 * DEG
    for path in (
        closed_form_path(start, goal, N, a, samples=4000),
        integrated_path(start, goal, N, a, math.pi),
    ):
        assert rectangle_clearance(path, FIG_11_LOW, FIG_11_HIGH) == 0.0


def plan(capsys: pytest.CaptureFixture[str], through: tuple[float, float]) -> dict[str, object]:
    status = pronav(
        [
            "plan",
            "--start",
            "50",
            "0",
            "--goal",
            "50",
            "50",
            "--through",
            str(through[0]),
            str(through[1]),
            "--json",
        ]
    )
    assert status == 0
    result: dict[str, object] = json.loads(capsys.readouterr().out)
    return result


# (point B, paper's N, N the integration confirms, r_GB, sigma_GB in degrees).
TableRow = tuple[tuple[float, float], float | None, float, float, float]
TABLE_1_LEFT: list[TableRow] = [
    # B0's N is lost in the paper's text; (50) and the integration give 1.4016.
    ((40.0, 25.0), None, 1.40156, 26.93, 68.20),
    ((30.0, 25.0), 1.814, 1.81365, 32.02, 51.34),
    ((20.0, 25.0), 2.166, 2.16596, 39.05, 39.81),
]
TABLE_2_RIGHT: list[TableRow] = [
    ((60.0, 25.0), 4.1488, 4.14876, 26.93, 111.80),
    ((70.0, 25.0), 3.679, 3.67856, 32.02, 128.66),
    # Paper vs integration: the paper lists N = 3.166 for B5; that path misses B5 by about 15
    # (test below). The root of (50) through B5 is N = 3.4259, and the integration confirms it.
    ((80.0, 25.0), 3.166, 3.42586, 39.05, 140.19),
]


@pytest.mark.parametrize(
    ("through", "paper_N", "N", "r_gb", "sigma_gb"), TABLE_1_LEFT + TABLE_2_RIGHT
)
def test_tables_1_2_through_pronav_plan(
    capsys: pytest.CaptureFixture[str],
    through: tuple[float, float],
    paper_N: float | None,
    N: float,
    r_gb: float,
    sigma_gb: float,
) -> None:
    """Start (50, 0), goal (50, 50), a = 0: the smallest N through B_i, and its side."""
    r, sigma = line_of_sight(through, (50.0, 50.0))
    assert float(r) == pytest.approx(r_gb, abs=0.005)
    # The paper prints 68.13 and 111.88 deg for B0 and B1; atan2 gives 68.20 and 111.80.
    assert math.degrees(float(sigma)) == pytest.approx(sigma_gb, abs=0.005)
    result = plan(capsys, through)
    assert result["side"] == ("left" if through[0] < 50.0 else "right")
    assert result["N"] == pytest.approx(N, abs=1e-5)
    if paper_N is not None and through != (80.0, 25.0):
        assert result["N"] == pytest.approx(paper_N, abs=5e-4)
    assert isinstance(result["N"], float)
    integrated = integrated_path((50.0, 0.0), (50.0, 50.0), result["N"], 0.0, math.pi / 2)
    assert distance_to_polyline(through, integrated) < 1e-3


def test_table_2_paper_constant_for_b5_misses_the_point() -> None:
    integrated = integrated_path((50.0, 0.0), (50.0, 50.0), 3.166, 0.0, math.pi / 2)
    assert distance_to_polyline((80.0, 25.0), integrated) > 10.0
