"""The ROS-free navigator: law, regulation, limits, states, scan processing, both avoidance modes,
the safety layer, interception, and a property test over arbitrary observations."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from pronav_core.angles import wrap_to_pi
from pronav_core.compiled import record
from pronav_core.navigation.avoidance import AvoidanceContext, PaperAvoidance
from pronav_core.navigation.config import NavigatorConfig, NavigatorConfigError, config_for_robot
from pronav_core.navigation.family import (
    _CANDIDATE,
    _COST_WEIGHTS,
    _PATH_MEASURES,
    _PREVIOUS_CHOICE,
    FamilyAvoidance,
    free_ray_lengths,
    surface_clearance,
)
from pronav_core.navigation.family import _family_paths as family_paths
from pronav_core.navigation.family import _path_costs as path_costs
from pronav_core.navigation.guidance import LawParameters, candidate_paths, los_rate
from pronav_core.navigation.navigation_function import GridSettings, ObstacleMemory, cost_to_go
from pronav_core.navigation.navigation_function import _near_returns as near_returns
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.scan_processing import scan_obstacles, valid_beams
from pronav_core.paper.closed_form import closed_form_paths, singular_start
from pronav_core.paper.law import continuity_deviation, facing_deviation, pn_heading
from pronav_core.types import (
    Command,
    Goal,
    NavState,
    Observation,
    Pose2D,
    Scan,
    StepResult,
    Velocity,
)
from sim_node.engine import Engine
from sim_node.episode import run_episode
from sim_node.world import World, load_world, world_from_dict

CONFIG = NavigatorConfig(
    linear_speed=1.0,
    max_angular_speed=2.0,
    max_linear_accel=2.0,
    max_angular_accel=4.0,
    robot_radius=0.25,
)
LIMITS = {"v_max": 1.0, "w_max": 2.0, "a_max": 2.0, "alpha_max": 4.0}
AHEAD = Goal(10.0, 0.0)


def observe(
    x: float = 0.0,
    y: float = 0.0,
    yaw: float = 0.0,
    v: float = 0.0,
    goal: Goal | None = AHEAD,
    time: float = 0.0,
    scan: Scan | None = None,
) -> Observation:
    return Observation(time, Pose2D(x, y, yaw), Velocity(v, 0.0), goal, scan)


def ring_scan(ranges: np.ndarray) -> Scan:
    """A full-circle scan in the robot frame, beam i at -pi + i * 2 pi / n."""
    return Scan(-math.pi, 2.0 * math.pi / ranges.size, 0.05, 10.0, ranges)


def wall_scan(distance: float, beams: int = 360) -> Scan:
    """A straight wall across the heading at x = distance (robot frame), open elsewhere."""
    angles = -math.pi + 2.0 * math.pi / beams * np.arange(beams)
    with np.errstate(divide="ignore"):
        ranges = np.where(np.cos(angles) > 0.2, distance / np.cos(angles), np.inf)
    ranges = np.where(ranges > 10.0, np.inf, ranges)
    return ring_scan(ranges)


def world(
    obstacles: list[dict[str, object]],
    start: tuple[float, float, float] = (0, 0, 0),
    goal: tuple[float, float] = (10.0, 0.0),
    timeout: float = 60.0,
) -> World:
    return world_from_dict(
        {
            "robot": {"x": start[0], "y": start[1], "yaw": start[2], "radius": 0.25},
            "goal": {"x": goal[0], "y": goal[1]},
            "laser": {"beams": 360, "range_max": 10.0, "rate": 20.0},
            "limits": LIMITS,
            "timeout": timeout,
            "obstacles": obstacles,
        },
        "test",
    )


# ---------------------------------------------------------------- configuration
def test_every_config_field_carries_description_range_and_choices() -> None:
    for item in dataclasses.fields(NavigatorConfig):
        assert set(item.metadata) == {"description", "minimum", "maximum", "choices"}
        assert item.metadata["description"]


@pytest.mark.parametrize(
    ("name", "value", "reason"),
    [
        ("navigation_constant", 0.5, ">= 1.0"),
        ("avoidance_mode", "potential", "one of family, paper"),
        ("linear_speed", math.nan, "finite"),
    ],
)
def test_invalid_config_value_is_refused_with_the_reason(
    name: str, value: object, reason: str
) -> None:
    with pytest.raises(NavigatorConfigError, match=reason):
        NavigatorConfig(**{name: value})  # type: ignore[arg-type]


# ---------------------------------------------------------------- the law
def test_turn_rate_is_n_times_the_los_rate_of_18_when_the_law_holds() -> None:
    navigator = Navigator(dataclasses.replace(CONFIG, deviation_angle=0.4))
    first = navigator.step(observe(v=0.0))  # starts the law; heading must first be sigma0 + a
    assert first.state is NavState.ALIGNING
    law_heading = 0.4  # los_reference start: sigma0 = 0, so theta = N * 0 + 0.4
    result = navigator.step(observe(yaw=law_heading, v=0.8, time=0.05))
    sigma_rate = los_rate(0.0, 0.0, law_heading, 0.8, Goal(10.0, 0.0), (0.0, 0.0))
    expected = CONFIG.navigation_constant * sigma_rate
    assert result.state is NavState.TRACKING
    # the acceleration limit allows 4 rad/s^2 * 0.05 s from the previous zero command
    assert result.command.w == pytest.approx(max(expected, -0.2))
    assert expected < 0.0


def test_heading_feedback_pulls_the_heading_back_to_the_law() -> None:
    navigator = Navigator(CONFIG)
    navigator.step(observe())
    result = navigator.step(observe(yaw=0.2, v=1.0, time=0.05))  # 0.2 rad left of the law
    assert result.state is NavState.TRACKING
    assert result.command.w < 0.0


def test_robot_facing_away_is_regulated_before_the_law() -> None:
    navigator = Navigator(CONFIG)
    result = navigator.step(observe(yaw=math.pi))
    assert result.state is NavState.ALIGNING
    assert result.command.v == 0.0
    turned = navigator.step(observe(yaw=math.pi, time=0.1))
    assert abs(turned.command.w) > 0.0


def test_paper_convention_keeps_the_papers_deviation_angle() -> None:
    config = dataclasses.replace(CONFIG, los_reference="odom", deviation_angle=-math.pi / 3)
    navigator = Navigator(config)
    result = navigator.step(observe(20.0, 0.0, math.radians(210.0), goal=Goal(20.0, 20.0)))
    # Figs. 8, 9: theta0 = N sigma0 + a = 3 * 90 deg - 60 deg = 210 deg: the law holds at once
    assert result.diagnostics["a"] == pytest.approx(-math.pi / 3)
    assert result.state is NavState.TRACKING


def test_singular_start_is_replaced_by_the_heading_at_the_goal() -> None:
    config = dataclasses.replace(CONFIG, los_reference="odom")
    navigator = Navigator(config)
    # goal at 90 deg, N = 3, a = 0: the paper's law would head at 270 deg, straight away
    result = navigator.step(observe(goal=Goal(0.0, 10.0), yaw=math.pi / 2))
    assert result.state is NavState.TRACKING
    assert len(result.plan) > 0


def test_plan_is_the_closed_form_path_to_the_goal_in_the_odometry_frame() -> None:
    navigator = Navigator(dataclasses.replace(CONFIG, deviation_angle=0.5))
    result = navigator.step(observe(1.0, 2.0, 0.5, goal=Goal(9.0, 4.0)))
    plan = result.plan
    assert plan[0] == pytest.approx([1.0, 2.0])
    assert plan[-1] == pytest.approx([9.0, 4.0])
    sigma0 = math.atan2(2.0, 8.0)
    reference = closed_form_paths(math.hypot(8.0, 2.0), sigma0, [3.0], [0.5 - 2.0 * sigma0], 2000)[
        0
    ] + np.array([9.0, 4.0])
    distance = np.hypot(*(plan[:, None, :] - reference[None, :, :]).transpose(2, 0, 1))
    assert distance.min(axis=1).max() < 0.05


def test_candidate_paths_lie_on_the_closed_form_paths() -> None:
    rng = np.random.default_rng(3)
    for _ in range(40):
        r0, sigma0 = rng.uniform(1.0, 8.0), rng.uniform(-3.0, 3.0)
        N, a = rng.choice([1.5, 2.5, 4.0, 7.0]), rng.uniform(-1.5, 1.5)
        ours = candidate_paths(
            np.array([r0]), np.array([sigma0]), np.array([N]), np.array([a]), math.inf, 24
        )[0]
        reference = closed_form_paths(r0, sigma0, [N], [a], 4000)[0]
        if not np.isfinite(reference).all() or np.abs(reference).max() > 4 * r0:
            continue
        distance = np.hypot(*(ours[:, None, :] - reference[None, :, :]).transpose(2, 0, 1))
        assert distance.min(axis=1).max() < 0.01 * r0


def test_the_familys_paths_are_the_laws_formulas_to_the_bit() -> None:
    """The compiled family (_family_paths) against the numpy composition it replaced: a of
    (35)(i) or (54), candidate_paths (42) moved to each target, and the wrapped turns."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        targets = rng.uniform(-6.0, 6.0, (int(rng.integers(1, 12)), 2))
        targets[rng.random(targets.shape[0]) < 0.1] = 0.0  # a target at the robot
        ranges, sigmas = np.hypot(*targets.T), np.arctan2(targets[:, 1], targets[:, 0])
        per = 4
        N = np.tile([2.0, 4.0, 7.0, 1.0 + rng.uniform(0.0, 3.0)], targets.shape[0])
        index = np.repeat(np.arange(targets.shape[0]), per)
        realign = np.tile(np.arange(per) == per - 1, targets.shape[0])
        heading = float(rng.choice([0.0, -0.0, rng.uniform(-math.pi, math.pi)]))
        layout = np.zeros(index.size, dtype=_CANDIDATE)
        layout["N"], layout["target"], layout["realign"] = N, index, realign
        layout.flags.writeable = False
        paths, points = family_paths(targets, ranges, sigmas, layout, heading, 4.0, 16)
        turn, to_face = paths["turn"], paths["to_face"]
        expected_sigma = sigmas[index]
        a = np.where(
            realign,
            facing_deviation(expected_sigma, N),
            continuity_deviation(1.0, heading, 0.0, N, expected_sigma),
        )
        expected = (
            candidate_paths(ranges[index], expected_sigma, N, a, 4.0, 16)
            + targets[index][:, None, :]
        )
        np.testing.assert_array_equal(turn, np.abs(wrap_to_pi(expected_sigma - heading)))
        np.testing.assert_array_equal(to_face, np.abs(wrap_to_pi(expected_sigma)))
        np.testing.assert_array_equal(points, expected)


