"""Laser-based avoidance for the navigator: which target and which (N, a) to steer by.

Two modes (parameter `avoidance_mode`):

- `paper`: Section 6.3 as written. The polar histogram (51) of the obstacles in the active
  region says whether the law's heading N sigma + a lies in a cone of collision (45)-(48). When
  it does and the obstacle is within `active_region` (r_i - d < r0), an intermediary goal G1 is
  placed in the free direction of the histogram nearest the goal's LOS, at the far edge of the
  blocking obstacle, and steered to with (N1, a1) from the continuity switch (54). Back to the
  goal, again by (54), when its LOS and the heading are free or G1 is reached.
- `family`: our step beyond the paper. The law gives a closed-form path (42) for every (N, a)
  and every target. Each step predicts a bounded family of paths, all leaving at the current
  law heading ((54) gives a for every (N, target)): the goal and intermediary goals at the end
  of the free rays of the scan, each with several N, plus straight paths that first turn in
  place (35)(ii). Paths that come within an inflated obstacle circle are rejected; the cheapest
  of the others by length (to the goal), clearance and change wins, and the law switches to it
  continuously by (54).

Everything is vectorized over obstacles, directions and candidates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from pronav_core.angles import wrap_to_pi
from pronav_core.guidance import LawParameters, candidate_paths, wrap
from pronav_core.navigation_function import CostToGo, cost_to_go
from pronav_core.scan_processing import ScanObstacles
from pronav_core.switching import continuity_deviation
from pronav_core.types import FloatArray, Goal, Pose2D, Velocity

# The family mode rejects a path whose disc comes closer than this (m) to a scanned obstacle;
# the safety margin is a cost, not a wall, so that narrow passages stay passable.
CONTACT_MARGIN = 0.03
# A circle grown over the robot's own position is shrunk to this distance (m) from it.
INSIDE_CLEARANCE = 0.02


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
    def heading_tolerance(self) -> float: ...

    @property
    def max_angular_speed(self) -> float: ...

    @property
    def linear_speed(self) -> float: ...

    @property
    def path_samples(self) -> int: ...


@dataclass(frozen=True)
class AvoidanceContext:
    """What avoidance sees at one step; `law` is the law in force (toward goal or subgoal)."""

    pose: Pose2D
    velocity: Velocity
    goal: Goal
    goal_velocity: tuple[float, float]
    law: LawParameters
    obstacles: ScanObstacles | None
    time: float


@dataclass(frozen=True)
class Guidance:
    """The law to follow now; avoiding is True while it targets an intermediary goal.

    speed_factor in (0, 1] scales the cruise speed (clearance-aware speed);
    realign asks the navigator to turn in place to the law's heading first (35)(ii).
    """

    law: LawParameters
    avoiding: bool
    speed_factor: float = 1.0
    realign: bool = False
    diagnostics: dict[str, float | str] = field(default_factory=dict)


class Avoidance(Protocol):
    """One avoidance mode: reset() and guide(context) -> Guidance."""

    def reset(self) -> None: ...

    def guide(self, context: AvoidanceContext) -> Guidance: ...


def tangent_cones(robot_xy: FloatArray, centres: FloatArray,
                  radii: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Cones of collision (45)(46): (LOS angle sigma_i, half width asin(d / r_i), range r_i).

    Inside an inflated circle (r_i <= d) the half width is pi/2: every heading toward it.
    """
    delta = centres - robot_xy
    distance = np.hypot(delta[:, 0], delta[:, 1])
    angle = np.arctan2(delta[:, 1], delta[:, 0])
    half = np.arcsin(np.minimum(radii / np.maximum(distance, 1e-9), 1.0))
    return angle, half, distance


def polar_histogram(directions: FloatArray, cone_angle: FloatArray,
                    cone_half: FloatArray) -> FloatArray:
    """P (51) at each direction: the number of cones [sigma_i1, sigma_i2] that contain it."""
    inside = np.abs(wrap_to_pi(directions[:, None] - cone_angle[None, :])) <= cone_half[None, :]
    histogram: FloatArray = inside.sum(axis=1).astype(np.float64)
    return histogram


