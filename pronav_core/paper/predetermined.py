"""Predetermined path (50), Section 6.2: the navigation constant that makes the path through B.

Frame: plane frame; LOS angles are from a point to the goal. With M = N - 1, a point B at range
r_GB and LOS angle sigma_GB from the goal is on the path (42) from (r_GR0, sigma_GR0) iff

    M ln(r_GB / r_GR0) = ln( sin(M sigma_GB + a) / sin(M sigma_GR0 + a) )        (50)

for a branch sigma_GB + 2 pi k that the LOS angle really sweeps on its way from sigma_GR0 to the
final LOS angle. On that way x = M sigma + a moves monotonically to its equilibrium and sin x keeps
its sign, so that is the condition. (50) has other roots (wrong branch, or past the final LOS
angle); they are discarded.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from pronav_core.angles import TWO_PI
from pronav_core.errors import DegenerateGeometryError, NavigationConstantError
from pronav_core.paper.closed_form import (
    final_los_angle,
    initial_offset,
    path_length,
    start_line_of_sight,
)
from pronav_core.paper.kinematics import line_of_sight
from pronav_core.types import BoolArray, FloatArray

DEFAULT_N_MIN = 1.05
DEFAULT_N_MAX = 10.0
_GRID_POINTS = 4000


class Side(enum.Enum):
    """Side of the detour, seen from the start looking at the goal."""

    LEFT = "left"
    """The LOS angle decreases (sin x0 > 0): the robot passes the goal's line on the left."""
    RIGHT = "right"
    """The LOS angle increases (sin x0 < 0)."""
    STRAIGHT = "straight"
    """sigma0 = 0 and a = 0 (mod 2 pi): x0 = 0 for every N, the path is the segment to the goal."""


@dataclass(frozen=True)
class PathThroughPoint:
    """A root of (50) whose path really passes through B."""

    N: float
    a: float
    side: Side
    sigma_through: float
    """The unwrapped LOS angle B -> goal where the path meets B (the branch of sigma_GB)."""
    final_los: float
    path_length: float


def detour_side(sigma0: ArrayLike, N: ArrayLike, a: ArrayLike) -> FloatArray:
    """+1 for a right detour (the LOS angle increases, sin x0 < 0), -1 for a left one, 0 on
    the straight line, from (22): r sigma' = -v sin(M sigma + a)."""
    side: FloatArray = -np.sign(np.sin(initial_offset(sigma0, N, a)))
    return side


def _residual(
    M: FloatArray, sigma_b: FloatArray, log_ratio: float, sigma0: float, a: float
) -> FloatArray:
    """(50) as g(M) = M ln(r_GB / r_GR0) - ln|sin(M sigma_GB + a)| + ln|sin(M sigma_GR0 + a)|."""
    with np.errstate(divide="ignore", invalid="ignore"):
        residual: FloatArray = (
            M * log_ratio
            - np.log(np.abs(np.sin(M * sigma_b + a)))
            + np.log(np.abs(np.sin(M * sigma0 + a)))
        )
    return residual


def _sweeps(M: FloatArray, sigma_b: FloatArray, sigma0: float, a: float) -> BoolArray:
    """Whether the LOS angle passes sigma_b strictly between sigma0 and the final LOS angle."""
    final = final_los_angle(sigma0, M + 1.0, a)
    low, high = np.minimum(sigma0, final), np.maximum(sigma0, final)
    inside: BoolArray = (sigma_b > low) & (sigma_b < high)
    return inside


def _straight_through(
    r0: float, r_b: float, sigma_b: float, a: float, n_min: float
) -> list[PathThroughPoint]:
    """Every N gives the segment start -> goal; B is on it iff it lies on the LOS, nearer."""
    on_segment = math.isclose(math.sin(sigma_b), 0.0, abs_tol=1e-12) and math.cos(sigma_b) > 0.0
    if not (on_segment and r_b < r0):
        return []
    return [
        PathThroughPoint(
            N=n_min, a=a, side=Side.STRAIGHT, sigma_through=0.0, final_los=0.0, path_length=r0
        )
    ]


