"""The soak's bars (pronav_bench.soak.figures) from samples and logs: what each catches.
The soak itself runs real nodes: `pronav bench --soak HOURS` (docs/reliability.md)."""

from __future__ import annotations

from pronav_bench import soak

START_LOG = "[INFO] spinning on the events executor\n[INFO] parameters: ...\n" * 5
QUIET_LOG = START_LOG + "[INFO] REACHED: at the goal\n" * 40  # a line per goal


def samples(controller_mb: list[float]) -> list[dict[str, float]]:
    """One sample per SAMPLE_PERIOD of sim time, the controller's memory as given, the goals
    and the log lines of a quiet run (the start-up lines, then one per goal)."""
    goals = [min(4 * k, 40) for k in range(len(controller_mb))]
    return [
        {
            "sim_time_s": k * soak.SAMPLE_PERIOD,
            "wall_time_s": k * 2.0,
            "controller_rss_mb": mb,
            "simulator_rss_mb": 80.0,
            "goals": goals[k],
            "controller_log_lines": 10 + goals[k],
            "simulator_log_lines": 4,
        }
        for k, mb in enumerate(controller_mb)
    ]


def bars(
    controller_mb: list[float],
    controller_log: str = QUIET_LOG,
    unended: int = 0,
    goals: int = 40,
    at_fault: int = 0,
) -> dict[str, bool]:
    result = soak.figures(
        1.0,
        "events",
        (3600.0, 120.0),
        samples(controller_mb),
        (goals, {"REACHED": goals - 2 - unended, "FAILED": 2, "unended": unended}),
        {"all": 3, "at fault": at_fault},
        (controller_log, "[INFO] spinning on the events executor\n" * 4),
    )
    assert result["real_time_factor"] == 30.0
    names = ("ends", "exception", "log", "memory", "fault")
    return dict(zip(names, result["bars"].values(), strict=True))


def test_a_quiet_run_whose_memory_settles_after_the_first_minute_meets_every_bar() -> None:
    # the first minute's growth (60 -> 90 MB) is start-up, not counted
    assert bars([60.0, 90.0, 95.0, 99.5, 92.0]) == {
        "ends": True, "exception": True, "log": True, "memory": True, "fault": True
    }  # fmt: skip


def test_memory_growing_more_than_the_limit_after_the_first_minute_fails_its_bar() -> None:
    growth = soak.RSS_GROWTH_LIMIT_MB + 0.5
    assert not bars([60.0, 90.0, 90.0 + growth / 2, 90.0 + growth])["memory"]


def test_a_traceback_in_a_log_fails_the_exception_bar() -> None:
    log = QUIET_LOG + "Traceback (most recent call last):\n  ValueError: boom\n"
    assert bars([60.0, 90.0], log) == {
        "ends": True, "exception": False, "log": True, "memory": True, "fault": True
    }  # fmt: skip


def test_a_goal_whose_outcome_never_comes_fails_the_ends_bar() -> None:
    assert not bars([60.0, 90.0], unended=1)["ends"]


def test_a_line_per_step_fails_the_log_bar_where_a_line_per_goal_does_not() -> None:
    flood = QUIET_LOG + "[WARN] scan refused: len(ranges) = 100\n" * 72000  # 20 Hz for an hour
    assert not bars([60.0, 90.0], flood)["log"]
    lines = QUIET_LOG + "[WARN] FAILED: no way through; robot stopped\n" * 40  # two per goal
    assert bars([60.0, 90.0], lines)["log"]


def test_more_than_one_collision_at_fault_per_goals_per_fault_goals_fails_its_bar() -> None:
    per = soak.GOALS_PER_FAULT
    assert bars([60.0, 90.0], goals=per, at_fault=1)["fault"]
    assert not bars([60.0, 90.0], goals=per - 1, at_fault=1)["fault"]
    assert not bars([60.0, 90.0], goals=2 * per, at_fault=3)["fault"]
