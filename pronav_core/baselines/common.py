"""What the baseline controllers share: robot limits, scan points, the goal in the robot frame."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pronav_core.types import FloatArray, Goal, Observation, Pose2D, Scan


class BaselineConfigError(ValueError):
    """A baseline configuration value is out of its range."""


def require(
    config: object,
    names: Sequence[str],
    *,
    above: float | None = None,
    at_least: float | None = None,
) -> None:
    """BaselineConfigError naming the first of the fields `names` of `config` that is not a
    finite number above `above` (or at least `at_least`)."""
    for name in names:
        value = getattr(config, name)
        if above is not None:
            valid, bound = value > above, f"> {above:g}"
        else:
            assert at_least is not None, "give a bound"
            valid, bound = value >= at_least, f">= {at_least:g}"
        if not (math.isfinite(value) and valid):
            raise BaselineConfigError(
                f"{type(config).__name__}.{name} = {value} must be finite and {bound}"
            )


@dataclass(frozen=True)
class RobotLimits:
    """The robot a controller is built for: speed and acceleration limits, radius, tolerances
    (position, and heading where a goal has one). Also its base's delay (s) from a command to
    its answer, the lag included (0: at once), which a controller that predicts may use."""

    v_max: float = 1.0
    w_max: float = 2.0
    a_max: float = 2.0
    alpha_max: float = 4.0
    radius: float = 0.25
    goal_tolerance: float = 0.25
    latency: float = 0.0
    goal_yaw_tolerance: float = math.pi  # rad; pi: the position only

    def __post_init__(self) -> None:
        require(
            self, ("v_max", "w_max", "a_max", "alpha_max", "radius", "goal_tolerance"), above=0.0
        )
        require(self, ("latency",), at_least=0.0)
        require(self, ("goal_yaw_tolerance",), above=0.0)


class StepsOnly:
    """A baseline does all its work in `step`: nothing to prepare as a scan arrives."""

    def observe_scan(self, observation: Observation) -> None:
        """The Controller protocol's scan-time hook: the step uses the scan itself."""


def scan_points(scan: Scan | None, stride: int = 1, max_range: float = math.inf) -> FloatArray:
    """Valid returns (REP-117: range_min <= r <= range_max) as (m, 2) points in the robot frame.

    Every `stride`-th beam is kept; returns beyond `max_range` are dropped.
    """
    if scan is None or scan.ranges.size == 0:
        return np.empty((0, 2))
    ranges = scan.ranges[::stride]
    angles = scan.angles[::stride]
    with np.errstate(invalid="ignore"):
        valid = (ranges >= scan.range_min) & (ranges <= min(scan.range_max, max_range))
    return scan.points(ranges[valid], angles[valid])


def goal_in_robot_frame(pose: Pose2D, goal: Goal) -> tuple[float, float]:
    """The goal's (x, y) in the robot frame (x forward, y to the left)."""
    dx = goal.x - pose.x
    dy = goal.y - pose.y
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return c * dx + s * dy, -s * dx + c * dy


def corridor_free_distance(points: FloatArray, half_width: float) -> float:
    """Distance the robot can drive straight ahead before a point enters its corridor of half width.

    A point (x, y) with |y| < half_width and x > 0 is met after x - sqrt(half_width^2 - y^2).
    """
    ahead = (np.abs(points[:, 1]) < half_width) & (points[:, 0] > 0.0)
    if not np.any(ahead):
        return math.inf
    x = points[ahead, 0]
    y = points[ahead, 1]
    return float(np.min(x - np.sqrt(half_width * half_width - y * y)))
