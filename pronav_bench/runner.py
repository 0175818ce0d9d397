"""Closed-loop runs of controllers on the cases of a suite, in worker processes, with progress.

Every run is `sim_node.episode.run_episode` of fresh controllers from the registry on one case,
one for every robot of the world that has a goal: the same engine, laser and limits for every
controller. A controller that raises is recorded as a failed run with its error, so that one bad
step does not lose the whole bench. A record's single-robot fields are the first robot's;
`robots` has every driven robot's outcome. The runs go to a local pool of forked processes, or
to a Dask cluster (pronav_bench.cluster), which calls the same `run_case`.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from tqdm import tqdm

from pronav_bench import barn
from pronav_bench.suites import Case
from pronav_core.controllers import CONTROLLERS, ControllerFactory, UnknownControllerError
from pronav_core.types import Controller, FloatArray
from sim_node.episode import EpisodeResult, run_episode
from sim_node.world import RobotSpec, World

if TYPE_CHECKING:
    from distributed import Client

TRAJECTORY_POINTS = 400  # a run keeps at most this many (x, y) samples for the plots


@dataclass(frozen=True)
class RunRecord:
    """Outcome and measures of one controller on one case; path is a thinned (k, 2) trajectory."""

    world: str
    controller: str
    success: bool
    collision: bool
    timeout: bool
    time: float
    path_length: float
    min_clearance: float
    mean_abs_w: float
    final_state: str
    wall_time: float
    reference_length: float | None = None
    optimal_time: float | None = None
    error: str | None = None
    path: FloatArray = field(default_factory=lambda: np.empty((0, 2)))
    collision_at_fault: bool = False
    robots: tuple[dict[str, object], ...] = ()
    group: str | None = None
    robot_paths: tuple[FloatArray, ...] = ()  # every driven robot's thinned path, for plots

    @property
    def path_ratio(self) -> float | None:
        """Path length over the reference length, for a successful run with a reference."""
        if not self.success or not self.reference_length:
            return None
        return self.path_length / self.reference_length

    def score(self, lower_clip: float) -> float | None:
        """BARN score of this run (None without an optimal time)."""
        if self.optimal_time is None:
            return None
        return float(barn.score(self.success, self.time, self.optimal_time, lower_clip))

    def as_json(self) -> dict[str, object]:
        """The record without its path, JSON-ready, with the derived measures."""
        return {
            "world": self.world,
            "controller": self.controller,
            "success": self.success,
            "collision": self.collision,
            "timeout": self.timeout,
            "time": self.time,
            "path_length": self.path_length,
            "min_clearance": self.min_clearance,
            "mean_abs_w": self.mean_abs_w,
            "final_state": self.final_state,
            "wall_time": self.wall_time,
            "reference_length": self.reference_length,
            "optimal_time": self.optimal_time,
            "path_ratio": self.path_ratio,
            "score": self.score(barn.SCORE_LOWER_CLIP),
            "score_pre_2026": self.score(barn.SCORE_LOWER_CLIP_PRE_2026),
            "error": self.error,
            "collision_at_fault": self.collision_at_fault,
            "robots": [dict(robot) for robot in self.robots],
            "group": self.group,
        }


def robot_results(result: EpisodeResult) -> tuple[dict[str, object], ...]:
    """Every driven robot's outcome, as `--json` gives it."""
    return tuple(
        {
            "name": robot.robot,
            "success": robot.success,
            "collision": robot.collision,
            "robot_collision": robot.robot_collision,
            "time": robot.time,
            "path_length": robot.path_length,
            "min_clearance": robot.min_clearance,
        }
        for robot in result.robots
    )


def _thin(x: FloatArray, y: FloatArray) -> FloatArray:
    stride = max(1, int(np.ceil(x.size / TRAJECTORY_POINTS)))
    keep = np.r_[np.arange(0, x.size, stride), x.size - 1] if x.size else np.arange(0)
    return np.column_stack((x[keep], y[keep]))


def _builder(factory: ControllerFactory, world: World) -> Callable[[RobotSpec], Controller]:
    """How `run_episode` builds a robot's controller from `factory` in `world`."""
    for_world = getattr(factory, "for_world", None)
    if for_world is not None:  # a bench-only controller (pronav_bench.oracle) reads the world
        return lambda spec: for_world(world, spec)
    return lambda spec: factory(world.robot_limits(spec))


