"""Tables 1 and 2 of the paper recomputed: the N of (50) whose path passes through B_i.

Section 7.4: start (50, 0), goal (50, 50), a = 0, the law satisfied at the start (35). Table 1
lists points B0, B2, B4 of a left detour, Table 2 points B1, B3, B5 of a right detour. Each has
its range r_GB and LOS angle sigma_GB from B to the goal and the N found from (50). Every printed
value is recomputed (`pronav_core.paper.predetermined.constants_through_point`), and each N is
checked by integrating the law (`integration`): the path must pass through B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pronav_bench.paper.integration import distance_to_polyline, integrate_law
from pronav_core.paper.kinematics import line_of_sight
from pronav_core.paper.predetermined import constants_through_point

START = (50.0, 0.0)
GOAL = (50.0, 50.0)
SIGMA0 = math.pi / 2
"""The start's LOS angle, the paper's [0, 2 pi) branch."""
DEVIATION = 0.0


@dataclass(frozen=True)
class PrintedRow:
    """A row as the paper prints it (strings, so that their printed digits are known)."""

    table: int
    point: str
    xy: tuple[float, float]
    r_gb: str
    sigma_gb_deg: str
    N: str | None
    """None where the extracted text lost it."""


PRINTED = (
    PrintedRow(1, "B0", (40.0, 25.0), "26.93", "68.13", None),
    PrintedRow(1, "B2", (30.0, 25.0), "32.02", "51.34", "1.814"),
    PrintedRow(1, "B4", (20.0, 25.0), "39.05", "39.81", "2.166"),
    PrintedRow(2, "B1", (60.0, 25.0), "26.93", "111.88", "4.1488"),
    PrintedRow(2, "B3", (70.0, 25.0), "32.02", "128.66", "3.679"),
    PrintedRow(2, "B5", (80.0, 25.0), "39.05", "140.19", "3.166"),
)
"""Tables 1 and 2 as the paper's text gives them. Table 1 prints two N for three points; they
are 1.814 and 2.166, which (50) gives for B2 and B4, so B0's is the lost one."""


def decimals(printed: str) -> int:
    """Digits after the point of a printed number."""
    return len(printed.split(".")[1]) if "." in printed else 0


def agrees(value: float, printed: str) -> bool:
    """Whether `value` rounds to the printed number (half a unit of its last digit)."""
    return abs(value - float(printed)) <= 0.5 * 10.0 ** -decimals(printed) + 1e-12


@dataclass(frozen=True)
class RecomputedRow:
    """One row recomputed, with the integration's evidence."""

    printed: PrintedRow
    r_gb: float
    sigma_gb_deg: float
    N: float
    """The smallest N in [1.05, 10] whose path (42) passes through B."""
    wider_roots: tuple[float, ...]
    """The other roots of (50) whose path passes through B (wider loops)."""
    side: str
    printed_polar_root: float
    """The smallest N through the point rebuilt from the printed r_GB and sigma_GB."""
    miss: float
    """Distance from B to the integrated path with N."""
    printed_miss: float | None
    """Distance from B to the integrated path with the printed N."""
    printed_closest: tuple[float, float] | None
    """The point of that path nearest to B."""
    printed_y_crossing: float | None
    """Where that path crosses the line y = y_B (x), the first time."""


def _through_polar(r_gb: float, sigma_deg: float) -> tuple[float, float]:
    sigma = math.radians(sigma_deg)
    return (GOAL[0] - r_gb * math.cos(sigma), GOAL[1] - r_gb * math.sin(sigma))


def _integrated(N: float) -> np.ndarray:
    run = integrate_law(START, GOAL, N * SIGMA0 + DEVIATION, N, SIGMA0)
    return run.xy


def _y_crossing(path: np.ndarray, y: float) -> float | None:
    above = path[:, 1] >= y
    index = np.flatnonzero(above[1:] != above[:-1])
    if index.size == 0:
        return None
    i = int(index[0])
    (x0, y0), (x1, y1) = path[i], path[i + 1]
    return float(x0 + (y - y0) * (x1 - x0) / (y1 - y0))


def recompute_row(printed: PrintedRow) -> RecomputedRow:
    """The row from the point's coordinates, and the integrated paths of our N and the paper's."""
    r_gb, sigma_gb = line_of_sight(printed.xy, GOAL)
    roots = constants_through_point(START, GOAL, printed.xy, DEVIATION, SIGMA0)
    if not roots:
        raise RuntimeError(f"no N passes through {printed.point} {printed.xy}")
    polar = _through_polar(float(printed.r_gb), float(printed.sigma_gb_deg))
    polar_roots = constants_through_point(START, GOAL, polar, DEVIATION, SIGMA0)
    point = np.asarray(printed.xy)
    miss = distance_to_polyline(point, _integrated(roots[0].N))
    printed_miss = printed_closest = printed_crossing = None
    if printed.N is not None and not agrees(roots[0].N, printed.N):
        path = _integrated(float(printed.N))
        printed_miss = distance_to_polyline(point, path)
        nearest = path[int(np.argmin(np.hypot(*(path - point).T)))]
        printed_closest = (float(nearest[0]), float(nearest[1]))
        printed_crossing = _y_crossing(path, printed.xy[1])
    return RecomputedRow(
        printed=printed,
        r_gb=float(r_gb),
        sigma_gb_deg=math.degrees(float(sigma_gb)),
        N=roots[0].N,
        wider_roots=tuple(root.N for root in roots[1:]),
        side=roots[0].side.value,
        printed_polar_root=polar_roots[0].N,
        miss=miss,
        printed_miss=printed_miss,
        printed_closest=printed_closest,
        printed_y_crossing=printed_crossing,
    )


def recompute_tables() -> tuple[RecomputedRow, ...]:
    """Every row of Tables 1 and 2, in the paper's order."""
    return tuple(recompute_row(row) for row in PRINTED)
