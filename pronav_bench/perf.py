"""`pronav bench --perf`: how fast the navigator, the engine and the nodes are, machine noted.

Parts (each reports the median and the 99th percentile where it samples):

- navigator: the navigator's work per control step (observing the step's new scan plus the
  step). Both avoidance modes, scans of 360, 1081 and 2000 beams, closed loop in a seeded
  clutter of 300 circles (engine_perf.clutter_world), and with 1081 beams among 25 moving
  circles (engine_perf.moving_world), four goals.
  NAVIGATOR_RUNS runs of every case, taken in turn, each run ending with an engine step's
  measure. The median is the median of the runs' medians: a burst of a busy host moves one
  run, not the figure. The 99th percentile is over all samples. A ratio (to the engine step,
  among moving circles to the still clutter) is the median of the runs' ratios.
- profile: where a family-mode step's time goes (cProfile shares per stage, the clutter and
  the moving case). Also its floor: the step with FLOOR_BEAMS beams and no obstacle in sight
  beside the 1081-beam clutter's, in turn in the same run (how much of the step no beam and no
  obstacle causes).
- engine: one engine step plus a 1081-beam scan against 300 circles (engine_perf), and among
  25 moving circles (engine_perf.moving_world), measured in turn in the same run. The moving
  figure's median over the static one's is reported beside it.
- latency: odometry-to-cmd_vel over DDS of the real `controller` node and, interleaved in the
  same run, of a bare rclpy relay, 1081-beam scans on the laser's own clock
  (pronav_bench.latency). Three runs per executor (pronav_ros.node_runner.EXECUTORS):
  medians, 99th percentiles and the median of the runs' ratios.
- lockstep: `simulator` (real_time_factor 0) and `controller` processes over DDS on the forest
  world, LOCKSTEP_RUNS runs per executor (pronav_bench.loops.lockstep): the median and the
  lowest real-time factor, the CPU of each process per sim second.
- fleet: one simulator, ten robots and ten controller processes (worlds/fleet10.yaml) in
  lockstep, a killed simulator, and at real time (pronav_bench.loops.fleet), on the default
  executor: real-time factor, STALE controllers, answers within a step, CPU per robot.
- barn: wall time of the whole BARN suite (300 worlds) with the default controller and workers.
- dynabarn: the same for the DynaBARN suite (60 worlds of moving cylinders).

The DDS parts run on a private ROS_DOMAIN_ID (pronav_ros.cli.launcher), never on the user's.
`pronav bench --soak HOURS` is apart (pronav_bench.soak): a long run, not a speed.
"""

from __future__ import annotations

import dataclasses
import math
import os
import platform
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pronav_bench import engine_perf
from pronav_bench.perf_bars import by_executor, performance_bars
from pronav_bench.perf_bars import markdown as bars_markdown
from pronav_bench.runner import default_workers, run_bench
from pronav_bench.suites import Case, barn_suite, dynabarn_suite
from pronav_core.controllers import DEFAULT_CONTROLLER
from pronav_core.navigation.config import config_for_robot
from pronav_core.navigation.navigator import Navigator
from pronav_core.types import FloatArray, Goal, Observation, StepResult
from sim_node.episode import run_episode

PARTS = (
    "navigator",
    "profile",
    "engine",
    "latency",
    "lockstep",
    "fleet",
    "barn",
    "dynabarn",
    "startup",
)
ENGINE_MOVING_CIRCLES = 25
ENGINE_RUNS = 3  # static and moving measured in turn, each median the median of runs
NAVIGATOR_BEAMS = (360, 1081, 2000)
NAVIGATOR_MODES = ("paper", "family")
NAVIGATOR_GOALS = (Goal(-15.0, 0.0), Goal(14.0, 14.0), Goal(0.0, -15.0), Goal(-12.0, 12.0))
NAVIGATOR_TIMEOUT = 30.0  # s of sim time per goal
NAVIGATOR_RUNS = 3
NAVIGATOR_MOVING_CIRCLES = 25  # the moving case: 1081 beams among this many moving circles
FLOOR_BEAMS = 90  # the navigator's floor: a step with this few beams and nothing in sight
EXECUTORS = ("events", "single")  # pronav_ros.node_runner.EXECUTORS, the default first


