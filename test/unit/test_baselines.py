"""Baselines (pure pursuit with stop, potential field, DWA) and the controller registry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pronav_core.baselines import (
    BaselineConfigError,
    DwaConfig,
    DynamicWindow,
    PotentialField,
    PotentialFieldConfig,
    PurePursuit,
    PurePursuitConfig,
    RobotLimits,
)
from pronav_core.baselines.common import corridor_free_distance, scan_points
from pronav_core.baselines.dwa import arc_distances
from pronav_core.controllers import (
    BENCH_CONTROLLERS,
    CONTROLLERS,
    UnknownControllerError,
    make_controller,
)
from pronav_core.navigation.config import config_for_robot
from pronav_core.navigation.navigator import Navigator
from pronav_core.types import Controller, Goal, NavState, Observation, Pose2D, Scan, Velocity
from sim_node.episode import run_episode
from sim_node.world import LaserSpec, Limits, RobotSpec, World

LIMITS = RobotLimits(
    v_max=1.0, w_max=2.0, a_max=2.0, alpha_max=4.0, radius=0.25, goal_tolerance=0.25
)


def world_with(circles: list[tuple[float, float, float]], yaw: float = 0.0) -> World:
    robot = RobotSpec(pose=Pose2D(0.0, 0.0, yaw), radius=0.25, goal=Goal(5.0, 0.0))
    return World(
        robots=(robot,),
        laser=LaserSpec(beams=360, range_max=8.0),
        limits=Limits(1.0, 2.0, 2.0, 4.0),
        timeout=30.0,
        goal_tolerance=0.25,
        circles=np.array(circles, dtype=float).reshape(-1, 3),
    )


def baselines() -> list[Controller]:
    return [
        PurePursuit(PurePursuitConfig(limits=LIMITS)),
        PotentialField(PotentialFieldConfig(limits=LIMITS)),
        DynamicWindow(DwaConfig(limits=LIMITS)),
    ]


@pytest.mark.parametrize("index", range(3), ids=["pure-pursuit", "potential-field", "dwa"])
def test_baseline_reaches_the_goal_in_an_open_world_from_facing_away(index: int) -> None:
    controller = baselines()[index]
    result = run_episode(world_with([], yaw=math.pi * 0.9), controller)
    assert result.success, result
    assert not result.collision
    assert result.path_length < 7.0  # a turn and about 5 m, no wandering


def test_dwa_goes_around_an_obstacle_on_the_line_of_sight() -> None:
    result = run_episode(world_with([(2.5, 0.05, 0.5)]), DynamicWindow(DwaConfig(limits=LIMITS)))
    assert result.success and not result.collision, result
    assert np.max(np.abs(result.trajectory.y)) > 0.7  # it left the line to pass the obstacle
    assert result.min_clearance > 0.0


def test_pure_pursuit_stops_before_an_obstacle_and_does_not_touch_it() -> None:
    controller = PurePursuit(PurePursuitConfig(limits=LIMITS))
    result = run_episode(world_with([(2.5, 0.0, 0.5)]), controller)
    assert result.timeout and not result.collision
    assert result.trajectory.x[-1] < 2.5 - 0.5 - 0.25
    assert abs(result.trajectory.v[-1]) < 1e-9


def test_arc_distances_known_answers() -> None:
    radius, cap = 0.3, 5.0
    ahead = arc_distances(np.array([1.0]), np.array([0.0]), np.array([[2.0, 0.0]]), radius, cap)
    assert ahead[0] == pytest.approx(1.7)
    # On the unit circle about (0, 1) turning left, (1, 1) is a quarter turn away.
    point = np.array([[1.0, 1.0]])
    left, right, spin = arc_distances(
        np.array([1.0, 1.0, 0.0]), np.array([1.0, -1.0, 1.0]), point, radius, cap
    )
    assert left == pytest.approx(math.pi / 2 - math.acos(1.0 - radius**2 / 2.0))  # exact chord
    assert right == cap  # turning right never comes near it
    assert spin == cap  # a turn in place drives nowhere
    assert arc_distances(np.array([1.0]), np.array([0.0]), np.empty((0, 2)), radius, cap)[0] == cap


def test_scan_points_keep_only_valid_returns_and_the_corridor_distance_is_exact() -> None:
    ranges = np.array([2.0, np.inf, np.nan, -np.inf, 0.01, 3.0])
    scan = Scan(angle_min=0.0, angle_increment=0.1, range_min=0.05, range_max=10.0, ranges=ranges)
    points = scan_points(scan)
    assert points.shape == (2, 2)
    assert points[0] == pytest.approx([2.0, 0.0])
    assert corridor_free_distance(np.array([[2.0, 0.0], [1.0, 1.0]]), 0.3) == pytest.approx(1.7)
    assert corridor_free_distance(np.empty((0, 2)), 0.3) == math.inf


def test_no_goal_is_idle_and_a_goal_within_tolerance_is_reached() -> None:
    pose = Pose2D(0.0, 0.0, 0.0)
    for controller in baselines():
        idle = controller.step(Observation(0.0, pose, Velocity(0.0, 0.0), None, None))
        near = Observation(0.0, pose, Velocity(0.0, 0.0), Goal(0.1, 0.0), None)
        reached = controller.step(near)
        assert idle.state is NavState.IDLE and idle.command.v == 0.0
        assert reached.state is NavState.REACHED and reached.command.v == 0.0


def test_bad_configuration_is_refused_with_the_value() -> None:
    with pytest.raises(BaselineConfigError, match="v_max = -1"):
        RobotLimits(v_max=-1.0)
    with pytest.raises(BaselineConfigError, match="v_samples = 1"):
        DwaConfig(v_samples=1)
    with pytest.raises(BaselineConfigError, match="influence = nan must be finite and > 0"):
        PotentialFieldConfig(influence=math.nan)
    with pytest.raises(BaselineConfigError, match=r"stop_margin = -0\.1 must be finite and >= 0"):
        PurePursuitConfig(stop_margin=-0.1)


def test_registry_builds_every_controller_with_the_robot_limits() -> None:
    assert set(BENCH_CONTROLLERS) <= set(CONTROLLERS)
    assert {
        "pronav",
        "pronav-paper",
        "pronav-family",
        "pure-pursuit",
        "potential-field",
        "dwa",
    } <= set(CONTROLLERS)
    observation = Observation(0.0, Pose2D(0.0, 0.0, 0.0), Velocity(0.0, 0.0), Goal(3.0, 0.0), None)
    for name in CONTROLLERS:
        controller = make_controller(name, LIMITS)
        controller.reset()
        command = controller.step(observation).command
        assert abs(command.v) <= LIMITS.v_max + 1e-9 and abs(command.w) <= LIMITS.w_max + 1e-9
    paper = make_controller("pronav-paper", LIMITS)
    assert isinstance(paper, Navigator) and paper.config.avoidance_mode == "paper"
    family = make_controller("pronav-family", LIMITS)
    assert isinstance(family, Navigator) and family.config.avoidance_mode == "family"
    config = config_for_robot(LIMITS)
    assert (config.linear_speed, config.max_angular_speed, config.robot_radius) == (1.0, 2.0, 0.25)
    with pytest.raises(UnknownControllerError, match="unknown controller 'teb'"):
        make_controller("teb", LIMITS)
