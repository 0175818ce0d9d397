"""Kinematics of the robot and of the robot-goal line of sight (LOS), Sections 3 and 4.

Frames: positions and headings are in one fixed plane frame (the odometry frame on a robot);
sigma is the angle of the LOS from the robot to the goal, counter-clockwise from the x axis.
All functions broadcast over numpy arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.types import FloatArray


def unicycle_rates(
    theta: ArrayLike, v: ArrayLike, w: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Unicycle kinematics (1): (x', y', theta') = (v cos theta, v sin theta, w)."""
    theta_, v_, w_ = np.broadcast_arrays(*(np.asarray(q, dtype=np.float64) for q in (theta, v, w)))
    return v_ * np.cos(theta_), v_ * np.sin(theta_), w_.copy()


def integrate_unicycle(
    x: ArrayLike, y: ArrayLike, theta: ArrayLike, v: ArrayLike, w: ArrayLike, dt: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Exact solution of (1) over dt for constant (v, w): an arc, or a segment when w = 0."""
    x_, y_, theta_ = (np.asarray(q, dtype=np.float64) for q in (x, y, theta))
    v_, w_ = np.asarray(v, dtype=np.float64), np.asarray(w, dtype=np.float64)
    turn = w_ * dt
    small = np.abs(turn) < 1e-9
    safe_w = np.where(small, 1.0, w_)
    # sin(theta + w dt) - sin(theta) = 2 cos(theta + turn/2) sin(turn/2), and likewise for cos
    chord = np.where(small, v_ * dt, 2.0 * v_ / safe_w * np.sin(0.5 * turn))
    mid = theta_ + 0.5 * turn
    return x_ + chord * np.cos(mid), y_ + chord * np.sin(mid), theta_ + turn


def line_of_sight(robot_xy: ArrayLike, goal_xy: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """LOS range and angle (2) from robot to goal: r = |G - R|, sigma = atan2 in (-pi, pi].

    robot_xy and goal_xy are (..., 2) arrays that broadcast against each other.
    """
    delta = np.asarray(goal_xy, dtype=np.float64) - np.asarray(robot_xy, dtype=np.float64)
    return np.hypot(delta[..., 0], delta[..., 1]), np.arctan2(delta[..., 1], delta[..., 0])


def relative_rates(
    theta: ArrayLike, sigma: ArrayLike, r: ArrayLike, v: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Relative kinematics (17), (18) to a static point: r' = -v cos(theta - sigma),
    sigma' = -v sin(theta - sigma) / r. Also (45), (46) with an obstacle centre or tangent point.
    """
    offset = np.asarray(theta, dtype=np.float64) - np.asarray(sigma, dtype=np.float64)
    v_ = np.asarray(v, dtype=np.float64)
    return -v_ * np.cos(offset), -v_ * np.sin(offset) / np.asarray(r, dtype=np.float64)


def pn_relative_rates(
    sigma: ArrayLike, r: ArrayLike, N: ArrayLike, a: ArrayLike, v: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Relative kinematics under the law (22), M = N - 1: r' = -v cos(M sigma + a),
    sigma' = -v sin(M sigma + a) / r. sigma is the unwrapped LOS angle.
    """
    M = np.asarray(N, dtype=np.float64) - 1.0
    x = M * np.asarray(sigma, dtype=np.float64) + np.asarray(a, dtype=np.float64)
    v_ = np.asarray(v, dtype=np.float64)
    return -v_ * np.cos(x), -v_ * np.sin(x) / np.asarray(r, dtype=np.float64)