def ray_free_lengths(robot_xy: FloatArray, directions: FloatArray, centres: FloatArray,
                     radii: FloatArray, limit: float) -> FloatArray:
    """Distance along each direction before the point robot enters an inflated circle."""
    if centres.shape[0] == 0:
        return np.full(directions.shape, limit)
    delta = centres - robot_xy
    cos_d, sin_d = np.cos(directions)[:, None], np.sin(directions)[:, None]
    along = cos_d * delta[None, :, 0] + sin_d * delta[None, :, 1]
    lateral2 = (delta[None, :, 0] ** 2 + delta[None, :, 1] ** 2) - along**2
    depth2 = radii[None, :] ** 2 - lateral2
    entry = along - np.sqrt(np.maximum(depth2, 0.0))
    hit = (depth2 > 0.0) & (along > 0.0)
    free: FloatArray = np.where(hit, np.maximum(entry, 0.0), limit).min(axis=1)
    return np.minimum(free, limit)


def free_profiles(directions: FloatArray, centres: FloatArray, radii: FloatArray,
                  margins: tuple[float, ...], limit: float) -> tuple[FloatArray, ...]:
    """Free ray lengths from the origin for several growths of the circles at once.

    Like `ray_free_lengths` from (0, 0), one profile (D,) per margin added to every radius. A
    circle that would contain the origin is shrunk to pass just beside it: from inside an
    inflated circle the robot may still move sideways or away, only not deeper.
    """
    if centres.shape[0] == 0:
        return tuple(np.full(directions.shape, limit) for _ in margins)
    along = np.cos(directions)[:, None] * centres[None, :, 0] + np.sin(directions)[:, None] * (
        centres[None, :, 1])
    distance2 = centres[:, 0] ** 2 + centres[:, 1] ** 2
    lateral2 = distance2[None, :] - along**2
    ahead = along > 0.0
    room = np.sqrt(distance2) - INSIDE_CLEARANCE
    profiles = []
    for margin in margins:
        depth2 = np.minimum(radii + margin, room)[None, :] ** 2 - lateral2
        entry = np.where(ahead & (depth2 > 0.0), along - np.sqrt(np.abs(depth2)), limit)
        profiles.append(np.clip(entry.min(axis=1), 0.0, limit))
    return tuple(profiles)


def surface_clearance(points: FloatArray, centres: FloatArray,
                      raw_radii: FloatArray) -> FloatArray:
    """Distance (m) from each point (n, k, 2) to the nearest enclosing circle's edge.

    inf without circles; NaN points give NaN.
    """
    if centres.shape[0] == 0:
        return np.full(points.shape[:2], np.inf)
    dx = points[..., 0, None] - centres[:, 0]
    dy = points[..., 1, None] - centres[:, 1]
    clearance: FloatArray = (np.sqrt(dx * dx + dy * dy) - raw_radii).min(axis=-1)
    return clearance


def path_clearance(paths: FloatArray, centres: FloatArray, radii: FloatArray) -> FloatArray:
    """Smallest distance (m) of each path's points (n, k, 2) outside the inflated circles.

    Negative when a path enters a circle; NaN points (unreachable paths) count as -inf.
    """
    if centres.shape[0] == 0:
        return np.where(np.isnan(paths).any(axis=(1, 2)), -np.inf, np.inf)
    dx = paths[:, :, None, 0] - centres[None, None, :, 0]
    dy = paths[:, :, None, 1] - centres[None, None, :, 1]
    gap = np.sqrt(dx * dx + dy * dy) - radii[None, None, :]
    clearance: FloatArray = np.nan_to_num(gap.min(axis=(1, 2)), nan=-np.inf)
    return clearance


def blocked_detour(starts: FloatArray, end: FloatArray, centres: FloatArray,
                   radii: FloatArray) -> FloatArray:
    """A detour estimate (m) for each straight segment start -> end through inflated circles.

    For every circle that the segment crosses, 2 (d - h) with h the distance of the centre
    from the segment: going round an obstacle costs more the more centrally the straight way
    meets it. The cost-to-go heuristic of the family mode.
    """
    if centres.shape[0] == 0:
        return np.zeros(starts.shape[0])
    dx, dy = end[0] - starts[:, 0:1], end[1] - starts[:, 1:2]
    ox, oy = centres[None, :, 0] - starts[:, 0:1], centres[None, :, 1] - starts[:, 1:2]
    along = np.clip((ox * dx + oy * dy) / np.maximum(dx * dx + dy * dy, 1e-12), 0.0, 1.0)
    h = np.hypot(ox - along * dx, oy - along * dy)
    detour: FloatArray = 2.0 * np.maximum(radii[None, :] - h, 0.0).sum(axis=1)
    return detour


