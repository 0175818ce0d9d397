"""Seeded crowd worlds: people-sized discs crossing, meeting, grouping, stopping and turning back
in a hall, around pillars and through a doorway, with a late and noisy base.

A hall of HALL_SIZE (walls 0.2 m thick) is crossed by the robot from ROBOT_START to ROBOT_GOAL.
Every person is a disc of radius PERSON_RADII walking at PERSON_SPEEDS through waypoints (with
pauses) and back to where it started, looping. It turns back at the end of every walk, and
ignores the robot (the "invisible robot" setting, the harder and fairer one). Kinds of scene:

- crossing: people walking across the robot's way, each on its own line;
- counterflow: a corridor of 2.4-3.2 m in the middle of the hall, most people walking it toward
  the robot, some with it;
- groups: pairs and groups of three walking side by side, across or along the hall, some
  parting half-way (one member turns back);
- stop-go: people who stop for a while, start again and turn back before the end of their walk;
- pillars: pillars that hide people crossing behind them;
- doorway: a wall across the hall with one door, people passing through it both ways.

The base answers late through a lag and its odometry is noisy as in barn-real, each drawn per
world (latency and lag 0.05-0.1 s, laser noise 0.01-0.03 m, laser rate 15 or 20 Hz): what the
tuning sees varies. Worlds come from seeds; `crowd_cases(half)` gives the tuning half or the
held-out half, the same kinds from seeds that do not overlap.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from pronav_core.types import FloatArray, Goal, Pose2D
from sim_node.motion import Track
from sim_node.world import Dynamics, LaserSpec, Limits, MovingCircle, RobotSpec, World

KINDS = ("crossing", "counterflow", "groups", "stop-go", "pillars", "doorway")
OPEN_HALL_KINDS = ("crossing", "groups", "stop-go")  # scenes with no wall or pillar inside
HALVES = ("crowd-tune", "crowd")
PER_KIND = 20  # worlds of every kind in each half: 120 per half, 240 in all
HALL_SIZE = (14.0, 8.0)  # m
WALL = 0.2  # m
ROBOT_START = Pose2D(1.0, 4.0, 0.0)
ROBOT_GOAL = Goal(13.0, 4.0)
ROBOT_RADIUS = 0.25
PERSON_RADII = (0.2, 0.35)  # m
PERSON_SPEEDS = (0.4, 1.3)  # m/s
LIMITS = Limits(v_max=1.2, w_max=2.5, a_max=1.5, alpha_max=4.0)
TIMEOUT = 60.0
GOAL_TOLERANCE = 0.3
START_CLEAR = 1.2  # m between the robot's start and a person's centre in the first START_TIME s
START_TIME = 2.0  # s


def _walk(waypoints: Sequence[FloatArray], speed: float, pauses: Sequence[float] = ()) -> Track:
    """A looping track through `waypoints` at `speed`, pausing pauses[i] s at waypoint i, and
    back to the first waypoint (the loop closes where it began)."""
    points = [np.asarray(p, dtype=np.float64) for p in waypoints]
    points.append(points[0])
    times = [0.0]
    frames = [points[0]]
    for index in range(1, len(points)):
        pause = pauses[index - 1] if index - 1 < len(pauses) else 0.0
        if pause > 0.0 and index > 1:
            times.append(times[-1] + pause)
            frames.append(points[index - 1])
        times.append(
            times[-1] + max(float(np.hypot(*(points[index] - points[index - 1]))), 0.05) / speed
        )
        frames.append(points[index])
    return Track(np.array(times), np.array(frames), "loop")


def _rectangle(x0: float, x1: float, y0: float, y1: float) -> FloatArray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def _hall_walls() -> list[FloatArray]:
    width, height = HALL_SIZE
    return [
        _rectangle(-WALL, width + WALL, -WALL, 0.0),
        _rectangle(-WALL, width + WALL, height, height + WALL),
        _rectangle(-WALL, 0.0, 0.0, height),
        _rectangle(width, width + WALL, 0.0, height),
    ]


def _phased(ends: tuple[FloatArray, FloatArray], rng: np.random.Generator) -> list[FloatArray]:
    """A walk between two ends, starting at a random point between them toward either end."""
    a, b = ends
    if rng.random() < 0.5:
        a, b = b, a
    start = a + rng.uniform(0.0, 1.0) * (b - a)
    return [start, b, a]


def _crossing_line(rng: np.random.Generator, x_range: tuple[float, float]) -> list[FloatArray]:
    """Ends of a walk across the hall (y), at x within x_range, slanted by up to 1.5 m."""
    height = HALL_SIZE[1]
    x = rng.uniform(*x_range)
    slant = rng.uniform(-1.5, 1.5)
    low = np.array([x - slant / 2.0, rng.uniform(0.45, 1.2)])
    high = np.array([x + slant / 2.0, height - rng.uniform(0.45, 1.2)])
    return _phased((low, high), rng)


def _person(rng: np.random.Generator) -> tuple[float, float]:
    return float(rng.uniform(*PERSON_RADII)), float(rng.uniform(*PERSON_SPEEDS))


def _crossing(rng: np.random.Generator) -> tuple[list[MovingCircle], list[FloatArray], FloatArray]:
    people = []
    for _ in range(int(rng.integers(4, 11))):
        radius, speed = _person(rng)
        people.append(MovingCircle(radius, _walk(_crossing_line(rng, (2.8, 11.2)), speed)))
    return people, [], np.empty((0, 3))


def _counterflow(
    rng: np.random.Generator,
) -> tuple[list[MovingCircle], list[FloatArray], FloatArray]:
    width = rng.uniform(2.4, 3.2)
    centre = HALL_SIZE[1] / 2.0
    walls = [
        _rectangle(3.0, 11.0, centre + width / 2.0, centre + width / 2.0 + WALL),
        _rectangle(3.0, 11.0, centre - width / 2.0 - WALL, centre - width / 2.0),
    ]
    people = []
    for _ in range(int(rng.integers(3, 8))):
        radius, speed = _person(rng)
        lane = width / 2.0 - radius - 0.1
        y0, y1 = centre + rng.uniform(-lane, lane, size=2)
        far, near = np.array([rng.uniform(11.3, 12.5), y0]), np.array([rng.uniform(2.6, 3.4), y1])
        start = near + rng.uniform(0.0, 1.0) * (far - near)
        # most come toward the robot: from the far end (or from where they are, toward it)
        toward = rng.random() < 0.7
        path = [start, near, far] if toward else [start, far, near]
        people.append(MovingCircle(radius, _walk(path, speed)))
    return people, walls, np.empty((0, 3))


def _groups(rng: np.random.Generator) -> tuple[list[MovingCircle], list[FloatArray], FloatArray]:
    people = []
    for _ in range(int(rng.integers(2, 5))):
        size = 2 if rng.random() < 0.6 else 3
        speed = float(rng.uniform(*PERSON_SPEEDS))
        radii = rng.uniform(*PERSON_RADII, size=size)
        if rng.random() < 0.5:
            ends = _crossing_line(rng, (3.5, 10.5))
        else:  # along the hall, with or against the robot
            y = rng.uniform(1.5, HALL_SIZE[1] - 1.5)
            ends = _phased((np.array([2.5, y]), np.array([12.0, y + rng.uniform(-1, 1)])), rng)
        start, first, second = ends
        heading = (first - start) if np.hypot(*(first - start)) > 0.1 else (second - first)
        normal = np.array([-heading[1], heading[0]]) / max(float(np.hypot(*heading)), 1e-9)
        parting = rng.random() < 0.4  # the last member turns back half-way
        offsets = np.zeros(size)
        for member in range(1, size):
            offsets[member] = offsets[member - 1] + radii[member - 1] + radii[member]
            offsets[member] += rng.uniform(0.05, 0.3)
        for member, radius in enumerate(radii):
            shift = normal * (offsets[member] - offsets[-1] / 2.0)  # the group centred on its line
            path = [start + shift, first + shift, second + shift]
            if parting and member == size - 1:
                path = [start + shift, start + shift + 0.5 * (first - start), second + shift]
            people.append(MovingCircle(float(radius), _walk(path, speed)))
    return people, [], np.empty((0, 3))


def _stop_go(rng: np.random.Generator) -> tuple[list[MovingCircle], list[FloatArray], FloatArray]:
    people = []
    for _ in range(int(rng.integers(4, 9))):
        radius, speed = _person(rng)
        if rng.random() < 0.6:
            start, far, near = _crossing_line(rng, (2.8, 11.2))
        else:
            y = rng.uniform(1.0, HALL_SIZE[1] - 1.0)
            start, far, near = _phased((np.array([2.5, y]), np.array([12.0, y])), rng)
        # stop somewhere on the way, start again, turn back before the far end
        stop = start + rng.uniform(0.2, 0.6) * (far - start)
        back = stop + rng.uniform(0.3, 0.9) * (far - stop)
        pauses = (0.0, float(rng.uniform(0.5, 4.0)), float(rng.uniform(0.0, 2.0)))
        people.append(MovingCircle(radius, _walk([start, stop, back, near], speed, pauses)))
    return people, [], np.empty((0, 3))


def _clear_of(points: FloatArray, pillars: FloatArray, radius: float) -> bool:
    """Whether a walk through `points` keeps `radius` off every pillar (sampled every 0.1 m)."""
    for a, b in itertools.pairwise(points):
        count = max(2, math.ceil(float(np.hypot(*(b - a))) / 0.1))
        samples = a + np.linspace(0.0, 1.0, count)[:, None] * (b - a)
        gaps = np.hypot(*(samples[:, None, :] - pillars[None, :, :2]).transpose(2, 0, 1))
        if np.any(gaps < pillars[None, :, 2] + radius):
            return False
    return True


def _pillars(rng: np.random.Generator) -> tuple[list[MovingCircle], list[FloatArray], FloatArray]:
    pillars: list[tuple[float, float, float]] = []
    keep = np.array([[ROBOT_START.x, ROBOT_START.y], [ROBOT_GOAL.x, ROBOT_GOAL.y]])
    while len(pillars) < int(rng.integers(3, 7)):
        x, y, r = rng.uniform(3.0, 11.0), rng.uniform(1.5, 6.5), rng.uniform(0.25, 0.5)
        if np.min(np.hypot(*(keep - (x, y)).T)) < r + 1.2:
            continue
        if any(math.hypot(x - px, y - py) < r + pr + 0.9 for px, py, pr in pillars):
            continue
        pillars.append((x, y, r))
    circles = np.array(pillars, dtype=np.float64)
    people: list[MovingCircle] = []
    attempts = 0
    wanted = int(rng.integers(4, 9))
    while len(people) < wanted and attempts < 200:
        attempts += 1
        radius, speed = _person(rng)
        path = _crossing_line(rng, (2.8, 11.2))
        if not _clear_of(np.array([path[1], path[2]]), circles, radius + 0.1):
            continue
        people.append(MovingCircle(radius, _walk(path, speed)))
    return people, [], circles


def _doorway(rng: np.random.Generator) -> tuple[list[MovingCircle], list[FloatArray], FloatArray]:
    width, height = HALL_SIZE
    door = rng.uniform(1.2, 1.8)
    door_y = rng.uniform(2.5, height - 2.5)
    wall_x = width / 2.0
    walls = [
        _rectangle(wall_x - WALL / 2, wall_x + WALL / 2, 0.0, door_y - door / 2),
        _rectangle(wall_x - WALL / 2, wall_x + WALL / 2, door_y + door / 2, height),
    ]
    people = []
    for _ in range(int(rng.integers(3, 8))):
        radius, speed = _person(rng)
        lane = door_y + rng.uniform(-1.0, 1.0) * (door / 2 - radius - 0.1)
        west = np.array([rng.uniform(2.5, 5.5), rng.uniform(0.8, height - 0.8)])
        east = np.array([rng.uniform(8.5, 12.0), rng.uniform(0.8, height - 0.8)])
        before, after = np.array([wall_x - 0.7, lane]), np.array([wall_x + 0.7, lane])
        if rng.random() < 0.5:
            path = [west, before, after, east, after, before]
        else:
            path = [east, after, before, west, before, after]
        people.append(MovingCircle(radius, _walk(path, speed, (0.0,) * 6)))
    for _ in range(int(rng.integers(1, 3))):  # someone crossing on either side of the wall
        radius, speed = _person(rng)
        side = (2.5, 5.8) if rng.random() < 0.5 else (8.2, 11.5)
        people.append(MovingCircle(radius, _walk(_crossing_line(rng, side), speed)))
    return people, walls, np.empty((0, 3))


SCENES = {
    "crossing": _crossing,
    "counterflow": _counterflow,
    "groups": _groups,
    "stop-go": _stop_go,
    "pillars": _pillars,
    "doorway": _doorway,
}


def _clear_at_start(person: MovingCircle) -> bool:
    """Whether the person keeps START_CLEAR off the robot's start over the first START_TIME s."""
    times = np.linspace(0.0, START_TIME, 21)
    start = np.array([ROBOT_START.x, ROBOT_START.y])
    return all(
        math.hypot(*(np.array(person.track.at(float(t))) - start)) >= START_CLEAR for t in times
    )


