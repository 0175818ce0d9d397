"""Reference for the tests: numerical integration of the unicycle (1) under the law (19).

The law is integrated in its differential form: theta' = w = N sigma' (23), with sigma' taken
from the Cartesian positions, sigma' = d/dt atan2(yG - y, xG - x), and theta(t0) = N sigma0 + a
(35). Nothing of (17)-(18), (22) or (42) is used. The unwrapped LOS angle is (theta - a) / N.

Zoom: (1) under (19) is invariant under (x - xG, y - yG, t) -> k (x - xG, y - yG, t), so the
integration restarts in rescaled units each time the range has fallen tenfold. Float64
time then keeps resolving the approach, which for small M = N - 1 ends at ranges like 1e-100 r0
before the LOS angle settles (x = theta - sigma shrinks like (r / r0)^M, from (44)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

RTOL = 1e-11
ATOL = 1e-13
ZOOM = 0.1
MAX_STEP = 0.05
"""Both in units of the segment's starting range (speed 1): a step shorter than the time spent
within ZOOM of the goal cannot step over the zoom event, even on a path through the goal."""
MAX_SEGMENTS = 2000
SEGMENT_HORIZON = 1e4


@dataclass(frozen=True)
class Integrated:
    """Samples of an integrated run, in the goal-centred plane frame (goal at the origin)."""

    t: NDArray[np.float64]
    xy: NDArray[np.float64]
    theta: NDArray[np.float64]
    settled: bool
    """The run ended because x = theta - sigma came within `settle` of some 2 pi m."""

    @property
    def r(self) -> NDArray[np.float64]:
        return np.hypot(self.xy[:, 0], self.xy[:, 1])


def integrate_law(
    r0: float,
    sigma0: float,
    N: float,
    a: float,
    v: float = 1.0,
    settle: float = 1e-7,
    duration: float | None = None,
    max_segments: int = MAX_SEGMENTS,
    dense_samples: int = 2001,
) -> Integrated:
    """Integrate from the start at range r0 and unwrapped LOS angle sigma0 (goal at the origin).

    Ends when x = theta - sigma (from the unwrapped sigma = (theta - a) / N) is within `settle`
    of a multiple of 2 pi with cos x > 0 (N > 1), after `max_segments` zooms (N = 1 always ends
    so), or, when `duration` is given, at that time (no zoom; `dense_samples` evenly spaced).
    """
    theta = N * sigma0 + a
    position = -r0 * np.array([math.cos(sigma0), math.sin(sigma0)])

    def rates(_: float, state: NDArray[np.float64]) -> list[float]:
        x, y, heading = state
        c, s = math.cos(heading), math.sin(heading)
        # sigma = atan2(-y, -x) with the goal at the origin: sigma' = (x y' - y x') / r^2
        return [c, s, N * (x * s - y * c) / (x * x + y * y)]

    def offset_settled(_: float, state: NDArray[np.float64]) -> float:
        x = float(state[2] - (state[2] - a) / N)
        return abs(x - 2.0 * math.pi * round(x / (2.0 * math.pi))) - settle

    offset_settled.terminal = True  # type: ignore[attr-defined]
    offset_settled.direction = -1  # type: ignore[attr-defined]

    if duration is not None:
        solution = solve_ivp(
            rates,
            (0.0, duration / (r0 / v)),
            [*position / r0, theta],
            method="DOP853",
            rtol=RTOL,
            atol=ATOL,
            dense_output=True,
        )
        t = np.linspace(0.0, solution.t[-1], dense_samples)
        state = solution.sol(t)
        return Integrated(t * r0 / v, state[:2].T * r0, state[2], settled=False)

    def zoomed(_: float, state: NDArray[np.float64]) -> float:
        return math.hypot(state[0], state[1]) - ZOOM

    zoomed.terminal = True  # type: ignore[attr-defined]
    zoomed.direction = -1  # type: ignore[attr-defined]

    pursuit = N == 1.0  # x = a for ever: no settling, only zooms
    if not pursuit and offset_settled(0.0, np.array([*position, theta])) <= 0.0:
        raise ValueError(f"x0 = {theta - sigma0} is within settle = {settle} of 2 pi m already")
    times, points, headings = [], [], []
    elapsed = 0.0
    for _ in range(max_segments):
        scale = float(np.hypot(*position))
        solution = solve_ivp(
            rates,
            (0.0, SEGMENT_HORIZON),
            [*position / scale, theta],
            method="DOP853",
            max_step=MAX_STEP,
            rtol=RTOL,
            atol=ATOL,
            events=[zoomed] if pursuit else [zoomed, offset_settled],
        )
        times.append(elapsed + solution.t * scale / v)
        points.append(solution.y[:2].T * scale)
        headings.append(solution.y[2])
        elapsed = float(times[-1][-1])
        position, theta = points[-1][-1], float(headings[-1][-1])
        settled = not pursuit and solution.t_events[1].size > 0
        if settled or solution.status != 1:
            break
    x_end = theta - (theta - a) / N
    return Integrated(
        np.concatenate(times),
        np.concatenate(points),
        np.concatenate(headings),
        settled=settled and math.cos(x_end) > 0.0,
    )


def unwrapped_los(run: Integrated, N: float, a: float) -> NDArray[np.float64]:
    """sigma = (theta - a) / N: the LOS angle the law tracks (continuous by construction)."""
    sigma: NDArray[np.float64] = (run.theta - a) / N
    return sigma
