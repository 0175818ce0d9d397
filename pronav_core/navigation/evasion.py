"""Active evasion: a robot that a person will walk into moves out of the way.

People who ignore the robot walk into it where it stands. Braking keeps such a contact not the
robot's fault, but it is still a contact. Evasion looks at the safety layer's verdict. It acts
when a moving obstacle's prediction will reach the robot on the verdict's way: within `horizon`
while the verdict leaves it standing (braking or turning in place), within `urgency` while it
drives on. It then tries motions within the limits: turning toward one of `directions` over the
field of view (a disc robot turns in place), driving there at half or full linear_speed for
`preview` s, then braking to rest and waiting. Each one's time to contact is the first instant
its disc meets a prediction grown by half growth_share * obstacle_accel times the time ahead
squared. The latest one wins when it beats the verdict's own by `gain` s. Ties go to the
direction nearest the goal's, then to the slower. An evasion under way counts `gain` s more, so
that it is not dropped for a nearly equal one.

Only the tracks sure to move are evaded (the navigator's moving set: classified moving, or
fast): a still thing's noisy track in a static field must not make the robot dodge. The braking
guarantee stays, against every track, still ones too: a person standing may walk on. A motion
is tried only when its first command, held one control period and braked at the limits,
reaches no still return it does not move away from. At every instant it must also keep clear of
each track's prediction grown by the whole obstacle_accel, or stay as far from that track as the
verdict's own stop. Moving away from a person who walks into the robot is never moving into
that person, nor into another one. Its whole preview must keep off the still returns and within
the field of view. The laser does not see behind the robot, so evasion never backs up.

Off by default (`EvasionTunables.enabled`): docs/benchmarks.md, Crowds, says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pronav_core.navigation.moving import MovingObstacles, timed_clearance
from pronav_core.navigation.safety import (
    SafetyLimits,
    SafetyTunables,
    SafetyVerdict,
    Surroundings,
    blocked_motions,
    stopping_motions,
)
from pronav_core.navigation.tracking import TrackedObstacles, worst_variance
from pronav_core.navigation.tunables import tunable
from pronav_core.types import BoolArray, Command, FloatArray


@dataclass(frozen=True)
class EvasionTunables:
    """Active evasion's design constants (not ROS parameters; docs/controller.md)."""

    enabled: bool = tunable(
        False,
        "Evade at all. Off: on the held-out crowds and DynaBARN it made more contacts the "
        "robot's fault (docs/benchmarks.md, Crowds).",
    )
    horizon: float = tunable(
        3.0, "s ahead within which a prediction reaching a standing robot is a threat to evade."
    )
    urgency: float = tunable(
        1.2, "s: a robot on its way (not stopped) evades only a contact this near on that way."
    )
    growth_share: float = tunable(
        0.1,
        "Share of the safety layer's obstacle_accel that grows the predictions a time to "
        "contact is measured against (the whole growth makes every motion meet them alike).",
    )
    preview: float = tunable(1.5, "s an evasive command is assumed held before it brakes.")
    gain: float = tunable(
        0.1, "s: an evasive command must delay the contact by this much over braking."
    )
    directions: int = tunable(
        13, "Directions tried over the field of view, each at half and at full linear_speed."
    )


def every_track(tracked: TrackedObstacles) -> MovingObstacles:
    """Every track, still ones too, as moving obstacles: a person standing may walk on."""
    covariances = tracked.covariances
    return MovingObstacles(
        tracked.time,
        tracked.positions,
        tracked.velocities,
        tracked.radii,
        np.sqrt(np.maximum(worst_variance(covariances[:, :2, :2]), 0.0)),
        np.sqrt(np.maximum(worst_variance(covariances[:, 2:, 2:]), 0.0)),
    )


