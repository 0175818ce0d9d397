"""The engine: exact unicycle arcs, limits, collisions, scans, clearance, closed-loop episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pronav_core.types import STOP, Command, NavState, Observation, Pose2D, StepResult
from sim_node.engine import Engine
from sim_node.episode import EpisodeError, run_episode
from sim_node.geometry import PolygonSet, distance_to_circles
from sim_node.sweep import Motion
from sim_node.world import world_from_dict

FAST_LIMITS = {"v_max": 5.0, "w_max": 5.0, "a_max": 1e6, "alpha_max": 1e6}


def make_engine(**data) -> Engine:
    return Engine(world_from_dict(data, "test.yaml"))


def closed_form_pose(x0, y0, yaw0, v, w, t):
    """The unicycle (1) with constant (v, w) integrated by hand."""
    if abs(w) < 1e-6:  # the limit w -> 0, to second order
        return (
            x0 + v * t * math.cos(yaw0) - 0.5 * v * w * t * t * math.sin(yaw0),
            y0 + v * t * math.sin(yaw0) + 0.5 * v * w * t * t * math.cos(yaw0),
            yaw0 + w * t,
        )
    return (
        x0 + v / w * (math.sin(yaw0 + w * t) - math.sin(yaw0)),
        y0 - v / w * (math.cos(yaw0 + w * t) - math.cos(yaw0)),
        yaw0 + w * t,
    )


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(-2.0, 2.0),
    w=st.floats(-3.0, 3.0),
    yaw=st.floats(-math.pi, math.pi),
    dt=st.sampled_from([0.01, 0.05, 0.5]),
    steps=st.integers(1, 40),
)
def test_constant_command_follows_the_closed_form_arc(v, w, yaw, dt, steps):
    engine = make_engine(robot={"x": 1.0, "y": -2.0, "yaw": yaw}, limits=FAST_LIMITS)
    for _ in range(steps):
        engine.step({"robot": Command(v, w)}, dt)
    x, y, theta = closed_form_pose(1.0, -2.0, yaw, v, w, steps * dt)
    pose = engine.pose("robot")
    assert pose.x == pytest.approx(x, abs=1e-9)
    assert pose.y == pytest.approx(y, abs=1e-9)
    assert math.remainder(pose.yaw - theta, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert engine.distance_travelled() == pytest.approx(abs(v) * steps * dt, abs=1e-9)
    assert engine.time == pytest.approx(steps * dt)


def test_a_quarter_turn_in_one_large_step_lands_on_the_circle():
    engine = make_engine(limits=FAST_LIMITS)
    engine.step({"robot": Command(1.0, 1.0)}, math.pi / 2)
    pose = engine.pose()
    assert (pose.x, pose.y, pose.yaw) == pytest.approx((1.0, 1.0, math.pi / 2), abs=1e-12)


def test_commands_are_clamped_and_accelerations_limited():
    engine = make_engine(limits={"v_max": 1.0, "w_max": 2.0, "a_max": 2.0, "alpha_max": 4.0})
    engine.step({"robot": Command(5.0, -9.0)}, 0.1)
    assert (engine.velocity().v, engine.velocity().w) == pytest.approx((0.2, -0.4))
    for _ in range(20):
        engine.step({"robot": Command(5.0, -9.0)}, 0.1)
    velocity = engine.velocity()
    assert (velocity.v, velocity.w) == (1.0, -2.0)
    engine.step({}, 0.1)  # a robot without a command is commanded to stop
    assert engine.velocity().v == pytest.approx(0.8)


def test_non_finite_and_unknown_commands_are_refused():
    engine = make_engine()
    with pytest.raises(ValueError, match="not finite"):
        engine.step({"robot": Command(float("nan"), 0.0)}, 0.1)
    with pytest.raises(KeyError, match="unknown robots"):
        engine.step({"robbie": STOP}, 0.1)
    with pytest.raises(ValueError, match="must be > 0"):
        engine.step({}, 0.0)
    assert engine.time == 0.0 and engine.pose() == Pose2D(0.0, 0.0, 0.0)


def test_set_pose_refuses_a_pose_inside_an_obstacle():
    square = {"type": "polygon", "points": [[2, -2], [6, -2], [6, 2], [2, 2]]}
    engine = make_engine(obstacles=[square])
    with pytest.raises(ValueError, match="into an obstacle"):
        engine.set_pose("robot", Pose2D(4.0, 0.0, 0.0))
    engine.set_pose("robot", Pose2D(1.75, 0.0, 1.0))  # touching is allowed
    assert engine.pose() == Pose2D(1.75, 0.0, 1.0)


def test_driving_into_a_circle_stops_at_contact_and_reports_it_once():
    engine = make_engine(
        robot={"radius": 0.5},
        limits=FAST_LIMITS,
        obstacles=[{"type": "circle", "x": 5.0, "y": 0.0, "radius": 1.0}],
    )
    events = []
    for _ in range(10):
        events += engine.step({"robot": Command(1.0, 0.0)}, 1.0)
    assert len(events) == 1
    event = events[0]
    assert event.time == pytest.approx(3.5)
    assert (event.x, event.y) == pytest.approx((3.5, 0.0))
    assert event.obstacle.startswith("circle 0")
    assert engine.pose().x == pytest.approx(3.5)
    assert engine.velocity().v == 0.0
    assert engine.clearance() == pytest.approx(0.0, abs=1e-9)
    engine.step({"robot": Command(-1.0, 0.0)}, 1.0)
    assert engine.pose().x == pytest.approx(2.5)
    assert engine.collision_count() == 1


def test_driving_into_a_polygon_face_and_corner():
    square = {"type": "polygon", "points": [[4, -2], [7, -2], [7, 2], [4, 2]]}
    face = make_engine(robot={"radius": 0.25}, limits=FAST_LIMITS, obstacles=[square])
    [event] = face.step({"robot": Command(1.0, 0.0)}, 10.0)
    assert (event.x, event.y, event.obstacle) == (pytest.approx(3.75), 0.0, "polygon 0")
    corner = make_engine(robot={"y": 2.1}, limits=FAST_LIMITS, obstacles=[square])
    [event] = corner.step({"robot": Command(1.0, 0.0)}, 10.0)
    assert math.hypot(event.x - 4.0, event.y - 2.0) == pytest.approx(0.25)
    assert event.x < 4.0


def test_robots_collide_with_each_other_and_see_each_other():
    engine = make_engine(
        robots=[{"name": "r1", "x": 0.0}, {"name": "r2", "x": 3.0, "yaw": math.pi}],
        limits=FAST_LIMITS,
    )
    scan = engine.scan("r1")
    assert scan.ranges[np.argmin(np.abs(scan.angles))] == pytest.approx(2.75)
    events = engine.step({"r1": Command(1.0, 0.0), "r2": STOP}, 5.0)
    assert [(e.robot, e.obstacle) for e in events] == [("r1", "robot r2")]
    assert engine.pose("r1").x == pytest.approx(2.5)


def contact_world(obstacle_x, obstacle_y, radius, square_angle):
    square = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * 0.6
    rotation = np.array(
        [
            [math.cos(square_angle), -math.sin(square_angle)],
            [math.sin(square_angle), math.cos(square_angle)],
        ]
    )
    points = (square @ rotation.T + [-obstacle_x, obstacle_y]).tolist()
    return {
        "robot": {"radius": 0.3},
        "limits": FAST_LIMITS,
        "obstacles": [
            {"type": "circle", "x": obstacle_x, "y": obstacle_y, "radius": radius},
            {"type": "polygon", "points": points},
        ],
    }


@settings(max_examples=80, deadline=None)
@given(
    obstacle_x=st.floats(1.2, 3.0),
    obstacle_y=st.floats(-2.0, 2.0),
    radius=st.floats(0.1, 1.0),
    square_angle=st.floats(0.0, math.pi),
    v=st.floats(-2.0, 2.0),
    w=st.floats(-2.0, 2.0),
)
def test_the_swept_disc_stops_at_its_first_contact_and_never_enters(
    obstacle_x, obstacle_y, radius, square_angle, v, w
):
    data = contact_world(obstacle_x, obstacle_y, radius, square_angle)
    try:
        world = world_from_dict(data, "test.yaml")
    except ValueError:
        return  # start overlaps an obstacle: refused, tested in test_sim_world
    engine = Engine(world)
    duration = 1.5
    events = engine.step({"robot": Command(v, w)}, duration)
    end = duration if not events else events[0].time
    polygons = PolygonSet(world.polygons)
    motion = Motion(0.0, 0.0, 0.0, v, w, duration, 0.3)
    for t in np.linspace(0.0, end, 300):
        x, y, _ = motion.at(float(t))
        gap = (
            min(
                distance_to_circles(np.array([x, y]), world.circles).min(),
                polygons.signed_distance(np.array([x, y])),
            )
            - 0.3
        )
        assert gap > -1e-7, f"disc inside an obstacle at t = {t}"
    if events:
        assert engine.clearance() == pytest.approx(0.0, abs=1e-7)
        assert (engine.pose().x, engine.pose().y) == pytest.approx((events[0].x, events[0].y))


def test_scan_noise_is_seeded_and_ranges_follow_rep_117():
    data = {
        "laser": {"beams": 8, "range_min": 0.5, "range_max": 4.0, "noise_std": 0.01},
        "robot": {"radius": 0.1},
        "obstacles": [
            {"type": "circle", "x": 2.0, "y": 0.0, "radius": 0.5},
            {"type": "circle", "x": 0.0, "y": 0.6, "radius": 0.3},
        ],
    }
    first, second = Engine(world_from_dict(data)), Engine(world_from_dict(data))
    other_seed = Engine(world_from_dict(data), seed=1)
    ranges = first.scan().ranges
    np.testing.assert_array_equal(ranges, second.scan().ranges)
    assert not np.array_equal(ranges, other_seed.scan().ranges)
    angles = first.scan().angles
    assert ranges[np.argmin(np.abs(angles))] == pytest.approx(1.5, abs=0.05)
    assert ranges[np.argmin(np.abs(angles - math.pi / 2))] == -np.inf  # 0.3 m < range_min
    assert ranges[np.argmin(np.abs(angles + math.pi / 2))] == np.inf


def test_clearance_is_the_gap_from_disc_edge_to_the_nearest_obstacle():
    engine = make_engine(
        robot={"radius": 0.25},
        obstacles=[
            {"type": "circle", "x": 3.0, "y": 0.0, "radius": 1.0},
            {"type": "polygon", "points": [[-1, 1.5], [1, 1.5], [1, 3], [-1, 3]]},
        ],
    )
    assert engine.clearance() == pytest.approx(1.25)
    engine.set_pose("robot", Pose2D(0.0, -1.0, 0.0))
    assert engine.clearance() == pytest.approx(math.hypot(3.0, 1.0) - 1.25)
    assert make_engine().clearance() == math.inf


class DriveToGoal:
    """Test-only controller: full speed, proportional turn toward the goal."""

    def __init__(self, speed: float = 1.0, gain: float = 2.0) -> None:
        self.speed, self.gain = speed, gain
        self.observations: list[Observation] = []

    def reset(self) -> None:
        self.observations.clear()

    def observe_scan(self, observation: Observation) -> None:
        """Steers by the goal alone: nothing to do with a scan."""

    def step(self, observation: Observation) -> StepResult:
        self.observations.append(observation)
        assert observation.goal is not None
        pose = observation.pose
        bearing = math.atan2(observation.goal.y - pose.y, observation.goal.x - pose.x)
        error = math.remainder(bearing - pose.yaw, 2 * math.pi)
        return StepResult(Command(self.speed, self.gain * error), NavState.TRACKING)


def test_episode_reaches_a_goal_in_an_empty_world():
    world = world_from_dict(
        {
            "robot": {"yaw": math.pi / 2},
            "goal": {"x": 5.0, "y": 0.0},
            "laser": {"rate": 10.0},
            "timeout": 30.0,
        }
    )
    controller = DriveToGoal()
    seen: list[tuple[Observation, StepResult]] = []
    result = run_episode(
        world, controller, control_rate=20.0, on_step=lambda obs, res: seen.append((obs, res))
    )
    assert result.success and not result.collision and not result.timeout
    assert math.hypot(result.trajectory.x[-1] - 5.0, result.trajectory.y[-1]) <= 0.25
    assert 4.75 <= result.path_length <= 7.0
    assert len(seen) == len(result.trajectory.t) - 1
    assert result.time == pytest.approx(seen[-1][0].time + 0.05)
    scan_ids = [id(obs.scan) for obs, _ in seen]
    assert len(set(scan_ids)) == math.ceil(len(seen) / 2)  # a new scan every other control step
    assert result.mean_abs_w > 0.0
    assert result.min_clearance == math.inf


def test_episode_ends_at_a_collision_with_the_event():
    world = world_from_dict(
        {
            "goal": {"x": 10.0, "y": 0.0},
            "obstacles": [{"type": "circle", "x": 5.0, "y": 0.0, "radius": 1.0}],
        }
    )
    result = run_episode(world, DriveToGoal())
    assert result.collision and not result.success and not result.timeout
    assert result.collision_event is not None
    assert result.collision_event.x == pytest.approx(3.75)
    assert result.trajectory.x[-1] == pytest.approx(3.75)
    assert result.min_clearance == pytest.approx(0.0, abs=1e-9)


def test_episode_times_out_when_the_controller_stays_put():
    world = world_from_dict({"goal": {"x": 3.0, "y": 0.0}, "timeout": 2.0})

    class Stay(DriveToGoal):
        def step(self, observation: Observation) -> StepResult:
            return StepResult(STOP, NavState.IDLE)

    result = run_episode(world, Stay(), control_rate=10.0)
    assert result.timeout and not result.success and not result.collision
    assert result.time == pytest.approx(2.0)
    assert result.path_length == 0.0


def test_episode_needs_a_goal():
    with pytest.raises(EpisodeError, match="has no goal"):
        run_episode(world_from_dict({}, "nogoal.yaml"), DriveToGoal())
