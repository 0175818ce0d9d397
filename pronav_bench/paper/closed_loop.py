"""The paper's scenarios driven in closed loop: the navigator in the simulator, ROS-free.

Every run goes through `sim_node.episode.run_episode` (control at 20 Hz, the world's laser and
limits: v <= 1, |w| <= 2, the disc of radius 0.25) with a controller of
`pronav_core.controllers`. Where the paper fixes (N, a), the navigator runs with them in the
paper's own angle convention (`los_reference = "odom"`: sigma from the x axis, sigma0 in
[0, 2 pi)). It uses Section 6.3's avoidance (`avoidance_mode = "paper"`), every other parameter
at its default, so the heading feedback k_theta and the limits act, as on a robot. A run's
figures go to a JSON record (docs/paper/closed_loop.json), which the page is written from.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pronav_bench.engine_perf import WORLDS_DIR
from pronav_bench.paper import figures, tables
from pronav_bench.paper.integration import distance_to_polyline, polyline_gap
from pronav_core.controllers import make_controller
from pronav_core.navigation.config import NavigatorConfig, config_for_robot
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.scan_processing import scan_obstacles
from pronav_core.paper.closed_form import closed_form_paths
from pronav_core.paper.histogram import SectorHistogram, sector_histogram
from pronav_core.paper.obstacles import Circles
from pronav_core.types import (
    Controller,
    FloatArray,
    Goal,
    NavState,
    Observation,
    Pose2D,
    StepResult,
)
from sim_node.episode import EpisodeResult, run_episode
from sim_node.geometry import PolygonSet, distance_to_circles
from sim_node.world import RobotSpec, World, load_world

CONTROL_RATE = 20.0
DEFAULT_PROGRESS_TIMEOUT = NavigatorConfig().progress_timeout
FIG13_PROGRESS_TIMEOUT = 300.0
"""Fig. 13's runs: some paths of (50) move away from the goal for longer than the navigator's
default progress_timeout (30 s) before they turn back, and the navigator would give up."""
HISTOGRAM_PANELS = 4
"""Subgoal choices of Fig. 14's run whose histogram Fig. 15 shows, evenly picked."""


@dataclass(frozen=True)
class Step:
    """What a control step decided: state, intermediary goal and the law in force."""

    time: float
    x: float
    y: float
    state: str
    subgoal: tuple[float, float] | None
    N: float
    a: float
    los_angle: float


@dataclass(frozen=True)
class SubgoalChoice:
    """A new intermediary goal G1 (Section 6.3) and the polar histogram (51) it was chosen in."""

    time: float
    robot: tuple[float, float]
    subgoal: tuple[float, float]
    direction: float
    goal_los: float
    histogram: SectorHistogram
    circles: Circles
    """The scanned circles of the active region, inflated (what the histogram counts)."""
    chosen_count: int
    """P of the sector holding the direction of G1."""
    obstacle_distance: float
    """Distance from G1 to the world's true obstacles (negative inside one)."""


@dataclass(frozen=True)
class Run:
    """One closed-loop run with what each step decided."""

    key: str
    controller: str
    world: World
    goal: Goal
    result: EpisodeResult
    steps: tuple[Step, ...]
    choices: tuple[SubgoalChoice, ...]

    @property
    def xy(self) -> FloatArray:
        """The robot's centre at every control instant, (n, 2)."""
        trajectory = self.result.trajectory
        path: FloatArray = np.column_stack([trajectory.x, trajectory.y])
        return path


def world_distance(world: World, point: FloatArray) -> float:
    """Distance from `point` to the nearest obstacle of `world`, negative inside one."""
    distances = [math.inf]
    if world.circles.size:
        distances.append(float(np.min(distance_to_circles(point, world.circles))))
    if world.polygons:
        distances.append(PolygonSet(list(world.polygons)).signed_distance(point))
    return min(distances)


