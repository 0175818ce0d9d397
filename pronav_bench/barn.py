"""The 300 static BARN worlds (Perille et al. 2020) as simulator Worlds, with reference and score.

The data lives in `worlds/barn/` (see its README for source, licence and conversion). The task
follows the BARN Challenge: start (-2.25, 3.0, pi/2), goal (-2.25, 13.0), success within 1.0 m
in 100 s. The robot is a disc of radius 0.25 m with v <= 2 m/s and |w| <= 3 rad/s, its laser
270 deg, 1081 beams, 10 m at 40 Hz. Every cylinder is a circle of radius 0.075 m.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.types import FloatArray, Goal, Pose2D
from sim_node.world import LaserSpec, Limits, RobotSpec, World

WORLD_COUNT = 300
START = Pose2D(-2.25, 3.0, math.pi / 2.0)
GOAL = Goal(-2.25, 13.0)
CYLINDER_RADIUS = 0.075
ROBOT_RADIUS = 0.25
SUCCESS_RADIUS = 1.0
TIMEOUT = 100.0
V_MAX = 2.0
W_MAX = 3.0
# Acceleration limits of the challenge's own planner configuration
# (jackal_helper/configs/params/base_local_planner_params.yaml: acc_lim_x, acc_lim_theta).
A_MAX = 10.0
ALPHA_MAX = 20.0
LASER = LaserSpec(
    beams=1081, fov=math.radians(270.0), range_min=0.1, range_max=10.0, rate=40.0, noise_std=0.0
)
GRID_CELL = 0.15
GRID_ORIGIN = (-4.425, 5.175)  # centre of grid[i, 0, 0]
# run.py of the challenge maps path cells with this origin when it computes the reference length
CHALLENGE_PATH_ORIGIN = (-4.575, 5.075)
SCORE_UPPER_CLIP = 8.0
SCORE_LOWER_CLIP = 2.0  # the challenge since 2026
SCORE_LOWER_CLIP_PRE_2026 = 4.0


class BarnDataError(ValueError):
    """The BARN data files are missing, or a world index is out of range."""


@dataclass(frozen=True)
class BarnReference:
    """The reference of one BARN world: A* path (on the grid's centring), its length and OT."""

    index: int
    path_length: float  # metres, start + path + goal, as the challenge's run.py computes it
    optimal_time: float  # OT = path_length / 2 m/s
    path: FloatArray  # (k, 2) reference path in metres, start and goal included


def data_dir() -> Path:
    """The folder holding the BARN files: `worlds/barn` of the source tree (not installed)."""
    folder = Path(__file__).resolve().parents[1] / "worlds" / "barn"
    if (folder / "cylinders.npz").is_file():
        return folder
    raise BarnDataError(f"BARN data not found; looked in {folder}")


@functools.cache
def _cylinders() -> dict[str, FloatArray]:
    with np.load(data_dir() / "cylinders.npz") as data:
        return {key: np.asarray(data[key], dtype=np.float64) for key in data.files}


@functools.cache
def grids() -> np.ndarray:
    """Occupancy uint8 [300, 30, 30]; `grid[i, r, c]` is centred at GRID_ORIGIN + 0.15 (r, c)."""
    with np.load(data_dir() / "grids.npz") as data:
        return np.asarray(data["grid"], dtype=np.uint8)


@functools.cache
def _reference_cells() -> dict[str, np.ndarray]:
    with np.load(data_dir() / "reference_paths.npz") as data:
        return {key: np.asarray(data[key], dtype=np.int64) for key in data.files}


@functools.cache
def _optimal_table() -> FloatArray:
    table = np.loadtxt(data_dir() / "optimal_path_length.txt", comments="#", ndmin=2)
    if table.shape != (WORLD_COUNT, 3) or not np.array_equal(table[:, 0], np.arange(WORLD_COUNT)):
        raise BarnDataError(f"optimal_path_length.txt: expected 300 rows, got shape {table.shape}")
    return np.asarray(table, dtype=np.float64)


def _check_index(index: int) -> None:
    if not 0 <= index < WORLD_COUNT:
        raise BarnDataError(f"BARN world index {index} must be in 0..{WORLD_COUNT - 1}")


def cylinders(index: int) -> FloatArray:
    """Centres (n, 2) in metres of every cylinder of world `index`, walls included."""
    _check_index(index)
    return _cylinders()[f"world_{index}"]


def cells_to_xy(cells: ArrayLike, origin: tuple[float, float] = GRID_ORIGIN) -> FloatArray:
    """Grid (row, col) cells to metres: x = origin_x + 0.15 row, y = origin_y + 0.15 col."""
    rc = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    return np.column_stack((origin[0] + GRID_CELL * rc[:, 0], origin[1] + GRID_CELL * rc[:, 1]))


def reference(index: int) -> BarnReference:
    """Reference path, length and optimal time (OT) of world `index`."""
    _check_index(index)
    cells = _reference_cells()[f"world_{index}"]
    path = np.vstack(([START.x, START.y], cells_to_xy(cells), [GOAL.x, GOAL.y]))
    row = _optimal_table()[index]
    return BarnReference(index, float(row[1]), float(row[2]), path)


def barn_world(index: int) -> World:
    """BARN world `index` (0..299) as a simulator World, with the challenge's task and robot."""
    centres = cylinders(index)
    circles = np.column_stack((centres, np.full(len(centres), CYLINDER_RADIUS)))
    return World(
        robots=(RobotSpec(name="robot", pose=START, radius=ROBOT_RADIUS, goal=GOAL),),
        laser=LASER,
        limits=Limits(v_max=V_MAX, w_max=W_MAX, a_max=A_MAX, alpha_max=ALPHA_MAX),
        timeout=TIMEOUT,
        goal_tolerance=SUCCESS_RADIUS,
        circles=circles,
        source=f"barn/world_{index}",
    )


def score(
    success: ArrayLike,
    time: ArrayLike,
    optimal_time: ArrayLike,
    lower_clip: float = SCORE_LOWER_CLIP,
) -> FloatArray:
    """BARN score per run: success * OT / clip(AT, lower_clip OT, 8 OT), vectorized.

    lower_clip = 2 is the challenge's current score (best 0.5), 4 the one before 2026 (best 0.25).
    """
    ot = np.asarray(optimal_time, dtype=np.float64)
    at = np.clip(np.asarray(time, dtype=np.float64), lower_clip * ot, SCORE_UPPER_CLIP * ot)
    ok = np.asarray(success, dtype=bool)
    return np.where(ok, ot / at, 0.0)
