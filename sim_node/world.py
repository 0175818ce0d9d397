"""World files of the simulator: robots, goals, laser, limits and obstacles, validated.

One YAML schema serves the node and the command line (every key optional, defaults below)::

    robot: {name: robot, x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}  # or robots: [{name: r1, ...}]
    goal: {x: 10.0, y: 0.0}          # optional; with robots:, each robot has its own goal: key
                                     # yaw: 1.57 (optional, rad) = the heading to end with
    laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0,
            noise_std: 0.0, sweep_time: 0.0, dropouts: [],
            mount: {x: 0.0, y: 0.0, z: 0.0, roll: 0.0, pitch: 0.0, yaw: 0.0}}
    limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
    dynamics: {command_latency: 0.0, response_time: 0.0, odometry_noise: {v: 0.0, w: 0.0},
               odometry_drift: {v: 0.0, w: 0.0, yaw_per_metre: 0.0}}
    localization: {rate: 2.0, delay: 0.1}   # optional: the simulator publishes map -> odom
    timeout: 100.0                   # seconds of sim time for a run
    goal_tolerance: 0.25             # metres: success radius of a run
    goal_yaw_tolerance: 0.25         # rad: heading error of success, for goals with a yaw
    obstacles:                       # default: none
      - {type: circle, x: 5.0, y: 0.0, radius: 1.0}
      - {type: circle, x: 5.0, y: 3.0, radius: 0.3, velocity: [0.0, -1.0]}
      - {type: circle, radius: 0.3, keyframes: [[0, 2, 2], [4, 2, -2]], loop: true}
      - {type: polygon, points: [[4, -2], [7, -2], [7, 2], [4, 2]]}

A goal may move with the same keys as a circle: {x, y, velocity: [vx, vy]} or
{keyframes: [[t, x, y], ...], loop: false} (sim_node.motion). Obstacle keys have no defaults.
A world without `robot` and `robots` has one robot named "robot" at the origin. WorldFileError
names the file, the key and the value of what is refused: an unknown key, a wrong type, a value out
of range, a laser mount that tilts the scan plane. A robot whose disc overlaps an obstacle or
another robot at t = 0 is refused too.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pronav_core.baselines.common import RobotLimits
from pronav_core.types import FloatArray, Goal, Pose2D
from sim_node.geometry import PolygonSet, distance_to_circles
from sim_node.motion import Track

DEFAULT_ROBOT_NAME = "robot"
DEFAULT_GOAL_YAW_TOLERANCE = 0.25  # rad, Nav2's yaw_goal_tolerance: only goals with a yaw use it
FULL_CIRCLE = 2.0 * math.pi
FULL_CIRCLE_TOLERANCE = 1e-3  # rad: a fov this close to 2 pi (as 6.2832 is) is a full circle
ROBOT_NAME_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
LEVEL_TOLERANCE = 1e-3  # rad: a laser tilted less than this scans the plane (level or upside down)


class WorldFileError(ValueError):
    """A world file (or dictionary) that cannot be read or is invalid; the message says where."""


@dataclass(frozen=True)
class RobotSpec:
    """A disc robot: its name (also its ROS namespace), start pose, radius (m) and optional goal.

    goal is where the goal is at t = 0; goal_track, if given, moves it (goal_at).
    """

    name: str = DEFAULT_ROBOT_NAME
    pose: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    radius: float = 0.25
    goal: Goal | None = None
    goal_track: Track | None = None

    def goal_at(self, time: float) -> Goal | None:
        """The goal where it is at sim `time` (None without a goal)."""
        if self.goal_track is None or self.goal is None:
            return self.goal
        return Goal(*self.goal_track.at(time))


@dataclass(frozen=True)
class LaserMountSpec:
    """The laser's pose in the robot frame: position (m) and roll, pitch, yaw (rad, ROS order:
    R = Rz(yaw) Ry(pitch) Rx(roll)).

    The world file refuses a mount that tilts the scan plane: roll and pitch give a laser whose
    z axis points up (level) or down (upside down, its beams mirrored), within LEVEL_TOLERANCE.
    z is published but changes no range (obstacles are walls of any height).
    """

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    @property
    def up(self) -> float:
        """The z component of the laser's z axis in the robot frame: 1 level, -1 upside down."""
        return math.cos(self.pitch) * math.cos(self.roll)

    @property
    def upside_down(self) -> bool:
        """Whether the laser's z axis points down: beam angle a looks along heading - a."""
        return self.up < 0.0

    @property
    def heading(self) -> float:
        """Direction (rad, robot frame) of the laser's x axis, its beam at angle 0."""
        return math.atan2(
            math.sin(self.yaw) * math.cos(self.pitch), math.cos(self.yaw) * math.cos(self.pitch)
        )

    @property
    def planar(self) -> Pose2D:
        """Where the laser is and looks in the robot's plane: (x, y, heading)."""
        return Pose2D(self.x, self.y, self.heading)

    def quaternion(self) -> tuple[float, float, float, float]:
        """The rotation as a quaternion (x, y, z, w)."""
        half_roll, half_pitch, half_yaw = 0.5 * self.roll, 0.5 * self.pitch, 0.5 * self.yaw
        cr, sr = math.cos(half_roll), math.sin(half_roll)
        cp, sp = math.cos(half_pitch), math.sin(half_pitch)
        cy, sy = math.cos(half_yaw), math.sin(half_yaw)
        return (
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        )


