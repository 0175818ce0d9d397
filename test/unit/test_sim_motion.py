"""Moving circles and goals: keyframe tracks, looping, constant velocity; the new world keys."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pronav_core.types import Goal
from sim_node.motion import Track, TrackError, TrackSet
from sim_node.world import Dynamics, WorldFileError, world_from_dict

SQUARE_TRACK = Track(
    np.array([1.0, 3.0, 4.0, 6.0]),
    np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]),
)


def test_a_track_sits_at_its_first_keyframe_before_it_starts():
    assert SQUARE_TRACK.at(0.0) == (0.0, 0.0)
    assert SQUARE_TRACK.at(0.999) == (0.0, 0.0)
    assert SQUARE_TRACK.velocity(0.5) == (0.0, 0.0)
    assert SQUARE_TRACK.velocity(1.0) == (1.0, 0.0)  # right-continuous: it starts at t = 1


def test_keyframes_are_joined_by_straight_lines_at_constant_speed():
    assert SQUARE_TRACK.at(2.0) == pytest.approx((1.0, 0.0))
    assert SQUARE_TRACK.at(3.5) == pytest.approx((2.0, 0.5))
    assert SQUARE_TRACK.velocity(3.5) == pytest.approx((0.0, 1.0))
    assert SQUARE_TRACK.at(5.0) == pytest.approx((1.0, 1.0))
    assert SQUARE_TRACK.velocity(5.0) == pytest.approx((-1.0, 0.0))


def test_a_held_track_stays_at_its_last_keyframe():
    assert SQUARE_TRACK.at(6.0) == (0.0, 1.0)
    assert SQUARE_TRACK.at(100.0) == (0.0, 1.0)
    assert SQUARE_TRACK.velocity(6.0) == (0.0, 0.0)


def test_a_looping_track_starts_again_from_its_first_keyframe():
    loop = Track(SQUARE_TRACK.times, SQUARE_TRACK.points, "loop")  # period 5 s from t = 1
    for k in range(4):
        assert loop.at(2.0 + 5.0 * k) == pytest.approx((1.0, 0.0))
        assert loop.at(5.0 + 5.0 * k) == pytest.approx((1.0, 1.0))
    assert loop.at(5.999) == pytest.approx((0.001, 1.0))
    assert loop.at(6.0) == pytest.approx((0.0, 0.0))  # the jump back, right-continuous
    assert loop.velocity(6.0) == pytest.approx((1.0, 0.0))


def test_a_constant_velocity_track_goes_on_forever():
    track = Track.constant_velocity(1.0, 2.0, 0.5, -0.25)
    assert track.at(0.0) == (1.0, 2.0)
    assert track.at(40.0) == pytest.approx((21.0, -8.0))
    assert track.velocity(1000.0) == (0.5, -0.25)
    assert TrackSet((track,)).next_change(3.0)[0] == math.inf


def test_next_change_walks_the_keyframes_and_the_loops():
    held = SQUARE_TRACK
    looped = Track(held.times, held.points, "loop")
    tracks = TrackSet((held, looped))
    np.testing.assert_allclose(tracks.next_change(0.0), [1.0, 1.0])
    np.testing.assert_allclose(tracks.next_change(1.0), [3.0, 3.0])
    np.testing.assert_allclose(tracks.next_change(4.5), [6.0, 6.0])
    np.testing.assert_allclose(tracks.next_change(6.0), [math.inf, 8.0])
    np.testing.assert_allclose(tracks.next_change(12.0), [math.inf, 13.0])
    assert tracks.jumps_within(5.9, 0.2).tolist() == [False, True]
    assert tracks.jumps_within(5.0, 0.2).tolist() == [False, False]


@settings(max_examples=50, deadline=None)
@given(
    times=st.lists(st.floats(0.05, 3.0), min_size=2, max_size=6),
    points=st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=6, max_size=6),
    t=st.floats(0.0, 60.0),
    loop=st.booleans(),
)
def test_a_set_of_tracks_agrees_with_each_track_evaluated_by_hand(times, points, t, loop):
    stamps = np.cumsum(times)
    keyframes = np.array(points[: stamps.size])
    track = Track(stamps, keyframes, "loop" if loop else "hold")
    local = t
    if loop and t >= stamps[0]:
        local = stamps[0] + (t - stamps[0]) % (stamps[-1] - stamps[0])
    local = min(max(local, stamps[0]), stamps[-1])
    expected = (
        np.interp(local, stamps, keyframes[:, 0]),
        np.interp(local, stamps, keyframes[:, 1]),
    )
    other = Track.constant_velocity(0.0, 0.0, 1.0, 1.0)
    positions, _ = TrackSet((other, track)).state(t)
    np.testing.assert_allclose(positions[1], expected, atol=1e-9)


def test_a_track_refuses_times_that_do_not_increase():
    with pytest.raises(TrackError, match="increase strictly"):
        Track(np.array([0.0, 2.0, 2.0]), np.zeros((3, 2)))
    with pytest.raises(TrackError, match="at least 2 keyframes"):
        Track(np.array([0.0]), np.zeros((1, 2)))


# ------------------------------------------------------------------ world files


def test_moving_circles_and_goals_read_as_written():
    world = world_from_dict(
        {
            "goal": {"x": 8.0, "y": 0.0, "velocity": [0.0, 0.5]},
            "obstacles": [
                {"type": "circle", "x": 5.0, "y": 0.0, "radius": 1.0},
                {"type": "circle", "x": 3.0, "y": 3.0, "radius": 0.3, "velocity": [0.0, -1.0]},
                {
                    "type": "circle",
                    "radius": 0.4,
                    "keyframes": [[0, 2, 2], [4, 2, -2]],
                    "loop": True,
                },
            ],
            "laser": {"sweep_time": 0.025, "dropouts": [[1.0, 2.5], [4, 5]]},
            "dynamics": {
                "command_latency": 0.1,
                "response_time": 0.2,
                "odometry_noise": {"v": 0.02, "w": 0.03},
            },
        },
        "moving.yaml",
    )
    np.testing.assert_array_equal(world.circles, [[5.0, 0.0, 1.0]])  # static ones as before
    [walker, looper] = world.moving_circles
    assert walker.radius == 0.3 and walker.track.at(2.0) == (3.0, 1.0)
    assert looper.track.end == "loop" and looper.track.at(5.0) == pytest.approx((2.0, 1.0))
    robot = world.robot()
    assert robot.goal == Goal(8.0, 0.0) and robot.goal_at(4.0) == Goal(8.0, 2.0)
    assert world.laser.sweep_time == 0.025
    assert world.laser.dropouts == ((1.0, 2.5), (4.0, 5.0))
    assert [world.laser.publishes(t) for t in (0.9, 1.0, 2.4, 2.5, 4.5)] == [
        True,
        False,
        False,
        True,
        False,
    ]
    assert world.dynamics == Dynamics(0.1, 0.2, 0.02, 0.03)


def test_a_static_world_has_no_moving_parts():
    world = world_from_dict({"obstacles": [{"type": "circle", "x": 5, "y": 0, "radius": 1}]})
    assert world.moving_circles == () and world.dynamics == Dynamics()
    assert world.laser.sweep_time == 0.0 and world.laser.dropouts == ()
    assert world.robot().goal_track is None


def test_a_keyframed_goal_of_one_of_several_robots():
    world = world_from_dict(
        {
            "robots": [
                {"name": "a", "goal": {"keyframes": [[0, 1, 1], [2, 3, 1]], "loop": False}},
                {"name": "b", "x": 3.0},
            ]
        }
    )
    assert world.robot("a").goal_at(1.0) == Goal(2.0, 1.0)
    assert world.robot("a").goal_at(9.0) == Goal(3.0, 1.0)


CIRCLE = {"type": "circle", "radius": 0.3}


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[0, 5, 5]]}]},
            "bad.yaml: obstacles[0].keyframes = [[0, 5, 5]] must have at least 2 keyframes",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[0, 5, 5], [0, 6, 5]]}]},
            "bad.yaml: obstacles[0].keyframes[1].t = 0.0 must be > the time before it, 0.0",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[-1, 5, 5], [1, 6, 5]]}]},
            "bad.yaml: obstacles[0].keyframes[0].t = -1.0 must be >= 0",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[0, 5, 5], [1, "far", 5]]}]},
            "bad.yaml: obstacles[0].keyframes[1].x = 'far' must be a number",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[0, 5, 5], [1, 6, math.inf]]}]},
            "bad.yaml: obstacles[0].keyframes[1].y = inf must be finite",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[0, 5, 5], [1, 6]]}]},
            "bad.yaml: obstacles[0].keyframes[1] = [1, 6] must be a list [t, x, y]",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": "soon"}]},
            "bad.yaml: obstacles[0].keyframes = 'soon' must be a list",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[0, 5, 5], [1, 6, 5]], "loop": "yes"}]},
            "bad.yaml: obstacles[0].loop = 'yes' must be true or false",
        ),
        (
            {"obstacles": [{**CIRCLE, "x": 1, "keyframes": [[0, 5, 5], [1, 6, 5]]}]},
            "bad.yaml: obstacles[0].x cannot be given with keyframes",
        ),
        (
            {"obstacles": [{**CIRCLE, "x": 5, "y": 5, "loop": True}]},
            "bad.yaml: obstacles[0].loop needs keyframes",
        ),
        (
            {"obstacles": [{**CIRCLE, "x": 5, "y": 5, "velocity": [1.0]}]},
            "bad.yaml: obstacles[0].velocity = [1.0] must be a list [vx, vy]",
        ),
        (
            {"obstacles": [{**CIRCLE, "x": 5, "y": 5, "velocity": [1.0, math.nan]}]},
            "bad.yaml: obstacles[0].velocity.vy = nan must be finite",
        ),
        (
            {"obstacles": [{**CIRCLE, "y": 5, "velocity": [1.0, 0.0]}]},
            "bad.yaml: obstacles[0] misses the key 'x'",
        ),
        (
            {"obstacles": [{"type": "circle", "keyframes": [[0, 5, 5], [1, 6, 5]]}]},
            "bad.yaml: obstacles[0] misses the key 'radius'",
        ),
        (
            {"obstacles": [{**CIRCLE, "keyframes": [[0, 0.2, 0], [1, 6, 5]]}]},
            "bad.yaml: robot = (0.0, 0.0) radius 0.25 overlaps obstacle moving circle (at t = 0)",
        ),
        (
            {"goal": {"x": 1, "y": 1, "velocity": [0, "up"]}},
            "bad.yaml: goal.velocity.vy = 'up' must be a number",
        ),
        (
            {"goal": {"keyframes": [[0, 1, 1], [2, 1, 1], [1, 2, 2]]}},
            "bad.yaml: goal.keyframes[2].t = 1.0 must be > the time before it, 2.0",
        ),
        (
            {"goal": {"x": 1, "y": 1, "speed": 2}},
            "bad.yaml: goal.speed is not a known key",
        ),
        (
            {"robots": [{"goal": {"keyframes": [[0, 1, 1]], "loop": True}}]},
            "bad.yaml: robots[0].goal.keyframes = [[0, 1, 1]] must have at least 2 keyframes",
        ),
        (
            {"laser": {"dropouts": [[2.0, 1.0]]}},
            "bad.yaml: laser.dropouts[0].t_end = 1.0 must be > t_start = 2.0",
        ),
        (
            {"laser": {"dropouts": [[1.0, math.inf]]}},
            "bad.yaml: laser.dropouts[0].t_end = inf must be finite",
        ),
        (
            {"laser": {"dropouts": [1.0, 2.0]}},
            "bad.yaml: laser.dropouts[0] = 1.0 must be a list",
        ),
        ({"laser": {"sweep_time": -0.1}}, "bad.yaml: laser.sweep_time = -0.1 must be >= 0"),
        ({"dynamics": {"latency": 0.1}}, "bad.yaml: dynamics.latency is not a known key"),
        (
            {"dynamics": {"command_latency": -0.1}},
            "bad.yaml: dynamics.command_latency = -0.1 must be >= 0",
        ),
        (
            {"dynamics": {"response_time": "slow"}},
            "bad.yaml: dynamics.response_time = 'slow' must be a number",
        ),
        (
            {"dynamics": {"odometry_noise": {"v": -0.01}}},
            "bad.yaml: dynamics.odometry_noise.v = -0.01 must be >= 0",
        ),
        (
            {"dynamics": {"odometry_noise": {"x": 0.01}}},
            "bad.yaml: dynamics.odometry_noise.x is not a known key",
        ),
        ({"dynamics": [0.1]}, "bad.yaml: dynamics = [0.1] must be a mapping"),
    ],
)
def test_an_invalid_moving_world_is_refused_naming_file_key_and_value(data, message):
    with pytest.raises(WorldFileError) as error:
        world_from_dict(data, "bad.yaml")
    assert str(error.value).startswith(message), str(error.value)


@settings(max_examples=40, deadline=None)
@given(t=st.floats(0.0, 80.0))
def test_the_one_time_fast_path_agrees_with_the_general_evaluation(t):
    tracks = TrackSet(
        (
            SQUARE_TRACK,
            Track(SQUARE_TRACK.times, SQUARE_TRACK.points, "loop"),
            Track.constant_velocity(1.0, -1.0, 0.3, 0.2),
            Track(np.array([0.0, 0.7, 1.1]), np.array([[0, 0], [3, 1], [-2, 2]]), "loop"),
        )
    )
    fast = tracks.state(t)
    general = tracks.state(np.full(tracks.count, t), np.arange(tracks.count))
    np.testing.assert_allclose(fast[0], general[0], atol=1e-12)
    np.testing.assert_array_equal(fast[1], general[1])
    assert tracks.state(t)[0] is fast[0]  # the same instant asked again: the kept answer
