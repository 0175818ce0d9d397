"""The navigator's configuration: every value a user tunes, with its range, as ROS parameters.

Apart from the navigator (`navigator`) so that what only needs the parameters (the node's
parameter table, the launchers, the docs) starts without the numerics and their compiled kernels.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, Protocol

AVOIDANCE_MODES = ("family", "paper")
LOS_REFERENCES = ("start", "odom")


def _parameter(
    default: Any,
    description: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    choices: tuple[str, ...] = (),
) -> Any:
    """A NavigatorConfig field with the metadata the controller node builds its parameters from."""
    metadata = {
        "description": description,
        "minimum": minimum,
        "maximum": maximum,
        "choices": choices,
    }
    return field(default=default, metadata=metadata)


class NavigatorConfigError(ValueError):
    """A NavigatorConfig value outside its documented range or choices."""


@dataclass(frozen=True)
class NavigatorConfig:
    """Every tunable value of the navigator; field names are the ROS parameter names."""

    navigation_constant: float = _parameter(
        3.0,
        "navigation constant N of the law theta = N sigma + a (19); 1 is pursuit",
        minimum=1.0,
        maximum=20.0,
    )
    deviation_angle: float = _parameter(
        0.0,
        "deviation angle a of the law (19) in rad, from the LOS at the law's start "
        "(los_reference start) or the paper's absolute one (los_reference odom)",
        minimum=-math.pi,
        maximum=math.pi,
    )
    los_reference: str = _parameter(
        "start",
        "direction sigma is measured from: 'start' = the LOS when the law starts "
        "(rotation invariant), 'odom' = the odometry x axis as in the paper",
        choices=LOS_REFERENCES,
    )
    linear_speed: float = _parameter(0.5, "cruise linear speed v (m/s)", minimum=0.01, maximum=10.0)
    min_linear_speed: float = _parameter(
        0.05,
        "lowest speed while approaching the goal (m/s), so that it is reached",
        minimum=0.0,
        maximum=1.0,
    )
    max_angular_speed: float = _parameter(1.5, "limit of |w| (rad/s)", minimum=0.05, maximum=20.0)
    max_linear_accel: float = _parameter(
        1.0,
        "limit of |dv/dt| (m/s^2); also the braking used to slow for the goal and obstacles",
        minimum=0.01,
        maximum=50.0,
    )
    max_angular_accel: float = _parameter(
        3.0, "limit of |dw/dt| (rad/s^2)", minimum=0.01, maximum=100.0
    )
    heading_gain: float = _parameter(
        2.0,
        "gain k_theta (1/s) of the feedback that holds theta = N sigma + a; 0 = the "
        "paper's w = N sigma' alone",
        minimum=0.0,
        maximum=20.0,
    )
    heading_tolerance: float = _parameter(
        0.35,
        "heading error (rad) from theta = N sigma + a above which the robot first turns "
        "in place (ALIGNING, regulation (35)(ii)) until below half of it",
        minimum=0.01,
        maximum=math.pi / 2,
    )
    goal_tolerance: float = _parameter(
        0.25, "distance (m) to the goal at which it is REACHED", minimum=0.01, maximum=10.0
    )
    goal_yaw_tolerance: float = _parameter(
        math.pi,
        "heading error (rad) from a goal's orientation within which it is REACHED; pi or more "
        "(the default pi) = position only, any heading will do (Nav2's yaw_goal_tolerance is "
        "0.25)",
        minimum=0.01,
        maximum=2.0 * math.pi,
    )
    goal_jump_distance: float = _parameter(
        1.0,
        "a goal displaced by more than this (m) between two observations is a new goal "
        "(preemption); less is the same goal moving (interception)",
        minimum=0.0,
        maximum=100.0,
    )
    robot_radius: float = _parameter(
        0.2, "radius (m) of the disc enclosing the robot", minimum=0.0, maximum=5.0
    )
    safety_margin: float = _parameter(
        0.1,
        "clearance (m) added to robot_radius when obstacles are inflated (Section 6.1)",
        minimum=0.0,
        maximum=2.0,
    )
    active_region: float = _parameter(
        3.0,
        "distance r0 (m) within which an obstacle on the collision course triggers "
        "avoidance (Section 6.3); in family mode the length of the predicted paths judged "
        "against the scan",
        minimum=0.1,
        maximum=50.0,
    )
    avoidance_mode: str = _parameter(
        "family",
        "'paper' = Section 6.3 as written, 'family' = choose among predicted "
        "closed-form paths (42)",
        choices=AVOIDANCE_MODES,
    )
    progress_timeout: float = _parameter(
        30.0,
        "time (s) without getting progress_distance closer to the goal before FAILED",
        minimum=0.1,
        maximum=3600.0,
    )
    progress_distance: float = _parameter(
        0.2, "range decrease (m) that counts as progress toward the goal", minimum=0.0, maximum=10.0
    )
    cluster_gap: float = _parameter(
        0.3,
        "scan points farther apart than this (m) belong to different obstacles",
        minimum=0.01,
        maximum=5.0,
    )
    cluster_size: float = _parameter(
        0.15,
        "largest extent (m) of one obstacle cluster; longer walls are split so that "
        "their enclosing circles stay tight",
        minimum=0.02,
        maximum=10.0,
    )
    family_candidates: int = _parameter(
        36, "paths (42) predicted per step in family mode (bounded cost)", minimum=4, maximum=256
    )
    path_samples: int = _parameter(
        16,
        "points per predicted path (42): each family candidate and the published plan",
        minimum=4,
        maximum=200,
    )
    moving_obstacles: bool = _parameter(
        True,
        "follow the scan's round objects from scan to scan (Kalman tracks) and avoid the moving "
        "ones where they will be; false: every scan is a still picture",
    )
    prediction_horizon: float = _parameter(
        3.0,
        "time (s) ahead over which moving obstacles are predicted along the paths and the stop "
        "checked",
        minimum=0.2,
        maximum=20.0,
    )
    command_latency: float = _parameter(
        0.0,
        "time (s) from sending a command to the base acting on it: the pose is moved forward by "
        "it along the current arc before the command is chosen",
        minimum=0.0,
        maximum=2.0,
    )

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            minimum = item.metadata["minimum"]
            maximum = item.metadata["maximum"]
            choices = item.metadata["choices"]
            if isinstance(value, float) and not math.isfinite(value):
                raise NavigatorConfigError(f"{item.name} = {value} must be finite")
            if minimum is not None and value < minimum:
                raise NavigatorConfigError(f"{item.name} = {value} must be >= {minimum}")
            if maximum is not None and value > maximum:
                raise NavigatorConfigError(f"{item.name} = {value} must be <= {maximum}")
            if choices and value not in choices:
                raise NavigatorConfigError(
                    f"{item.name} = {value!r} must be one of {', '.join(choices)}"
                )

    @classmethod
    def from_parameters(cls, values: Mapping[str, object]) -> NavigatorConfig:
        """The config of parameter values (the node's, or a bag's): names that are not fields
        (node-only parameters) are left out, missing ones keep their defaults.

        Raises NavigatorConfigError (or TypeError) when the values do not make a valid config.
        """
        names = {item.name for item in fields(cls)}
        arguments: dict[str, Any] = {name: value for name, value in values.items() if name in names}
        return cls(**arguments)

    @property
    def uses_goal_heading(self) -> bool:
        """Whether a goal's heading is to be reached (goal_yaw_tolerance below pi)."""
        return self.goal_yaw_tolerance < math.pi

    @property
    def inflation(self) -> float:
        """Radius (m) added to every obstacle circle: robot_radius + safety_margin (6.1)."""
        return self.robot_radius + self.safety_margin


