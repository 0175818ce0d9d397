"""Every tunable of the navigator is pinned: a small change of it shows up in a reference run.

The tunables are the parameters (NavigatorConfig) and the design constants (NavigatorTunables,
part by part). Each is nudged (a float by 1 %, an integer by 10 % and at least one, a choice to
another choice, a tuple in its first entry) and the reference bags (bags/reference/) are
replayed with the nudged navigator until a command or a navigator value recorded with it (N, a,
cost, clearance, ...) differs. A tunable that no reference run can notice is listed in UNPINNED
with the reason, and the test checks that they are indeed unnoticed, all nudged together (one
replay of the bags instead of one per name; a notice then names them all, to be bisected), so
the list stays true when reference runs are added. Two thresholds of one comparison (ALONE) are
nudged each on its own: together they move the comparison twice as far.

A reference bag that does not replay exactly here (other library versions, `make test-os`: a
near tie decided otherwise, docs/bags.md) is replaced by its run made again here, which does:
what a nudge changes is then told from what the libraries change.
"""

from __future__ import annotations

import dataclasses
import functools
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import Navigator, NavigatorTunables
from pronav_core.types import Controller
from pronav_ros.bags.reader import Bag, read_bag
from pronav_ros.bags.replay import replay
from pronav_ros.cli import main as pronav

REPO = Path(__file__).resolve().parents[2]
REFERENCE_BAGS = sorted(REPO.glob("bags/reference/*/"))
RUNS_AGAIN = tempfile.TemporaryDirectory(prefix="pronav_reference_runs_")

