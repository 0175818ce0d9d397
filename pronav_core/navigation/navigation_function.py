"""A local navigation function: the cost-to-go (m) to the goal around the robot, from a scan.

The family mode of the navigator ranks the ends of its candidate paths (42) by the distance
that is left from there to the goal. A straight line ignores the obstacles in between and leads
into pockets. This module gives instead the length of the shortest 8-connected way on a coarse
grid (odometry frame, centred on the robot). Its blocked cells are those within `inflation` of
a scan return. Beyond the grid the way is taken straight to the goal (each boundary cell starts
at its distance to the goal), so a goal far away still pulls the right way. Unseen cells are
free: the function is optimistic about what the laser has not seen.

One Dijkstra run (compiled) on a grid of a few thousand cells; the navigator refreshes it a few
times per second, not at every control step.
"""

from __future__ import annotations

import functools
import heapq
import math
from dataclasses import dataclass

import numpy as np

from pronav_core.compiled import kernel, read_only, record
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
        return self.at_local(points, 0.0, 0.0, 1.0, 0.0)

    def at_local(
        self, points: FloatArray, x: float, y: float, cos_yaw: float, sin_yaw: float
    ) -> FloatArray:
        """Cost-to-go at points (..., 2) of the frame of a robot at (x, y) heading (cos_yaw,
        sin_yaw) in the odometry frame."""
        flat = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        value: FloatArray = _cost_at(self.values, self.grid, flat, x, y, cos_yaw, sin_yaw)
        return value.reshape(np.shape(points)[:-1])

    @functools.cached_property
    def grid(self) -> np.ndarray:
        """The grid's origin and cell and the goal, as a _GRID record for the kernels."""
        return record(
            _GRID,
            origin_x=self.origin[0],
            origin_y=self.origin[1],
            cell=self.cell,
            goal_x=self.goal[0],
            goal_y=self.goal[1],
        )

    def descend(self, start: tuple[float, float], distance: float) -> tuple[float, float]:
        """The point reached from `start` by `distance` (m) of steepest descent on the grid."""
        size = self.values.shape[0]
        i = min(max(round((start[0] - self.origin[0]) / self.cell), 0), size - 1)
        j = min(max(round((start[1] - self.origin[1]) / self.cell), 0), size - 1)
        i, j = _descend(self.values, i, j, max(1, round(distance / self.cell)))
        return self.origin[0] + self.cell * i, self.origin[1] + self.cell * j


_GRID = np.dtype(
    [
        ("origin_x", np.float64),
        ("origin_y", np.float64),
        ("cell", np.float64),
        ("goal_x", np.float64),
        ("goal_y", np.float64),
    ]
)
"""A CostToGo's grid as `_cost_at` takes it: the centre of cell (0, 0), the cell (m), the goal."""


