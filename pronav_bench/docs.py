"""Write docs/benchmarks.md from the JSON that `make bench` leaves in docs/bench/.

    python -m pronav_bench.docs docs/bench docs/benchmarks.md

Every figure on the page comes from those files; the page says which command made them.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pronav_bench import perf, perf_bars
from pronav_bench.report import TABLE_OPTIONS, Summary, group_table, markdown_table
from pronav_core.controllers import BENCH_CONTROLLERS, DEFAULT_CONTROLLER
from pronav_core.navigation.config import NavigatorConfig

ROBOTS_TEXT = (
    'Each robot preset (`config/robots/`, docs/controller.md "Robot presets") as its world '
    "`worlds/robots/NAME.yaml` gives it: its disc, speed and acceleration limits, its laser "
    "(TurtleBot3: LDS-01, 360 beams at 5 Hz, 0.12-3.5 m, noise 0.015 m; TurtleBot 4: 720 "
    "beams at 5.5 Hz, 0.15-12 m; Jackal: 270 deg, 1081 beams at 40 Hz, 0.06-10 m, noise "
    "0.02 m) and a base that acts on a command 0.1 s after it is sent, the navigator built "
    "for it as the preset is (a test checks that they agree). *Fields*: 20 BARN worlds "
    "(0, 15, ..., 285) scaled by the preset's inflated disc (radius + safety_margin 0.1 m) "
    "over BARN's Jackal's (0.35 m): cylinders, start and goal, so that the gaps are as "
    "narrow for each robot as BARN's are for the Jackal; success within 0.25 m (the "
    "presets' goal tolerance, not BARN's 1 m). Reference: BARN's path, scaled. *People*: "
    "10 seeded halls of 12 m x 5 m inside walls, six people (discs of 0.2-0.35 m walking "
    "to and fro at 0.4-1.3 m/s in straight lines, three across the hall and three along "
    "it, none giving way) while the robot crosses 10 m of it; a contact is a collision "
    "whoever moved into whom, *at fault* when the robot was moving toward the person. "
    "Timeout: 60 s plus six times the run at full speed. Before (2026-12-25): the Burger "
    "reached 55 % of its fields, stopping at the entrance of 9 where the navigation "
    "function's 0.25 m cells closed its gaps (now scaled with its disc, docs/controller.md "
    '"Robot presets"); at fault among people: Burger 0 %, Waffle Pi 20 %, TurtleBot 4 20 %, '
    "Jackal 30 %, each moving into a person walking across its way, before the safety layer "
    "grew the discs of tracks that may move by their manoeuvres."
)


SUITES = (
    (
        "paper",
        "The paper's Section 7 scenarios",
        "The worlds of `worlds/fig*.yaml` (Figs. 7, 8, 9, 11, 14 of Belkhouche & Belkhouche 2007). "
        "Reference: the shortest grid path of the robot's disc (`pronav_bench/reference.py`).",
    ),
    (
        "paper-heading",
        "The paper's scenarios with goal headings",
        "Each paper world four times, its goal asked with a heading drawn uniformly from "
        "[-pi, pi) (seed 0); a run succeeds when the robot is within the goal tolerance *and* "
        "its heading within 0.25 rad of the goal's (`goal_yaw_tolerance`, Nav2's default), "
        "which the navigator is given. It arrives with the heading along a law (N, a) whose "
        "path (42) ends on that final LOS angle where that is no slower than the straight line "
        "and a turn, else it turns in place at the goal (docs/controller.md): 2 of these 20 "
        "runs arrive along such a law, 17 turn in place, 1 arrives within the tolerance as it "
        "is. Only `pronav`: the baselines know no heading.",
    ),
    (
        "random",
        "Random forests and clutter",
        "60 seeded worlds (seed 0): forests of circles and clutter of circles and boxes covering "
        "6, 12 and 18 % of a 10 m x 8 m field, 10 worlds each, the robot (v <= 1 m/s, |w| <= 2 "
        "rad/s, 360-beam laser, random start heading) crossing 14 m; every world is solvable "
        "(checked on the grid). Reference: the shortest grid path.",
    ),
    (
        "barn",
        "BARN: the 300 static worlds",
        "The BARN Challenge's task in this kinematic simulator (`worlds/barn/README.md`): start "
        "(-2.25, 3), goal (-2.25, 13), success within 1 m in 100 s, disc of radius 0.25 m, v <= 2 "
        "m/s, |w| <= 3 rad/s, 270 deg 1081-beam 10 m laser at 40 Hz. Reference and OT: the "
        "challenge's. Score of a run: success * OT / clip(AT, 2 OT, 8 OT) (best 0.5), and the "
        "pre-2026 clip at 4 OT (best 0.25). The challenge's own DWA runs in Gazebo with a real "
        "Jackal (`worlds/barn/dwa_reference_runs.txt`: success 0.85, collision 0.056, timeout "
        "0.094 over 50 worlds x 10 trials) are harsher than a kinematic disc: indicative only.",
    ),
    (
        "barn-heading",
        "BARN with goal headings",
        "The 300 BARN worlds, each goal asked with a heading drawn uniformly from [-pi, pi) "
        "(seed 0, `pronav bench --suite barn-heading --seed K`); success within 1 m *and* "
        "0.25 rad of the heading (`goal_yaw_tolerance`), reference, OT and score as BARN's. "
        "Beside plain BARN above (the same controller is `pronav-family` there: 97.7 %, "
        "7.65 s, score 0.4806): the same 293 worlds succeed, each run 0.76 s longer on "
        "average (the turn to the heading at the goal), score 0.4792. Of every tenth world, 2 "
        "of 30 arrive along a law chosen for the heading, 28 turn in place at the goal.",
    ),
    (
        "dynabarn",
        "DynaBARN: 60 worlds of moving cylinders",
        "The 60 DynaBARN worlds (Nair, Xiao et al. 2022; `worlds/dynabarn/README.md`): the robot "
        "enters a 20 m x 20 m arena at (11, 0) and crosses it to (-9, 0) (success within 1 m in "
        "100 s) among 5-24 cylinders of radius 0.5 m, each looping through its keyframes in "
        "straight lines at 0.5-0.95 m/s (easy, worlds 0-19), 1.0-1.45 m/s (medium, 20-39) or "
        "1.4-1.95 m/s (hard, 40-59); robot and laser as BARN's; the laser sees the cylinders "
        "where they are at each scan. A contact is a collision whoever moved into whom, as in the "
        "challenge; *at fault* means the robot was moving toward the cylinder at the contact. "
        "Score: BARN's with OT = 10 s, success * 10 / clip(AT, 20, 80) (best 0.5). Published for "
        "scale (Gazebo, Jackal): Nav2 DWB success 0.22 and MPPI 0.21 over the 60 worlds, "
        "0.02-0.03 on the hard third; a kinematic simulator is kinder, so indicative only.",
    ),
    (
        "barn-real",
        "BARN on a real robot",
        "The 300 BARN worlds on a base that answers late and a sensor that is not exact: "
        "commands take effect 0.1 s after they are sent (`command_latency`), v and w follow "
        "them through a first-order lag of 0.1 s (`response_time`) within a_max 2 m/s^2 and "
        "alpha_max 6 rad/s^2, the laser has Gaussian noise of 0.02 m (a Hokuyo UST-10LX is "
        "+-40 mm), the odometry twist noise of 0.02 m/s and 0.02 rad/s, its pose the integral "
        "(each world's noise seeded by its index). Reference, OT and score as BARN's. The "
        "navigator is told the base's delay, 0.2 s (its `command_latency` parameter: the "
        "latency plus the lag's time constant, what an owner measures from a command to the "
        "answer; `World.robot_limits`); the baselines have no such input.",
    ),
    (
        "fleet",
        "Fleets: robots among robots",
        "Seeded worlds (seed 0), five of each kind: 2, 4 and 8 robots evenly around a circle of "
        "radius 4 m (the ring turned and each robot jittered by the seed) swapping places with "
        "the robot opposite, and two streams of three robots entering a closed corridor of "
        "16 m x 4 m from either end, each bound for the far end. Every robot is driven by its "
        "own controller (disc of radius 0.25 m, v <= 1 m/s, |w| <= 2 rad/s, 360-beam 8 m laser "
        "at 20 Hz, success within 0.25 m in 60 s); a robot that arrives stops and stays, an "
        "obstacle for the others. Columns over every robot of every run: runs in which all "
        "reached their goals, robot success, collisions, collisions into another robot, "
        "timeouts and the mean minimum clearance of the robots that arrived. The 8-robot swaps "
        "are chaotic: a last-bit change of the tracker's numbers (6ed525c, 2026-12-22) turned "
        "two of seed 0's five from every robot arriving into one robot-robot contact each (a "
        "robot passing behind another that brakes in its path for a third); over seeds 0 to 3 "
        "(`pronav bench --suite fleet --seed K`) the default mode has every robot arrive in "
        "93.8 % of the worlds and 98.0 % of the robots, against 97.5 % and 99.3 % just "
        "before that change, whose seeds 1 and 2 show the same contacts (two robots squeezed "
        "head-on in the crowd at the centre); over seeds 4 to 7, 97.5 % and 99.2 %. A wider "
        "margin kept from moving obstacles where they will be (`family.moving_margin` 0.2 or "
        "0.25 m instead of 0.1 m) had every robot arrive on seeds 0 to 3, but fewer on seeds 4 "
        "to 7 (95.0 % of the worlds) and cost DynaBARN 5 to 8 points (robots hit while they "
        "wait): not taken.",
    ),
    ("robots", "The robot presets: fields and people", ROBOTS_TEXT),
)


CROWD_TEXT = (
    "Seeded halls of 14 m x 8 m (`pronav_bench/crowd.py`) that the robot (disc of radius "
    "0.25 m, v <= 1.2 m/s, |w| <= 2.5 rad/s, a_max 1.5 m/s^2, 270 deg 1081-beam 10 m laser) "
    "crosses from (1, 4) to (13, 4) (success within 0.3 m in 60 s), among people: discs of "
    "radius 0.2-0.35 m walking at 0.4-1.3 m/s through their waypoints and back, looping, who "
    "ignore the robot. Six kinds of scene, 20 worlds each: *crossing* (4-10 people across the "
    "robot's way), *counterflow* (a corridor of 2.4-3.2 m, most people coming toward the "
    "robot), *groups* (pairs and threes side by side, across or along, some parting half-way), "
    "*stop-go* (people who stop 0.5-4 s, start again and turn back before the end of their "
    "walk), *pillars* (3-6 pillars hiding people who cross behind them), *doorway* (a wall "
    "across the hall with a door of 1.2-1.8 m, people passing it both ways). The base as in "
    "barn-real but drawn per world: command latency and lag 0.05-0.1 s each, odometry twist "
    "noise 0.02, laser noise 0.01-0.03 m at 15 or 20 Hz; the navigator is told the delay. "
    "Collisions split as DynaBARN's, a robot closing on a person at no more than 0.01 m/s "
    "being at rest (`sim_node.engine.AT_REST_SPEED`). People walk into a robot that stands "
    "still: such contacts are not the robot's fault, and no world was removed for them."
)

CROWD_HALVES = (
    ("crowd-tune", "Crowds, the tuning half", CROWD_TEXT + " The tuning half: the seeds the "
     "navigator's crowd changes were tuned on."),
    ("crowd", "Crowds, the held-out half", CROWD_TEXT + " The held-out half: the same kinds "
     "from seeds that nothing was tuned on."),
)  # fmt: skip


def crowd_halves(folder: Path) -> list[str]:
    """The two crowd halves side by side per controller, with their difference."""
    documents = {name: _load(folder / f"{name}.json") for name, _, _ in CROWD_HALVES}
    tune, held = documents["crowd-tune"], documents["crowd"]
    if tune is None or held is None:
        return []
    tuned = {row["controller"]: row for row in tune["summary"]}
    lines = [
        "## Crowds: the two halves side by side",
        "",
        "Success and collisions at fault, tuning half against held-out half (a gap says the "
        "tuning fits the worlds, not the problem):",
        "",
        "| controller | success, tune | success, held out | difference | at fault, tune "
        "| at fault, held out | difference |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in held["summary"]:
        other = tuned.get(row["controller"])
        if other is None:
            continue
        cells = [row["controller"]]
        for key in ("success_rate", "collision_at_fault_rate"):
            a, b = other[key], row[key]
            cells += [f"{100 * a:.1f} %", f"{100 * b:.1f} %", f"{100 * (b - a):+.1f} points"]
        lines.append("| " + " | ".join(cells) + " |")
    return [*lines, ""]


def _summaries(document: Mapping[str, Any]) -> list[Summary]:
    return [Summary(**row) for row in document["summary"]]


def _suite_section(folder: Path, page_dir: Path, name: str, title: str, text: str) -> list[str]:
    path = folder / f"{name}.json"
    if not path.is_file():
        return [f"## {title}", "", f"Not run: `{path}` is missing.", ""]
    document = json.loads(path.read_text())
    chosen = (
        ""
        if tuple(document["controllers"]) == BENCH_CONTROLLERS
        else (" --controller " + " ".join(document["controllers"]))
    )
    lines = [
        f"## {title}",
        "",
        text,
        "",
        f"{document['worlds']} worlds, {document['workers']} workers. "
        f"Command: `pronav bench --suite {name}{chosen} --json {path} --out {folder}`.",
        "",
        markdown_table(_summaries(document), **TABLE_OPTIONS.get(name, {})).rstrip(),
        "",
    ]
    groups = document.get("groups")
    if groups:
        by_group = {group: [Summary(**row) for row in rows] for group, rows in groups.items()}
        lines += [
            "Per group:",
            "",
            group_table(by_group, **TABLE_OPTIONS.get(name, {})).rstrip(),
            "",
        ]
    for suffix, caption in (
        ("rates", "rates per controller"),
        ("groups", "rates per group"),
        ("paths", "paths"),
    ):
        image = folder / f"{name}_{suffix}.png"
        if image.is_file():
            link = os.path.relpath(image, page_dir)
            lines += [f"![{name}: {caption}]({link})", ""]
    return lines


def _load(path: Path) -> dict[str, Any] | None:
    return json.loads(path.read_text()) if path.is_file() else None


def _verdict(ok: bool) -> str:
    return "met" if ok else "**not met**"


def robots_bars(document: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """The presets' bars: success >= 95 % on the fields, no collision at fault among people."""
    rows = []
    for group, entries in document.get("groups", {}).items():
        row = entries[0]
        name, kind = group.rsplit(" ", 1)
        if kind == "fields":
            rows.append(
                (
                    f"{name}: success on the fields >= 95 %",
                    f"{100 * row['success_rate']:.1f} %",
                    _verdict(row["success_rate"] >= 0.95),
                )
            )
        else:
            at_fault = row.get("collision_at_fault_rate") or 0.0
            rows.append(
                (
                    f"{name}: no collision at fault among people",
                    f"{100 * at_fault:.1f} % at fault ({100 * row['success_rate']:.1f} % success)",
                    _verdict(at_fault == 0.0),
                )
            )
    return rows