def machine() -> dict[str, Any]:
    """CPU model, cores, Python, numpy and platform of this machine."""
    model = platform.processor() or "unknown"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {
        "cpu": model,
        "cores": os.cpu_count(),
        "usable_cores": usable,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
    }


def stats(samples: FloatArray) -> dict[str, float]:
    """Median, 99th percentile, mean (ms) and the sample count of durations in seconds."""
    ms = np.asarray(samples, dtype=np.float64) * 1e3
    return {
        "median_ms": float(np.median(ms)),
        "p99_ms": float(np.percentile(ms, 99)),
        "mean_ms": float(np.mean(ms)),
        "samples": int(ms.size),
    }


def latency_figures() -> dict[str, Any]:
    """The latency probe's runs once per executor."""
    from pronav_bench.latency import latency

    return {executor: latency(executor) for executor in EXECUTORS}


def lockstep_figures() -> dict[str, Any]:
    """The forest lockstep loop's runs once per executor."""
    from pronav_bench.loops import lockstep

    return {executor: lockstep(executor) for executor in EXECUTORS}


def fleet_figures() -> dict[str, Any]:
    """The fleet on the default executor."""
    from pronav_bench.loops import fleet

    return fleet(EXECUTORS[0])


class _Timed:
    """A controller whose every control step is timed: observing a new scan plus the step
    (perf_counter around the inner calls only)."""

    def __init__(self, inner: Navigator) -> None:
        self.inner = inner
        self.samples: list[float] = []
        self._observing = 0.0

    def reset(self) -> None:
        self.inner.reset()

    def observe_scan(self, observation: Observation) -> None:
        start = time.perf_counter()
        self.inner.observe_scan(observation)
        self._observing = time.perf_counter() - start

    def step(self, observation: Observation) -> StepResult:
        start = time.perf_counter()
        result = self.inner.step(observation)
        self.samples.append(time.perf_counter() - start + self._observing)
        self._observing = 0.0
        return result


def navigator_step(beams: int, mode: str, moving: int = 0, circles: int = 300) -> FloatArray:
    """Seconds per navigator step over closed-loop runs to NAVIGATOR_GOALS in the clutter world
    of `circles` circles, or among `moving` moving circles (engine_perf.moving_world) if
    moving > 0."""
    if moving:
        world = engine_perf.moving_world(beams=beams, circles=moving)
    else:
        world = engine_perf.clutter_world(beams=beams, circles=circles)
    limits = world.robot_limits()
    timed = _Timed(Navigator(config_for_robot(limits, mode)))
    for goal in NAVIGATOR_GOALS:
        robot = dataclasses.replace(world.robot(), goal=goal)
        run_episode(dataclasses.replace(world, robots=(robot,), timeout=NAVIGATOR_TIMEOUT), timed)
    return np.asarray(timed.samples)


def navigator_figures(
    runs: int = NAVIGATOR_RUNS,
) -> tuple[dict[str, dict[str, dict[str, Any]]], dict[str, Any]]:
    """The navigator step's stats per mode and beam count, and the engine step of the same runs.

    The stats are over all samples of `runs` runs of navigator_step, with the median of the
    runs' medians as median_ms (module doc) and the runs' medians. The engine step (1081 beams,
    300 circles) is measured in each run after its cases. So a navigator / engine ratio
    compares medians of the same run: a shared host's speed moves from one minute to the next.
    """
    cases = [(mode, beams, 0) for mode in NAVIGATOR_MODES for beams in NAVIGATOR_BEAMS]
    cases += [(mode, 1081, NAVIGATOR_MOVING_CIRCLES) for mode in NAVIGATOR_MODES]
    samples: dict[tuple[str, int, int], list[FloatArray]] = {case: [] for case in cases}
    engine_medians: list[float] = []
    for _ in range(runs):  # each case's runs spread over the whole measurement
        for mode, beams, moving in cases:
            samples[mode, beams, moving].append(navigator_step(beams, mode, moving))
        engine_medians.append(float(np.median(engine_perf.measure_engine_step(1081, 300))) * 1e3)
    engine = {"run_medians_ms": engine_medians, "median_ms": float(np.median(engine_medians))}
    figures: dict[str, dict[str, dict[str, Any]]] = {mode: {} for mode in NAVIGATOR_MODES}
    for (mode, beams, moving), run_samples in samples.items():
        run_medians = [float(np.median(run)) * 1e3 for run in run_samples]
        figures[mode][f"{beams}, {moving} moving" if moving else str(beams)] = {
            **stats(np.concatenate(run_samples)),
            "median_ms": float(np.median(run_medians)),
            "run_medians_ms": run_medians,
        }
    return figures, engine


