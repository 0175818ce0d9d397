"""`python -m pronav_bench.tracking_perf`: the obstacle tracker's cost per scan, beside the
navigator's step measured in the same run (a benchmark that prints figures, not a test).

The tracker's scans are recorded first: SCAN_COUNT scans at 40 Hz, 1081 beams over 270 deg,
10 m, range noise 0.02 m (seeded). The simulator's exact ray caster (sim_node.raycast) casts
them from a robot driving a circle at 1 m/s among OBJECTS circles of radius 0.25-0.5 m. MOVING
of them move at 0.5-1.9 m/s, bouncing off the walls of a 20 m arena, which are in the scans too.

The timing interleaves the two, one to one. The navigator drives the clutter world of
`pronav bench --perf` (perf.navigator_step: 1081 beams, family mode, 300 circles, four goals).
After each of its control steps (observing a new scan plus the step, timed as perf does) one
tracker update on the next recorded scan is timed. So both see the same load, and the ratio of
their medians is the figure to compare across machines; the medians are this machine's. RUNS
runs are made. As both sequences repeat exactly, each sample's best over the runs is reported
too (its median, and the ratio of those), the figure least moved by a busy host.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from typing import Any

import numpy as np

from pronav_bench import engine_perf
from pronav_bench.perf import NAVIGATOR_GOALS, NAVIGATOR_TIMEOUT, machine, stats
from pronav_core.navigation.config import config_for_robot
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.tracking import ObstacleTracker, TrackedObstacles
from pronav_core.types import FloatArray, Observation, Pose2D, Scan, StepResult
from sim_node.episode import run_episode
from sim_node.raycast import cast_circles, cast_segments

OBJECTS = 25
MOVING = 15
SCAN_COUNT = 800
BEAMS = 1081
FOV = math.radians(270.0)
RANGE_MIN, RANGE_MAX = 0.1, 10.0
RATE = 40.0
NOISE = 0.02
ARENA = 10.0  # half side (m) of the square arena
RUNS = 3


def moving_world_scans(seed: int = 0) -> list[tuple[Scan, Pose2D, float]]:
    """The tracker's recorded scans (module doc): (scan, robot pose, time) per scan."""
    rng = np.random.default_rng(seed)
    circles = np.empty((OBJECTS, 3))
    circles[:, 2] = rng.uniform(0.25, 0.5, OBJECTS)
    bearing = rng.uniform(-math.pi, math.pi, OBJECTS)
    distance = rng.uniform(1.5, 8.0, OBJECTS)
    circles[:, 0], circles[:, 1] = distance * np.cos(bearing), distance * np.sin(bearing)
    velocities = np.zeros((OBJECTS, 2))
    heading = rng.uniform(-math.pi, math.pi, MOVING)
    speed = rng.uniform(0.5, 1.9, MOVING)
    velocities[:MOVING, 0], velocities[:MOVING, 1] = (
        speed * np.cos(heading),
        speed * np.sin(heading),
    )
    corners = np.array([[-ARENA, -ARENA], [ARENA, -ARENA], [ARENA, ARENA], [-ARENA, ARENA]])
    starts, ends = corners, np.roll(corners, -1, axis=0)
    increment = FOV / (BEAMS - 1)
    recorded = []
    for index in range(SCAN_COUNT):
        now = index / RATE
        angle = now / 3.0  # 1 m/s on a circle of 3 m
        pose = Pose2D(3.0 * math.sin(angle), 3.0 - 3.0 * math.cos(angle), angle)
        origin = np.array([pose.x, pose.y])
        first = pose.yaw - 0.5 * FOV
        ranges = np.minimum(
            cast_circles(origin, first, increment, BEAMS, circles, RANGE_MAX),
            cast_segments(origin, first, increment, BEAMS, starts, ends, RANGE_MAX),
        )
        ranges = ranges + rng.normal(0.0, NOISE, BEAMS)
        ranges[ranges > RANGE_MAX] = np.inf
        ranges[ranges < RANGE_MIN] = -np.inf
        recorded.append((Scan(-0.5 * FOV, increment, RANGE_MIN, RANGE_MAX, ranges), pose, now))
        circles[:, :2] += velocities / RATE
        bounced = np.abs(circles[:, :2]) > ARENA - circles[:, 2:]
        velocities[bounced] *= -1.0
    return recorded