def bars(folder: Path) -> list[str]:
    """The issue's bars, each with the measured figure and whether it is met."""
    rows: list[tuple[str, str, str]] = []
    barn = _load(folder / "barn.json")
    if barn is not None:
        by_name = {row["controller"]: row for row in barn["summary"]}
        pronav = by_name.get(f"pronav-{NavigatorConfig().avoidance_mode}") or by_name.get("pronav")
        dwa = by_name.get("dwa")
        if pronav is not None:
            rows.append(
                (
                    "BARN success >= 90 %",
                    f"{100 * pronav['success_rate']:.1f} %",
                    _verdict(pronav["success_rate"] >= 0.9),
                )
            )
            rows.append(
                (
                    "BARN collisions <= 2 %",
                    f"{100 * pronav['collision_rate']:.1f} %",
                    _verdict(pronav["collision_rate"] <= 0.02),
                )
            )
            if dwa is not None:
                rows.append(
                    (
                        "BARN success above DWA's",
                        f"{100 * pronav['success_rate']:.1f} % vs "
                        f"{100 * dwa['success_rate']:.1f} %",
                        _verdict(pronav["success_rate"] > dwa["success_rate"]),
                    )
                )
                rows.append(
                    (
                        "BARN score above DWA's (2 OT)",
                        f"{pronav['score']:.4f} vs {dwa['score']:.4f}",
                        _verdict(pronav["score"] > dwa["score"]),
                    )
                )
    robots = _load(folder / "robots.json")
    if robots is not None:
        rows += robots_bars(robots)
    figures = _load(folder / "perf.json")
    if figures is not None:
        rows += perf_bars.performance_bars(figures)
        if "barn_suite" in figures:
            wall = figures["barn_suite"]["wall_time_s"]
            rows.append(
                (
                    "BARN suite (default controller, default workers) < 5 min",
                    f"{wall / 60.0:.1f} min",
                    _verdict(wall < 300.0),
                )
            )
        if "engine_moving_step" in figures:
            moving = figures["engine_moving_step"]
            rows.append(
                (
                    "engine step, 25 moving circles + 1081-beam scan: median <= 0.3 ms",
                    f"{moving['median_ms']:.3f} ms ({moving['ratio_to_static']:.2f} x the "
                    "300 still circles in the same run)",
                    _verdict(moving["median_ms"] <= 0.3),
                )
            )
        if "dynabarn_suite" in figures:
            suite = figures["dynabarn_suite"]
            wall = suite["wall_time_s"]
            rows.append(
                (
                    "DynaBARN suite (default controller, 2 cores) < 3 min",
                    f"{wall / 60.0:.1f} min ({suite['workers']} workers)",
                    _verdict(wall < 180.0),
                )
            )
    if not rows:
        return []
    lines = ["## The bars of the benchmark issue", "", "| bar | measured | |", "|---|---|---|"]
    lines += [f"| {bar} | {value} | {verdict} |" for bar, value, verdict in rows]
    return [*lines, ""]