def test_the_familys_costs_are_the_weighted_sum_to_the_bit() -> None:
    """The compiled cost per path (_path_costs) against its terms summed with numpy: length,
    cost-to-go, turning, margins, realigning, the change of target or N, the goal preference,
    inf where not free."""
    rng = np.random.default_rng(12)
    weights = rng.uniform(0.1, 3.0, 8)
    for _ in range(200):
        targets = rng.uniform(-4.0, 4.0, (int(rng.integers(1, 10)), 2))
        index = np.repeat(np.arange(targets.shape[0]), 4)
        count = index.size
        N = rng.choice([2.0, 4.0, 7.0], count)
        realign = rng.random(count) < 0.25
        feasible = rng.random(count) < 0.8
        terms = [rng.uniform(0.0, 5.0, count) for _ in range(6)]
        length, to_go, turning, within, uncomfortable, turn = terms
        previous = rng.uniform(-4.0, 4.0, 2) if rng.random() < 0.7 else None
        previous_N, s2m = float(rng.choice([2.0, 4.0])), 0.4
        paths = np.zeros(count, dtype=_CANDIDATE)
        paths["N"], paths["target"], paths["realign"], paths["turn"] = N, index, realign, turn
        paths.flags.writeable = False
        measures = np.zeros(count, dtype=_PATH_MEASURES)
        measures["turning"], measures["feasible"] = turning, feasible
        measures["within_margin"], measures["uncomfortable"] = within, uncomfortable
        turn_w, margin_w, soft_w, realign_cost, same_target, n_cost, switch, preference = weights
        choice = record(
            _PREVIOUS_CHOICE,
            chosen=previous is not None,
            x=previous[0] if previous is not None else 0.0,
            y=previous[1] if previous is not None else 0.0,
            N=previous_N,
        )
        cost_weights = record(
            _COST_WEIGHTS,
            seconds_to_metres=s2m,
            turn_weight=turn_w,
            margin_weight=margin_w,
            soft_weight=soft_w,
            realign_cost=realign_cost,
            same_target=same_target,
            n_change_cost=n_cost,
            switch_cost=switch,
            goal_preference=preference,
        )
        cost = path_costs(paths, measures, length, to_go, targets, choice, cost_weights)
        expected = (
            length
            + to_go
            + turn_w * turning * s2m
            + margin_w * within
            + soft_w * uncomfortable
            + np.where(realign, realign_cost + turn * s2m, 0.0)
        )
        if previous is not None:
            same = np.hypot(*(targets - previous).T) < same_target
            same[0] = True
            expected += np.where(same[index], n_cost * np.abs(N - previous_N), switch)
        expected[index == 0] -= preference
        np.testing.assert_array_equal(cost, np.where(feasible, expected, np.inf))


