"""Moving obstacles: the contact time (V2), the relative-velocity cone (V1), timed paths (V4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from moving_scenes import known_obstacles

from pronav_core.navigation.moving import (
    MovingObstacles,
    arrival_time,
    contact_time,
    on_relative_collision_course,
    path_arrivals,
    timed_clearance,
    turning_time,
)
from pronav_core.paper.obstacles import Circles, on_collision_course, tangent_cones
from pronav_core.types import Pose2D


def test_a_circle_moving_into_a_robot_at_rest_touches_it_when_the_gap_is_closed() -> None:
    # obstacle at (5, 0) coming at 1 m/s, radii summing to 1 m: contact after 4 s
    t = contact_time(np.array([5.0, 0.0]), np.array([1.0, 0.0]), np.array(1.0))
    assert float(t) == pytest.approx(4.0)


def test_a_head_on_approach_closes_at_the_sum_of_the_speeds() -> None:
    # robot at 1 m/s toward an obstacle 10 m ahead coming at 1 m/s, reach 0.5 m: (10 - 0.5) / 2
    t = contact_time(np.array([10.0, 0.0]), np.array([2.0, 0.0]), np.array(0.5))
    assert float(t) == pytest.approx(4.75)


def test_paths_that_pass_wide_or_open_the_gap_never_touch_and_overlap_is_now() -> None:
    relative = np.array([[5.0, 2.0], [5.0, 0.0], [0.3, 0.0]])
    closing = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 0.0]])
    times = contact_time(relative, closing, np.array([1.0, 1.0, 1.0]))
    assert times[0] == math.inf  # passes 2 m to the side of a 1 m reach
    assert times[1] == math.inf  # moving apart
    assert times[2] == 0.0  # already overlapping


def test_the_relative_cone_worked_by_hand() -> None:
    """Robot at the origin heading along x at 1 m/s; an obstacle crossing upward at 1 m/s.

    From (4, -4) its LOS angle is -45 deg and the relative velocity (1, -1) points along it:
    a collision course, contact when |p - u t| = 0.5: t = (8 - sqrt(0.5)) / 2. From (4, -3)
    the LOS angle is -36.87 deg, the cone's half angle asin(0.5 / 5) = 5.74 deg, and the
    relative velocity at -45 deg lies outside it: no contact."""
    robot = np.zeros(2)
    heading = np.array([0.0])
    on_course = on_relative_collision_course(
        robot, heading, 1.0, known_obstacles([(4.0, -4.0)], [(0.0, 1.0)], radius=0.25), 0.25
    )
    assert float(on_course[0, 0]) == pytest.approx((8.0 - math.sqrt(0.5)) / 2.0)
    off_course = on_relative_collision_course(
        robot, heading, 1.0, known_obstacles([(4.0, -3.0)], [(0.0, 1.0)], radius=0.25), 0.25
    )
    assert off_course[0, 0] == math.inf
    beta = math.degrees(math.asin(0.5 / 5.0))
    assert abs(-45.0 - math.degrees(math.atan2(-3.0, 4.0))) > beta


@given(
    x=st.floats(-8.0, 8.0),
    y=st.floats(-8.0, 8.0),
    heading=st.floats(-math.pi, math.pi),
)
def test_at_rest_the_relative_cone_is_the_papers_cone_47(
    x: float, y: float, heading: float
) -> None:
    """With v_i = 0, (V1) is the static collision course (47)."""
    if math.hypot(x, y) < 0.8:
        return
    centre = np.array([[x, y]])
    times = on_relative_collision_course(
        np.zeros(2), np.array([heading]), 1.0, known_obstacles([(x, y)], [(0.0, 0.0)], 0.3), 0.2
    )
    low, high = tangent_cones(np.zeros(2), Circles(centre, np.array([0.5])))
    static = bool(on_collision_course(heading, low, high)[0])
    boundary = min(
        abs(math.remainder(heading - float(b), 2.0 * math.pi)) for b in (low[0], high[0])
    )
    if boundary > 1e-6:
        assert math.isfinite(times[0, 0]) == static


def test_arrival_times_follow_the_acceleration_then_the_cruise() -> None:
    # from rest at 1 m/s^2 to 1 m/s: 0.5 m in 1 s, then 1 m more in 1 s
    times = [arrival_time(length, 0.0, 1.0, 1.0) for length in (0.0, 0.125, 0.5, 1.5)]
    assert times == pytest.approx([0.0, 0.5, 1.0, 2.0])
    assert arrival_time(1.5, 0.0, 0.5, 1.0) == pytest.approx(0.5 + 1.375 / 0.5)  # 0.125 m to 0.5
    assert arrival_time(1.0, 3.0, 1.0, 1.0) == pytest.approx(1.0)  # too fast: at the cruise speed


def test_paths_are_reached_point_by_point_after_turning_to_face_their_target() -> None:
    """Two paths of steps 0.5 m at 1 m/s and 0.5 m/s from rest at 1 m/s^2: the second turns by
    pi / 2 first, at 1 rad/s and 1 rad/s^2 (1 rad while reaching and leaving the rate, the
    rest at it: pi / 2 + 1 s)."""
    steps = np.full((2, 3), 0.5)
    ahead, turns = path_arrivals(
        steps, np.array([False, True]), np.array([0.0, math.pi / 2]), 0.0,
        np.array([1.0, 0.5]), 1.0, 1.0, 1.0,
    )  # fmt: skip
    assert turns == pytest.approx([0.0, math.pi / 2 + 1.0])
    assert ahead[0, 0] == pytest.approx([0.0, 1.0, 1.5, 2.0])
    assert ahead[1, 0] == pytest.approx(
        [0.0, 0.5 + 0.375 / 0.5, 0.5 + 0.875 / 0.5, 0.5 + 1.375 / 0.5]
    )
    assert ahead[:, 1] == pytest.approx(ahead[:, 0] + turns[1])
    assert turning_time(0.25, 1.0, 1.0) == pytest.approx(1.0)  # below the peak: 2 sqrt(a / accel)


def test_timed_clearance_sees_each_obstacle_where_it_will_be_at_each_point() -> None:
    """An obstacle crossing at x = 2, reaching y = 0 at t = 2: a path that gets there at t = 2
    meets it, the same path one second later clears it by its speed times one second."""
    crossing = known_obstacles([(2.0, -2.0)], [(0.0, 1.0)], radius=0.3)
    path = np.array([[[2.0, 0.0]]])
    on_time = timed_clearance(path, np.array([[2.0]]), crossing, kappa=0.0)
    late = timed_clearance(path, np.array([[3.0]]), crossing, kappa=0.0)
    assert float(on_time[0, 0]) == pytest.approx(-0.3)
    assert float(late[0, 0]) == pytest.approx(1.0 - 0.3)
    uncertain = MovingObstacles(
        0.0, crossing.centres, crossing.velocities, crossing.radii, np.array([0.1]), np.array([0.2])
    )
    assert float(timed_clearance(path, np.array([[3.0]]), uncertain, kappa=2.0)[0, 0]) == (
        pytest.approx(0.7 - 2.0 * (0.1 + 0.2 * 3.0))
    )


@given(st.integers(0, 2**32 - 1), st.integers(1, 12))
def test_timed_clearance_is_the_nearest_predicted_disc_of_them_all(seed: int, count: int) -> None:
    """(V4) worked out directly over every point and obstacle (the kernel skips the obstacles
    it can tell are farther): the same values, NaN where a point is NaN."""
    rng = np.random.default_rng(seed)
    obstacles = MovingObstacles(
        0.5,
        rng.uniform(-6.0, 6.0, (count, 2)),
        rng.uniform(-1.5, 1.5, (count, 2)),
        rng.uniform(0.1, 0.6, count),
        rng.uniform(0.0, 0.2, count),
        rng.uniform(0.0, 0.3, count),
    )
    points = np.cumsum(rng.normal(0.0, 0.3, (3, 5, 16, 2)), axis=2)  # paths of 16 points
    points[1, 2, 7] = np.nan
    times = 0.5 + np.cumsum(rng.uniform(0.0, 0.2, (3, 5, 16)), axis=2) - 0.2
    ahead = (times - obstacles.time)[..., None]
    where = obstacles.centres + ahead[..., None] * obstacles.velocities  # (3, 5, 16, m, 2)
    sigma = obstacles.position_sigmas + np.maximum(ahead, 0.0) * obstacles.velocity_sigmas
    direct = (
        np.hypot(*np.moveaxis(points[..., None, :] - where, -1, 0)) - obstacles.radii - 1.5 * sigma
    ).min(axis=-1)
    clearance = timed_clearance(points, times, obstacles, kappa=1.5)
    np.testing.assert_allclose(clearance, direct, rtol=0.0, atol=1e-12)
    assert np.isnan(clearance[1, 2, 7]) and np.isfinite(clearance[0]).all()


def test_seen_from_a_pose_turns_positions_and_velocities_into_the_robot_frame() -> None:
    world = known_obstacles([(2.0, 1.0)], [(0.0, 1.0)])
    local = world.seen_from(Pose2D(1.0, 1.0, math.pi / 2))
    assert local.centres[0] == pytest.approx([0.0, -1.0])  # straight to the robot's right
    assert local.velocities[0] == pytest.approx([1.0, 0.0])  # moving the way the robot looks
