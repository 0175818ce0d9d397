"""Closed-loop runs: several robots at once, moving goals, laser dropouts, noisy odometry."""

from __future__ import annotations

import math

import pytest

from pronav_core.types import STOP, Command, NavState, Observation, StepResult
from sim_node.episode import EpisodeError, run_episode
from sim_node.world import RobotSpec, world_from_dict

FAST_LIMITS = {"v_max": 2.0, "w_max": 4.0, "a_max": 1e6, "alpha_max": 1e6}


class DriveToGoal:
    """Test-only controller: full speed, proportional turn toward the goal; keeps what it saw."""

    def __init__(self, speed: float = 1.0, gain: float = 2.0) -> None:
        self.speed, self.gain = speed, gain
        self.observations: list[Observation] = []
        self.scans_observed = 0

    def reset(self) -> None:
        self.observations.clear()

    def observe_scan(self, observation: Observation) -> None:
        self.scans_observed += 1

    def step(self, observation: Observation) -> StepResult:
        self.observations.append(observation)
        assert observation.goal is not None
        pose = observation.pose
        bearing = math.atan2(observation.goal.y - pose.y, observation.goal.x - pose.x)
        error = math.remainder(bearing - pose.yaw, 2 * math.pi)
        return StepResult(Command(self.speed, self.gain * error), NavState.TRACKING)


def line_of_robots(**extra):
    return world_from_dict(
        {
            "robots": [
                {"name": "front", "x": 2.0, "goal": {"x": 3.02, "y": 0.0}},
                {"name": "idle", "x": 0.0, "y": 3.0},
                {"name": "back", "x": 0.0, "goal": {"x": 6.0, "y": 0.0}},
            ],
            "limits": FAST_LIMITS,
            "timeout": 20.0,
            **extra,
        },
        "line.yaml",
    )


def test_a_robot_that_reached_its_goal_stops_and_stays_an_obstacle_for_the_others():
    world = line_of_robots()
    made: dict[str, DriveToGoal] = {}

    def factory(spec: RobotSpec) -> DriveToGoal:
        made[spec.name] = DriveToGoal()
        return made[spec.name]

    result = run_episode(world, factory)
    assert sorted(made) == ["back", "front"]  # the robot without a goal is not driven
    front, back = result.robots  # world order, driven robots only
    assert (front.robot, back.robot) == ("front", "back")
    assert front.success and not front.collision and front.time == pytest.approx(0.8)
    assert back.collision and back.robot_collision and back.collision_at_fault
    assert back.collision_event is not None
    assert back.collision_event.obstacle == "robot front"
    assert back.collision_event.x == pytest.approx(front.trajectory.x[-1] - 0.5, abs=0.1)
    # the single-robot fields are the first driven robot's
    assert result.robot == "front" and result.success and result.time == front.time
    assert not result.collision_at_fault


def test_the_run_goes_on_until_every_driven_robot_has_ended():
    world = world_from_dict(
        {
            "robots": [
                {"name": "near", "x": 0.0, "goal": {"x": 1.02, "y": 0.0}},
                {"name": "far", "x": 0.0, "y": 2.0, "goal": {"x": 8.02, "y": 2.0}},
            ],
            "limits": FAST_LIMITS,
        }
    )
    controllers = {"far": DriveToGoal(), "near": DriveToGoal()}
    result = run_episode(world, controllers, robot="far")
    assert result.robot == "far" and result.time == pytest.approx(7.8)
    near, far = result.robots
    assert near.success and far.success and near.time == pytest.approx(0.8)
    assert len(controllers["near"].observations) == 16  # not stepped after it arrived


def test_a_single_controller_drives_one_robot_and_the_others_stand_still():
    world = line_of_robots()
    result = run_episode(world, DriveToGoal(), robot="back")
    [back] = result.robots
    assert back.robot == "back" and back.collision and back.robot_collision
    assert back.collision_event is not None and back.collision_event.x == pytest.approx(1.5)


def test_a_mapping_must_name_robots_with_goals():
    with pytest.raises(EpisodeError, match="robot 'idle' has no goal"):
        run_episode(line_of_robots(), {"idle": DriveToGoal()})
    with pytest.raises(EpisodeError, match="no robot has a goal"):
        run_episode(world_from_dict({}), lambda spec: DriveToGoal())


def test_a_moving_goal_is_seen_where_it_is_and_reached_there():
    world = world_from_dict(
        {
            "goal": {"x": 4.0, "y": 0.0, "velocity": [0.0, 0.5]},
            "limits": FAST_LIMITS,
            "goal_tolerance": 0.2,
        }
    )
    controller = DriveToGoal(speed=1.5, gain=4.0)
    result = run_episode(world, controller)
    assert result.success
    for observation in controller.observations[::10]:
        assert observation.goal is not None
        assert observation.goal.y == pytest.approx(0.5 * observation.time)
    end = result.trajectory
    goal_y = 0.5 * end.t[-1]
    assert math.hypot(end.x[-1] - 4.0, end.y[-1] - goal_y) <= 0.2
    assert math.hypot(end.x[-1] - 4.0, end.y[-1]) > 0.2  # not where the goal started


def test_during_a_laser_dropout_the_controller_keeps_the_last_scan():
    world = world_from_dict(
        {
            "goal": {"x": 9.0, "y": 0.0},
            "laser": {"rate": 10.0, "dropouts": [[1.0, 2.0]]},
            "limits": FAST_LIMITS,
        }
    )
    controller = DriveToGoal(speed=1.0)
    run_episode(world, controller)
    scans = {round(o.time, 3): o.scan for o in controller.observations}
    assert scans[0.95] is scans[1.0] is scans[1.95]  # the scan of t = 0.9 until 2.0
    assert scans[2.0] is not scans[1.95] and scans[2.0] is scans[2.05]
    assert scans[0.85] is not scans[0.9]
    # the last step at t = 8.75 (0.25 m short of the goal): scans at 0.0, 0.1, ..., 8.7 but
    # none at 1.0 .. 1.9
    assert controller.observations[-1].time == pytest.approx(8.75)
    assert controller.scans_observed == 88 - 10


def test_the_controller_is_given_the_odometry_and_the_trajectory_is_the_truth():
    world = world_from_dict(
        {
            "goal": {"x": 6.0, "y": 0.0},
            "limits": FAST_LIMITS,
            "dynamics": {"odometry_noise": {"v": 0.05, "w": 0.1}},
        }
    )
    controller = DriveToGoal()
    result = run_episode(world, controller)
    seen = controller.observations[-1]
    index = len(controller.observations) - 1
    assert result.trajectory.t[index] == seen.time
    assert seen.pose.y != result.trajectory.y[index]
    assert seen.velocity.v != result.trajectory.v[index]


class Waiting:
    """Stands still: a robot a moving circle runs into."""

    def reset(self) -> None:
        pass

    def observe_scan(self, observation: Observation) -> None:
        pass

    def step(self, observation: Observation) -> StepResult:
        return StepResult(STOP, NavState.IDLE)


def test_a_robot_standing_still_hit_by_a_moving_circle_collided_not_at_fault():
    world = world_from_dict(
        {
            "goal": {"x": 6.0, "y": 0.0},
            "obstacles": [
                {"type": "circle", "x": 0.0, "y": 5.0, "radius": 0.5, "velocity": [0.0, -1.0]}
            ],
        }
    )
    result = run_episode(world, Waiting())
    assert result.collision and not result.collision_at_fault
    assert result.time == pytest.approx(4.25)
    assert result.collision_event is not None
    assert result.collision_event.obstacle.startswith("moving circle 0")
