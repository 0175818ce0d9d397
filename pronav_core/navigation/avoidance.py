"""Laser-based avoidance for the navigator: which target, and which (N, a), to steer by.

Two modes (parameter `avoidance_mode`):

- `paper` (this module): Section 6.3 as written. The polar histogram (51) of the obstacles in the
  active region says whether the law's heading N sigma + a lies in a cone of collision (45)-(48).
  For a moving obstacle the cone is taken in its frame, on the robot's velocity relative to it at
  cruise speed ((V1)(V2) of `pronav_core.navigation.moving`), the active region r0 becoming the
  time r0 / v. When it does and the obstacle's edge is within `active_region` (r_i - d < r0), an
  intermediary goal G1 is placed (`_new_subgoal`). It lies in the free direction of the
  histogram nearest the goal's LOS, at the far edge of the blocking obstacle, and is steered to
  with (N1, a1) from the continuity switch (54). Back to the goal, again by (54), when its LOS
  and the heading are free, or when G1 is reached.
- `family` (`pronav_core.navigation.family`): our step beyond the paper, choosing among predicted
  closed-form paths (42).

`Navigator` picks the mode (`make_avoidance` in `pronav_core.navigation.navigator`).

Both see the world through `AvoidanceContext` and answer a `Guidance`: the law to follow now.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from pronav_core.navigation.guidance import LawParameters, candidate_paths
from pronav_core.navigation.moving import MovingObstacles, on_relative_collision_course
from pronav_core.navigation.scan_processing import WRAP_TOLERANCE, ScanObstacles
from pronav_core.navigation.tunables import tunable
from pronav_core.paper.histogram import free_directions, sector_histogram
from pronav_core.paper.obstacles import Circles, on_collision_course, path_clearance
from pronav_core.paper.obstacles import tangent_cones as cone_bounds
from pronav_core.types import FloatArray, Goal, Pose2D, Velocity


class AvoidanceSettings(Protocol):
    """The configuration values avoidance reads (NavigatorConfig has them)."""

    @property
    def navigation_constant(self) -> float: ...

    @property
    def active_region(self) -> float: ...

    @property
    def avoidance_mode(self) -> str: ...

    @property
    def goal_tolerance(self) -> float: ...

    @property
    def safety_margin(self) -> float: ...

    @property
    def robot_radius(self) -> float: ...

    @property
    def family_candidates(self) -> int: ...

    @property
    def path_samples(self) -> int: ...

    @property
    def heading_tolerance(self) -> float: ...

    @property
    def max_angular_speed(self) -> float: ...

    @property
    def linear_speed(self) -> float: ...

    @property
    def max_linear_accel(self) -> float: ...

    @property
    def max_angular_accel(self) -> float: ...

    @property
    def prediction_horizon(self) -> float: ...


@dataclass(frozen=True)
class AvoidanceContext:
    """What avoidance sees at one step; `law` is the law in force (toward goal or subgoal),
    its sigma already tracked at `pose`."""

    pose: Pose2D
    velocity: Velocity
    goal: Goal
    law: LawParameters
    obstacles: ScanObstacles | None
    time: float
    moving: MovingObstacles = field(default_factory=MovingObstacles.none)
    """The moving obstacles (odometry frame); `obstacles` holds what stands still."""


@dataclass(frozen=True)
class Guidance:
    """The law to follow now; avoiding is True while it targets an intermediary goal.

    speed_factor in (0, 1] scales the cruise speed (clearance-aware speed). realign asks the
    navigator to turn in place to the law's heading first ((35)(ii)). plan, when given, is the
    law's path (42) from here in the odometry frame, already predicted (k, 2).
    """

    law: LawParameters
    avoiding: bool
    speed_factor: float = 1.0
    realign: bool = False
    diagnostics: dict[str, float | str] = field(default_factory=dict)
    plan: FloatArray | None = None


class Avoidance(Protocol):
    """One avoidance mode: reset() and guide(context) -> Guidance."""

    def reset(self) -> None: ...

    def guide(self, context: AvoidanceContext) -> Guidance: ...


def tangent_cones(
    robot_xy: FloatArray, centres: FloatArray, radii: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Cones of collision (45)(46) as (LOS angle sigma_i, half width, range r_i) per circle.

    The half width is asin(d / r_i) (`obstacles.tangent_cones`), pi inside a circle.
    """
    low, high = cone_bounds(robot_xy, Circles(centres, radii))
    distance = np.hypot(centres[:, 0] - robot_xy[0], centres[:, 1] - robot_xy[1])
    return 0.5 * (low + high), 0.5 * (high - low), distance