def bench_duration(folder: Path) -> str:
    """How long the suites of the JSON files in `folder` ran: their runs' wall time over the
    workers that shared them (the performance figures come on top)."""
    minutes, workers = 0.0, set()
    for name, _, _ in SUITES:
        document = _load(folder / f"{name}.json")
        if document is None:
            continue
        share = max(int(document.get("workers", 1)), 1)
        workers.add(share)
        minutes += sum(float(run.get("wall_time", 0.0)) for run in document["runs"]) / share / 60
    shared = " or ".join(str(count) for count in sorted(workers)) or "?"
    return f"the committed suites' runs took {minutes:.0f} min on {shared} workers, then --perf"


def page(folder: Path, page_dir: Path) -> str:
    """The markdown of docs/benchmarks.md (in `page_dir`) from the JSON files in `folder`."""
    default_mode = NavigatorConfig().avoidance_mode
    lines = [
        "# Benchmarks",
        "",
        f"Regenerated by `make bench` ({bench_duration(folder)}): it runs the suites "
        "and the performance figures below and rewrites this page "
        "(`python -m pronav_bench.docs docs/bench docs/benchmarks.md`).",
        "",
        "Every controller runs through the same engine, laser and limits "
        "(`sim_node.episode.run_episode`, ROS-free, control at 20 Hz), built for the world's "
        "limits by the registry `pronav_core/controllers.py`: "
        f"`pronav` is the navigator in its default mode (`{DEFAULT_CONTROLLER}` = "
        f"avoidance_mode `{default_mode}`), `pronav-paper` and `pronav-family` name the modes; "
        "`pure-pursuit` is the law with N = 1 that turns in place first and stops before an "
        "obstacle; `potential-field` an artificial potential field on the scan points; `dwa` the "
        "dynamic window approach (Fox, Burgard, Thrun 1997), its weights chosen by a sweep on a "
        "random suite of another seed (`python -m pronav_bench.tuning --controller dwa`, "
        "see the end of this page), never on BARN.",
        "",
        "Columns: rates over all runs; time, path length over the reference, minimum clearance "
        "(disc edge to the nearest obstacle) and mean |w| (smoothness) over the successful runs; "
        "timeout includes runs that stopped for good (pure pursuit before an obstacle, a field "
        "in a local minimum, a FAILED navigator).",
        "",
    ]
    lines += bars(folder)
    for name, title, text in SUITES:
        lines += _suite_section(folder, page_dir, name, title, text)
    for name, title, text in CROWD_HALVES:
        lines += _suite_section(folder, page_dir, name, title, text)
    lines += crowd_halves(folder)
    perf_path = folder / "perf.json"
    lines += ["## Performance", ""]
    if perf_path.is_file():
        lines += [
            f"Command: `pronav bench --perf --json {perf_path}`.",
            "",
            PERF_METHODS,
            "",
            perf.markdown(json.loads(perf_path.read_text()), with_bars=False),
            "",
        ]
    else:
        lines += [f"Not run: `{perf_path}` is missing.", ""]
    for controller in ("dwa", "potential-field"):
        sweep = folder / f"tuning_{controller}.json"
        if not sweep.is_file():
            continue
        document = json.loads(sweep.read_text())
        lines += [
            f"## Tuning of `{controller}` (random suite, seed {document['seed']})",
            "",
            f"Command: `python -m pronav_bench.tuning --controller {controller} "
            f"--json {sweep}`; best first, the registry uses the first row.",
            "",
            markdown_table(_summaries({"summary": document["ranked"]})).rstrip(),
            "",
        ]
    lines += DASK_SECTION
    return "\n".join(lines)


