"""The dynamic window approach (Fox, Burgard, Thrun 1997), evaluated as arrays over its window.

Search space (Section 4 of the DWA paper), for the measured velocity (v_c, w_c):
- circular trajectories: every (v, w) on a grid is an arc of curvature w / v (a turn in place
  when v = 0), driven for one window interval;
- dynamic window V_d: v in [v_c - a dt, v_c + a dt], w in [w_c - alpha dt, w_c + alpha dt],
  intersected with V_s = [0, v_max] x [-w_max, w_max];
- admissible velocities V_a: v <= sqrt(2 dist(v, w) a) and |w| <= sqrt(2 dist(v, w) alpha).
  dist(v, w) is the arc length to the first scan point the disc meets along the arc (exact for
  a disc, `arc_distances`). Here the braking distance also counts the distance driven during
  one reaction time (the control period): v t_r + v^2 / (2 a) <= dist. The robot can thus
  still stop after the next command.
Moving candidates (v > 0) are preferred; standing still or turning in place is the recovery
when none is admissible, as in ROS's DWA local planner.
Objective over V_d and V_a: G = alpha_h heading + beta dist + gamma velocity, each term in [0, 1]:
- heading = 1 - |angle to the goal| / pi at the pose reached after the interval and a full
  brake (as Fox et al.);
- dist = min(dist', clearance_cap) / clearance_cap, with dist' measured for the disc inflated
  by `safety_margin`. Admissibility uses the smaller `collision_margin`, and never more than
  the present clearance, so that a robot inside the margin can drive out;
- velocity = v / v_max.
Recovery: turn in place at w_max, toward the goal first, then keeping that direction until a
moving candidate is admissible again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pronav_core.baselines.common import (
    RobotLimits,
    StepsOnly,
    goal_in_robot_frame,
    require,
    scan_points,
)
from pronav_core.types import STOP, Command, FloatArray, NavState, Observation, StepResult

_STRAIGHT_CURVATURE = 1e-6


@dataclass(frozen=True)
class DwaConfig:
    """Tunables of the dynamic window approach; weights as Fox et al. name them."""

    limits: RobotLimits = field(default_factory=RobotLimits)
    # alpha, beta, gamma of the DWA paper (which used 2, 0.2, 0.2): the best of a sweep on the
    # random suite of seed 100 (pronav_bench/tuning.py, docs/benchmarks.md)
    heading_weight: float = 0.5
    clearance_weight: float = 0.5
    velocity_weight: float = 0.6
    window_time: float = 0.25  # s: the interval the window and the trajectories span
    reaction_time: float = 0.1  # s driven before a brake starts (at least the control period)
    clearance_cap: float = 2.0  # m: dist(v, w) saturates here
    safety_margin: float = 0.1  # m added to the disc's radius for the clearance term
    collision_margin: float = 0.03  # m added to the disc's radius for admissibility
    v_samples: int = 11
    w_samples: int = 21
    beam_stride: int = 2

    def __post_init__(self) -> None:
        require(self, ("window_time", "clearance_cap", "reaction_time"), above=0.0)
        require(
            self,
            (
                "heading_weight",
                "clearance_weight",
                "velocity_weight",
                "safety_margin",
                "collision_margin",
            ),
            at_least=0.0,
        )
        require(self, ("v_samples", "w_samples"), at_least=2)
        require(self, ("beam_stride",), at_least=1)


def arc_distances(
    v: FloatArray, w: FloatArray, points: FloatArray, radius: float, cap: float
) -> FloatArray:
    """dist(v, w): arc length the disc drives along each circular arc before it meets a point.

    v, w: (n,) candidate velocities (v >= 0); points (m, 2) in the robot frame (x forward);
    radius: the disc's (inflated) radius. Exact for a disc. On an arc of radius R about c = (0,
    1/k), k = w / v, the centre passes within `radius` of a point p at distance rho from c. It
    does so while its angle about c is within arccos((R^2 + rho^2 - radius^2) / (2 R rho)) of
    p's. The distance is R times the angle turned until that zone begins (0 when the disc
    overlaps p now). Straight lines (|k| tiny) use x - sqrt(radius^2 - y^2). Distances are
    capped at `cap`; a turn in place (v = 0) drives nowhere and gets `cap`."""
    n = v.shape[0]
    dist = np.full(n, cap)
    if points.shape[0] == 0:
        return dist
    moving = v > 0.0
    k = np.where(moving, w / np.where(moving, v, 1.0), 0.0)
    straight = moving & (np.abs(k) < _STRAIGHT_CURVATURE)
    curved = moving & ~straight
    px, py = points[:, 0], points[:, 1]
    if np.any(straight):
        overlap = np.hypot(px, py) < radius
        ahead = (np.abs(py) < radius) & (px > 0.0)
        if np.any(overlap):
            dist[straight] = 0.0
        elif np.any(ahead):
            along = px[ahead] - np.sqrt(radius * radius - py[ahead] ** 2)
            dist[straight] = min(cap, max(float(np.min(along)), 0.0))
    if np.any(curved):
        centre_y = 1.0 / k[curved]
        arc_radius = np.abs(centre_y)
        rho = np.hypot(px[None, :], py[None, :] - centre_y[:, None])
        rows, cols = np.nonzero(np.abs(rho - arc_radius[:, None]) < radius)
        R = arc_radius[rows]
        r = rho[rows, cols]
        side = np.sign(centre_y[rows])
        # Angle of p about c, counted the way the robot turns from its start (-side * pi / 2).
        phi = np.arctan2(py[cols] - centre_y[rows], px[cols])
        travel = np.mod(side * phi + 0.5 * np.pi, 2.0 * np.pi)
        cosine = (R * R + r * r - radius * radius) / np.maximum(2.0 * R * r, 1e-12)
        half_zone = np.arccos(np.clip(cosine, -1.0, 1.0))
        overlapping = (travel - half_zone <= 0.0) | (travel + half_zone >= 2.0 * np.pi)
        hit = np.where(overlapping, 0.0, R * (travel - half_zone))
        arc_dist = np.full(centre_y.shape[0], cap)
        np.minimum.at(arc_dist, rows, hit)
        dist[curved] = arc_dist
    return dist


class DynamicWindow(StepsOnly):
    """Controller: the dynamic window approach over the laser scan."""

    def __init__(self, config: DwaConfig | None = None) -> None:
        self.config = config or DwaConfig()
        self._recovery_sign = 0.0

    def reset(self) -> None:
        """Forget the direction of a recovery turn."""
        self._recovery_sign = 0.0

    def window(self, v_now: float, w_now: float) -> tuple[FloatArray, FloatArray]:
        """The dynamic window V_d intersected with V_s, sampled as flat (v, w) arrays."""
        cfg = self.config
        lim = cfg.limits
        dt = cfg.window_time
        v_lo = max(0.0, v_now - lim.a_max * dt)
        v_hi = min(lim.v_max, max(v_now, 0.0) + lim.a_max * dt)
        w_lo = max(-lim.w_max, w_now - lim.alpha_max * dt)
        w_hi = min(lim.w_max, w_now + lim.alpha_max * dt)
        v_axis = np.linspace(v_lo, max(v_hi, v_lo), cfg.v_samples)
        w_axis = np.linspace(min(w_lo, w_hi), w_hi, cfg.w_samples)
        if w_lo < 0.0 < w_hi:
            w_axis = np.union1d(w_axis, [0.0])  # straight ahead is always a candidate
        v_grid, w_grid = np.meshgrid(v_axis, w_axis, indexing="ij")
        return v_grid.ravel(), w_grid.ravel()

    def heading_scores(
        self, v: FloatArray, w: FloatArray, goal_xy: tuple[float, float]
    ) -> FloatArray:
        """1 - |angle to the goal| / pi at the pose after the interval and a full brake."""
        lim = self.config.limits
        dt = self.config.window_time
        distance = v * dt + v * v / (2.0 * lim.a_max)
        # Along the arc of curvature w / v, or in place (v = 0) braking w at alpha_max.
        braking_turn = np.where(
            v > 0.0, w * v / (2.0 * lim.a_max), w * np.abs(w) / (2.0 * lim.alpha_max)
        )
        turn = w * dt + braking_turn
        # Pose after driving `distance` along the arc of curvature w / v, turning by `turn`.
        small = np.abs(turn) < 1e-9
        safe_turn = np.where(small, 1.0, turn)
        chord = np.where(small, 1.0, np.sin(safe_turn) / safe_turn)
        bend = np.where(small, 0.0, (1.0 - np.cos(safe_turn)) / safe_turn)
        x = distance * chord
        y = distance * bend
        bearing = np.arctan2(goal_xy[1] - y, goal_xy[0] - x) - turn
        error = np.abs(np.arctan2(np.sin(bearing), np.cos(bearing)))
        scores: FloatArray = 1.0 - error / np.pi
        return scores

    def step(self, observation: Observation) -> StepResult:
        cfg = self.config
        lim = cfg.limits
        if observation.goal is None:
            return StepResult(STOP, NavState.IDLE)
        gx, gy = goal_in_robot_frame(observation.pose, observation.goal)
        if math.hypot(gx, gy) <= lim.goal_tolerance:
            return StepResult(STOP, NavState.REACHED)
        v, w = self.window(observation.velocity.v, observation.velocity.w)
        reach = cfg.clearance_cap + lim.radius + cfg.safety_margin
        points = scan_points(observation.scan, cfg.beam_stride, max_range=reach)
        # Admissibility with the disc and a small collision margin (never more than the present
        # clearance, so a robot already inside it can drive out); the clearance term with the
        # larger safety margin.
        nearest = float(np.min(np.hypot(points[:, 0], points[:, 1]))) if points.size else math.inf
        hard_radius = min(lim.radius + cfg.collision_margin, nearest - 1e-3)
        dist = arc_distances(v, w, points, hard_radius, cfg.clearance_cap)
        clearance = arc_distances(v, w, points, lim.radius + cfg.safety_margin, cfg.clearance_cap)
        stopping = v * cfg.reaction_time + v * v / (2.0 * lim.a_max)
        admissible = (v > 0.0) & (stopping <= dist)
        admissible &= np.abs(w) <= np.sqrt(2.0 * dist * lim.alpha_max)
        if not np.any(admissible):
            if self._recovery_sign == 0.0:
                self._recovery_sign = 1.0 if math.atan2(gy, gx) >= 0.0 else -1.0
            turn = self._recovery_sign * lim.w_max
            return StepResult(Command(0.0, turn), NavState.AVOIDING, diagnostics={"admissible": 0})
        self._recovery_sign = 0.0
        objective = (
            cfg.heading_weight * self.heading_scores(v, w, (gx, gy))
            + cfg.clearance_weight * clearance / cfg.clearance_cap
            + cfg.velocity_weight * v / lim.v_max
        )
        objective = np.where(admissible, objective, -np.inf)
        best = int(np.argmax(objective))
        state = NavState.AVOIDING if dist[best] < cfg.clearance_cap else NavState.TRACKING
        diagnostics: dict[str, float | str] = {
            "admissible": float(np.count_nonzero(admissible)),
            "objective": float(objective[best]),
            "dist": float(dist[best]),
        }
        plan = self.predicted_arc(float(v[best]), float(w[best]), observation)
        command = Command(float(v[best]), float(w[best]))
        return StepResult(command, state, plan=plan, diagnostics=diagnostics)

    def predicted_arc(self, v: float, w: float, observation: Observation) -> FloatArray:
        """The chosen arc over the next second, (k, 2) in the odometry frame."""
        t = np.linspace(0.0, 1.0, 11)
        heading = observation.pose.yaw + w * t
        if abs(w) < 1e-9:
            x = observation.pose.x + v * t * math.cos(observation.pose.yaw)
            y = observation.pose.y + v * t * math.sin(observation.pose.yaw)
        else:
            x = observation.pose.x + v / w * (np.sin(heading) - math.sin(observation.pose.yaw))
            y = observation.pose.y - v / w * (np.cos(heading) - math.cos(observation.pose.yaw))
        return np.column_stack((x, y))
