"""One closed-loop run of controllers in the engine, ROS-free: the benchmarks' and bags' unit.

The controllers run every 1 / control_rate seconds of sim time. A new scan is cast at a control
instant whenever a laser period (1 / laser.rate) has elapsed since the last one, unless the laser
is in one of its dropouts. A controller always sees its robot's newest scan (None before the
first). A new scan goes to the controller's `observe_scan` first, taken where the robot is at that
instant, as the controller node passes it on arrival. A controller is given the robot's odometry
(pose and twist as the robot reports them: with the world's odometry noise and drift, drifting from
the truth) and the goal where it is at that instant (goals may move). In a world with a
`localization:` block the goal is given in map. The controller gets it in odom, as a controller
node transforms it through TF: through the latest correction map -> odom released
(sim_node.localization). Before the first, odom is map: they coincide at the start.

Which robots are driven: a single controller drives one robot (`robot`, default the first), and the
others stand still. A mapping name -> controller drives the robots it names. A factory (RobotSpec
-> Controller) drives every robot of the world that has a goal, each with its own controller.
Before each control step a driven robot ends with success when its true centre is within
goal_tolerance of its goal (where the goal is then). If the goal has a yaw, its true heading must
be within goal_yaw_tolerance of it too. It ends with timeout when the sim time reaches the world's
timeout. A collision ends it at once. A robot that has ended stops (zero command) and stays in the
world, an obstacle for the others. The run ends when every driven robot has ended.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import cast

import numpy as np

from pronav_core.types import (
    Controller,
    FloatArray,
    Goal,
    Observation,
    Pose2D,
    Scan,
    StepResult,
)
from sim_node.engine import CollisionEvent, Engine
from sim_node.localization import Localization, goal_in_odom
from sim_node.world import DEFAULT_ROBOT_NAME, RobotSpec, World

StepHook = Callable[[Observation, StepResult], None]
ControllerFactory = Callable[[RobotSpec], Controller]
Controllers = Controller | Mapping[str, Controller] | ControllerFactory


@dataclass(frozen=True)
class Trajectory:
    """Robot state at each control instant: time, true pose and velocity, arrays of length n."""

    t: FloatArray
    x: FloatArray
    y: FloatArray
    yaw: FloatArray
    v: FloatArray
    w: FloatArray


@dataclass(frozen=True)
class RobotResult:
    """Outcome and measures of one driven robot.

    - success: reached goal_tolerance (and the goal's heading) with no collision before the
      timeout;
    - time: sim time at its end (s); path_length: length driven (m);
    - min_clearance: smallest distance from the disc edge to an obstacle over the control
      instants (m);
    - mean_abs_w: mean |w| over control steps (rad/s).
    """

    robot: str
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

    @property
    def robot_collision(self) -> bool:
        """Whether the robot drove into another robot."""
        return self.collision_event is not None and self.collision_event.with_robot

    @property
    def collision_at_fault(self) -> bool:
        """Whether the robot collided moving toward what it touched."""
        return self.collision_event is not None and self.collision_event.robot_at_fault


@dataclass(frozen=True)
class EpisodeResult:
    """Outcome and measures of one run: the first driven robot's (as RobotResult) and, in
    `robots`, every driven robot's in world order."""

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
    robots: tuple[RobotResult, ...] = ()

    @property
    def collision_at_fault(self) -> bool:
        """Whether the first robot collided moving toward what it touched."""
        return self.collision_event is not None and self.collision_event.robot_at_fault


class EpisodeError(ValueError):
    """A run that cannot start: no goal, an unknown robot or a bad control rate."""


@dataclass
class _Drive:
    """One driven robot during a run."""

    spec: RobotSpec
    controller: Controller
    goal: Goal | None  # an override of the world's goal, fixed
    samples: list[tuple[float, float, float, float, float, float]] = field(default_factory=list)
    clearances: list[float] = field(default_factory=list)
    scan: Scan | None = None
    event: CollisionEvent | None = None
    success: bool = False
    ended: bool = False
    final_state: str = ""

    def goal_at(self, time: float) -> Goal:
        goal = self.goal if self.goal is not None else self.spec.goal_at(time)
        assert goal is not None
        return goal

    def sample(self, engine: Engine, time: float) -> None:
        pose, velocity = engine.pose(self.spec.name), engine.velocity(self.spec.name)
        self.samples.append((time, pose.x, pose.y, pose.yaw, velocity.v, velocity.w))
        self.clearances.append(engine.clearance(self.spec.name))

    def control(
        self, engine: Engine, now: float, new_scan: bool, correction: Pose2D | None
    ) -> tuple[Observation, StepResult]:
        """One control step: the robot's observation (with a new scan) and its controller's answer.

        `correction` is the robot's latest map -> odom released: the goal is given in odom.
        """
        name = self.spec.name
        if new_scan:
            self.scan = engine.scan(name)
        pose, velocity = engine.odometry(name)
        goal = self.goal_at(now)
        if correction is not None:
            goal = goal_in_odom(goal, correction)
        observation = Observation(now, pose, velocity, goal, self.scan)
        if new_scan:
            self.controller.observe_scan(observation)
        result = self.controller.step(observation)
        self.final_state = result.state.value
        return observation, result

    def result(self, engine: Engine) -> RobotResult:
        columns = np.array(self.samples, dtype=np.float64).T
        trajectory = Trajectory(*columns)
        collided = self.event is not None
        return RobotResult(
            robot=self.spec.name,
            success=self.success,
            collision=collided,
            timeout=not self.success and not collided,
            time=float(trajectory.t[-1]),
            path_length=engine.distance_travelled(self.spec.name),
            min_clearance=float(min(self.clearances)),
            mean_abs_w=float(np.mean(np.abs(trajectory.w))),
            trajectory=trajectory,
            collision_event=self.event,
            final_state=self.final_state,
        )


def _drives(
    world: World, controllers: Controllers, robot: str | None, goal: Goal | None
) -> list[_Drive]:
    """The driven robots in world order, the first one `robot` if given."""
    if isinstance(controllers, Mapping):
        chosen = [(world.robot(name), controller) for name, controller in controllers.items()]
    elif hasattr(controllers, "step"):
        chosen = [(world.robot(robot), cast(Controller, controllers))]
    else:
        factory = controllers
        chosen = [(spec, factory(spec)) for spec in world.robots if spec.goal is not None]
        if not chosen:
            raise EpisodeError(f"{world.source}: no robot has a goal")
    order = {spec.name: index for index, spec in enumerate(world.robots)}
    chosen.sort(key=lambda pair: order[pair[0].name])
    if robot is not None:
        chosen.sort(key=lambda pair: pair[0].name != robot)
        if chosen[0][0].name != robot:
            raise EpisodeError(f"{world.source}: robot {robot!r} is not driven")
    drives = []
    for spec, controller in chosen:
        override = goal if goal is not None and spec is chosen[0][0] else None
        if override is None and spec.goal is None:
            raise EpisodeError(f"{world.source}: robot {spec.name!r} has no goal")
        drives.append(_Drive(spec, controller, override))
    return drives


def _corrections(engine: Engine) -> dict[str, Pose2D]:
    return {name: engine.map_to_odom(name) for name in engine.robot_names}


def run_episode(
    world: World,
    controller: Controllers,
    *,
    control_rate: float = 20.0,
    on_step: StepHook | None = None,
    robot: str | None = None,
    goal: Goal | None = None,
    seed: int = 0,
) -> EpisodeResult:
    """Run the controllers (module doc) until every driven robot has ended.

    `robot` is the robot of the result's single-robot fields (default: the first driven);
    `goal` overrides its goal from the world. `on_step(observation, result)` is called at every
    control step of that robot (bag recording uses it).
    """
    if not control_rate > 0.0:
        raise EpisodeError(f"control_rate = {control_rate} must be > 0")
    drives = _drives(world, controller, robot, goal)
    engine = Engine(world, seed=seed)
    for drive in drives:
        drive.controller.reset()
    first = drives[0]
    dt = 1.0 / control_rate
    laser_period = 1.0 / world.laser.rate
    steps_limit = math.ceil(world.timeout * control_rate - 1e-9)
    last_scan_period = -1
    localization = Localization(world.localization) if world.localization else None
    corrections: dict[str, Pose2D] = {}  # each robot's latest map -> odom released
    for step in range(steps_limit + 1):
        now = step * dt  # exact instants: no drift from summing dt
        running = _not_arrived(world, engine, drives, now)
        if not running or step == steps_limit:
            break
        scan_period = math.floor(now / laser_period + 1e-9)
        new_scan = scan_period != last_scan_period and world.laser.publishes(now)
        last_scan_period = scan_period
        if localization is not None:
            for correction in localization.update(now, lambda: _corrections(engine)):
                corrections.update(correction.transforms)
        commands = {}
        for drive in running:
            observation, result = drive.control(
                engine, now, new_scan, corrections.get(drive.spec.name)
            )
            if on_step is not None and drive is first:
                on_step(observation, result)
            commands[drive.spec.name] = result.command
        _end_collided(engine, running, engine.step(commands, dt))
    return _episode_result(world, [drive.result(engine) for drive in drives])


def _not_arrived(world: World, engine: Engine, drives: list[_Drive], now: float) -> list[_Drive]:
    """Sample every running drive at `now`; those that are not at their goal keep running."""
    running = [drive for drive in drives if not drive.ended]
    for drive in running:
        drive.sample(engine, now)
        pose, target = engine.pose(drive.spec.name), drive.goal_at(now)
        if math.hypot(target.x - pose.x, target.y - pose.y) <= world.goal_tolerance and (
            target.yaw is None
            or abs(math.remainder(target.yaw - pose.yaw, 2.0 * math.pi)) <= world.goal_yaw_tolerance
        ):
            drive.success = drive.ended = True
    return [drive for drive in running if not drive.ended]


def _end_collided(engine: Engine, running: list[_Drive], events: list[CollisionEvent]) -> None:
    """End each running drive that one of a step's collision events names, sampled there."""
    for event in events:
        hit = next((d for d in running if d.spec.name == event.robot), None)
        if hit is None or hit.ended:
            continue  # a robot standing still, or ended already in this step
        hit.event, hit.ended = event, True
        pose, velocity = engine.pose(event.robot), engine.velocity(event.robot)
        hit.samples.append((event.time, pose.x, pose.y, pose.yaw, velocity.v, velocity.w))
        hit.clearances.append(engine.clearance(event.robot))


def _episode_result(world: World, results: list[RobotResult]) -> EpisodeResult:
    """The first driven robot's result, with every robot's in the world's order."""
    main = results[0]
    order = {spec.name: index for index, spec in enumerate(world.robots)}
    return EpisodeResult(
        success=main.success,
        collision=main.collision,
        timeout=main.timeout,
        time=main.time,
        path_length=main.path_length,
        min_clearance=main.min_clearance,
        mean_abs_w=main.mean_abs_w,
        trajectory=main.trajectory,
        collision_event=main.collision_event,
        final_state=main.final_state,
        robot=main.robot,
        robots=tuple(sorted(results, key=lambda result: order[result.robot])),
    )