UNPINNED = {
    "progress_timeout": "every reference run makes progress; the FAILED rule is tested in "
    "test_navigator.py and test_supervisor.py",
    "progress_distance": "as progress_timeout: it only decides when a goal without progress fails",
    "goal_jump_distance": "no reference run moves or replaces its goal",
    "goal_yaw_tolerance": "no reference goal has a heading to reach (the default pi is position "
    "only); the heading is tested in test_goal_heading.py",
    "arrival_max_constant": "as goal_yaw_tolerance",
    "arrival_max_offset": "as goal_yaw_tolerance",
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
    "family.reference_disc": "every reference robot's inflated disc (0.35 m) is larger: nothing "
    "is scaled; test_bench_robots.py checks a small robot's scaling and its runs",
    "paper.subgoal_reached": "a threshold: no intermediary goal of a reference run comes within "
    "1 % of it",
    "safety.contact_margin": "a 1 % change flips no verdict of the safety layer in a reference "
    "run (the family mode keeps its margins); the layer is tested in test_safety.py",
    "safety.creep_speed": "as safety.contact_margin",
    "safety.substep": "as safety.contact_margin: the braking sweep's sampling",
    "safety.prediction_sigmas": "as safety.contact_margin",
    "safety.obstacle_accel": "as safety.contact_margin: the crowd suites and test_safety.py's "
    "property among moving people test it",
    "safety.track_speed": "as safety.obstacle_accel: a threshold no reference track lies near",
    "safety.start_speed": "as safety.obstacle_accel: no reference person seen moving stands "
    "near the robot's stop; test_safety.py's cases and property test it",
    "safety.seen_distance": "as safety.track_speed",
    "safety.seen_time": "as safety.track_speed",
    "safety.lost_time": "no reference track is lost near the robot's stop; test_safety.py tests it",
    "safety.slow_time": "as safety.lost_time: no reference track slows down near the robot's "
    "stop; test_safety.py tests it",
    "safety.crowd_time": "as safety.lost_time: no return at the fan's edges comes near the "
    "robot's stop",
    "safety.edge_angle": "as safety.crowd_time",
    "safety.edge_range": "as safety.crowd_time",
    "safety.track_sigmas": "as safety.track_speed",
    "safety.freest_directions": "as safety.contact_margin",
    "safety.min_period": "the reference runs step at 20 Hz, far above this bound's period",
    "evasion.horizon": "no reference run has a person walk into the robot's way close enough "
    "to evade: evasion is tested in test_evasion.py and measured on the crowd suites",
    "evasion.enabled": "as evasion.horizon (off by default)",
    "evasion.urgency": "as evasion.horizon",
    "evasion.growth_share": "as evasion.horizon",
    "evasion.preview": "as evasion.horizon",
    "evasion.gain": "as evasion.horizon",
    "evasion.directions": "as evasion.horizon",
    "family.moving_sigmas": "the people of the crossing run pass clear of the chosen paths: a "
    "1 % change of the timed stage's margins flips no choice and no wait; the stage is tested "
    "in test_moving_avoidance.py",
    "family.moving_margin": "as family.moving_sigmas",
    "family.time_weight": "every chosen path of a reference run is timed at the full speed, "
    "where the time cost is 0",
    "family.keep_right_cost": "no reference run has an oncoming moving obstacle on a chosen "
    "path (the two robots' and the corridor's are in test_moving_avoidance.py)",
    "family.encounter_distance": "as family.keep_right_cost",
    "fast_track_speed": "a threshold: no track of a reference run is within 1 % of it",
    "fast_track_sigmas": "as fast_track_speed",
    **{
        f"tracking.{name}": "the tracker's thresholds and noise models reach the recorded values "
        "only through a track's class and a path's choice, which a 1 % change flips in no "
        "reference run; the tracker is tested on scans of known motion in test_tracking.py"
        for name in (
            "segment_gap",
            "max_object_size",
            "min_radius",
            "fit_tolerance",
            "occlusion_margin",
            "range_margin",
            "fallback_noise",
            "initial_speed_sigma",
            "gate",
            "max_unseen_time",
            "partial_radius_tolerance",
            "moving_time",
            "radius_smoothing",
            "mask_margin",
        )
    },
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


def nudged_navigator(*names: str) -> Callable[[NavigatorConfig], Controller]:
    """A factory of navigators with every tunable of `names` nudged (the replay passes the
    bag's config)."""
    fields = {item.name: item for item in dataclasses.fields(NavigatorConfig)}
    parameters = [name for name in names if name in PARAMETERS]
    tunables = NavigatorTunables()
    for name in names:
        if name not in PARAMETERS:
            tunables = _with_constant(tunables, name)

    def with_nudges(config: NavigatorConfig) -> Controller:
        nudged = {
            name: _nudged(getattr(config, name), fields[name].metadata["choices"])
            for name in parameters
        }
        return Navigator(dataclasses.replace(config, **nudged), tunables)

    return with_nudges


@functools.cache
def reference_bag(path: Path) -> Bag:
    """The reference bag at `path`, or its run made again here where it does not replay
    exactly (`make bags` names a bag WORLD or WORLD-MODE, run with controller pronav-MODE)."""
    bag = read_bag(path)
    if replay(bag, tolerance=0.0, strict=True, stop_at_mismatch=True).comparison.passed:
        return bag
    world, _, mode = path.name.partition("-")
    again = Path(RUNS_AGAIN.name) / path.name
    controller = f"pronav-{mode}" if mode else "pronav"
    arguments = [str(REPO / "worlds" / f"{world}.yaml"), "--controller", controller]
    assert pronav(["run", *arguments, "--bag", str(again)]) == 0
    return read_bag(again)


def noticed(*names: str) -> bool:
    """Whether some reference bag no longer replays with the tunables `names` nudged; the
    paper mode's bags first for its constants (paper.*), which no other bag can notice."""
    make = nudged_navigator(*names)
    paper_first = all(name.startswith("paper.") for name in names)
    bags = sorted(REFERENCE_BAGS, key=lambda path: not path.name.endswith("-paper"))
    return any(
        not replay(
            reference_bag(path), make_controller=make, stop_at_mismatch=True, strict=True
        ).comparison.passed
        for path in (bags if paper_first else REFERENCE_BAGS)
    )


def test_every_unpinned_name_is_a_tunable() -> None:
    assert set(UNPINNED) <= set(PARAMETERS) | set(CONSTANTS)


@pytest.mark.parametrize("name", [name for name in PARAMETERS + CONSTANTS if name not in UNPINNED])
def test_a_small_change_of_a_tunable_shows_up_in_a_reference_run(name: str) -> None:
    assert noticed(name), f"no reference run notices a change of {name}"


ALONE = ("fast_track_speed", "fast_track_sigmas")  # a track is fast when speed - k sigma > v


def _unpinned_groups() -> dict[str, tuple[str, ...]]:
    groups = {name: (name,) for name in ALONE if name in UNPINNED}
    groups["together"] = tuple(name for name in UNPINNED if name not in ALONE)
    return groups


@pytest.mark.parametrize("group", list(_unpinned_groups().values()), ids=list(_unpinned_groups()))
def test_no_reference_run_notices_the_unpinned_tunables_nudged_together(
    group: tuple[str, ...],
) -> None:
    assert not noticed(*group), (
        f"a reference run notices one of {group} now: find it and take it off UNPINNED"
    )