class _Interleaved:
    """The navigator, timed per control step as perf times it, with one tracker update on the
    next recorded scan timed after each step."""

    def __init__(self, navigator: Navigator, scans: list[tuple[Scan, Pose2D, float]]) -> None:
        self.navigator = navigator
        self.scans = scans
        self.tracker = ObstacleTracker()
        self.navigator_samples: list[float] = []
        self.tracker_samples: list[float] = []
        self.results: list[TrackedObstacles] = []
        self._observing = 0.0
        self._next = 0
        self._laps = 0

    def reset(self) -> None:
        self.navigator.reset()

    def observe_scan(self, observation: Observation) -> None:
        start = time.perf_counter()
        self.navigator.observe_scan(observation)
        self._observing = time.perf_counter() - start

    def step(self, observation: Observation) -> StepResult:
        start = time.perf_counter()
        result = self.navigator.step(observation)
        self.navigator_samples.append(time.perf_counter() - start + self._observing)
        self._observing = 0.0
        scan, pose, now = self.scans[self._next]
        lap_time = self._laps * (SCAN_COUNT / RATE + 10.0)  # a lap restarts the tracker's clock
        start = time.perf_counter()
        tracked = self.tracker.update(scan, pose, lap_time + now)
        self.tracker_samples.append(time.perf_counter() - start)
        self.results.append(tracked)
        self._next += 1
        if self._next == len(self.scans):
            self._next, self._laps = 0, self._laps + 1
        return result


def _interleaved_run(
    scans: list[tuple[Scan, Pose2D, float]],
) -> tuple[FloatArray, FloatArray, list[TrackedObstacles]]:
    """One interleaved run (module doc): tracker and navigator seconds per sample, in order."""
    world = engine_perf.clutter_world(beams=BEAMS, circles=300)
    timed = _Interleaved(Navigator(config_for_robot(world.robot_limits(), "family")), scans)
    for goal in NAVIGATOR_GOALS:
        robot = dataclasses.replace(world.robot(), goal=goal)
        run_episode(dataclasses.replace(world, robots=(robot,), timeout=NAVIGATOR_TIMEOUT), timed)
    return np.asarray(timed.tracker_samples), np.asarray(timed.navigator_samples), timed.results


def measure(seed: int = 0, runs: int = RUNS) -> dict[str, Any]:
    """Tracker and navigator figures of `runs` interleaved runs (module doc).

    Both sequences are deterministic: the same steps and scans in the same order every run. So
    besides the medians over all samples, the figures give the median of each sample's best
    time over the runs: a burst of a busy host inflates one run's sample, rarely all of them.
    """
    scans = moving_world_scans(seed)
    tracker_runs, navigator_runs = [], []
    for _ in range(runs):
        tracker, navigator, results = _interleaved_run(scans)
        tracker_runs.append(tracker)
        navigator_runs.append(navigator)
    count = min(run.size for run in navigator_runs)
    tracker_best = np.min([run[:count] for run in tracker_runs], axis=0)
    navigator_best = np.min([run[:count] for run in navigator_runs], axis=0)
    steady = results[40:]
    tracks = np.array([result.ids.size for result in steady])
    moving = np.array([int(result.moving.sum()) for result in steady])
    return {
        "machine": machine(),
        "runs": runs,
        "tracker": stats(np.concatenate(tracker_runs)),
        "navigator_step_1081_family": stats(np.concatenate(navigator_runs)),
        "ratio_of_medians": float(
            np.median(np.concatenate(tracker_runs)) / np.median(np.concatenate(navigator_runs))
        ),
        "tracker_best_median_ms": float(np.median(tracker_best) * 1e3),
        "navigator_best_median_ms": float(np.median(navigator_best) * 1e3),
        "ratio_of_best_medians": float(np.median(tracker_best) / np.median(navigator_best)),
        "objects": OBJECTS,
        "moving_objects": MOVING,
        "confirmed_tracks_median": float(np.median(tracks)),
        "moving_tracks_median": float(np.median(moving)),
    }


def _ms(figures: dict[str, float]) -> str:
    return f"median {figures['median_ms']:.3f} ms, p99 {figures['p99_ms']:.3f} ms"


def main(argv: list[str] | None = None) -> int:
    """Print the figures (and write them as JSON with --json)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--runs", type=int, default=RUNS, help="interleaved runs (default 3)")
    parser.add_argument("--json", help="write the figures to this file")
    arguments = parser.parse_args(argv)
    figures = measure(arguments.seed, arguments.runs)
    print(f"machine: {figures['machine']['cpu']}, {figures['machine']['usable_cores']} cores")
    print(
        f"tracker update, {OBJECTS} objects ({MOVING} moving), {BEAMS} beams: "
        f"{_ms(figures['tracker'])} over {figures['tracker']['samples']} scans"
    )
    print(f"navigator step, 1081 beams, family mode: {_ms(figures['navigator_step_1081_family'])}")
    print(f"ratio of the medians tracker / navigator step: {figures['ratio_of_medians']:.3f}")
    print(
        f"best of {figures['runs']} runs per sample: tracker "
        f"{figures['tracker_best_median_ms']:.3f} ms, navigator "
        f"{figures['navigator_best_median_ms']:.3f} ms (medians), ratio "
        f"{figures['ratio_of_best_medians']:.3f}"
    )
    print(
        f"tracks reported: median {figures['confirmed_tracks_median']:.0f}, "
        f"moving {figures['moving_tracks_median']:.0f}"
    )
    if arguments.json:
        with open(arguments.json, "w", encoding="utf-8") as handle:
            json.dump(figures, handle, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
