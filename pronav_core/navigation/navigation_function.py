"""A local navigation function: the cost-to-go (m) to the goal around the robot, from a scan.

The family mode of the navigator ranks the ends of its candidate paths (42) by the distance
that is left from there to the goal. A straight line ignores the obstacles in between and leads
into pockets; this module gives instead the length of the shortest 8-connected way on a coarse
grid (odometry frame, centred on the robot) whose blocked cells are those within `inflation` of
a scan return. Beyond the grid the way is taken straight to the goal (each boundary cell starts
at its distance to the goal), so a goal far away still pulls the right way. Unseen cells are
free: the function is optimistic about what the laser has not seen.

One Dijkstra run (compiled) on a grid of a few thousand cells; the navigator refreshes it a few
times per second, not at every control step.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pronav_core.compiled import kernel
from pronav_core.types import FloatArray

_DIAGONAL = math.sqrt(2.0)


@kernel("(boolean[:, :], float64[:, :], int64[:], float64[:])")
def _grid_distances(
    free: np.ndarray, weight: FloatArray, entry: np.ndarray, entry_cost: FloatArray
) -> FloatArray:
    """Dijkstra on the 8-connected grid of `free` cells (compiled): the shortest way (in cells)
    from any entry cell (flat indices, each entered at its entry_cost) to every cell, inf where
    none. A step costs its length (1 or sqrt 2) times the mean `weight` of its two cells."""
    rows, columns = free.shape
    distance = np.full((rows, columns), np.inf)
    # a binary heap of (distance, flat index), nearest first; numba types it by a first item
    queue = [(0.0, 0)]
    queue.pop()
    for k in range(entry.size):
        index, cost = entry[k], entry_cost[k]
        i, j = index // columns, index % columns
        if cost < distance[i, j]:
            distance[i, j] = cost
            heapq.heappush(queue, (cost, index))
    while queue:
        here, index = heapq.heappop(queue)
        i, j = index // columns, index % columns
        if here > distance[i, j]:
            continue  # an older, longer entry of a cell already settled
        for d_i in range(-1, 2):
            for d_j in range(-1, 2):
                n_i, n_j = i + d_i, j + d_j
                if (d_i == 0 and d_j == 0) or not (0 <= n_i < rows and 0 <= n_j < columns):
                    continue
                if not free[n_i, n_j]:
                    continue
                length = _DIAGONAL if d_i != 0 and d_j != 0 else 1.0
                there = here + length * (0.5 * (weight[i, j] + weight[n_i, n_j]))
                if there < distance[n_i, n_j]:
                    distance[n_i, n_j] = there
                    heapq.heappush(queue, (there, n_i * columns + n_j))
    return distance


@dataclass(frozen=True)
class CostToGo:
    """Cost-to-go values (m) on a square grid of the odometry frame.

    values[i, j] belongs to the cell centred at origin + cell * (i, j) (x along i, y along j);
    inf where the goal cannot be reached from.
    """

    origin: tuple[float, float]
    cell: float
    values: FloatArray
    goal: tuple[float, float]

    def at(self, points: FloatArray) -> FloatArray:
        """Cost-to-go at points (..., 2) of the odometry frame; straight to the goal off-grid."""
        flat = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        value: FloatArray = _cost_at(
            self.values, self.origin[0], self.origin[1], self.cell, *self.goal, flat
        ).reshape(np.shape(points)[:-1])
        return value

    def descend(self, start: tuple[float, float], distance: float) -> tuple[float, float]:
        """The point reached from `start` by `distance` (m) of steepest descent on the grid."""
        size = self.values.shape[0]
        i = min(max(round((start[0] - self.origin[0]) / self.cell), 0), size - 1)
        j = min(max(round((start[1] - self.origin[1]) / self.cell), 0), size - 1)
        i, j = _descend(self.values, i, j, max(1, round(distance / self.cell)))
        return self.origin[0] + self.cell * i, self.origin[1] + self.cell * j


@kernel("(float64[:, :], float64, float64, float64, float64, float64, float64[:, :])")
def _cost_at(
    values: FloatArray,
    origin_x: float,
    origin_y: float,
    cell: float,
    goal_x: float,
    goal_y: float,
    points: FloatArray,
) -> FloatArray:
    """CostToGo.at for points (k, 2) (compiled): the value of the cell nearest each point, the
    straight distance to the goal off the grid (and for NaN points)."""
    rows, columns = values.shape
    value = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        x, y = points[k, 0], points[k, 1]
        i = np.rint((x - origin_x) / cell)
        j = np.rint((y - origin_y) / cell)
        if 0 <= i < rows and 0 <= j < columns:  # False for NaN too
            value[k] = values[int(i), int(j)]
        else:
            value[k] = math.hypot(x - goal_x, y - goal_y)
    return value


@kernel("(float64[:, :], int64, int64, int64)")
def _descend(values: FloatArray, i: int, j: int, steps: int) -> tuple[int, int]:
    """CostToGo.descend's cells (compiled): up to `steps` moves to the lowest of the 3 x 3
    cells around (i, j) (the first in row order among equals; off the grid counts as inf),
    stopping where none is lower than the cell itself."""
    rows, columns = values.shape
    for _ in range(steps):
        best_i, best_j, lowest = i, j, np.inf
        for d_i in range(-1, 2):
            for d_j in range(-1, 2):
                n_i, n_j = i + d_i, j + d_j
                value = values[n_i, n_j] if 0 <= n_i < rows and 0 <= n_j < columns else np.inf
                if value < lowest:
                    best_i, best_j, lowest = n_i, n_j, value
        if not lowest < values[i, j]:
            break  # at the goal or in a minimum
        i, j = best_i, best_j
    return i, j


class ObstacleMemory:
    """Cells of the odometry frame where scans saw an obstacle, and when, for `memory` seconds.

    A reactive cost-to-go forgets what the laser no longer sees and sends the robot back into
    the pocket it has just left; remembering the returns for a while prevents that. A cell that
    a later scan sees through (its beam reaches farther) is forgotten at once, so that a person
    who walked away leaves no ghost. A square grid of `cell`, re-centred when the robot nears
    its edge (what falls off is forgotten).
    """

    def __init__(self, cell: float, half_width: float, memory: float) -> None:
        self.cell = cell
        self.size = 2 * math.ceil(half_width / cell) + 1
        self.memory = memory
        self._origin: tuple[float, float] | None = None
        self._seen = np.full((self.size, self.size), -np.inf)

    def _recentre(self, x: float, y: float) -> None:
        half = self.cell * (self.size // 2)
        if self._origin is None:
            self._origin = (x - half, y - half)
            return
        shift_i = round((x - half - self._origin[0]) / self.cell)
        shift_j = round((y - half - self._origin[1]) / self.cell)
        if max(abs(shift_i), abs(shift_j)) < self.size // 4:
            return
        moved = np.full_like(self._seen, -np.inf)
        if max(abs(shift_i), abs(shift_j)) < self.size:  # else all of it falls off the grid
            src_i = slice(max(shift_i, 0), self.size + min(shift_i, 0))
            dst_i = slice(max(-shift_i, 0), self.size + min(-shift_i, 0))
            src_j = slice(max(shift_j, 0), self.size + min(shift_j, 0))
            dst_j = slice(max(-shift_j, 0), self.size + min(-shift_j, 0))
            moved[dst_i, dst_j] = self._seen[src_i, src_j]
        self._seen = moved
        self._origin = (
            self._origin[0] + shift_i * self.cell,
            self._origin[1] + shift_j * self.cell,
        )

    def update(
        self,
        time: float,
        robot: tuple[float, float, float],
        points: FloatArray,
        beams: tuple[float, float, FloatArray],
    ) -> None:
        """Forget the cells the scan sees through, remember those of its returns (odom frame).

        robot: the pose (odom frame) the beams start from, the laser's; beams: (angle_min,
        angle_increment, free range per beam) in its frame.
        """
        x, y, yaw = robot
        self._recentre(x, y)
        assert self._origin is not None
        centres_x = self._origin[0] + self.cell * np.arange(self.size)
        centres_y = self._origin[1] + self.cell * np.arange(self.size)
        dx = centres_x[:, None] - x
        dy = centres_y[None, :] - y
        beam = np.rint((np.arctan2(dy, dx) - yaw - beams[0]) / beams[1]) % (2 * math.pi / beams[1])
        beam = beam.astype(np.intp)
        free_range = np.where(
            beam < beams[2].size, beams[2][np.minimum(beam, beams[2].size - 1)], 0.0
        )
        self._seen[np.hypot(dx, dy) < free_range - self.cell] = -np.inf
        i = np.rint((points[:, 0] - self._origin[0]) / self.cell).astype(np.intp)
        j = np.rint((points[:, 1] - self._origin[1]) / self.cell).astype(np.intp)
        keep = (i >= 0) & (i < self.size) & (j >= 0) & (j < self.size)
        self._seen[i[keep], j[keep]] = time

    def occupied(self, time: float, origin: tuple[float, float], size: int) -> np.ndarray:
        """The remembered cells (bool, size x size) of the square grid starting at `origin`."""
        out = np.zeros((size, size), dtype=bool)
        if self._origin is None:
            return out
        off_i = round((origin[0] - self._origin[0]) / self.cell)
        off_j = round((origin[1] - self._origin[1]) / self.cell)
        src_i = slice(max(off_i, 0), min(off_i + size, self.size))
        src_j = slice(max(off_j, 0), min(off_j + size, self.size))
        dst_i = slice(src_i.start - off_i, src_i.stop - off_i)
        dst_j = slice(src_j.start - off_j, src_j.stop - off_j)
        if src_i.stop > src_i.start and src_j.stop > src_j.start:
            out[dst_i, dst_j] = time - self._seen[src_i, src_j] < self.memory
        return out


def cost_to_go(
    points: FloatArray,
    robot: tuple[float, float],
    goal: tuple[float, float],
    *,
    cell: float,
    half_width: float,
    inflation: float,
    depth: float = 0.0,
    caution: float = 0.0,
    caution_cost: float = 0.0,
    remembered: ObstacleMemory | None = None,
    time: float = 0.0,
) -> CostToGo:
    """The navigation function around `robot` for scan returns `points` (k, 2), odometry frame.

    Cells within `inflation` (m) of a return (or of a remembered one) are blocked, and so are
    those up to `depth` (m) behind each return along its beam: the laser sees only the near face
    of an obstacle, which has some thickness (a wall seen from one side must not look like a
    line the way can cross just behind). Crossing a cell within `caution` (m) of a return costs
    (1 + caution_cost) times its length, so the way prefers wide passages. A blocked cell takes
    the value of its best free neighbour plus one cell, so that a point just inside the
    inflation still has a finite, larger cost instead of none.
    """
    size = 2 * math.ceil(half_width / cell) + 1
    origin = (robot[0] - cell * (size // 2), robot[1] - cell * (size // 2))
    occupied = (
        np.zeros((size, size), dtype=bool)
        if remembered is None
        else remembered.occupied(time, origin, size)
    )
    if points.shape[0] and depth > 0.0:
        away = points - np.array(robot)
        away /= np.maximum(np.hypot(away[:, 0], away[:, 1]), 1e-9)[:, None]
        steps = np.arange(1, math.ceil(depth / cell) + 1) * cell
        points = np.concatenate([points, *(points + step * away for step in steps)])
    if points.shape[0]:
        i = np.rint((points[:, 0] - origin[0]) / cell).astype(np.intp)
        j = np.rint((points[:, 1] - origin[1]) / cell).astype(np.intp)
        keep = (i >= 0) & (i < size) & (j >= 0) & (j < size)
        occupied[i[keep], j[keep]] = True
    clearance = (
        ndimage.distance_transform_edt(~occupied) * cell
        if occupied.any()
        else np.full((size, size), np.inf)
    )
    blocked = clearance < inflation
    free = ~blocked
    # cells within `caution` of a return cost more to cross: narrow gaps are a last resort
    weight = np.where(clearance < caution, 1.0 + caution_cost, 1.0)
    # the way enters the grid where the way to the goal starts
    goal_i = round((goal[0] - origin[0]) / cell)
    goal_j = round((goal[1] - origin[1]) / cell)
    if 0 <= goal_i < size and 0 <= goal_j < size and free[goal_i, goal_j]:
        entry = np.array([goal_i * size + goal_j])
        entry_cost = np.zeros(1)
    else:
        border = np.zeros((size, size), dtype=bool)
        border[[0, -1], :] = True
        border[:, [0, -1]] = True
        entry = np.flatnonzero(border & free)
        cells_x = origin[0] + cell * np.arange(size)
        cells_y = origin[1] + cell * np.arange(size)
        gx, gy = np.meshgrid(cells_x, cells_y, indexing="ij")
        entry_cost = np.hypot(gx.ravel()[entry] - goal[0], gy.ravel()[entry] - goal[1]) / cell
    distance = _grid_distances(free, weight, entry.astype(np.int64), entry_cost)
    values = distance * cell
    if blocked.any():
        nearest_free = ndimage.minimum_filter(np.where(blocked, np.inf, values), size=3) + cell
        values = np.where(blocked, nearest_free, values)
    return CostToGo(origin, cell, values, goal)
