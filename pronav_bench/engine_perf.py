"""Performance figures of the engine, called by `pronav bench --perf` (a benchmark, not a test).

- measure_engine_step: wall time of one engine step plus one laser scan (what the simulator
  node does per laser period) in a seeded clutter of circles, or among seeded moving circles
  (moving_world).
- measure_paper_realtime_factor: sim time over wall time of ROS-free closed-loop runs of the
  paper's Section 7 worlds, for the simulator alone and with the controller in the loop.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pronav_core.types import (
    Command,
    Controller,
    FloatArray,
    NavState,
    Observation,
    Pose2D,
    StepResult,
)
from sim_node.engine import Engine
from sim_node.episode import run_episode
from sim_node.motion import Track
from sim_node.world import LaserSpec, MovingCircle, RobotSpec, World, load_world

WORLDS_DIR = Path(__file__).resolve().parent.parent / "worlds"
PAPER_WORLDS = (
    "fig07_goals",
    "fig08_left",
    "fig09_right",
    "fig11_rectangle",
    "fig14_multi_obstacle",
)
PERF_PATH_RADIUS = 3.0  # the robot drives a circle of this radius about the origin
PERF_SPEED = 1.0
PERF_DT = 0.05


def clutter_world(
    beams: int = 1081,
    circles: int = 300,
    range_max: float = 10.0,
    seed: int = 0,
    side: float = 40.0,
) -> World:
    """`circles` seeded random circles (radius 0.1-0.5 m) in a square of `side` metres about the
    origin, leaving free the ring the robot drives; a 270 deg laser of `beams` beams."""
    rng = np.random.default_rng(seed)
    accepted: list[FloatArray] = []
    while sum(len(a) for a in accepted) < circles:
        centres = rng.uniform(-side / 2.0, side / 2.0, size=(circles, 2))
        radii = rng.uniform(0.1, 0.5, size=circles)
        ring_gap = np.abs(np.hypot(centres[:, 0], centres[:, 1]) - PERF_PATH_RADIUS)
        keep = ring_gap > radii + 0.25 + 0.3
        accepted.append(np.column_stack((centres, radii))[keep])
    obstacles = np.concatenate(accepted)[:circles] if accepted else np.empty((0, 3))
    robot = RobotSpec(pose=Pose2D(PERF_PATH_RADIUS, 0.0, math.pi / 2.0))
    laser = LaserSpec(beams=beams, fov=math.radians(270.0), range_max=range_max, rate=20.0)
    return World(robots=(robot,), laser=laser, circles=obstacles, source="<perf clutter>")


def moving_world(beams: int = 1081, circles: int = 25, seed: int = 0) -> World:
    """`circles` seeded moving circles about the ring the robot drives, none crossing it.

    They have radius 0.2-0.5 m and move at 0.5-1.9 m/s, looping. Half go back and forth along a
    ray between 4.5 m and 12 m from the origin, half round a 12-gon of radius 5-12 m. The laser
    is 270 deg, of `beams` beams.
    """
    rng = np.random.default_rng(seed)
    moving = []
    for index in range(circles):
        radius = float(rng.uniform(0.2, 0.5))
        speed = float(rng.uniform(0.5, 1.9))
        bearing = float(rng.uniform(0.0, 2.0 * math.pi))
        direction = np.array([math.cos(bearing), math.sin(bearing)])
        if index % 2 == 0:
            near, far = PERF_PATH_RADIUS + 1.5, 12.0
            points = np.array([near * direction, far * direction, near * direction])
        else:
            ring = float(rng.uniform(5.0, 12.0))
            turn = bearing + np.linspace(0.0, 2.0 * math.pi, 13) * rng.choice((-1.0, 1.0))
            points = ring * np.column_stack((np.cos(turn), np.sin(turn)))
        lengths = np.hypot(*np.diff(points, axis=0).T)
        times = np.concatenate(([0.0], np.cumsum(lengths / speed)))
        moving.append(MovingCircle(radius, Track(times, points, "loop")))
    robot = RobotSpec(pose=Pose2D(PERF_PATH_RADIUS, 0.0, math.pi / 2.0))
    laser = LaserSpec(beams=beams, fov=math.radians(270.0), range_max=10.0, rate=20.0)
    return World(robots=(robot,), laser=laser, moving_circles=tuple(moving), source="<perf moving>")


def measure_engine_step(
    beams: int = 1081,
    circles: int = 300,
    repeats: int = 2000,
    range_max: float = 10.0,
    moving: int = 0,
) -> FloatArray:
    """Seconds per engine step (dt 0.05 s) plus scan, `repeats` samples after a warm-up.

    The robot drives a circle (v 1 m/s) through the clutter of `circles` still circles, or
    among `moving` moving ones (moving_world) if moving > 0, so the scan changes every step.
    """
    if moving:
        world = moving_world(beams=beams, circles=moving)
    else:
        world = clutter_world(beams=beams, circles=circles, range_max=range_max)
    engine = Engine(world)
    command = {"robot": Command(PERF_SPEED, PERF_SPEED / PERF_PATH_RADIUS)}
    for _ in range(50):
        engine.step(command, PERF_DT)
        engine.scan()
    samples = np.empty(repeats)
    for index in range(repeats):
        start = time.perf_counter()
        engine.step(command, PERF_DT)
        engine.scan()
        samples[index] = time.perf_counter() - start
    if engine.collision_count():
        raise RuntimeError("the perf robot collided: the clutter world is wrong")
    return samples


def default_controller(world: World) -> Controller:
    """The product: the registry's default navigator, built for the world's robot and limits."""
    from pronav_core.controllers import DEFAULT_CONTROLLER, make_controller

    return make_controller(DEFAULT_CONTROLLER, world.robot_limits())


@dataclass(frozen=True)
class RealtimeFactors:
    """Sim time over wall time of the paper runs: of the simulator alone and of the closed loop.

    The simulator alone is the engine and the episode loop replaying the controller's recorded
    commands. The *_cpu figures divide by this process's CPU time instead, which other load on
    the machine does not inflate.
    """

    simulator: float
    simulator_cpu: float
    closed_loop: float
    closed_loop_cpu: float
    sim_time: float
    runs: int


class _Recorder:
    """An on_step hook keeping the commands of a run."""

    def __init__(self) -> None:
        self.commands: list[Command] = []

    def on_step(self, observation: Observation, result: StepResult) -> None:
        del observation
        self.commands.append(result.command)


class _Replay:
    """A controller that answers with recorded commands: leaves only the simulator's cost."""

    def __init__(self, commands: list[Command]) -> None:
        self.commands = commands
        self.index = 0

    def reset(self) -> None:
        self.index = 0

    def observe_scan(self, observation: Observation) -> None:
        """Recorded commands need no scan."""

    def step(self, observation: Observation) -> StepResult:
        command = self.commands[min(self.index, len(self.commands) - 1)]
        self.index += 1
        return StepResult(command, NavState.TRACKING)


