"""The last word: a command the base can obey whose way to rest touches nothing the robot saw.

Passive safety (inevitable collision states, Fraichard and Asama 2004). Before a command is
sent, the motion it starts is checked together with the stop that must be able to follow it. The
base reaches the command from its measured (v, w) at max_linear_accel and max_angular_accel and
holds it for one control period. Then it brakes to rest at the same limits, v and w ramping down
together (the arc it really drives while braking, not the commanded one).

That motion is swept by the robot's disc against the scan's returns (static) and against the
moving obstacles where they may be at each instant. Those are predicted ((V3)(V4) of
`pronav_core.navigation.moving`) and grown by half obstacle_accel times the time ahead squared
(a person who slows, stops or turns back). The tracks not yet classified moving are included
once they are faster than track_speed (the navigator's choice).

A command whose motion and stop are free is safe. The wanted command is tried first, then the
same curvature at lower speeds. When none is free the robot brakes at its limits, which
continues the stop that the previous step found free. Once (nearly) at rest it turns in place
toward the freest direction (a disc turning in place sweeps no new area). A motion never counts
as blocked by a return it moves away from, so a robot that already touches something may leave
it.

The guarantee is tested as a property, for any scan, speed and limits. While the robot moves,
every command keeps a stop at its own limits that reaches no return of the scan. So it never
enters a state from which a collision with a static obstacle it has seen is inevitable. With a
moving one it holds as long as the obstacle keeps within its prediction so grown (passive
motion safety: a contact then finds the robot at rest). A robot at rest may still be hit. The
command_latency of the base is the navigator's: it moves the pose forward along the current arc
before the command is chosen (`pronav_core.navigation.navigator`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pronav_core.compiled import kernel
from pronav_core.navigation.moving import MovingObstacles, timed_clearance
from pronav_core.navigation.tunables import tunable
from pronav_core.types import BoolArray, Command, FloatArray


@dataclass(frozen=True)
class SafetyTunables:
    """The safety layer's design constants (not ROS parameters; docs/controller.md)."""

    contact_margin: float = tunable(0.02, "m added to the robot radius for contact.")
    speed_shares: tuple[float, ...] = tunable(
        (1.0, 0.7, 0.45, 0.25, 0.1),
        "Shares of the wanted speed tried, at the same curvature, until one can stop in time.",
    )
    substep: float = tunable(0.04, "s between two samples of the swept motion and stop.")
    creep_speed: float = tunable(
        0.02, "m/s: at or below this speed a robot that cannot go on turns in place instead."
    )
    prediction_sigmas: float = tunable(
        1.0, "Standard deviations of a moving obstacle's predicted position added to its radius."
    )
    obstacle_accel: float = tunable(
        1.0,
        "m/s^2: a moving obstacle may change its velocity this fast (stop, turn back); its "
        "predicted disc grows by half this times the time ahead squared.",
    )
    track_speed: float = tunable(
        0.2,
        "m/s: a track not classified moving is still predicted when faster than this by "
        "track_sigmas of its speed's uncertainty.",
    )
    track_sigmas: float = tunable(1.0, "Standard deviations of that margin.")
    freest_directions: int = tunable(
        37, "Directions over the field of view among which a stopped robot looks for the freest."
    )
    min_period: float = tunable(
        0.05,
        "s: the shortest control period a command is assumed to be held (the first step has none).",
    )


class SafetyLimits(Protocol):
    """The configuration values the safety layer reads (NavigatorConfig has them)."""

    @property
    def robot_radius(self) -> float: ...

    @property
    def max_linear_accel(self) -> float: ...

    @property
    def max_angular_accel(self) -> float: ...

    @property
    def max_angular_speed(self) -> float: ...

    @property
    def linear_speed(self) -> float: ...


@dataclass(frozen=True)
class SafetyVerdict:
    """The command to send; limited: slower than wanted to keep a stop in time; stopped: no
    speed kept one, so the robot brakes (or, at rest, turns toward free space)."""

    command: Command
    limited: bool
    stopped: bool


OVERSPEED_BOUND = 2.0  # measured speeds beyond this many times the limits are a faulty twist


def plausible(measured: Command, config: SafetyLimits) -> Command:
    """The measured (v, w) within OVERSPEED_BOUND times the limits: a base may overshoot its
    limits a little, but an odometry twist far beyond them is a fault, and a stop from it
    would be swept over an unbounded time."""
    v_bound = OVERSPEED_BOUND * config.linear_speed
    w_bound = OVERSPEED_BOUND * config.max_angular_speed
    # plain floats: this runs in every odometry's answer, where np.clip's call costs more
    return Command(min(max(measured.v, -v_bound), v_bound), min(max(measured.w, -w_bound), w_bound))