# ---------------------------------------------------------------- speeds and limits
def test_commands_respect_speed_and_acceleration_limits() -> None:
    navigator = Navigator(CONFIG)
    last = Command(0.0, 0.0)
    for k in range(40):
        result = navigator.step(observe(yaw=0.3 * math.sin(k), v=last.v, time=0.05 * k))
        command = result.command
        assert 0.0 <= command.v <= CONFIG.linear_speed
        assert abs(command.w) <= CONFIG.max_angular_speed
        if k:
            assert abs(command.v - last.v) <= CONFIG.max_linear_accel * 0.05 + 1e-9
            assert abs(command.w - last.w) <= CONFIG.max_angular_accel * 0.05 + 1e-9
        last = command


def test_speed_drops_near_the_goal_so_that_the_robot_can_stop_there() -> None:
    speeds = {}
    for distance in (10.0, 0.3):
        navigator = Navigator(CONFIG)
        for k in range(15):
            command = navigator.step(
                observe(v=1.0, time=0.05 * k, goal=Goal(distance, 0.0))
            ).command
        speeds[distance] = command.v
    assert speeds[10.0] == pytest.approx(1.0)
    # v <= sqrt(2 a_max (r - tol / 2)): 0.84 m/s at 0.3 m with a_max = 2 m/s^2
    assert speeds[0.3] == pytest.approx(math.sqrt(2.0 * 2.0 * (0.3 - 0.125)))