# Where a family-mode step's time goes: the stages' functions (module, name), their cumulative
# time under cProfile; the navigator's own total is observe_scan plus step.
PROFILE_STAGES = (
    ("obstacle tracker", "tracking.py", "update"),
    ("scan to obstacles (clusters, circles)", "scan_processing.py", "scan_obstacles"),
    ("navigation function", "family.py", "_cost_to_go"),
    ("candidate paths: targets, clearance, cost", "family.py", "_targets"),
    ("candidate paths: targets, clearance, cost", "family.py", "_candidates"),
    ("candidate paths: targets, clearance, cost", "family.py", "_clearance"),
    ("candidate paths: targets, clearance, cost", "family.py", "_cost"),
    ("candidate paths: targets, clearance, cost", "family.py", "_free_reach"),
    ("moving obstacles: the timed stage", "family.py", "_timed"),
    ("safety layer", "safety.py", "safe_command"),
)
PROFILE_TOTAL = (("navigator.py", "observe_scan"), ("navigator.py", "step"))


def navigator_profile(beams: int = 1081, moving: int = 0) -> dict[str, Any]:
    """Shares of a family-mode navigator step's time per stage (PROFILE_STAGES), from cProfile
    over navigator_step's closed loop (the clutter world, or `moving` moving circles); the
    profiler's overhead inflates every stage, so only the shares are reported."""
    import cProfile
    import pstats

    profiler = cProfile.Profile()
    profiler.enable()
    navigator_step(beams, "family", moving)
    profiler.disable()
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    cumulative: dict[tuple[str, str], float] = {}
    for (path, _, name), (_, _, _, total, _) in stats.items():
        key = (Path(path).name, name)
        cumulative[key] = cumulative.get(key, 0.0) + total
    whole = sum(cumulative.get(key, 0.0) for key in PROFILE_TOTAL)
    shares: dict[str, float] = {}
    for stage, module, name in PROFILE_STAGES:
        shares[stage] = shares.get(stage, 0.0) + cumulative.get((module, name), 0.0) / whole
    shares["the rest (law, guidance, bookkeeping)"] = 1.0 - sum(shares.values())
    return {"beams": beams, "moving_circles": moving, "shares": shares}


def navigator_floor(runs: int = NAVIGATOR_RUNS) -> dict[str, Any]:
    """What a family-mode step costs whatever it sees: with FLOOR_BEAMS beams and no obstacle,
    beside the 1081-beam clutter of 300 circles, `runs` runs of each in turn; medians of the
    runs' medians and their ratio in the same run."""
    cases = {"open": (FLOOR_BEAMS, 0), "clutter": (1081, 300)}
    medians: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(runs):
        for name, (beams, circles) in cases.items():
            step = navigator_step(beams, "family", circles=circles)
            medians[name].append(float(np.median(step)) * 1e3)
    figure: dict[str, Any] = {
        "open_beams": FLOOR_BEAMS,
        **{f"{name}_median_ms": float(np.median(values)) for name, values in medians.items()},
        **{f"{name}_run_medians_ms": values for name, values in medians.items()},
    }
    figure["ratio"] = figure["open_median_ms"] / figure["clutter_median_ms"]
    return figure


