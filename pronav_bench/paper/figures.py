"""Figs. 7, 8/9, 11 and 13 of the paper from the closed form (42), checked by integration.

Each scenario is the paper's Section 7 one, in its units and its convention for the LOS angle
(sigma0 = atan2 taken in [0, 2 pi)) unless a case says otherwise. Closed form:
`pronav_core.paper.closed_form`; integration: `integration.integrate_law`, from the start
heading the paper states. Numbers only; `plots` draws them, `page` writes them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pronav_bench.paper import tables
from pronav_bench.paper.integration import (
    LawRun,
    distance_to_polyline,
    integrate_law,
    polyline_gap,
)
from pronav_core.paper.closed_form import (
    closed_form_path,
    final_los_angle,
    initial_offset,
    path_length,
    start_line_of_sight,
)
from pronav_core.paper.predetermined import detour_side
from pronav_core.types import FloatArray

CLOSED_SAMPLES = 4000
"""Points of a closed-form path drawn or measured."""
GAP_SAMPLES = 1500
"""Points of an integrated path compared with a closed-form one."""


def _every(path: FloatArray, count: int) -> FloatArray:
    """About `count` evenly picked rows of `path`, first and last included."""
    index = np.unique(np.linspace(0, path.shape[0] - 1, count).round().astype(int))
    picked: FloatArray = path[index]
    return picked


def los_angles(path: FloatArray, goal: tuple[float, float], sigma0: float) -> FloatArray:
    """The LOS angle from each point of `path` to the goal, unwrapped from sigma0's branch."""
    delta = np.asarray(goal) - path
    raw = np.unwrap(np.arctan2(delta[:, 1], delta[:, 0]))
    shift = sigma0 - raw[0]
    sigma: FloatArray = raw + 2.0 * math.pi * round(shift / (2.0 * math.pi))
    return sigma


def arc_time(path: FloatArray, v: float = 1.0) -> FloatArray:
    """Time at each point of a path driven at constant speed v."""
    steps = np.hypot(*np.diff(path, axis=0).T)
    time: FloatArray = np.concatenate([[0.0], np.cumsum(steps)]) / v
    return time


# ---------------------------------------------------------------------------------- Fig. 7
FIG7_START = (0.0, 0.0)
FIG7_GOALS = ((25.0, 25.0), (30.0, 30.0), (35.0, 35.0))
FIG7_THETA0_DEG = 132.57
FIG7_N = 3.0
FIG7_A = 0.0


@dataclass(frozen=True)
class Fig7Goal:
    """One goal of Fig. 7: the closed form with a = 0 and the run from the paper's heading."""

    goal: tuple[float, float]
    r0: float
    sigma0_deg: float
    law_theta0_deg: float
    """N sigma0 + a: the heading (35) asks for."""
    closed: FloatArray
    length: float
    final_los_deg: float
    integrated: LawRun
    """From theta0 = 132.57 deg: the law with a = theta0 - N sigma0."""
    integrated_a_deg: float
    integrated_final_los_deg: float
    integrated_gap: float
    """Largest distance from the integrated path to the closed form with a = 0."""


def fig7() -> tuple[Fig7Goal, ...]:
    """Fig. 7: start at the origin, N = 3, a = 0, three goals on the diagonal."""
    theta0 = math.radians(FIG7_THETA0_DEG)
    goals = []
    for goal in FIG7_GOALS:
        r0, sigma0 = start_line_of_sight(FIG7_START, goal)
        closed = closed_form_path(FIG7_START, goal, FIG7_N, FIG7_A, sigma0, CLOSED_SAMPLES)
        run = integrate_law(FIG7_START, goal, theta0, FIG7_N, sigma0)
        a_run = theta0 - FIG7_N * sigma0
        goals.append(
            Fig7Goal(
                goal=goal,
                r0=r0,
                sigma0_deg=math.degrees(sigma0),
                law_theta0_deg=math.degrees(FIG7_N * sigma0 + FIG7_A),
                closed=closed,
                length=float(path_length(r0, sigma0, FIG7_N, FIG7_A)),
                final_los_deg=math.degrees(float(final_los_angle(sigma0, FIG7_N, FIG7_A))),
                integrated=run,
                integrated_a_deg=math.degrees(a_run),
                integrated_final_los_deg=math.degrees(float(run.sigma[-1])),
                integrated_gap=polyline_gap(_every(run.xy, GAP_SAMPLES), closed),
            )
        )
    return tuple(goals)


# ------------------------------------------------------------------------------ Figs. 8, 9
FIG8_START = (20.0, 0.0)
FIG8_GOAL = (20.0, 20.0)
FIG8_N = 3.0
FIG8_DEVIATIONS = (-math.pi / 3.0, math.pi / 3.0)


