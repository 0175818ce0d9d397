"""The simulator engine: disc unicycles moved exactly, collisions found, laser scans cast.

Each step applies every robot's command within the limits: |v| <= v_max, |w| <= w_max, and the
velocity moves toward the command by at most a_max dt and alpha_max dt; the resulting (v, w) is
held over the step and integrated exactly along its arc (unicycle (1)). The swept disc is checked
in closed form (sweep.py) against circles, polygon edges and vertices and the other robots; at the
first contact the robot stops there and a CollisionEvent is reported (once per contact: pushing on
into an obstacle already touched is blocked without a new event; moving away is free).
Robots move one after the other in world order, each against the others' current positions.
A robot missing from the commands of a step is commanded to stop.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from pronav_core.angles import wrap_to_pi
from pronav_core.types import STOP, Command, FloatArray, Pose2D, Scan, Velocity
from sim_node.geometry import (
    PolygonSet,
    distance_to_circles,
    distance_to_segments,
    nearest_points_on_segments,
)
from sim_node.raycast import cast_circles, cast_segments
from sim_node.sweep import CONTACT_TOLERANCE, Motion, edge_contact_times, point_contact_times
from sim_node.world import DEFAULT_ROBOT_NAME, RobotSpec, World

MAX_TURN_PER_SWEEP = math.pi / 2.0  # a step turning more than this is swept in parts
_EMPTY: FloatArray = np.empty(0)


@dataclass(frozen=True)
class CollisionEvent:
    """A robot's disc touched an obstacle at sim `time`; (x, y) is the robot centre then."""

    time: float
    x: float
    y: float
    obstacle: str
    robot: str = DEFAULT_ROBOT_NAME


@dataclass
class _RobotState:
    spec: RobotSpec
    x: float
    y: float
    yaw: float
    v: float = 0.0
    w: float = 0.0
    distance: float = 0.0
    collisions: int = 0
    reported: set[str] = field(default_factory=set)  # touched obstacles already reported

    @classmethod
    def start(cls, spec: RobotSpec) -> _RobotState:
        return cls(spec, spec.pose.x, spec.pose.y, spec.pose.yaw)


@dataclass(frozen=True)
class _Surroundings:
    """Obstacles around one robot: circles (the world's, then the other robots' discs) and
    distances from the robot centre to each circle's boundary and to each polygon edge;
    nearest is the smallest of them (inf if there is nothing)."""

    circles: FloatArray
    other_robots: list[str]
    circle_distances: FloatArray
    edge_distances: FloatArray
    nearest: float = field(init=False)

    def __post_init__(self) -> None:
        nearest = math.inf
        if self.circle_distances.size:
            nearest = float(self.circle_distances.min())
        if self.edge_distances.size:
            nearest = min(nearest, float(self.edge_distances.min()))
        object.__setattr__(self, "nearest", nearest)


def _wrap(angle: float) -> float:
    return float(wrap_to_pi(angle))


def _clamp(value: float, low: float, high: float) -> float:
    return min(max(value, low), high)


