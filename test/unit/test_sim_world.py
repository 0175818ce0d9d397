"""World files: defaults, validation errors that name file, key and value, and shipped worlds."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pronav_core.types import Goal, Pose2D
from sim_node.world import LaserSpec, Limits, WorldFileError, load_world, world_from_dict

WORLDS = sorted((Path(__file__).resolve().parents[2] / "worlds").glob("*.yaml"))


def test_an_empty_world_takes_the_documented_defaults():
    world = world_from_dict({}, "empty.yaml")
    [robot] = world.robots
    assert (robot.name, robot.pose, robot.radius, robot.goal) == (
        "robot",
        Pose2D(0.0, 0.0, 0.0),
        0.25,
        None,
    )
    assert world.laser == LaserSpec(360, 2 * math.pi, 0.05, 10.0, 20.0, 0.0)
    assert world.limits == Limits(1.0, 2.0, 2.0, 4.0)
    assert (world.timeout, world.goal_tolerance) == (100.0, 0.25)
    assert world.circles.shape == (0, 3) and len(world.polygons) == 0


def test_the_issue_example_reads_as_written(tmp_path):
    path = tmp_path / "example.yaml"
    path.write_text(
        "robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}\n"
        "goal: {x: 10.0, y: 0.0}\n"
        "laser: {beams: 360, fov: 6.2832, range_min: 0.05, range_max: 10.0, rate: 20.0,"
        " noise_std: 0.0}\n"
        "limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}\n"
        "timeout: 100.0\ngoal_tolerance: 0.25\n"
        "obstacles:\n"
        "  - {type: circle, x: 5.0, y: 3.0, radius: 1.0}\n"
        "  - {type: polygon, points: [[4, -2], [7, -2], [7, -1], [4, -1]]}\n"
    )
    world = load_world(path)
    assert world.robots[0].goal == Goal(10.0, 0.0)
    np.testing.assert_array_equal(world.circles, [[5.0, 3.0, 1.0]])
    np.testing.assert_array_equal(world.polygons[0], [[4, -2], [7, -2], [7, -1], [4, -1]])
    assert world.source == str(path)


def test_several_robots_each_with_a_goal():
    world = world_from_dict(
        {
            "robots": [
                {"name": "r1", "x": 0.0, "goal": {"x": 5.0, "y": 5.0}},
                {"x": 2.0, "yaw": 1.0},
            ]
        }
    )
    assert [r.name for r in world.robots] == ["r1", "r2"]
    assert world.robot("r1").goal == Goal(5.0, 5.0) and world.robot("r2").goal is None
    assert world.robot().name == "r1"


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"lazer": {}}, "bad.yaml: lazer is not a known key"),
        ({"laser": {"beams": 10, "rang_max": 3}}, "bad.yaml: laser.rang_max is not a known key"),
        ({"laser": {"beams": 36.5}}, "bad.yaml: laser.beams = 36.5 must be an integer"),
        ({"laser": {"range_max": "far"}}, "bad.yaml: laser.range_max = 'far' must be a number"),
        (
            {"laser": {"range_min": 3.0, "range_max": 2.0}},
            "bad.yaml: laser.range_max = 2.0 must be > range_min = 3.0",
        ),
        ({"limits": {"v_max": True}}, "bad.yaml: limits.v_max = True must be a number"),
        ({"limits": {"w_max": 0}}, "bad.yaml: limits.w_max = 0.0 must be > 0"),
        ({"timeout": -1}, "bad.yaml: timeout = -1.0 must be > 0"),
        ({"robot": {"radius": -0.2}}, "bad.yaml: robot.radius = -0.2 must be > 0"),
        ({"robot": {"x": float("nan")}}, "bad.yaml: robot.x = nan must be finite"),
        ({"robot": [1, 2]}, "bad.yaml: robot = [1, 2] must be a mapping"),
        ({"goal": {"x": 1.0}}, "bad.yaml: goal misses the key 'y'"),
        (
            {"obstacles": [{"type": "circle", "x": 5, "y": 0, "radius": -1.0}]},
            "bad.yaml: obstacles[0].radius = -1.0 must be > 0",
        ),
        (
            {"obstacles": [{"type": "circle", "x": 5, "y": 0}]},
            "bad.yaml: obstacles[0] misses the key 'radius'",
        ),
        (
            {"obstacles": [{"type": "square", "x": 5}]},
            "bad.yaml: obstacles[0].type = 'square' must be 'circle' or 'polygon'",
        ),
        (
            {"obstacles": [{"type": "polygon", "points": [[0, 5], [1, 5]]}]},
            "bad.yaml: obstacles[0].points = [[0, 5], [1, 5]] must have at least 3 points",
        ),
        (
            {"obstacles": [{"type": "polygon", "points": [[0, 5], [1, 5], [1, "x"]]}]},
            "bad.yaml: obstacles[0].points[2].y = 'x' must be a number",
        ),
        (
            {"obstacles": [{"type": "circle", "x": 0.3, "y": 0, "radius": 0.1}]},
            "bad.yaml: robot = (0.0, 0.0) radius 0.25 overlaps obstacle circle at (0.3, 0.0)",
        ),
        (
            {"obstacles": [{"type": "polygon", "points": [[-1, -1], [1, -1], [1, 1], [-1, 1]]}]},
            "bad.yaml: robot = (0.0, 0.0) radius 0.25 overlaps obstacle polygon",
        ),
        (
            {"robots": [{"name": "a"}, {"name": "a", "x": 3}]},
            "bad.yaml: robots[1].name = 'a' is used twice",
        ),
        (
            {"robots": [{"name": "a"}, {"name": "b", "x": 0.3}]},
            "bad.yaml: robots[1] = (0.3, 0.0) radius 0.25 overlaps robot 'a'",
        ),
        ({"robots": [{"name": "1st"}]}, "bad.yaml: robots[0].name = '1st' must be a name"),
        ({"robots": [{}], "goal": {"x": 1, "y": 1}}, "bad.yaml: goal cannot be given with robots"),
        ({"robot": {}, "robots": [{}]}, "bad.yaml: robots cannot be given together with robot"),
        ([1, 2], "bad.yaml: = [1, 2] must be a mapping"),
    ],
)
def test_an_invalid_world_is_refused_naming_file_key_and_value(data, message):
    with pytest.raises(WorldFileError) as error:
        world_from_dict(data, "bad.yaml")
    assert str(error.value).startswith(message), str(error.value)


def test_unreadable_and_malformed_files_are_refused_with_the_path(tmp_path):
    missing = tmp_path / "missing.yaml"
    with pytest.raises(WorldFileError, match=f"{missing}: cannot read the world file"):
        load_world(missing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("robot: {x: [1,\n")
    with pytest.raises(WorldFileError, match=f"{broken}: not valid YAML"):
        load_world(broken)


def test_the_laser_fan_spans_its_field_of_view():
    full = LaserSpec(beams=4)
    np.testing.assert_allclose(full.angles, [-math.pi, -math.pi / 2, 0.0, math.pi / 2])
    partial = LaserSpec(beams=1081, fov=math.radians(270.0))
    assert partial.angles[0] == pytest.approx(-math.radians(135.0))
    assert partial.angles[-1] == pytest.approx(math.radians(135.0))


@pytest.mark.parametrize("path", WORLDS, ids=[p.stem for p in WORLDS])
def test_every_shipped_world_loads_and_gives_each_robot_a_goal(path):
    world = load_world(path)
    assert all(robot.goal is not None for robot in world.robots)