def test_speed_is_scaled_when_the_turn_rate_saturates() -> None:
    config = dataclasses.replace(
        CONFIG, max_angular_accel=100.0, max_linear_accel=50.0, deviation_angle=0.8
    )
    navigator = Navigator(config)
    goal = Goal(0.6, 0.0)
    navigator.step(observe(yaw=0.8, goal=goal))
    result = navigator.step(observe(yaw=0.8, v=1.0, time=0.05, goal=goal))
    wanted_w = 3.0 * los_rate(0.0, 0.0, 0.8, 1.0, goal, (0.0, 0.0))
    assert abs(wanted_w) > config.max_angular_speed
    assert result.command.w == pytest.approx(-config.max_angular_speed)
    # the curvature w / v of the law is kept: v scaled by w_max / |w|
    assert result.command.v == pytest.approx(config.max_angular_speed / abs(wanted_w))


# ---------------------------------------------------------------- states
def test_no_goal_is_idle_and_stopped() -> None:
    result = Navigator(CONFIG).step(observe(goal=None))
    assert result.state is NavState.IDLE
    assert result.command == Command(0.0, 0.0)


def test_goal_within_tolerance_is_reached_with_a_zero_command() -> None:
    result = Navigator(CONFIG).step(observe(goal=Goal(0.1, 0.1), v=0.5))
    assert result.state is NavState.REACHED
    assert result.command == Command(0.0, 0.0)


def test_no_progress_within_the_timeout_fails_and_stops() -> None:
    navigator = Navigator(dataclasses.replace(CONFIG, progress_timeout=2.0))
    states = [navigator.step(observe(time=0.1 * k)).state for k in range(30)]  # never moves
    assert states[5] is not NavState.FAILED
    assert states[-1] is NavState.FAILED
    assert navigator.step(observe(time=3.1)).command == Command(0.0, 0.0)


def test_new_goal_preempts_the_failed_one() -> None:
    navigator = Navigator(dataclasses.replace(CONFIG, progress_timeout=1.0))
    for k in range(30):
        navigator.step(observe(time=0.1 * k))
    assert navigator.state is NavState.FAILED
    result = navigator.step(observe(time=3.0, goal=Goal(-5.0, 0.0)))
    assert result.state is NavState.ALIGNING  # a new law toward the new goal, behind


def test_non_finite_observation_gives_a_zero_command() -> None:
    navigator = Navigator(CONFIG)
    result = navigator.step(observe(x=math.nan))
    assert result.command == Command(0.0, 0.0)


