"""Core data types shared by the navigator, the simulator engine, the baselines and the nodes.

All quantities are SI (REP-103): metres, radians, seconds; yaw counter-clockwise from x.
Poses and goals are in the odometry frame; a scan is in its laser's frame, whose pose in the
robot frame (base_link) the scan carries.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class Pose2D:
    """Robot pose (x, y, theta) of the unicycle model (1)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Velocity:
    """Measured body velocity: linear v (m/s, forward) and angular w (rad/s)."""

    v: float
    w: float


@dataclass(frozen=True)
class Goal:
    """A goal in the odometry frame: a position and, optionally, the heading (rad) to end with.

    yaw None: any heading will do (the position only).
    """

    x: float
    y: float
    yaw: float | None = None


LASER_AT_ORIGIN = Pose2D(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Scan:
    """A planar laser scan, values as REP-117 defines them.

    ranges[i] is measured from the laser along angle_min + i * angle_increment (laser frame);
    +inf means no return, -inf too close, NaN invalid; a valid range satisfies
    range_min <= r <= range_max. mount: the laser's pose in the robot frame (x forward, y left,
    yaw), the robot's origin by default.
    """

    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: FloatArray
    mount: Pose2D = LASER_AT_ORIGIN

    @property
    def angles(self) -> FloatArray:
        """Beam angles in the laser frame (rad)."""
        return self.angle_min + self.angle_increment * np.arange(self.ranges.size, dtype=np.float64)

    @property
    def fov(self) -> tuple[float, float]:
        """Directions (rad, robot frame) of the first and the last beam."""
        last = self.angle_min + self.angle_increment * (self.ranges.size - 1)
        return (self.angle_min + self.mount.yaw, last + self.mount.yaw)

    def points(
        self, ranges: NDArray[np.floating[Any]], angles: NDArray[np.floating[Any]]
    ) -> FloatArray:
        """Returns at `ranges` along laser-frame `angles` as points (k, 2) in the robot frame."""
        x, y = ranges * np.cos(angles), ranges * np.sin(angles)
        mount = self.mount
        if mount == LASER_AT_ORIGIN:
            return np.stack((x, y), axis=-1)
        cos_yaw, sin_yaw = math.cos(mount.yaw), math.sin(mount.yaw)
        return np.stack(
            (mount.x + cos_yaw * x - sin_yaw * y, mount.y + sin_yaw * x + cos_yaw * y), axis=-1
        )


@dataclass(frozen=True)
class Command:
    """A velocity command for the unicycle (1): v (m/s) and w (rad/s)."""

    v: float
    w: float


STOP = Command(0.0, 0.0)


class NavState(enum.Enum):
    """Navigator states, published by the controller on ~/state."""

    IDLE = "IDLE"
    ALIGNING = "ALIGNING"
    TRACKING = "TRACKING"
    AVOIDING = "AVOIDING"
    REACHED = "REACHED"
    FAILED = "FAILED"
    STALE = "STALE"


@dataclass(frozen=True)
class Observation:
    """What a controller sees at one control step: time (s), pose, velocity, goal and scan."""

    time: float
    pose: Pose2D
    velocity: Velocity
    goal: Goal | None
    scan: Scan | None


@dataclass(frozen=True)
class StepResult:
    """A controller's answer to one Observation.

    plan: predicted path (k, 2) in the odometry frame, empty when there is none.
    subgoal: the intermediary goal being steered to, if any.
    diagnostics: named values for logging (N, a, range, LOS angle, mode, ...).
    obstacles: the obstacles the controller tracks (n, 6), odometry frame: x, y, vx, vy,
    radius, moving (1.0, or 0.0 for one standing still); empty for one that tracks none.
    """

    command: Command
    state: NavState
    plan: FloatArray = field(default_factory=lambda: np.empty((0, 2)))
    subgoal: Goal | None = None
    diagnostics: Mapping[str, float | str] = field(default_factory=dict)
    obstacles: FloatArray = field(default_factory=lambda: np.empty((0, 6)))


class Controller(Protocol):
    """What the simulator loop, the benchmarks and the replay drive: the navigator and baselines."""

    def reset(self) -> None:
        """Forget the goal and all internal state."""

    def observe_scan(self, observation: Observation) -> None:
        """A new scan arrived, taken at `observation.pose`: do the scan's share of the work now,
        so that the steps that follow answer quickly (a controller may do nothing here)."""

    def step(self, observation: Observation) -> StepResult:
        """Compute the command for one control step."""
        ...
