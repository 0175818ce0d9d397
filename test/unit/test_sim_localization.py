"""Odometry drift and the localization's map -> odom that puts the odometry back on the truth."""

from __future__ import annotations

import math

import pytest

from pronav_core.controllers import make_controller
from pronav_core.types import Command, Goal, Pose2D
from sim_node.engine import Engine
from sim_node.episode import run_episode
from sim_node.localization import (
    Localization,
    compose,
    goal_in_odom,
    inverse,
    map_to_odom,
)
from sim_node.world import LocalizationSpec, WorldFileError, world_from_dict

DT = 0.05
INSTANT = {"a_max": 1e6, "alpha_max": 1e6, "w_max": 4.0}  # speeds change at once


def drifting(drift, **extra):
    world = {"dynamics": {"odometry_drift": drift}, "limits": INSTANT, **extra}
    return Engine(world_from_dict(world))


def drive(engine, command, steps):
    for _ in range(steps):
        engine.step({"robot": command}, DT)


def test_a_speed_scale_error_puts_the_odometry_off_by_that_share_of_the_distance_driven():
    engine = drifting({"v": 0.05})
    for metres in (1, 2, 3):
        drive(engine, Command(1.0, 0.0), 20)
        odometry, velocity = engine.odometry()
        truth = engine.pose()
        assert engine.distance_travelled() == pytest.approx(metres)
        assert math.hypot(odometry.x - truth.x, odometry.y - truth.y) == pytest.approx(
            0.05 * metres
        )
        assert velocity.v == pytest.approx(1.05)


def test_a_heading_drift_per_metre_turns_the_odometry_by_that_much_per_metre():
    engine = drifting({"yaw_per_metre": 0.02})
    drive(engine, Command(0.8, 0.0), 50)  # 2 m straight
    odometry, velocity = engine.odometry()
    assert engine.pose().yaw == 0.0
    assert odometry.yaw == pytest.approx(0.02 * 2.0)
    assert velocity.w == pytest.approx(0.02 * 0.8)
    backwards = drifting({"yaw_per_metre": 0.02})
    drive(backwards, Command(-0.8, 0.0), 50)  # a wheel that is too small turns either way alike
    assert backwards.odometry()[0].yaw == pytest.approx(0.04)


def test_a_turn_rate_scale_error_scales_the_reported_turn():
    engine = drifting({"w": -0.1})
    drive(engine, Command(0.0, 1.0), 20)
    assert engine.pose().yaw == pytest.approx(1.0)
    assert engine.odometry()[0].yaw == pytest.approx(0.9)


def test_drift_is_deterministic_and_noise_adds_to_it():
    first = drifting({"v": 0.05, "w": 0.02, "yaw_per_metre": 0.01})
    second = drifting({"v": 0.05, "w": 0.02, "yaw_per_metre": 0.01})
    for engine in (first, second):
        drive(engine, Command(1.0, 0.3), 60)
    assert first.odometry() == second.odometry()
    noisy = Engine(
        world_from_dict(
            {
                "dynamics": {"odometry_drift": {"v": 0.05}, "odometry_noise": {"v": 0.05}},
                "limits": INSTANT,
            }
        )
    )
    plain = drifting({"v": 0.05})
    for engine in (noisy, plain):
        drive(engine, Command(1.0, 0.0), 60)
    assert noisy.pose() == plain.pose()  # the truth is the same
    assert plain.odometry()[0].x == pytest.approx(1.05 * 3.0)
    assert noisy.odometry()[0].x != plain.odometry()[0].x
    assert noisy.odometry()[0].x == pytest.approx(1.05 * 3.0, abs=0.1)


