"""The simulator engine: disc unicycles moved exactly, collisions found, laser scans cast.

Each step applies every robot's command within the limits: |v| <= v_max, |w| <= w_max. The velocity
moves toward the command by at most a_max dt and alpha_max dt. The resulting (v, w) is held over
the step and integrated exactly along its arc (unicycle (1)). The swept disc is checked in closed
form (sweep.py) against circles, polygon edges and vertices and the other robots. At the first
contact the robot stops there and a CollisionEvent is reported. That is once per contact: pushing
on into an obstacle already touched is blocked without a new event; moving away is free. Robots
move one after the other in world order, each against the others' current positions. A robot
missing from the commands of a step is commanded to stop.

Moving circles (sim_node.motion) are exact functions of sim time. Within a step each is cut into
pieces of constant velocity: where its keyframe segment changes, or where it jumps back in a loop.
The contact of the robot's disc with a piece is closed-form when the relative motion is linear
(robot at rest or w = 0). On an arc it is found by conservative advancement to 1e-9 m
(sweep.moving_point_contact_times), so that the first contact is never skipped. Whoever moves into
whom, a contact is a collision; `robot_at_fault` says whether the robot's velocity had a component
toward the obstacle then. The robot stops at the contact; the obstacle is no rigid body and may
pass over it (a robot at rest is still checked against the other moving circles).

Dynamics (world.dynamics, all 0 = the above exactly):
- command_latency delays each command (a queue). A command that takes effect inside a step
  splits the step there.
- response_time tau makes v and w follow the delayed command through a first-order lag, on top
  of the acceleration limits. Per piece of length h:
  v += clip((v_cmd - v)(1 - exp(-h / tau)), -a_max h, a_max h), held over the piece.
- odometry_noise adds seeded Gaussian noise (one draw per step) to the reported twist.
- odometry_drift scales the reported twist and turns it by a heading error per metre driven
  (a deterministic drift).
- The odometry pose (`odometry`) integrates the reported twist along each piece the robot
  drove. The true pose (`pose`) is used for contacts and the laser.

The laser sits at the world's laser mount: beams start there. For a laser mounted upside down, beam
angle a looks along heading - a (`laser_scan`, what its driver reports). `scan` gives the same
returns as an upright scan at the mount's planar pose, what a navigator reads.
"""

from __future__ import annotations

import collections
import dataclasses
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
from sim_node.localization import map_to_odom
from sim_node.motion import TrackSet
from sim_node.raycast import cast_circles, cast_rays, cast_segments
from sim_node.sweep import (
    CONTACT_TOLERANCE,
    Motion,
    edge_contact_times,
    moving_point_contact_times,
    point_contact_times,
)
from sim_node.world import DEFAULT_ROBOT_NAME, RobotSpec, World

MAX_TURN_PER_SWEEP = math.pi / 2.0  # a step turning more than this is swept in parts
COMMAND_TIME_TOLERANCE = (
    1e-9  # s: a command taking effect this close to a step's edge does so there
)
_EMPTY: FloatArray = np.empty(0)

AT_REST_SPEED = 0.01
"""m/s: a robot closing on a moving circle no faster than this is at rest for the fault (a
base's first-order lag leaves a braked robot creeping at a fraction of a millimetre a second)."""

ObstacleKey = tuple[str, int | str]
"""What a robot touched: ("circle", i), ("moving", j), ("polygon", k) or ("robot", name)."""


@dataclass(frozen=True)
class CollisionEvent:
    """A robot's disc touched an obstacle at sim `time`; (x, y) is the robot centre then.

    robot_at_fault: the robot's velocity had a component toward the obstacle at the contact
    of more than AT_REST_SPEED (always so for a still obstacle; a robot at rest, or moving away,
    hit by a moving circle is not at fault).
    """

    time: float
    x: float
    y: float
    obstacle: str
    robot: str = DEFAULT_ROBOT_NAME
    robot_at_fault: bool = True

    @property
    def with_robot(self) -> bool:
        """Whether the obstacle was another robot."""
        return self.obstacle.startswith("robot ")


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
    reported: set[ObstacleKey] = field(default_factory=set)  # touched, already reported
    command: Command = STOP  # in effect (with command_latency)
    queue: collections.deque[tuple[float, Command]] = field(default_factory=collections.deque)
    odometry: tuple[float, float, float, float, float] | None = None  # x, y, yaw, v, w if inexact
    history: list[tuple[float, Motion, float]] = field(default_factory=list)  # for sweep_time

    @classmethod
    def start(cls, spec: RobotSpec, exact_odometry: bool) -> _RobotState:
        pose = spec.pose
        odometry = None if exact_odometry else (pose.x, pose.y, pose.yaw, 0.0, 0.0)
        return cls(spec, pose.x, pose.y, pose.yaw, odometry=odometry)


