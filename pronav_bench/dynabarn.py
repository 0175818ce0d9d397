"""The 60 DynaBARN worlds (Nair, Xiao et al. 2022) of moving cylinders as simulator Worlds.

The data lives in `worlds/dynabarn/` (see its README for source, licence and conversion). The
task: start (11, 0, 3.14), goal (-9, 0), success within 1.0 m in 100 s, OT = 10 s. There are three
walls (polygons); every obstacle is a circle of radius 0.5 m looping through its keyframes in
straight lines. Robot and laser are BARN's (pronav_bench.barn). Score: BARN's with OT = 10 s.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

import numpy as np

from pronav_bench import barn
from pronav_core.types import FloatArray, Goal, Pose2D
from sim_node.motion import Track
from sim_node.world import Limits, MovingCircle, RobotSpec, World

WORLD_COUNT = 60
LEVELS = ("easy", "medium", "hard")


class DynaBarnDataError(ValueError):
    """The DynaBARN data file is missing, or a world index is out of range."""


def data_dir() -> Path:
    """The folder holding dynabarn.json: `worlds/dynabarn` of the source tree (not installed)."""
    folder = Path(__file__).resolve().parents[1] / "worlds" / "dynabarn"
    if (folder / "dynabarn.json").is_file():
        return folder
    raise DynaBarnDataError(f"DynaBARN data not found; looked in {folder}")


@functools.cache
def _data() -> dict[str, Any]:
    data: dict[str, Any] = json.loads((data_dir() / "dynabarn.json").read_text())
    if len(data["worlds"]) != WORLD_COUNT:
        raise DynaBarnDataError(f"dynabarn.json: expected 60 worlds, got {len(data['worlds'])}")
    return data


def _entry(index: int) -> dict[str, Any]:
    if not 0 <= index < WORLD_COUNT:
        raise DynaBarnDataError(f"DynaBARN world index {index} must be in 0..{WORLD_COUNT - 1}")
    entry: dict[str, Any] = _data()["worlds"][index]
    return entry


def level(index: int) -> str:
    """The level of world `index`: easy (0-19), medium (20-39) or hard (40-59)."""
    return str(_entry(index)["level"])


def optimal_time() -> float:
    """OT of the task (s): the optimal path of 20 m at 2 m/s."""
    return float(_data()["task"]["optimal_time"])


def walls() -> list[FloatArray]:
    """The three walls as rectangles (4, 2)."""
    rectangles = []
    for wall in _data()["walls"]:
        (cx, cy), (sx, sy) = wall["centre"], wall["size"]
        half = np.array([sx, sy]) / 2.0
        corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]) * half
        rectangles.append(corners + np.array([cx, cy]))
    return rectangles


def dynabarn_world(index: int) -> World:
    """DynaBARN world `index` (0..59) as a simulator World, with the task and BARN's robot."""
    entry = _entry(index)
    task = _data()["task"]
    start, goal = task["start"], task["goal"]
    moving = tuple(
        MovingCircle(
            float(obstacle["radius"]),
            Track(
                np.array([frame[0] for frame in obstacle["keyframes"]]),
                np.array([frame[1:] for frame in obstacle["keyframes"]]),
                "loop",
            ),
        )
        for obstacle in entry["obstacles"]
    )
    return World(
        robots=(
            RobotSpec(
                name="robot",
                pose=Pose2D(*map(float, start)),
                radius=barn.ROBOT_RADIUS,
                goal=Goal(*map(float, goal)),
            ),
        ),
        laser=barn.LASER,
        limits=Limits(
            v_max=barn.V_MAX, w_max=barn.W_MAX, a_max=barn.A_MAX, alpha_max=barn.ALPHA_MAX
        ),
        timeout=float(task["timeout"]),
        goal_tolerance=float(task["goal_tolerance"]),
        polygons=tuple(walls()),
        moving_circles=moving,
        source=f"dynabarn/world_{index}",
    )