def crowd_world(kind: str, seed: int) -> World:
    """A seeded world of the crowd `kind` (KINDS)."""
    if kind not in SCENES:
        raise ValueError(f"crowd kind {kind!r} must be one of {', '.join(KINDS)}")
    rng = np.random.default_rng(seed)
    people, walls, pillars = SCENES[kind](rng)
    people = [person for person in people if _clear_at_start(person)]
    latency, lag = rng.uniform(0.05, 0.1, size=2)
    laser = LaserSpec(
        beams=1081,
        fov=1.5 * math.pi,
        range_min=0.05,
        range_max=10.0,
        rate=float(rng.choice((15.0, 20.0))),
        noise_std=float(rng.uniform(0.01, 0.03)),
    )
    return World(
        robots=(RobotSpec(name="robot", pose=ROBOT_START, radius=ROBOT_RADIUS, goal=ROBOT_GOAL),),
        laser=laser,
        limits=LIMITS,
        timeout=TIMEOUT,
        goal_tolerance=GOAL_TOLERANCE,
        circles=pillars,
        polygons=tuple(_hall_walls() + walls),
        moving_circles=tuple(people),
        dynamics=Dynamics(
            command_latency=float(latency),
            response_time=float(lag),
            odometry_noise_v=0.02,
            odometry_noise_w=0.02,
        ),
        source=f"<crowd {kind} seed {seed}>",
    )


def world_seed(half: str, kind: str, index: int) -> int:
    """The seed of world `index` of `kind` in `half` (HALVES): the halves' seeds never meet."""
    if half not in HALVES:
        raise ValueError(f"crowd half {half!r} must be one of {', '.join(HALVES)}")
    return (1 + HALVES.index(half)) * 1_000_003 + KINDS.index(kind) * 10_007 + index


__all__ = ["HALVES", "KINDS", "PER_KIND", "crowd_world", "world_seed"]
