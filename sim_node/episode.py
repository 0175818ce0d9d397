"""One closed-loop run of a controller in the engine, ROS-free: the benchmarks' and bags' unit.

The controller runs every 1 / control_rate seconds of sim time. A new scan is cast whenever a
laser period (1 / laser.rate) has elapsed since the last one, at a control instant, and the
controller always sees the newest scan (None before the first); a new scan goes to the
controller's `observe_scan` first, taken where the robot is at that instant, as the controller node
passes it on arrival. Before each control step the run
ends with success when the robot centre is within goal_tolerance of the goal, and with timeout
when the sim time reaches the world's timeout; a collision ends it at once.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pronav_core.types import Controller, FloatArray, Goal, Observation, Scan, StepResult
from sim_node.engine import CollisionEvent, Engine
from sim_node.world import DEFAULT_ROBOT_NAME, World

StepHook = Callable[[Observation, StepResult], None]


@dataclass(frozen=True)
class Trajectory:
    """Robot state at each control instant: time, pose and measured velocity, arrays of length n."""

    t: FloatArray
    x: FloatArray
    y: FloatArray
    yaw: FloatArray
    v: FloatArray
    w: FloatArray


@dataclass(frozen=True)
class EpisodeResult:
    """Outcome and measures of one run.

    success: reached goal_tolerance with no collision before the timeout; time: sim time at the
    end (s); path_length: length driven (m); min_clearance: smallest distance from the disc edge
    to an obstacle over the control instants (m); mean_abs_w: mean |w| over control steps (rad/s).
    """

    success: bool
    collision: bool
    timeout: bool
    time: float
    path_length: float
    min_clearance: float
    mean_abs_w: float
    trajectory: Trajectory
    collision_event: CollisionEvent | None = None
    final_state: str = ""
    robot: str = DEFAULT_ROBOT_NAME


class EpisodeError(ValueError):
    """A run that cannot start: no goal, an unknown robot or a bad control rate."""


def run_episode(
    world: World,
    controller: Controller,
    *,
    control_rate: float = 20.0,
    on_step: StepHook | None = None,
    robot: str | None = None,
    goal: Goal | None = None,
    seed: int = 0,
) -> EpisodeResult:
    """Run `controller` on `robot` (default: the world's first) until success, collision or timeout.

    `goal` overrides the robot's goal from the world; other robots of the world stand still.
    `on_step(observation, result)` is called at every control step (bag recording uses it).
    """
    if not control_rate > 0.0:
        raise EpisodeError(f"control_rate = {control_rate} must be > 0")
    spec = world.robot(robot)
    goal = goal if goal is not None else spec.goal
    if goal is None:
        raise EpisodeError(f"{world.source}: robot {spec.name!r} has no goal")
    engine = Engine(world, seed=seed)
    controller.reset()
    dt = 1.0 / control_rate
    laser_period = 1.0 / world.laser.rate
    steps_limit = math.ceil(world.timeout * control_rate - 1e-9)
    samples: list[tuple[float, float, float, float, float, float]] = []
    clearances: list[float] = []
    scan: Scan | None = None
    last_scan_period = -1
    event: CollisionEvent | None = None
    final_state = ""
    success = False
    for step in range(steps_limit + 1):
        now = step * dt  # exact instants: no drift from summing dt
        pose, velocity = engine.pose(spec.name), engine.velocity(spec.name)
        samples.append((now, pose.x, pose.y, pose.yaw, velocity.v, velocity.w))
        clearances.append(engine.clearance(spec.name))
        if math.hypot(goal.x - pose.x, goal.y - pose.y) <= world.goal_tolerance:
            success = True
            break
        if step == steps_limit:
            break
        scan_period = math.floor(now / laser_period + 1e-9)
        new_scan = scan_period != last_scan_period
        if new_scan:
            scan, last_scan_period = engine.scan(spec.name), scan_period
        observation = Observation(now, pose, velocity, goal, scan)
        if new_scan:
            controller.observe_scan(observation)
        result = controller.step(observation)
        final_state = result.state.value
        if on_step is not None:
            on_step(observation, result)
        events = engine.step({spec.name: result.command}, dt)
        if events:
            event = events[0]
            pose, velocity = engine.pose(spec.name), engine.velocity(spec.name)
            samples.append((event.time, pose.x, pose.y, pose.yaw, velocity.v, velocity.w))
            clearances.append(engine.clearance(spec.name))
            break
    columns = np.array(samples, dtype=np.float64).T
    trajectory = Trajectory(*columns)
    end_time = float(trajectory.t[-1])
    collided = event is not None
    return EpisodeResult(
        success=success,
        collision=collided,
        timeout=not success and not collided,
        time=end_time,
        path_length=engine.distance_travelled(spec.name),
        min_clearance=float(min(clearances)),
        mean_abs_w=float(np.mean(np.abs(trajectory.w))),
        trajectory=trajectory,
        collision_event=event,
        final_state=final_state,
        robot=spec.name,
    )