@dataclass(frozen=True)
class LaserSpec:
    """A planar laser at `mount` on the robot, beams spread symmetrically about its heading.

    A full circle (fov = 2 pi) has beams spaced 2 pi / beams from -pi (no duplicate beam);
    a smaller field of view has beams spaced fov / (beams - 1), both edges included.
    Ranges outside [range_min, range_max] are reported as REP-117 says (-inf, +inf).
    sweep_time > 0 takes beam i at t_scan - sweep_time + i sweep_time / (beams - 1) (motion
    distortion); dropouts are sim-time intervals [start, end) in which no scan is published.
    """

    beams: int = 360
    fov: float = FULL_CIRCLE
    range_min: float = 0.05
    range_max: float = 10.0
    rate: float = 20.0
    noise_std: float = 0.0
    sweep_time: float = 0.0
    dropouts: tuple[tuple[float, float], ...] = ()
    mount: LaserMountSpec = LaserMountSpec()

    def publishes(self, time: float) -> bool:
        """Whether the laser publishes a scan at sim `time` (not within a dropout [start, end))."""
        return not any(start <= time < end for start, end in self.dropouts)

    @property
    def angle_min(self) -> float:
        """Angle of the first beam in the laser frame (rad)."""
        return -math.pi if self.full_circle else -0.5 * self.fov

    @property
    def angle_increment(self) -> float:
        """Angle between neighbouring beams (rad)."""
        if self.full_circle:
            return FULL_CIRCLE / self.beams
        return self.fov / max(self.beams - 1, 1)

    @property
    def full_circle(self) -> bool:
        """Whether the fan covers the whole circle (fov within FULL_CIRCLE_TOLERANCE of 2 pi)."""
        return self.fov >= FULL_CIRCLE - FULL_CIRCLE_TOLERANCE

    @property
    def angles(self) -> FloatArray:
        """Beam angles in the laser frame (rad), shape (beams,)."""
        return self.angle_min + self.angle_increment * np.arange(self.beams, dtype=np.float64)


@dataclass(frozen=True)
class Limits:
    """Unicycle limits: |v| <= v_max, |w| <= w_max, |dv/dt| <= a_max, |dw/dt| <= alpha_max."""

    v_max: float = 1.0
    w_max: float = 2.0
    a_max: float = 2.0
    alpha_max: float = 4.0


