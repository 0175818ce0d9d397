"""Polar histogram (51), Section 6.3: which directions the obstacles block, which are free.

Frame: directions are LOS angles from the robot in the plane frame, radians. Two forms:
`obstacle_histogram` is the paper's, p_i for one heading and each obstacle (P = sum p_i);
`sector_histogram` evaluates it over every direction at once, in equal sectors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pronav_core.paper.kinematics import line_of_sight
from pronav_core.paper.obstacles import Circles, on_collision_course, tangent_cones
from pronav_core.types import FloatArray


def obstacle_histogram(
    heading: ArrayLike, sigma_lo: ArrayLike, sigma_hi: ArrayLike
) -> NDArray[np.int64]:
    """(51): p_i = 1 when the heading lies in [sigma_i1, sigma_i2], else 0, for each obstacle;
    P = p.sum() counts the obstacles on a collision course."""
    return on_collision_course(heading, sigma_lo, sigma_hi).astype(np.int64)


@dataclass(frozen=True)
class SectorHistogram:
    """Counts of obstacles whose cone overlaps each sector of directions.

    centres (s,): sector centre directions, -pi + (j + 1/2) width; counts (s,): P per sector.
    """

    centres: FloatArray
    width: float
    counts: NDArray[np.int64]


def sector_histogram(
    robot_xy: ArrayLike,
    circles: Circles,
    sectors: int = 72,
    active_range: float = math.inf,
) -> SectorHistogram:
    """(51) over all directions: P of each sector counts the circles in the active region
    (edge within active_range of the robot, r_i - d < r0) whose cone of collision (46) overlaps
    the sector. A sector counted zero is free."""
    if sectors < 1:
        raise ValueError(f"sectors = {sectors} must be >= 1")
    width = 2.0 * math.pi / sectors
    centres: FloatArray = -math.pi + width * (np.arange(sectors, dtype=np.float64) + 0.5)
    r, _ = line_of_sight(robot_xy, circles.centres)
    active = r - circles.radii < active_range
    low, high = tangent_cones(robot_xy, circles)
    widened_low, widened_high = low - 0.5 * width, high + 0.5 * width
    overlap = on_collision_course(centres[:, None], widened_low[active], widened_high[active])
    return SectorHistogram(centres, width, np.sum(overlap, axis=1).astype(np.int64))


def free_directions(histogram: SectorHistogram) -> FloatArray:
    """Centre directions of the sectors no obstacle touches (P = 0): candidates for G1."""
    free: FloatArray = histogram.centres[histogram.counts == 0]
    return free