def polar_histogram(
    directions: FloatArray, cone_angle: FloatArray, cone_half: FloatArray
) -> FloatArray:
    """P (51) at each direction: the number of cones [sigma_i1, sigma_i2] that contain it."""
    inside = on_collision_course(
        directions[:, None], cone_angle - cone_half, cone_angle + cone_half
    )
    histogram: FloatArray = inside.sum(axis=1).astype(np.float64)
    return histogram


def back_to_goal(context: AvoidanceContext, N: float) -> Guidance:
    """The law toward the final goal again, heading continuous by (54)."""
    pose = context.pose
    law = context.law
    if law.target == context.goal:
        return Guidance(law, avoiding=False)
    return Guidance(
        law.switched(context.goal, N, pose.x, pose.y),
        avoiding=False,
        diagnostics={"event": "back to goal"},
    )


@dataclass(frozen=True)
class PaperTunables:
    """The paper mode's design constants (not ROS parameters; docs/controller.md)."""

    sectors: int = tunable(72, "Sectors of the polar histogram (51) over the whole turn.")
    subgoal_reached: float = tunable(
        0.3, "m: an intermediary goal nearer than this (or goal_tolerance) is done."
    )
    n_steps: tuple[float, ...] = tunable(
        (1.0, 1.5, 2.0, 3.0), "Factors of N tried until the path (42) to G1 is free."
    )