@kernel("(float64[:, :], Grid, float64[:, :], float64, float64, float64, float64)", Grid=_GRID)
def _cost_at(
    values: FloatArray,
    grids: np.ndarray,
    points: FloatArray,
    frame_x: float,
    frame_y: float,
    cos_yaw: float,
    sin_yaw: float,
) -> FloatArray:
    """CostToGo.at_local for points (k, 2) (compiled): the value of the cell nearest each point
    (in the odometry frame), the straight distance to the goal off the grid (and for NaN
    points)."""
    grid = grids[0]
    origin_x, origin_y, cell = grid.origin_x, grid.origin_y, grid.cell
    goal_x, goal_y = grid.goal_x, grid.goal_y
    rows, columns = values.shape
    value = np.empty(points.shape[0])
    at_origin = frame_x == 0.0 and frame_y == 0.0 and cos_yaw == 1.0 and sin_yaw == 0.0
    for k in range(points.shape[0]):
        x, y = points[k, 0], points[k, 1]
        if not at_origin:  # the frame change of family._to_odom, to the same bits
            x, y = (
                frame_x + cos_yaw * points[k, 0] - sin_yaw * points[k, 1],
                frame_y + sin_yaw * points[k, 0] + cos_yaw * points[k, 1],
            )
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
    cells around (i, j), stopping where none is lower than the cell itself.

    Among equals the first in row order wins; off the grid counts as inf.
    """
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
        laser = record(
            _LASER_BEAMS, x=x, y=y, yaw=yaw, angle_min=beams[0], angle_increment=beams[1]
        )
        _forget_seen_through(
            self._seen, *self._origin, self.cell, laser, np.require(beams[2], np.float64)
        )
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


_LASER_BEAMS = np.dtype(
    [
        ("x", np.float64),
        ("y", np.float64),
        ("yaw", np.float64),
        ("angle_min", np.float64),
        ("angle_increment", np.float64),
    ]
)
"""The laser's pose (odometry frame) and its beams' angles (laser frame)."""


@kernel(
    f"(float64[:, :], float64, float64, float64, Laser, {read_only('float64')})",
    Laser=_LASER_BEAMS,
)
def _forget_seen_through(
    seen: FloatArray,
    origin_x: float,
    origin_y: float,
    cell: float,
    lasers: np.ndarray,
    free_ranges: FloatArray,
) -> None:
    """ObstacleMemory.update's forgetting (compiled): each remembered cell nearer the laser
    than its beam's free range, less a cell, is forgotten (-inf); cells not remembered are
    left as they are."""
    laser = lasers[0]
    x, y, yaw = laser.x, laser.y, laser.yaw
    angle_min, angle_increment = laser.angle_min, laser.angle_increment
    beams = free_ranges.size
    period = 2 * math.pi / angle_increment  # a full turn, in beams
    for i in range(seen.shape[0]):
        for j in range(seen.shape[1]):
            if seen[i, j] == -np.inf:
                continue
            dx = origin_x + cell * i - x
            dy = origin_y + cell * j - y
            beam = int(np.rint((math.atan2(dy, dx) - yaw - angle_min) / angle_increment) % period)
            free = free_ranges[beam] if beam < beams else 0.0
            if math.hypot(dx, dy) < free - cell:
                seen[i, j] = -np.inf


@dataclass(frozen=True)
class GridSettings:
    """How `cost_to_go` builds its grid, in metres.

    cell: the grid's cell; half_width: the grid spans the robot +- this. Cells within
    `inflation` of a return are blocked, and so are those up to `depth` behind it. Crossing a
    cell within `caution` of a return costs (1 + caution_cost) times its length.
    """

    cell: float
    half_width: float
    inflation: float
    depth: float = 0.0
    caution: float = 0.0
    caution_cost: float = 0.0


def cost_to_go(
    points: FloatArray,
    robot: tuple[float, float],
    goal: tuple[float, float],
    settings: GridSettings,
    remembered: ObstacleMemory | None = None,
    time: float = 0.0,
) -> CostToGo:
    """The navigation function around `robot` for scan returns `points` (k, 2), odometry frame.

    Cells near a return (or a remembered one) are blocked, and so are those just behind each
    return along its beam. The laser sees only the near face of an obstacle, which has some
    thickness: a wall seen from one side must not look like a line the way can cross just
    behind. Cells near a return cost more to cross, so the way prefers wide passages. A
    blocked cell takes the value of its best free neighbour plus one cell, so that a point
    just inside the inflation still has a finite, larger cost.
    """
    cell = settings.cell
    size = 2 * math.ceil(settings.half_width / cell) + 1
    origin = (robot[0] - cell * (size // 2), robot[1] - cell * (size // 2))
    occupied = (
        np.zeros((size, size), dtype=bool)
        if remembered is None
        else remembered.occupied(time, origin, size)
    )
    _occupy(occupied, _with_far_sides(points, robot, settings), origin, cell)
    blocked, weight = _near_returns(
        occupied, cell, settings.inflation, settings.caution, settings.caution_cost
    )
    free = ~blocked
    entry, entry_cost = _entries(free, origin, goal, cell)
    distance = _grid_distances(free, weight, entry.astype(np.int64), entry_cost)
    values = _enter_blocked(distance * cell, blocked, cell)
    return CostToGo(origin, cell, values, goal)


def _with_far_sides(
    points: FloatArray, robot: tuple[float, float], settings: GridSettings
) -> FloatArray:
    """The returns (k, 2) and, up to `depth` behind each along its beam, a point per cell."""
    if not (points.shape[0] and settings.depth > 0.0):
        return points
    cell = settings.cell
    away = points - np.array(robot)
    away /= np.maximum(np.hypot(away[:, 0], away[:, 1]), 1e-9)[:, None]
    steps = np.arange(1, math.ceil(settings.depth / cell) + 1) * cell
    return np.concatenate([points, *(points + step * away for step in steps)])


def _occupy(
    occupied: np.ndarray, points: FloatArray, origin: tuple[float, float], cell: float
) -> None:
    """Mark in `occupied` (size x size, from `origin`) the cells of the points on the grid."""
    if not points.shape[0]:
        return
    size = occupied.shape[0]
    i = np.rint((points[:, 0] - origin[0]) / cell).astype(np.intp)
    j = np.rint((points[:, 1] - origin[1]) / cell).astype(np.intp)
    keep = (i >= 0) & (i < size) & (j >= 0) & (j < size)
    occupied[i[keep], j[keep]] = True


def _entries(
    free: np.ndarray, origin: tuple[float, float], goal: tuple[float, float], cell: float
) -> tuple[np.ndarray, FloatArray]:
    """Where the way enters the grid (flat indices) and at what cost (cells): the goal's cell
    if it is on the grid and free, else every free border cell at its distance to the goal."""
    size = free.shape[0]
    goal_i = round((goal[0] - origin[0]) / cell)
    goal_j = round((goal[1] - origin[1]) / cell)
    if 0 <= goal_i < size and 0 <= goal_j < size and free[goal_i, goal_j]:
        return np.array([goal_i * size + goal_j]), np.zeros(1)
    border = np.zeros((size, size), dtype=bool)
    border[[0, -1], :] = True
    border[:, [0, -1]] = True
    entry = np.flatnonzero(border & free)
    entry_x = origin[0] + cell * np.arange(size)[entry // size]
    entry_y = origin[1] + cell * np.arange(size)[entry % size]
    return entry, np.hypot(entry_x - goal[0], entry_y - goal[1]) / cell


@kernel("(boolean[:, :], float64, float64, float64, float64)")
def _near_returns(
    occupied: np.ndarray, cell: float, inflation: float, caution: float, caution_cost: float
) -> tuple[np.ndarray, FloatArray]:
    """cost_to_go's blocked cells and the weight of each cell (compiled).

    A cell is blocked nearer an occupied cell than `inflation` (m, centre to centre). Its
    weight is 1 + caution_cost nearer one than `caution`, else 1. These are the Euclidean
    distance transform's values, taken only within reach of the occupied cells, which is all
    these thresholds need.
    """
    rows, columns = occupied.shape
    reach = math.ceil(max(inflation, caution) / cell)
    nearest = np.full((rows, columns), np.inf)  # squared distance (cells) to an occupied cell
    for i in range(rows):
        for j in range(columns):
            if not occupied[i, j]:
                continue
            for n_i in range(max(i - reach, 0), min(i + reach + 1, rows)):
                for n_j in range(max(j - reach, 0), min(j + reach + 1, columns)):
                    squared = float((n_i - i) ** 2 + (n_j - j) ** 2)
                    nearest[n_i, n_j] = min(nearest[n_i, n_j], squared)
    blocked = np.empty((rows, columns), dtype=np.bool_)
    weight = np.empty((rows, columns))
    for i in range(rows):
        for j in range(columns):
            clearance = math.sqrt(nearest[i, j]) * cell
            blocked[i, j] = clearance < inflation
            weight[i, j] = 1.0 + caution_cost if clearance < caution else 1.0
    return blocked, weight


@kernel("(float64[:, :], boolean[:, :], float64)")
def _enter_blocked(values: FloatArray, blocked: np.ndarray, cell: float) -> FloatArray:
    """The values with each blocked cell's replaced by its best free neighbour's (3 x 3) plus
    one cell (compiled): a point just inside the inflation still has a finite, larger cost."""
    rows, columns = values.shape
    entered = values.copy()
    for i in range(rows):
        for j in range(columns):
            if not blocked[i, j]:
                continue
            best = np.inf
            for n_i in range(max(i - 1, 0), min(i + 2, rows)):
                for n_j in range(max(j - 1, 0), min(j + 2, columns)):
                    if not blocked[n_i, n_j]:
                        best = min(best, values[n_i, n_j])
            entered[i, j] = best + cell
    return entered
