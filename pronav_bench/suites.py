"""Suites of worlds for `pronav bench`, by name (SUITES), or a folder of world files.

The named ones:

- the paper's Section 7, BARN, seeded random worlds and DynaBARN's moving cylinders;
- BARN on a real robot, fleets of robots, crowds of people (a tuning half and a held-out half);
- the robot presets in fields and halls of their size;
- the paper's and BARN's worlds again, with seeded goal headings.

A Case is one world with its reference. For BARN that is the challenge's reference path length
and optimal time OT (the score needs OT), for DynaBARN its task's (20 m, OT = 10 s). Elsewhere
it is the shortest grid path of the robot's disc (reference.py) to the goal region, less the
goal tolerance where a run ends. So every suite reports a path length relative to a reference;
the fleets have none, every robot's path is its own. A case may belong to a group (DynaBARN's
levels, the fleets' kinds), reported apart, and carries the seed of its run's noise.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pronav_bench import barn, crowd, dynabarn
from pronav_bench.engine_perf import PAPER_WORLDS, WORLDS_DIR
from pronav_bench.reference import shortest_path
from pronav_core.navigation.config import NavigatorConfig
from pronav_core.types import FloatArray, Goal, Pose2D
from sim_node.motion import Track
from sim_node.world import (
    Dynamics,
    LaserSpec,
    Limits,
    MovingCircle,
    RobotSpec,
    World,
    WorldFileError,
    load_world,
)

NAMED_SUITES = (
    "paper",
    "paper-heading",
    "barn",
    "barn-heading",
    "random",
    "dynabarn",
    "barn-real",
    "fleet",
    "robots",
    "crowd-tune",
    "crowd",
)
SEEDED_SUITES = ("random", "fleet", "paper-heading", "barn-heading")
"""The suites whose worlds (or goals) are drawn from --seed."""
WORLD_SUFFIXES = (".yaml", ".yml")


class SuiteError(ValueError):
    """A suite name that is neither known nor a folder of world files, or an empty folder."""


@dataclass(frozen=True, eq=False)
class Case:
    """One world of a suite and its reference (None where there is none)."""

    name: str
    world: World
    reference_length: float | None = None
    optimal_time: float | None = None  # BARN's OT = reference length / 2 m/s
    reference_path: FloatArray = field(default_factory=lambda: np.empty((0, 2)))
    group: str | None = None  # reported apart: DynaBARN's level, the fleets' kind
    seed: int = 0  # of the run's noise (laser, odometry)


def _with_grid_reference(name: str, world: World) -> Case:
    """The case with the shortest grid path to the goal region (a run ends within tolerance)."""
    found = shortest_path(world)
    if found is None:
        return Case(name, world)
    length, path = found
    return Case(
        name, world, reference_length=max(length - world.goal_tolerance, 0.0), reference_path=path
    )


def folder_suite(folder: str | Path) -> list[Case]:
    """Every world file (*.yaml) in `folder`, sorted by name, with its grid reference."""
    directory = Path(folder)
    if not directory.is_dir():
        raise SuiteError(f"{folder}: not a known suite ({', '.join(NAMED_SUITES)}) nor a folder")
    files = sorted(p for p in directory.iterdir() if p.suffix in WORLD_SUFFIXES)
    if not files:
        raise SuiteError(f"{folder}: holds no world file (*.yaml)")
    return [_with_grid_reference(path.stem, load_world(path)) for path in files]


def paper_suite() -> list[Case]:
    """The worlds of the paper's Section 7 shipped in worlds/."""
    cases = []
    for name in PAPER_WORLDS:
        path = WORLDS_DIR / f"{name}.yaml"
        if not path.is_file():
            raise SuiteError(f"{path}: paper world missing")
        cases.append(_with_grid_reference(name, load_world(path)))
    return cases


def barn_suite(indices: Sequence[int] | None = None) -> list[Case]:
    """The BARN worlds (all 300 by default) with the challenge's reference and OT."""
    cases = []
    for index in range(barn.WORLD_COUNT) if indices is None else indices:
        ref = barn.reference(index)
        cases.append(
            Case(
                f"barn_{index:03d}",
                barn.barn_world(index),
                ref.path_length,
                ref.optimal_time,
                ref.path,
            )
        )
    return cases


HEADING_TOLERANCE = 0.25
"""rad: the heading suites' goal_yaw_tolerance (Nav2's yaw_goal_tolerance default)."""
PAPER_HEADINGS = 4
"""Goal headings drawn per paper world."""


