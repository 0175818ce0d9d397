"""Active evasion: a robot that a person walks at moves out of the way instead of waiting to be hit.

Cases worked by hand on `evade` (robot frame, one track), a property test of the braking
guarantee it keeps, and closed loops in the engine: a person walking straight at the robot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_crowd import REDUCED_CASE

from pronav_core.navigation.config import NavigatorConfig, config_for_robot
from pronav_core.navigation.evasion import (
    EvasionTunables,
    contact_times,
    evade,
    every_track,
    in_sight,
    no_closer,
    steered_motions,
)
from pronav_core.navigation.moving import MovingObstacles, timed_clearance
from pronav_core.navigation.navigator import Navigator, NavigatorTunables
from pronav_core.navigation.safety import (
    SafetyTunables,
    SafetyVerdict,
    Surroundings,
    blocked_motions,
    stopping_motions,
)
from pronav_core.navigation.tracking import TrackedObstacles, TrackingStatus
from pronav_core.types import Command
from sim_node.episode import run_episode
from sim_node.world import World, world_from_dict

CONFIG = NavigatorConfig(
    linear_speed=1.2,
    max_angular_speed=2.5,
    max_linear_accel=1.5,
    max_angular_accel=4.0,
    robot_radius=0.25,
)
SAFETY = SafetyTunables()
EVASION = EvasionTunables()
RADIUS = CONFIG.robot_radius + SAFETY.contact_margin
FOV = (-0.75 * math.pi, 0.75 * math.pi)
AT_REST = Command(0.0, 0.0)
STANDING = SafetyVerdict(AT_REST, True, True)
NO_POINTS = np.empty((0, 2))


def person(x: float, y: float, vx: float, vy: float, radius: float = 0.3) -> MovingObstacles:
    """One tracked person at (x, y) walking at (vx, vy), robot frame, well estimated."""
    return MovingObstacles(
        0.0,
        np.array([[x, y]]),
        np.array([[vx, vy]]),
        np.array([radius]),
        np.array([0.03]),
        np.array([0.05]),
    )


def around(points: np.ndarray, moving: MovingObstacles) -> Surroundings:
    """What the safety layer sees at time 0: the returns and the tracks, robot frame."""
    return Surroundings(points, FOV, 10.0, moving, 0.0)


def evaded(
    moving: MovingObstacles,
    points: np.ndarray = NO_POINTS,
    verdict: SafetyVerdict = STANDING,
    measured: Command = AT_REST,
) -> SafetyVerdict:
    """The evasion's verdict for a robot at the origin facing +x, the goal straight ahead."""
    evasion = evade(verdict, measured, around(points, moving), CONFIG, 0.05, 0.0, SAFETY, EVASION)
    if evasion.verdict is verdict:
        assert evasion.direction is None
    return evasion.verdict


def test_a_robot_at_rest_moves_out_of_the_way_of_a_person_walking_at_it() -> None:
    coming = person(3.0, 0.0, -1.0, 0.0)
    evasion = evade(
        STANDING, AT_REST, around(NO_POINTS, coming), CONFIG, 0.05, 0.0, SAFETY, EVASION
    )
    assert evasion.direction is not None and evasion.verdict.command != AT_REST
    assert abs(evasion.direction) >= math.radians(30.0)  # out of the person's line
    times, poses, _ = steered_motions(
        0.0, 0.0, np.array([evasion.direction]), np.array([CONFIG.linear_speed]), 1.5, CONFIG, 0.04
    )
    rest = np.zeros_like(poses)
    nominal = 0.0  # the prediction itself, not grown
    moved = contact_times(poses, times, coming, 0.0, RADIUS, 4.0, nominal, SAFETY)[0]
    stayed = contact_times(rest, times, coming, 0.0, RADIUS, 4.0, nominal, SAFETY)[0]
    assert stayed < 3.0 and moved == math.inf


def test_nobody_coming_leaves_the_safety_layers_verdict_as_it_is() -> None:
    assert evaded(MovingObstacles.none()) is STANDING
    assert evaded(person(3.0, 0.0, 1.0, 0.0)) is STANDING  # walking away
    assert evaded(person(3.0, 3.0, 0.0, 1.0)) is STANDING  # passing far to the side
    assert evaded(person(8.0, 0.0, -1.0, 0.0)) is STANDING  # beyond the horizon


def test_a_robot_boxed_in_by_walls_stays_where_it_is() -> None:
    around = 0.35  # returns all round, just beyond the disc's reach
    angles = np.linspace(-math.pi, math.pi, 180, endpoint=False)
    box = around * np.column_stack((np.cos(angles), np.sin(angles)))
    assert evaded(person(3.0, 0.0, -1.0, 0.0), points=box) is STANDING


