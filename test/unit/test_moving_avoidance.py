"""The navigator among moving obstacles: it waits for a crossing one, keeps right of an oncoming
one, leaves no trail of a moving one in its memory, and avoids them in paper mode too.

Closed loops in the simulator's engine (`sim_node.episode`), the obstacles moving as the world
files say; the navigator sees them only through its scans (the tracker), never their truth.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from moving_scenes import known_obstacles

from pronav_core.compiled import record
from pronav_core.navigation.avoidance import AvoidanceContext, Guidance, PaperAvoidance
from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.family import _BANDS, _TIMING
from pronav_core.navigation.family import _free_until as timed_free_until
from pronav_core.navigation.family import _meets_on_the_right as meets_on_the_right
from pronav_core.navigation.family import _timed_closest as timed_closest
from pronav_core.navigation.family import _timed_measures as timed_measures
from pronav_core.navigation.guidance import LawParameters
from pronav_core.navigation.moving import (
    MovingObstacles,
    on_relative_collision_course,
    timed_clearance,
)
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.scan_processing import scan_obstacles
from pronav_core.types import Goal, Observation, Pose2D, Scan, StepResult, Velocity
from sim_node.engine import Engine
from sim_node.episode import run_episode
from sim_node.world import World, world_from_dict

CONFIG = NavigatorConfig(
    linear_speed=1.0,
    max_angular_speed=2.0,
    max_linear_accel=2.0,
    max_angular_accel=4.0,
    robot_radius=0.25,
)


def world(obstacles: list[dict[str, object]], goal: tuple[float, float] = (10.0, 0.0)) -> World:
    return world_from_dict(
        {
            "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.25},
            "goal": {"x": goal[0], "y": goal[1]},
            "laser": {"beams": 541, "fov": 4.71238898038469, "range_max": 10.0, "rate": 20.0},
            "limits": {"v_max": 1.0, "w_max": 2.0, "a_max": 2.0, "alpha_max": 4.0},
            "timeout": 40.0,
            "obstacles": obstacles,
        },
        "test",
    )


# a person walking across the robot's way at x = 4, reaching it when the robot would
CROSSING = {"type": "circle", "radius": 0.3, "keyframes": [[0.0, 4.0, -4.5], [9.0, 4.0, 4.5]]}


def test_a_crossing_obstacle_is_waited_for_and_passed_behind() -> None:
    scene = world([CROSSING])
    engine = Engine(scene)
    samples: list[tuple[float, float, float]] = []

    def record(observation: Observation, result: StepResult) -> None:
        samples.append((observation.time, observation.pose.x, observation.pose.y))

    result = run_episode(scene, Navigator(CONFIG), on_step=record)
    assert result.success and not result.collision
    times = np.array([t for t, _, _ in samples])
    xs = np.array([x for _, x, _ in samples])
    crossing_at = float(times[np.argmax(xs >= 4.0)])  # when the robot crossed the person's line
    person_y = -4.5 + crossing_at  # the person walks up at 1 m/s
    assert person_y > 0.25 + 0.3  # it crossed after the person had passed, not through them
    straight = run_episode(scene, Navigator(dataclasses.replace(CONFIG, moving_obstacles=False)))
    assert straight.collision or straight.time < result.time  # the wait was needed, and cost time
    del engine


# an oncoming person in the middle of a 3 m corridor
CORRIDOR = [
    {"type": "polygon", "points": [[-2, 1.5], [16, 1.5], [16, 1.8], [-2, 1.8]]},
    {"type": "polygon", "points": [[-2, -1.8], [16, -1.8], [16, -1.5], [-2, -1.5]]},
]
ONCOMING = {"type": "circle", "radius": 0.3, "keyframes": [[0.0, 13.0, 0.1], [16.0, -3.0, 0.1]]}


def test_an_oncoming_obstacle_in_a_corridor_is_passed_keeping_right() -> None:
    scene = world([*CORRIDOR, ONCOMING], goal=(14.0, 0.0))
    passing: list[float] = []

    def record(observation: Observation, result: StepResult) -> None:
        person_x = 13.0 - observation.time
        if abs(person_x - observation.pose.x) < 0.3:
            passing.append(observation.pose.y - 0.1)  # the robot's side of the person

    result = run_episode(scene, Navigator(CONFIG), on_step=record)
    assert result.success and not result.collision
    assert passing and max(passing) < -0.3  # it passed with the person on its left


def test_a_moving_obstacle_leaves_no_trail_in_the_static_memory() -> None:
    """The navigation function's memory remembers what stands still; a person who walked
    across in front of the robot is not remembered where it was."""
    scene = world([CROSSING])
    navigator = Navigator(CONFIG)
    result = run_episode(scene, navigator)
    assert result.success
    family = navigator._avoidance
    memory = family._memory
    line = memory.occupied(result.time, (4.0 - memory.cell * 2, -4.0), 2 * round(4.0 / memory.cell))
    assert not line.any()


def test_the_papers_mode_takes_the_cone_in_the_moving_obstacles_frame() -> None:
    """An obstacle at (3, -2) walking up at 1 m/s: its static cone (LOS -33.7 deg, half angle
    13.7 deg) leaves the heading 0 free, but the robot's velocity relative to it, (1, -1) at
    -45 deg, lies in it: (V1) puts the robot on a collision course, and the paper's mode takes
    an intermediary goal in a direction free in the obstacle's frame."""
    pose = Pose2D(0.0, 0.0, 0.0)
    law = LawParameters(N=3.0, a=0.0, target=Goal(10.0, 0.0), sigma=0.0)
    empty = Scan(-math.pi, 2.0 * math.pi / 360, 0.05, 10.0, np.full(360, np.inf))
    walker = known_obstacles([(3.0, -2.0)], [(0.0, 1.0)], radius=0.5)
    config = dataclasses.replace(CONFIG, avoidance_mode="paper")

    def guide(moving: MovingObstacles) -> Guidance:
        context = AvoidanceContext(
            pose,
            Velocity(1.0, 0.0),
            Goal(10.0, 0.0),
            law,
            scan_obstacles(empty, pose, config),
            0.0,
            moving,
        )
        return PaperAvoidance(config).guide(context)

    assert not guide(MovingObstacles.none()).avoiding
    avoiding = guide(walker)
    assert avoiding.avoiding
    subgoal = avoiding.law.target
    direction = math.atan2(subgoal.y, subgoal.x)
    contact = on_relative_collision_course(
        np.zeros(2),
        np.array([direction]),
        config.linear_speed,
        walker,
        config.robot_radius + config.safety_margin,
    )
    assert contact[0, 0] > config.active_region / config.linear_speed


