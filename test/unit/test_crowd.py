"""Crowds: the issue's reduced case, one world of every kind of the crowd suite, and the suite's
worlds themselves (people-sized, seeded, two halves that share no seed).

Closed loops in the simulator's engine; the navigator sees the people only through its scans.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pronav_bench import crowd
from pronav_bench.suites import NAMED_SUITES
from pronav_core.controllers import CONTROLLERS
from sim_node.episode import run_episode
from sim_node.world import World, world_from_dict

# The issue's reduced case: one person crossing the robot's line at 0.76 m/s, another walking
# the same way 1.2 m to the side; before the moving tracks' manoeuvres entered the safety
# layer the robot drove into the crossing one at 1.1 m/s after 2.5 s, at fault.
REDUCED_CASE = {
    "robot": {"x": 1.0, "y": 4.0, "yaw": 0.0, "radius": 0.25},
    "goal": {"x": 13.0, "y": 4.0},
    "laser": {
        "beams": 1081,
        "fov": 4.712389,
        "range_min": 0.05,
        "range_max": 10.0,
        "rate": 20.0,
        "noise_std": 0.01,
    },
    "limits": {"v_max": 1.2, "w_max": 2.5, "a_max": 1.5, "alpha_max": 4.0},
    "dynamics": {"command_latency": 0.05, "response_time": 0.05},
    "timeout": 60.0,
    "goal_tolerance": 0.3,
    "obstacles": [
        {
            "type": "circle",
            "radius": 0.312,
            "keyframes": [
                [0.0, 3.712, 6.229],
                [7.384, 3.037, 0.612],
                [16.292, 3.852, 7.388],
                [17.815, 3.712, 6.229],
            ],
            "loop": True,
        },
        {
            "type": "circle",
            "radius": 0.3,
            "keyframes": [[0.0, 2.922, 5.123], [9.764, 13.16, 6.333], [19.5, 2.922, 5.123]],
            "loop": True,
        },
    ],
}


def _run(world: World, controller: str, seed: int = 0):  # type: ignore[no-untyped-def]
    factory = CONTROLLERS[controller]
    return run_episode(world, lambda spec: factory(world.robot_limits(spec)), seed=seed)


@pytest.mark.parametrize("controller", ["pronav-family", "pronav-paper"])
def test_the_issues_reduced_case_is_crossed_without_touching_anyone(controller: str) -> None:
    world = world_from_dict(REDUCED_CASE, "issue 28")
    for seed in (0, 1):
        result = _run(world, controller, seed)
        assert result.success and not result.collision, result.collision_event


@pytest.mark.parametrize("kind", crowd.KINDS)
def test_a_world_of_every_crowd_kind_sees_no_contact_that_is_the_robots_fault(kind: str) -> None:
    """The first tuning world of each kind: the robot may be hit while it stands still (the
    people ignore it), never while it moves toward someone."""
    seed = crowd.world_seed("crowd-tune", kind, 0)
    result = _run(crowd.crowd_world(kind, seed), "pronav-family", seed)
    assert not result.collision_at_fault, result.collision_event


def test_crowd_worlds_hold_people_sized_walkers_and_a_late_noisy_base() -> None:
    for kind in crowd.KINDS:
        for index in range(3):
            world = crowd.crowd_world(kind, crowd.world_seed("crowd", kind, index))
            assert world.moving_circles
            for person in world.moving_circles:
                assert crowd.PERSON_RADII[0] <= person.radius <= crowd.PERSON_RADII[1]
                speeds = np.hypot(*np.diff(person.track.points, axis=0).T) / np.diff(
                    person.track.times
                )
                walking = speeds[speeds > 0.0]  # pauses stand still
                assert np.all(walking >= crowd.PERSON_SPEEDS[0] - 1e-9)
                assert np.all(walking <= crowd.PERSON_SPEEDS[1] + 1e-9)
                assert person.track.end == "loop"
                np.testing.assert_allclose(person.track.points[0], person.track.points[-1])
            assert 0.05 <= world.dynamics.command_latency <= 0.1
            assert 0.05 <= world.dynamics.response_time <= 0.1
            assert world.dynamics.noisy_odometry and world.laser.noise_std > 0.0


def test_crowd_worlds_come_from_their_seeds_and_the_halves_share_none() -> None:
    first = crowd.crowd_world("groups", 7)
    again = crowd.crowd_world("groups", 7)
    assert len(first.moving_circles) == len(again.moving_circles)
    for a, b in zip(first.moving_circles, again.moving_circles, strict=True):
        np.testing.assert_array_equal(a.track.points, b.track.points)
    seeds = {
        half: {
            crowd.world_seed(half, kind, index)
            for kind in crowd.KINDS
            for index in range(crowd.PER_KIND)
        }
        for half in crowd.HALVES
    }
    assert all(len(found) == len(crowd.KINDS) * crowd.PER_KIND for found in seeds.values())
    assert not seeds["crowd"] & seeds["crowd-tune"]
    assert 2 * len(crowd.KINDS) * crowd.PER_KIND >= 200
    assert set(crowd.HALVES) <= set(NAMED_SUITES)


def test_nobody_walks_into_the_robot_before_it_can_move() -> None:
    start = np.array([crowd.ROBOT_START.x, crowd.ROBOT_START.y])
    for kind in crowd.KINDS:
        world = crowd.crowd_world(kind, crowd.world_seed("crowd-tune", kind, 1))
        for person in world.moving_circles:
            for t in np.linspace(0.0, crowd.START_TIME, 11):
                assert math.dist(person.track.at(float(t)), start) >= crowd.START_CLEAR - 1e-9


def test_an_unknown_crowd_kind_or_half_is_refused() -> None:
    with pytest.raises(ValueError, match="crowd kind"):
        crowd.crowd_world("stampede", 0)
    with pytest.raises(ValueError, match="crowd half"):
        crowd.world_seed("crowd-test", "groups", 0)