class _Recorder:
    """The on_step hook of a run: steps, and the histograms of new subgoals when asked."""

    def __init__(self, world: World, navigator: Navigator | None, histograms: bool) -> None:
        self.world = world
        self.navigator = navigator if histograms else None
        self.steps: list[Step] = []
        self.choices: list[SubgoalChoice] = []

    def __call__(self, observation: Observation, result: StepResult) -> None:
        pose = observation.pose
        subgoal = None if result.subgoal is None else (result.subgoal.x, result.subgoal.y)
        diagnostics = result.diagnostics

        def number(name: str) -> float:
            value = diagnostics.get(name, math.nan)
            return float(value) if isinstance(value, float | int) else math.nan

        previous = self.steps[-1].subgoal if self.steps else None
        self.steps.append(
            Step(
                observation.time,
                pose.x,
                pose.y,
                result.state.value,
                subgoal,
                number("N"),
                number("a"),
                number("los_angle"),
            )
        )
        if subgoal is not None and subgoal != previous and self.navigator is not None:
            self.choices.append(self._choice(observation, subgoal))

    def _choice(self, observation: Observation, subgoal: tuple[float, float]) -> SubgoalChoice:
        """The histogram (51) the paper's avoidance chose G1 in, rebuilt from the same scan."""
        assert self.navigator is not None and observation.scan is not None
        assert observation.goal is not None
        config = self.navigator.config
        pose, goal = observation.pose, observation.goal
        obstacles = scan_obstacles(observation.scan, pose, config)
        robot = np.array([pose.x, pose.y])
        edge = np.hypot(*(obstacles.centres - robot).T) - obstacles.radii
        goal_range = math.hypot(goal.x - pose.x, goal.y - pose.y)
        active = (edge > 0.0) & (edge < config.active_region) & (edge < goal_range)
        circles = Circles(obstacles.centres[active], obstacles.radii[active])
        histogram = sector_histogram(robot, circles, self.navigator.tunables.paper.sectors)
        direction = math.atan2(subgoal[1] - pose.y, subgoal[0] - pose.x)
        sector = int((direction + math.pi) // histogram.width) % histogram.counts.size
        return SubgoalChoice(
            time=observation.time,
            robot=(pose.x, pose.y),
            subgoal=subgoal,
            direction=direction,
            goal_los=math.atan2(goal.y - pose.y, goal.x - pose.x),
            histogram=histogram,
            circles=circles,
            chosen_count=int(histogram.counts[sector]),
            obstacle_distance=world_distance(self.world, np.asarray(subgoal)),
        )


def law_navigator(
    world: World,
    N: float,
    a: float,
    los_reference: str = "odom",
    avoidance_mode: str = "paper",
    progress_timeout: float | None = None,
) -> Navigator:
    """The navigator for the world's robot with the paper's (N, a), other parameters default
    (`progress_timeout` too unless given)."""
    config = dataclasses.replace(
        config_for_robot(world.robot_limits(), avoidance_mode),
        navigation_constant=N,
        deviation_angle=a,
        los_reference=los_reference,
    )
    if progress_timeout is not None:
        config = dataclasses.replace(config, progress_timeout=progress_timeout)
    return Navigator(config)


def run(
    key: str,
    description: str,
    world: World,
    controller: Controller,
    goal: Goal | None = None,
    histograms: bool = False,
) -> Run:
    """One run of `controller` in `world` (to `goal`, default the world's)."""
    navigator = controller if isinstance(controller, Navigator) else None
    recorder = _Recorder(world, navigator, histograms)
    result = run_episode(world, controller, control_rate=CONTROL_RATE, on_step=recorder, goal=goal)
    spec_goal = goal if goal is not None else world.robot().goal
    assert spec_goal is not None
    return Run(
        key,
        description,
        world,
        spec_goal,
        result,
        tuple(recorder.steps),
        tuple(recorder.choices),
    )


def _state_time(run: Run, state: str) -> float:
    return sum(1 for step in run.steps if step.state == state) / CONTROL_RATE


def summary(run: Run) -> dict[str, Any]:
    """The run's outcome and measures, JSON-ready except for non-finite floats."""
    result = run.result
    return {
        "controller": run.controller,
        "success": result.success,
        "collision": result.collision,
        "timeout": result.timeout,
        "time": result.time,
        "path_length": result.path_length,
        "min_clearance": result.min_clearance,
        "final_x": float(result.trajectory.x[-1]),
        "final_y": float(result.trajectory.y[-1]),
        "final_range": math.hypot(
            run.goal.x - float(result.trajectory.x[-1]), run.goal.y - float(result.trajectory.y[-1])
        ),
        "aligning_time": _state_time(run, NavState.ALIGNING.value),
        "avoiding_time": _state_time(run, NavState.AVOIDING.value),
    }


def final_los_deg(run: Run, sigma0: float) -> float:
    """The LOS angle at the run's last sample (within goal tolerance), on sigma0's branch."""
    return math.degrees(float(figures.los_angles(run.xy, (run.goal.x, run.goal.y), sigma0)[-1]))


# ------------------------------------------------------------------------- the scenarios
def _paper_world(name: str) -> World:
    return load_world(WORLDS_DIR / f"{name}.yaml")


def fig7_runs(facts: Sequence[figures.Fig7Goal]) -> tuple[list[Run], dict[str, Any]]:
    """Fig. 7: worlds/fig07_goals.yaml (theta0 = 132.57 deg) to each goal, N = 3, a = 0."""
    world = _paper_world("fig07_goals")
    runs, records = [], {}
    for goal in facts:
        key = f"fig07_goal_{goal.goal[0]:.0f}"
        navigator = law_navigator(world, figures.FIG7_N, figures.FIG7_A)
        done = run(key, "navigator N = 3, a = 0 (odom)", world, navigator, Goal(*goal.goal))
        runs.append(done)
        records[key] = summary(done) | {
            "gap": polyline_gap(done.xy, goal.closed),
            "final_los_deg": final_los_deg(done, math.radians(goal.sigma0_deg)),
        }
    return runs, records


def fig8_runs(facts: figures.Fig8) -> tuple[list[Run], dict[str, Any]]:
    """Figs. 8, 9: worlds/fig08_left.yaml (a = -pi/3) and fig09_right.yaml (a = +pi/3)."""
    runs, records = [], {}
    sigma0 = math.pi / 2
    sigmas = []
    for name, detour in (("fig08_left", facts.left), ("fig09_right", facts.right)):
        world = _paper_world(name)
        navigator = law_navigator(world, figures.FIG8_N, detour.a)
        done = run(name, f"navigator N = 3, a = {detour.a:+.4f} (odom)", world, navigator)
        runs.append(done)
        sigmas.append(figures.los_angles(done.xy, figures.FIG8_GOAL, sigma0))
        records[name] = summary(done) | {
            "gap": polyline_gap(done.xy, detour.closed),
            "final_los_deg": final_los_deg(done, sigma0),
        }
    common = min(s.size for s in sigmas)
    total = sigmas[0][:common] + sigmas[1][:common]
    records["fig09_symmetry"] = {
        "symmetry_gap_deg": math.degrees(float(np.max(np.abs(total - math.pi)))),
        "samples": common,
    }
    return runs, records


def fig11_runs(facts: Sequence[figures.Fig11Case]) -> tuple[list[Run], dict[str, Any]]:
    """Fig. 11: worlds/fig11_rectangle.yaml with a = +35 deg, a = -35 deg on the paper's branch,
    the mirrored right detour (x0 = -80 deg, `los_reference = "start"`), a potential field."""
    world = _paper_world("fig11_rectangle")
    left, paper_branch, mirrored = facts
    mirrored_x0 = math.radians(mirrored.x0_deg + 360.0)  # -440 deg = -80 deg mod 360
    plans: list[tuple[str, str, Controller, figures.Fig11Case | None]] = [
        (
            "fig11_left",
            "navigator N = 3.25, a = +35 deg (odom)",
            law_navigator(world, figures.FIG11_N, math.radians(left.a_deg)),
            left,
        ),
        (
            "fig11_right_paper_branch",
            "navigator N = 3.25, a = -35 deg (odom)",
            law_navigator(world, figures.FIG11_N, math.radians(paper_branch.a_deg)),
            paper_branch,
        ),
        (
            "fig11_right_mirrored",
            "navigator N = 3.25, x0 = -80 deg (start)",
            law_navigator(world, figures.FIG11_N, mirrored_x0, los_reference="start"),
            mirrored,
        ),
        (
            "fig11_potential_field",
            "potential-field",
            make_controller("potential-field", world.robot_limits()),
            None,
        ),
    ]
    runs, records = [], {}
    for key, description, controller, case in plans:
        done = run(key, description, world, controller)
        runs.append(done)
        record = summary(done) | {"rectangle_clearance": figures.rectangle_clearance(done.xy)}
        if case is not None:
            record["gap"] = polyline_gap(done.xy, case.closed)
        records[key] = record
    return runs, records


def fig13_world(N: float) -> World:
    """Start (50, 0) with the heading of (35) for N and a = 0, goal (50, 50), no obstacle."""
    base = _paper_world("fig08_left")
    robot = RobotSpec(
        pose=Pose2D(tables.START[0], tables.START[1], N * tables.SIGMA0 + tables.DEVIATION),
        radius=base.robot().radius,
        goal=Goal(*tables.GOAL),
    )
    return dataclasses.replace(base, robots=(robot,), timeout=400.0, source="<fig13>")


def fig13_runs(facts: Sequence[figures.Fig13Path]) -> tuple[list[Run], dict[str, Any]]:
    """Fig. 13: the predetermined paths of Tables 1, 2 driven by the navigator, a = 0."""
    runs, records = [], {}
    by_point = {row.point: row.xy for row in tables.PRINTED}
    for path in facts:
        key = f"fig13_{path.point}" + ("_paper" if path.paper else "")
        world = fig13_world(path.N)
        navigator = law_navigator(
            world, path.N, tables.DEVIATION, progress_timeout=FIG13_PROGRESS_TIMEOUT
        )
        done = run(key, f"navigator N = {path.N:.5f}, a = 0 (odom)", world, navigator)
        runs.append(done)
        records[key] = summary(done) | {
            "miss": distance_to_polyline(np.asarray(by_point[path.point]), done.xy),
            "gap": polyline_gap(done.xy, path.closed),
        }
    return runs, records


def _episodes(run: Run) -> list[tuple[int, int]]:
    """(first, last) step indices of each stretch steered to intermediary goals."""
    stretches: list[tuple[int, int]] = []
    start = None
    for index, step in enumerate(run.steps):
        if step.subgoal is not None and start is None:
            start = index
        elif step.subgoal is None and start is not None:
            stretches.append((start, index - 1))
            start = None
    if start is not None:
        stretches.append((start, len(run.steps) - 1))
    return stretches


def final_phase_plan(run: Run, samples: int = 2000) -> tuple[int, FloatArray] | None:
    """The closed-form path (42) of the law in force after the last intermediary goal.

    Returns the step index where the law went back to the goal, and that path from there;
    None when the run never left the goal's law or ended on an intermediary goal.
    """
    stretches = _episodes(run)
    if not stretches or stretches[-1][1] + 1 >= len(run.steps):
        return None
    index = stretches[-1][1] + 1
    step = run.steps[index]
    goal = (run.goal.x, run.goal.y)
    r0 = math.hypot(goal[0] - step.x, goal[1] - step.y)
    path = closed_form_paths(r0, step.los_angle, [step.N], [step.a], samples)[0]
    return index, path + np.asarray(goal)


def _episode_record(run: Run, first: int, last: int) -> dict[str, Any]:
    steps = run.steps[first : last + 1]
    back = run.steps[last + 1] if last + 1 < len(run.steps) else None
    return {
        "start_time": steps[0].time,
        "end_time": steps[-1].time,
        "start_x": steps[0].x,
        "start_y": steps[0].y,
        "subgoals": len({step.subgoal for step in steps}),
        "N_values": sorted({round(step.N, 6) for step in steps}),
        "first_a": steps[0].a,
        "back_N": None if back is None else back.N,
        "back_a": None if back is None else back.a,
    }


def fig14_runs() -> tuple[list[Run], dict[str, Any]]:
    """Figs. 14, 15: worlds/fig14_multi_obstacle.yaml (our obstacle layout) with Section 6.3 as
    written (avoidance_mode paper, N = 3) and with the default navigator (family)."""
    world = _paper_world("fig14_multi_obstacle")
    limits = world.robot_limits()
    plans = (
        (
            "fig14_paper",
            "navigator, avoidance_mode paper",
            Navigator(config_for_robot(limits, "paper")),
            True,
        ),
        ("fig14_family", "navigator (default, family)", Navigator(config_for_robot(limits)), False),
    )
    runs, records = [], {}
    for key, description, navigator, histograms in plans:
        done = run(key, description, world, navigator, histograms=histograms)
        runs.append(done)
        record = summary(done) | {
            "episodes": [_episode_record(done, *stretch) for stretch in _episodes(done)],
            "subgoal_count": len({s.subgoal for s in done.steps if s.subgoal is not None}),
        }
        plan = final_phase_plan(done)
        if plan is not None:
            index, path = plan
            record["final_phase_start"] = done.steps[index].time
            record["final_phase_gap"] = polyline_gap(done.xy[index:], path)
        if histograms:
            choices = done.choices
            radius = world.robot().radius
            record["inflation"] = navigator.config.inflation
            record["choices"] = len(choices)
            record["choices_free_in_histogram"] = sum(c.chosen_count == 0 for c in choices)
            record["choices_outside_obstacles"] = sum(c.obstacle_distance > 0.0 for c in choices)
            record["choices_clear_of_disc"] = sum(c.obstacle_distance > radius for c in choices)
            record["shown_choices"] = [
                {
                    "time": choices[i].time,
                    "robot": list(choices[i].robot),
                    "subgoal": list(choices[i].subgoal),
                    "direction_deg": math.degrees(choices[i].direction),
                    "goal_los_deg": math.degrees(choices[i].goal_los),
                    "chosen_count": choices[i].chosen_count,
                    "active_circles": len(choices[i].circles),
                    "free_sectors": int(np.sum(choices[i].histogram.counts == 0)),
                }
                for i in shown_choices(len(choices))
            ]
        records[key] = record
    return runs, records


def shown_choices(count: int) -> list[int]:
    """Indices of the subgoal choices Fig. 15 shows: HISTOGRAM_PANELS evenly spread."""
    if count == 0:
        return []
    return sorted({int(i) for i in np.linspace(0, count - 1, HISTOGRAM_PANELS).round()})


def closed_loop(facts: figures.ClosedFormFacts) -> tuple[dict[str, Run], dict[str, Any]]:
    """Every closed-loop run of the page, and their records by key."""
    runs: dict[str, Run] = {}
    records: dict[str, Any] = {}
    for made, made_records in (
        fig7_runs(facts.fig7),
        fig8_runs(facts.fig8),
        fig11_runs(facts.fig11),
        fig13_runs(facts.fig13),
        fig14_runs(),
    ):
        runs.update({done.key: done for done in made})
        records.update(made_records)
    return runs, records
