"""The bench's oracle: it reads every person's future from the world file and survives what can be
survived; it is the bench's alone, never a controller a robot runs."""

from __future__ import annotations

import pytest
from test_crowd import REDUCED_CASE
from test_evasion import head_on

from pronav_bench.oracle import BENCH_ONLY, Oracle
from pronav_bench.runner import run_case
from pronav_bench.suites import Case
from pronav_core.baselines import RobotLimits
from pronav_core.controllers import BENCH_CONTROLLERS, CONTROLLERS, DEFAULT_CONTROLLER
from sim_node.episode import run_episode
from sim_node.world import World, world_from_dict


def _oracle_run(world: World):  # type: ignore[no-untyped-def]
    return run_episode(world, lambda spec: Oracle(world, spec), seed=0)


def test_the_oracle_crosses_the_issues_reduced_case() -> None:
    result = _oracle_run(world_from_dict(REDUCED_CASE, "issue 28"))
    assert result.success and not result.collision, result.collision_event


@pytest.mark.parametrize(("start", "speed"), [(8.0, 1.0), (6.5, 0.6)])
def test_the_oracle_steps_aside_from_a_person_walking_at_it(start: float, speed: float) -> None:
    result = _oracle_run(head_on(start, speed))
    assert result.success and not result.collision, result.collision_event


def test_the_oracle_is_the_benchs_alone_and_built_from_the_world() -> None:
    assert "oracle" not in CONTROLLERS and "oracle" not in BENCH_CONTROLLERS
    assert DEFAULT_CONTROLLER != "oracle"
    with pytest.raises(TypeError, match="needs the world"):
        BENCH_ONLY["oracle"](RobotLimits())
    case = Case(name="head-on", world=head_on(8.0, 1.0))
    record = run_case(case, "oracle", factories={**CONTROLLERS, **BENCH_ONLY})
    assert record.error is None and record.success