class PaperAvoidance:
    """Section 6.3: intermediary goals in free directions of the histogram (51), switch (54).

    The histogram has `sectors` sectors over the whole turn; only directions the laser sees are
    chosen. Circles that already contain the robot (it is inside the safety margin) would block
    every direction; they are left to the safety layer.
    """

    def __init__(self, config: AvoidanceSettings, tunables: PaperTunables | None = None) -> None:
        self.config = config
        self.tunables = tunables if tunables is not None else PaperTunables()
        self.reset()

    def reset(self) -> None:
        self._subgoal: Goal | None = None

    def guide(self, context: AvoidanceContext) -> Guidance:
        config = self.config
        pose, law, goal = context.pose, context.law, context.goal
        obstacles = context.obstacles
        if obstacles is None or (obstacles.radii.size == 0 and len(context.moving) == 0):
            self._subgoal = None
            return back_to_goal(context, config.navigation_constant)
        robot = np.array([pose.x, pose.y])
        distance = np.hypot(*(obstacles.centres - robot).T)
        goal_range = math.hypot(goal.x - pose.x, goal.y - pose.y)
        target_range = math.hypot(law.target.x - pose.x, law.target.y - pose.y)
        edge = distance - obstacles.radii
        active = (edge > 0.0) & (edge < config.active_region) & (edge < goal_range)
        circles = Circles(obstacles.centres[active], obstacles.radii[active])
        low, high = cone_bounds(robot, circles)
        ahead = edge[active] < target_range
        goal_sigma = math.atan2(goal.y - pose.y, goal.x - pose.x)
        contact = self._moving_contact(context, np.array([law.heading(), goal_sigma]))
        on_course = bool((on_collision_course(law.heading(), low, high) & ahead).any()) or (
            bool(contact[0] < self._moving_horizon())
        )
        if self._subgoal is not None:
            goal_free = not bool(on_collision_course(goal_sigma, low, high).any()) and bool(
                contact[1] >= self._moving_horizon()
            )
            if (goal_free and not on_course) or target_range < max(
                config.goal_tolerance, self.tunables.subgoal_reached
            ):
                self._subgoal = None
                return back_to_goal(context, config.navigation_constant)
        if not on_course:
            return Guidance(law, avoiding=self._subgoal is not None)
        return self._new_subgoal(context, circles, low, high, goal_range)

    def _moving_horizon(self) -> float:
        """The active region r0 as a time: what the robot covers of it at cruise speed."""
        return self.config.active_region / self.config.linear_speed

    def _moving_contact(self, context: AvoidanceContext, headings: FloatArray) -> FloatArray:
        """Per heading (h,), the first contact (V1)(V2) with a moving obstacle if the robot went
        that way at cruise speed: the cone of collision in the obstacle's frame; inf for none."""
        moving = context.moving
        if len(moving) == 0:
            return np.full(headings.shape, np.inf)
        pose = context.pose
        times = on_relative_collision_course(
            np.array([pose.x, pose.y]),
            headings,
            self.config.linear_speed,
            moving,
            self.config.robot_radius + self.config.safety_margin,
        )
        result: FloatArray = times.min(axis=1)
        return result

    def _new_subgoal(
        self,
        context: AvoidanceContext,
        circles: Circles,
        low: np.ndarray,
        high: np.ndarray,
        goal_range: float,
    ) -> Guidance:
        """G1 in the free direction nearest the goal's LOS, (N1, a1) by (54)."""
        pose, law, goal = context.pose, context.law, context.goal
        robot = np.array([pose.x, pose.y])
        directions = self._seen_free_directions(context, circles)
        if directions.size == 0:
            return Guidance(
                law, avoiding=self._subgoal is not None, diagnostics={"event": "no free direction"}
            )
        goal_sigma = math.atan2(goal.y - pose.y, goal.x - pose.x)
        off_goal = np.abs((directions - goal_sigma + math.pi) % (2.0 * math.pi) - math.pi)
        off_heading = np.abs((directions - pose.yaw + math.pi) % (2.0 * math.pi) - math.pi)
        direction = float(directions[int(np.argmin(off_goal + 0.5 * off_heading))])
        blocking = on_collision_course(law.heading(), low, high)
        distance = np.hypot(*(circles.centres[blocking] - robot).T)
        moving = context.moving
        beyond = np.hypot(*(moving.centres - robot).T) + moving.radii  # the moving ones' far side
        reach = min(
            float(np.max(np.concatenate((distance + circles.radii[blocking], beyond, [0.0])))),
            goal_range,
        )
        subgoal = Goal(pose.x + reach * math.cos(direction), pose.y + reach * math.sin(direction))
        self._subgoal = subgoal
        return Guidance(
            law.switched(
                subgoal, self._subgoal_constant(context, circles, subgoal, reach), pose.x, pose.y
            ),
            avoiding=True,
            diagnostics={"event": "subgoal", "free_directions": float(directions.size)},
        )

    def _seen_free_directions(self, context: AvoidanceContext, circles: Circles) -> FloatArray:
        """The free directions (odometry frame) of the sector histogram that the laser sees and
        no moving obstacle closes within the horizon."""
        pose, obstacles = context.pose, context.obstacles
        assert obstacles is not None
        robot = np.array([pose.x, pose.y])
        histogram = sector_histogram(robot, circles, self.tunables.sectors)
        directions = free_directions(histogram)
        relative = (directions - pose.yaw + math.pi) % (2.0 * math.pi) - math.pi
        first, last = obstacles.fov
        if first < -math.pi - WRAP_TOLERANCE or last > math.pi + WRAP_TOLERANCE:  # modulo 2 pi
            seen = (relative - first) % (2.0 * math.pi) <= last - first
        else:
            seen = (relative >= first) & (relative <= last)
        directions = directions[seen]
        result: FloatArray = directions[
            self._moving_contact(context, directions) >= self._moving_horizon()
        ]
        return result

    def _subgoal_constant(
        self, context: AvoidanceContext, circles: Circles, subgoal: Goal, reach: float
    ) -> float:
        """N1 of (54): N, or a sharper one when the path (42) to G1 would cut an obstacle."""
        config, pose, law = self.config, context.pose, context.law
        for factor in self.tunables.n_steps:
            new_law = law.switched(subgoal, factor * config.navigation_constant, pose.x, pose.y)
            path = candidate_paths(
                np.array([reach]),
                np.array([new_law.sigma]),
                np.array([new_law.N]),
                np.array([new_law.a]),
                math.inf,
                config.path_samples,
            ) + np.array([subgoal.x, subgoal.y])
            if path_clearance(path, circles)[0] > 0.0:
                return new_law.N
        return config.navigation_constant


__all__ = [
    "Avoidance",
    "AvoidanceContext",
    "AvoidanceSettings",
    "Guidance",
    "PaperAvoidance",
    "PaperTunables",
    "back_to_goal",
    "polar_histogram",
    "tangent_cones",
]
