"""The robots suite: each preset's robot in BARN fields scaled to its disc and in halls of
walking people, and its section and bars on the benchmarks page."""

from __future__ import annotations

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
from sim_node.geometry import PolygonSet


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