def test_a_robot_on_its_way_evades_only_a_contact_that_is_near() -> None:
    driving = SafetyVerdict(Command(1.0, 0.0), False, False)
    far = person(6.0, 0.0, -1.0, 0.0)  # meets the robot in about 2.5 s
    assert evaded(far, verdict=driving, measured=Command(1.0, 0.0)) is driving
    near = person(2.5, 0.0, -1.0, 0.0)
    assert evaded(near, verdict=driving, measured=Command(1.0, 0.0)) is not driving


def test_evasion_never_plans_into_the_blind_sector_behind_the_laser() -> None:
    behind = np.zeros((1, 10, 3))
    behind[0, :, 0] = np.linspace(0.0, -0.5, 10)
    assert not in_sight(behind, FOV, CONFIG.robot_radius)[0]
    ahead = np.zeros((1, 10, 3))
    ahead[0, :, 0] = np.linspace(0.0, 0.5, 10)
    assert in_sight(ahead, FOV, CONFIG.robot_radius)[0]
    coming_from_ahead = person(3.0, 0.0, -1.2, 0.0)
    assert evaded(coming_from_ahead).command.v >= 0.0


@settings(max_examples=150, deadline=None)
@given(
    st.floats(1.0, 4.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.3, 1.5),
    st.floats(-0.6, 0.6),
    st.floats(0.3, 2.0),
    st.floats(-math.pi, math.pi),
)
def test_an_evasion_keeps_the_braking_guarantee(
    distance: float, bearing: float, speed: float, aim: float, wall_distance: float, side: float
) -> None:
    """Any person walking roughly at the robot, a wall anywhere: the evasive command's stop
    after one period reaches no return, and never comes nearer the person's grown prediction
    than braking would where it is inside it."""
    x, y = distance * math.cos(bearing), distance * math.sin(bearing)
    heading = math.atan2(-y, -x) + aim
    coming = person(x, y, speed * math.cos(heading), speed * math.sin(heading))
    normal = np.array([math.cos(side), math.sin(side)])
    along = np.linspace(-3.0, 3.0, 61)[:, None] * np.array([-normal[1], normal[0]])
    points = wall_distance * normal + along
    verdict = evaded(coming, points=points)
    if verdict is STANDING:
        return
    commands = np.array([[verdict.command.v, verdict.command.w], [0.0, 0.0]])
    times, poses = stopping_motions(
        0.0, 0.0, commands, 0.05, CONFIG.max_linear_accel, CONFIG.max_angular_accel, SAFETY.substep
    )
    none = MovingObstacles.none()
    assert not blocked_motions(poses[:1], times, points, none, 0.0, RADIUS, SAFETY)[0]
    clearance = timed_clearance(poses[..., :2], times[None, :], coming, SAFETY.prediction_sigmas)
    grown = RADIUS + 0.5 * SAFETY.obstacle_accel * times**2
    assert np.all((clearance[0] >= grown) | (clearance[0] >= clearance[1] - 1e-9))


def people(*each: MovingObstacles) -> MovingObstacles:
    """Several tracked people together."""
    return MovingObstacles(
        0.0,
        np.vstack([one.centres for one in each]),
        np.vstack([one.velocities for one in each]),
        np.concatenate([one.radii for one in each]),
        np.concatenate([one.position_sigmas for one in each]),
        np.concatenate([one.velocity_sigmas for one in each]),
    )


def test_moving_away_from_one_person_may_not_bring_the_robot_into_another() -> None:
    """Sidestepping a person who walks at the robot, toward one who stands: farther from the
    nearest all along, but nearer the one standing than braking would leave it."""
    times = np.linspace(0.0, 1.2, 31)
    sidestep = np.zeros((2, times.size, 3))  # the motion, then the safety layer's own stop
    sidestep[0, :, 1] = -0.5 * times  # to the right at 0.5 m/s
    coming = person(1.2, 0.0, -1.0, 0.0)
    standing = person(0.0, -1.1, 0.0, 0.0)
    alone = no_closer(sidestep, times, NO_POINTS, coming, 0.0, RADIUS, SAFETY)
    assert alone[0]  # away from the one coming: allowed
    assert not no_closer(sidestep, times, NO_POINTS, people(coming, standing), 0.0, RADIUS, SAFETY)[
        0
    ]


