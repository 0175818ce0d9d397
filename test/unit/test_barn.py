"""The BARN worlds: task as the README of worlds/barn states it, data consistent, score clips."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pronav_bench import barn


def test_barn_world_has_the_challenge_task_robot_and_laser() -> None:
    world = barn.barn_world(0)
    robot = world.robot()
    assert (robot.pose.x, robot.pose.y, robot.pose.yaw) == (-2.25, 3.0, pytest.approx(math.pi / 2))
    assert robot.goal is not None and (robot.goal.x, robot.goal.y) == (-2.25, 13.0)
    assert robot.radius == 0.25
    assert world.goal_tolerance == 1.0 and world.timeout == 100.0
    assert (world.limits.v_max, world.limits.w_max) == (2.0, 3.0)
    assert world.laser.beams == 1081 and world.laser.range_max == 10.0 and world.laser.rate == 40.0
    assert world.laser.fov == pytest.approx(math.radians(270.0))
    assert world.laser.angle_increment == pytest.approx(math.radians(0.25))


@pytest.mark.parametrize("index", [0, 1, 150, 299])
def test_cylinders_are_circles_of_0075_and_match_the_occupancy_grid(index: int) -> None:
    world = barn.barn_world(index)
    assert world.circles.shape[0] > 0
    assert np.all(world.circles[:, 2] == barn.CYLINDER_RADIUS)
    centres = world.circles[:, :2]
    x0, y0 = barn.GRID_ORIGIN
    in_field = (
        (centres[:, 0] >= x0 - 1e-6)
        & (centres[:, 0] <= x0 + 29 * 0.15 + 1e-6)
        & (centres[:, 1] >= y0 - 1e-6)
        & (centres[:, 1] <= y0 + 29 * 0.15 + 1e-6)
    )
    rows = np.rint((centres[in_field, 0] - x0) / barn.GRID_CELL).astype(int)
    cols = np.rint((centres[in_field, 1] - y0) / barn.GRID_CELL).astype(int)
    grid = barn.grids()[index]
    assert np.all(grid[rows, cols] == 1)  # every cylinder of the field sits in an occupied cell
    filled = np.zeros_like(grid)
    filled[rows, cols] = 1
    assert np.sum(grid) >= np.sum(filled)  # the grid only adds filled pockets
    # The back wall and the side walls close the start area.
    assert np.any(np.isclose(centres[:, 1], 0.075))
    assert np.any(np.isclose(centres[:, 0], -4.425)) and np.any(np.isclose(centres[:, 0], -0.075))


@pytest.mark.parametrize("index", [0, 77, 299])
def test_reference_lengths_are_the_challenges_and_the_path_is_in_free_cells(index: int) -> None:
    ref = barn.reference(index)
    cells = np.load(barn.data_dir() / "reference_paths.npz")[f"world_{index}"]
    assert np.all(barn.grids()[index][cells[:, 0], cells[:, 1]] == 0)
    points = np.vstack(
        (
            [barn.START.x, barn.START.y],
            barn.cells_to_xy(cells, barn.CHALLENGE_PATH_ORIGIN),
            [barn.GOAL.x, barn.GOAL.y],
        )
    )
    length = float(np.sum(np.hypot(*np.diff(points, axis=0).T)))
    assert length == pytest.approx(ref.path_length, abs=1e-3)
    assert ref.optimal_time == pytest.approx(ref.path_length / 2.0, abs=1e-3)
    assert ref.path[0] == pytest.approx([-2.25, 3.0])
    assert ref.path[-1] == pytest.approx([-2.25, 13.0])


def test_score_uses_both_lower_clips_and_the_upper_clip() -> None:
    ot = 5.0
    assert barn.score(True, 1.0, ot)[()] == pytest.approx(0.5)  # clipped at 2 OT
    assert barn.score(True, 1.0, ot, barn.SCORE_LOWER_CLIP_PRE_2026)[()] == pytest.approx(0.25)
    assert barn.score(True, 15.0, ot)[()] == pytest.approx(ot / 15.0)
    assert barn.score(True, 1000.0, ot)[()] == pytest.approx(1.0 / 8.0)
    assert barn.score(False, 12.0, ot)[()] == 0.0
    scores = barn.score([True, False], [12.0, np.nan], [ot, ot])
    assert scores.tolist() == pytest.approx([ot / 12.0, 0.0])


def test_index_out_of_range_is_refused_with_the_index() -> None:
    with pytest.raises(barn.BarnDataError, match="300"):
        barn.barn_world(300)
