"""The goal's heading: the law (N, a) that arrives with it (Section 5), the turn in place at the
goal within the base's limits, the world files' goal yaw and the runs' success with it."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pronav_core.controllers import make_controller
from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import ARRIVAL_EVENT, FINAL_HEADING_EVENT, Navigator
from pronav_core.navigation.supervisor import result_reason
from pronav_core.paper.closed_form import arrival_constant, closed_form_path, final_heading
from pronav_core.paper.kinematics import integrate_unicycle
from pronav_core.types import Command, Goal, NavState, Observation, Pose2D, Velocity
from sim_node.episode import run_episode
from sim_node.world import WorldFileError, world_from_dict

HEADING = NavigatorConfig(
    linear_speed=1.0,
    max_angular_speed=2.0,
    max_linear_accel=2.0,
    max_angular_accel=4.0,
    robot_radius=0.25,
    goal_yaw_tolerance=0.25,
)


def _wrap(angle: float) -> float:
    return math.remainder(angle, 2.0 * math.pi)


@settings(max_examples=200, deadline=None)
@given(
    sigma0=st.floats(-math.pi, math.pi),
    turn=st.floats(0.05, 1.5),
    side=st.sampled_from([-1.0, 1.0]),
    M=st.floats(1.0, 5.0),
)
def test_the_arrival_law_path_ends_with_the_asked_heading(
    sigma0: float, turn: float, side: float, M: float
) -> None:
    heading = _wrap(sigma0 + side * turn)
    x0 = -side * M * turn
    if abs(x0) >= 0.5 * math.pi:  # the navigator's bound: beyond it the path first swings out
        x0 = -side * 0.5 * math.pi * 0.999
    N = float(arrival_constant(sigma0, x0, heading))
    assert math.isfinite(N) and N > 1.0
    a = x0 - (N - 1.0) * sigma0
    assert abs(_wrap(float(final_heading(sigma0, N, a)) - heading)) < 1e-9
    goal = np.array([3.0 * math.cos(sigma0), 3.0 * math.sin(sigma0)])
    path = closed_form_path([0.0, 0.0], goal, N, a, sigma0=sigma0, samples=400)
    assert np.all(np.isfinite(path)) and np.allclose(path[-1], goal)
    start = path[1] - path[0]
    assert abs(_wrap(math.atan2(start[1], start[0]) - (sigma0 + x0))) < 0.05
    end = path[-1] - path[-2]
    assert abs(_wrap(math.atan2(end[1], end[0]) - heading)) < 0.05


@pytest.mark.parametrize(("x0", "heading"), [(0.5, 0.3), (-0.5, -0.3), (0.0, 0.4), (0.4, 0.0)])
def test_no_arrival_law_turns_the_line_of_sight_against_its_offset(
    x0: float, heading: float
) -> None:
    # sigma(tf) = sigma0 - x0 / M: x0 and the LOS's turn must be of opposite signs
    assert math.isnan(float(arrival_constant(0.0, x0, heading)))


def _drive_at_goal(navigator: Navigator, yaw: float, goal: Goal, steps: int = 200):
    """Steps at the goal's position, the commands applied exactly (the unicycle (1))."""
    x, y, v, w = goal.x, goal.y, 0.0, 0.0
    dt = 0.05
    results = []
    for index in range(steps):
        result = navigator.step(
            Observation(index * dt, Pose2D(x, y, yaw), Velocity(v, w), goal, None)
        )
        results.append((yaw, result))
        if result.state is NavState.REACHED:
            break
        v, w = result.command.v, result.command.w
        x_, y_, yaw_ = integrate_unicycle(x, y, yaw, v, w, dt)
        x, y, yaw = float(x_), float(y_), float(yaw_)
    return results


@pytest.mark.parametrize("start_yaw", [0.0, 1.0, -2.0, 3.1])
def test_at_the_goal_the_robot_turns_in_place_to_its_heading_within_its_limits(
    start_yaw: float,
) -> None:
    goal = Goal(2.0, 1.0, -1.2)
    results = _drive_at_goal(Navigator(HEADING), start_yaw, goal)
    last_yaw, last = results[-1]
    assert last.state is NavState.REACHED
    assert abs(_wrap(last_yaw - goal.yaw)) <= HEADING.goal_yaw_tolerance
    turning = [result for _, result in results[:-1]]
    assert all(result.state is NavState.ALIGNING for result in turning)
    assert all(result.diagnostics["event"] == FINAL_HEADING_EVENT for result in turning)
    commands = [Command(0.0, 0.0)] + [result.command for result in turning]
    for before, after in itertools.pairwise(commands):
        assert after.v == 0.0
        assert abs(after.w) <= HEADING.max_angular_speed + 1e-12
        assert abs(after.w - before.w) <= HEADING.max_angular_accel * 0.05 + 1e-9


def test_the_turn_to_the_heading_is_said_in_the_reason() -> None:
    _, first = _drive_at_goal(Navigator(HEADING), 0.0, Goal(0.0, 0.0, 2.0), steps=1)[0]
    assert first.diagnostics["goal_heading_error"] == pytest.approx(2.0)
    assert "turning to its heading" in result_reason(first)


def test_with_the_default_tolerance_the_heading_is_not_turned_to() -> None:
    config = dataclasses.replace(HEADING, goal_yaw_tolerance=math.pi)
    results = _drive_at_goal(Navigator(config), 0.0, Goal(2.0, 1.0, 2.5))
    assert len(results) == 1 and results[0][1].state is NavState.REACHED


