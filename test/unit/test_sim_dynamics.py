"""A base that answers late: command latency, first-order response, odometry noise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pronav_core.types import STOP, Command, Pose2D
from sim_node.engine import Engine
from sim_node.world import world_from_dict

FAST_LIMITS = {"v_max": 5.0, "w_max": 5.0, "a_max": 1e6, "alpha_max": 1e6}


def engine_with(dynamics: dict[str, object], **data: object) -> Engine:
    return Engine(world_from_dict({"limits": FAST_LIMITS, "dynamics": dynamics, **data}))


@pytest.mark.parametrize("latency", [0.05, 0.07, 0.1, 0.123])
def test_a_step_command_shows_up_in_the_motion_exactly_command_latency_later(latency):
    engine = engine_with({"command_latency": latency})
    dt = 0.05
    sent = 0.2
    for k in range(40):
        command = STOP if k * dt < sent - 1e-9 else Command(1.0, 0.0)
        engine.step({"robot": command}, dt)
        now = (k + 1) * dt
        expected = max(0.0, now - (sent + latency))
        assert engine.pose().x == pytest.approx(expected, abs=1e-12), f"t = {now}"


@settings(max_examples=25, deadline=None)
@given(
    commands=st.lists(
        st.tuples(st.floats(-1.0, 1.0), st.floats(-2.0, 2.0)), min_size=5, max_size=40
    ),
    delay_steps=st.integers(1, 4),
)
def test_a_latency_of_whole_steps_replays_the_same_motion_that_much_later(commands, delay_steps):
    limits = {"v_max": 1.0, "w_max": 2.0, "a_max": 2.0, "alpha_max": 4.0}
    dt = 0.05
    late = Engine(
        world_from_dict({"limits": limits, "dynamics": {"command_latency": delay_steps * dt}})
    )
    ideal = Engine(world_from_dict({"limits": limits}))
    poses = []
    for v, w in commands:
        ideal.step({"robot": Command(v, w)}, dt)
        poses.append(ideal.pose())
    for _ in range(delay_steps):
        commands.append((0.0, 0.0))
    late_poses = []
    for v, w in commands:
        late.step({"robot": Command(v, w)}, dt)
        late_poses.append(late.pose())
    for ideal_pose, late_pose in zip(poses, late_poses[delay_steps:], strict=False):
        assert (late_pose.x, late_pose.y) == pytest.approx((ideal_pose.x, ideal_pose.y), abs=1e-9)


def test_the_response_follows_a_first_order_lag_toward_the_command():
    tau, dt = 0.2, 0.05
    engine = engine_with({"response_time": tau})
    for k in range(1, 30):
        engine.step({"robot": Command(1.0, -2.0)}, dt)
        share = 1.0 - math.exp(-k * dt / tau)
        assert engine.velocity().v == pytest.approx(share, abs=1e-12)
        assert engine.velocity().w == pytest.approx(-2.0 * share, abs=1e-12)


def test_the_acceleration_limit_still_bounds_a_lagged_response():
    engine = Engine(
        world_from_dict(
            {
                "limits": {"v_max": 2.0, "w_max": 3.0, "a_max": 2.0, "alpha_max": 6.0},
                "dynamics": {"response_time": 0.01},
            }
        )
    )
    engine.step({"robot": Command(2.0, 0.0)}, 0.1)  # the lag alone would reach 2 m/s
    assert engine.velocity().v == pytest.approx(0.2)


def test_latency_and_lag_together_hold_the_robot_until_the_command_arrives():
    engine = engine_with({"command_latency": 0.1, "response_time": 0.1})
    engine.step({"robot": Command(1.0, 0.0)}, 0.05)
    engine.step({"robot": Command(1.0, 0.0)}, 0.05)
    assert engine.velocity().v == 0.0
    engine.step({"robot": Command(1.0, 0.0)}, 0.05)
    assert engine.velocity().v == pytest.approx(1.0 - math.exp(-0.5))


def test_odometry_noise_makes_the_reported_pose_drift_while_contacts_use_the_truth():
    world = {
        "obstacles": [{"type": "circle", "x": 8.0, "y": 0.0, "radius": 0.5}],
        "laser": {"noise_std": 0.01},
    }
    noisy = engine_with({"odometry_noise": {"v": 0.05, "w": 0.05}}, **world)
    exact = engine_with({}, **world)
    np.testing.assert_array_equal(noisy.scan().ranges, exact.scan().ranges)  # own noise stream
    events = []
    reported = []
    for _ in range(200):
        events += noisy.step({"robot": Command(1.0, 0.0)}, 0.05)
        exact.step({"robot": Command(1.0, 0.0)}, 0.05)
        pose, velocity = noisy.odometry()
        reported.append((pose.x, pose.y, velocity.v, velocity.w))
    assert noisy.odometry() != (noisy.pose(), noisy.velocity())
    assert exact.odometry() == (exact.pose(), exact.velocity())
    _, y, v, w = np.array(reported).T
    assert np.std(v[:100] - 1.0) == pytest.approx(0.05, rel=0.3)
    assert np.std(w[:100]) == pytest.approx(0.05, rel=0.3)
    assert abs(y[-1]) > 0.01  # the pose integrates the noisy turn rate: it drifts sideways
    [event] = events
    assert event.x == pytest.approx(7.25) and noisy.pose().x == pytest.approx(7.25)
    assert noisy.pose() == exact.pose()
    again = engine_with({"odometry_noise": {"v": 0.05, "w": 0.05}}, **world)
    for _ in range(200):
        again.step({"robot": Command(1.0, 0.0)}, 0.05)
    assert again.odometry() == noisy.odometry()  # seeded


def test_a_reset_and_a_new_pose_reset_the_odometry_and_the_queue():
    engine = engine_with({"command_latency": 0.2, "odometry_noise": {"v": 0.1, "w": 0.1}})
    for _ in range(10):
        engine.step({"robot": Command(1.0, 0.5)}, 0.05)
    engine.reset()
    pose, velocity = engine.odometry()
    assert (pose.x, pose.y, velocity.v) == (0.0, 0.0, 0.0)
    engine.step({"robot": Command(1.0, 0.0)}, 0.05)
    engine.set_pose("robot", Pose2D(2.0, 1.0, 0.5))
    assert engine.odometry()[0] == Pose2D(2.0, 1.0, 0.5)
    for _ in range(4):  # the command sent before the new pose was dropped
        engine.step({"robot": STOP}, 0.05)
    assert engine.pose() == Pose2D(2.0, 1.0, 0.5)


def test_after_a_contact_the_robot_rests_until_the_step_ends_even_if_a_command_arrives():
    engine = engine_with(
        {"command_latency": 0.07},
        obstacles=[{"type": "circle", "x": 1.99, "y": 0.0, "radius": 0.5}],
    )
    events = []
    for k in range(27):  # the robot moves from t = 0.07 and touches at x = 1.24, t = 1.31
        command = Command(1.0, 0.0) if k < 25 else Command(-1.0, 0.0)  # back, from t = 1.32
        events += engine.step({"robot": command}, 0.05)
        if k == 26:  # the step [1.30, 1.35]: the contact in its first piece
            [event] = events
            assert event.time == pytest.approx(1.31) and engine.pose().x == pytest.approx(1.24)
    engine.step({"robot": Command(-1.0, 0.0)}, 0.05)
    assert engine.pose().x == pytest.approx(1.24 - 0.05)