@dataclass(frozen=True)
class Dynamics:
    """How the robot's base answers (all 0: at once and exactly, the ideal unicycle).

    - command_latency (s): a command takes effect this long after it was sent.
    - response_time (s): time constant of the first-order lag of v and w toward the command,
      on top of the acceleration limits.
    - odometry_noise_v (m/s), odometry_noise_w (rad/s): standard deviations of the Gaussian
      noise on the reported twist, whose integral is the odometry pose.
    - odometry_drift_v, odometry_drift_w: relative errors of the reported speeds (v reported as
      (1 + odometry_drift_v) v).
    - odometry_drift_yaw: rad of heading the odometry gains per metre driven (a wheel radius off
      on one side).
    Noise adds to the drifting twist.
    """

    command_latency: float = 0.0
    response_time: float = 0.0
    odometry_noise_v: float = 0.0
    odometry_noise_w: float = 0.0
    odometry_drift_v: float = 0.0
    odometry_drift_w: float = 0.0
    odometry_drift_yaw: float = 0.0

    @property
    def noisy_odometry(self) -> bool:
        """Whether the odometry has noise (a random stream of its own)."""
        return self.odometry_noise_v > 0.0 or self.odometry_noise_w > 0.0

    @property
    def exact_odometry(self) -> bool:
        """Whether the odometry reports the truth (no noise, no drift)."""
        drift = (self.odometry_drift_v, self.odometry_drift_w, self.odometry_drift_yaw)
        return not self.noisy_odometry and not any(drift)


@dataclass(frozen=True)
class LocalizationSpec:
    """A localization such as AMCL: it publishes map -> odom, the correction that puts the
    drifting odometry on the truth, sampled every 1 / rate s of sim time and published `delay` s
    after the instant it describes (stamped with that instant)."""

    rate: float = 2.0
    delay: float = 0.1


@dataclass(frozen=True)
class MovingCircle:
    """A circle obstacle of `radius` (m) moving along `track` (sim_node.motion)."""

    radius: float
    track: Track


@dataclass(frozen=True, eq=False)
class World:
    """A simulated world: robots, laser, limits, dynamics, run settings and obstacles.

    circles: (n, 3) array of x, y, radius of the static circles; moving_circles: the circles that
    move; polygons: sequence of (k, 2) vertex arrays (k >= 3, any orientation, simple polygons).
    source names where the world came from, for messages.
    """

    robots: tuple[RobotSpec, ...] = (RobotSpec(),)
    laser: LaserSpec = LaserSpec()
    limits: Limits = Limits()
    timeout: float = 100.0
    goal_tolerance: float = 0.25
    circles: FloatArray = field(default_factory=lambda: np.empty((0, 3)))
    polygons: Sequence[FloatArray] = ()
    source: str = "<world>"
    moving_circles: tuple[MovingCircle, ...] = ()
    dynamics: Dynamics = Dynamics()
    goal_yaw_tolerance: float = DEFAULT_GOAL_YAW_TOLERANCE
    """rad: a goal with a yaw is reached with the heading within this of it."""
    localization: LocalizationSpec | None = None

    def robot(self, name: str | None = None) -> RobotSpec:
        """The robot called `name`; the first robot when name is None."""
        if name is None:
            return self.robots[0]
        for spec in self.robots:
            if spec.name == name:
                return spec
        raise KeyError(f"{self.source}: no robot named {name!r}")

    def robot_limits(self, spec: RobotSpec | None = None) -> RobotLimits:
        """What a controller of robot `spec` (default the first) is built with. The world's
        limits, the robot's radius and the goal tolerance. goal_yaw_tolerance if its goal has a
        yaw, else pi (position only). The base's delay: its latency plus its lag's time
        constant, what an owner measures from a command to the answer."""
        limits, dynamics = self.limits, self.dynamics
        spec = spec or self.robot()
        headed = spec.goal is not None and spec.goal.yaw is not None
        return RobotLimits(
            v_max=limits.v_max,
            w_max=limits.w_max,
            a_max=limits.a_max,
            alpha_max=limits.alpha_max,
            radius=spec.radius,
            goal_tolerance=self.goal_tolerance,
            latency=dynamics.command_latency + dynamics.response_time,
            goal_yaw_tolerance=self.goal_yaw_tolerance if headed else math.pi,
        )


