"""The law integrated numerically: the page's evidence where the paper and the closed form differ.

The unicycle (1) at constant speed is integrated with the law in its differential form,
theta' = N sigma' (23), sigma' taken from the Cartesian positions. It starts from a given
heading theta0, which need not satisfy (35): the run then follows the law with
a = theta0 - N sigma0. Nothing of (17)-(18), (22) or (42) is used, so a path that agrees with
the closed form confirms it. The method is that of test/helpers/pn_integration.py, the tests'
reference, which checks this module (test/unit/test_paper_page.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.spatial import cKDTree

from pronav_core.types import FloatArray

RTOL = 1e-11
ATOL = 1e-13
END_RATIO = 1e-6
"""The run stops when the range has fallen to this fraction of the start range."""
ZOOM = 0.1
"""The integration restarts, rescaled, each time the range has fallen by this factor."""
MAX_STEP = 0.05
"""Longest step in units of the segment's start range: shorter than the time spent within ZOOM
of the goal, so that no step jumps over the goal."""
HORIZON = 50.0
"""Longest segment, in units of its start range over v."""
MAX_SEGMENTS = 32


@dataclass(frozen=True)
class LawRun:
    """An integrated run in the plane frame: samples evenly spaced in time, start to end."""

    t: FloatArray
    xy: FloatArray
    """(n, 2) positions."""
    theta: FloatArray
    sigma: FloatArray
    """The LOS angle robot -> goal, unwrapped on the start's branch: sigma0 + (theta - theta0)/N."""
    reached: bool
    """The range fell to END_RATIO r0 (else a segment's horizon ended the run)."""


@dataclass(frozen=True)
class _Segment:
    """One zoom segment: its solution in units of `scale` (range) and scale / v (time)."""

    start: float
    end: float
    scale: float
    solution: Any


def _segments(
    offset: FloatArray, theta0: float, N: float, v: float, r0: float
) -> tuple[list[_Segment], bool]:
    """Integrate from `offset` (robot - goal) with heading theta0, rescaling at each zoom.

    (1) under (19) is invariant under (x - xG, y - yG, t) -> k (x - xG, y - yG, t), so each
    segment runs in units of its own start range: the tolerances follow the scale of the path.
    """

    def rates(_: float, state: FloatArray) -> list[float]:
        x, y, heading = state
        c, s = math.cos(heading), math.sin(heading)
        # goal at the origin: sigma = atan2(-y, -x), sigma' = (x y' - y x') / r^2
        return [c, s, N * (x * s - y * c) / (x * x + y * y)]

    def zoomed(_: float, state: FloatArray) -> float:
        return math.hypot(state[0], state[1]) - ZOOM

    zoomed.terminal = True  # type: ignore[attr-defined]
    zoomed.direction = -1  # type: ignore[attr-defined]
    segments: list[_Segment] = []
    position, heading, elapsed = offset, theta0, 0.0
    for _ in range(MAX_SEGMENTS):
        scale = float(np.hypot(*position))
        if scale <= END_RATIO * r0:
            return segments, True
        solution = solve_ivp(
            rates,
            (0.0, HORIZON),
            [position[0] / scale, position[1] / scale, heading],
            method="DOP853",
            rtol=RTOL,
            atol=ATOL,
            max_step=MAX_STEP,
            dense_output=True,
            events=[zoomed],
        )
        duration = float(solution.t[-1]) * scale / v
        segments.append(_Segment(elapsed, elapsed + duration, scale, solution))
        elapsed += duration
        position, heading = solution.y[:2, -1] * scale, float(solution.y[2, -1])
        if not solution.t_events[0].size:
            return segments, False
    return segments, False


def integrate_law(
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    theta0: float,
    N: float,
    sigma0: float,
    v: float = 1.0,
    samples: int = 20001,
) -> LawRun:
    """Integrate (1) under theta' = N sigma' (23) from `start_xy` with heading theta0.

    sigma0 is the start's LOS angle on the branch the law tracks (only the returned `sigma`
    depends on it). Ends at range END_RATIO r0, or when a segment's horizon passes first.
    """
    goal = np.asarray(goal_xy, dtype=np.float64)
    offset = np.asarray(start_xy, dtype=np.float64) - goal
    r0 = float(np.hypot(*offset))
    if r0 == 0.0:
        raise ValueError(f"start {start_xy} is the goal")
    segments, reached = _segments(offset, theta0, N, v, r0)
    t = np.linspace(0.0, segments[-1].end, samples)
    owner = np.clip(np.searchsorted([s.end for s in segments], t), 0, len(segments) - 1)
    state = np.empty((3, samples))
    for index, segment in enumerate(segments):
        mine = owner == index
        if not mine.any():
            continue
        local = np.clip((t[mine] - segment.start) * v / segment.scale, 0.0, segment.solution.t[-1])
        values = segment.solution.sol(local)
        state[:2, mine] = values[:2] * segment.scale
        state[2, mine] = values[2]
    theta = state[2]
    return LawRun(
        t=t,
        xy=state[:2].T + goal,
        theta=theta,
        sigma=sigma0 + (theta - theta0) / N,
        reached=reached,
    )


def distance_to_polyline(point: FloatArray, polyline: FloatArray) -> float:
    """Smallest distance from `point` (2,) to the segments of `polyline` (k, 2)."""
    start, step = polyline[:-1], np.diff(polyline, axis=0)
    offset = np.asarray(point, dtype=np.float64) - start
    length2 = np.sum(step * step, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        along = np.clip(np.sum(offset * step, axis=1) / length2, 0.0, 1.0)
    along = np.where(length2 > 0.0, along, 0.0)
    gap = offset - along[:, None] * step
    return float(np.min(np.hypot(gap[:, 0], gap[:, 1])))


def polyline_gap(path: FloatArray, reference: FloatArray, neighbours: int = 4) -> float:
    """Largest distance from a point of `path` (n, 2) to the polyline `reference` (k, 2).

    Each point is measured against the segments next to its `neighbours` nearest vertices of
    the reference (a k-d tree): exact for a densely sampled reference, whose nearest segment
    always touches one of the nearest vertices.
    """
    points = np.asarray(path, dtype=np.float64)
    vertices = np.asarray(reference, dtype=np.float64)
    count = min(neighbours, vertices.shape[0])
    _, nearest = cKDTree(vertices).query(points, k=count)
    nearest = np.asarray(nearest).reshape(points.shape[0], count)
    segments = np.clip(np.concatenate([nearest - 1, nearest], axis=1), 0, vertices.shape[0] - 2)
    start, end = vertices[segments], vertices[segments + 1]
    step = end - start
    offset = points[:, None, :] - start
    length2 = np.sum(step * step, axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        along = np.clip(np.sum(offset * step, axis=2) / length2, 0.0, 1.0)
    along = np.where(length2 > 0.0, along, 0.0)
    gap = offset - along[..., None] * step
    return float(np.max(np.min(np.hypot(gap[..., 0], gap[..., 1]), axis=1)))