def engine_figures(runs: int = ENGINE_RUNS) -> dict[str, dict[str, Any]]:
    """The engine step plus a 1081-beam scan among 300 still circles and among 25 moving ones,
    `runs` runs of each in turn; the moving median over the static one in the same run."""
    static: list[FloatArray] = []
    moving: list[FloatArray] = []
    for _ in range(runs):
        static.append(engine_perf.measure_engine_step(1081, 300))
        moving.append(engine_perf.measure_engine_step(1081, moving=ENGINE_MOVING_CIRCLES))

    def figure(samples: list[FloatArray]) -> dict[str, Any]:
        run_medians = [float(np.median(run)) * 1e3 for run in samples]
        return {
            **stats(np.concatenate(samples)),
            "median_ms": float(np.median(run_medians)),
            "run_medians_ms": run_medians,
        }

    still, motion = figure(static), figure(moving)
    return {
        "engine_step": {**still, "beams": 1081, "circles": 300},
        "engine_moving_step": {
            **motion,
            "beams": 1081,
            "moving_circles": ENGINE_MOVING_CIRCLES,
            "ratio_to_static": motion["median_ms"] / still["median_ms"],
        },
    }


def barn_wall_time(workers: int | None = None, progress: bool = True) -> dict[str, Any]:
    """Wall time of the whole BARN suite with the default controller and workers."""
    return suite_wall_time(barn_suite(), workers, progress)


def dynabarn_wall_time(workers: int | None = None, progress: bool = True) -> dict[str, Any]:
    """Wall time of the whole DynaBARN suite with the default controller and workers."""
    return suite_wall_time(dynabarn_suite(), workers, progress)


def suite_wall_time(
    cases: list[Case], workers: int | None = None, progress: bool = True
) -> dict[str, Any]:
    """Wall time of a suite with the default controller and `workers` (default: per core)."""
    count = workers or default_workers()
    start = time.perf_counter()
    records = run_bench(cases, [DEFAULT_CONTROLLER], workers=count, progress=progress)
    wall = time.perf_counter() - start
    return {
        "controller": DEFAULT_CONTROLLER,
        "worlds": len(cases),
        "workers": count,
        "wall_time_s": wall,
        "success_rate": sum(r.success for r in records) / len(records),
    }


def measure(
    parts: Sequence[str], *, workers: int | None = None, progress: bool = True
) -> dict[str, Any]:
    """The figures of the given PARTS, with the machine."""
    figures: dict[str, Any] = {"machine": machine()}
    if "navigator" in parts:
        figures["navigator_step"], figures["navigator_engine_step"] = navigator_figures()
    if "profile" in parts:
        figures["navigator_profile"] = [navigator_profile(), navigator_profile(moving=25)]
        figures["navigator_floor"] = navigator_floor()
    if "engine" in parts:
        figures.update(engine_figures())
    if "latency" in parts:
        figures["latency"] = latency_figures()
    if "lockstep" in parts:
        figures["lockstep"] = lockstep_figures()
    if "fleet" in parts:
        figures["fleet"] = fleet_figures()
    if "barn" in parts:
        figures["barn_suite"] = barn_wall_time(workers, progress)
    if "dynabarn" in parts:
        figures["dynabarn_suite"] = dynabarn_wall_time(workers, progress)
    if "startup" in parts:
        from pronav_bench.startup import first_start

        figures["startup"] = first_start()
    return figures


def navigator_step_table(figures: Mapping[str, Any]) -> list[str]:
    """The navigator step per mode and beams, and the engine step of the same runs."""
    lines = [
        "| navigator step | beams | median (ms) | runs' medians (ms) | p99 (ms) | samples |",
        "|---|---|---|---|---|---|",
    ]
    for mode, by_beams in figures["navigator_step"].items():
        for beams, s in by_beams.items():
            runs = ", ".join(f"{median:.3f}" for median in s["run_medians_ms"])
            lines.append(
                f"| {mode} | {beams} | {s['median_ms']:.3f} | {runs} | "
                f"{s['p99_ms']:.3f} | {s['samples']} |"
            )
    if "navigator_engine_step" in figures:
        s = figures["navigator_engine_step"]
        runs = ", ".join(f"{median:.3f}" for median in s["run_medians_ms"])
        lines.append(
            f"| engine step, in the same runs | 1081 | {s['median_ms']:.3f} | {runs} | | |"
        )
    return [*lines, ""]


