"""The last safety layer: the robot's disc never drives into a scanned obstacle.

The commanded arc (constant v and w, robot frame) is swept by the disc of `robot_radius` over
the stopping distance; the raw scan points (not the inflated circles) are the obstacles. The
speed is limited so the robot can brake before the first contact (v <= sqrt(2 a (s_free -
buffer))); when that leaves no speed, the robot stops and turns in place toward the freest
direction of the scan. Turning in place never sweeps new area with a disc, so it is always safe.
Vectorized over arc samples x scan points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pronav_core.navigation.scan_processing import ScanObstacles
from pronav_core.types import Command, FloatArray, Pose2D


@dataclass(frozen=True)
class SafetyTunables:
    """The safety layer's design constants (not ROS parameters; docs/controller.md)."""

    arc_samples: int = 12
    """Samples of the commanded arc swept against the scan's points."""
    braking_buffer: float = 0.05
    """m kept free in front of the disc when braking."""
    contact_margin: float = 0.02
    """m added to the robot radius for contact."""
    creep_speed: float = 0.02
    """m/s: below this speed a blocked robot stops and turns instead of creeping."""


class SafetyLimits(Protocol):
    """The configuration values the safety layer reads (NavigatorConfig has them)."""

    @property
    def robot_radius(self) -> float: ...

    @property
    def max_linear_accel(self) -> float: ...

    @property
    def max_angular_speed(self) -> float: ...

    @property
    def linear_speed(self) -> float: ...


def arc_points(curvature: float, lengths: FloatArray) -> FloatArray:
    """Points (k, 2), robot frame, at arc lengths `lengths` along a circle of `curvature`."""
    if abs(curvature) < 1e-9:
        return np.stack((lengths, np.zeros_like(lengths)), axis=-1)
    turn = curvature * lengths
    return np.stack((np.sin(turn) / curvature, (1.0 - np.cos(turn)) / curvature), axis=-1)


def free_arc_length(
    points: FloatArray, curvature: float, horizon: float, radius: float, arc_samples: int
) -> float:
    """Arc length (m) the disc can travel along the arc before touching a point (horizon max).

    A sample only blocks when the disc there is closer to a point than `radius` and closer
    than it is now, so a robot that already touches an obstacle may still move away from it.
    """
    if points.shape[0] == 0 or horizon <= 0.0:
        return horizon
    points = points[np.abs(points).max(axis=1) < horizon + radius]
    if points.shape[0] == 0:
        return horizon
    lengths = np.linspace(0.0, horizon, arc_samples + 1)
    samples = arc_points(curvature, lengths)
    nearest = np.sqrt(((samples[:, None, :] - points[None, :, :]) ** 2).sum(-1).min(axis=1))
    blocked = (nearest < radius) & (nearest < nearest[0] - 1e-6)
    blocked[0] = False
    if not blocked.any():
        return horizon
    return float(lengths[max(int(np.argmax(blocked)) - 1, 0)])


def freest_direction(
    points: FloatArray, fov: tuple[float, float], range_max: float, radius: float
) -> float:
    """Robot-frame direction (rad) of the scan with the most room for the disc.

    Per direction, the distance along it at which the disc of `radius` would touch a point.
    """
    directions = np.linspace(fov[0], fov[1], 37)
    if points.shape[0] == 0:
        return 0.0
    unit = np.stack((np.cos(directions), np.sin(directions)), axis=-1)
    along = unit @ points.T
    lateral = np.abs(unit[:, 0:1] * points[None, :, 1] - unit[:, 1:2] * points[None, :, 0])
    hits = (along > 0.0) & (lateral < radius)
    touch = np.where(hits, along - np.sqrt(np.maximum(radius**2 - lateral**2, 0.0)), range_max)
    room = touch.min(axis=1)
    return float(directions[int(np.argmax(room - 0.1 * np.abs(directions)))])


def safe_command(
    command: Command,
    obstacles: ScanObstacles | None,
    pose: Pose2D,
    config: SafetyLimits,
    last: Command,
    dt: float,
    tunables: SafetyTunables,
) -> tuple[Command, bool]:
    """The command with its speed limited so the disc can stop before any scanned point; the
    scan's points are seen from `pose`, the robot's pose now.

    Returns (command, acted): acted is True when the robot was stopped to turn toward free
    space. The stop may brake harder than max_linear_accel: only to avoid a collision.
    """
    if obstacles is None or command.v <= 0.0:
        return command, False
    brake = config.max_linear_accel
    speed = max(command.v, last.v)
    horizon = speed * speed / (2.0 * brake) + speed * max(dt, 0.05) + tunables.braking_buffer + 0.1
    curvature = command.w / command.v
    points = obstacles.points_from(pose)
    free = free_arc_length(
        points,
        curvature,
        horizon,
        config.robot_radius + tunables.contact_margin,
        tunables.arc_samples,
    )
    if free >= horizon:
        return command, False
    room = max(free - tunables.braking_buffer - command.v * max(dt, 0.05), 0.0)
    v_safe = math.sqrt(2.0 * brake * room)
    if v_safe >= command.v:
        return command, False
    if v_safe > tunables.creep_speed:
        return Command(v_safe, command.w * v_safe / command.v), False
    turn = freest_direction(
        points,
        obstacles.fov_from(pose),
        obstacles.range_max,
        config.robot_radius + tunables.contact_margin,
    )
    w = math.copysign(
        max(min(2.0 * abs(turn), config.max_angular_speed), 0.3 * config.max_angular_speed), turn
    )
    return Command(0.0, w), True


__all__ = ["SafetyTunables", "arc_points", "free_arc_length", "freest_direction", "safe_command"]