def test_a_robot_evading_at_speed_turns_away_from_a_person_standing_beside_its_way() -> None:
    """At 1.1 m/s, a person walking at the robot and one standing ahead on its right: the
    evasion keeps its stop no nearer the standing one than braking, so it turns left."""
    rolling = Command(1.1, 0.0)
    braking = SafetyVerdict(Command(1.025, 0.0), True, True)
    coming, standing = person(2.5, 0.0, -1.2, 0.0), person(0.6, -0.6, 0.0, 0.0)
    unseen = evade(braking, rolling, around(NO_POINTS, coming), CONFIG, 0.05, 0.0, SAFETY, EVASION)
    assert unseen.direction is not None and unseen.direction < 0.0  # right, into the standing one
    evasion = evade(
        braking,
        rolling,
        around(NO_POINTS, people(coming, standing)),
        CONFIG,
        0.05,
        0.0,
        SAFETY,
        EVASION,
        threats=coming,
    )
    assert evasion.direction is not None and evasion.direction > 0.0
    command = evasion.verdict.command
    commands = np.array([[command.v, command.w], [braking.command.v, braking.command.w]])
    times, poses = stopping_motions(
        rolling.v,
        0.0,
        commands,
        0.05,
        CONFIG.max_linear_accel,
        CONFIG.max_angular_accel,
        SAFETY.substep,
    )
    clearance = timed_clearance(poses[..., :2], times[None, :], standing, SAFETY.prediction_sigmas)
    grown = RADIUS + 0.5 * SAFETY.obstacle_accel * times**2
    assert np.all((clearance[0] >= grown) | (clearance[0] >= clearance[1] - 1e-9))


def test_evasion_keeps_its_stop_from_every_track_still_ones_too() -> None:
    """The navigator's moving set leaves out a person standing; evasion's guarantee does not."""
    covariance = np.diag([0.01, 0.01, 0.04, 0.04])
    tracked = TrackedObstacles(
        0.0,
        TrackingStatus.UPDATED,
        np.array([1, 2]),
        np.array([[3.0, 0.0], [0.6, -0.6]]),
        np.array([[-1.2, 0.0], [0.0, 0.0]]),
        np.stack([covariance, covariance]),
        np.array([0.3, 0.3]),
        np.array([True, False]),
        np.array([2.0, 2.0]),
        np.array([20, 20]),
        np.zeros(0, dtype=bool),
    )
    assert len(MovingObstacles.of_tracks(tracked, 0.6, 2.0)) == 1
    every = every_track(tracked)
    assert len(every) == 2
    assert np.allclose(every.centres[1], [0.6, -0.6]) and np.allclose(every.velocities[1], 0.0)
    assert np.allclose(every.position_sigmas, 0.1) and np.allclose(every.velocity_sigmas, 0.2)


def head_on(start: float, speed: float) -> World:
    """The robot at rest at (5, 4) heading for (10, 4); a person from (start, 4) walking
    straight at it along its line at `speed`, on through where it stood."""
    return world_from_dict(
        {
            **REDUCED_CASE,  # the crowd suite's robot, laser and base
            "robot": {"x": 5.0, "y": 4.0, "yaw": 0.0, "radius": 0.25},
            "goal": {"x": 10.0, "y": 4.0},
            "timeout": 30.0,
            "obstacles": [
                {
                    "type": "circle",
                    "radius": 0.3,
                    "keyframes": [[0.0, start, 4.0], [(start + 5.0) / speed, -5.0, 4.0]],
                }
            ],
        },
        "head-on",
    )


HEAD_ON = [(9.0, 1.2), (8.0, 1.0), (10.0, 1.3)]
# Not stepped around: a person at 0.8 m/s from 2.5 m. Evasion waits for a track to be classified
# moving (a still thing's noisy track must not make the robot dodge), which comes too late here.
SLOW_HEAD_ON = (7.5, 0.8)


EVADING = NavigatorTunables(evasion=EvasionTunables(enabled=True))


def _run(world: World, tunables: NavigatorTunables):  # type: ignore[no-untyped-def]
    return run_episode(
        world,
        lambda spec: Navigator(config_for_robot(world.robot_limits(spec), "family"), tunables),
        seed=0,
    )


@pytest.mark.parametrize(("start", "speed"), HEAD_ON)
def test_a_person_walking_straight_at_the_robot_is_stepped_around(
    start: float, speed: float
) -> None:
    result = _run(head_on(start, speed), EVADING)
    assert result.success and not result.collision, result.collision_event


def test_without_evasion_the_robot_waits_and_is_walked_into() -> None:
    """The scenes above are the ones evasion decides: braking alone, most end in a contact,
    none of them the robot's fault."""
    braking = NavigatorTunables()  # evasion is off by default
    results = [_run(head_on(start, speed), braking) for start, speed in [*HEAD_ON, SLOW_HEAD_ON]]
    assert sum(result.collision for result in results) >= 2
    assert not any(result.collision_at_fault for result in results)