def test_a_goal_a_little_off_the_line_of_sight_is_met_by_an_arrival_law() -> None:
    navigator = Navigator(HEADING)
    goal = Goal(3.0, 0.0, 0.4)
    result = navigator.step(
        Observation(0.0, Pose2D(0.0, 0.0, -0.2), Velocity(0.0, 0.0), goal, None)
    )
    assert result.diagnostics["event"] == ARRIVAL_EVENT
    N, a = float(result.diagnostics["N"]), float(result.diagnostics["a"])
    assert 2.0 <= N <= navigator.tunables.arrival_max_constant
    assert (
        abs(_wrap(float(final_heading(float(result.diagnostics["los_angle"]), N, a)) - 0.4)) < 1e-6
    )


def _world(goal: dict[str, float], tolerance: float | None = None):
    data: dict[str, object] = {
        "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0},
        "goal": goal,
        "timeout": 40.0,
        "obstacles": [{"type": "circle", "x": 3.0, "y": 0.2, "radius": 0.4}],
    }
    if tolerance is not None:
        data["goal_yaw_tolerance"] = tolerance
    return world_from_dict(data, "<heading test>")


def test_a_world_goal_has_an_optional_yaw() -> None:
    plain = _world({"x": 6.0, "y": 0.0})
    assert plain.robots[0].goal == Goal(6.0, 0.0)
    assert plain.robot_limits().goal_yaw_tolerance == math.pi  # position only, as before
    world = _world({"x": 6.0, "y": 0.0, "yaw": 1.5}, tolerance=0.1)
    assert world.robots[0].goal == Goal(6.0, 0.0, 1.5)
    assert world.robot_limits().goal_yaw_tolerance == 0.1


def test_a_moving_goal_with_a_yaw_is_refused() -> None:
    with pytest.raises(WorldFileError, match=r"goal\.yaw"):
        _world({"x": 6.0, "y": 0.0, "yaw": 1.0, "velocity": [0.1, 0.0]})


def test_a_world_yaw_tolerance_beyond_pi_is_refused() -> None:
    with pytest.raises(WorldFileError, match="goal_yaw_tolerance"):
        _world({"x": 6.0, "y": 0.0}, tolerance=4.0)


@pytest.mark.parametrize("yaw", [2.8, -1.6, 0.3])
def test_a_run_to_a_goal_with_a_heading_ends_within_its_tolerance(yaw: float) -> None:
    world = _world({"x": 6.0, "y": 0.0, "yaw": yaw})
    result = run_episode(world, make_controller("pronav", world.robot_limits()))
    assert result.success and not result.collision
    end = result.trajectory
    assert math.hypot(end.x[-1] - 6.0, end.y[-1]) <= world.goal_tolerance
    assert abs(_wrap(float(end.yaw[-1]) - yaw)) <= world.goal_yaw_tolerance
    position_only = run_episode(
        _world({"x": 6.0, "y": 0.0}), make_controller("pronav", world.robot_limits())
    )
    assert position_only.success and result.time <= position_only.time + 3.0


def test_a_run_counts_success_only_with_the_goal_heading() -> None:
    # pure pursuit knows no heading: it arrives heading about 0, the goal asks for 2.8 rad
    world = dataclasses.replace(
        _world({"x": 6.0, "y": 0.0, "yaw": 2.8}), timeout=15.0, circles=np.empty((0, 3))
    )
    result = run_episode(world, make_controller("pure-pursuit", world.robot_limits()))
    assert result.timeout and not result.collision
    end = result.trajectory
    assert math.hypot(end.x[-1] - 6.0, end.y[-1]) <= world.goal_tolerance


@settings(max_examples=150, deadline=None)
@given(
    yaw=st.floats(-math.pi, math.pi),
    heading=st.floats(-math.pi, math.pi),
    bearing=st.floats(-math.pi, math.pi),
    distance=st.floats(0.5, 20.0),
)
def test_a_law_chosen_to_arrive_with_the_heading_does_so_and_else_none_is_claimed(
    yaw: float, heading: float, bearing: float, distance: float
) -> None:
    goal = Goal(distance * math.cos(bearing), distance * math.sin(bearing), heading)
    navigator = Navigator(HEADING)
    result = navigator.step(Observation(0.0, Pose2D(0.0, 0.0, yaw), Velocity(0.0, 0.0), goal, None))
    N, a = float(result.diagnostics["N"]), float(result.diagnostics["a"])
    sigma = float(result.diagnostics["los_angle"])
    arrives = abs(_wrap(float(final_heading(sigma, N, a)) - heading))
    if result.diagnostics.get("event") == ARRIVAL_EVENT:
        assert 2.0 - 1e-9 <= N <= navigator.tunables.arrival_max_constant + 1e-9
        assert abs(_wrap(N * sigma + a - sigma)) <= navigator.tunables.arrival_max_offset + 1e-9
        assert arrives <= 0.5 * HEADING.goal_yaw_tolerance
        path = closed_form_path([0.0, 0.0], [goal.x, goal.y], N, a, sigma0=sigma, samples=400)
        end = path[-1] - path[-2]
        assert (
            abs(_wrap(math.atan2(end[1], end[0]) - heading))
            < 0.05 + 0.5 * HEADING.goal_yaw_tolerance
        )
    else:
        assert HEADING.navigation_constant == N
