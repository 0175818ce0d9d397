"""Artificial potential field (Khatib 1986) on the laser scan, as a unicycle controller.

Force in the robot frame: an attractive unit pull toward the goal, plus a repulsion from every scan
point closer than `influence` to the disc's edge. The repulsion has magnitude gain * (1/d -
1/influence) / d^2 (the gradient of Khatib's FIRAS potential), away from the point. It is
integrated over the beams' angle, each beam weighted by the angular step it covers, so the scan's
resolution does not change it. The robot steers to the force's direction (w = k * angle) with v =
v_max * cos(angle) reduced by the clearance. The field has the local minima the paper's Fig. 11
points out; that is the point of the baseline.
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
from pronav_core.types import STOP, Command, NavState, Observation, StepResult


@dataclass(frozen=True)
class PotentialFieldConfig:
    """Tunables of the potential field."""

    limits: RobotLimits = field(default_factory=RobotLimits)
    # Gain and influence: the best of a sweep on the random suite of seed 100
    # (pronav_bench/tuning.py, docs/benchmarks.md).
    repulsive_gain: float = 0.03  # scales the FIRAS gradient against the unit attraction
    influence: float = 1.5  # m from the disc's edge beyond which a point does not repel
    heading_gain: float = 3.0  # w = heading_gain * angle of the force
    slow_clearance: float = 0.6  # m: v falls linearly to 0 as the clearance falls to 0
    beam_stride: int = 1

    def __post_init__(self) -> None:
        require(self, ("repulsive_gain", "influence", "heading_gain", "slow_clearance"), above=0.0)
        require(self, ("beam_stride",), at_least=1)


class PotentialField(StepsOnly):
    """Controller: steer along the sum of attractive and repulsive forces."""

    def __init__(self, config: PotentialFieldConfig | None = None) -> None:
        self.config = config or PotentialFieldConfig()

    def reset(self) -> None:
        """The field keeps no state."""

    def force(
        self, goal_xy: tuple[float, float], points: np.ndarray, beam_step: float
    ) -> tuple[float, float, float]:
        """Total force (fx, fy) in the robot frame and the clearance to the nearest point (m).

        points (m, 2) in the robot frame, each standing for `beam_step` radians of the scan.
        """
        cfg = self.config
        gx, gy = goal_xy
        distance = math.hypot(gx, gy)
        fx, fy = gx / distance, gy / distance
        if points.shape[0] == 0:
            return fx, fy, math.inf
        centre_distance = np.hypot(points[:, 0], points[:, 1])
        edge = np.maximum(centre_distance - cfg.limits.radius, 1e-3)
        near = edge < cfg.influence
        clearance = float(np.min(edge))
        if not np.any(near):
            return fx, fy, clearance
        d = edge[near]
        magnitude = cfg.repulsive_gain * (1.0 / d - 1.0 / cfg.influence) / (d * d)
        unit = -points[near] / centre_distance[near, None]
        repulsion = (magnitude[:, None] * unit).sum(axis=0) * beam_step
        return fx + float(repulsion[0]), fy + float(repulsion[1]), clearance

    def step(self, observation: Observation) -> StepResult:
        cfg = self.config
        lim = cfg.limits
        if observation.goal is None:
            return StepResult(STOP, NavState.IDLE)
        gx, gy = goal_in_robot_frame(observation.pose, observation.goal)
        distance = math.hypot(gx, gy)
        if distance <= lim.goal_tolerance:
            return StepResult(STOP, NavState.REACHED)
        points = scan_points(observation.scan, cfg.beam_stride)
        beam_step = 0.0 if observation.scan is None else observation.scan.angle_increment
        fx, fy, clearance = self.force((gx, gy), points, abs(beam_step) * cfg.beam_stride)
        angle = math.atan2(fy, fx)
        w = max(-lim.w_max, min(lim.w_max, cfg.heading_gain * angle))
        slow = min(1.0, max(clearance, 0.0) / cfg.slow_clearance, distance)
        v = lim.v_max * max(0.0, math.cos(angle)) * slow
        state = NavState.AVOIDING if clearance < cfg.influence else NavState.TRACKING
        diagnostics: dict[str, float | str] = {"force_angle": angle, "clearance": clearance}
        return StepResult(Command(v, w), state, diagnostics=diagnostics)