def with_goal_heading(case: Case, yaw: float, name: str) -> Case:
    """The case with its robot's goal asked at heading `yaw` (rad), success counted with it
    within HEADING_TOLERANCE (the navigator is built with that tolerance too)."""
    world = case.world
    spec = world.robots[0]
    assert spec.goal is not None and spec.goal_track is None, "a fixed goal to turn"
    goal = dataclasses.replace(spec.goal, yaw=yaw)
    robots = (dataclasses.replace(spec, goal=goal), *world.robots[1:])
    headed = dataclasses.replace(
        world, robots=robots, goal_yaw_tolerance=HEADING_TOLERANCE, source=f"{world.source} {name}"
    )
    return dataclasses.replace(case, name=name, world=headed)


def _headings(seed: int, count: int) -> FloatArray:
    """`count` goal headings uniform in [-pi, pi), drawn from `seed`."""
    headings: FloatArray = np.random.default_rng(seed).uniform(-math.pi, math.pi, size=count)
    return headings


def paper_heading_suite(seed: int = 0, per_world: int = PAPER_HEADINGS) -> list[Case]:
    """Every paper world `per_world` times, each with a goal heading drawn from `seed`."""
    cases = paper_suite()
    headings = _headings(seed, len(cases) * per_world).reshape(len(cases), per_world)
    return [
        with_goal_heading(case, float(yaw), f"{case.name}_yaw{index}")
        for case, row in zip(cases, headings, strict=True)
        for index, yaw in enumerate(row)
    ]


def barn_heading_suite(seed: int = 0, indices: Sequence[int] | None = None) -> list[Case]:
    """The BARN worlds, each goal with a heading drawn from `seed` (BARN's reference and OT)."""
    cases = barn_suite(indices)
    headings = _headings(seed, barn.WORLD_COUNT)
    chosen = range(barn.WORLD_COUNT) if indices is None else indices
    return [
        with_goal_heading(case, float(headings[index]), case.name)
        for index, case in zip(chosen, cases, strict=True)
    ]


# Random worlds: (kind, obstacle area fraction) and how many of each.
RANDOM_DENSITIES = (
    ("forest", 0.06),
    ("forest", 0.12),
    ("forest", 0.18),
    ("clutter", 0.06),
    ("clutter", 0.12),
    ("clutter", 0.18),
)
RANDOM_PER_DENSITY = 10
RANDOM_FIELD = (2.0, 12.0, -4.0, 4.0)  # x_lo, x_hi, y_lo, y_hi of the obstacle field (m)
RANDOM_START = Pose2D(0.0, 0.0, 0.0)
RANDOM_GOAL = Goal(14.0, 0.0)
RANDOM_LIMITS = Limits(v_max=1.0, w_max=2.0, a_max=2.0, alpha_max=4.0)
RANDOM_LASER = LaserSpec(beams=360, fov=2.0 * math.pi, range_min=0.05, range_max=8.0, rate=20.0)
RANDOM_TIMEOUT = 60.0
RANDOM_CLEAR = 0.8  # m kept free around start and goal beyond the robot's radius


def _box(rng: np.random.Generator, centre: FloatArray) -> FloatArray:
    half = rng.uniform(0.15, 0.6, size=2)
    angle = rng.uniform(0.0, math.pi)
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]) * half
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return np.asarray(centre + corners @ rotation.T, dtype=np.float64)