# ---------------------------------------------------------------- scan to obstacles
def test_invalid_beams_are_ignored_and_too_close_is_an_obstacle() -> None:
    ranges = np.array([1.0, math.nan, math.inf, 0.01, 20.0, -math.inf, 2.0])
    scan = Scan(0.0, 0.1, 0.05, 10.0, ranges)
    assert list(valid_beams(scan)) == [True, False, False, False, False, True, True]
    obstacles = scan_obstacles(scan, Pose2D(0.0, 0.0, 0.0), CONFIG)
    assert obstacles.points.shape == (3, 2)


def test_a_wall_is_split_into_tight_inflated_circles_in_the_odometry_frame() -> None:
    obstacles = scan_obstacles(wall_scan(2.0), Pose2D(1.0, -1.0, math.pi / 2), CONFIG)
    assert obstacles.raw_radii.max() <= 0.5 * CONFIG.cluster_size + 0.02
    assert obstacles.radii == pytest.approx(obstacles.raw_radii + CONFIG.inflation)
    # the wall is 2 m ahead of a robot facing +y at (1, -1): y = 1 in the odometry frame
    assert obstacles.centres[:, 1] == pytest.approx(np.full(len(obstacles.radii), 1.0), abs=0.1)
    points = obstacles.points
    gaps = np.hypot(*(points[:, None, :] - obstacles.local_centres[None, :, :]).transpose(2, 0, 1))
    assert (gaps.min(axis=1) <= obstacles.raw_radii[gaps.argmin(axis=1)] + 1e-9).all()


# ---------------------------------------------------------------- avoidance
@pytest.mark.parametrize("mode", ["family", "paper"])
def test_both_modes_avoid_an_obstacle_across_the_line_of_sight(mode: str) -> None:
    scene = world([{"type": "circle", "x": 5.0, "y": 0.0, "radius": 1.0}])
    result = run_episode(scene, Navigator(dataclasses.replace(CONFIG, avoidance_mode=mode)))
    assert result.success
    assert not result.collision
    assert np.abs(result.trajectory.y).max() > 1.0  # it went round, not through


@pytest.mark.parametrize("mode", ["family", "paper"])
def test_both_modes_go_round_the_papers_rectangle(mode: str) -> None:
    scene = world(
        [{"type": "polygon", "points": [[4, -2], [7, -2], [7, 2], [4, 2]]}],
        start=(10.0, 0.0, math.pi),
        goal=(0.0, 0.0),
    )
    result = run_episode(scene, Navigator(dataclasses.replace(CONFIG, avoidance_mode=mode)))
    assert result.success
    assert not result.collision


class WithoutPlan:
    """The navigator with its scan-time hook ignored: every step works out its scan itself."""

    def __init__(self, navigator: Navigator) -> None:
        self.navigator = navigator

    def reset(self) -> None:
        self.navigator.reset()

    def observe_scan(self, observation: Observation) -> None:
        """Ignored on purpose."""

    def step(self, observation: Observation) -> StepResult:
        return self.navigator.step(observation)


@pytest.mark.parametrize("mode", ["family", "paper"])
def test_planning_each_scan_where_it_was_taken_changes_no_command(mode: str) -> None:
    """run_episode plans every new scan at the robot's pose of that instant: the same work the
    step would do, so the run is the same to the bit."""
    scene = world(
        [{"type": "polygon", "points": [[4, -2], [7, -2], [7, 2], [4, 2]]}],
        start=(10.0, 0.0, math.pi),
        goal=(0.0, 0.0),
    )
    config = dataclasses.replace(CONFIG, avoidance_mode=mode)
    planned = run_episode(scene, Navigator(config))
    unplanned = run_episode(scene, WithoutPlan(Navigator(config)))
    assert planned.success and planned.trajectory.t.size > 100
    for column in ("t", "x", "y", "yaw", "v", "w"):
        np.testing.assert_array_equal(
            getattr(planned.trajectory, column), getattr(unplanned.trajectory, column)
        )


def test_steps_between_scans_follow_the_planned_law_with_the_safety_layer() -> None:
    """Laser at half the control rate: every other step reuses the last scan's plan; the run
    still goes round the obstacle without touching it."""
    scene = dataclasses.replace(
        world([{"type": "circle", "x": 5.0, "y": 0.0, "radius": 1.0}]),
        laser=dataclasses.replace(world([]).laser, rate=10.0),
    )
    result = run_episode(scene, Navigator(CONFIG), control_rate=20.0)
    assert result.success and not result.collision
    assert np.abs(result.trajectory.y).max() > 1.0