def profile_table(profiles: Sequence[Mapping[str, Any]]) -> list[str]:
    """Where a family-mode step's time goes, a column per profile."""
    header = [
        f"{p['beams']} beams, {p['moving_circles']} moving"
        if p["moving_circles"]
        else f"{p['beams']} beams, still clutter"
        for p in profiles
    ]
    lines = [
        "| where a family-mode step's time goes (cProfile shares) | " + " | ".join(header) + " |",
        "|---|" + "---|" * len(profiles),
    ]
    for stage in profiles[0]["shares"]:
        cells = " | ".join(f"{100.0 * p['shares'][stage]:.0f} %" for p in profiles)
        lines.append(f"| {stage} | {cells} |")
    return [*lines, ""]


def floor_table(f: Mapping[str, Any]) -> list[str]:
    """A family-mode step with no obstacle in sight beside the clutter's."""
    return [
        "| a family-mode step whatever it sees | median (ms) | runs' medians (ms) |",
        "|---|---|---|",
        f"| {f['open_beams']} beams, no obstacle | {f['open_median_ms']:.3f} "
        f"({f['ratio']:.2f} x the clutter) | "
        + ", ".join(f"{m:.3f}" for m in f["open_run_medians_ms"])
        + " |",
        f"| 1081 beams, 300 circles | {f['clutter_median_ms']:.3f} | "
        + ", ".join(f"{m:.3f}" for m in f["clutter_run_medians_ms"])
        + " |",
        "",
    ]


def engine_table(figures: Mapping[str, Any]) -> list[str]:
    """The engine step with its scan, among still circles and among moving ones."""
    s = figures["engine_step"]
    lines = [
        "| engine step + scan | median (ms) | p99 (ms) | samples |",
        "|---|---|---|---|",
        f"| {s['beams']} beams, {s['circles']} circles | {s['median_ms']:.3f} | "
        f"{s['p99_ms']:.3f} | {s['samples']} |",
    ]
    if "engine_moving_step" in figures:
        m = figures["engine_moving_step"]
        lines.append(
            f"| {m['beams']} beams, {m['moving_circles']} moving circles | "
            f"{m['median_ms']:.3f} ({m['ratio_to_static']:.2f} x the still clutter) | "
            f"{m['p99_ms']:.3f} | {m['samples']} |"
        )
    return [*lines, ""]


def suite_time_table(title: str, s: Mapping[str, Any]) -> list[str]:
    """A suite's wall time with its workers and success rate."""
    return [
        f"| {title} | worlds | workers | wall time (s) | success |",
        "|---|---|---|---|---|",
        f"| {s['controller']} | {s['worlds']} | {s['workers']} | "
        f"{s['wall_time_s']:.1f} | {100 * s['success_rate']:.1f} % |",
        "",
    ]


def markdown(figures: Mapping[str, Any], with_bars: bool = True) -> str:
    """The figures as markdown: the machine, then one table per part measured.

    With `with_bars`, the issue's bars follow, met or not (pronav_bench.perf_bars).
    """
    m = figures["machine"]
    lines = [
        f"Machine: {m['cpu']}, {m['cores']} cores ({m['usable_cores']} usable), "
        f"Python {m['python']}, numpy {m['numpy']}, {m['platform']}",
        "",
    ]
    if "navigator_step" in figures:
        lines += navigator_step_table(figures)
    if "navigator_profile" in figures:
        lines += profile_table(figures["navigator_profile"])
    if "navigator_floor" in figures:
        lines += floor_table(figures["navigator_floor"])
    if "engine_step" in figures:
        lines += engine_table(figures)
    if "latency" in figures:
        lines += latency_table(by_executor(figures["latency"]))
    if "lockstep" in figures:
        lines += lockstep_table(by_executor(figures["lockstep"]))
    if "fleet" in figures:
        lines += fleet_table(figures["fleet"])
    for key, title in (("barn_suite", "BARN suite"), ("dynabarn_suite", "DynaBARN suite")):
        if key in figures:
            lines += suite_time_table(title, figures[key])
    if "startup" in figures:
        from pronav_bench.startup import markdown as startup_markdown

        lines += startup_markdown(figures["startup"])
    if with_bars:
        lines += bars_markdown(performance_bars(figures))
    return "\n".join(lines)