def random_world(kind: str, density: float, seed: int) -> World:
    """A seeded random world: a `forest` of circles or a `clutter` of circles and boxes covering
    about `density` of the field RANDOM_FIELD, the robot crossing it from RANDOM_START to
    RANDOM_GOAL (start heading random). Start and goal are kept clear."""
    rng = np.random.default_rng(seed)
    x_lo, x_hi, y_lo, y_hi = RANDOM_FIELD
    area = (x_hi - x_lo) * (y_hi - y_lo) * density
    circles: list[tuple[float, float, float]] = []
    polygons: list[FloatArray] = []
    covered = 0.0
    keep_clear = np.array([[RANDOM_START.x, RANDOM_START.y], [RANDOM_GOAL.x, RANDOM_GOAL.y]])
    while covered < area:
        centre = rng.uniform((x_lo, y_lo), (x_hi, y_hi))
        if kind == "clutter" and rng.random() < 0.5:
            box = _box(rng, centre)
            reach = float(np.max(np.hypot(*(box - centre).T)))
            if np.min(np.hypot(*(keep_clear - centre).T)) < reach + 0.25 + RANDOM_CLEAR:
                continue
            polygons.append(box)
            edges = np.roll(box, -1, axis=0) - box
            covered += abs(float(edges[0, 0] * edges[1, 1] - edges[0, 1] * edges[1, 0]))
            continue
        radius = rng.uniform(0.1, 0.5) if kind == "forest" else rng.uniform(0.1, 0.3)
        if np.min(np.hypot(*(keep_clear - centre).T)) < radius + 0.25 + RANDOM_CLEAR:
            continue
        circles.append((float(centre[0]), float(centre[1]), radius))
        covered += math.pi * radius * radius
    yaw = float(rng.uniform(-math.pi, math.pi))
    robot = RobotSpec(
        pose=Pose2D(RANDOM_START.x, RANDOM_START.y, yaw), radius=0.25, goal=RANDOM_GOAL
    )
    return World(
        robots=(robot,),
        laser=RANDOM_LASER,
        limits=RANDOM_LIMITS,
        timeout=RANDOM_TIMEOUT,
        goal_tolerance=0.25,
        circles=np.array(circles, dtype=np.float64).reshape(-1, 3),
        polygons=tuple(polygons),
        source=f"<random {kind} {density} seed {seed}>",
    )


def random_suite(seed: int = 0, per_density: int = RANDOM_PER_DENSITY) -> list[Case]:
    """`per_density` solvable worlds of every RANDOM_DENSITIES entry, seeded from `seed`.

    A world whose goal the disc cannot reach (no grid path) is replaced by the next seed.
    """
    cases = []
    for group, (kind, density) in enumerate(RANDOM_DENSITIES):
        attempt = 0
        made = 0
        while made < per_density:
            world_seed = seed * 1_000_003 + group * 10_007 + attempt
            attempt += 1
            world = random_world(kind, density, world_seed)
            case = _with_grid_reference(f"{kind}_{round(density * 100):02d}_{made:02d}", world)
            if case.reference_length is None:
                continue
            cases.append(case)
            made += 1
    return cases


def dynabarn_suite(indices: Sequence[int] | None = None) -> list[Case]:
    """The DynaBARN worlds (all 60 by default), grouped by level, with the task's OT."""
    ot = dynabarn.optimal_time()
    return [
        Case(
            f"dynabarn_{index:02d}",
            dynabarn.dynabarn_world(index),
            reference_length=DYNABARN_PATH_LENGTH,
            optimal_time=ot,
            group=dynabarn.level(index),
        )
        for index in (range(dynabarn.WORLD_COUNT) if indices is None else indices)
    ]


DYNABARN_PATH_LENGTH = 20.0  # m: the task's optimal path (start to goal, less nothing)

# BARN on a real robot: a base that answers 0.1 s late through a 0.1 s lag, brakes at 2 m/s^2,
# a Hokuyo UST-10LX's +-40 mm (noise_std 0.02 m), and odometry that drifts.
REAL_LIMITS = Limits(v_max=barn.V_MAX, w_max=barn.W_MAX, a_max=2.0, alpha_max=6.0)
REAL_LASER_NOISE = 0.02
REAL_DYNAMICS = Dynamics(
    command_latency=0.1, response_time=0.1, odometry_noise_v=0.02, odometry_noise_w=0.02
)


def barn_real_world(index: int) -> World:
    """BARN world `index` on the real robot (REAL_LIMITS, laser noise, REAL_DYNAMICS)."""
    world = barn.barn_world(index)
    return dataclasses.replace(
        world,
        limits=REAL_LIMITS,
        laser=dataclasses.replace(world.laser, noise_std=REAL_LASER_NOISE),
        dynamics=REAL_DYNAMICS,
        source=f"barn-real/world_{index}",
    )


def barn_real_suite(indices: Sequence[int] | None = None) -> list[Case]:
    """The BARN worlds on the real robot, BARN's reference and OT; each world's noise seeded
    by its index."""
    return [
        dataclasses.replace(case, world=barn_real_world(index), seed=index)
        for index, case in zip(
            range(barn.WORLD_COUNT) if indices is None else indices,
            barn_suite(indices),
            strict=True,
        )
    ]