@dataclass(frozen=True)
class Fig8Detour:
    """One of the symmetric detours of Figs. 8 and 9."""

    a: float
    side: str
    x0_deg: float
    closed: FloatArray
    closed_time: FloatArray
    closed_sigma: FloatArray
    length: float
    final_los_deg: float
    integrated: LawRun
    integrated_final_los_deg: float
    integrated_gap: float


@dataclass(frozen=True)
class Fig8:
    """Figs. 8 and 9: both detours and the symmetry of their LOS angles."""

    left: Fig8Detour
    right: Fig8Detour
    symmetry_gap_deg: float
    """Largest |sigma_left(t) + sigma_right(t) - 180 deg| along the integrated runs."""


def _fig8_detour(a: float) -> Fig8Detour:
    r0, sigma0 = start_line_of_sight(FIG8_START, FIG8_GOAL)
    closed = closed_form_path(FIG8_START, FIG8_GOAL, FIG8_N, a, sigma0, CLOSED_SAMPLES)
    run = integrate_law(FIG8_START, FIG8_GOAL, FIG8_N * sigma0 + a, FIG8_N, sigma0)
    return Fig8Detour(
        a=a,
        side="right" if float(detour_side(sigma0, FIG8_N, a)) > 0 else "left",
        x0_deg=math.degrees(float(initial_offset(sigma0, FIG8_N, a))),
        closed=closed,
        closed_time=arc_time(closed)[:-1],  # the last point is the goal: no LOS there
        closed_sigma=los_angles(closed[:-1], FIG8_GOAL, sigma0),
        length=float(path_length(r0, sigma0, FIG8_N, a)),
        final_los_deg=math.degrees(float(final_los_angle(sigma0, FIG8_N, a))),
        integrated=run,
        integrated_final_los_deg=math.degrees(float(run.sigma[-1])),
        integrated_gap=polyline_gap(_every(run.xy, GAP_SAMPLES), closed),
    )


def fig8() -> Fig8:
    """Figs. 8, 9: goal (20, 20), start (20, 0), N = 3, a = -pi/3 and +pi/3."""
    left, right = (_fig8_detour(a) for a in FIG8_DEVIATIONS)
    end = min(left.integrated.t[-1], right.integrated.t[-1])
    t = np.linspace(0.0, end, 4001)
    total = np.interp(t, left.integrated.t, left.integrated.sigma) + np.interp(
        t, right.integrated.t, right.integrated.sigma
    )
    return Fig8(left, right, math.degrees(float(np.max(np.abs(total - math.pi)))))


# --------------------------------------------------------------------------------- Fig. 11
FIG11_START = (10.0, 0.0)
FIG11_GOAL = (0.0, 0.0)
FIG11_N = 3.25
FIG11_RECTANGLE = ((4.0, -2.0), (7.0, 2.0))
"""Low and high corners of the obstacle [4, 7] x [-2, 2]."""
FIG11_CASES = (
    ("left", 35.0, math.pi),
    ("right, paper's branch", -35.0, math.pi),
    ("right, mirrored branch", -35.0, -math.pi),
)
"""(name, a in degrees, sigma0): the paper's branch is atan2 in [0, 2 pi), pi here; the mirror
image of the left detour needs the mirrored branch -pi."""


def rectangle_clearance(path: FloatArray) -> float:
    """Smallest distance from the points of `path` to the rectangle of Fig. 11 (0 inside)."""
    (x_lo, y_lo), (x_hi, y_hi) = FIG11_RECTANGLE
    dx = np.maximum(np.maximum(x_lo - path[:, 0], path[:, 0] - x_hi), 0.0)
    dy = np.maximum(np.maximum(y_lo - path[:, 1], path[:, 1] - y_hi), 0.0)
    return float(np.min(np.hypot(dx, dy)))


def length_inside_rectangle(path: FloatArray) -> float:
    """Length of the part of `path` inside the rectangle of Fig. 11 (segment midpoints)."""
    (x_lo, y_lo), (x_hi, y_hi) = FIG11_RECTANGLE
    middle = 0.5 * (path[1:] + path[:-1])
    inside = (
        (middle[:, 0] >= x_lo)
        & (middle[:, 0] <= x_hi)
        & (middle[:, 1] >= y_lo)
        & (middle[:, 1] <= y_hi)
    )
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T)[inside]))


