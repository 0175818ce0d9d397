"""The robots suite: each preset's robot in BARN fields scaled to its disc and in halls of
walking people, and its section and bars on the benchmarks page."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from pronav_bench import barn, docs, report
from pronav_bench.runner import run_bench
from pronav_bench.suites import (
    PERSON_RADII,
    PERSON_SPEEDS,
    ROBOT_FIELDS,
    ROBOT_HALLS,
    ROBOT_PRESETS,
    Case,
    field_scale,
    load_suite,
    preset_robot,
    robot_field,
    robot_hall,
)
from pronav_core.controllers import CONTROLLERS
from pronav_core.navigation.config import config_for_robot
from pronav_core.navigation.family import FamilyAvoidance, FamilyTunables
from sim_node.episode import EpisodeResult, run_episode
from sim_node.geometry import PolygonSet
from sim_node.world import World


@pytest.fixture(scope="module")
def cases() -> list[Case]:
    return load_suite("robots")


def test_every_preset_has_its_fields_and_halls_grouped_apart(cases: list[Case]) -> None:
    assert len(cases) == len(ROBOT_PRESETS) * (len(ROBOT_FIELDS) + ROBOT_HALLS)
    groups = {case.group for case in cases}
    assert groups == {f"{name} {kind}" for name in ROBOT_PRESETS for kind in ("fields", "people")}
    assert all(case.reference_length for case in cases)


@pytest.mark.parametrize("name", ROBOT_PRESETS)
def test_a_field_is_barn_scaled_to_the_presets_inflated_disc_with_its_robot(name: str) -> None:
    robot = preset_robot(name)
    world = robot_field(name, 15)
    scale = field_scale(robot)
    assert math.isclose(scale, (robot.robot().radius + 0.1) / 0.35)
    np.testing.assert_allclose(world.circles, scale * barn.barn_world(15).circles)
    assert (world.laser, world.limits, world.dynamics) == (
        robot.laser,
        robot.limits,
        robot.dynamics,
    )
    assert world.robot().radius == robot.robot().radius
    assert math.isclose(world.robot().goal.y, scale * barn.GOAL.y)


@pytest.mark.parametrize("name", ROBOT_PRESETS)
def test_a_hall_has_six_people_of_a_persons_size_and_pace_clear_of_the_start(name: str) -> None:
    world = robot_hall(name, 3)
    assert len(world.moving_circles) == 6
    start = world.robot().pose
    walls = PolygonSet(world.polygons)
    for person in world.moving_circles:
        assert PERSON_RADII[0] <= person.radius <= PERSON_RADII[1]
        assert PERSON_SPEEDS[0] - 1e-9 <= person.track.max_speed <= PERSON_SPEEDS[1] + 1e-9
        x, y = person.track.at(0.0)
        assert math.hypot(x - start.x, y - start.y) > world.robot().radius + person.radius
        for time in np.linspace(0.0, 60.0, 121):  # walks inside the hall, forever
            assert walls.signed_distance(np.array(person.track.at(time))) > 0.0
    assert robot_hall(name, 3).moving_circles[0].track.at(7.0) == world.moving_circles[0].track.at(
        7.0
    )  # seeded


def test_the_robots_section_shows_each_presets_groups_and_bars(
    cases: list[Case], tmp_path: Path
) -> None:
    chosen = [case for case in cases if case.name in ("jackal_barn_000", "jackal_hall_00")]
    records = run_bench(chosen, ["pure-pursuit"], workers=1, progress=False)
    groups = report.summarize_groups(records, ["pure-pursuit"])
    document = {
        "suite": "robots",
        "worlds": 2,
        "controllers": ["pure-pursuit"],
        "workers": 1,
        "seed": None,
        "runs": [],  # bench_duration reads the runs' wall times
        "summary": [s.__dict__ for s in report.summarize(records, ["pure-pursuit"])],
        "groups": {group: [s.__dict__ for s in rows] for group, rows in groups.items()},
    }
    folder = tmp_path / "bench"
    folder.mkdir()
    (folder / "robots.json").write_text(json.dumps(document))
    page = docs.page(folder, tmp_path)
    section = page.split("## The robot presets: fields and people", 1)[1].split("\\n## ", 1)[0]
    assert "| jackal fields | pure-pursuit | 1 |" in section
    assert "| jackal people | pure-pursuit | 1 |" in section
    assert "at fault" in section
    assert "jackal: success on the fields >= 95 %" in page
    assert "jackal: no collision at fault among people" in page


def _pronav_run(world: World, seed: int = 0) -> EpisodeResult:
    factory = CONTROLLERS["pronav"]
    return run_episode(world, lambda spec: factory(world.robot_limits(spec)), seed=seed)


def test_a_small_robots_grid_and_targets_shrink_with_its_disc_a_large_ones_do_not() -> None:
    base = FamilyTunables()
    robot = preset_robot("turtlebot3_burger")
    avoidance = FamilyAvoidance(config_for_robot(robot.robot_limits(robot.robot())), base)
    scale = (0.105 + 0.1) / base.reference_disc
    for name in ("nf_cell", "nf_depth", "same_target", "switch_cost"):
        assert math.isclose(getattr(avoidance.tunables, name), scale * getattr(base, name))
    assert avoidance.tunables.nf_half_width == base.nf_half_width
    assert base.scaled_to(0.35) is base  # BARN's Jackal, the reference runs' robot
    assert base.scaled_to(0.2 + 0.1) is base  # the default robot


def test_a_burger_at_a_fields_entrance_finds_its_way_into_the_field_and_through() -> None:
    # BARN world 165 scaled to the Burger: the way in is a gap of about 0.4 m, which a grid of
    # BARN's 0.25 m cells closed (the robot turned at the entrance: "no free path", FAILED)
    world = robot_field("turtlebot3_burger", 165)
    result = _pronav_run(world, seed=165)
    assert result.success, result.final_state
    assert not result.collision
    assert result.trajectory.y.max() > world.circles[:, 1].max()  # it crossed the whole field


@pytest.mark.parametrize(
    ("name", "seed"),
    [("turtlebot3_waffle_pi", 10_010), ("turtlebot4", 20_020), ("jackal", 30_028)],
)
def test_a_presets_robot_among_people_walking_into_its_way_is_not_at_fault(
    name: str, seed: int
) -> None:
    # halls of the robots suite (seed 0) where a person crossing the hall met the robot within
    # its first 12 s, at fault before the safety layer grew people's discs by their manoeuvres
    world = dataclasses.replace(robot_hall(name, seed), timeout=12.0)
    result = _pronav_run(world, seed=seed)
    assert result.path_length > 0.5  # it went its way among them, not standing at the start
    if result.collision:
        assert not result.collision_at_fault, result.collision_event