def test_family_mode_leaves_a_u_shaped_trap() -> None:
    scene = world(
        [
            {"type": "polygon", "points": [[6.0, -3.0], [6.4, -3.0], [6.4, 3.0], [6.0, 3.0]]},
            {"type": "polygon", "points": [[3.0, 2.6], [6.0, 2.6], [6.0, 3.0], [3.0, 3.0]]},
            {"type": "polygon", "points": [[3.0, -3.0], [6.0, -3.0], [6.0, -2.6], [3.0, -2.6]]},
        ],
        goal=(11.0, 0.0),
        timeout=90.0,
    )
    result = run_episode(scene, Navigator(CONFIG))
    assert result.success
    assert not result.collision


def _context(law: LawParameters, scan: Scan) -> AvoidanceContext:
    pose = Pose2D(0.0, 0.0, 0.0)
    return AvoidanceContext(
        pose, Velocity(1.0, 0.0), Goal(10.0, 0.0), law, scan_obstacles(scan, pose, CONFIG), 0.0
    )


def test_paper_mode_switches_to_a_free_subgoal_with_a_continuous_heading() -> None:
    law = LawParameters(N=3.0, a=0.0, target=Goal(10.0, 0.0), sigma=0.0)
    guidance = PaperAvoidance(CONFIG).guide(_context(law, wall_scan(2.0)))
    assert guidance.avoiding
    assert guidance.law.target != Goal(10.0, 0.0)
    assert guidance.law.heading() == pytest.approx(law.heading())  # (54)


def test_paper_mode_keeps_the_law_when_the_way_is_free() -> None:
    law = LawParameters(N=3.0, a=0.0, target=Goal(10.0, 0.0), sigma=0.0)
    guidance = PaperAvoidance(CONFIG).guide(_context(law, ring_scan(np.full(360, np.inf))))
    assert not guidance.avoiding
    assert guidance.law is law


def test_family_mode_rejects_every_path_through_a_wall() -> None:
    law = LawParameters(N=3.0, a=0.0, target=Goal(10.0, 0.0), sigma=0.0)
    family = FamilyAvoidance(CONFIG)
    guidance = family.guide(_context(law, wall_scan(1.5)))
    chosen = family.last_family
    assert chosen is not None
    assert guidance.law.target != Goal(10.0, 0.0)
    obstacles = scan_obstacles(wall_scan(1.5), Pose2D(0.0, 0.0, 0.0), CONFIG)
    surface = surface_clearance(chosen.points, obstacles.local_centres, obstacles.raw_radii)
    feasible = np.isfinite(chosen.cost)
    assert feasible.any()
    assert (surface[feasible] >= CONFIG.robot_radius).all()
    assert (surface[~feasible].min(axis=1) < CONFIG.robot_radius + 0.1).all()


def test_free_rays_and_surface_clearance_agree_with_marching_and_direct_distances() -> None:
    rng = np.random.default_rng(11)
    angles = np.linspace(-2.5, 2.5, 51)
    units = np.stack((np.cos(angles), np.sin(angles)), axis=1)
    centres = rng.uniform(-4.0, 4.0, (12, 2))
    radii = rng.uniform(0.2, 0.8, 12)
    centres[0], radii[0] = (0.3, 0.0), 0.5  # one contains the origin
    free = free_ray_lengths(units, centres, radii, 3.0, 0.1)
    shrunk = np.minimum(radii, np.hypot(*centres.T) - 0.1)
    for unit, length in zip(units, free, strict=True):
        march = np.linspace(0.0, 3.0, 3001)[:, None] * unit  # 1 mm steps
        depth = shrunk - np.hypot(*(march[:, None, :] - centres[None]).transpose(2, 0, 1))
        entering = (depth > 0.0) & (np.gradient(depth, axis=0) > 0.0)  # going deeper
        expected = march[np.argmax(entering.any(axis=1))] if entering.any() else march[-1]
        assert abs(length - np.hypot(*expected)) < 2e-3
    points = rng.uniform(-5.0, 5.0, (7, 9, 2))
    points[3, 4] = np.nan
    direct = (
        np.hypot(*(points[:, :, None, :] - centres[None, None]).transpose(3, 0, 1, 2)) - radii
    ).min(axis=2)
    clearance = surface_clearance(points, centres, radii)
    np.testing.assert_allclose(clearance, direct, rtol=0.0, atol=1e-12)
    assert np.isnan(clearance[3, 4])
    assert np.isinf(surface_clearance(points, np.empty((0, 2)), np.empty(0))).all()