def _brackets(
    n_min: float, n_max: float, log_ratio: float, start_sigma: float, base: float, a: float
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """The grid of M = N - 1, the branches base + 2 pi k the LOS could sweep, and where (50)'s
    residual changes sign between neighbours of the grid (branches, grid - 1)."""
    M_grid = np.linspace(max(n_min - 1.0, 1e-6), n_max - 1.0, _GRID_POINTS)
    sweep = math.pi / M_grid[0]
    k = np.arange(
        math.floor((start_sigma - sweep - base) / TWO_PI),
        math.ceil((start_sigma + sweep - base) / TWO_PI) + 1,
    )
    branches = base + TWO_PI * k
    M_mesh, sigma_mesh = np.meshgrid(M_grid, branches)
    residual = _residual(M_mesh, sigma_mesh, log_ratio, start_sigma, a)
    valid = _sweeps(M_mesh, sigma_mesh, start_sigma, a) & np.isfinite(residual)
    bracket = valid[:, :-1] & valid[:, 1:] & (np.sign(residual[:, :-1]) != np.sign(residual[:, 1:]))
    return M_grid, branches, bracket


def constants_through_point(
    start_xy: ArrayLike,
    goal_xy: ArrayLike,
    through_xy: ArrayLike,
    a: float = 0.0,
    sigma0: float | None = None,
    n_min: float = DEFAULT_N_MIN,
    n_max: float = DEFAULT_N_MAX,
) -> list[PathThroughPoint]:
    """Every N in [n_min, n_max] whose path (42) from start passes through B (50), smallest first.

    sigma0 is the start's LOS angle on the branch the law uses, as in
    `closed_form.start_line_of_sight` (default: atan2 in [0, 2 pi), the paper's convention).
    The roots are bracketed on a grid of N and refined by Brent's method; each branch
    sigma_GB + 2 pi k that the LOS could sweep is tried.
    """
    if n_min < 1.0:
        raise NavigationConstantError(n_min)
    if not n_max > n_min:
        raise ValueError(f"n_max = {n_max} must be > n_min = {n_min}")
    r0, start_sigma = start_line_of_sight(start_xy, goal_xy, sigma0)
    r_b, sigma_b_atan = line_of_sight(through_xy, goal_xy)
    if r_b == 0.0:
        raise DegenerateGeometryError(f"point {through_xy!r} must differ from goal {goal_xy!r}")
    if start_sigma == 0.0 and math.sin(a) == 0.0 and math.cos(a) > 0.0:
        return _straight_through(r0, float(r_b), float(sigma_b_atan), a, n_min)
    log_ratio = float(np.log(r_b / r0))
    M_grid, branches, bracket = _brackets(
        n_min, n_max, log_ratio, start_sigma, float(sigma_b_atan), a
    )
    roots: list[PathThroughPoint] = []
    for row, column in zip(*np.nonzero(bracket), strict=True):
        sigma_b = float(branches[row])

        def g(M: float, sigma_b: float = sigma_b) -> float:
            return float(_residual(np.asarray(M), np.asarray(sigma_b), log_ratio, start_sigma, a))

        M_root = float(brentq(g, M_grid[column], M_grid[column + 1], xtol=1e-13, rtol=1e-13))
        if not (
            bool(_sweeps(np.asarray(M_root), np.asarray(sigma_b), start_sigma, a))
            and abs(g(M_root)) < 1e-8
        ):
            continue
        N_root = M_root + 1.0
        roots.append(
            PathThroughPoint(
                N=N_root,
                a=a,
                side=Side.RIGHT if detour_side(start_sigma, N_root, a) > 0 else Side.LEFT,
                sigma_through=sigma_b,
                final_los=float(final_los_angle(start_sigma, N_root, a)),
                path_length=float(path_length(r0, start_sigma, N_root, a)),
            )
        )
    return sorted(roots, key=lambda root: root.N)