def run_case(
    case: Case,
    controller_name: str,
    control_rate: float = 20.0,
    factories: Mapping[str, ControllerFactory] = CONTROLLERS,
) -> RunRecord:
    """One closed-loop run of fresh `controller_name`s (from `factories`) on `case`, one for
    every robot with a goal."""
    world = case.world
    start = time.perf_counter()
    try:
        result = run_episode(
            world,
            _builder(factories[controller_name], world),
            control_rate=control_rate,
            seed=case.seed,
        )
    except Exception as error:
        detail = traceback.format_exception_only(type(error), error)[-1].strip()
        return RunRecord(
            world=case.name,
            controller=controller_name,
            success=False,
            collision=False,
            timeout=False,
            time=math.nan,
            path_length=math.nan,
            min_clearance=math.nan,
            mean_abs_w=math.nan,
            final_state="ERROR",
            wall_time=time.perf_counter() - start,
            reference_length=case.reference_length,
            optimal_time=case.optimal_time,
            error=detail,
            group=case.group,
        )
    trajectory = result.trajectory
    return RunRecord(
        world=case.name,
        controller=controller_name,
        success=result.success,
        collision=result.collision,
        timeout=result.timeout,
        time=result.time,
        path_length=result.path_length,
        min_clearance=result.min_clearance,
        mean_abs_w=result.mean_abs_w,
        final_state=result.final_state,
        wall_time=time.perf_counter() - start,
        reference_length=case.reference_length,
        optimal_time=case.optimal_time,
        path=_thin(trajectory.x, trajectory.y),
        collision_at_fault=result.collision_at_fault,
        robots=robot_results(result),
        group=case.group,
        robot_paths=tuple(_thin(r.trajectory.x, r.trajectory.y) for r in result.robots),
    )


_WORKER_CASES: Sequence[Case] = ()
_WORKER_FACTORIES: Mapping[str, ControllerFactory] = CONTROLLERS


def _init_worker(cases: Sequence[Case], factories: Mapping[str, ControllerFactory]) -> None:
    global _WORKER_CASES, _WORKER_FACTORIES
    _WORKER_CASES = cases
    _WORKER_FACTORIES = factories


def _run_task(task: tuple[int, str]) -> tuple[int, RunRecord]:
    index, controller_name = task
    return index, run_case(_WORKER_CASES[index], controller_name, factories=_WORKER_FACTORIES)


def default_workers() -> int:
    """One worker per core this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def run_bench(
    cases: Sequence[Case],
    controllers: Sequence[str],
    *,
    workers: int | None = None,
    client: Client | None = None,
    progress: bool = True,
    on_record: Callable[[RunRecord], None] | None = None,
    factories: Mapping[str, ControllerFactory] = CONTROLLERS,
) -> list[RunRecord]:
    """Every controller on every case, in `workers` processes (default: one per core), or on
    the Dask cluster of `client` (`cluster.connect`).

    `factories` maps the names to controller factories (default: the registry; the baselines'
    tuning passes its candidate configurations). Records come back in (controller, case) order
    whatever the order the workers finish in; `on_record` sees each as it comes.
    """
    unknown = [name for name in controllers if name not in factories]
    if unknown:  # before any worker starts
        known = ", ".join(factories)
        raise UnknownControllerError(f"unknown controller {', '.join(unknown)} (known: {known})")
    tasks = [(index, name) for name in controllers for index in range(len(cases))]
    order = {task: position for position, task in enumerate(tasks)}
    records: list[RunRecord | None] = [None] * len(tasks)
    count = workers or default_workers()
    bar = tqdm(total=len(tasks), unit="run", disable=not progress, dynamic_ncols=True)

    def finished(results: Iterator[tuple[int, RunRecord]]) -> None:
        for index, record in results:
            records[order[(index, record.controller)]] = record
            bar.set_postfix_str(f"{record.controller} {record.world}", refresh=False)
            bar.update()
            if on_record is not None:
                on_record(record)

    try:
        if client is not None:
            from pronav_bench.cluster import cluster_results

            finished(cluster_results(client, cases, tasks, factories))
        elif count <= 1:
            _init_worker(cases, factories)
            finished(_run_task(task) for task in tasks)
        else:
            context = multiprocessing.get_context("fork")
            with context.Pool(count, initializer=_init_worker, initargs=(cases, factories)) as pool:
                finished(pool.imap_unordered(_run_task, tasks))
    finally:
        bar.close()
    return [record for record in records if record is not None]
