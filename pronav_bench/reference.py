"""Reference path of a world: the shortest collision-free path of the robot's centre on a grid.

Obstacles (circles and polygons) are inflated by the robot's radius and rasterized on a grid
around start, goal and obstacles. The shortest 8-connected path between the start cell and the
goal cell (Dijkstra) is shortened by pulling the string: each vertex is joined to the farthest
later vertex it sees through free cells. That is the reference, within a cell or so of the true
shortest path, so a relative path length near 1 is as good as it gets.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.path import Path as MplPath
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from pronav_core.types import FloatArray
from sim_node.world import World

MAX_GRID_SIDE = 400  # cells along the longer side of the grid
FINEST_CELL = 0.05  # m
PADDING = 2.0  # m around start, goal and obstacles


def occupancy(world: World, inflation: float, xs: FloatArray, ys: FloatArray) -> np.ndarray:
    """Boolean occupancy (len(xs), len(ys)) of cell centres within `inflation` of an obstacle."""
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    points = np.column_stack((gx.ravel(), gy.ravel()))
    blocked = np.zeros(points.shape[0], dtype=bool)
    for x, y, r in world.circles:  # a loop over obstacles, each vectorized over all cells
        blocked |= np.hypot(points[:, 0] - x, points[:, 1] - y) < r + inflation
    for polygon in world.polygons:
        vertices = np.asarray(polygon, dtype=np.float64)
        blocked |= MplPath(vertices).contains_points(points)
        starts = vertices
        ends = np.roll(vertices, -1, axis=0)
        for start, end in zip(starts, ends, strict=True):
            edge = end - start
            along = np.clip(((points - start) @ edge) / float(edge @ edge), 0.0, 1.0)
            nearest = start + along[:, None] * edge
            blocked |= np.hypot(*(points - nearest).T) < inflation
    return blocked.reshape(gx.shape)


def shortest_path(world: World, robot: str | None = None) -> tuple[float, FloatArray] | None:
    """(length, path (k, 2)) of the shortest grid path from the robot's start to its goal.

    None when the robot has no goal or no path exists.
    """
    spec = world.robot(robot)
    if spec.goal is None:
        return None
    start = np.array([spec.pose.x, spec.pose.y])
    goal = np.array([spec.goal.x, spec.goal.y])
    extent = [start, goal]
    if world.circles.size:
        centres, radii = world.circles[:, :2], world.circles[:, 2:]
        extent += [centres - radii, centres + radii]
    extent += [np.asarray(p, dtype=np.float64) for p in world.polygons]
    corners = np.vstack([np.atleast_2d(e) for e in extent])
    low = np.maximum(corners.min(axis=0), np.minimum(start, goal) - PADDING) - PADDING
    high = np.minimum(corners.max(axis=0), np.maximum(start, goal) + PADDING) + PADDING
    cell = max(FINEST_CELL, float(np.max(high - low)) / MAX_GRID_SIDE)
    xs = np.arange(low[0], high[0] + cell, cell)
    ys = np.arange(low[1], high[1] + cell, cell)
    free = ~occupancy(world, spec.radius, xs, ys)
    shape = free.shape

    def cell_of(point: FloatArray) -> int:
        i = int(np.clip(round((point[0] - xs[0]) / cell), 0, shape[0] - 1))
        j = int(np.clip(round((point[1] - ys[0]) / cell), 0, shape[1] - 1))
        return int(i * shape[1] + j)

    source, target = cell_of(start), cell_of(goal)
    free_flat = free.ravel().copy()
    free_flat[[source, target]] = True
    index = np.arange(free_flat.size).reshape(shape)
    rows, cols, weights = [], [], []
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        j0, j1 = max(0, -dj), shape[1] - max(0, dj)
        a = index[: shape[0] - di, j0:j1]
        b = index[di:, j0 + dj : j1 + dj]
        ok = free_flat[a.ravel()] & free_flat[b.ravel()]
        rows.append(a.ravel()[ok])
        cols.append(b.ravel()[ok])
        weights.append(np.full(int(ok.sum()), cell * math.hypot(di, dj)))
    n = free_flat.size
    graph = coo_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()
    distances, predecessors = dijkstra(
        graph, directed=False, indices=source, return_predecessors=True
    )
    if not math.isfinite(distances[target]):
        return None
    chain = [target]
    while chain[-1] != source:
        chain.append(int(predecessors[chain[-1]]))
    cells = np.array(chain[::-1])
    path = np.column_stack((xs[cells // shape[1]], ys[cells % shape[1]]))
    path[0], path[-1] = start, goal
    path = _pull_string(path, free_flat.reshape(shape), xs[0], ys[0], cell)
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    return length, path


def _pull_string(
    path: FloatArray, free: np.ndarray, x0: float, y0: float, cell: float
) -> FloatArray:
    """Shortcut a grid path: from each kept vertex, jump to the farthest vertex in free sight."""
    kept = [0]
    samples = np.linspace(0.0, 1.0, max(2, int(np.ceil(np.max(np.ptp(path, axis=0)) / cell * 3))))
    while kept[-1] < len(path) - 1:
        here = path[kept[-1]]
        later = path[kept[-1] + 1 :]
        points = here + samples[None, :, None] * (later - here)[:, None, :]  # (j, s, 2)
        i = np.clip(np.rint((points[..., 0] - x0) / cell).astype(int), 0, free.shape[0] - 1)
        j = np.clip(np.rint((points[..., 1] - y0) / cell).astype(int), 0, free.shape[1] - 1)
        visible = free[i, j].all(axis=1)
        visible[0] = True  # the next grid vertex is always reachable
        kept.append(kept[-1] + 1 + int(np.nonzero(visible)[0].max()))
    return path[kept]