def in_sight(poses: FloatArray, fov: tuple[float, float], reach: float) -> BoolArray:
    """Which motions (c, k, 3) keep their centre where the scan looks: within the field of view
    `fov` (rad, robot frame), or within `reach` of the start."""
    positions = poses[..., :2]
    angle = np.arctan2(positions[..., 1], positions[..., 0])
    low, high = fov
    seen = np.remainder(angle - low, 2.0 * math.pi) <= (high - low)
    seen |= np.hypot(positions[..., 0], positions[..., 1]) <= reach
    return np.asarray(seen.all(axis=1))


def contact_times(
    poses: FloatArray,
    times: FloatArray,
    moving: MovingObstacles,
    now: float,
    radius: float,
    horizon: float,
    accel: float,
    safety: SafetyTunables,
) -> FloatArray:
    """Time (s from now) at which each motion (c, k, 3) sampled at `times` (k,), then at rest at
    its last pose until `horizon`, first meets a grown prediction; inf when none does."""
    positions = poses[..., :2]
    step = max(safety.substep, 1e-3)
    if times[-1] < horizon:
        rest = times[-1] + step * np.arange(1, math.ceil((horizon - times[-1]) / step) + 1)
        times = np.concatenate((times, rest))
        positions = np.concatenate(
            (positions, np.repeat(positions[:, -1:, :], rest.size, axis=1)), axis=1
        )
    if len(moving) == 0:
        return np.full(positions.shape[0], np.inf)
    at = np.broadcast_to(now + times, positions.shape[:2])
    clearance = timed_clearance(positions, at, moving, safety.prediction_sigmas)
    ahead = np.maximum(now + times - moving.time, 0.0)
    touching = clearance < radius + 0.5 * accel * ahead * ahead
    first = np.argmax(touching, axis=1)
    return np.where(touching.any(axis=1), times[first], np.inf)


def stands(verdict: SafetyVerdict, safety: SafetyTunables) -> bool:
    """Whether the safety layer's verdict leaves the robot where it is: it brakes, or it turns
    in place (no faster than creep_speed)."""
    return verdict.stopped or verdict.command.v <= safety.creep_speed


def no_closer(
    stops: FloatArray,
    times: FloatArray,
    points: FloatArray,
    moving: MovingObstacles,
    now: float,
    radius: float,
    safety: SafetyTunables,
) -> BoolArray:
    """Which motions (c,) of stops (c + 1, k, 3) keep the braking guarantee.

    The last of the stops is the safety layer's own. A motion keeps the guarantee when it
    reaches no still return it does not move away from. At every instant it must also keep
    clear of each obstacle's grown prediction, or stay at least as far from that obstacle as the
    safety layer's own stop. A motion away from a person who walks into the robot is then one
    into neither that person nor another.
    """
    kept = ~blocked_motions(
        stops[:-1], times, points, MovingObstacles.none(now), now, radius, safety
    )
    at = np.broadcast_to(now + times, stops.shape[:2])
    positions = np.ascontiguousarray(stops[..., :2])
    reach = radius + 0.5 * safety.obstacle_accel * np.square(
        np.maximum(now + times - moving.time, 0.0)
    )
    for track in _each(moving):  # each on its own: the nearest may change along the way
        clearance = timed_clearance(positions, at, track, safety.prediction_sigmas)
        clear = clearance[:-1] >= reach
        farther = clearance[:-1] >= clearance[-1:] - 1e-9
        kept &= (clear | farther).all(axis=1)
    return np.asarray(kept)


def _each(moving: MovingObstacles) -> list[MovingObstacles]:
    """Every obstacle of `moving` on its own."""
    return [
        MovingObstacles(
            moving.time,
            moving.centres[m : m + 1],
            moving.velocities[m : m + 1],
            moving.radii[m : m + 1],
            moving.position_sigmas[m : m + 1],
            moving.velocity_sigmas[m : m + 1],
        )
        for m in range(len(moving))
    ]