PERF_METHODS = (
    "How (`pronav_bench/perf.py`): the navigator step is its work per control step, the "
    "plan of the step's new scan plus the step, in closed loop through a clutter of 300 "
    "circles; each of its three runs takes every case in turn, then the engine step, and a "
    "ratio of the bars (to the engine step, among moving circles to the still clutter) is the "
    "median of the three runs' ratios: this host's speed moved by a third from one part of a "
    "run to the next (the engine step took 0.35 ms in one run's engine part and 0.21 ms in "
    "another's). The latency probe (`pronav_bench/latency.py`) publishes one odometry message "
    "to the `controller` process and one to a bare rclpy relay (spun by the same loop, "
    "`pronav_ros.node_runner`), interleaved, each answered before the next, at 100 Hz, in "
    "three runs of 1000 answers each with processes of their own, a ratio being the median of "
    "the runs' ratios (their controller / relay ratios of medians moved from 1.10 to 1.22 "
    "between runs of the same code on 2026-12-24); the "
    "laser is on its own clock: 1081-beam scans at about 40 Hz (40.5 Hz, so the phase drifts), "
    "stamped with their own times and published when due, as a laser driver or Gazebo does; "
    "the controller works each scan out as it arrives, placed forward from the latest odometry "
    "along its arc; it reads each odometry from its CDR bytes (a raw subscription, "
    "`pronav_ros.cdr.read_odometry`, 0.003 ms) where the relay has rclpy build the message "
    "(0.04 to 0.08 ms), which a bare relay made the same way would save too, and each scan "
    "likewise (`read_scan`). Both processes run on "
    "the executor named (`PRONAV_EXECUTOR`: `events` is "
    "rclpy's EventsExecutor, the default; `single` the SingleThreadedExecutor, whose wait "
    "set visits every waitable of the node at each wake: the nodes' publishers are made "
    "without rclpy's default event callbacks, two waitables each, 14 of the controller's 22 "
    "(`node_runner.PUBLISHER_EVENTS`; on 2026-12-24 the single executor's controller answer "
    "went from 0.508 to 0.433 ms and its lockstep loop from 50 to 75 x real time). The lockstep "
    "loop (`pronav_bench/loops.py`) is the `simulator` and `controller` processes in "
    "lockstep on the forest world, five runs per executor, the probe looking at /clock every "
    "50 ms only and listening to no controller's diagnostics (a listener, such as the "
    "recorder, makes a controller publish them at every step: 0.25 to 0.55 ms more per "
    "odometry answer, of which packing and sending the DiagnosticArray, `pronav_ros.cdr`, is "
    "0.06 ms); the CPU columns are each process's user + system time over the sim time. "
    "The fleet is one simulator with the ten robots of `worlds/fleet10.yaml` and ten "
    "controller processes (`-r __ns:=/rK`, sim time, control_frequency 0): in lockstep until "
    "every robot ended (goals sent once every controller had odometry), three runs from the "
    "start, their median; then every robot sent "
    "back toward its start and the simulator killed (SIGKILL), each robot driving then to go "
    "STALE; then a new simulator at real time for 20 s, each odometry's answer while the robot "
    "drives being the robot's first cmd_vel sent after it, both timed by their DDS source "
    "timestamps (the probe's own delays and the order in which it takes the two topics do not "
    "count: pairing them as the probe took them had put 2 % of the answers at one step "
    "period, about 50 ms, where the sent times show 1 to 20 ms). CPU per robot: the "
    "controllers' CPU over "
    "the sim time and the robots (a controller's cost), the simulator's likewise; a machine "
    "runs N robots at real time on about N x (controller + simulator) ms of CPU per second. "
    "Figures taken on a machine shared with other work vary from run to run; the ratios in "
    "one run (controller / relay) move least. The floor (part profile) is a family step with "
    "90 beams and no obstacle in sight beside the 1081-beam clutter's, in turn: what a step "
    "costs whatever the laser sees, the per-call cost of many small operations (a few dozen "
    "candidate paths of 16 points, a few tracks) that compiled loops remove and more "
    "vectorization cannot. Compiled (numba, `pronav_core/compiled.py`, cached on disk), in "
    "four sets. First the safety layer's stop check, which every odometry's answer runs, the "
    "timed stage among moving obstacles and the scan's clusters and their circles, which give "
    "numpy's commands bit for bit. Then the candidates (the paths (42), the free rays, and "
    "every path's clearance, turning and margins in one pass), the navigation function's "
    "Dijkstra and the tracker's Kalman filter (prediction, gate distances, update, speed "
    "test); those differ from numpy in the last bits (numba's sin, arcsin and powers; the "
    "clearance is float64 where it was float32, up to 2 mm off), so the reference bags were "
    "made again; 258 of the 300 BARN runs of the default mode stayed the same to the last "
    "digit. The third set (2026-12-22) gives the second's commands to the last bit in the "
    "clutter and among the moving circles, and the reference bags replay unchanged: each pass "
    "over the scan (to the tracker's segments and their circle fits, to the obstacles' "
    "clusters) is one loop; the tracker's stages (measurements, prediction and gate, hits and "
    "misses, survival, report) are loops over its tracks, and an assignment in which no two "
    "gated pairs share a track or a measurement is those pairs, without scipy; the navigation "
    "function forgets only the cells it remembers and finds its blocked cells within reach of "
    "the returns (what scipy's distance transform gave over the whole grid); the clearance "
    "and the timed clearance try each point's last nearest circle or obstacle first and skip "
    "those they can tell are farther; and the odometry's answer moves the returns in one "
    "pass and runs the safety layer and the law on floats. The fourth set (2026-12-24) gives "
    "the third's commands to the last bit again (in the clutter, among the moving circles, in "
    "every pronav run of the BARN, DynaBARN, BARN-real, paper, random and fleet suites) and "
    "the reference bags replay unchanged: the candidates' start, paths and turns are one "
    "pass, their costs another; among moving obstacles each path is measured only against "
    "the obstacles that can come within its widest margin somewhere along it (a box and a "
    "span of time tell), and only up to there, its closest approach worked out only when an "
    "escape needs it, and how long standing still stays free is one pass; the tracker marks "
    "the moving tracks' segments and finds the gated pairs in loops; a path already not free, "
    "or a point ahead where the laser sees the whole half-plane ahead, needs no bearing. "
    "Before the fourth set (the step of 12545cc, 0.736 ms on a day this host's engine step "
    "took 0.218 ms, against 0.074 ms on 2026-12-24; still clutter / 25 moving) the tracker "
    "took 21 % / 18 %, scan to obstacles "
    "6 % / 3 %, the navigation function 13 % / 8 %, the candidates 33 % / 21 %, the timed "
    "stage 0 % / 20 %, the safety layer 3 % / 6 %, the rest 23 % / 25 %. "
    "Before the third set (the step of "
    "e96efe2, 1.352 ms, its floor 0.775 ms, still clutter / 25 moving) the tracker took 28 % / "
    "26 % of a step, scan to obstacles 9 % / 6 %, the navigation function 14 % / 9 %, the "
    "candidates 26 % / 17 %, the timed stage 0 % / 18 %, the safety layer 3 % / 5 %, the rest "
    "19 % / 19 %; before the second, the tracker 25 % / 24 %, the navigation function "
    "15 % / 11 %, the candidates 33 % / 22 %; before the first, the safety layer 10 % / 8 %, "
    "the timed stage 0 % / 27 %, scan to obstacles 11 % / 6 %. "
    "The first start (part startup, `pronav_bench/startup.py`): a fresh `colcon build` of "
    "the package into a temporary workspace, then its `controller` started twice as `ros2 run` "
    "starts it, each between two starts of a bare rclpy node (a subscription and a publisher "
    "that answers odometry); a probe plays a robot at rest and sends a goal once the process "
    "subscribes; the time is from the exec to the first cmd_vel that is not zero, the ratio to "
    "the bare node's mean in the same run, and the CPU column the process's user + system "
    "time by then, the figure a loaded machine moves least (docs/controller.md, First start)."
)