def test_navigation_function_goes_round_a_wall() -> None:
    wall = np.stack((np.full(41, 3.0), np.linspace(-2.0, 2.0, 41)), axis=-1)
    settings = GridSettings(cell=0.25, half_width=5.0, inflation=0.2, depth=0.5)
    field = cost_to_go(wall, (0.0, 0.0), (6.0, 0.0), settings)
    here = field.at(np.array([[0.0, 0.0]]))[0]
    assert here > 6.0 + 1.0  # longer than the straight line through the wall
    way = field.descend((0.0, 0.0), 2.5)
    assert abs(way[1]) > 1.0  # toward one end of the wall


def test_memory_forgets_a_return_that_a_later_scan_sees_through() -> None:
    memory = ObstacleMemory(cell=0.25, half_width=5.0, memory=60.0)
    beams = (-math.pi, 2.0 * math.pi / 360, np.full(360, 10.0))
    memory.update(
        0.0, (0.0, 0.0, 0.0), np.array([[2.0, 0.0]]), (beams[0], beams[1], np.full(360, 2.0))
    )
    assert memory.occupied(1.0, (-1.0, -1.0), 17)[12, 4]  # (2, 0) from (-1, -1) in 0.25 cells
    assert memory.occupied(1.0, (-1.0, -1.0), 17).sum() == 1
    memory.update(1.0, (0.0, 0.0, 0.0), np.empty((0, 2)), beams)
    assert not memory.occupied(1.0, (-1.0, -1.0), 17).any()


# ---------------------------------------------------------------- safety
def test_scans_of_a_laser_mounted_ahead_are_seen_from_the_robot_centre() -> None:
    """A wall 0.4 m from a laser mounted 0.2 m ahead is 0.6 m from the robot: its returns,
    seen from the robot's centre, lie where a centred laser 0.6 m from the wall puts them."""
    origin = Pose2D(1.0, 2.0, 0.5)
    mounted = dataclasses.replace(wall_scan(0.4), mount=Pose2D(0.2, 0.0, 0.0))
    centred = scan_obstacles(wall_scan(0.6), origin, CONFIG)
    ahead = scan_obstacles(mounted, origin, CONFIG)
    assert ahead.points[:, 0] == pytest.approx(np.full(len(ahead.points), 0.6))
    assert ahead.laser_pose().x == pytest.approx(1.0 + 0.2 * math.cos(0.5))
    for obstacles in (centred, ahead):
        assert obstacles.points_from(origin)[:, 0] == pytest.approx(0.6)


def test_an_older_scan_is_seen_from_where_the_robot_is_now() -> None:
    """A wall 0.6 m ahead when scanned is 0.35 m ahead after driving 0.25 m, and on the
    robot's right once it has turned left by 90 deg."""
    obstacles = scan_obstacles(wall_scan(0.6), Pose2D(1.0, 2.0, 0.5), CONFIG)
    moved = Pose2D(1.0 + 0.25 * math.cos(0.5), 2.0 + 0.25 * math.sin(0.5), 0.5)
    assert obstacles.points_from(moved)[:, 0] == pytest.approx(np.full(len(obstacles.points), 0.35))
    turned = Pose2D(1.0, 2.0, 0.5 + math.pi / 2)
    assert obstacles.points_from(turned)[:, 1].max() < 0.0


def test_safety_layer_keeps_the_disc_out_of_a_wall_it_is_driven_at() -> None:
    """A navigator whose law points straight at a wall (no avoidance possible) never touches it."""
    scene = world(
        [{"type": "polygon", "points": [[3, -5], [3.5, -5], [3.5, 5], [3, 5]]}],
        goal=(6.0, 0.0),
        timeout=15.0,
    )
    config = dataclasses.replace(CONFIG, avoidance_mode="paper", active_region=0.1)
    result = run_episode(scene, Navigator(config))
    assert not result.collision
    assert result.min_clearance > 0.0