@kernel("(float64, float64, float64, float64)")
def _reached(start: float, target: float, rate: float, elapsed: float) -> float:
    """A value moving from start toward target at `rate` per second, `elapsed` s later."""
    return start + min(max(target - start, -rate * elapsed), rate * elapsed)


@kernel("(float64, float64, float64)")
def _braked(held: float, rate: float, elapsed: float) -> float:
    """A value braked from `held` toward 0 at `rate` per second, `elapsed` s later."""
    return math.copysign(max(abs(held) - rate * elapsed, 0.0), held)


@kernel("(float64, float64, float64[:, :], float64, float64, float64, float64)")
def stopping_motions(
    v0: float,
    w0: float,
    commands: FloatArray,
    period: float,
    accel: float,
    angular_accel: float,
    substep: float,
) -> tuple[FloatArray, FloatArray]:
    """The motions (robot frame at their start) of each command (c, 2) of (v, w) held for
    `period`, reached from (v0, w0) at the limits, then brought to rest at the limits.

    Returns the sample times (k,) from 0 and the poses (c, k, 3) there: positions integrated
    exactly along each substep's arc at its middle's velocities (second order in the substep).
    Compiled: a loop over a few dozen samples.
    """
    count_commands = commands.shape[0]
    v_held = np.empty(count_commands)
    w_held = np.empty(count_commands)
    stop = 0.0
    for c in range(count_commands):
        v_held[c] = _reached(v0, commands[c, 0], accel, period)
        w_held[c] = _reached(w0, commands[c, 1], angular_accel, period)
        stop = max(stop, period + max(abs(v_held[c]) / accel, abs(w_held[c]) / angular_accel))
    count = max(2, math.ceil(stop / substep) + 1)
    times = np.empty(count)
    for k in range(count):
        times[k] = k * (stop / (count - 1))
    times[-1] = stop
    poses = np.zeros((count_commands, count, 3))
    for c in range(count_commands):
        x = y = heading = 0.0
        for k in range(count - 1):
            h = times[k + 1] - times[k]
            middle = 0.5 * (times[k] + times[k + 1])
            if middle <= period:
                v = _reached(v0, commands[c, 0], accel, middle)
                w = _reached(w0, commands[c, 1], angular_accel, middle)
            else:
                v = _braked(v_held[c], accel, middle - period)
                w = _braked(w_held[c], angular_accel, middle - period)
            turn = w * h
            half = 0.5 * turn
            chord = v * h * (math.sin(half) / half if half != 0.0 else 1.0)
            x += chord * math.cos(heading + half)
            y += chord * math.sin(heading + half)
            heading += turn
            poses[c, k + 1, 0] = x
            poses[c, k + 1, 1] = y
            poses[c, k + 1, 2] = heading
    return times, poses


@kernel("(float64[:, :, :], float64[:, :], float64)")
def _touching(positions: FloatArray, points: FloatArray, radius: float) -> BoolArray:
    """Which motions (c,) of positions (c, k, 2) bring the disc within `radius` of a point
    (p, 2) closer than it is at their start (compiled: only the points within reach count)."""
    count_motions, count_samples = positions.shape[0], positions.shape[1]
    reach = 0.0
    for c in range(count_motions):
        for k in range(count_samples):
            reach = max(reach, abs(positions[c, k, 0]), abs(positions[c, k, 1]))
    reach += radius
    touching = np.zeros(count_motions, dtype=np.bool_)
    for p in range(points.shape[0]):
        px, py = points[p, 0], points[p, 1]
        if max(abs(px), abs(py)) >= reach:
            continue
        for c in range(count_motions):
            if touching[c]:
                continue
            dx, dy = positions[c, 0, 0] - px, positions[c, 0, 1] - py
            limit = min(radius, math.sqrt(dx * dx + dy * dy) - 1e-6)
            for k in range(count_samples):
                dx, dy = positions[c, k, 0] - px, positions[c, k, 1] - py
                if math.sqrt(dx * dx + dy * dy) < limit:
                    touching[c] = True
                    break
    return touching