# Fleets: robots swapping places across a circle, and two streams crossing a corridor.
FLEET_SIZES = (2, 4, 8)
FLEET_PER_KIND = 5
FLEET_CIRCLE_RADIUS = 4.0
FLEET_ROBOT_RADIUS = 0.25
FLEET_LIMITS = Limits(v_max=1.0, w_max=2.0, a_max=2.0, alpha_max=4.0)
FLEET_LASER = LaserSpec(beams=360, fov=2.0 * math.pi, range_min=0.05, range_max=8.0, rate=20.0)
FLEET_TIMEOUT = 60.0
CORRIDOR_HALF_LENGTH = 8.0
CORRIDOR_HALF_WIDTH = 2.0
CORRIDOR_WALL = 0.2
CORRIDOR_STREAM = (-7.0, -5.8, -4.6)  # x of one stream's robots, the last one leading


def swap_world(count: int, seed: int) -> World:
    """`count` robots evenly around a circle of FLEET_CIRCLE_RADIUS (a seeded turn of the
    ring, each angle and heading jittered), each going to the point opposite its start."""
    rng = np.random.default_rng(seed)
    offset = rng.uniform(0.0, 2.0 * math.pi)
    spacing = 2.0 * math.pi / count
    robots = []
    for index in range(count):
        angle = offset + spacing * index + rng.uniform(-0.1, 0.1) * min(spacing, 1.0)
        x, y = FLEET_CIRCLE_RADIUS * math.cos(angle), FLEET_CIRCLE_RADIUS * math.sin(angle)
        yaw = math.atan2(-y, -x) + rng.normal(0.0, 0.2)
        robots.append(
            RobotSpec(
                name=f"r{index + 1}",
                pose=Pose2D(x, y, yaw),
                radius=FLEET_ROBOT_RADIUS,
                goal=Goal(-x, -y),
            )
        )
    return _fleet_world(tuple(robots), (), f"<fleet swap {count} seed {seed}>")


def corridor_world(seed: int) -> World:
    """Two streams of three robots entering a closed corridor (16 m x 4 m) from either end,
    each robot bound for the far end (the leader the farthest), lateral places seeded."""
    rng = np.random.default_rng(seed)
    robots = []
    for stream, direction in (("a", 1.0), ("b", -1.0)):
        for index, x in enumerate(CORRIDOR_STREAM):
            start_y, goal_y = rng.uniform(-1.2, 1.2, size=2)
            goal_x = -CORRIDOR_STREAM[len(CORRIDOR_STREAM) - 1 - index]
            robots.append(
                RobotSpec(
                    name=f"{stream}{index + 1}",
                    pose=Pose2D(direction * x, start_y, 0.0 if direction > 0 else math.pi),
                    radius=FLEET_ROBOT_RADIUS,
                    goal=Goal(direction * goal_x, goal_y),
                )
            )
    length, width, wall = CORRIDOR_HALF_LENGTH, CORRIDOR_HALF_WIDTH, CORRIDOR_WALL
    walls = (
        _rectangle(-length - wall, length + wall, width, width + wall),
        _rectangle(-length - wall, length + wall, -width - wall, -width),
        _rectangle(length, length + wall, -width, width),
        _rectangle(-length - wall, -length, -width, width),
    )
    return _fleet_world(tuple(robots), walls, f"<fleet corridor seed {seed}>")


def _rectangle(x0: float, x1: float, y0: float, y1: float) -> FloatArray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def _fleet_world(
    robots: tuple[RobotSpec, ...], polygons: tuple[FloatArray, ...], source: str
) -> World:
    return World(
        robots=robots,
        laser=FLEET_LASER,
        limits=FLEET_LIMITS,
        timeout=FLEET_TIMEOUT,
        goal_tolerance=0.25,
        polygons=polygons,
        source=source,
    )


def fleet_suite(seed: int = 0, per_kind: int = FLEET_PER_KIND) -> list[Case]:
    """`per_kind` seeded worlds of every swap size and of the corridor, grouped by kind."""
    cases = []
    for count in FLEET_SIZES:
        for index in range(per_kind):
            world = swap_world(count, seed * 1_000_003 + count * 10_007 + index)
            cases.append(Case(f"swap{count}_{index:02d}", world, group=f"swap {count}"))
    for index in range(per_kind):
        world = corridor_world(seed * 1_000_003 + 99 * 10_007 + index)
        cases.append(Case(f"corridor_{index:02d}", world, group="corridor"))
    return cases