def latency_table(by_executor: Mapping[str, Any]) -> list[str]:
    """The latency figures of each executor: controller, relay and their ratios."""
    lines = [
        "| odom -> cmd_vel over DDS, scans on their own clock | executor | median (ms) | "
        "p99 (ms) | samples | lost |",
        "|---|---|---|---|---|---|",
    ]
    for executor, s in by_executor.items():
        for key in ("controller", "relay"):
            lines.append(
                f"| {key} | {executor} | {s[key]['median_ms']:.3f} | {s[key]['p99_ms']:.3f} | "
                f"{s[key]['samples']} | {s['losses'][key]} |"
            )
        runs = {
            key: ", ".join(f"{r:.2f}" for r in s.get(f"run_ratios_{key}", []))
            for key in ("median", "p99")
        }
        lines.append(
            f"| ratio controller / relay, median of the runs' (each run's) | {executor} | "
            f"{s['ratio_median']:.2f} ({runs['median']}) | {s['ratio_p99']:.2f} ({runs['p99']}) "
            "| | |"
        )
    return [*lines, ""]


def lockstep_table(by_executor: Mapping[str, Any]) -> list[str]:
    """The lockstep loop's figures of each executor."""
    lines = [
        "| lockstep closed loop over DDS | executor | runs | sim time (s) | wall time (s) | "
        "real-time factor: median (lowest) | per run | CPU ms per sim s: simulator, "
        "controller | end |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for executor, s in by_executor.items():
        factors = ", ".join(f"{run['real_time_factor']:.1f}" for run in s["runs"])
        lines.append(
            f"| {s['world']} | {executor} | {len(s['runs'])} | {s['sim_time_s']:.1f} | "
            f"{s['wall_time_s']:.1f} | {s['real_time_factor']:.1f} ({s['lowest_factor']:.1f}) | "
            f"{factors} | {s.get('simulator_cpu_ms_per_sim_s', math.nan):.1f}, "
            f"{s.get('controller_cpu_ms_per_sim_s', math.nan):.1f} | {s['final_state']} |"
        )
    return [*lines, ""]


def fleet_table(s: Mapping[str, Any]) -> list[str]:
    """The fleet's figures: lockstep, the killed simulator, real time, the cost per robot."""
    lock, killed, real = s["lockstep"], s["killed_simulator"], s["real_time"]
    ended = ", ".join(sorted(set(lock["final_states"].values())))
    answers = real["answers"]
    return [
        f"| fleet: {s['robots']} robots, {s['world']} ({s['executor']} executor) | figure |",
        "|---|---|",
        f"| lockstep: real-time factor, median of {len(lock['runs'])} runs (lowest) | "
        f"{lock['real_time_factor']:.2f} x ({lock['lowest_factor']:.2f} x; "
        f"{lock['sim_time_s']:.1f} s sim in {lock['wall_time_s']:.1f} s wall; ends {ended}) |",
        f"| lockstep: robots that touched a robot or an obstacle, all runs | "
        f"{lock['collided_robots']} |",
        f"| lockstep: controllers that went STALE | {lock['stale_controllers']} |",
        f"| simulator killed: controllers STALE | {killed['stale']} of {killed['driving']} "
        f"driving, within {killed['stale_after_s_max']:.2f} s |",
        f"| real time: odometry sent -> its cmd_vel sent (DDS source timestamps), median / p99 "
        f"(ms) | {answers.get('median_ms', math.nan):.1f} / "
        f"{answers.get('p99_ms', math.nan):.1f} (worst robot's p99 "
        f"{real['worst_robot_p99_ms']:.1f}; {answers.get('samples', 0)} answers, "
        f"{real['unanswered_before_next_odometry']} odometry messages not answered before the "
        "next was sent) |",
        f"| CPU per robot and sim second, lockstep: controller, simulator (ms) | "
        f"{lock['controller_cpu_ms_per_sim_s']:.1f}, "
        f"{lock['simulator_cpu_ms_per_sim_s_per_robot']:.1f} |",
        f"| CPU per robot and sim second, real time: controller, simulator (ms) | "
        f"{real['controller_cpu_ms_per_sim_s']:.1f}, "
        f"{real['simulator_cpu_ms_per_sim_s_per_robot']:.1f} |",
        "",
    ]
