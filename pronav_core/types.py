"""Core data types shared by the navigator, the simulator engine, the baselines and the nodes.

All quantities are SI (REP-103): metres, radians, seconds; yaw counter-clockwise from x.
Poses and goals are in the odometry frame; scans are in the robot frame (laser at base_link).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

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
    """A goal position in the odometry frame."""

    x: float
    y: float


@dataclass(frozen=True)
class Scan:
    """A planar laser scan in the robot frame, values as REP-117 defines them.

    ranges[i] is measured along angle_min + i * angle_increment; +inf means no return,
    -inf too close, NaN invalid; a valid range satisfies range_min <= r <= range_max.
    """

    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: FloatArray

    @property
    def angles(self) -> FloatArray:
        """Beam angles in the robot frame (rad)."""
        return self.angle_min + self.angle_increment * np.arange(self.ranges.size, dtype=np.float64)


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
    """

    command: Command
    state: NavState
    plan: FloatArray = field(default_factory=lambda: np.empty((0, 2)))
    subgoal: Goal | None = None
    diagnostics: Mapping[str, float | str] = field(default_factory=dict)


class Controller(Protocol):
    """What the simulator loop, the benchmarks and the replay drive: the navigator and baselines."""

    def reset(self) -> None:
        """Forget the goal and all internal state."""

    def plan(self, observation: Observation) -> None:
        """A new scan arrived, taken at `observation.pose`: do the scan's share of the work now,
        so that the steps that follow answer quickly (a controller may do nothing here)."""

    def step(self, observation: Observation) -> StepResult:
        """Compute the command for one control step."""
        ...