@pytest.mark.parametrize("heading", [0.0, math.pi / 2])
def test_static_worlds_see_no_moving_obstacle(heading: float) -> None:
    """Driving past posts and a wall, every track stays still (nothing is predicted to move)."""
    scene = world_from_dict(
        {
            "robot": {"x": 0.0, "y": 0.0, "yaw": heading, "radius": 0.25},
            "goal": {"x": 10.0, "y": 0.0},
            "laser": {"beams": 1081, "fov": 4.71238898038469, "range_max": 10.0, "rate": 40.0},
            "limits": {"v_max": 2.0, "w_max": 3.0, "a_max": 2.0, "alpha_max": 6.0},
            "timeout": 30.0,
            "obstacles": [
                {"type": "circle", "x": 3.0, "y": 1.0, "radius": 0.3},
                {"type": "circle", "x": 6.0, "y": -1.0, "radius": 0.5},
                {"type": "polygon", "points": [[0, 2.5], [12, 2.5], [12, 2.8], [0, 2.8]]},
            ],
        },
        "test",
    )
    moving: list[float] = []

    def record(observation: Observation, result: StepResult) -> None:
        moving.append(float(result.diagnostics.get("moving", 0.0)))

    result = run_episode(
        scene, Navigator(dataclasses.replace(CONFIG, linear_speed=2.0)), on_step=record
    )
    assert result.success
    assert max(moving) == 0.0