def _goal_law(law: LawParameters, goal: Goal, N: float, x: float, y: float) -> LawParameters:
    """Back to the final goal with (54)."""
    return law.switched(goal, N, x, y)


class PaperAvoidance:
    """Section 6.3: intermediary goals in free directions of the histogram (51), switch (54)."""

    def __init__(self, config: AvoidanceSettings, directions: int = 72) -> None:
        self.config = config
        self._directions = np.linspace(-math.pi, math.pi, directions, endpoint=False)
        self.reset()

    def reset(self) -> None:
        self._subgoal: Goal | None = None

    def guide(self, context: AvoidanceContext) -> Guidance:
        config = self.config
        pose = context.pose
        law = context.law
        robot = np.array([pose.x, pose.y])
        obstacles = context.obstacles
        if obstacles is None or obstacles.centres.shape[0] == 0:
            return self._to_goal(context)
        angle, half, distance = tangent_cones(robot, obstacles.centres, obstacles.radii)
        target = law.target
        target_range = math.hypot(target.x - pose.x, target.y - pose.y)
        goal_range = math.hypot(context.goal.x - pose.x, context.goal.y - pose.y)
        edge = distance - obstacles.radii
        active = (edge < config.active_region) & (edge < goal_range)
        heading = law.heading()
        on_course = bool((np.abs(wrap_to_pi(heading - angle)) <= half)[
            active & (edge < target_range)].any())
        if self._subgoal is not None:
            goal_sigma = math.atan2(context.goal.y - pose.y, context.goal.x - pose.x)
            blocked = np.abs(wrap_to_pi(goal_sigma - angle)) <= half
            goal_free = not bool(blocked[active].any()) and not on_course
            if goal_free or target_range < max(config.goal_tolerance, 0.3):
                self._subgoal = None
                return Guidance(_goal_law(law, context.goal, config.navigation_constant,
                                          pose.x, pose.y), avoiding=False,
                                diagnostics={"event": "back to goal"})
        if not on_course:
            return Guidance(law, avoiding=self._subgoal is not None)
        histogram = polar_histogram(self._directions, angle[active], half[active])
        relative = wrap_to_pi(self._directions - pose.yaw)
        visible = (relative >= obstacles.fov[0]) & (relative <= obstacles.fov[1])
        free = (histogram == 0.0) & visible
        if not free.any():
            return Guidance(law, avoiding=self._subgoal is not None,
                            diagnostics={"event": "no free direction"})
        goal_sigma = math.atan2(context.goal.y - pose.y, context.goal.x - pose.x)
        cost = np.abs(wrap_to_pi(self._directions - goal_sigma)) + 0.5 * np.abs(
            wrap_to_pi(self._directions - heading))
        direction = float(self._directions[int(np.argmin(np.where(free, cost, np.inf)))])
        blocking = active & (np.abs(wrap_to_pi(heading - angle)) <= half)
        reach = float(np.max((distance + obstacles.radii)[blocking]))
        reach = min(reach, goal_range)
        subgoal = Goal(pose.x + reach * math.cos(direction), pose.y + reach * math.sin(direction))
        self._subgoal = subgoal
        new_law = law.switched(subgoal, config.navigation_constant, pose.x, pose.y)
        return Guidance(new_law, avoiding=True, diagnostics={"event": "subgoal",
                                                             "histogram_free": float(free.sum())})

    def _to_goal(self, context: AvoidanceContext) -> Guidance:
        if self._subgoal is None:
            return Guidance(context.law, avoiding=False)
        self._subgoal = None
        pose = context.pose
        return Guidance(_goal_law(context.law, context.goal, self.config.navigation_constant,
                                  pose.x, pose.y), avoiding=False)


@dataclass(frozen=True)
class CandidateFamily:
    """The paths of one family-mode step (robot frame) and their costs (inf: rejected)."""

    points: FloatArray
    cost: FloatArray
    target: np.ndarray
    N: FloatArray
    realign: np.ndarray