# ---------------------------------------------------------------- moving goal
def test_moving_goal_is_intercepted() -> None:
    scene = world([], goal=(8.0, -3.0))
    engine = Engine(scene)
    navigator = Navigator(dataclasses.replace(CONFIG, goal_tolerance=0.3))
    goal_velocity = (0.0, 0.4)  # the goal crosses the robot's way at 0.4 m/s
    reached_at = None
    for k in range(600):
        time = 0.05 * k
        goal = Goal(8.0 + goal_velocity[0] * time, -3.0 + goal_velocity[1] * time)
        result = navigator.step(
            Observation(time, engine.pose(), engine.velocity(), goal, engine.scan())
        )
        if result.state is NavState.REACHED:
            reached_at = time
            break
        engine.step({"robot": result.command}, 0.05)
    assert reached_at is not None
    assert reached_at < 15.0


# ---------------------------------------------------------------- property
finite = st.floats(-50.0, 50.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    x=finite,
    y=finite,
    yaw=st.floats(-10.0, 10.0),
    v=st.floats(-3.0, 3.0),
    gx=finite,
    gy=finite,
    ranges=st.lists(
        st.one_of(st.floats(0.0, 12.0), st.just(math.inf), st.just(-math.inf), st.just(math.nan)),
        min_size=8,
        max_size=64,
    ),
    mode=st.sampled_from(["family", "paper"]),
)
def test_command_is_always_finite_and_within_limits(
    x: float, y: float, yaw: float, v: float, gx: float, gy: float, ranges: list[float], mode: str
) -> None:
    navigator = Navigator(dataclasses.replace(CONFIG, avoidance_mode=mode))
    scan = ring_scan(np.array(ranges))
    for k in range(3):
        result = navigator.step(
            Observation(0.05 * k, Pose2D(x, y, yaw), Velocity(v, 0.0), Goal(gx, gy), scan)
        )
        command = result.command
        assert math.isfinite(command.v) and math.isfinite(command.w)
        assert 0.0 <= command.v <= CONFIG.linear_speed
        assert abs(command.w) <= CONFIG.max_angular_speed
        assert all(math.isfinite(value) for value in result.plan.ravel())


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["family", "paper"])
def test_the_papers_figure_14_is_crossed_to_its_goal_in_both_modes(mode: str) -> None:
    """The paper's longest run (Fig. 14: 145 m among many obstacles), ROS-free: the DDS closed
    loops leave it out for its length (test/ros/test_closed_loop.py)."""
    world = load_world(Path(__file__).resolve().parents[2] / "worlds/fig14_multi_obstacle.yaml")
    result = run_episode(world, Navigator(config_for_robot(world.robot_limits(), mode)))
    assert result.success and not result.collision, result.final_state


@settings(max_examples=300, deadline=None)
@given(
    st.floats(1.0, 10.0),
    st.floats(-20.0, 20.0),
    st.floats(-20.0, 20.0),
    st.sampled_from([1e-9, 1e-3, 0.1]),
    st.booleans(),
)
def test_the_laws_heading_singular_start_and_switch_are_the_papers_on_floats(
    N: float, sigma: float, a: float, margin: float, aimed: bool
) -> None:
    if aimed:  # right at (or near) the singular start x = pi (44)
        a = math.pi - (N - 1.0) * sigma + 0.5 * margin
    law = LawParameters(N=N, a=a, target=Goal(1.0, 0.0), sigma=sigma)
    assert law.heading() == float(pn_heading(sigma, N, a))
    assert law.is_singular(margin) == bool(singular_start(sigma, N, a, margin))
    switched = law.switched(Goal(-2.0, 3.0), N + 1.0, 0.5, -0.5)
    assert switched.a == float(continuity_deviation(N, sigma, a, N + 1.0, switched.sigma))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.05, 1.0), st.floats(0.05, 1.2))
def test_the_grids_blocked_cells_and_weights_are_the_distance_transforms(
    seed: int, inflation: float, caution: float
) -> None:
    """cost_to_go's cells near the returns, worked out within reach of them only: those of the
    Euclidean distance transform of the whole grid (scipy's)."""
    rng = np.random.default_rng(seed)
    occupied = rng.random((49, 49)) < rng.uniform(0.0, 0.05)
    clearance = (
        ndimage.distance_transform_edt(~occupied) * 0.25
        if occupied.any()
        else np.full(occupied.shape, np.inf)
    )
    blocked, weight = near_returns(occupied, 0.25, inflation, caution, 2.0)
    np.testing.assert_array_equal(blocked, clearance < inflation)
    np.testing.assert_array_equal(weight, np.where(clearance < caution, 3.0, 1.0))