DASK_SECTION = [
    "## Sweeps on a Dask cluster",
    "",
    "A sweep that outgrows one machine (suites x controllers, a tuning grid) runs on a Dask "
    "cluster (`dask.distributed`) with `--dask ADDRESS` instead of the local processes "
    "(`--workers K`, the default): the same runs with the same seeds, the records in the same "
    "order, the same JSON but `wall_time` (`pronav_bench/cluster.py`; "
    "`test/unit/test_bench_dask.py` checks it with a scheduler and worker processes, one of "
    "them killed mid-sweep).",
    "",
    "On every machine, client and workers, install this checkout: its pinned requirements "
    "(`dask` and `distributed` among them) and the package, in a virtual environment:",
    "",
    "    # [not run: sets up another machine; make venv builds this checkout's]",
    "    python3 -m venv .venv",
    "    .venv/bin/pip install -r requirements.txt",
    "    .venv/bin/pip install --no-deps -e . -e pronav_bench    # or: make venv",
    "",
    "On one machine start the scheduler (it listens on port 8786; `--no-dashboard` since the "
    "dashboard needs `bokeh`, which is not pinned), then on every machine that works one "
    "single-threaded worker process per core (a run is one Python thread):",
    "",
    "    .venv/bin/dask scheduler --port 8786 --no-dashboard          # [runs until Ctrl-C]",
    "    .venv/bin/dask worker tcp://HOST:8786 --nworkers $(nproc) --nthreads 1",
    "",
    "and send the sweep from the client (`--dask local` starts a LocalCluster of `--workers` "
    "processes on this machine instead):",
    "",
    "    .venv/bin/pronav bench --suite barn --dask tcp://HOST:8786 --json barn.json --out out/",
    "    .venv/bin/python -m pronav_bench.tuning --controller dwa --dask tcp://HOST:8786",
    "",
    "What each task carries: the case as the client built it (its World: robots, obstacles, "
    "the moving obstacles' tracks, laser, limits, dynamics; its reference; the seed of its "
    "noise), the controller's name and factory (a tuning candidate's configuration with it), "
    "and a fingerprint of the client's code (the sources of `pronav_core`, `sim_node` and the "
    "runner, the versions of Python, numpy and scipy). The client reads the world files of "
    "`worlds/` and the BARN and DynaBARN data; a worker reads none of them, and calls the same "
    "`run_case` as the local pool. A worker whose fingerprint differs stops the sweep before "
    "it starts, naming the worker (one that joins later refuses its runs, `WorkerCodeError`, "
    "and they are retried elsewhere). The records (outcome, measures, every "
    "robot's record, thinned paths) come back to the client, which shows the progress bar as "
    "they come and writes the tables, JSON and plots; the JSON's `workers` is the cluster's "
    "worker threads when the sweep started.",
    "",
    "Faults: the runs of a worker that dies are given to the other workers by the scheduler (up "
    "to `distributed.scheduler.allowed-failures`, 3 by default; past that the sweep stops with "
    "`KilledWorker`), and `dask worker`'s nanny restarts a dead worker process; a task that "
    "raises is retried twice (a controller that raises is a failed record, not a raise). The "
    "client waits 30 s for the scheduler and 60 s for a first worker. Scheduler and workers "
    "talk plain TCP without authentication: keep them on a trusted network, or set up Dask's "
    "TLS. Workers on another kind of CPU may pick other SIMD kernels of numpy's sin, cos or exp "
    "and differ from a local run in the last bits: the fingerprint does not cover the CPU.",
    "",
]


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 2:
        print("usage: python -m pronav_bench.docs BENCH_DIR OUTPUT.md", file=sys.stderr)
        return 2
    folder, output = Path(args[0]), Path(args[1])
    output.write_text(page(folder, output.parent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