class RobotLimitsLike(Protocol):
    """What config_for_robot reads of a robot (pronav_core.baselines.RobotLimits has it; the
    navigator's layer does not import the baselines')."""

    @property
    def v_max(self) -> float: ...
    @property
    def w_max(self) -> float: ...
    @property
    def a_max(self) -> float: ...
    @property
    def alpha_max(self) -> float: ...
    @property
    def radius(self) -> float: ...
    @property
    def goal_tolerance(self) -> float: ...
    @property
    def goal_yaw_tolerance(self) -> float: ...
    @property
    def latency(self) -> float: ...


def config_for_robot(limits: RobotLimitsLike, avoidance_mode: str | None = None) -> NavigatorConfig:
    """The navigator's defaults with a robot's limits and its base's delay (`avoidance_mode`
    None: the default)."""
    config = dataclasses.replace(
        NavigatorConfig(),
        linear_speed=limits.v_max,
        max_angular_speed=limits.w_max,
        max_linear_accel=limits.a_max,
        max_angular_accel=limits.alpha_max,
        robot_radius=limits.radius,
        goal_tolerance=limits.goal_tolerance,
        goal_yaw_tolerance=limits.goal_yaw_tolerance,
        command_latency=limits.latency,
    )
    if avoidance_mode is None:
        return config
    return dataclasses.replace(config, avoidance_mode=avoidance_mode)


__all__ = [
    "AVOIDANCE_MODES",
    "LOS_REFERENCES",
    "NavigatorConfig",
    "NavigatorConfigError",
    "RobotLimitsLike",
    "config_for_robot",
]