def measure_paper_realtime_factor(
    controller_factory: Callable[[World], Controller] = default_controller,
    worlds: Sequence[str | Path] | None = None,
    control_rate: float = 20.0,
) -> RealtimeFactors:
    """Real-time factors of closed-loop runs of the paper worlds (every robot of each world).

    Each run is made twice: with the controller (closed_loop), then replaying its commands
    (simulator: ray casting, collision sweeps, clearance and the episode loop, no controller).
    """
    paths = [WORLDS_DIR / f"{name}.yaml" for name in PAPER_WORLDS] if worlds is None else worlds
    sim_time = 0.0
    closed = np.zeros(2)  # wall, cpu seconds
    replay = np.zeros(2)
    runs = 0
    for path in paths:
        world = load_world(path)
        for spec in world.robots:
            recorder = _Recorder()
            start = np.array([time.perf_counter(), time.process_time()])
            result = run_episode(
                world,
                controller_factory(world),
                control_rate=control_rate,
                robot=spec.name,
                on_step=recorder.on_step,
            )
            closed += np.array([time.perf_counter(), time.process_time()]) - start
            start = np.array([time.perf_counter(), time.process_time()])
            replayed = run_episode(
                world, _Replay(recorder.commands), control_rate=control_rate, robot=spec.name
            )
            replay += np.array([time.perf_counter(), time.process_time()]) - start
            if replayed.time != result.time:
                raise RuntimeError(f"{path}: the replay diverged from the closed-loop run")
            sim_time += result.time
            runs += 1
    return RealtimeFactors(
        simulator=sim_time / replay[0],
        simulator_cpu=sim_time / replay[1],
        closed_loop=sim_time / closed[0],
        closed_loop_cpu=sim_time / closed[1],
        sim_time=sim_time,
        runs=runs,
    )


def main() -> int:
    """`python -m pronav_bench.engine_perf`: print the simulator's figures."""
    import platform

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}, numpy {np.__version__}"
    )
    for range_max in (10.0, 30.0):
        samples = measure_engine_step(range_max=range_max) * 1e3
        print(
            f"engine step + 1081-beam scan, 300 circles, range_max {range_max:g} m: median "
            f"{np.median(samples):.3f} ms, p99 {np.percentile(samples, 99):.3f} ms"
        )
    samples = measure_engine_step(moving=25) * 1e3
    print(
        f"engine step + 1081-beam scan, 25 moving circles: median {np.median(samples):.3f} ms, "
        f"p99 {np.percentile(samples, 99):.3f} ms"
    )
    factors = measure_paper_realtime_factor()
    print(
        f"paper worlds ({factors.runs} runs, {factors.sim_time:.1f} s sim) faster than real "
        f"time: simulator alone {factors.simulator:.0f}x (wall), {factors.simulator_cpu:.0f}x "
        f"(CPU time); closed loop with the navigator {factors.closed_loop:.0f}x (wall), "
        f"{factors.closed_loop_cpu:.0f}x (CPU time)"
    )
    print(f"load average during the run: {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