def crowd_suite(half: str, per_kind: int = crowd.PER_KIND) -> list[Case]:
    """`per_kind` seeded crowd worlds of every kind (pronav_bench.crowd) of `half`:
    "crowd-tune" to tune on, "crowd" held out; grouped by kind, each run's noise seeded by its
    world's seed, with the grid reference."""
    cases = []
    open_hall: Case | None = None  # the reference of the hall without walls or pillars inside
    for kind in crowd.KINDS:
        for index in range(per_kind):
            seed = crowd.world_seed(half, kind, index)
            world = crowd.crowd_world(kind, seed)
            name = f"{kind}_{index:02d}"
            if kind in crowd.OPEN_HALL_KINDS and open_hall is not None:
                case = dataclasses.replace(open_hall, name=name, world=world)
            else:
                case = _with_grid_reference(name, world)
                if kind in crowd.OPEN_HALL_KINDS:
                    open_hall = case
            cases.append(dataclasses.replace(case, group=kind, seed=seed))
    return cases


# The robot presets (config/robots/, their robots in worlds/robots/): BARN fields scaled to
# each robot's disc, and a hall of walking people.
ROBOT_PRESETS = ("turtlebot3_burger", "turtlebot3_waffle_pi", "turtlebot4", "jackal")
ROBOT_WORLDS = WORLDS_DIR / "robots"
ROBOT_FIELDS = tuple(range(0, barn.WORLD_COUNT, 15))  # 20 BARN worlds of every difficulty
ROBOT_HALLS = 10  # seeded halls per robot
HALL_HALF_LENGTH = 6.0  # m: the hall is 12 m x 5 m inside, the robot crosses 10 m of it
HALL_HALF_WIDTH = 2.5
HALL_WALL = 0.2
HALL_PEOPLE = 6
PERSON_RADII = (0.2, 0.35)  # m: a person's disc
PERSON_SPEEDS = (0.4, 1.3)  # m/s: walking
HALL_CLEAR = 1.0  # m kept free of people around the robot's start at t = 0, beyond its radius


def preset_robot(name: str) -> World:
    """The robot of preset `name` as its world worlds/robots/NAME.yaml gives it."""
    return load_world(ROBOT_WORLDS / f"{name}.yaml")


def _robot_timeout(length: float, robot: World) -> float:
    """Sim seconds for a run of `length` metres: six times the time at full speed, and 60 s."""
    return 60.0 + 6.0 * length / robot.limits.v_max


def field_scale(robot: World) -> float:
    """How much smaller than BARN's a preset's fields are: its inflated disc over BARN's."""
    margin = NavigatorConfig().safety_margin
    return (robot.robot().radius + margin) / (barn.ROBOT_RADIUS + margin)


def robot_field(name: str, index: int) -> World:
    """BARN world `index` scaled by the preset's disc as the navigator inflates it (radius +
    safety_margin) over BARN's Jackal's (cylinders, start and goal: the gaps keep their size
    relative to the inflated disc), driven by the preset's robot."""
    robot = preset_robot(name)
    spec = robot.robot()
    scale = field_scale(robot)
    field = barn.barn_world(index)
    start, goal = barn.START, barn.GOAL
    return dataclasses.replace(
        robot,
        robots=(
            RobotSpec(
                name=spec.name,
                pose=Pose2D(scale * start.x, scale * start.y, start.yaw),
                radius=spec.radius,
                goal=Goal(scale * goal.x, scale * goal.y),
            ),
        ),
        circles=scale * field.circles,
        polygons=(),
        moving_circles=(),
        timeout=_robot_timeout(scale * math.hypot(goal.x - start.x, goal.y - start.y), robot),
        source=f"robots/{name}/barn_{index:03d}",
    )


def _walk(rng: np.random.Generator, across: bool) -> Track:
    """A person walking to and fro in a straight line across the hall or along it, forever,
    from a seeded point of the line toward a seeded end."""
    speed = rng.uniform(*PERSON_SPEEDS)
    if across:
        x = rng.uniform(-HALL_HALF_LENGTH + 1.5, HALL_HALF_LENGTH - 1.5)
        a, b = np.array([x, -HALL_HALF_WIDTH + 0.4]), np.array([x, HALL_HALF_WIDTH - 0.4])
    else:
        y = rng.uniform(-HALL_HALF_WIDTH + 0.5, HALL_HALF_WIDTH - 0.5)
        a, b = np.array([-HALL_HALF_LENGTH + 0.5, y]), np.array([HALL_HALF_LENGTH - 0.5, y])
    if rng.random() < 0.5:
        a, b = b, a
    here = a + rng.uniform(0.0, 1.0) * (b - a)
    points = np.array([here, b, a, here])
    legs = np.linalg.norm(np.diff(points, axis=0), axis=1) / speed
    return Track(np.concatenate(([0.0], np.cumsum(np.maximum(legs, 1e-3)))), points, "loop")


