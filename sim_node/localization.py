"""A localization as AMCL gives one: map -> odom, the correction putting the odometry on the truth.

The engine's odometry starts at the robot's true start pose and drifts (world.dynamics); the
world's frame is `map`. The correction map -> odom = truth * odometry^-1 (poses as SE(2)
transforms), so that map -> odom composed with the odometry pose (odom -> base_link) is the true
pose. `Localization` samples it every 1 / rate s of sim time and releases each sample `delay`
s after the instant it describes, stamped with that instant, as a localization publishes a
correction for a scan it has worked on.
"""

from __future__ import annotations

import collections
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from pronav_core.types import Goal, Pose2D
from sim_node.world import LocalizationSpec

TIME_TOLERANCE = 1e-9  # s: a sample or a release this close to its instant happens then


def compose(first: Pose2D, second: Pose2D) -> Pose2D:
    """The transform `first` followed by `second` (second's pose given in first's frame)."""
    cos_yaw, sin_yaw = math.cos(first.yaw), math.sin(first.yaw)
    return Pose2D(
        first.x + cos_yaw * second.x - sin_yaw * second.y,
        first.y + sin_yaw * second.x + cos_yaw * second.y,
        math.remainder(first.yaw + second.yaw, 2.0 * math.pi),
    )


def inverse(pose: Pose2D) -> Pose2D:
    """The transform that undoes `pose`."""
    cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
    return Pose2D(
        -cos_yaw * pose.x - sin_yaw * pose.y, sin_yaw * pose.x - cos_yaw * pose.y, -pose.yaw
    )


def map_to_odom(truth: Pose2D, odometry: Pose2D) -> Pose2D:
    """The correction map -> odom that puts the odometry pose on the true one."""
    return compose(truth, inverse(odometry))


def goal_in_odom(goal: Goal, correction: Pose2D) -> Goal:
    """A goal given in map, in the odometry frame of the correction map -> odom."""
    point = compose(inverse(correction), Pose2D(goal.x, goal.y, 0.0))
    return Goal(point.x, point.y)


@dataclass(frozen=True)
class Correction:
    """Each robot's map -> odom at sim time `stamp`."""

    stamp: float
    transforms: Mapping[str, Pose2D]


class Localization:
    """The corrections of one world: sampled every 1 / rate s, released `delay` s later."""

    def __init__(self, spec: LocalizationSpec) -> None:
        self.spec = spec
        self._period = 1.0 / spec.rate
        self.reset()

    def reset(self) -> None:
        """Forget every sample (sim time back to 0)."""
        self._last_period = -1
        self._pending: collections.deque[Correction] = collections.deque()

    def update(self, time: float, sample: Callable[[], Mapping[str, Pose2D]]) -> list[Correction]:
        """At sim `time`: take a sample (`sample()`, each robot's map -> odom now) when a new
        period has begun, then return the samples whose delay has passed, oldest first."""
        period = math.floor(time / self._period + TIME_TOLERANCE)
        if period != self._last_period:
            self._last_period = period
            self._pending.append(Correction(time, dict(sample())))
        released = []
        while self._pending and self._pending[0].stamp + self.spec.delay <= time + TIME_TOLERANCE:
            released.append(self._pending.popleft())
        return released

    def forget(self, name: str) -> None:
        """Drop robot `name` from the samples not yet released (it was put somewhere else)."""
        self._pending = collections.deque(
            Correction(
                pending.stamp,
                {robot: pose for robot, pose in pending.transforms.items() if robot != name},
            )
            for pending in self._pending
        )