class Engine:
    """A world in motion. Seeded: the same seed and commands give the same run, noise included."""

    def __init__(self, world: World, seed: int = 0) -> None:
        self.world = world
        self._polygons = PolygonSet(world.polygons)
        self._angle_min = world.laser.angle_min
        self._angle_increment = world.laser.angle_increment
        self._seed = seed
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Back to the world's start poses at time 0, at rest; reseed the laser noise."""
        if seed is not None:
            self._seed = seed
        self._rng = np.random.default_rng(self._seed)
        self._robots = {spec.name: _RobotState.start(spec) for spec in self.world.robots}
        self._time = 0.0
        self._generation = 0
        self._cache: dict[str, tuple[int, _Surroundings]] = {}

    @property
    def time(self) -> float:
        """Sim time (s) since the last reset."""
        return self._time

    @property
    def robot_names(self) -> tuple[str, ...]:
        return tuple(self._robots)

    def _state(self, name: str) -> _RobotState:
        try:
            return self._robots[name]
        except KeyError:
            raise KeyError(f"{self.world.source}: no robot named {name!r}") from None

    def pose(self, name: str = DEFAULT_ROBOT_NAME) -> Pose2D:
        state = self._state(name)
        return Pose2D(state.x, state.y, state.yaw)

    def velocity(self, name: str = DEFAULT_ROBOT_NAME) -> Velocity:
        state = self._state(name)
        return Velocity(state.v, state.w)

    def distance_travelled(self, name: str = DEFAULT_ROBOT_NAME) -> float:
        """Length (m) of the path the robot's centre has driven since the last reset."""
        return self._state(name).distance

    def collision_count(self, name: str = DEFAULT_ROBOT_NAME) -> int:
        """Collisions reported for the robot since the last reset."""
        return self._state(name).collisions

    def set_pose(self, name: str, pose: Pose2D) -> None:
        """Put the robot at `pose`, at rest (as an initial pose estimate does in RViz).

        Raises ValueError, leaving the robot where it was, if its disc would overlap an
        obstacle or another robot there (touching is allowed).
        """
        state = self._state(name)
        centre = np.array([pose.x, pose.y])
        around = self._surroundings_at(name, centre)
        nearest = min(
            around.nearest,
            math.inf if not self._polygons.edge_count else self._polygons.signed_distance(centre),
        )
        if nearest < state.spec.radius - CONTACT_TOLERANCE:
            raise ValueError(
                f"pose ({pose.x}, {pose.y}) puts robot {name!r} of radius "
                f"{state.spec.radius} into an obstacle (clearance "
                f"{nearest - state.spec.radius:.3f} m)"
            )
        state.x, state.y, state.yaw, state.v, state.w = pose.x, pose.y, _wrap(pose.yaw), 0.0, 0.0
        state.reported.clear()
        self._moved()

    def _moved(self) -> None:
        self._generation += 1

    def _surroundings_at(self, name: str, centre: FloatArray) -> _Surroundings:
        """Distances from `centre` to the obstacles robot `name` can meet (other robots too)."""
        others = [state for other, state in self._robots.items() if other != name]
        circles = self.world.circles
        if others:
            discs = np.array([[s.x, s.y, s.spec.radius] for s in others])
            circles = np.concatenate((circles, discs))
        edges = self._polygons
        return _Surroundings(
            circles=circles,
            other_robots=[s.spec.name for s in others],
            circle_distances=distance_to_circles(centre, circles) if circles.size else _EMPTY,
            edge_distances=(
                distance_to_segments(centre, edges.starts, edges.ends)
                if edges.edge_count
                else _EMPTY
            ),
        )

    def _surroundings(self, name: str) -> _Surroundings:
        """_surroundings_at the robot's current position, cached until anything moves."""
        cached = self._cache.get(name)
        if cached is not None and cached[0] == self._generation:
            return cached[1]
        state = self._state(name)
        around = self._surroundings_at(name, np.array([state.x, state.y]))
        self._cache[name] = (self._generation, around)
        return around

    def step(self, commands: Mapping[str, Command], dt: float) -> list[CollisionEvent]:
        """Advance every robot and the clock by dt seconds; return the collisions that began.

        A non-finite command or a command for an unknown robot raises (ValueError, KeyError).
        """
        if not dt > 0.0:
            raise ValueError(f"step dt = {dt} must be > 0")
        unknown = set(commands) - set(self._robots)
        if unknown:
            raise KeyError(f"{self.world.source}: commands for unknown robots {sorted(unknown)}")
        for name, command in commands.items():
            if not (math.isfinite(command.v) and math.isfinite(command.w)):
                raise ValueError(f"command for robot {name!r} is not finite: {command}")
        events = []
        for name, state in self._robots.items():
            self._apply_limits(state, commands.get(name, STOP), dt)
            event = self._move(state, dt)
            if event is not None:
                events.append(event)
        self._time += dt
        return events

    def _apply_limits(self, state: _RobotState, command: Command, dt: float) -> None:
        limits = self.world.limits
        v_target = _clamp(command.v, -limits.v_max, limits.v_max)
        w_target = _clamp(command.w, -limits.w_max, limits.w_max)
        state.v += _clamp(v_target - state.v, -limits.a_max * dt, limits.a_max * dt)
        state.w += _clamp(w_target - state.w, -limits.alpha_max * dt, limits.alpha_max * dt)

    def _move(self, state: _RobotState, dt: float) -> CollisionEvent | None:
        parts = max(1, math.ceil(abs(state.w) * dt / MAX_TURN_PER_SWEEP))
        part = dt / parts
        for index in range(parts):
            motion = Motion(state.x, state.y, state.yaw, state.v, state.w, part, state.spec.radius)
            contact_time, obstacle, touching = self._first_contact(state.spec.name, motion)
            state.reported &= touching
            state.x, state.y, yaw = motion.at(min(contact_time, part))
            state.yaw = _wrap(yaw)
            state.distance += abs(state.v) * min(contact_time, part)
            self._moved()
            if obstacle is not None:
                state.v = state.w = 0.0
                if obstacle in state.reported:
                    return None
                state.reported.add(obstacle)
                state.collisions += 1
                return CollisionEvent(
                    self._time + index * part + contact_time,
                    state.x,
                    state.y,
                    obstacle,
                    state.spec.name,
                )
        return None

    def _first_contact(self, name: str, motion: Motion) -> tuple[float, str | None, set[str]]:
        """(time, obstacle) of the first contact of the sweep, (inf, None) if none, and the
        obstacles touched at its start.

        A touched obstacle blocks the motion at once if the motion approaches it; otherwise it
        is left out of the sweep (the disc leaves it or slides along it).
        """
        touched: set[str] = set()
        if motion.v == 0.0:
            return math.inf, None, touched
        around = self._surroundings(name)
        reach_limit = abs(motion.v) * motion.duration + CONTACT_TOLERANCE
        if around.nearest - motion.radius > reach_limit:
            return math.inf, None, touched  # nothing within reach of this step
        centre = np.array([motion.x, motion.y])
        heading = np.array([math.cos(motion.yaw), math.sin(motion.yaw)]) * motion.v
        circles, other_names = around.circles, around.other_robots
        best_time, best_obstacle = math.inf, None
        if circles.shape[0]:
            gaps = around.circle_distances - motion.radius
            touching = gaps <= CONTACT_TOLERANCE
            if touching.any():
                touched.update(
                    self._describe_circle(int(i), other_names) for i in np.flatnonzero(touching)
                )
                approaching = touching & ((centre - circles[:, :2]) @ heading < 0.0)
                if approaching.any():
                    obstacle = self._describe_circle(int(np.argmax(approaching)), other_names)
                    return 0.0, obstacle, touched
            candidates = np.flatnonzero((gaps <= reach_limit) & ~touching)
            if candidates.size:
                times = point_contact_times(
                    motion, circles[candidates, :2], circles[candidates, 2] + motion.radius
                )
                hit = int(np.argmin(times))
                if np.isfinite(times[hit]):
                    best_time = float(times[hit])
                    best_obstacle = self._describe_circle(int(candidates[hit]), other_names)
        if self._polygons.edge_count:
            starts, ends = self._polygons.starts, self._polygons.ends
            gaps = around.edge_distances - motion.radius
            touching = gaps <= CONTACT_TOLERANCE
            if touching.any():
                touching_edges = np.flatnonzero(touching)
                touched.update(f"polygon {owner}" for owner in self._polygons.owner[touching_edges])
                nearest = nearest_points_on_segments(centre, starts[touching], ends[touching])
                towards = (centre - nearest) @ heading < 0.0
                if towards.any():
                    owner = int(self._polygons.owner[touching_edges[np.argmax(towards)]])
                    return 0.0, f"polygon {owner}", touched
            candidates = np.flatnonzero((gaps <= reach_limit) & ~touching)
            if candidates.size:
                edge_times = edge_contact_times(motion, starts[candidates], ends[candidates])
                vertex_times = point_contact_times(
                    motion, starts[candidates], np.full(candidates.size, motion.radius)
                )
                times = np.minimum(edge_times, vertex_times)
                hit = int(np.argmin(times))
                if times[hit] < best_time:
                    best_time = float(times[hit])
                    best_obstacle = f"polygon {int(self._polygons.owner[candidates[hit]])}"
        return best_time, best_obstacle, touched

    def _describe_circle(self, index: int, other_names: list[str]) -> str:
        count = self.world.circles.shape[0]
        if index >= count:
            return f"robot {other_names[index - count]}"
        x, y, r = self.world.circles[index]
        return f"circle {index} at ({x:.3f}, {y:.3f}) radius {r:.3f}"

    def scan(self, name: str = DEFAULT_ROBOT_NAME) -> Scan:
        """A laser scan from the robot's current pose (REP-117 values, robot frame)."""
        state = self._state(name)
        laser = self.world.laser
        origin = np.array([state.x, state.y])
        angle_min = state.yaw + self._angle_min
        around = self._surroundings(name)
        ranges = cast_circles(
            origin,
            angle_min,
            self._angle_increment,
            laser.beams,
            around.circles,
            laser.range_max,
            around.circle_distances,
        )
        if self._polygons.edge_count:
            ranges = np.minimum(
                ranges,
                cast_segments(
                    origin,
                    angle_min,
                    self._angle_increment,
                    laser.beams,
                    self._polygons.starts,
                    self._polygons.ends,
                    laser.range_max,
                    around.edge_distances,
                ),
            )
        if laser.noise_std > 0.0:
            ranges = ranges + self._rng.normal(0.0, laser.noise_std, ranges.size)
            ranges[ranges > laser.range_max] = np.inf  # without noise the cast has done this
        ranges[ranges < laser.range_min] = -np.inf
        return Scan(
            self._angle_min, self._angle_increment, laser.range_min, laser.range_max, ranges
        )

    def clearance(self, name: str = DEFAULT_ROBOT_NAME) -> float:
        """Distance (m) from the robot's disc edge to the nearest obstacle or robot; inf if none.

        The engine never lets a disc into an obstacle, so the nearest boundary gives it.
        """
        return self._surroundings(name).nearest - self._state(name).spec.radius
