"""Every tunable of the navigator is pinned: a small change of it shows up in a reference run.

The tunables are the parameters (NavigatorConfig) and the design constants (NavigatorTunables,
part by part). Each is nudged (a float by 1 %, an integer by 10 % and at least one, a choice to
another choice, a tuple in its first entry) and the reference bags (bags/reference/) are
replayed with the nudged navigator until a command or a navigator value recorded with it (N, a,
cost, clearance, ...) differs. A tunable that no reference run can notice is listed in UNPINNED
with the reason, and the test checks that it is indeed unnoticed, so the list stays true when
reference runs are added.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from pronav_core.navigation.navigator import Navigator, NavigatorConfig, NavigatorTunables
from pronav_core.types import Controller
from pronav_ros.bags.reader import Bag, read_bag
from pronav_ros.bags.replay import replay

REFERENCE_BAGS = sorted(Path(__file__).resolve().parents[2].glob("bags/reference/*/"))

UNPINNED = {
    "progress_timeout": "every reference run makes progress; the FAILED rule is tested in "
    "test_navigator.py and test_supervisor.py",
    "progress_distance": "as progress_timeout: it only decides when a goal without progress fails",
    "goal_jump_distance": "no reference run moves or replaces its goal",
    "min_linear_speed": "it binds only within half a goal_tolerance (plus the braking distance) "
    "of a goal whose tolerance is below about 0.1 m: the reference goals have 0.25 m",
    "goal_velocity_memory": "no reference run moves its goal",
    "max_control_period": "the reference runs step at 20 Hz, far below this period",
    "family.inside_clearance": "no reference run takes the robot into an inflated circle",
    "family.same_target": "a threshold: no target of a reference run lies within 1 % of it",
    "family.unseen_radius": "a threshold on path points behind the laser: none lies within 1 %",
    "family.nf_inflation": "the navigation function's distances are multiples of its cell (and "
    "of its diagonal): a 1 % change of a threshold between two of them changes no cell",
    "family.nf_caution": "as family.nf_inflation",
    "family.memory_half_width": "the reference worlds fit inside the memory's grid",
    "family.memory_time": "no reference run lasts long enough for a return to be forgotten",
    "paper.subgoal_reached": "a threshold: no intermediary goal of a reference run comes within "
    "1 % of it",
    "safety.arc_samples": "the safety layer never acts in a reference run (the family mode keeps "
    "its margins); its behaviour is tested in test_navigator.py",
    "safety.braking_buffer": "as safety.arc_samples",
    "safety.contact_margin": "as safety.arc_samples",
    "safety.creep_speed": "as safety.arc_samples",
    "singular_margin": "no reference run starts a law that heads away from its target",
}


def _nudged(value: Any, choices: tuple[str, ...] = ()) -> Any:
    if isinstance(value, bool):
        return not value
    if isinstance(value, str):
        return next(choice for choice in choices if choice != value)
    if isinstance(value, int):
        return value + max(1, round(0.1 * value))
    if isinstance(value, float):
        return value * 1.01 if value != 0.0 else 0.01
    if isinstance(value, tuple):
        return (_nudged(value[0]), *value[1:])
    raise TypeError(f"cannot nudge {value!r}")


def _constant_names(tunables: Any, prefix: str = "") -> list[str]:
    names = []
    for item in dataclasses.fields(tunables):
        value = getattr(tunables, item.name)
        if dataclasses.is_dataclass(value):
            names += _constant_names(value, f"{prefix}{item.name}.")
        else:
            names.append(f"{prefix}{item.name}")
    return names


PARAMETERS = [item.name for item in dataclasses.fields(NavigatorConfig)]
CONSTANTS = _constant_names(NavigatorTunables())


def _with_constant(tunables: Any, dotted: str) -> Any:
    head, _, rest = dotted.partition(".")
    value = getattr(tunables, head)
    new = _with_constant(value, rest) if rest else _nudged(value)
    return dataclasses.replace(tunables, **{head: new})


def nudged_navigator(name: str) -> Callable[[NavigatorConfig], Controller]:
    """A factory of navigators with tunable `name` nudged (the replay passes the bag's config)."""
    if name in PARAMETERS:
        choices = next(f for f in dataclasses.fields(NavigatorConfig) if f.name == name).metadata[
            "choices"
        ]

        def with_parameter(config: NavigatorConfig) -> Controller:
            nudged = _nudged(getattr(config, name), choices)
            return Navigator(dataclasses.replace(config, **{name: nudged}))

        return with_parameter
    tunables = _with_constant(NavigatorTunables(), name)
    return lambda config: Navigator(config, tunables)


@functools.cache
def reference_bag(path: Path) -> Bag:
    return read_bag(path)


def noticed(name: str) -> bool:
    """Whether some reference bag no longer replays with `name` nudged."""
    make = nudged_navigator(name)
    return any(
        not replay(
            reference_bag(path), make_controller=make, stop_at_mismatch=True
        ).comparison.passed
        for path in REFERENCE_BAGS
    )


def test_every_unpinned_name_is_a_tunable() -> None:
    assert set(UNPINNED) <= set(PARAMETERS) | set(CONSTANTS)


@pytest.mark.parametrize("name", PARAMETERS + CONSTANTS)
def test_a_small_change_of_a_tunable_shows_up_in_a_reference_run(name: str) -> None:
    if name in UNPINNED:
        assert not noticed(name), f"{name} is pinned now: take it off UNPINNED"
    else:
        assert noticed(name), f"no reference run notices a change of {name}"