def load_world(path: str | Path) -> World:
    """Read and validate the world file at `path`."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise WorldFileError(f"{source}: cannot read the world file: {error.strerror}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise WorldFileError(f"{source}: not valid YAML: {error}") from None
    if data is None:
        data = {}
    return world_from_dict(data, source)


def world_from_dict(data: object, source: str = "<world>") -> World:
    """Validate a world given as the mapping a YAML file holds; `source` names it in errors."""
    reader = _Reader(source)
    top = reader.mapping(data, "")
    reader.no_unknown_keys(
        top,
        "",
        {
            "robot",
            "robots",
            "goal",
            "laser",
            "limits",
            "dynamics",
            "timeout",
            "goal_tolerance",
            "goal_yaw_tolerance",
            "obstacles",
            "localization",
        },
    )
    laser = _laser(reader, top.get("laser", {}))
    limits = _limits(reader, top.get("limits", {}))
    dynamics = _dynamics(reader, top.get("dynamics", {}))
    timeout = reader.number(top, "", "timeout", 100.0, positive=True)
    goal_tolerance = reader.number(top, "", "goal_tolerance", 0.25, positive=True)
    goal_yaw_tolerance = reader.number(
        top, "", "goal_yaw_tolerance", DEFAULT_GOAL_YAW_TOLERANCE, positive=True
    )
    if goal_yaw_tolerance > math.pi:
        raise reader.fail("goal_yaw_tolerance", f"= {goal_yaw_tolerance} must be <= pi")
    robots = _robots(reader, top)
    circles, moving, polygons = _obstacles(reader, top.get("obstacles", []))
    localization = _localization(reader, top["localization"]) if "localization" in top else None
    world = World(
        robots=robots,
        laser=laser,
        limits=limits,
        timeout=timeout,
        goal_tolerance=goal_tolerance,
        circles=circles,
        polygons=tuple(polygons),
        source=source,
        moving_circles=tuple(moving),
        dynamics=dynamics,
        goal_yaw_tolerance=goal_yaw_tolerance,
        localization=localization,
    )
    _check_start_poses(reader, world, "robots" if "robots" in top else "robot")
    return world


class _Reader:
    """Typed access to nested YAML values, every error naming the file and the key path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, message: str) -> WorldFileError:
        where = f"{self.source}: {key}" if key else f"{self.source}:"
        return WorldFileError(f"{where} {message}")

    def mapping(self, value: object, key: str) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(key, f"= {value!r} must be a mapping")
        return value

    def no_unknown_keys(self, data: Mapping[str, Any], key: str, allowed: set[str]) -> None:
        for name in data:
            if name not in allowed:
                raise self.fail(
                    _join(key, str(name)),
                    f"is not a known key (known: {', '.join(sorted(allowed))})",
                )

    def number(
        self,
        data: Mapping[str, Any],
        key: str,
        name: str,
        default: float | None,
        *,
        positive: bool = False,
        non_negative: bool = False,
    ) -> float:
        path = _join(key, name)
        if name not in data:
            if default is None:
                raise self.fail(key or name, f"misses the key {name!r}")
            return default
        value = data[name]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(path, f"= {value!r} must be a number")
        number = float(value)
        if not math.isfinite(number):
            raise self.fail(path, f"= {number} must be finite")
        if positive and number <= 0.0:
            raise self.fail(path, f"= {number} must be > 0")
        if non_negative and number < 0.0:
            raise self.fail(path, f"= {number} must be >= 0")
        return number

    def integer(self, data: Mapping[str, Any], key: str, name: str, default: int) -> int:
        value = data.get(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(_join(key, name), f"= {value!r} must be an integer")
        if value < 1:
            raise self.fail(_join(key, name), f"= {value} must be >= 1")
        return value

    def sequence(self, value: object, key: str) -> Sequence[Any]:
        if isinstance(value, str | bytes) or not isinstance(value, Sequence):
            raise self.fail(key, f"= {value!r} must be a list")
        return value

    def boolean(self, data: Mapping[str, Any], key: str, name: str, default: bool) -> bool:
        value = data.get(name, default)
        if not isinstance(value, bool):
            raise self.fail(_join(key, name), f"= {value!r} must be true or false")
        return value

    def numbers(self, value: object, key: str, names: tuple[str, ...]) -> tuple[float, ...]:
        """A list of len(names) finite numbers, e.g. [x, y]; errors name key.names[i]."""
        items = self.sequence(value, key)
        if len(items) != len(names):
            raise self.fail(key, f"= {value!r} must be a list [{', '.join(names)}]")
        entries = dict(zip(names, items, strict=True))
        return tuple(self.number(entries, key, name, None) for name in names)

    def track(self, data: Mapping[str, Any], key: str) -> Track:
        """The motion of a circle or goal: keyframes (+ loop), or x, y (+ velocity)."""
        if "keyframes" in data:
            for name in ("x", "y", "velocity"):
                if name in data:
                    raise self.fail(_join(key, name), "cannot be given with keyframes")
            keyframes_key = _join(key, "keyframes")
            entries = self.sequence(data["keyframes"], keyframes_key)
            if len(entries) < 2:
                raise self.fail(keyframes_key, f"= {entries!r} must have at least 2 keyframes")
            frames = [
                self.numbers(entry, f"{keyframes_key}[{index}]", ("t", "x", "y"))
                for index, entry in enumerate(entries)
            ]
            for index, (time, _, _) in enumerate(frames):
                frame_key = f"{keyframes_key}[{index}].t"
                if index == 0 and time < 0.0:
                    raise self.fail(frame_key, f"= {time} must be >= 0")
                if index > 0 and time <= frames[index - 1][0]:
                    raise self.fail(
                        frame_key,
                        f"= {time} must be > the time before it, {frames[index - 1][0]} "
                        "(keyframe times increase strictly)",
                    )
            loop = self.boolean(data, key, "loop", False)
            array = np.array(frames, dtype=np.float64)
            return Track(array[:, 0], array[:, 1:], "loop" if loop else "hold")
        if "loop" in data:
            raise self.fail(_join(key, "loop"), "needs keyframes")
        x, y = self.number(data, key, "x", None), self.number(data, key, "y", None)
        vx, vy = self.numbers(data["velocity"], _join(key, "velocity"), ("vx", "vy"))
        return Track.constant_velocity(x, y, vx, vy)


def _join(key: str, name: str) -> str:
    return f"{key}.{name}" if key else name


def _laser(reader: _Reader, value: object) -> LaserSpec:
    data = reader.mapping(value, "laser")
    defaults = LaserSpec()
    reader.no_unknown_keys(
        data,
        "laser",
        {
            "beams",
            "fov",
            "range_min",
            "range_max",
            "rate",
            "noise_std",
            "sweep_time",
            "dropouts",
            "mount",
        },
    )
    laser = LaserSpec(
        beams=reader.integer(data, "laser", "beams", defaults.beams),
        fov=reader.number(data, "laser", "fov", defaults.fov, positive=True),
        range_min=reader.number(data, "laser", "range_min", defaults.range_min, non_negative=True),
        range_max=reader.number(data, "laser", "range_max", defaults.range_max, positive=True),
        rate=reader.number(data, "laser", "rate", defaults.rate, positive=True),
        noise_std=reader.number(data, "laser", "noise_std", defaults.noise_std, non_negative=True),
        sweep_time=reader.number(
            data, "laser", "sweep_time", defaults.sweep_time, non_negative=True
        ),
        dropouts=_dropouts(reader, data.get("dropouts", [])),
        mount=_mount(reader, data.get("mount", {})),
    )
    if laser.fov > FULL_CIRCLE + FULL_CIRCLE_TOLERANCE:
        raise reader.fail("laser.fov", f"= {laser.fov} must be <= 2 pi")
    if laser.range_max <= laser.range_min:
        raise reader.fail(
            "laser.range_max", f"= {laser.range_max} must be > range_min = {laser.range_min}"
        )
    return laser


def _mount(reader: _Reader, value: object) -> LaserMountSpec:
    key = "laser.mount"
    data = reader.mapping(value, key)
    names = ("x", "y", "z", "roll", "pitch", "yaw")
    reader.no_unknown_keys(data, key, set(names))
    mount = LaserMountSpec(*(reader.number(data, key, name, 0.0) for name in names))
    tilt = math.acos(min(abs(mount.up), 1.0))
    if tilt > LEVEL_TOLERANCE:
        raise reader.fail(
            key,
            f"roll = {mount.roll}, pitch = {mount.pitch} tilt the scan plane by {tilt:.3f} rad: "
            f"the simulator casts level scans only (roll and pitch 0 or pi, within "
            f"{LEVEL_TOLERANCE} rad)",
        )
    return mount


def _localization(reader: _Reader, value: object) -> LocalizationSpec:
    key = "localization"
    data = reader.mapping(value, key)
    reader.no_unknown_keys(data, key, {"rate", "delay"})
    defaults = LocalizationSpec()
    return LocalizationSpec(
        rate=reader.number(data, key, "rate", defaults.rate, positive=True),
        delay=reader.number(data, key, "delay", defaults.delay, non_negative=True),
    )


def _limits(reader: _Reader, value: object) -> Limits:
    data = reader.mapping(value, "limits")
    defaults = Limits()
    reader.no_unknown_keys(data, "limits", {"v_max", "w_max", "a_max", "alpha_max"})
    return Limits(
        v_max=reader.number(data, "limits", "v_max", defaults.v_max, positive=True),
        w_max=reader.number(data, "limits", "w_max", defaults.w_max, positive=True),
        a_max=reader.number(data, "limits", "a_max", defaults.a_max, positive=True),
        alpha_max=reader.number(data, "limits", "alpha_max", defaults.alpha_max, positive=True),
    )


def _dropouts(reader: _Reader, value: object) -> tuple[tuple[float, float], ...]:
    key = "laser.dropouts"
    intervals = []
    for index, entry in enumerate(reader.sequence(value, key)):
        entry_key = f"{key}[{index}]"
        start, end = reader.numbers(entry, entry_key, ("t_start", "t_end"))
        if end <= start:
            raise reader.fail(f"{entry_key}.t_end", f"= {end} must be > t_start = {start}")
        intervals.append((start, end))
    return tuple(intervals)


def _dynamics(reader: _Reader, value: object) -> Dynamics:
    data = reader.mapping(value, "dynamics")
    reader.no_unknown_keys(
        data,
        "dynamics",
        {"command_latency", "response_time", "odometry_noise", "odometry_drift"},
    )
    noise = reader.mapping(data.get("odometry_noise", {}), "dynamics.odometry_noise")
    reader.no_unknown_keys(noise, "dynamics.odometry_noise", {"v", "w"})
    drift_key = "dynamics.odometry_drift"
    drift = reader.mapping(data.get("odometry_drift", {}), drift_key)
    reader.no_unknown_keys(drift, drift_key, {"v", "w", "yaw_per_metre"})
    scales = {name: reader.number(drift, drift_key, name, 0.0) for name in ("v", "w")}
    for name, scale in scales.items():
        if not -1.0 < scale < 1.0:
            raise reader.fail(f"{drift_key}.{name}", f"= {scale} must be > -1 and < 1")
    return Dynamics(
        command_latency=reader.number(data, "dynamics", "command_latency", 0.0, non_negative=True),
        response_time=reader.number(data, "dynamics", "response_time", 0.0, non_negative=True),
        odometry_noise_v=reader.number(
            noise, "dynamics.odometry_noise", "v", 0.0, non_negative=True
        ),
        odometry_noise_w=reader.number(
            noise, "dynamics.odometry_noise", "w", 0.0, non_negative=True
        ),
        odometry_drift_v=scales["v"],
        odometry_drift_w=scales["w"],
        odometry_drift_yaw=reader.number(drift, drift_key, "yaw_per_metre", 0.0),
    )


def _goal(reader: _Reader, value: object, key: str) -> tuple[Goal, Track | None]:
    """A goal and, if it moves, its track (same keys as a moving circle)."""
    data = reader.mapping(value, key)
    reader.no_unknown_keys(data, key, {"x", "y", "yaw", "velocity", "keyframes", "loop"})
    if "keyframes" not in data and "velocity" not in data and "loop" not in data:
        yaw = reader.number(data, key, "yaw", None) if "yaw" in data else None
        x, y = reader.number(data, key, "x", None), reader.number(data, key, "y", None)
        return Goal(x, y, yaw), None
    if "yaw" in data:
        raise reader.fail(_join(key, "yaw"), "is for a fixed goal: a moving goal has no heading")
    track = reader.track(data, key)
    return Goal(*track.at(0.0)), track


def _robot(
    reader: _Reader, value: object, key: str, default_name: str, goal_allowed: bool
) -> RobotSpec:
    data = reader.mapping(value, key)
    allowed = {"name", "x", "y", "yaw", "radius"} | ({"goal"} if goal_allowed else set())
    reader.no_unknown_keys(data, key, allowed)
    name = data.get("name", default_name)
    if not isinstance(name, str) or not ROBOT_NAME_PATTERN.fullmatch(name):
        raise reader.fail(
            _join(key, "name"),
            f"= {name!r} must be a name of letters, digits and _ "
            "starting with a letter (it becomes a ROS namespace)",
        )
    pose = Pose2D(
        reader.number(data, key, "x", 0.0),
        reader.number(data, key, "y", 0.0),
        reader.number(data, key, "yaw", 0.0),
    )
    radius = reader.number(data, key, "radius", RobotSpec().radius, positive=True)
    goal, track = (
        _goal(reader, data["goal"], _join(key, "goal")) if "goal" in data else (None, None)
    )
    return RobotSpec(name=name, pose=pose, radius=radius, goal=goal, goal_track=track)


def _robots(reader: _Reader, top: Mapping[str, Any]) -> tuple[RobotSpec, ...]:
    if "robot" in top and "robots" in top:
        raise reader.fail("robots", "cannot be given together with robot")
    if "robots" in top:
        if "goal" in top:
            raise reader.fail("goal", "cannot be given with robots: give each robot a goal key")
        entries = reader.sequence(top["robots"], "robots")
        if not entries:
            raise reader.fail("robots", "= [] must list at least one robot")
        robots = tuple(
            _robot(reader, entry, f"robots[{index}]", f"r{index + 1}", goal_allowed=True)
            for index, entry in enumerate(entries)
        )
        names = [robot.name for robot in robots]
        for index, name in enumerate(names):
            if name in names[:index]:
                raise reader.fail(f"robots[{index}].name", f"= {name!r} is used twice")
        return robots
    robot = _robot(reader, top.get("robot", {}), "robot", DEFAULT_ROBOT_NAME, goal_allowed=False)
    if "goal" in top:
        goal, track = _goal(reader, top["goal"], "goal")
        robot = RobotSpec(robot.name, robot.pose, robot.radius, goal, track)
    return (robot,)


def _obstacles(
    reader: _Reader, value: object
) -> tuple[FloatArray, list[MovingCircle], list[FloatArray]]:
    circles: list[tuple[float, float, float]] = []
    moving: list[MovingCircle] = []
    polygons: list[FloatArray] = []
    for index, entry in enumerate(reader.sequence(value, "obstacles")):
        key = f"obstacles[{index}]"
        data = reader.mapping(entry, key)
        kind = data.get("type")
        if kind == "circle":
            reader.no_unknown_keys(
                data, key, {"type", "x", "y", "radius", "velocity", "keyframes", "loop"}
            )
            if "keyframes" in data or "velocity" in data or "loop" in data:
                track = reader.track(data, key)
                radius = reader.number(data, key, "radius", None, positive=True)
                moving.append(MovingCircle(radius, track))
                continue
            circles.append(
                (
                    reader.number(data, key, "x", None),
                    reader.number(data, key, "y", None),
                    reader.number(data, key, "radius", None, positive=True),
                )
            )
        elif kind == "polygon":
            reader.no_unknown_keys(data, key, {"type", "points"})
            polygons.append(_polygon(reader, data, key))
        else:
            raise reader.fail(_join(key, "type"), f"= {kind!r} must be 'circle' or 'polygon'")
    circle_array = np.array(circles, dtype=np.float64).reshape(-1, 3)
    return circle_array, moving, polygons


def _polygon(reader: _Reader, data: Mapping[str, Any], key: str) -> FloatArray:
    if "points" not in data:
        raise reader.fail(key, "misses the key 'points'")
    points_key = _join(key, "points")
    points = reader.sequence(data["points"], points_key)
    vertices: list[tuple[float, float]] = []
    for index, point in enumerate(points):
        point_key = f"{points_key}[{index}]"
        pair = reader.sequence(point, point_key)
        if len(pair) != 2:
            raise reader.fail(point_key, f"= {point!r} must be a pair [x, y]")
        coordinates = {"x": pair[0], "y": pair[1]}
        vertices.append(
            (
                reader.number(coordinates, point_key, "x", None),
                reader.number(coordinates, point_key, "y", None),
            )
        )
    if len(vertices) < 3:
        raise reader.fail(points_key, f"= {points!r} must have at least 3 points")
    array = np.array(vertices, dtype=np.float64)
    x, y = array[:, 0], array[:, 1]
    area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    if abs(area) < 1e-12:
        raise reader.fail(points_key, f"= {points!r} encloses no area")
    return array


def circles_at(world: World, time: float) -> FloatArray:
    """Every circle obstacle (x, y, radius) at sim `time`: the static ones, then the moving."""
    if not world.moving_circles:
        return world.circles
    moving = np.array([(*circle.track.at(time), circle.radius) for circle in world.moving_circles])
    return np.concatenate((world.circles, moving))


def _check_start_poses(reader: _Reader, world: World, key: str) -> None:
    """Refuse a robot whose disc overlaps an obstacle or another robot at the start."""
    polygon_set = PolygonSet(world.polygons)
    circles = circles_at(world, 0.0)
    for index, robot in enumerate(world.robots):
        robot_key = f"robots[{index}]" if key == "robots" else "robot"
        centre = np.array([robot.pose.x, robot.pose.y])
        where = f"= ({robot.pose.x}, {robot.pose.y}) radius {robot.radius}"
        if circles.size:
            gaps = distance_to_circles(centre, circles) - robot.radius
            hit = int(np.argmin(gaps))
            if gaps[hit] < 0.0:
                cx, cy, cr = circles[hit]
                kind = "circle" if hit < world.circles.shape[0] else "moving circle (at t = 0)"
                raise reader.fail(
                    robot_key, f"{where} overlaps obstacle {kind} at ({cx}, {cy}) radius {cr}"
                )
        if polygon_set.edge_count and polygon_set.signed_distance(centre) < robot.radius:
            points = world.polygons[polygon_set.nearest_polygon(centre)].tolist()
            raise reader.fail(robot_key, f"{where} overlaps obstacle polygon {points}")
        for other in world.robots[:index]:
            gap = math.hypot(robot.pose.x - other.pose.x, robot.pose.y - other.pose.y)
            if gap < robot.radius + other.radius:
                raise reader.fail(robot_key, f"{where} overlaps robot {other.name!r}")