def robot_hall(name: str, seed: int) -> World:
    """A closed hall (12 m x 5 m) with HALL_PEOPLE people walking to and fro, and a preset's robot.

    Half walk across the hall and half along it (discs of PERSON_RADII at PERSON_SPEEDS,
    seeded). The preset's robot crosses 10 m of it from one end to the other. People do not
    give way to the robot.
    """
    robot = preset_robot(name)
    spec = robot.robot()
    rng = np.random.default_rng(seed)
    start = np.array([-HALL_HALF_LENGTH + 1.0, 0.0])
    people: list[MovingCircle] = []
    while len(people) < HALL_PEOPLE:
        track = _walk(rng, across=len(people) % 2 == 0)
        radius = float(rng.uniform(*PERSON_RADII))
        if math.dist(track.at(0.0), start) < spec.radius + radius + HALL_CLEAR:
            continue
        people.append(MovingCircle(radius, track))
    length, width, wall = HALL_HALF_LENGTH, HALL_HALF_WIDTH, HALL_WALL
    walls = (
        _rectangle(-length - wall, length + wall, width, width + wall),
        _rectangle(-length - wall, length + wall, -width - wall, -width),
        _rectangle(length, length + wall, -width, width),
        _rectangle(-length - wall, -length, -width, width),
    )
    return dataclasses.replace(
        robot,
        robots=(
            RobotSpec(
                name=spec.name,
                pose=Pose2D(float(start[0]), 0.0, 0.0),
                radius=spec.radius,
                goal=Goal(HALL_HALF_LENGTH - 1.0, 0.0),
            ),
        ),
        circles=np.empty((0, 3)),
        polygons=walls,
        moving_circles=tuple(people),
        timeout=_robot_timeout(2.0 * HALL_HALF_LENGTH - 2.0, robot),
        source=f"robots/{name}/hall seed {seed}",
    )


def robots_suite(seed: int = 0) -> list[Case]:
    """Every preset's robot on ROBOT_FIELDS (BARN's reference scaled) and in ROBOT_HALLS halls
    (seeded from `seed`), grouped by robot and kind; each run's noise seeded by its case."""
    cases = []
    for number, name in enumerate(ROBOT_PRESETS):
        for index in ROBOT_FIELDS:
            world = robot_field(name, index)
            scale = field_scale(world)
            ref = barn.reference(index)
            cases.append(
                Case(
                    f"{name}_barn_{index:03d}",
                    world,
                    reference_length=scale * ref.path_length,
                    reference_path=scale * ref.path,
                    group=f"{name} fields",
                    seed=index,
                )
            )
        for hall in range(ROBOT_HALLS):
            case_seed = seed * 1_000_003 + number * 10_007 + hall
            world = robot_hall(name, case_seed)
            cases.append(
                dataclasses.replace(
                    _with_grid_reference(f"{name}_hall_{hall:02d}", world),
                    group=f"{name} people",
                    seed=case_seed,
                )
            )
    return cases


def load_suite(name: str, *, seed: int = 0) -> list[Case]:
    """The suite `name` (NAMED_SUITES) or every world file of the folder `name`."""
    if name == "paper":
        return paper_suite()
    if name == "paper-heading":
        return paper_heading_suite(seed)
    if name == "barn":
        return barn_suite()
    if name == "barn-heading":
        return barn_heading_suite(seed)
    if name == "random":
        return random_suite(seed)
    if name == "dynabarn":
        return dynabarn_suite()
    if name == "barn-real":
        return barn_real_suite()
    if name == "fleet":
        return fleet_suite(seed)
    if name in crowd.HALVES:
        return crowd_suite(name)
    if name == "robots":
        return robots_suite(seed)
    try:
        return folder_suite(name)
    except WorldFileError as error:
        raise SuiteError(str(error)) from None
