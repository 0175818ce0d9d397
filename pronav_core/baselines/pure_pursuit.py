"""Pure pursuit with stop: the law (19) with N = 1, a = 0, and an emergency stop.

The robot turns in place while its heading is far from the LOS angle sigma (2). It then drives
along the LOS (w = k (sigma - theta) holds theta = sigma), slowing near the goal. It stops before a
scanned obstacle in its corridor. It never goes around anything: what a user gets from the simplest
goal follower with a bumper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pronav_core.baselines.common import (
    RobotLimits,
    StepsOnly,
    corridor_free_distance,
    goal_in_robot_frame,
    require,
    scan_points,
)
from pronav_core.types import STOP, Command, NavState, Observation, StepResult


@dataclass(frozen=True)
class PurePursuitConfig:
    """Tunables of pure pursuit with stop."""

    limits: RobotLimits = field(default_factory=RobotLimits)
    heading_gain: float = 3.0  # w = heading_gain * (sigma - theta), rad/s per rad
    turn_in_place_error: float = 0.6  # rad: turn in place above this heading error
    stop_margin: float = 0.05  # m kept between the disc and an obstacle ahead
    slowdown_radius: float = 1.0  # m: v falls linearly to the goal inside this range

    def __post_init__(self) -> None:
        require(self, ("heading_gain", "turn_in_place_error", "slowdown_radius"), above=0.0)
        require(self, ("stop_margin",), at_least=0.0)


class PurePursuit(StepsOnly):
    """Controller: pure pursuit (N = 1) with turn in place and a stop before obstacles."""

    def __init__(self, config: PurePursuitConfig | None = None) -> None:
        self.config = config or PurePursuitConfig()

    def reset(self) -> None:
        """Pure pursuit keeps no state."""

    def step(self, observation: Observation) -> StepResult:
        cfg = self.config
        lim = cfg.limits
        if observation.goal is None:
            return StepResult(STOP, NavState.IDLE)
        gx, gy = goal_in_robot_frame(observation.pose, observation.goal)
        distance = math.hypot(gx, gy)
        if distance <= lim.goal_tolerance:
            return StepResult(STOP, NavState.REACHED)
        error = math.atan2(gy, gx)  # sigma - theta, wrapped
        w = max(-lim.w_max, min(lim.w_max, cfg.heading_gain * error))
        if abs(error) > cfg.turn_in_place_error:
            return StepResult(Command(0.0, w), NavState.ALIGNING, diagnostics={"error": error})
        points = scan_points(observation.scan)
        free = corridor_free_distance(points, lim.radius) - cfg.stop_margin
        braking_speed = math.sqrt(2.0 * lim.a_max * max(free, 0.0))
        v = min(lim.v_max, braking_speed, lim.v_max * distance / cfg.slowdown_radius)
        v *= math.cos(error)
        if free <= 0.0:
            return StepResult(Command(0.0, 0.0), NavState.AVOIDING, diagnostics={"free": free})
        return StepResult(Command(v, w), NavState.TRACKING, diagnostics={"free": free})
