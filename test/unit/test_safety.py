"""The safety layer: a stop within the base's limits, swept along the arc it really drives.

The guarantee (pronav_core.navigation.safety): while the robot moves, every command it sends
keeps a stop at its own limits that reaches no return of the scan. A property test draws scans,
speeds and limits; the other tests are cases worked by hand.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from moving_scenes import known_obstacles

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.moving import MovingObstacles
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.safety import (
    SafetyTunables,
    SafetyVerdict,
    Surroundings,
    TrackGuard,
    blocked_motions,
    safe_command,
    stopping_motions,
)
from pronav_core.navigation.tracking import TrackedObstacles, TrackingStatus
from pronav_core.types import Command, Goal, Observation, Pose2D, Scan, Velocity
from sim_node.episode import run_episode
from sim_node.world import world_from_dict

CONFIG = NavigatorConfig(
    linear_speed=1.0,
    max_angular_speed=2.0,
    max_linear_accel=2.0,
    max_angular_accel=4.0,
    robot_radius=0.25,
)
SAFETY = SafetyTunables()
FOV = (-math.pi, math.pi)
NONE = MovingObstacles.none()
RADIUS = CONFIG.robot_radius + SAFETY.contact_margin


def wall(distance: float, half_width: float = 3.0, count: int = 121) -> np.ndarray:
    """Returns of a wall across the heading at x = distance (robot frame)."""
    return np.column_stack((np.full(count, distance), np.linspace(-half_width, half_width, count)))


def verdict(
    points: np.ndarray,
    wanted: Command,
    measured: Command,
    moving: MovingObstacles = NONE,
    config: NavigatorConfig = CONFIG,
) -> SafetyVerdict:
    surroundings = Surroundings(points, FOV, 10.0, moving, 0.0)
    return safe_command(wanted, measured, surroundings, config, 0.05, SAFETY)


def stop_is_free(
    points: np.ndarray,
    measured: Command,
    command: Command,
    config: NavigatorConfig = CONFIG,
    moving: MovingObstacles = NONE,
) -> bool:
    times, poses = stopping_motions(
        measured.v,
        measured.w,
        np.array([[command.v, command.w]]),
        0.05,
        config.max_linear_accel,
        config.max_angular_accel,
        SAFETY.substep,
    )
    radius = config.robot_radius + SAFETY.contact_margin
    return not bool(blocked_motions(poses, times, points, moving, 0.0, radius, SAFETY)[0])


def test_the_stopping_motion_brakes_at_the_limits_along_the_arc_it_drives() -> None:
    """From 1 m/s straight, braking at 2 m/s^2 after a 0.05 s hold: 0.05 + 0.25 m to rest."""
    times, poses = stopping_motions(1.0, 0.0, np.array([[1.0, 0.0]]), 0.05, 2.0, 4.0, 0.01)
    assert times[-1] == pytest.approx(0.05 + 0.5)
    assert poses[0, -1, 0] == pytest.approx(0.05 + 0.25, abs=1e-3)
    assert np.abs(poses[0, :, 1]).max() == pytest.approx(0.0)
    # turning while braking: w ramps down at alpha, so the stop bends less than the arc would
    _, bent = stopping_motions(1.0, 1.0, np.array([[1.0, 1.0]]), 0.05, 2.0, 4.0, 0.01)
    heading = bent[0, -1, 2]
    assert 0.05 < heading < 1.0 * (0.05 + 0.25)


def test_a_robot_that_cannot_stop_in_time_brakes_at_its_limits_not_harder() -> None:
    """A wall 0.35 m ahead at 1 m/s: no speed keeps a stop clear, so the robot brakes at
    max_linear_accel (what a real base can do), never to zero at once."""
    result = verdict(wall(0.35), Command(1.0, 0.0), Command(1.0, 0.0))
    assert result.stopped
    assert result.command.v == pytest.approx(1.0 - CONFIG.max_linear_accel * 0.05)
    assert result.command.w == 0.0


def test_a_robot_at_rest_against_a_wall_turns_toward_free_space() -> None:
    """Touching a wall ahead, any step forward comes closer: the robot turns in place."""
    result = verdict(wall(RADIUS, half_width=0.6), Command(1.0, 0.0), Command(0.0, 0.0))
    assert result.stopped
    assert result.command.v == 0.0
    assert abs(result.command.w) >= 0.3 * CONFIG.max_angular_speed


def test_a_first_step_from_rest_that_can_still_stop_is_allowed() -> None:
    """0.1 m from a wall a robot at rest may creep: holding even the full command for one
    period and braking moves it 5 mm. Passive safety forbids only what cannot stop in time."""
    result = verdict(wall(RADIUS + 0.1), Command(1.0, 0.0), Command(0.0, 0.0))
    assert not result.stopped


def test_the_robot_slows_so_that_its_stop_stays_short_of_the_wall() -> None:
    """At 1 m/s the full command's stop (one period held, then 2 m/s^2) takes 0.3 m, slowing to
    0.9 m/s in that period shortens it to 0.25 m: a wall 0.28 m from the disc's margin makes the
    robot slow, and a slower command keeps its stop clear."""
    points = wall(RADIUS + 0.28)
    result = verdict(points, Command(1.0, 0.0), Command(1.0, 0.0))
    assert result.limited and not result.stopped
    assert 0.0 < result.command.v < 1.0
    assert stop_is_free(points, Command(1.0, 0.0), result.command)
    assert not stop_is_free(points, Command(1.0, 0.0), Command(1.0, 0.0))


def test_free_space_leaves_the_command_as_it_was() -> None:
    result = verdict(wall(5.0), Command(1.0, 0.5), Command(1.0, 0.4))
    assert result.command == Command(1.0, 0.5) and not result.limited and not result.stopped


def test_a_robot_touching_a_wall_may_drive_away_from_it_but_not_into_it() -> None:
    behind = wall(-RADIUS + 0.005)  # a wall it backed against
    assert verdict(behind, Command(0.5, 0.0), Command(0.0, 0.0)).command == Command(0.5, 0.0)
    ahead = wall(RADIUS - 0.005)
    assert verdict(ahead, Command(0.5, 0.0), Command(0.0, 0.0)).stopped


def test_a_moving_obstacle_crossing_the_stop_slows_the_robot_and_one_going_away_does_not() -> None:
    """A person 1 m ahead stepping into the robot's lane at 1 m/s meets the stop; one walking
    away from it 1.4 m to the side does not, even if it turns back at once."""
    crossing = known_obstacles([(0.8, -0.6)], [(0.0, 1.0)], radius=0.3)
    leaving = known_obstacles([(0.8, -1.4)], [(0.0, -1.0)], radius=0.3)
    empty = np.empty((0, 2))
    into = verdict(empty, Command(1.0, 0.0), Command(1.0, 0.0), crossing)
    assert into.limited or into.stopped
    assert verdict(empty, Command(1.0, 0.0), Command(1.0, 0.0), leaving).command == Command(
        1.0, 0.0
    )


scans = st.lists(
    st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)), min_size=0, max_size=40
).map(lambda pairs: np.array(pairs, dtype=float).reshape(-1, 2))


@settings(max_examples=150, deadline=None)
@given(
    points=scans,
    v0=st.floats(0.0, 2.0),
    w0=st.floats(-2.0, 2.0),
    wanted_v=st.floats(0.0, 2.0),
    wanted_w=st.floats(-2.0, 2.0),
    accel=st.floats(0.3, 4.0),
    angular_accel=st.floats(0.5, 8.0),
)
def test_while_moving_the_robot_keeps_a_stop_that_reaches_no_return(
    points: np.ndarray,
    v0: float,
    w0: float,
    wanted_v: float,
    wanted_w: float,
    accel: float,
    angular_accel: float,
) -> None:
    """Any scan, speed and limits: if braking now at the limits reaches no return (the state is
    not already one where a collision is inevitable), the command sent keeps a stop that does
    not either; and a braking command never asks for more than the limits."""
    config = NavigatorConfig(
        linear_speed=2.0,
        max_angular_speed=2.0,
        max_linear_accel=accel,
        max_angular_accel=angular_accel,
        robot_radius=0.25,
    )
    measured = Command(v0, w0)
    braking = Command(
        max(v0 - accel * 0.05, 0.0),
        math.copysign(max(abs(w0) - angular_accel * 0.05, 0.0), w0),
    )
    result = verdict(points, Command(wanted_v, wanted_w), measured, config=config)
    if result.stopped and v0 > SAFETY.creep_speed:
        assert result.command == braking  # the stop at the limits, no harder
    assert 0.0 <= result.command.v <= config.linear_speed
    assert abs(result.command.w) <= config.max_angular_speed
    turning_in_place = result.command.v == 0.0 and v0 <= SAFETY.creep_speed
    if stop_is_free(points, measured, braking, config) and not turning_in_place:
        assert stop_is_free(points, measured, result.command, config)


def test_a_robot_driven_at_a_wall_on_a_base_that_brakes_gently_never_touches_it() -> None:
    """The law points straight at a wall (avoidance off); a_max 0.5 m/s^2 from 1 m/s: the
    stop starts a metre ahead of it."""
    scene = world_from_dict(
        {
            "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.25},
            "goal": {"x": 8.0, "y": 0.0},
            "laser": {"beams": 360, "range_max": 10.0, "rate": 20.0},
            "limits": {"v_max": 1.0, "w_max": 2.0, "a_max": 0.5, "alpha_max": 4.0},
            "timeout": 15.0,
            "obstacles": [{"type": "polygon", "points": [[3, -5], [3.5, -5], [3.5, 5], [3, 5]]}],
        }
    )
    config = NavigatorConfig(
        linear_speed=1.0,
        max_angular_speed=2.0,
        max_linear_accel=0.5,
        max_angular_accel=4.0,
        robot_radius=0.25,
        avoidance_mode="paper",
        active_region=0.1,
    )
    result = run_episode(scene, Navigator(config))
    assert not result.collision
    assert result.min_clearance > 0.0


def test_a_latency_moves_the_pose_forward_before_the_command_is_chosen() -> None:
    """With command_latency the navigator chooses for where the base will be when it acts: the
    plan it publishes starts there, 0.2 m ahead at 1 m/s after 0.2 s."""
    goal = Goal(6.0, 0.0)
    starts = []
    for latency in (0.0, 0.2):
        navigator = Navigator(dataclasses.replace(CONFIG, command_latency=latency))
        observation = Observation(0.0, Pose2D(0.0, 0.0, 0.0), Velocity(1.0, 0.0), goal, None)
        starts.append(navigator.step(observation).plan[0])
    assert starts[0] == pytest.approx([0.0, 0.0])
    assert starts[1] == pytest.approx([0.2, 0.0])


def late_base_at_a_wall(latency: float) -> float:
    """Clearance of a robot driven straight at a wall (avoidance off) on a base 0.25 s late,
    the navigator told `latency`."""
    scene = world_from_dict(
        {
            "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.25},
            "goal": {"x": 8.0, "y": 0.0},
            "laser": {"beams": 360, "range_max": 10.0, "rate": 20.0},
            "limits": {"v_max": 1.0, "w_max": 2.0, "a_max": 1.0, "alpha_max": 4.0},
            "dynamics": {"command_latency": 0.25},
            "timeout": 12.0,
            "obstacles": [{"type": "polygon", "points": [[3, -5], [3.5, -5], [3.5, 5], [3, 5]]}],
        }
    )
    config = NavigatorConfig(
        linear_speed=1.0,
        max_angular_speed=2.0,
        max_linear_accel=1.0,
        max_angular_accel=4.0,
        robot_radius=0.25,
        avoidance_mode="paper",
        active_region=0.1,
        command_latency=latency,
    )
    result = run_episode(scene, Navigator(config))
    return -1.0 if result.collision else result.min_clearance


def test_a_base_that_answers_late_stays_clear_when_the_navigator_knows_its_latency() -> None:
    assert late_base_at_a_wall(0.25) > 0.0
    assert late_base_at_a_wall(0.25) > late_base_at_a_wall(0.0)


people = st.lists(
    st.tuples(
        st.floats(-3.0, 3.0),
        st.floats(-3.0, 3.0),
        st.floats(-1.5, 1.5),
        st.floats(-1.5, 1.5),
        st.floats(0.2, 0.35),
        st.floats(0.0, 0.2),
        st.floats(0.0, 0.5),
        st.booleans(),
    ),
    min_size=1,
    max_size=6,
)


def _may_be_touched(
    poses: np.ndarray, times: np.ndarray, moving: MovingObstacles, radius: float
) -> bool:
    """Whether the disc on a motion (k, 3) comes, before it is at rest, within `radius` of where a
    person may be (R1): anywhere between going on and turning back at once along its way, grown
    by its sigmas, by what obstacle_accel lets it swerve and, for one that starts and is slower
    than start_speed, by a start (worked out here without the safety layer's kernels)."""
    kappa, accel = SAFETY.prediction_sigmas, SAFETY.obstacle_accel
    speeds = np.hypot(*moving.velocities.T)
    starts = np.zeros(len(moving)) if moving.starts is None else moving.starts
    for k, t in enumerate(times):
        grown = moving.radii + kappa * (moving.position_sigmas + t * moving.velocity_sigmas)
        slow = starts * np.maximum(SAFETY.start_speed - speeds, 0.0)
        grown = grown + 0.5 * accel * t * t + slow * t
        # the nearest point of the segment from p - v t to p + v t
        share = np.linspace(-1.0, 1.0, 401)[:, None, None]
        way = moving.centres[None] + share * t * moving.velocities[None]
        gaps = np.hypot(*(poses[k, :2] - way).transpose(2, 0, 1)).min(axis=0) - grown
        if np.any(gaps < radius - 1e-3):
            return True
    return False


@settings(max_examples=150, deadline=None)
@given(
    crowd=people,
    v0=st.floats(0.0, 1.5),
    w0=st.floats(-2.0, 2.0),
    wanted_v=st.floats(0.0, 1.5),
    wanted_w=st.floats(-2.0, 2.0),
    accel=st.floats(0.5, 3.0),
)
def test_among_moving_people_the_robot_keeps_a_stop_that_none_of_them_may_reach(
    crowd: list[tuple[float, float, float, float, float, float, float, bool]],
    v0: float,
    w0: float,
    wanted_v: float,
    wanted_w: float,
    accel: float,
) -> None:
    """Passive safety with moving tracks: any people (position, velocity, radius, uncertainty)
    and speeds: if braking now keeps out of every place a person may be before the robot is at
    rest, so does the stop kept by the command sent. A contact can then only come once the
    robot stands still."""
    config = NavigatorConfig(
        linear_speed=1.5,
        max_angular_speed=2.0,
        max_linear_accel=accel,
        max_angular_accel=4.0,
        robot_radius=0.25,
    )
    rows = np.array(crowd, dtype=float)
    moving = MovingObstacles(
        0.0, rows[:, 0:2], rows[:, 2:4], rows[:, 4], rows[:, 5], rows[:, 6], None, rows[:, 7] > 0
    )
    measured = Command(v0, w0)
    braking = Command(
        max(v0 - accel * 0.05, 0.0),
        math.copysign(max(abs(w0) - 4.0 * 0.05, 0.0), w0),
    )
    result = verdict(np.empty((0, 2)), Command(wanted_v, wanted_w), measured, moving, config)
    radius = config.robot_radius + SAFETY.contact_margin

    def stop_of(command: Command) -> tuple[np.ndarray, np.ndarray]:
        times, poses = stopping_motions(
            v0, w0, np.array([[command.v, command.w]]), 0.05, accel, 4.0, SAFETY.substep
        )
        return times, poses[0]

    if v0 <= SAFETY.creep_speed and result.command.v == 0.0:
        return  # turning in place: a disc that turns sweeps no new area
    braking_times, braking_poses = stop_of(braking)
    if not _may_be_touched(braking_poses, braking_times, moving, radius - 1e-3):
        times, poses = stop_of(result.command)
        assert not _may_be_touched(poses, times, moving, radius + 1e-3)


def _at_rest(position: tuple[float, float], times: np.ndarray) -> np.ndarray:
    """A motion (1, k, 3) standing at `position` (robot frame) at every sample."""
    poses = np.zeros((1, times.size, 3))
    poses[0, :, 0], poses[0, :, 1] = position
    return poses


def test_a_person_who_stops_or_turns_back_at_once_is_within_the_predicted_reach() -> None:
    """A person seen moving at 1 m/s may be anywhere between where it started and where it
    goes: 0.5 s on, a disc standing 0.5 m behind it is in its reach, as one where it started;
    one 1.5 m behind it is not. A track not seen moving is predicted ahead only."""
    fast = known_obstacles([(0.0, 0.0)], [(1.0, 0.0)], radius=0.3)
    person = dataclasses.replace(fast, starts=np.array([True]))
    times = np.linspace(0.0, 0.5, 6)
    behind = _at_rest((-0.5 - 0.3 - RADIUS + 0.05, 0.0), times)
    assert blocked_motions(behind, times, np.empty((0, 2)), person, 0.0, RADIUS, SAFETY)[0]
    far = _at_rest((-1.5 - 0.3 - RADIUS, 0.0), times)
    assert not blocked_motions(far, times, np.empty((0, 2)), person, 0.0, RADIUS, SAFETY)[0]
    assert not blocked_motions(behind, times, np.empty((0, 2)), fast, 0.0, RADIUS, SAFETY)[0]


def test_a_person_seen_moving_who_stands_still_may_start_toward_the_robot() -> None:
    """A track seen moving, at rest, grows by start_speed times the time ahead: 0.5 s on, it
    may have come start_speed * 0.5 m closer. One never seen moving does not."""
    still = known_obstacles([(0.0, 0.0)], [(0.0, 0.0)], radius=0.3)
    person = dataclasses.replace(still, starts=np.array([True]))
    times = np.linspace(0.0, 0.5, 6)
    reach = 0.3 + SAFETY.start_speed * 0.5 + 0.5 * SAFETY.obstacle_accel * 0.25
    near = _at_rest((reach + RADIUS - 0.05, 0.0), times)
    assert blocked_motions(near, times, np.empty((0, 2)), person, 0.0, RADIUS, SAFETY)[0]
    clear = _at_rest((reach + RADIUS + 0.05, 0.0), times)
    assert not blocked_motions(clear, times, np.empty((0, 2)), person, 0.0, RADIUS, SAFETY)[0]
    assert not blocked_motions(near, times, np.empty((0, 2)), still, 0.0, RADIUS, SAFETY)[0]


def test_a_robot_already_within_a_persons_reach_may_leave_it_but_not_come_closer() -> None:
    """At rest, a person seen moving 0.65 m ahead whose reach covers the robot: driving away
    (it faces away) is no worse than standing, so it is allowed; driving toward it is not."""
    starting = {"starts": np.array([True])}
    ahead = dataclasses.replace(known_obstacles([(0.65, 0.0)], [(0.0, 0.0)], 0.3), **starting)
    behind = dataclasses.replace(known_obstacles([(-0.65, 0.0)], [(0.0, 0.0)], 0.3), **starting)
    empty = np.empty((0, 2))
    assert verdict(empty, Command(0.5, 0.0), Command(0.0, 0.0), ahead).stopped
    leaving = verdict(empty, Command(0.5, 0.0), Command(0.0, 0.0), behind)
    assert not leaving.stopped and leaving.command.v > 0.0
    # a track never seen moving (a still object's noise, as in BARN) is not left so: the robot
    # stands until its disc no longer covers it
    touching = known_obstacles([(-0.55, 0.0)], [(0.0, 0.0)], 0.3)
    assert verdict(empty, Command(0.5, 0.0), Command(0.0, 0.0), touching).stopped


def _tracked(
    time: float,
    ids: list[int],
    positions: list[tuple[float, float]],
    speeds: list[float],
    classified: bool = False,
) -> TrackedObstacles:
    """Confirmed tracks moving along x at `speeds`, well known (small covariances), all
    classified moving or none."""
    count = len(ids)
    covariances = np.tile(np.diag([1e-4, 1e-4, 1e-4, 1e-4]), (count, 1, 1))
    velocities = np.column_stack((speeds, np.zeros(count))).reshape(-1, 2)
    return TrackedObstacles(
        time,
        TrackingStatus.UPDATED,
        np.array(ids, dtype=np.intp),
        np.array(positions, dtype=float).reshape(-1, 2),
        velocities,
        covariances,
        np.full(count, 0.3),
        np.full(count, classified),
        np.zeros(count),
        np.full(count, 10, dtype=np.intp),
        np.zeros(0, dtype=bool),
    )


def _no_returns() -> Scan:
    return Scan(-2.0, 4.0 / 100, 0.05, 10.0, np.full(101, np.inf))


def _walk(
    guard: TrackGuard,
    ids: list[int],
    speeds: list[float],
    until: float,
    start: float = 0.0,
    scan: Scan | None = None,
) -> None:
    """Tracks walking along x at `speeds` from x = 2 m, y = id, a scan every 0.05 s from
    `start` to `until` (no returns unless `scan`), the robot at the origin."""
    for time in np.arange(start, until + 1e-9, 0.05):
        positions = [(2.0 + speed * time, float(i)) for i, speed in zip(ids, speeds, strict=True)]
        tracked = _tracked(time, ids, positions, speeds)
        guard.update(tracked, scan or _no_returns(), Pose2D(0.0, 0.0, 0.0))


def test_a_track_seen_moving_is_still_predicted_and_may_start_when_it_stands_still() -> None:
    """A person who walked 1 m, then stopped, may start again: the guard keeps it,
    able to start; not one fast for a short way only (a still object's noise), nor one at rest."""
    guard = TrackGuard(SAFETY)
    _walk(guard, [1, 2, 3], [1.0, 0.0, 0.0], 1.0)
    _walk(guard, [1, 2, 3], [0.0, 0.0, 1.0], 1.2, 1.05)
    stopped = guard.update(
        _tracked(10.0, [1, 2, 3], [(3.0, 1.0), (2.0, 2.0), (2.2, 3.0)], [0.0] * 3),
        _no_returns(),
        Pose2D(0.0, 0.0, 0.0),
    )
    assert len(stopped) == 1
    assert stopped.centres[0].tolist() == [3.0, 1.0]
    assert stopped.starts is not None and stopped.starts.tolist() == [True]


def test_a_lost_track_is_predicted_where_it_went_for_lost_time_then_forgotten() -> None:
    """A person walking at 1 m/s whom the tracker loses (hidden) is still predicted, from where
    it was last seen at its velocity, until lost_time has passed."""
    guard = TrackGuard(SAFETY)
    pose = Pose2D(0.0, 0.0, 0.0)
    _walk(guard, [7], [1.0], 1.0)
    last = 1.0
    hidden = guard.update(_tracked(last + 0.2, [], [], []), _no_returns(), pose)
    assert len(hidden) == 1
    assert hidden.centres[0] == pytest.approx([2.0 + last + 0.2, 7.0])
    assert hidden.unseen is not None and hidden.unseen[0] == pytest.approx(0.2)
    later = last + SAFETY.lost_time + 0.05
    assert len(guard.update(_tracked(later, [], [], []), _no_returns(), pose)) == 0


def test_in_a_crowd_a_near_return_at_the_edge_of_the_fan_may_be_a_person_coming_out() -> None:
    """After a track was seen moving, the nearest return close to either edge of the fan is
    predicted as a person who may start; before any, and far from the edges, nothing is."""
    ranges = np.full(101, np.inf)
    ranges[0], ranges[50] = 0.8, 0.8  # at the first beam, and straight ahead
    scan = Scan(-2.0, 4.0 / 100, 0.05, 10.0, ranges)
    pose = Pose2D(1.0, 0.0, 0.0)
    guard = TrackGuard(SAFETY)
    assert len(guard.update(_tracked(0.0, [1], [(5.0, 0.0)], [0.0]), scan, pose)) == 0
    _walk(guard, [1], [1.0], 1.0)
    watched = guard.update(_tracked(10.0, [1], [(5.0, 0.0)], [1.0]), scan, pose)
    assert len(watched) == 2  # the walking track and the return at the edge
    edge = watched.centres[1]
    assert edge == pytest.approx([1.0 + 0.8 * math.cos(-2.0), 0.8 * math.sin(-2.0)])


def test_a_lost_track_fast_for_a_moment_is_predicted_on_but_may_not_start() -> None:
    """A track fast for one scan only (a still object's noise, or a person just seen) that the
    tracker then loses is predicted on for lost_time, as it was: not as one that may start."""
    guard = TrackGuard(SAFETY)
    pose = Pose2D(0.0, 0.0, 0.0)
    guard.update(_tracked(0.0, [4], [(2.0, 0.0)], [1.0]), _no_returns(), pose)
    hidden = guard.update(_tracked(0.1, [], [], []), _no_returns(), pose)
    assert len(hidden) == 1
    assert hidden.starts is not None and not hidden.starts[0]


def test_a_predicted_track_that_slows_down_is_predicted_on_for_slow_time() -> None:
    """A person who brakes (or merges with a neighbour into a slow track) is still predicted,
    as it is now, for slow_time after it was last fast; then no more."""
    guard = TrackGuard(SAFETY)
    pose = Pose2D(0.0, 0.0, 0.0)
    _walk(guard, [7], [1.0], 0.5)  # fast for 0.5 m: predicted, not seen moving
    slowed = guard.update(_tracked(0.55, [7], [(2.55, 7.0)], [0.1]), _no_returns(), pose)
    assert len(slowed) == 1
    assert slowed.velocities[0] == pytest.approx([0.1, 0.0])
    assert slowed.starts is not None and not slowed.starts[0]
    late = 0.5 + SAFETY.slow_time + 0.05
    assert len(guard.update(_tracked(late, [7], [(2.6, 7.0)], [0.1]), _no_returns(), pose)) == 0


def test_a_still_objects_track_that_jumps_to_a_neighbour_is_not_seen_moving() -> None:
    """A track fast over 1 m but within less than seen_time (it took a neighbour's returns) may
    not start once it stands: it is not predicted then."""
    guard = TrackGuard(SAFETY)
    _walk(guard, [5], [4.0], 0.25)
    standing = guard.update(
        _tracked(1.0, [5], [(3.0, 5.0)], [0.0]), _no_returns(), Pose2D(0.0, 0.0, 0.0)
    )
    assert len(standing) == 0


def _standing(guard: TrackGuard, track: int, y: float) -> MovingObstacles:
    """What the guard predicts of track `track` once it stands at (3, y), with no returns."""
    tracked = _tracked(10.0, [track], [(3.0, y)], [0.0])
    return guard.update(tracked, _no_returns(), Pose2D(0.0, 0.0, 0.0))


def test_a_track_the_tracker_classifies_moving_is_predicted_but_may_not_start_for_that() -> None:
    """The tracker's class alone (a still post's track that slides is classified so) makes a
    track predicted, not one that may start: at rest it is predicted as it is."""
    guard = TrackGuard(SAFETY)
    pose = Pose2D(0.0, 0.0, 0.0)
    classified = guard.update(_tracked(0.0, [6], [(3.0, 0.0)], [0.0], True), _no_returns(), pose)
    assert len(classified) == 1
    assert classified.starts is not None and not classified.starts[0]
    assert len(_standing(guard, 6, 0.0)) == 0


def test_a_track_leaving_a_place_where_a_still_object_stays_is_not_seen_moving() -> None:
    """A track fast for seen_time and 1 m from where a post still stands (its return is still
    there: the track took a neighbour's returns) may not start once it stands; the same walk
    from a place the scan sees empty may."""
    # the laser at the origin looks along x: the first beams (from -2 rad) pass the post at
    # (2, 0)...(2, 3); beam 50 (0 rad) ends on the post at (2, 0)
    ranges = np.full(101, np.inf)
    ranges[50] = 2.0 - 0.3
    post = Scan(-2.0, 4.0 / 100, 0.05, 10.0, ranges)
    guard = TrackGuard(SAFETY)
    _walk(guard, [0], [1.0], 1.0, scan=post)
    assert len(_standing(guard, 0, 0.0)) == 0
    walker = TrackGuard(SAFETY)
    _walk(walker, [0], [1.0], 1.0)
    standing = _standing(walker, 0, 0.0)
    assert standing.starts is not None and standing.starts.tolist() == [True]


def test_a_place_out_of_the_fan_or_hidden_is_not_seen_empty() -> None:
    """Where the scan cannot see the place a track left (behind the robot, behind a nearer
    return, or beyond its range), the track is not yet seen moving; once it sees the place
    empty, it is."""
    ranges = np.full(101, np.inf)
    ranges[50] = 0.5  # something near, straight ahead, hides (2, 0)
    hidden = Scan(-2.0, 4.0 / 100, 0.05, 10.0, ranges)
    guard = TrackGuard(SAFETY)
    _walk(guard, [0], [1.0], 1.0, scan=hidden)
    assert len(_standing(guard, 0, 0.0)) == 0
    behind = TrackGuard(SAFETY)
    for time in np.arange(0.0, 1.0 + 1e-9, 0.05):  # walks from (-2, 0) behind the fan's edges
        tracked = _tracked(time, [0], [(-2.0 - time, 0.0)], [-1.0])
        behind.update(tracked, _no_returns(), Pose2D(0.0, 0.0, 0.0))
    tracked = _tracked(10.0, [0], [(-3.0, 0.0)], [0.0])
    assert len(behind.update(tracked, _no_returns(), Pose2D(0.0, 0.0, 0.0))) == 0
    short = Scan(-2.0, 4.0 / 100, 0.05, 2.0, np.full(101, np.inf))  # (2, 0) is 2 m away
    beyond = TrackGuard(SAFETY)
    _walk(beyond, [0], [1.0], 1.0, scan=short)
    assert len(_standing(beyond, 0, 0.0)) == 0
    seen = TrackGuard(SAFETY)
    _walk(seen, [0], [1.0], 1.0, scan=hidden)
    _walk(seen, [0], [1.0], 1.1, start=1.05)  # the near thing went: (2, 0) is seen empty
    standing = _standing(seen, 0, 0.0)
    assert standing.starts is not None and standing.starts.tolist() == [True]