def blocked_motions(
    poses: FloatArray,
    times: FloatArray,
    points: FloatArray,
    moving: MovingObstacles,
    now: float,
    radius: float,
    tunables: SafetyTunables,
) -> BoolArray:
    """Which motions (c,) bring the disc within `radius` of a return or of a moving obstacle.

    A return (robot frame) counts where the disc comes closer than it is at the motion's
    start. A moving obstacle counts where it may be then: its predicted disc grown by its
    uncertainty and by what obstacle_accel lets it change in the time ahead.
    """
    positions = poses[..., :2]
    blocked = _touching(positions, np.asarray(points, dtype=np.float64), float(radius))
    if len(moving):
        moving_at = np.broadcast_to(now + times, positions.shape[:2])
        clearance = timed_clearance(positions, moving_at, moving, tunables.prediction_sigmas)
        ahead = np.maximum(now + times - moving.time, 0.0)
        manoeuvre = 0.5 * tunables.obstacle_accel * ahead * ahead
        blocked |= (clearance < radius + manoeuvre).any(axis=1)
    return blocked


def freest_direction(
    points: FloatArray, fov: tuple[float, float], range_max: float, radius: float, count: int
) -> float:
    """Robot-frame direction (rad) of the scan with the most room for the disc.

    Per direction, the distance along it at which the disc of `radius` would touch a point.
    """
    directions = np.linspace(fov[0], fov[1], count)
    if points.shape[0] == 0:
        return 0.0
    unit = np.stack((np.cos(directions), np.sin(directions)), axis=-1)
    along = unit @ points.T
    lateral = np.abs(unit[:, 0:1] * points[None, :, 1] - unit[:, 1:2] * points[None, :, 0])
    hits = (along > 0.0) & (lateral < radius)
    touch = np.where(hits, along - np.sqrt(np.maximum(radius**2 - lateral**2, 0.0)), range_max)
    room = touch.min(axis=1)
    return float(directions[int(np.argmax(room - 0.1 * np.abs(directions)))])


@dataclass(frozen=True)
class Surroundings:
    """What the safety layer checks a command against, in the robot frame at the pose the
    command is chosen for.

    points: the scan's returns (k, 2); fov: the directions (rad) of its first and last beam;
    range_max: its range. moving: the moving obstacles, predicted from their time; now: the
    time of that pose.
    """

    points: FloatArray
    fov: tuple[float, float]
    range_max: float
    moving: MovingObstacles
    now: float


def safe_command(
    wanted: Command,
    measured: Command,
    surroundings: Surroundings,
    config: SafetyLimits,
    period: float,
    tunables: SafetyTunables,
) -> SafetyVerdict:
    """The wanted command, or the fastest share of it whose motion and stop are free, or a
    stop at the limits (module doc).

    measured: the base's (v, w) now; period: the control period (s) the command is held.
    """
    points, moving, now = surroundings.points, surroundings.moving, surroundings.now
    fov, range_max = surroundings.fov, surroundings.range_max
    if wanted.v <= 0.0 and measured.v <= tunables.creep_speed:
        return SafetyVerdict(wanted, False, False)  # turning in place sweeps no new area
    radius = config.robot_radius + tunables.contact_margin
    accel, angular_accel = config.max_linear_accel, config.max_angular_accel
    shares = tunables.speed_shares if wanted.v > 0.0 else (1.0,)
    commands = np.array([(wanted.v * share, wanted.w * share) for share in shares])
    times, poses = stopping_motions(
        measured.v, measured.w, commands, period, accel, angular_accel, tunables.substep
    )
    blocked = blocked_motions(poses, times, points, moving, now, radius, tunables).tolist()
    if not all(blocked):
        first = blocked.index(False)
        command = Command(float(commands[first, 0]), float(commands[first, 1]))
        return SafetyVerdict(command, first > 0, False)
    if measured.v > tunables.creep_speed:  # brake along the stop the last command kept
        v = min(max(measured.v - accel * period, 0.0), config.linear_speed)
        w = math.copysign(
            min(max(abs(measured.w) - angular_accel * period, 0.0), config.max_angular_speed),
            measured.w,
        )
        return SafetyVerdict(Command(v, w), True, True)
    turn = freest_direction(points, fov, range_max, radius, tunables.freest_directions)
    w = math.copysign(
        max(min(2.0 * abs(turn), config.max_angular_speed), 0.3 * config.max_angular_speed), turn
    )
    return SafetyVerdict(Command(0.0, w), True, True)


__all__ = [
    "SafetyTunables",
    "SafetyVerdict",
    "Surroundings",
    "blocked_motions",
    "freest_direction",
    "safe_command",
    "stopping_motions",
]
