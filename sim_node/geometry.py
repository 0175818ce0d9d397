"""Distances from a point to the world's obstacles: circles and polygons (as edges).

All inputs are in the world (odometry) frame; arrays in, arrays out, vectorized over obstacles.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pronav_core.types import FloatArray


def distance_to_circles(point: FloatArray, circles: FloatArray) -> FloatArray:
    """Distance from `point` (2,) to the boundary of each circle (n, 3); negative inside."""
    offsets = circles[:, :2] - point
    result: FloatArray = np.hypot(offsets[:, 0], offsets[:, 1]) - circles[:, 2]
    return result


def _along_segments(
    point: FloatArray, starts: FloatArray, ends: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Edge vectors (x, y) and the clipped fraction along each segment nearest to `point`."""
    edge_x, edge_y = ends[:, 0] - starts[:, 0], ends[:, 1] - starts[:, 1]
    along = ((point[0] - starts[:, 0]) * edge_x + (point[1] - starts[:, 1]) * edge_y) / (
        edge_x * edge_x + edge_y * edge_y
    )
    return edge_x, edge_y, np.clip(along, 0.0, 1.0)


def nearest_points_on_segments(
    point: FloatArray, starts: FloatArray, ends: FloatArray
) -> FloatArray:
    """The point of each segment starts[i] -> ends[i] (m, 2) nearest to `point` (2,)."""
    edge_x, edge_y, along = _along_segments(point, starts, ends)
    result: FloatArray = np.column_stack(
        (starts[:, 0] + along * edge_x, starts[:, 1] + along * edge_y)
    )
    return result


def distance_to_segments(point: FloatArray, starts: FloatArray, ends: FloatArray) -> FloatArray:
    """Euclidean distance from `point` (2,) to each segment starts[i] -> ends[i] (m, 2)."""
    edge_x, edge_y, along = _along_segments(point, starts, ends)
    result: FloatArray = np.hypot(
        point[0] - starts[:, 0] - along * edge_x, point[1] - starts[:, 1] - along * edge_y
    )
    return result


class PolygonSet:
    """Simple polygons stored as one array of edges, for vectorized distance and inside tests."""

    def __init__(self, polygons: Sequence[FloatArray]) -> None:
        self.count = len(polygons)
        if polygons:
            self.starts: FloatArray = np.concatenate([np.asarray(p, np.float64) for p in polygons])
            self.ends: FloatArray = np.concatenate(
                [np.roll(np.asarray(p, np.float64), -1, axis=0) for p in polygons]
            )
            self.owner = np.concatenate(
                [np.full(len(p), index, dtype=np.intp) for index, p in enumerate(polygons)]
            )
        else:
            self.starts = np.empty((0, 2))
            self.ends = np.empty((0, 2))
            self.owner = np.empty(0, dtype=np.intp)

    @property
    def edge_count(self) -> int:
        return int(self.starts.shape[0])

    def inside(self, point: FloatArray) -> np.ndarray:
        """Whether `point` lies inside each polygon (even-odd rule), shape (count,)."""
        y0, y1 = self.starts[:, 1], self.ends[:, 1]
        straddles = (y0 > point[1]) != (y1 > point[1])
        x0, x1 = self.starts[:, 0], self.ends[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = x0 + (point[1] - y0) * (x1 - x0) / (y1 - y0)
        crossings = straddles & (x_cross > point[0])
        counts = np.bincount(self.owner[crossings], minlength=self.count)
        result: np.ndarray = (counts % 2) == 1
        return result

    def signed_distance(self, point: FloatArray) -> float:
        """Distance from `point` to the nearest polygon boundary; negative inside a polygon."""
        distances = distance_to_segments(point, self.starts, self.ends)
        nearest = float(distances.min())
        return -nearest if bool(self.inside(point).any()) else nearest

    def nearest_polygon(self, point: FloatArray) -> int:
        """Index of the polygon whose boundary is nearest to `point`."""
        distances = distance_to_segments(point, self.starts, self.ends)
        return int(self.owner[int(np.argmin(distances))])