def test_the_timed_measures_are_numpys_over_the_points_reached_in_time() -> None:
    """FamilyAvoidance._timed's measures per share and path, compiled, against timed_clearance
    at every point and numpy (the kernels measure only the obstacles that can come within the
    widest margin of a path, and only up to there): contact, the shares of points within the
    margins, the closest point (NaN kept, as numpy's min keeps it), the same bits; and how
    long standing still stays free."""
    rng = np.random.default_rng(5)
    touched = untouched = waits = 0
    for _ in range(300):
        shares, paths, samples = (int(rng.integers(1, 4)), int(rng.integers(1, 40)), 16)
        count = int(rng.integers(1, 12))
        obstacles = MovingObstacles(
            0.4,
            rng.uniform(-5.0, 5.0, (count, 2)),
            rng.uniform(-1.5, 1.5, (count, 2)),
            rng.uniform(0.1, 0.6, count),
            rng.uniform(0.0, 0.1, count),
            rng.uniform(0.0, 0.4, count),
        )
        points = np.cumsum(rng.normal(0.0, 0.25, (paths, samples, 2)), axis=1)
        points[rng.random((paths, samples)) < 0.03] = np.nan
        ahead = np.cumsum(rng.uniform(0.0, 0.4, (shares, paths, samples)), axis=2)
        ahead[rng.random(ahead.shape) < 0.02] = np.nan
        now, horizon, kappa = 0.5, 3.0, 1.5
        timed = timed_clearance(points[None], now + ahead, obstacles, kappa)
        within = ahead <= horizon
        timing = record(_TIMING, now=now, seen_at=obstacles.time, horizon=horizon, kappa=kappa)
        bands = record(_BANDS, contact=0.38, margin=0.35, comfortable=0.65)
        touching, margin, comfort = timed_measures(points, ahead, obstacles.discs, timing, bands)
        np.testing.assert_array_equal(touching, ((timed < 0.38) & within).any(axis=2))
        np.testing.assert_array_equal(margin, ((timed < 0.35) & within).mean(axis=2))
        np.testing.assert_array_equal(comfort, ((timed < 0.65) & within).mean(axis=2))
        closest = timed_closest(points, ahead, obstacles.discs, timing)
        np.testing.assert_array_equal(closest, np.where(within, timed, np.inf).min(axis=2))
        touched, untouched = touched + touching.sum(), untouched + (~touching).sum()
        instants = np.linspace(0.0, horizon, 32)
        instants.flags.writeable = False
        free_until = timed_free_until(instants, obstacles.discs, timing, 0.38)
        at_rest = timed_clearance(np.zeros((32, 2)), now + instants, obstacles, kappa) < 0.38
        assert free_until == (instants[np.argmax(at_rest)] if at_rest.any() else math.inf)
        waits += free_until == math.inf
    assert touched > 1000 and untouched > 1000
    assert 0 < waits < 300


def test_the_keep_right_rule_skips_only_obstacles_too_far_to_meet_a_path() -> None:
    """_meets_on_the_right against the rule worked out over every obstacle, share, path and
    point with numpy (the kernel skips the obstacle-path pairs it can tell never come within
    encounter_distance): the same verdicts, NaN paths included."""
    rng = np.random.default_rng(8)
    for _ in range(200):
        shares, paths, samples, count = 3, int(rng.integers(1, 30)), 16, int(rng.integers(1, 12))
        points = np.cumsum(rng.normal(0.0, 0.25, (paths, samples, 2)), axis=1)
        points[rng.random(paths) < 0.1, 5] = np.nan
        times = np.cumsum(rng.uniform(0.0, 0.3, (shares, paths, samples)), axis=2)
        centres = rng.uniform(-8.0, 8.0, (count, 2))
        velocities = rng.uniform(-2.0, 2.0, (count, 2))
        expected = np.zeros((shares, paths))
        for m in range(count):
            if centres[m] @ velocities[m] >= 0.0:
                continue
            offset = centres[m] + (times - 0.1)[..., None] * velocities[m] - points[None]
            distance = np.hypot(offset[..., 0], offset[..., 1])
            nearest = np.argmin(distance, axis=2)  # the first NaN, as the kernel takes it
            closest = np.take_along_axis(distance, nearest[..., None], axis=2)[..., 0]
            at = np.take_along_axis(offset, nearest[..., None, None], axis=2)[:, :, 0]
            j = np.minimum(nearest, samples - 2)
            rows = np.arange(paths)[None, :]
            move = points[rows, j + 1] - points[rows, j]
            cross = move[..., 0] * at[..., 1] - move[..., 1] * at[..., 0]
            expected[(closest < 1.5) & (cross < 0.0)] = 1.0
        verdict = meets_on_the_right(points, times, 0.1, centres, velocities, 1.5)
        np.testing.assert_array_equal(verdict, expected)