class FamilyAvoidance:
    """Choose among predicted closed-form paths (42) for many (N, target); switch by (54).

    Works in the robot frame. The scan is summarised, per direction of the laser's field of
    view, by the free length of a ray before it enters an inflated circle (hard) or that circle
    grown by CLEARANCE_PREFERENCE (soft). A path point is free when it lies nearer than the
    hard free length of its own bearing: outside every inflated circle and seen by the laser.
    Targets are the goal, the previous target and, per angular sector, the end of the free ray
    that leaves the least to the goal. Each target gets one path per N in N_VALUES leaving at
    the current law heading ((54)) and one straight path after turning in place ((35)(ii)).
    Cost (m): path length + distance from the path's end to the goal + a detour for the
    inflated circles that straight line crosses (`blocked_detour`) + the share of the path in
    the soft margin + stopping to turn + changing target.
    """

    N_VALUES = (1.5, 2.5, 4.0, 7.0)
    PROFILE_DIRECTIONS = 121
    CLEARANCE_PREFERENCE = 0.3  # m beyond the inflated circle that counts as comfortable
    MIN_SUBGOAL_RANGE = 0.5  # m
    TARGET_BACKOFF = 0.15  # m short of the end of a free ray
    MARGIN_WEIGHT = 3.0  # m of cost for a path entirely within the safety margin
    SOFT_WEIGHT = 1.0  # m of cost for a path entirely within the comfortable clearance
    SWITCH_COST = 0.6  # m of cost for changing target
    REALIGN_COST = 0.3  # m of cost for stopping to turn
    SPEED_HORIZON = 1.5  # s of path over which the clearance sets the speed
    NF_CELL = 0.25  # m, cell of the navigation function's grid
    NF_HALF_WIDTH = 4.0  # m, the grid spans the robot +- this
    NF_INFLATION = 0.8  # x robot_radius: blocked cells around returns (optimistic, see module)
    NF_PERIOD = 0.25  # s between refreshes of the navigation function

    def __init__(self, config: AvoidanceSettings) -> None:
        self.config = config
        self._fov: tuple[float, float] | None = None
        self._directions = np.empty(0)
        self.reset()

    def reset(self) -> None:
        self._choice: tuple[Goal, float] | None = None  # the last target (odom) and its N
        self._ctg: CostToGo | None = None
        self._ctg_time = -math.inf
        self._turning = False  # turning in place toward the chosen target
        self.last_family: CandidateFamily | None = None

    def guide(self, context: AvoidanceContext) -> Guidance:
        config = self.config
        pose, law, goal = context.pose, context.law, context.goal
        obstacles = context.obstacles
        if obstacles is None:
            self._turning = False
            return self._keep_goal(context)
        if self._turning:
            # a turn in place is finished before the family is predicted again
            if abs(wrap(law.heading() - pose.yaw)) > 0.5 * config.heading_tolerance:
                return Guidance(law, avoiding=law.target != goal, realign=True,
                                diagnostics={"event": "turning"})
            self._turning = False
        cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)

        def to_local(x: float, y: float) -> tuple[float, float]:
            dx, dy = x - pose.x, y - pose.y
            return cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy

        horizon = min(config.active_region, obstacles.range_max)
        directions = self._directions_for(obstacles.fov)
        local, radii = obstacles.local_centres, obstacles.radii
        near = np.hypot(local[:, 0], local[:, 1]) - radii < horizon + self.CLEARANCE_PREFERENCE
        near_centres, near_raw = local[near], obstacles.raw_radii[near]
        # free length of each ray before the inflated circles (6.1): where subgoals can lie
        (margin,) = free_profiles(directions, local[near], radii[near], (0.0,), horizon)
        ctg = self._cost_to_go(context, obstacles)

        def to_odom(points: FloatArray) -> FloatArray:
            odom = np.empty_like(points)
            odom[..., 0] = pose.x + cos_yaw * points[..., 0] - sin_yaw * points[..., 1]
            odom[..., 1] = pose.y + sin_yaw * points[..., 0] + cos_yaw * points[..., 1]
            return odom

        # targets: the goal, the navigation function's way, the previous target and, per
        # sector, the end of the free ray with the least cost-to-go
        reach = np.minimum(margin - self.TARGET_BACKOFF, horizon)
        ends = reach[:, None] * np.stack((np.cos(directions), np.sin(directions)), axis=-1)
        estimate = reach + ctg.at(to_odom(ends))
        per = len(self.N_VALUES) + 1
        sectors = max(config.family_candidates // per - 3, 1)
        sector = np.arange(directions.size) * sectors // directions.size
        estimate = np.where(reach >= self.MIN_SUBGOAL_RANGE, estimate, np.inf)
        order = np.lexsort((estimate, sector))
        firsts = order[np.unique(sector[order], return_index=True)[1]]
        firsts = firsts[np.isfinite(estimate[firsts])]
        way = np.array(to_local(*ctg.descend((pose.x, pose.y), horizon)))
        rows = [np.array(to_local(goal.x, goal.y))[None, :], way[None, :], ends[firsts]]
        previous_index = -1
        if self._choice is not None and self._choice[0] != goal:
            previous = np.array(to_local(self._choice[0].x, self._choice[0].y))
            if math.hypot(*previous) > self.MIN_SUBGOAL_RANGE:
                rows.append(previous[None, :])
                previous_index = 2 + firsts.size
        elif self._choice is not None:
            previous_index = 0
        targets = np.concatenate(rows)
        n_targets = targets.shape[0]
        target_range = np.hypot(targets[:, 0], targets[:, 1])
        target_sigma = np.arctan2(targets[:, 1], targets[:, 0])

        # candidates in the robot frame: (54) switches for every N, then turn-in-place paths
        # candidates leave at the law's heading, or at the actual one when the two differ much
        heading = wrap(law.heading() - pose.yaw)
        anchored = abs(heading) > config.heading_tolerance
        if anchored:
            heading = 0.0
        N_grid = np.tile(np.array([*self.N_VALUES, config.navigation_constant]), n_targets)
        index = np.repeat(np.arange(n_targets), per)
        realign = np.tile(np.arange(per) == per - 1, n_targets)
        sigma_c = target_sigma[index]
        a_all = np.where(realign, -(N_grid - 1.0) * sigma_c,
                         continuity_deviation(1.0, heading, 0.0, N_grid, sigma_c))
        points = candidate_paths(target_range[index], sigma_c, N_grid, a_all, horizon,
                                 config.path_samples) + targets[index][:, None, :]
        # clearance (m) of the disc centre from the obstacle surfaces at every path point
        surface = surface_clearance(points, near_centres, near_raw)
        contact = config.robot_radius + CONTACT_MARGIN
        start = surface_clearance(np.zeros((1, 1, 2)), near_centres, near_raw)[0, 0]
        # a point only blocks when the disc touches there and is deeper than it is now
        blocked = (surface < contact) & (surface < start - 1e-3)
        feasible = ~blocked.any(axis=1) & np.isfinite(points[:, :, 0]).all(axis=1)
        inflated = surface >= config.robot_radius + config.safety_margin
        comfortable = surface >= (config.robot_radius + config.safety_margin
                                  + self.CLEARANCE_PREFERENCE)
        steps = np.hypot(*np.diff(points, axis=1).transpose(2, 0, 1))
        turn = np.abs(wrap_to_pi(sigma_c - heading))
        cost = (steps.sum(axis=1) + ctg.at(to_odom(points[:, -1]))
                + self.MARGIN_WEIGHT * (1.0 - inflated.mean(axis=1))
                + self.SOFT_WEIGHT * (1.0 - comfortable.mean(axis=1)))
        cost += np.where(realign, self.REALIGN_COST + turn / config.max_angular_speed
                         * config.linear_speed, 0.0)
        if self._choice is not None:
            previous_N = self._choice[1]
            cost += np.where(index == previous_index, 0.02 * np.abs(N_grid - previous_N),
                             self.SWITCH_COST)
        cost = np.where(feasible, cost, np.inf)
        best = int(np.argmin(cost))
        self.last_family = CandidateFamily(points, cost, index, N_grid, realign)
        diagnostics: dict[str, float | str] = {"candidates": float(cost.size),
                                               "feasible": float(feasible.sum())}
        if not feasible[best]:
            return self._turn_to_free(context, margin, directions, diagnostics)
        chosen = int(index[best])
        if chosen == 0:
            target = goal
        else:
            tx, ty = targets[chosen]
            target = Goal(pose.x + cos_yaw * tx - sin_yaw * ty, pose.y + sin_yaw * tx + cos_yaw * ty)
        N = float(N_grid[best])
        self._choice = (target, N)
        self._turning = bool(realign[best]) and turn[best] > 0.5 * config.heading_tolerance
        if realign[best]:
            sigma = law.sigma + wrap(float(target_sigma[chosen]) + pose.yaw - law.sigma)
            new_law = LawParameters(N=N, a=-(N - 1.0) * sigma, target=target, sigma=sigma)
        elif anchored:
            # (35)(i): the law restarts at the actual heading instead of regulating back
            theta = law.heading() + wrap(pose.yaw - law.heading())
            sigma = law.sigma + wrap(float(target_sigma[chosen]) + pose.yaw - law.sigma)
            new_law = LawParameters(N=N, a=theta - N * sigma, target=target, sigma=sigma)
        elif law.target == target and law.N == N:
            new_law = law
        else:
            new_law = law.switched(target, N, pose.x, pose.y)
        ahead = np.hypot(points[best, :, 0], points[best, :, 1]) <= max(
            self.SPEED_HORIZON * config.linear_speed, 0.5)
        clearance = float(surface[best][ahead].min()) - config.robot_radius - config.safety_margin
        diagnostics["clearance"] = clearance
        diagnostics["cost"] = float(cost[best])
        speed = float(np.clip(0.5 + (clearance + config.safety_margin)
                              / (2.0 * (self.CLEARANCE_PREFERENCE + config.safety_margin)),
                              0.5, 1.0))
        return Guidance(new_law, avoiding=chosen != 0, speed_factor=speed,
                        realign=bool(realign[best]), diagnostics=diagnostics)

    def _cost_to_go(self, context: AvoidanceContext, obstacles: ScanObstacles) -> CostToGo:
        """The navigation function, refreshed every NF_PERIOD or when the goal or robot moved."""
        pose, goal = context.pose, context.goal
        ctg = self._ctg
        if (ctg is None or context.time - self._ctg_time >= self.NF_PERIOD
                or context.time < self._ctg_time
                or math.hypot(goal.x - ctg.goal[0], goal.y - ctg.goal[1]) > self.NF_CELL
                or abs(pose.x - ctg.origin[0] - self.NF_HALF_WIDTH) > self.NF_HALF_WIDTH / 2
                or abs(pose.y - ctg.origin[1] - self.NF_HALF_WIDTH) > self.NF_HALF_WIDTH / 2):
            cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
            points = obstacles.points
            odom = np.stack((pose.x + cos_yaw * points[:, 0] - sin_yaw * points[:, 1],
                             pose.y + sin_yaw * points[:, 0] + cos_yaw * points[:, 1]), axis=-1)
            ctg = cost_to_go(odom, (pose.x, pose.y), (goal.x, goal.y), cell=self.NF_CELL,
                             half_width=self.NF_HALF_WIDTH,
                             inflation=self.NF_INFLATION * self.config.robot_radius)
            self._ctg, self._ctg_time = ctg, context.time
        return ctg

    def _directions_for(self, fov: tuple[float, float]) -> FloatArray:
        if fov != self._fov:
            self._fov = fov
            self._directions = np.linspace(fov[0], fov[1], self.PROFILE_DIRECTIONS)
        return self._directions

    def _turn_to_free(self, context: AvoidanceContext, hard: FloatArray, directions: FloatArray,
                      diagnostics: dict[str, float | str]) -> Guidance:
        """No candidate is free: turn in place toward the freest direction of the scan."""
        pose = context.pose
        heading = pose.yaw + float(directions[int(np.argmax(hard))])
        target = Goal(pose.x + math.cos(heading), pose.y + math.sin(heading))
        N = self.config.navigation_constant
        sigma = context.law.sigma + wrap(heading - context.law.sigma)
        law = LawParameters(N=N, a=-(N - 1.0) * sigma, target=target, sigma=sigma)
        self._choice = (target, N)
        self._turning = True
        return Guidance(law, avoiding=True, speed_factor=0.5, realign=True,
                        diagnostics={**diagnostics, "event": "no free path"})

    def _keep_goal(self, context: AvoidanceContext) -> Guidance:
        law = context.law
        if law.target == context.goal:
            return Guidance(law, avoiding=False)
        pose = context.pose
        self._choice = None
        return Guidance(_goal_law(law, context.goal, self.config.navigation_constant,
                                  pose.x, pose.y), avoiding=False)


def make_avoidance(config: AvoidanceSettings) -> Avoidance:
    """The avoidance of `config.avoidance_mode`."""
    if config.avoidance_mode == "paper":
        return PaperAvoidance(config)
    return FamilyAvoidance(config)


__all__ = ["AvoidanceContext", "FamilyAvoidance", "Guidance", "PaperAvoidance",
           "make_avoidance", "path_clearance", "polar_histogram", "ray_free_lengths",
           "tangent_cones"]