@dataclass(frozen=True)
class Fig11Case:
    """One (a, sigma0) of Fig. 11."""

    name: str
    a_deg: float
    sigma0: float
    x0_deg: float
    side: str
    closed: FloatArray
    length: float
    clearance: float
    inside_length: float
    integrated: LawRun
    integrated_clearance: float
    integrated_inside_length: float


def fig11() -> tuple[Fig11Case, ...]:
    """Fig. 11: goal (0, 0), start (10, 0), N = 3.25, a = +-35 deg, the rectangle."""
    cases = []
    for name, a_deg, sigma0 in FIG11_CASES:
        a = math.radians(a_deg)
        r0, _ = start_line_of_sight(FIG11_START, FIG11_GOAL, sigma0)
        closed = closed_form_path(FIG11_START, FIG11_GOAL, FIG11_N, a, sigma0, CLOSED_SAMPLES)
        run = integrate_law(FIG11_START, FIG11_GOAL, FIG11_N * sigma0 + a, FIG11_N, sigma0)
        cases.append(
            Fig11Case(
                name=name,
                a_deg=a_deg,
                sigma0=sigma0,
                x0_deg=math.degrees(float(initial_offset(sigma0, FIG11_N, a))),
                side="right" if float(detour_side(sigma0, FIG11_N, a)) > 0 else "left",
                closed=closed,
                length=float(path_length(r0, sigma0, FIG11_N, a)),
                clearance=rectangle_clearance(closed),
                inside_length=length_inside_rectangle(closed),
                integrated=run,
                integrated_clearance=rectangle_clearance(run.xy),
                integrated_inside_length=length_inside_rectangle(run.xy),
            )
        )
    return tuple(cases)


# --------------------------------------------------------------------------------- Fig. 13
def away_time(path: FloatArray, goal: tuple[float, float]) -> float:
    """Time at speed 1 until the range to the goal along `path` is back below its start value
    (0 when it falls from the start): how long a path (42) that swings out moves away."""
    ranges = np.hypot(*(path - np.asarray(goal)).T)
    beyond = np.flatnonzero(ranges[1:] >= ranges[0])
    if beyond.size == 0:
        return 0.0
    back = int(beyond[-1]) + 2
    return float(arc_time(path)[min(back, ranges.size - 1)])


FIG13_CENTRE = (50.0, 25.0)
"""Midpoint of the start-goal segment, where the paper's obstacle stands."""


@dataclass(frozen=True)
class Fig13Path:
    """The path through one B_i (or the paper's N for B5), from the closed form."""

    point: str
    N: float
    paper: bool
    """The printed N where it differs from ours."""
    closed: FloatArray
    length: float
    miss: float
    """Distance from B_i to the closed-form path."""
    centre_clearance: float
    """Radius of the largest circle about FIG13_CENTRE that the path does not enter."""
    away_time: float
    """Time at speed 1 until the range to the goal is back below its start value (0 when it
    falls from the start)."""


def fig13(rows: tuple[tables.RecomputedRow, ...]) -> tuple[Fig13Path, ...]:
    """Fig. 13: the paths through B0..B5 with the N of (50), and the printed N that misses."""
    paths = []
    centre = np.asarray(FIG13_CENTRE)
    for row in rows:
        candidates = [(row.N, False)]
        if row.printed_miss is not None and row.printed.N is not None:
            candidates.append((float(row.printed.N), True))
        for N, paper in candidates:
            closed = closed_form_path(
                tables.START, tables.GOAL, N, tables.DEVIATION, tables.SIGMA0, CLOSED_SAMPLES
            )
            r0, _ = start_line_of_sight(tables.START, tables.GOAL)
            paths.append(
                Fig13Path(
                    point=row.printed.point,
                    N=N,
                    paper=paper,
                    closed=closed,
                    length=float(path_length(r0, tables.SIGMA0, N, tables.DEVIATION)),
                    miss=distance_to_polyline(np.asarray(row.printed.xy), closed),
                    centre_clearance=float(np.min(np.hypot(*(closed - centre).T))),
                    away_time=away_time(closed, tables.GOAL),
                )
            )
    return tuple(paths)


@dataclass(frozen=True)
class ClosedFormFacts:
    """Everything the page computes without the simulator."""

    tables: tuple[tables.RecomputedRow, ...]
    fig7: tuple[Fig7Goal, ...]
    fig8: Fig8
    fig11: tuple[Fig11Case, ...]
    fig13: tuple[Fig13Path, ...]


def closed_form_facts() -> ClosedFormFacts:
    """Tables 1, 2 and Figs. 7, 8/9, 11, 13 from the closed form and the integration."""
    rows = tables.recompute_tables()
    return ClosedFormFacts(rows, fig7(), fig8(), fig11(), fig13(rows))