def steered_motions(
    v0: float,
    w0: float,
    directions: FloatArray,
    speeds: FloatArray,
    preview: float,
    config: SafetyLimits,
    substep: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The motions of steering toward each robot-frame direction (c,) for `preview` s, then
    braking to rest.

    Each drives at its speed (c,) once within a quarter turn of its direction. From (v0, w0), v
    and w reach their targets at the limits, the turn slowing to stop on the direction.

    Returns the sample times (k,), the poses (c, k, 3) and the first commands (c, 2) of (v, w).
    """
    accel, angular_accel = config.max_linear_accel, config.max_angular_accel
    w_max = config.max_angular_speed

    def targets(heading: FloatArray) -> tuple[FloatArray, FloatArray]:
        error = np.remainder(directions - heading + math.pi, 2.0 * math.pi) - math.pi
        turn = np.minimum(np.sqrt(2.0 * angular_accel * np.abs(error)), w_max)
        ahead = np.abs(error) < 0.25 * math.pi
        return np.where(ahead, speeds * np.cos(error), 0.0), np.copysign(turn, error)

    count = directions.shape[0]
    stop = preview + float(np.max(speeds, initial=0.0)) / accel + w_max / angular_accel
    steps = max(2, math.ceil(stop / substep))
    h = stop / steps
    times = h * np.arange(steps + 1, dtype=np.float64)
    poses = np.zeros((count, steps + 1, 3))
    v, w = np.full(count, v0), np.full(count, w0)
    heading = np.zeros(count)
    v_first, w_first = targets(heading)
    for k in range(steps):
        if times[k] < preview:
            v_target, w_target = targets(heading)
        else:
            v_target, w_target = np.zeros(count), np.zeros(count)
        v_next = v + np.clip(v_target - v, -accel * h, accel * h)
        w_next = w + np.clip(w_target - w, -angular_accel * h, angular_accel * h)
        v_mid, w_mid = 0.5 * (v + v_next), 0.5 * (w + w_next)
        middle = heading + 0.5 * w_mid * h
        poses[:, k + 1, 0] = poses[:, k, 0] + v_mid * h * np.cos(middle)
        poses[:, k + 1, 1] = poses[:, k, 1] + v_mid * h * np.sin(middle)
        heading = heading + w_mid * h
        poses[:, k + 1, 2] = heading
        v, w = v_next, w_next
    return times, poses, np.column_stack((v_first, w_first))


@dataclass(frozen=True)
class Evasion:
    """What `evade` decided: the verdict to send and, when it evades, the robot-frame direction
    it steers to (None while the safety layer's verdict stands)."""

    verdict: SafetyVerdict
    direction: float | None = None


def evade(
    verdict: SafetyVerdict,
    measured: Command,
    surroundings: Surroundings,
    config: SafetyLimits,
    period: float,
    toward: float,
    safety: SafetyTunables,
    tunables: EvasionTunables,
    previous: float | None = None,
    threats: MovingObstacles | None = None,
) -> Evasion:
    """The safety layer's `verdict`, or the allowed motion that keeps clear the longest.

    It evades when a grown prediction will reach the robot on the verdict's way (module doc).
    `surroundings` as `safe_command`'s (robot frame at the pose the command is for).
    `toward`: the goal's direction (rad, robot frame).
    `previous`: the direction (robot frame) the step before evaded to, if it did.
    `threats`: the tracks to evade (default: all of surroundings' moving ones).
    The braking guarantee holds against all of surroundings' moving ones in any case.
    """
    kept = Evasion(verdict)
    threats = surroundings.moving if threats is None else threats
    if len(threats) == 0:
        return kept
    radius = config.robot_radius + safety.contact_margin
    growth = tunables.growth_share * safety.obstacle_accel
    own = np.array([[verdict.command.v, verdict.command.w]])
    hold = max(period, safety.min_period)
    preview = max(tunables.preview, hold)
    times, poses = stopping_motions(
        measured.v,
        measured.w,
        own,
        preview,
        config.max_linear_accel,
        config.max_angular_accel,
        safety.substep,
    )
    now = surroundings.now
    threat = contact_times(poses, times, threats, now, radius, tunables.horizon, growth, safety)[0]
    if threat >= (tunables.horizon if stands(verdict, safety) else tunables.urgency):
        return kept
    motions = _evasive_motions(measured, own, surroundings, config, safety, tunables, hold)
    if not motions.allowed.any():
        return kept
    contact = contact_times(
        motions.poses, motions.times, threats, now, radius, tunables.horizon, growth, safety
    )
    contact = np.where(motions.allowed, np.minimum(contact, tunables.horizon), -np.inf)
    chosen = _latest_contact(motions, contact, threat, toward, previous, surroundings.fov, tunables)
    if chosen is None:
        return kept
    command = Command(float(motions.commands[chosen, 0]), float(motions.commands[chosen, 1]))
    return Evasion(SafetyVerdict(command, True, True), float(motions.directions[chosen]))


@dataclass(frozen=True)
class _Motions:
    """Evasion's candidate motions: where each steers, how fast, its preview and if allowed."""

    directions: FloatArray  # (c,) robot-frame directions
    speeds: FloatArray  # (c,) m/s
    times: FloatArray  # (k,) the previews' sample times
    poses: FloatArray  # (c, k, 3) the previews
    commands: FloatArray  # (c, 2) the first commands (v, w)
    allowed: BoolArray  # (c,) keeping the braking guarantee, off still returns, in sight


def _evasive_motions(
    measured: Command,
    own: FloatArray,
    surroundings: Surroundings,
    config: SafetyLimits,
    safety: SafetyTunables,
    tunables: EvasionTunables,
    hold: float,
) -> _Motions:
    """The motions evasion may choose from, each with whether it is allowed (module doc)."""
    points, moving, now = surroundings.points, surroundings.moving, surroundings.now
    radius = config.robot_radius + safety.contact_margin
    accel, angular_accel = config.max_linear_accel, config.max_angular_accel
    low, high = surroundings.fov
    directions = np.tile(np.linspace(low, high, tunables.directions), 2)
    speeds = np.repeat(config.linear_speed * np.array([0.5, 1.0]), tunables.directions)
    preview = max(tunables.preview, hold)
    preview_times, previews, commands = steered_motions(
        measured.v, measured.w, directions, speeds, preview, config, safety.substep
    )
    stop_times, stops = stopping_motions(
        measured.v,
        measured.w,
        np.vstack((commands, own)),
        hold,
        accel,
        angular_accel,
        safety.substep,
    )
    allowed = no_closer(stops, stop_times, points, moving, now, radius, safety)
    allowed &= ~blocked_motions(
        previews, preview_times, points, MovingObstacles.none(now), now, radius, safety
    ) & in_sight(previews, surroundings.fov, config.robot_radius)
    return _Motions(directions, speeds, preview_times, previews, commands, allowed)


def _latest_contact(
    motions: _Motions,
    contact: FloatArray,
    threat: float,
    toward: float,
    previous: float | None,
    fov: tuple[float, float],
    tunables: EvasionTunables,
) -> int | None:
    """The motion whose contact comes latest, if it beats the verdict's `threat` by `gain`.

    Ties go to the direction nearest `toward`, then to the slower.
    """
    directions, speeds = motions.directions, motions.speeds
    if previous is not None:  # an evasion under way goes on unless another is clearly better
        low, high = fov
        spacing = (high - low) / max(tunables.directions - 1, 1)
        going_on = np.abs(np.remainder(directions - previous + math.pi, 2.0 * math.pi) - math.pi)
        going_on_allowed = (going_on <= 0.5 * spacing) & motions.allowed
        contact = np.where(going_on_allowed, contact + tunables.gain, contact)
    best = float(contact.max())
    if best < threat + tunables.gain:
        return None
    near = np.flatnonzero(contact >= best - 0.5 * tunables.gain)
    off = np.abs(np.remainder(directions[near] - toward + math.pi, 2.0 * math.pi) - math.pi)
    return int(near[np.lexsort((speeds[near], np.round(off, 1)))[0]])


__all__ = [
    "Evasion",
    "EvasionTunables",
    "contact_times",
    "evade",
    "every_track",
    "in_sight",
    "no_closer",
    "stands",
    "steered_motions",
]
