"""Moving obstacles of a test's scene, their states known exactly (no uncertainty)."""

from __future__ import annotations

import numpy as np

from pronav_core.navigation.moving import MovingObstacles


def known_obstacles(
    centres: list[tuple[float, float]],
    velocities: list[tuple[float, float]],
    radius: float = 0.5,
    time: float = 0.0,
) -> MovingObstacles:
    """Circles of one `radius` at `centres` moving at `velocities` (m/s), sigmas zero."""
    count = len(centres)
    return MovingObstacles(
        time,
        np.array(centres, dtype=float).reshape(-1, 2),
        np.array(velocities, dtype=float).reshape(-1, 2),
        np.full(count, radius),
        np.zeros(count),
        np.zeros(count),
    )
