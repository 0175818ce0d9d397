"""Family-mode avoidance: choose among predicted closed-form paths (42), switch by (54).

Our step beyond the paper's Section 6.3. The law gives, for every (N, a) and every target, the
path it will drive in closed form (42). Each step the navigator predicts a bounded family of
such paths in the robot frame and follows the cheapest collision-free one:

- Targets: the goal; the point the navigation function (`navigation_function`) leads to
  within the horizon; per angular sector, the end of the free ray (before the
  inflated circles of Section 6.1) that leaves the least cost-to-go; the previous target.
- Per target, one path per N in N_VALUES leaving at the current law heading (a from the
  continuity switch (54), so the heading does not jump), and one straight path after turning
  in place to face the target ((35)(ii); the navigator regulates the heading first).
- A path is rejected when the robot's disc would touch a scanned obstacle on it (the enclosing
  circles of the clusters, robot_radius + CONTACT_MARGIN) deeper than it does now; the safety
  margin is a cost, not a wall, so that narrow passages stay passable.
- Cost in metres: path length + cost-to-go from its end + the time spent turning (as distance
  at cruise speed) + the share of the path within the safety margin and within the comfortable
  clearance + stopping to turn + changing target (hysteresis), less a small preference for
  the goal itself (so that free space is TRACKING, not AVOIDING).

The winner becomes the law: (54) switches the deviation so that N1 sigma_G1 + a1 equals the
heading (or (35)(i) restarts it at the actual heading when the two have drifted apart). The
clearance along the first SPEED_HORIZON seconds of the chosen path scales the speed.
Everything is vectorized over directions, circles and candidates; the navigation function is
refreshed every NF_PERIOD seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pronav_core.angles import wrap_to_pi
from pronav_core.navigation.avoidance import (
    AvoidanceContext,
    AvoidanceSettings,
    Guidance,
    back_to_goal,
)
from pronav_core.navigation.guidance import LawParameters, candidate_paths, wrap
from pronav_core.navigation.navigation_function import CostToGo, ObstacleMemory, cost_to_go
from pronav_core.navigation.scan_processing import ScanObstacles
from pronav_core.paper.law import continuity_deviation
from pronav_core.types import FloatArray, Goal

# A path is rejected where the disc comes closer than this (m) to a scanned obstacle.
CONTACT_MARGIN = 0.03
# A circle grown over the robot's own position is shrunk to this distance (m) from it.
INSIDE_CLEARANCE = 0.02


def sector_minima(values: FloatArray, sectors: int) -> np.ndarray:
    """Index of the smallest finite value in each of `sectors` equal runs of `values`."""
    width = -(-values.size // sectors)
    padded = np.full(width * sectors, np.inf)
    padded[: values.size] = values
    best = padded.reshape(sectors, width).argmin(axis=1) + width * np.arange(sectors)
    finite: np.ndarray = best[np.isfinite(padded[best])]
    return finite


def free_ray_lengths(
    units: FloatArray, centres: FloatArray, radii: FloatArray, limit: float
) -> FloatArray:
    """Distance along each direction (unit vectors (n, 2)) from the origin before entering a
    circle (robot frame).

    A circle that contains the origin is shrunk to pass just beside it: from inside an inflated
    circle the robot may still move sideways or away, only not deeper.
    """
    if centres.shape[0] == 0:
        return np.full(units.shape[0], limit)
    along = units[:, 0, None] * centres[None, :, 0] + units[:, 1, None] * centres[None, :, 1]
    distance2 = centres[:, 0] ** 2 + centres[:, 1] ** 2
    radius = np.minimum(radii, np.sqrt(distance2) - INSIDE_CLEARANCE)
    depth2 = radius[None, :] ** 2 - (distance2[None, :] - along**2)
    entry = np.where((along > 0.0) & (depth2 > 0.0), along - np.sqrt(np.abs(depth2)), limit)
    free: FloatArray = np.clip(entry.min(axis=1), 0.0, limit)
    return free


def surface_clearance(points: FloatArray, centres: FloatArray, raw_radii: FloatArray) -> FloatArray:
    """Distance (m) from each point (n, k, 2) to the nearest enclosing circle's edge.

    inf without circles; NaN points give NaN. The squared distances come from one matrix
    product, |p|^2 + |c|^2 - 2 p.c, in float32: a thousand points and a hundred circles cheaply.
    """
    if centres.shape[0] == 0:
        return np.full(points.shape[:2], np.inf)
    flat = points.reshape(-1, 2).astype(np.float32)
    centres32 = centres.astype(np.float32)
    squared = (
        (flat * flat).sum(axis=1)[:, None]
        + (centres32 * centres32).sum(axis=1)[None, :]
        - 2.0 * (flat @ centres32.T)
    )
    np.maximum(squared, 0.0, out=squared)
    np.sqrt(squared, out=squared)
    squared -= raw_radii.astype(np.float32)
    clearance: FloatArray = squared.min(axis=1).astype(np.float64)
    return clearance.reshape(points.shape[:2])


@dataclass(frozen=True)
class CandidateFamily:
    """The paths of one family-mode step (robot frame) and their costs (inf: rejected)."""

    points: FloatArray
    cost: FloatArray
    target: np.ndarray
    N: FloatArray
    realign: np.ndarray


class FamilyAvoidance:
    """Choose among predicted closed-form paths (42) for many (N, target); switch by (54)."""

    N_VALUES = (2.0, 4.0, 7.0)
    RAY_DIRECTIONS = 91  # over the laser's field of view
    CLEARANCE_PREFERENCE = 0.3  # m beyond the safety margin that counts as comfortable
    MIN_SUBGOAL_RANGE = 0.5  # m: nearer targets are not proposed (and a kept one is done)
    TARGET_BACKOFF = 0.15  # m short of the end of a free ray
    MARGIN_WEIGHT = 3.0  # m of cost for a path entirely within the safety margin
    SOFT_WEIGHT = 1.0  # m of cost for a path entirely within the comfortable clearance
    SWITCH_COST = 0.6  # m of cost for changing target
    GOAL_PREFERENCE = 0.2  # m of cost taken off the paths to the goal itself (no subgoal)
    SAME_TARGET = 0.75  # m: a target this close to the previous one is no change
    UNSEEN_RADIUS = 0.3  # m: path points farther out must lie in the laser's field of view
    TURN_WEIGHT = 0.5  # share of the time spent turning that counts as lost distance
    REALIGN_COST = 0.3  # m of cost for stopping to turn
    SPEED_HORIZON = 1.5  # s of path over which the clearance sets the speed
    NF_CELL = 0.25  # m, cell of the navigation function's grid
    NF_HALF_WIDTH = 6.0  # m, its grid spans the robot +- this
    NF_INFLATION = 0.8  # x robot_radius: its blocked cells around returns (optimistic)
    NF_DEPTH = 0.5  # m behind each return also blocked (obstacles have a far side)
    NF_CAUTION = 1.2  # x robot_radius: cells this near a return cost more to cross
    NF_CAUTION_COST = 2.0  # extra cost factor of those cells
    NF_PERIOD = 0.25  # s between refreshes of the navigation function
    MEMORY_HALF_WIDTH = 12.0  # m around the robot where past returns are remembered
    MEMORY_TIME = 60.0  # s a return is remembered unless a later scan sees through it

    def __init__(self, config: AvoidanceSettings) -> None:
        self.config = config
        self._fov: tuple[float, float] | None = None
        self._directions = (np.empty(0), np.empty((0, 2)))
        self._layouts: dict[int, tuple[FloatArray, np.ndarray, np.ndarray]] = {}
        self.reset()

    def reset(self) -> None:
        self._choice: tuple[Goal, float] | None = None  # the last target (odom) and its N
        self._turning = False  # turning in place toward the chosen target
        self._ctg: CostToGo | None = None
        self._ctg_time = -math.inf
        self._way_cache: tuple[CostToGo, tuple[int, int, float], tuple[float, float]] | None = None
        self._memory = ObstacleMemory(self.NF_CELL, self.MEMORY_HALF_WIDTH, self.MEMORY_TIME)
        self.last_family: CandidateFamily | None = None

    def guide(self, context: AvoidanceContext) -> Guidance:
        config = self.config
        pose, law, goal = context.pose, context.law, context.goal
        obstacles = context.obstacles
        if obstacles is None:
            self._turning = False
            self._choice = None
            return back_to_goal(context, config.navigation_constant)
        if self._turning:
            # a turn in place is finished before the family is predicted again
            if abs(wrap(law.heading() - pose.yaw)) > 0.5 * config.heading_tolerance:
                return Guidance(
                    law, avoiding=law.target != goal, realign=True, diagnostics={"event": "turning"}
                )
            self._turning = False
        cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)

        def to_local(x: float, y: float) -> FloatArray:
            dx, dy = x - pose.x, y - pose.y
            return np.array([cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy])

        def to_odom(points: FloatArray) -> FloatArray:
            odom = np.empty_like(points)
            odom[..., 0] = pose.x + cos_yaw * points[..., 0] - sin_yaw * points[..., 1]
            odom[..., 1] = pose.y + sin_yaw * points[..., 0] + cos_yaw * points[..., 1]
            return odom

        horizon = min(config.active_region, obstacles.range_max)
        ctg = self._cost_to_go(context, obstacles)
        local, radii, raw = obstacles.local_centres, obstacles.radii, obstacles.raw_radii
        near = np.hypot(local[:, 0], local[:, 1]) - radii < horizon + self.CLEARANCE_PREFERENCE
        local, radii, raw = local[near], radii[near], raw[near]

        # targets (robot frame): goal, the navigation function's way, free-ray ends, previous
        directions, units = self._directions_for(obstacles.fov)
        # free rays end where the disc would touch (the safety margin is left to the cost)
        touch = raw + config.robot_radius + CONTACT_MARGIN
        reach = np.minimum(
            free_ray_lengths(units, local, touch, horizon) - self.TARGET_BACKOFF, horizon
        )
        ends = reach[:, None] * units
        per = len(self.N_VALUES) + 1
        estimate = np.where(reach >= self.MIN_SUBGOAL_RANGE, reach + ctg.at(to_odom(ends)), np.inf)
        ends = ends[sector_minima(estimate, max(config.family_candidates // per - 3, 1))]
        way = to_local(*self._way(ctg, pose.x, pose.y, horizon))
        rows = [to_local(goal.x, goal.y)[None, :], way[None, :], ends]
        if self._choice is not None and self._choice[0] != goal:
            previous = to_local(self._choice[0].x, self._choice[0].y)
            if math.hypot(*previous) > self.MIN_SUBGOAL_RANGE:
                rows.append(previous[None, :])  # the previous target, while it is not reached
        targets = np.concatenate(rows)
        target_range = np.hypot(targets[:, 0], targets[:, 1])
        target_sigma = np.arctan2(targets[:, 1], targets[:, 0])

        # candidates leave at the law's heading, or at the actual one when the two drifted apart
        heading = wrap(law.heading() - pose.yaw)
        anchored = abs(heading) > config.heading_tolerance
        if anchored:
            heading = 0.0
        N, index, realign = self._layout(targets.shape[0])
        sigma = target_sigma[index]
        a = np.where(realign, -(N - 1.0) * sigma, continuity_deviation(1.0, heading, 0.0, N, sigma))
        points = (
            candidate_paths(target_range[index], sigma, N, a, horizon, config.path_samples)
            + targets[index][:, None, :]
        )

        # disc clearance at every point: reject contact, cost the margins
        box = (
            np.nanmax(np.abs(points))
            + config.robot_radius
            + config.safety_margin
            + (self.CLEARANCE_PREFERENCE)
        )
        close = np.abs(local).max(axis=1) - raw < box
        surface = surface_clearance(points, local[close], raw[close])
        moves = np.diff(points, axis=1)
        steps = np.hypot(moves[..., 0], moves[..., 1])
        # between two samples L apart the chord passes nearer an obstacle than both ends: a
        # point obstacle at sqrt(c^2 + L^2 / 4) from the ends is at c from the chord's middle
        contact = config.robot_radius + CONTACT_MARGIN
        half_step = np.empty_like(surface)
        half_step[:, 0], half_step[:, -1] = steps[:, 0], steps[:, -1]
        np.maximum(steps[:, :-1], steps[:, 1:], out=half_step[:, 1:-1])
        half_step *= 0.5
        blocked = (surface < np.sqrt(contact * contact + half_step * half_step)) & (
            surface < surface[:, :1] - 1e-3
        )
        # what the laser does not see (behind a 270 deg scanner) is not known to be free
        bearing = np.arctan2(points[..., 1], points[..., 0])
        unseen = ((bearing < obstacles.fov[0]) | (bearing > obstacles.fov[1])) & (
            np.hypot(points[..., 0], points[..., 1]) > self.UNSEEN_RADIUS
        )
        feasible = ~(blocked | unseen).any(axis=1) & np.isfinite(points[:, :, 0]).all(axis=1)
        within_margin = surface < config.robot_radius + config.safety_margin
        uncomfortable = surface < (
            config.robot_radius + config.safety_margin + self.CLEARANCE_PREFERENCE
        )
        along = np.arctan2(moves[..., 1], moves[..., 0])
        turning = np.abs(wrap_to_pi(np.diff(along, axis=1))).sum(axis=1) + np.abs(
            wrap_to_pi(along[:, 0] - heading)
        )
        turn = np.abs(wrap_to_pi(sigma - heading))
        seconds_to_metres = config.linear_speed / config.max_angular_speed
        cost = (
            steps.sum(axis=1)
            + ctg.at(to_odom(points[:, -1]))
            + self.TURN_WEIGHT * turning * seconds_to_metres
            + self.MARGIN_WEIGHT * within_margin.mean(axis=1)
            + self.SOFT_WEIGHT * uncomfortable.mean(axis=1)
            + np.where(realign, self.REALIGN_COST + turn * seconds_to_metres, 0.0)
        )
        if self._choice is not None:
            # a target near the previous one (the navigation function's way moves with the
            # robot) is the same choice: hysteresis against dithering between two ways
            previous = to_local(self._choice[0].x, self._choice[0].y)
            same = np.hypot(targets[:, 0] - previous[0], targets[:, 1] - previous[1]) < (
                self.SAME_TARGET
            )
            same[0] = True  # back to the goal is never a change to be paid for
            cost += np.where(same[index], 0.02 * np.abs(N - self._choice[1]), self.SWITCH_COST)
        cost[index == 0] -= self.GOAL_PREFERENCE
        cost = np.where(feasible, cost, np.inf)
        best = int(np.argmin(cost))
        self.last_family = CandidateFamily(points, cost, index, N, realign)
        diagnostics: dict[str, float | str] = {
            "candidates": float(cost.size),
            "feasible": float(feasible.sum()),
        }
        if not feasible[best]:
            return self._turn_to_free(context, directions, reach, diagnostics)

        chosen = int(index[best])
        target = goal if chosen == 0 else Goal(*to_odom(targets[chosen]).tolist())
        self._choice = (target, float(N[best]))
        self._turning = bool(realign[best]) and turn[best] > 0.5 * config.heading_tolerance
        new_law = self._adopt(context, target, float(N[best]), bool(realign[best]), anchored)
        ahead = np.hypot(points[best, :, 0], points[best, :, 1]) <= max(
            self.SPEED_HORIZON * config.linear_speed, 0.5
        )
        clearance = float(surface[best][ahead].min()) - config.robot_radius
        diagnostics["clearance"] = clearance - config.safety_margin
        diagnostics["cost"] = float(cost[best])
        speed = float(
            np.clip(
                0.5 + clearance / (2.0 * (self.CLEARANCE_PREFERENCE + config.safety_margin)),
                0.5,
                1.0,
            )
        )
        return Guidance(
            new_law,
            avoiding=chosen != 0,
            speed_factor=speed,
            realign=bool(realign[best]),
            diagnostics=diagnostics,
            plan=to_odom(points[best]),
        )

    def _adopt(
        self, context: AvoidanceContext, target: Goal, N: float, realign: bool, anchored: bool
    ) -> LawParameters:
        """The law of the chosen candidate, in the odometry frame."""
        pose, law = context.pose, context.law
        if not (realign or anchored):
            if law.target == target and law.N == N:
                return law
            return law.switched(target, N, pose.x, pose.y)  # (54)
        sigma = law.sigma + wrap(math.atan2(target.y - pose.y, target.x - pose.x) - law.sigma)
        if realign:  # face the target: theta = sigma, regulated to first (35)(ii)
            return LawParameters(N=N, a=-(N - 1.0) * sigma, target=target, sigma=sigma)
        # (35)(i): the law restarts at the actual heading instead of regulating back to it
        theta = law.heading() + wrap(pose.yaw - law.heading())
        return LawParameters(N=N, a=theta - N * sigma, target=target, sigma=sigma)

    def _cost_to_go(self, context: AvoidanceContext, obstacles: ScanObstacles) -> CostToGo:
        """The navigation function, refreshed every NF_PERIOD or when the goal or robot moved."""
        pose, goal = context.pose, context.goal
        ctg = self._ctg
        centre = self.NF_CELL * math.ceil(self.NF_HALF_WIDTH / self.NF_CELL)
        if (
            ctg is None
            or not 0.0 <= context.time - self._ctg_time < self.NF_PERIOD
            or math.hypot(goal.x - ctg.goal[0], goal.y - ctg.goal[1]) > self.NF_CELL
            or max(abs(pose.x - ctg.origin[0] - centre), abs(pose.y - ctg.origin[1] - centre))
            > 0.5 * self.NF_HALF_WIDTH
        ):
            cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
            points = obstacles.points
            odom = np.stack(
                (
                    pose.x + cos_yaw * points[:, 0] - sin_yaw * points[:, 1],
                    pose.y + sin_yaw * points[:, 0] + cos_yaw * points[:, 1],
                ),
                axis=-1,
            )
            laser = obstacles.laser_pose()  # the beams start there, in the laser's frame
            self._memory.update(
                context.time,
                (laser.x, laser.y, laser.yaw),
                odom,
                (
                    obstacles.fov[0] - obstacles.mount.yaw,
                    obstacles.angle_increment,
                    obstacles.free_ranges,
                ),
            )
            ctg = cost_to_go(
                odom,
                (pose.x, pose.y),
                (goal.x, goal.y),
                cell=self.NF_CELL,
                half_width=self.NF_HALF_WIDTH,
                inflation=self.NF_INFLATION * self.config.robot_radius,
                depth=self.NF_DEPTH,
                caution=self.NF_CAUTION * self.config.robot_radius,
                caution_cost=self.NF_CAUTION_COST,
                remembered=self._memory,
                time=context.time,
            )
            self._ctg, self._ctg_time = ctg, context.time
        return ctg

    def _way(self, ctg: CostToGo, x: float, y: float, horizon: float) -> tuple[float, float]:
        """The navigation function's way point, computed once per grid and robot cell."""
        key = (round(x / self.NF_CELL), round(y / self.NF_CELL), horizon)
        cached = self._way_cache
        if cached is None or cached[0] is not ctg or cached[1] != key:
            cached = self._way_cache = (ctg, key, ctg.descend((x, y), horizon))
        return cached[2]

    def _layout(self, targets: int) -> tuple[FloatArray, np.ndarray, np.ndarray]:
        """Per candidate its N, its target's index and whether it turns to face the target
        first: for each target a path per N_VALUES, then the navigation constant's after
        turning (made once per number of targets; read-only)."""
        layout = self._layouts.get(targets)
        if layout is None:
            per = len(self.N_VALUES) + 1
            layout = (
                np.tile(np.array([*self.N_VALUES, self.config.navigation_constant]), targets),
                np.repeat(np.arange(targets), per),
                np.tile(np.arange(per) == per - 1, targets),
            )
            for array in layout:
                array.flags.writeable = False
            self._layouts[targets] = layout
        return layout

    def _directions_for(self, fov: tuple[float, float]) -> tuple[FloatArray, FloatArray]:
        """RAY_DIRECTIONS angles over the field of view and their unit vectors (n, 2)."""
        if fov != self._fov:
            self._fov = fov
            directions = np.linspace(fov[0], fov[1], self.RAY_DIRECTIONS)
            self._directions = (
                directions,
                np.stack((np.cos(directions), np.sin(directions)), axis=-1),
            )
        return self._directions

    def _turn_to_free(
        self,
        context: AvoidanceContext,
        directions: FloatArray,
        reach: FloatArray,
        diagnostics: dict[str, float | str],
    ) -> Guidance:
        """No candidate is free: turn in place toward the freest direction of the scan."""
        pose, law = context.pose, context.law
        heading = pose.yaw + float(directions[int(np.argmax(reach))])
        target = Goal(pose.x + math.cos(heading), pose.y + math.sin(heading))
        N = self.config.navigation_constant
        sigma = law.sigma + wrap(heading - law.sigma)
        self._choice = (target, N)
        self._turning = True
        return Guidance(
            LawParameters(N=N, a=-(N - 1.0) * sigma, target=target, sigma=sigma),
            avoiding=True,
            speed_factor=0.5,
            realign=True,
            diagnostics={**diagnostics, "event": "no free path"},
        )


__all__ = [
    "CandidateFamily",
    "FamilyAvoidance",
    "free_ray_lengths",
    "sector_minima",
    "surface_clearance",
]