@dataclass(frozen=True)
class _Surroundings:
    """Obstacles around one robot, and their distances. The circles are the world's static ones,
    the other robots' discs, then the moving circles where they are now; the sweep uses the
    first `swept` of them. The distances run from the robot centre to each circle's boundary and
    to each polygon edge. nearest is the smallest of them (inf if there is nothing)."""

    circles: FloatArray
    other_robots: list[str]
    swept: int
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


@dataclass(frozen=True)
class _Contact:
    """The first contact of a sweep: time (inf if none), what was touched and whether the
    robot was at fault; touched: the obstacles touched at the sweep's start."""

    time: float
    key: ObstacleKey | None
    touched: set[ObstacleKey]
    at_fault: bool = True


def _at_fault(offset: FloatArray, velocity: FloatArray) -> bool:
    """Whether a robot of `velocity` closes on what lies at `offset` faster than AT_REST_SPEED."""
    distance = math.hypot(float(offset[0]), float(offset[1]))
    closing = float(offset @ velocity) / distance if distance > 0.0 else math.inf
    return closing > AT_REST_SPEED


def _wrap(angle: float) -> float:
    return float(wrap_to_pi(angle))


def _clamp(value: float, low: float, high: float) -> float:
    return min(max(value, low), high)


class Engine:
    """A world in motion. Seeded: the same seed and commands give the same run, noise included."""

    def __init__(self, world: World, seed: int = 0) -> None:
        self.world = world
        self._polygons = PolygonSet(world.polygons)
        laser = world.laser
        mount = laser.mount
        self._angle_min = laser.angle_min
        self._angle_increment = laser.angle_increment
        self._mount = mount.planar
        self._mirrored = mount.upside_down
        self._offset = (mount.x, mount.y) if (mount.x, mount.y) != (0.0, 0.0) else None
        # the laser's beams in the robot frame: beam i along beam_start + i beam_step
        sign = -1.0 if self._mirrored else 1.0
        self._beam_start = mount.heading + sign * laser.angle_min
        self._beam_step = sign * laser.angle_increment
        # the same beams as an upright fan (increasing angles) from fan_start, reversed if mirrored
        self._fan_start = self._beam_start + (
            self._beam_step * (laser.beams - 1) if self._mirrored else 0.0
        )
        self._tracks = TrackSet([circle.track for circle in world.moving_circles])
        self._moving_radii = np.array([c.radius for c in world.moving_circles], dtype=np.float64)
        self._seed = seed
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Back to the world's start poses at time 0, at rest; reseed the noise."""
        if seed is not None:
            self._seed = seed
        self._rng = np.random.default_rng(self._seed)
        self._odometry_rng = np.random.default_rng([self._seed, 1])
        exact = self.world.dynamics.exact_odometry
        self._robots = {spec.name: _RobotState.start(spec, exact) for spec in self.world.robots}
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
        """The robot's true pose (contacts and the laser use it)."""
        state = self._state(name)
        return Pose2D(state.x, state.y, state.yaw)

    def velocity(self, name: str = DEFAULT_ROBOT_NAME) -> Velocity:
        """The robot's true velocity."""
        state = self._state(name)
        return Velocity(state.v, state.w)

    def odometry(self, name: str = DEFAULT_ROBOT_NAME) -> tuple[Pose2D, Velocity]:
        """What the robot reports: the twist with its drift and noise, the pose integrated from it.

        Without odometry noise and drift it is the true pose and velocity."""
        state = self._state(name)
        if state.odometry is None:
            return Pose2D(state.x, state.y, state.yaw), Velocity(state.v, state.w)
        x, y, yaw, v, w = state.odometry
        return Pose2D(x, y, yaw), Velocity(v, w)

    def map_to_odom(self, name: str = DEFAULT_ROBOT_NAME) -> Pose2D:
        """The correction map -> odom that puts the robot's odometry pose on its true pose (the
        world's frame is map; sim_node.localization)."""
        return map_to_odom(self.pose(name), self.odometry(name)[0])

    def distance_travelled(self, name: str = DEFAULT_ROBOT_NAME) -> float:
        """Length (m) of the path the robot's centre has driven since the last reset."""
        return self._state(name).distance

    def collision_count(self, name: str = DEFAULT_ROBOT_NAME) -> int:
        """Collisions reported for the robot since the last reset."""
        return self._state(name).collisions

    def moving_obstacles(self, time: float | None = None) -> tuple[FloatArray, FloatArray]:
        """The moving circles at sim `time` (default now): (x, y, radius) (m, 3) and velocities
        (vx, vy) (m, 2), in world order."""
        positions, velocities = self._tracks.state(self._time if time is None else time)
        return np.column_stack((positions, self._moving_radii)), velocities

    def set_pose(self, name: str, pose: Pose2D) -> None:
        """Put the robot at `pose`, at rest (as an initial pose estimate does in RViz).

        Raises ValueError, leaving the robot where it was, if its disc would overlap an
        obstacle or another robot there (touching is allowed). The odometry starts there too,
        and commands still in transit are dropped.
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
        state.command = STOP
        state.queue.clear()
        state.history.clear()
        if state.odometry is not None:
            state.odometry = (state.x, state.y, state.yaw, 0.0, 0.0)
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
        swept = circles.shape[0]
        if self._tracks.count:
            circles = np.concatenate((circles, self.moving_obstacles()[0]))
        edges = self._polygons
        return _Surroundings(
            circles=circles,
            other_robots=[s.spec.name for s in others],
            swept=swept,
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

    # ------------------------------------------------------------------ stepping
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
            events += self._advance(state, commands.get(name, STOP), dt)
        self._time += dt
        self._moved()
        return events

    def _advance(self, state: _RobotState, command: Command, dt: float) -> list[CollisionEvent]:
        """One robot over [time, time + dt]: its command pieces, limits, motion and odometry."""
        driven: list[tuple[float, Motion, float]] = []
        events: list[CollisionEvent] = []
        stopped = False  # by a contact: at rest for the rest of the step, whatever comes in
        for offset, length, in_effect in self._command_pieces(state, command, dt):
            if not stopped:
                self._apply_limits(state, in_effect, length)
            piece_events, contact = self._move(state, self._time + offset, length, driven)
            events += piece_events
            stopped |= contact
        if state.odometry is not None:
            self._integrate_odometry(state, driven)
        if self.world.laser.sweep_time > 0.0:
            self._remember(state, driven)
        return events

    def _command_pieces(
        self, state: _RobotState, command: Command, dt: float
    ) -> list[tuple[float, float, Command]]:
        """(offset, length, command in effect) pieces of the step [time, time + dt].

        Without latency the step's own command acts over the whole step. With latency the
        command joins a queue and takes effect command_latency later; one that takes effect
        inside the step splits it there (within COMMAND_TIME_TOLERANCE of an edge: at the edge)."""
        latency = self.world.dynamics.command_latency
        if latency == 0.0:
            return [(0.0, dt, command)]
        start = self._time
        state.queue.append((start + latency, command))
        queue = state.queue
        while queue and queue[0][0] <= start + COMMAND_TIME_TOLERANCE:
            state.command = queue.popleft()[1]
        pieces = []
        offset = 0.0
        current = state.command
        for effective, queued in queue:
            change = effective - start
            if change >= dt - COMMAND_TIME_TOLERANCE:
                break
            pieces.append((offset, change - offset, current))
            offset, current = change, queued
        pieces.append((offset, dt - offset, current))
        while queue and queue[0][0] - start < dt - COMMAND_TIME_TOLERANCE:
            state.command = queue.popleft()[1]
        return pieces

    def _apply_limits(self, state: _RobotState, command: Command, dt: float) -> None:
        limits = self.world.limits
        v_target = _clamp(command.v, -limits.v_max, limits.v_max)
        w_target = _clamp(command.w, -limits.w_max, limits.w_max)
        tau = self.world.dynamics.response_time
        if tau == 0.0:
            v_change, w_change = v_target - state.v, w_target - state.w
        else:
            share = -math.expm1(-dt / tau)  # 1 - exp(-dt / tau) of the way to the command
            v_change, w_change = (v_target - state.v) * share, (w_target - state.w) * share
        state.v += _clamp(v_change, -limits.a_max * dt, limits.a_max * dt)
        state.w += _clamp(w_change, -limits.alpha_max * dt, limits.alpha_max * dt)

    def _move(
        self,
        state: _RobotState,
        start: float,
        duration: float,
        driven: list[tuple[float, Motion, float]],
    ) -> tuple[list[CollisionEvent], bool]:
        """Drive (v, w) over [start, start + duration] up to the first contact, then rest;
        the events and whether a contact stopped the robot."""
        parts = max(1, math.ceil(abs(state.w) * duration / MAX_TURN_PER_SWEEP))
        part = duration / parts
        for index in range(parts):
            part_start = start + index * part
            motion = Motion(state.x, state.y, state.yaw, state.v, state.w, part, state.spec.radius)
            contact = self._first_contact(state, motion, part_start)
            state.reported &= contact.touched
            moved = min(contact.time, part)
            state.x, state.y, yaw = motion.at(moved)
            state.yaw = _wrap(yaw)
            state.distance += abs(state.v) * moved
            driven.append((part_start, motion, moved))
            self._moved()
            if contact.key is not None:
                state.v = state.w = 0.0
                events = self._report(state, contact, part_start + contact.time)
                remaining = duration - (index * part + moved)
                if remaining > 0.0 and self._tracks.count:
                    events += self._rest(state, part_start + moved, remaining, driven)
                elif remaining > 0.0:
                    rest = Motion(state.x, state.y, state.yaw, 0.0, 0.0, remaining, motion.radius)
                    driven.append((part_start + moved, rest, remaining))
                return events, True
        return [], False

    def _rest(
        self,
        state: _RobotState,
        start: float,
        duration: float,
        driven: list[tuple[float, Motion, float]],
    ) -> list[CollisionEvent]:
        """A robot stopped by a contact, at rest for the rest of the piece: moving circles may
        still touch it (each reported once)."""
        events: list[CollisionEvent] = []
        met: set[ObstacleKey] = set()  # each circle once per rest, whatever the rounding
        while duration > 0.0:
            motion = Motion(state.x, state.y, state.yaw, 0.0, 0.0, duration, state.spec.radius)
            contact = self._first_contact(state, motion, start)
            state.reported &= contact.touched | met
            driven.append((start, motion, duration))
            if contact.key is None or contact.key in state.reported or contact.key in met:
                return events
            met.add(contact.key)
            events += self._report(state, contact, start + contact.time)
            start, duration = start + contact.time, duration - contact.time
        return events

    def _report(self, state: _RobotState, contact: _Contact, time: float) -> list[CollisionEvent]:
        """The event of a contact, unless it is one already reported (pushing on)."""
        assert contact.key is not None
        if contact.key in state.reported:
            return []
        state.reported.add(contact.key)
        state.collisions += 1
        return [
            CollisionEvent(
                time,
                state.x,
                state.y,
                self._describe(contact.key, time),
                state.spec.name,
                contact.at_fault,
            )
        ]

    def _integrate_odometry(
        self, state: _RobotState, driven: list[tuple[float, Motion, float]]
    ) -> None:
        """The odometry pose moved by the reported twist (the drifting twist plus one noise
        draw per step) along each piece the robot drove, for as long as it drove it."""
        assert state.odometry is not None
        dynamics = self.world.dynamics
        noise_v, noise_w = 0.0, 0.0
        if dynamics.noisy_odometry:
            noise_v = float(self._odometry_rng.normal(0.0, dynamics.odometry_noise_v))
            noise_w = float(self._odometry_rng.normal(0.0, dynamics.odometry_noise_w))

        def reported(v: float, w: float) -> tuple[float, float]:
            v_scale, w_scale = 1.0 + dynamics.odometry_drift_v, 1.0 + dynamics.odometry_drift_w
            turn = dynamics.odometry_drift_yaw * abs(v)
            return v * v_scale + noise_v, w * w_scale + turn + noise_w

        x, y, yaw, _, _ = state.odometry
        for _, motion, duration in driven:
            v, w = reported(motion.v, motion.w)
            x, y, yaw = Motion(x, y, yaw, v, w, duration, 0.0).at(duration)
        state.odometry = (x, y, _wrap(yaw), *reported(state.v, state.w))

    def _remember(self, state: _RobotState, driven: list[tuple[float, Motion, float]]) -> None:
        """Keep the pieces driven within the last sweep_time (a scan's beams look back)."""
        state.history.extend(driven)
        horizon = self._time - self.world.laser.sweep_time - 1e-6
        while len(state.history) > 1 and state.history[1][0] <= horizon:
            state.history.pop(0)

    # ------------------------------------------------------------------ contacts
    def _first_contact(self, state: _RobotState, motion: Motion, start: float) -> _Contact:
        """The first contact of the sweep starting at sim time `start` (static obstacles and
        other robots, then moving circles), and the obstacles touched at its start."""
        contact = self._first_static_contact(state.spec.name, motion)
        if not self._tracks.count:
            return contact
        moving = self._first_moving_contact(state, motion, start)
        touched = contact.touched | moving.touched
        if moving.time < contact.time:
            return _Contact(moving.time, moving.key, touched, moving.at_fault)
        return _Contact(contact.time, contact.key, touched, contact.at_fault)

    def _first_static_contact(self, name: str, motion: Motion) -> _Contact:
        """(time, obstacle) of the first contact with a still obstacle ((inf, None) if none),
        and the obstacles touched at its start.

        A touched obstacle blocks the motion at once if the motion approaches it; otherwise it
        is left out of the sweep (the disc leaves it or slides along it).
        """
        touched: set[ObstacleKey] = set()
        if motion.v == 0.0:
            return _Contact(math.inf, None, touched)
        around = self._surroundings(name)
        reach_limit = abs(motion.v) * motion.duration + CONTACT_TOLERANCE
        if around.nearest - motion.radius > reach_limit:
            return _Contact(math.inf, None, touched)  # nothing within reach of this step
        time, obstacle, blocked = self._circle_contact(name, motion, reach_limit, touched)
        if blocked:
            return _Contact(0.0, obstacle, touched)
        if self._polygons.edge_count:
            edge_time, edge_obstacle, blocked = self._polygon_contact(
                name, motion, reach_limit, touched
            )
            if blocked:
                return _Contact(0.0, edge_obstacle, touched)
            if edge_time < time:
                time, obstacle = edge_time, edge_obstacle
        return _Contact(time, obstacle, touched)

    def _circle_contact(
        self, name: str, motion: Motion, reach_limit: float, touched: set[ObstacleKey]
    ) -> tuple[float, ObstacleKey | None, bool]:
        """(time, circle, blocked at once) of the first contact with a still circle; the
        circles touched at the start are added to `touched`."""
        around = self._surroundings(name)
        circles, other_names = around.circles[: around.swept], around.other_robots
        if not circles.shape[0]:
            return math.inf, None, False
        centre, heading = _centre_and_heading(motion)
        gaps = around.circle_distances[: around.swept] - motion.radius
        touching = gaps <= CONTACT_TOLERANCE
        if touching.any():
            touched.update(self._circle_key(int(i), other_names) for i in np.flatnonzero(touching))
            approaching = touching & ((centre - circles[:, :2]) @ heading < 0.0)
            if approaching.any():
                return 0.0, self._circle_key(int(np.argmax(approaching)), other_names), True
        candidates = np.flatnonzero((gaps <= reach_limit) & ~touching)
        if candidates.size:
            times = point_contact_times(
                motion, circles[candidates, :2], circles[candidates, 2] + motion.radius
            )
            hit = int(np.argmin(times))
            if np.isfinite(times[hit]):
                return float(times[hit]), self._circle_key(int(candidates[hit]), other_names), False
        return math.inf, None, False

    def _polygon_contact(
        self, name: str, motion: Motion, reach_limit: float, touched: set[ObstacleKey]
    ) -> tuple[float, ObstacleKey | None, bool]:
        """(time, polygon, blocked at once) of the first contact with a polygon's edge or
        vertex; the polygons touched at the start are added to `touched`."""
        around = self._surroundings(name)
        centre, heading = _centre_and_heading(motion)
        starts, ends = self._polygons.starts, self._polygons.ends
        gaps = around.edge_distances - motion.radius
        touching = gaps <= CONTACT_TOLERANCE
        if touching.any():
            touching_edges = np.flatnonzero(touching)
            touched.update(
                ("polygon", int(owner)) for owner in self._polygons.owner[touching_edges]
            )
            nearest = nearest_points_on_segments(centre, starts[touching], ends[touching])
            towards = (centre - nearest) @ heading < 0.0
            if towards.any():
                owner = int(self._polygons.owner[touching_edges[np.argmax(towards)]])
                return 0.0, ("polygon", owner), True
        candidates = np.flatnonzero((gaps <= reach_limit) & ~touching)
        if not candidates.size:
            return math.inf, None, False
        edge_times = edge_contact_times(motion, starts[candidates], ends[candidates])
        vertex_times = point_contact_times(
            motion, starts[candidates], np.full(candidates.size, motion.radius)
        )
        times = np.minimum(edge_times, vertex_times)
        hit = int(np.argmin(times))
        return float(times[hit]), ("polygon", int(self._polygons.owner[candidates[hit]])), False

    def _first_moving_contact(self, state: _RobotState, motion: Motion, start: float) -> _Contact:
        """The first contact with a moving circle in [start, start + motion.duration].

        At the start, a touching circle (gap <= CONTACT_TOLERANCE) is a contact at once in two
        cases. The robot moves toward its centre (blocked, as by a still obstacle). Or it is new
        (not yet reported) and closing in or overlapping. Touching ones are left out of the
        sweep. The others are cut into pieces of constant velocity (piece_windows) and swept."""
        tracks = self._tracks
        positions, velocities = tracks.state(start)
        reach = self._moving_radii + motion.radius
        offsets = positions - np.array([motion.x, motion.y])
        gaps = np.hypot(offsets[:, 0], offsets[:, 1]) - reach
        heading = np.array([math.cos(motion.yaw), math.sin(motion.yaw)]) * motion.v
        touching = gaps <= CONTACT_TOLERANCE
        touched: set[ObstacleKey] = {("moving", int(j)) for j in np.flatnonzero(touching)}
        if touched:
            toward = offsets @ heading > 0.0
            closing = np.einsum("ij,ij->i", offsets, velocities - heading) < 0.0
            reported = np.array([("moving", j) in state.reported for j in range(tracks.count)])
            new = ~reported & (closing | (gaps < -CONTACT_TOLERANCE))
            at_once = touching & (toward | new)
            if at_once.any():
                first = int(np.argmax(at_once & new)) if (at_once & new).any() else None
                hit = first if first is not None else int(np.argmax(at_once))
                return _Contact(0.0, ("moving", hit), touched, _at_fault(offsets[hit], heading))
        reach_limit = (abs(motion.v) + tracks.max_speed) * motion.duration + CONTACT_TOLERANCE
        candidates = np.flatnonzero(
            ~touching & ((gaps <= reach_limit) | tracks.jumps_within(start, motion.duration))
        )
        if candidates.size == 0:
            return _Contact(math.inf, None, touched)
        rows, window_start, window_end, centres, piece_velocities = self._pieces(
            candidates, start, motion.duration
        )
        times = moving_point_contact_times(
            motion,
            window_start,
            window_end,
            centres,
            piece_velocities,
            self._moving_radii[rows] + motion.radius,
        )
        hit = int(np.argmin(times))
        if not np.isfinite(times[hit]):
            return _Contact(math.inf, None, touched)
        time = float(times[hit])
        robot_x, robot_y, yaw = motion.at(time)
        obstacle = centres[hit] + piece_velocities[hit] * (time - window_start[hit])
        offset = np.array([float(obstacle[0] - robot_x), float(obstacle[1] - robot_y)])
        velocity = motion.v * np.array([math.cos(yaw), math.sin(yaw)])
        return _Contact(time, ("moving", int(rows[hit])), touched, _at_fault(offset, velocity))

    def _pieces(
        self, rows: np.ndarray, start: float, duration: float
    ) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Pieces of constant velocity of the tracks `rows` over [start, start + duration]:
        (track, window start, window end (both relative to start), position at the window's
        start, velocity). Each piece's velocity is taken at its middle and its position from
        there, so a piece lies wholly on one keyframe segment whatever the rounding."""
        tracks = self._tracks
        end = start + duration
        found: list[tuple[np.ndarray, FloatArray, FloatArray]] = []
        at = np.full(rows.size, start)
        active = np.arange(rows.size)
        while active.size:
            piece_end = np.minimum(tracks.next_change(at[active], rows[active]), end)
            piece_end = np.maximum(piece_end, np.nextafter(at[active], np.inf))  # always ahead
            found.append((active, at[active], piece_end))
            at[active] = piece_end
            active = active[piece_end < end]
        index = np.concatenate([piece[0] for piece in found])
        window_start = np.concatenate([piece[1] for piece in found])
        window_end = np.concatenate([piece[2] for piece in found])
        middle = 0.5 * (window_start + window_end)
        positions, velocities = tracks.state(middle, rows[index])
        centres = positions - velocities * (middle - window_start)[:, None]
        return rows[index], window_start - start, window_end - start, centres, velocities

    def _circle_key(self, index: int, other_names: list[str]) -> ObstacleKey:
        count = self.world.circles.shape[0]
        if index >= count:
            return ("robot", other_names[index - count])
        return ("circle", index)

    def _describe(self, key: ObstacleKey, time: float) -> str:
        """What a report calls an obstacle (a moving circle where it was at `time`)."""
        kind, index = key
        if kind == "circle":
            x, y, r = self.world.circles[int(index)]
            return f"circle {index} at ({x:.3f}, {y:.3f}) radius {r:.3f}"
        if kind == "moving":
            positions, _ = self._tracks.state(time)
            x, y = positions[int(index)]
            r = self._moving_radii[int(index)]
            return f"moving circle {index} at ({x:.3f}, {y:.3f}) radius {r:.3f}"
        return f"{kind} {index}"

    # ------------------------------------------------------------------ sensing
    def laser_scan(self, name: str = DEFAULT_ROBOT_NAME) -> Scan:
        """A laser scan from the robot's current pose as the laser reports it: REP-117 values in
        the laser frame. Beam i is at the laser's angle_min + i angle_increment, mirrored in the
        robot frame when the laser is upside down. The mount is left at the origin: /tf_static says
        it.

        Every obstacle is where it is at the scan's instant; with laser.sweep_time > 0 each beam
        is taken at its own instant of the sweep (swept_ranges). Each call draws new noise."""
        laser = self.world.laser
        swept = laser.sweep_time > 0.0
        ranges = self._swept_ranges(name) if swept else self._instant_ranges(name)
        if laser.noise_std > 0.0:
            ranges = ranges + self._rng.normal(0.0, laser.noise_std, ranges.size)
            ranges[ranges > laser.range_max] = np.inf  # without noise the cast has done this
        ranges[ranges < laser.range_min] = -np.inf
        return Scan(
            self._angle_min, self._angle_increment, laser.range_min, laser.range_max, ranges
        )

    def scan(self, name: str = DEFAULT_ROBOT_NAME) -> Scan:
        """The returns of a new `laser_scan` as a navigator reads them: an upright scan at the
        laser's planar pose (Scan.mount). An upside-down laser's ranges come reversed, beam j
        at -(angle_max) + j angle_increment, so that each looks where it looked."""
        measured = self.laser_scan(name)
        if not self._mirrored:
            return dataclasses.replace(measured, mount=self._mount)
        last = measured.angle_min + measured.angle_increment * (measured.ranges.size - 1)
        return dataclasses.replace(
            measured, angle_min=-last, ranges=measured.ranges[::-1].copy(), mount=self._mount
        )

    def _laser_origin(self, x: FloatArray, y: FloatArray, yaw: FloatArray) -> FloatArray:
        """Where the laser is, (k, 2), for robot poses (x, y, yaw) given as arrays (k,)."""
        if self._offset is None:
            return np.column_stack((x, y))
        mount_x, mount_y = self._offset
        cos_yaw, sin_yaw = np.cos(yaw), np.sin(yaw)
        return np.column_stack(
            (x + cos_yaw * mount_x - sin_yaw * mount_y, y + sin_yaw * mount_x + cos_yaw * mount_y)
        )

    def _instant_ranges(self, name: str) -> FloatArray:
        """The laser's ranges now, in the laser's beam order."""
        state = self._state(name)
        laser = self.world.laser
        around = self._surroundings(name)
        circle_gaps: FloatArray | None = around.circle_distances
        edge_distances: FloatArray | None = around.edge_distances
        if self._offset is None:
            origin = np.array([state.x, state.y])
        else:  # the distances from the robot centre do not serve
            origin = self._laser_origin(
                np.array([state.x]), np.array([state.y]), np.array([state.yaw])
            )[0]
            circle_gaps = edge_distances = None
        angle_min = state.yaw + self._fan_start
        ranges = cast_circles(
            origin,
            angle_min,
            self._angle_increment,
            laser.beams,
            around.circles,
            laser.range_max,
            circle_gaps,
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
                    edge_distances,
                ),
            )
        return ranges[::-1].copy() if self._mirrored else ranges

    def _poses_at(self, name: str, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The robot's true (x, y, yaw) at past `times` (sorted), from the pieces it drove."""
        state = self._state(name)
        history = state.history
        if not history:
            count = times.size
            return np.full(count, state.x), np.full(count, state.y), np.full(count, state.yaw)
        starts = np.array([piece[0] for piece in history])
        params = np.array([(m.x, m.y, m.yaw, m.v, m.w, duration) for _, m, duration in history]).T
        index = np.maximum(np.searchsorted(starts, times, side="right") - 1, 0)
        x0, y0, yaw0, v, w, duration = params[:, index]
        elapsed = np.clip(times - starts[index], 0.0, duration)
        half_turn = 0.5 * w * elapsed
        chord = v * elapsed * np.sinc(half_turn / math.pi)
        x = x0 + chord * np.cos(yaw0 + half_turn)
        y = y0 + chord * np.sin(yaw0 + half_turn)
        after = times >= self._time  # the present: where the robot is now
        return (
            np.where(after, state.x, x),
            np.where(after, state.y, y),
            np.where(after, state.yaw, yaw0 + w * elapsed),
        )

    def _swept_ranges(self, name: str) -> FloatArray:
        """Beam i taken at t - sweep_time + i sweep_time / (beams - 1), from the laser where the
        robot's true pose put it then, against every obstacle (other robots and moving circles)
        where it was then."""
        laser = self.world.laser
        sweep = laser.sweep_time
        beams = laser.beams
        times = self._time - sweep + sweep * np.arange(beams) / max(beams - 1, 1)
        x, y, yaw = self._poses_at(name, times)
        origins = self._laser_origin(x, y, yaw)
        angles = yaw + self._beam_start + self._beam_step * np.arange(beams)
        per_beam: list[FloatArray] = []
        for other in self._robots:
            if other != name:
                ox, oy, _ = self._poses_at(other, times)
                radius = self._state(other).spec.radius
                per_beam.append(np.stack((ox, oy, np.full(beams, radius)), axis=-1))
        if self._tracks.count:
            positions, _ = self._tracks.state(times[:, None])
            radii = np.broadcast_to(self._moving_radii, (beams, self._tracks.count))
            per_beam.append(np.concatenate((positions, radii[..., None]), axis=-1))
        moving = (
            np.concatenate([block.reshape(beams, -1, 3) for block in per_beam], axis=1)
            if per_beam
            else None
        )
        return cast_rays(
            origins,
            angles,
            self.world.circles,
            moving,
            self._polygons.starts,
            self._polygons.ends,
            laser.range_max,
        )

    def clearance(self, name: str = DEFAULT_ROBOT_NAME) -> float:
        """Distance (m) from the robot's disc edge to the nearest obstacle or robot; inf if none.

        The engine never lets a disc into a still obstacle, so the nearest boundary gives it
        (negative while a moving circle passes over the robot).
        """
        return self._surroundings(name).nearest - self._state(name).spec.radius


def _centre_and_heading(motion: Motion) -> tuple[FloatArray, FloatArray]:
    """The disc's centre at the motion's start and its velocity vector."""
    centre = np.array([motion.x, motion.y])
    return centre, np.array([math.cos(motion.yaw), math.sin(motion.yaw)]) * motion.v