def test_map_to_odom_composed_with_the_odometry_is_the_true_pose():
    engine = drifting({"v": 0.05, "w": -0.03, "yaw_per_metre": 0.02}, robot={"x": 1.0, "yaw": 0.4})
    start = engine.map_to_odom()
    assert (start.x, start.y, start.yaw) == pytest.approx((0.0, 0.0, 0.0), abs=1e-15)
    for command in (Command(1.0, 0.5), Command(0.7, -0.8), Command(-0.3, 0.2)):
        drive(engine, command, 30)
        correction = engine.map_to_odom()
        truth = compose(correction, engine.odometry()[0])
        true_pose = engine.pose()
        assert (truth.x, truth.y) == pytest.approx((true_pose.x, true_pose.y), abs=1e-12)
        assert math.remainder(truth.yaw - true_pose.yaw, 2 * math.pi) == pytest.approx(0, abs=1e-12)
    assert correction != Pose2D(0.0, 0.0, 0.0)
    goal = Goal(3.0, -2.0)
    in_odom = goal_in_odom(goal, correction)
    back = compose(correction, Pose2D(in_odom.x, in_odom.y, 0.0))
    assert (back.x, back.y) == pytest.approx((goal.x, goal.y), abs=1e-12)
    identity = compose(inverse(correction), correction)
    assert (identity.x, identity.y, identity.yaw) == pytest.approx((0, 0, 0), abs=1e-12)
    same = map_to_odom(true_pose, true_pose)
    assert (same.x, same.y, same.yaw) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_corrections_come_at_the_rate_each_released_its_delay_after_the_instant_it_describes():
    localization = Localization(LocalizationSpec(rate=4.0, delay=0.1))
    released = []
    for step in range(21):  # 0 to 1 s at 20 Hz
        now = step * DT
        for correction in localization.update(now, lambda now=now: {"robot": Pose2D(now, 0, 0)}):
            released.append((now, correction))
    stamps = [correction.stamp for _, correction in released]
    assert stamps == pytest.approx([0.0, 0.25, 0.5, 0.75])
    assert [now for now, _ in released] == pytest.approx([0.1, 0.35, 0.6, 0.85])
    assert [c.transforms["robot"].x for _, c in released] == pytest.approx(stamps)
    localization.update(1.25, lambda: {"robot": Pose2D(9, 0, 0), "other": Pose2D(1, 0, 0)})
    localization.forget("robot")
    [late] = localization.update(1.35, dict)
    assert set(late.transforms) == {"other"}


def test_a_localization_block_is_read_and_checked():
    world = world_from_dict({"localization": {"rate": 5.0}})
    assert world.localization == LocalizationSpec(rate=5.0, delay=0.1)
    assert world_from_dict({}).localization is None
    with pytest.raises(WorldFileError, match=r"w.yaml: localization.delay = -0.1 must be >= 0"):
        world_from_dict({"localization": {"delay": -0.1}}, "w.yaml")
    with pytest.raises(WorldFileError, match=r"dynamics.odometry_drift.v = 1.5 must be > -1"):
        world_from_dict({"dynamics": {"odometry_drift": {"v": 1.5}}}, "w.yaml")
    with pytest.raises(WorldFileError, match=r"dynamics.odometry_drift.scale is not a known key"):
        world_from_dict({"dynamics": {"odometry_drift": {"scale": 0.05}}}, "w.yaml")


def drifting_run(localization: bool):
    world = world_from_dict(
        {
            "goal": {"x": 10.0, "y": 3.0},
            "dynamics": {"odometry_drift": {"v": 0.05, "yaw_per_metre": 0.005}},
            "obstacles": [{"type": "circle", "x": 5.0, "y": 1.5, "radius": 0.6}],
            "timeout": 40.0,
            **({"localization": {"rate": 2.0, "delay": 0.1}} if localization else {}),
        }
    )
    result = run_episode(world, make_controller("pronav", world.robot_limits()))
    final = result.trajectory
    return result, math.hypot(final.x[-1] - 10.0, final.y[-1] - 3.0)


def test_with_localization_a_goal_in_map_is_reached_in_the_true_world_while_odometry_drifts():
    corrected, corrected_miss = drifting_run(localization=True)
    assert corrected.success and not corrected.collision
    assert corrected_miss <= 0.25
    drifted, drifted_miss = drifting_run(localization=False)
    assert not drifted.success  # the odometry said it arrived: 5 % of 10.4 m short
    assert drifted_miss > 0.4
