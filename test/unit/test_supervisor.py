"""The ControlSupervisor without ROS: the rules the controller node and `pronav replay` share.

A robot stands at the origin facing +x in open space; inputs are given with their stamps and
receipt Instants by hand, so every rule is exercised at a chosen moment.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.supervisor import (
    ControlSupervisor,
    GoalInput,
    InputKind,
    Instant,
    NoticeKind,
    OdometryInput,
    Response,
    ScanInput,
    SupervisedController,
    SupervisorTiming,
    Trigger,
)
from pronav_core.types import (
    STOP,
    Command,
    Goal,
    NavState,
    Observation,
    Pose2D,
    Scan,
    StepResult,
    Velocity,
)
from sim_node.episode import run_episode
from sim_node.world import world_from_dict

CONFIG = NavigatorConfig()
TIMING = SupervisorTiming(control_frequency=0.0, odom_timeout=0.5, scan_timeout=0.5)
OPEN = Scan(-math.pi, 2.0 * math.pi / 360, 0.05, 10.0, np.full(360, math.inf))
AHEAD = Goal(5.0, 0.0)


class CountingNavigator(Navigator):
    """The real navigator, counting its restarts."""

    def __init__(self, config: NavigatorConfig) -> None:
        self.resets = 0
        super().__init__(config)
        self.resets = 0  # the constructor's own reset is not a restart

    def reset(self) -> None:
        self.resets += 1
        super().reset()


class PlanRecordingNavigator(CountingNavigator):
    """The real navigator, recording the observations its plan is given."""

    def __init__(self, config: NavigatorConfig) -> None:
        self.planned: list[Observation] = []
        super().__init__(config)

    def observe_scan(self, observation: Observation) -> None:
        self.planned.append(observation)
        super().observe_scan(observation)


class PlanRaisingNavigator(Navigator):
    def observe_scan(self, observation: Observation) -> None:
        raise ValueError("broken scan work")


class RaisingNavigator(Navigator):
    def step(self, observation: Observation) -> StepResult:
        raise ZeroDivisionError("broken")


class NanNavigator(Navigator):
    def step(self, observation: Observation) -> StepResult:
        return StepResult(Command(math.nan, 0.0), NavState.TRACKING)


def at(time: float) -> Instant:
    return Instant.on_one_clock(time)


def odometry(time: float, x: float = 0.0, received: Instant | None = None) -> OdometryInput:
    return OdometryInput(
        time,
        Pose2D(x, 0.0, 0.0),
        Velocity(0.0, 0.0),
        received if received is not None else at(time),
    )


def scan(time: float, received: Instant | None = None) -> ScanInput:
    return ScanInput(time, OPEN, received if received is not None else at(time))


def goal(time: float, where: Goal = AHEAD) -> GoalInput:
    return GoalInput(time, where, at(time))


def supervisor(
    timing: SupervisorTiming = TIMING, navigator: type[Navigator] = CountingNavigator
) -> ControlSupervisor:
    return ControlSupervisor(CONFIG, timing, navigator)


def counted(
    timing: SupervisorTiming = TIMING,
    navigator: type[CountingNavigator] = CountingNavigator,
) -> tuple[ControlSupervisor, CountingNavigator]:
    """A supervisor and the first navigator it made."""
    made: list[CountingNavigator] = []

    def make(config: NavigatorConfig) -> CountingNavigator:
        made.append(navigator(config))
        return made[-1]

    return ControlSupervisor(CONFIG, timing, make), made[0]


def driving(time: float = 0.0) -> tuple[ControlSupervisor, CountingNavigator]:
    """A supervisor that has answered one odometry with a goal ahead, and its navigator."""
    supervised, navigator = counted()
    supervised.on_scan(scan(time))
    supervised.on_goal(goal(time))
    supervised.on_odometry(odometry(time))
    return supervised, navigator


def causes(response: Response) -> list[str]:
    return [notice.cause for notice in response.notices]


def test_without_a_goal_no_command_is_given() -> None:
    supervised = supervisor()
    supervised.on_scan(scan(0.0))
    assert supervised.on_odometry(odometry(0.0)) == Response()
    assert supervised.on_timer(at(0.1)) == Response()
    assert supervised.on_watchdog(at(5.0)) == Response()
    assert supervised.state is NavState.IDLE and supervised.goal is None


def test_with_control_frequency_0_every_odometry_is_answered_by_a_navigator_step() -> None:
    supervised, _ = driving()
    for tick in range(1, 4):
        output = supervised.on_odometry(odometry(0.05 * tick)).output
        assert output is not None and output.result is not None
        assert output.trigger is Trigger.ODOMETRY
        assert output.observation is not None and output.observation.time == 0.05 * tick
        assert output.command == output.result.command


def test_with_a_control_frequency_odometry_waits_for_the_timer() -> None:
    timed = SupervisorTiming(control_frequency=20.0, odom_timeout=0.5, scan_timeout=0.5)
    supervised = supervisor(timed)
    supervised.on_scan(scan(0.0))
    assert supervised.on_goal(goal(0.0)).output is None
    assert supervised.on_odometry(odometry(0.0)).output is None
    first = supervised.on_timer(at(0.01)).output
    second = supervised.on_timer(at(0.06)).output
    assert first is not None and second is not None
    assert first.trigger is second.trigger is Trigger.TIMER
    assert first.result is not None and second.result is not None


def test_a_goal_that_comes_while_the_last_odometry_is_unanswered_is_answered_at_once() -> None:
    supervised = supervisor()
    supervised.on_scan(scan(0.0))
    assert supervised.on_odometry(odometry(0.0)).output is None  # no goal: unanswered
    output = supervised.on_goal(goal(0.01)).output
    assert output is not None and output.trigger is Trigger.GOAL
    assert output.answered.odometry == 0.0 and output.answered.goal == 0.01
    assert supervised.on_goal(goal(0.02, Goal(5.0, 3.0))).output is None  # answered already


def test_each_command_names_the_stamps_of_the_inputs_it_answered() -> None:
    supervised = supervisor()
    supervised.on_goal(goal(0.5))
    supervised.on_scan(scan(0.9, received=at(1.0)))
    output = supervised.on_odometry(odometry(1.0)).output
    assert output is not None
    assert (output.answered.odometry, output.answered.scan, output.answered.goal) == (1.0, 0.9, 0.5)


def test_stale_odometry_stops_the_robot_once_and_the_goal_resumes_on_a_restarted_navigator() -> (
    None
):
    supervised, navigator = driving()
    assert supervised.on_watchdog(at(0.4)) == Response()
    stopped = supervised.on_watchdog(at(0.6)).output
    assert stopped is not None and stopped.command == STOP
    assert stopped.state is NavState.STALE and stopped.state_changed
    assert stopped.trigger is Trigger.WATCHDOG and stopped.result is None
    assert stopped.reason.startswith("odometry 0.60 s old")
    assert supervised.on_watchdog(at(0.7)) == Response()  # STALE already: said once
    supervised.on_scan(scan(0.8))
    resumed = supervised.on_odometry(odometry(0.8))
    assert causes(resumed) == ["resumed"] and navigator.resets == 1
    assert resumed.output is not None and resumed.output.state is not NavState.STALE
    assert resumed.output.previous_state is NavState.STALE and supervised.goal == AHEAD


def test_a_stale_scan_stops_the_robot_at_the_step() -> None:
    supervised, _ = driving()
    output = supervised.on_odometry(odometry(0.6)).output
    assert output is not None and output.state is NavState.STALE and output.command == STOP
    assert output.trigger is Trigger.ODOMETRY and output.reason.startswith("scan 0.60 s old")


def test_a_stale_reason_names_the_refusal_that_kept_the_scans_out_until_one_is_accepted() -> None:
    supervised = supervisor()
    supervised.on_goal(goal(0.0))
    frame = "angle_increment = 0.0: must not be 0"
    supervised.on_refused(InputKind.SCAN, frame, at(0.0))
    output = supervised.on_odometry(odometry(0.0)).output
    assert output is not None and output.state is NavState.STALE
    assert output.reason == f"scans refused: {frame} (no scan received yet)"
    supervised.on_scan(scan(0.05))
    assert supervised.refusal(InputKind.SCAN) is None
    moving = supervised.on_odometry(odometry(0.05)).output
    assert moving is not None and moving.state is not NavState.STALE
    supervised.on_refused(InputKind.SCAN, "ranges: empty scan", at(0.3))
    late = supervised.on_odometry(odometry(0.6)).output
    assert late is not None and late.state is NavState.STALE
    assert late.reason == "scans refused: ranges: empty scan (scan 0.55 s old (scan_timeout 0.5 s))"


def test_refused_odometry_is_named_in_the_stale_reason_of_the_watchdog() -> None:
    supervised, _ = driving()
    cause = "header.frame_id = 'map': odometry must be in odom_frame 'odom'"
    supervised.on_refused(InputKind.ODOMETRY, cause, at(0.3))
    stopped = supervised.on_watchdog(at(0.6)).output
    assert stopped is not None and stopped.state is NavState.STALE
    assert stopped.reason.startswith(f"odometry refused: {cause} (odometry 0.60 s old")


def test_inputs_age_on_the_node_clock_and_without_end_when_the_node_clock_went_back() -> None:
    supervised, _ = driving()
    assert supervised.input_ages(Instant(0.1, 0.7)) == pytest.approx((0.1, 0.1))
    assert supervised.stale_reason(Instant(0.1, 0.7)) is None  # the clock moved: not stopped
    assert supervised.input_ages(Instant(-1.0, 0.0)) == (math.inf, math.inf)
    assert supervised.stale_reason(at(0.2)) is None


def test_a_slow_sim_clock_keeps_the_inputs_fresh_and_a_stopped_one_makes_them_stale() -> None:
    """A lockstep simulator holds its clock until the slowest of its robots has answered:
    here every 0.05 s of sim time takes 1.5 s of wall time (three odom_timeouts), and nothing
    moves meanwhile, so the robot drives on. A clock that stands still for clock_timeout on
    the steady clock (a dead simulator), also after one last tick, stops it."""
    timing = SupervisorTiming(0.0, odom_timeout=0.5, scan_timeout=0.5, clock_timeout=2.0)
    supervised, _ = counted(timing)
    supervised.on_goal(GoalInput(0.0, AHEAD, Instant(0.0, 0.0)))
    for step in range(10):
        sim, wall = 0.05 * step, 1.5 * step
        supervised.on_scan(ScanInput(sim, OPEN, Instant(sim, wall)))
        response = supervised.on_odometry(
            OdometryInput(sim, Pose2D(0.0, 0.0, 0.0), Velocity(0.0, 0.0), Instant(sim, wall))
        )
        assert response.output is not None and response.output.state is not NavState.STALE
        assert supervised.on_watchdog(Instant(sim, wall + 1.45)) == Response()
    assert supervised.on_watchdog(Instant(sim + 0.05, wall + 2.0)) == Response()
    stopped = supervised.on_watchdog(Instant(sim + 0.05, wall + 2.1)).output
    assert stopped is not None and stopped.state is NavState.STALE
    assert stopped.reason.startswith("node clock stood still 2.05 s since the last odometry")


def test_odometry_time_going_back_restarts_the_navigator_with_a_notice() -> None:
    supervised, navigator = driving(10.0)
    supervised.on_scan(scan(0.0, received=at(10.05)))
    response = supervised.on_odometry(odometry(0.0, received=at(10.05)))
    assert causes(response) == ["odom time back"] and navigator.resets == 1
    assert response.notices[0].kind is NoticeKind.DISCONTINUITY
    assert response.output is not None and response.output.result is not None


def test_odometry_time_running_ahead_of_the_node_clock_restarts_the_navigator() -> None:
    supervised, navigator = driving()
    response = supervised.on_odometry(odometry(100.0, received=at(0.05)))
    assert causes(response) == ["odom time ahead"] and navigator.resets == 1


def test_odometry_queued_while_the_node_was_held_up_and_taken_at_once_is_no_jump() -> None:
    supervised, navigator = driving()
    # the node held up 0.7 s (odom_timeout 0.5), and the odometry's source too (one machine):
    # the last message before the gap and the first after it come in together
    supervised.on_scan(scan(0.7, received=at(0.75)))
    taken = [supervised.on_odometry(odometry(stamp, received=at(0.75))) for stamp in (0.05, 0.7)]
    assert [causes(response) for response in taken] == [[], []] and navigator.resets == 0
    # while a clock set forward is still one
    jumped = supervised.on_odometry(odometry(1.5, received=at(0.8)))
    assert causes(jumped) == ["odom time ahead"] and navigator.resets == 1


def test_a_pose_jump_restarts_the_navigator_and_driving_does_not() -> None:
    supervised, navigator = driving()
    assert causes(supervised.on_odometry(odometry(0.05, x=0.02))) == []
    assert causes(supervised.on_odometry(odometry(0.10, x=3.0))) == ["odom jump"]
    assert navigator.resets == 1


def test_new_moving_and_preempting_goals_are_told_apart() -> None:
    supervised = supervisor()
    assert causes(supervised.on_goal(goal(0.0))) == ["new"]
    assert causes(supervised.on_goal(goal(0.1))) == []  # the same goal again
    assert causes(supervised.on_goal(goal(0.2, Goal(5.5, 0.0)))) == ["moving"]
    assert causes(supervised.on_goal(goal(0.3, Goal(-5.0, 0.0)))) == ["preempt"]
    assert supervised.goal == Goal(-5.0, 0.0)


def test_reaching_the_goal_commands_zero_drops_the_goal_and_restarts_the_navigator() -> None:
    supervised, navigator = counted()
    supervised.on_scan(scan(0.0))
    supervised.on_goal(goal(0.0, Goal(0.1, 0.0)))
    output = supervised.on_odometry(odometry(0.0)).output
    assert output is not None and output.state is NavState.REACHED and output.command == STOP
    assert supervised.goal is None and navigator.resets == 1
    assert supervised.on_odometry(odometry(0.05)) == Response()
    assert causes(supervised.on_goal(goal(0.1))) == ["new"]


def test_a_new_goal_reached_at_once_announces_its_outcome_again() -> None:
    """After REACHED, a next goal within goal_tolerance is reached at its first step: a
    listener waiting for the state of each goal must still hear REACHED (the soak's probe
    waited for ever)."""
    supervised = supervisor()
    supervised.on_scan(scan(0.0))
    supervised.on_goal(goal(0.0, Goal(0.1, 0.0)))
    first = supervised.on_odometry(odometry(0.0)).output
    assert first is not None and first.state is NavState.REACHED and first.state_changed
    supervised.on_odometry(odometry(0.05))  # no goal: unanswered, so the goal is answered at once
    again = supervised.on_goal(goal(0.1, Goal(0.0, 0.1))).output
    assert again is not None and again.state is NavState.REACHED and again.state_changed
    assert supervised.goal is None


@pytest.mark.parametrize(
    ("navigator", "cause"),
    [(RaisingNavigator, "ZeroDivisionError"), (NanNavigator, "non-finite command")],
)
def test_a_navigator_fault_fails_the_goal_with_a_zero_command(
    navigator: type[Navigator], cause: str
) -> None:
    supervised = supervisor(navigator=navigator)
    supervised.on_scan(scan(0.0))
    supervised.on_goal(goal(0.0))
    response = supervised.on_odometry(odometry(0.0))
    assert causes(response) == [cause] and response.notices[0].kind is NoticeKind.FAULT
    assert response.output is not None and response.output.command == STOP
    assert response.output.state is NavState.FAILED and supervised.goal is None


def test_new_parameters_restart_the_navigator_and_keep_inputs_and_goal() -> None:
    supervised, _ = driving()
    slow = NavigatorConfig(linear_speed=0.2)
    supervised.configure(slow, TIMING)
    assert supervised.config == slow and supervised.goal == AHEAD
    output = supervised.on_timer(at(0.05)).output
    assert output is not None and output.result is not None
    assert 0.0 <= output.command.v <= 0.2


def test_timing_from_parameters_never_grows_stale_without_timeouts() -> None:
    assert SupervisorTiming.from_parameters({"control_frequency": 0.0}) == SupervisorTiming(
        0.0, math.inf, math.inf
    )
    assert SupervisorTiming.from_parameters(
        {"control_frequency": 20, "odom_timeout": 0.5, "scan_timeout": 1.0, "other": "x"}
    ) == SupervisorTiming(20.0, 0.5, 1.0, 0.3)
    with pytest.raises(TypeError, match="odom_timeout = 'soon'"):
        SupervisorTiming.from_parameters({"odom_timeout": "soon"})


# ------------------------------------------------------------------ scans
def planning(
    timing: SupervisorTiming = TIMING,
) -> tuple[ControlSupervisor, PlanRecordingNavigator]:
    """A supervisor driving to a goal since 0.0 s, and its navigator, nothing planned since."""
    supervised, navigator = counted(timing, navigator=PlanRecordingNavigator)
    assert isinstance(navigator, PlanRecordingNavigator)
    supervised.on_scan(scan(0.0))
    supervised.on_goal(goal(0.0))
    supervised.on_odometry(odometry(0.0))
    navigator.planned.clear()
    return supervised, navigator


def test_a_scan_after_the_odometry_of_its_time_is_planned_on_arrival() -> None:
    supervised, navigator = planning()
    supervised.on_odometry(odometry(0.05, x=0.05))
    assert supervised.on_scan(scan(0.05)) == Response()
    (planned,) = navigator.planned
    assert planned.time == 0.05 and planned.pose == Pose2D(0.05, 0.0, 0.0)
    assert planned.scan is OPEN and planned.goal == AHEAD
    supervised.on_odometry(odometry(0.1, x=0.1))
    assert len(navigator.planned) == 1  # planned once, the step reuses it


def test_a_scan_that_leads_the_odometry_is_planned_on_arrival_forward_along_the_arc() -> None:
    """Odometry at 0.1 s, driving 1 m/s while turning 1 rad/s; a laser on its own clock stamps
    a scan 0.05 s later: planned as it arrives, at the pose 0.05 s ahead along the arc, not
    held for the next odometry (whose answer it would delay)."""
    supervised, navigator = planning()
    supervised.on_odometry(OdometryInput(0.1, Pose2D(1.0, 2.0, 0.5), Velocity(1.0, 1.0), at(0.1)))
    assert supervised.on_scan(scan(0.15, received=at(0.11))) == Response()
    (planned,) = navigator.planned
    ahead = 0.05
    chord = 2.0 * math.sin(0.5 * ahead)  # 2 v / w sin(w dt / 2), v = w = 1
    expected = (
        1.0 + chord * math.cos(0.5 + 0.5 * ahead),
        2.0 + chord * math.sin(0.5 + 0.5 * ahead),
        0.5 + ahead,
    )
    assert (planned.pose.x, planned.pose.y, planned.pose.yaw) == pytest.approx(expected, abs=1e-12)
    assert planned.time == 0.15
    response = supervised.on_odometry(
        OdometryInput(0.2, Pose2D(1.1, 2.05, 0.6), Velocity(1.0, 1.0), at(0.2))
    )
    assert len(navigator.planned) == 1  # the step reuses it
    assert response.output is not None and response.output.answered.scan == 0.15


def test_a_scan_before_any_odometry_is_planned_with_the_first() -> None:
    supervised, navigator = counted(navigator=PlanRecordingNavigator)
    assert isinstance(navigator, PlanRecordingNavigator)
    supervised.on_goal(goal(0.0))
    supervised.on_scan(scan(0.05))
    assert navigator.planned == []  # no pose to place it from yet
    supervised.on_odometry(odometry(0.1, x=0.1))
    (planned,) = navigator.planned
    assert planned.pose == Pose2D(0.1, 0.0, 0.0) and planned.time == 0.05  # at rest


def test_a_late_scan_is_planned_where_the_robot_was_when_it_was_taken() -> None:
    """Odometry at 0.1 s, driving 1 m/s while turning 1 rad/s; the scan of 0.05 s arrives after
    it: planned at the pose 0.05 s back along the arc, not at the latest pose."""
    supervised, navigator = planning()
    supervised.on_odometry(OdometryInput(0.1, Pose2D(1.0, 2.0, 0.5), Velocity(1.0, 1.0), at(0.1)))
    supervised.on_scan(scan(0.05))
    (planned,) = navigator.planned
    back = -0.05
    chord = 2.0 * math.sin(0.5 * back)  # 2 v / w sin(w dt / 2), v = w = 1
    expected = (
        1.0 + chord * math.cos(0.5 + 0.5 * back),
        2.0 + chord * math.sin(0.5 + 0.5 * back),
        0.5 + back,
    )
    assert (planned.pose.x, planned.pose.y, planned.pose.yaw) == pytest.approx(expected, abs=1e-12)
    assert planned.time == 0.05


def test_a_scan_lagging_beyond_the_limit_is_placed_at_the_latest_pose_and_said() -> None:
    """A laser clock 1 s behind the odometry's: moving the pose back 1 s along the arc would
    be a guess, so the scan is placed at the latest pose, and a notice names the lag."""
    supervised, navigator = planning(SupervisorTiming())  # no timeouts: nothing grows stale
    latest = Pose2D(0.5, 0.2, 0.5)
    supervised.on_odometry(OdometryInput(1.1, latest, Velocity(1.0, 1.0), at(1.1)))
    response = supervised.on_scan(scan(0.1, received=at(1.12)))
    (planned,) = navigator.planned
    assert planned.pose == latest and planned.time == 1.1
    assert response.output is None
    (notice,) = response.notices
    assert notice.kind is NoticeKind.CLOCKS and "1.000 s before" in notice.message


def test_a_scan_leading_beyond_the_limit_is_placed_at_the_latest_pose_and_said() -> None:
    """A laser clock 1 s ahead of the odometry's: the same, the notice names the lead."""
    supervised, navigator = planning()
    latest = Pose2D(0.5, 0.2, 0.5)
    supervised.on_odometry(OdometryInput(0.1, latest, Velocity(1.0, 1.0), at(0.1)))
    response = supervised.on_scan(scan(1.1, received=at(0.12)))
    (planned,) = navigator.planned
    assert planned.pose == latest and planned.time == 0.1
    (notice,) = response.notices
    assert notice.kind is NoticeKind.CLOCKS and notice.cause == "scan lead"
    assert "1.000 s after the latest odometry" in notice.message
    following = supervised.on_odometry(OdometryInput(0.15, latest, Velocity(1.0, 1.0), at(0.15)))
    assert following.output is not None and following.output.state is not NavState.STALE
    assert len(navigator.planned) == 1


def test_no_plan_without_a_goal() -> None:
    supervised, navigator = counted(navigator=PlanRecordingNavigator)
    assert isinstance(navigator, PlanRecordingNavigator)
    supervised.on_odometry(odometry(0.0))
    supervised.on_scan(scan(0.0))
    assert navigator.planned == []


def test_a_navigator_failing_on_a_scan_stops_the_robot_and_fails_the_goal() -> None:
    supervised = supervisor(navigator=PlanRaisingNavigator)
    supervised.on_scan(scan(0.0))  # before any odometry: planned when the first arrives
    supervised.on_goal(goal(0.0))
    response = supervised.on_odometry(odometry(0.0))
    assert response.output is not None
    assert response.output.command == STOP and response.output.state is NavState.FAILED
    assert response.output.trigger is Trigger.ODOMETRY
    assert causes(response) == ["ValueError"]
    assert supervised.goal is None
    supervised.on_goal(goal(0.1))
    supervised.on_odometry(odometry(0.1))
    response = supervised.on_scan(scan(0.1))  # after its odometry: planned on arrival
    assert response.output is not None and response.output.trigger is Trigger.SCAN
    assert response.output.command == STOP and response.output.state is NavState.FAILED


def test_a_run_under_the_supervised_controller_is_the_navigators_own_bit_for_bit() -> None:
    """SupervisedController gives each step's new scan with its odometry (the ROS-free loop
    works the scan out at the step's pose), so with fresh inputs the run is the navigator's."""
    world = world_from_dict(
        {
            "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.2},
            "goal": {"x": 4.0, "y": 0.5},
            "laser": {"beams": 90, "fov": 6.28, "range_min": 0.05, "range_max": 5.0, "rate": 10.0},
            "timeout": 30.0,
            "obstacles": [{"type": "circle", "x": 2.0, "y": 0.3, "radius": 0.5}],
        }
    )
    alone = run_episode(world, Navigator(CONFIG))
    supervised = run_episode(world, SupervisedController(CONFIG, SupervisorTiming()))
    assert alone.success and alone.path_length > 3.0
    assert supervised.time == alone.time
    for field in ("t", "x", "y", "yaw", "v", "w"):
        np.testing.assert_array_equal(
            getattr(supervised.trajectory, field), getattr(alone.trajectory, field)
        )


TF_TIMING = SupervisorTiming(
    control_frequency=0.0, odom_timeout=0.5, scan_timeout=0.5, transform_timeout=0.3
)


def test_a_transform_missing_beyond_its_timeout_stops_the_robot_naming_the_pair() -> None:
    supervised = supervisor(TF_TIMING)
    supervised.on_scan(scan(0.0))
    supervised.on_goal(goal(0.0))
    supervised.on_odometry(odometry(0.0))
    reason = "no transform odom <- map: frame map does not exist"
    supervised.on_transform("odom <- map", reason, at(0.1))
    supervised.on_scan(scan(0.2))
    still = supervised.on_odometry(odometry(0.2)).output
    assert still is not None and still.state is not NavState.STALE  # within transform_timeout
    supervised.on_transform("odom <- map", reason, at(0.3))  # the first time it went missing counts
    supervised.on_scan(scan(0.45))
    stopped = supervised.on_odometry(odometry(0.45)).output
    assert stopped is not None and stopped.state is NavState.STALE and stopped.command == STOP
    assert stopped.reason == reason
    supervised.on_transform("odom <- map", None, at(0.5))
    supervised.on_scan(scan(0.5))
    resumed = supervised.on_odometry(odometry(0.5))
    assert causes(resumed) == ["resumed"]
    assert resumed.output is not None and resumed.output.state is not NavState.STALE


def test_stale_scans_name_the_mount_transform_that_refused_them() -> None:
    supervised = supervisor(TF_TIMING)
    supervised.on_scan(scan(0.0))
    supervised.on_goal(goal(0.0))
    supervised.on_odometry(odometry(0.0))
    reason = "transform base_link <- laser refused: laser tilted 0.300 rad"
    supervised.on_transform("base_link <- laser", reason, at(0.25))  # scans refused from here
    stopped = supervised.on_odometry(odometry(0.52)).output
    assert stopped is not None and stopped.state is NavState.STALE
    assert stopped.reason == reason  # not "scan 0.52 s old": why it is old


def test_a_robot_stale_for_one_input_then_another_says_the_new_cause_once() -> None:
    supervised = supervisor(TF_TIMING)
    supervised.on_goal(goal(0.0))
    first = supervised.on_timer(at(0.05)).output
    assert first is not None and first.reason == "no odometry received yet"
    reason = "no transform base_footprint <- base_link: frame base_footprint does not exist"
    supervised.on_transform("base_footprint <- base_link", reason, at(0.1))
    supervised.on_refused(InputKind.SCAN, reason, at(0.1))
    moved = supervised.on_odometry(odometry(0.5))
    assert moved.output is not None and moved.output.state is NavState.STALE
    assert not moved.output.state_changed and moved.output.reason == reason
    assert [(n.kind, n.message) for n in moved.notices] == [
        (NoticeKind.STALE, f"STALE: {reason}; robot still stopped")
    ]
    assert supervised.on_odometry(odometry(0.6)).notices == ()  # the same cause: said once


def test_a_goal_waiting_for_its_transform_preempts_holds_the_robot_and_is_pursued_once_placed() -> (
    None
):
    supervised, navigator = counted(TF_TIMING)
    supervised.on_scan(scan(0.0))
    supervised.on_goal(goal(0.0))
    supervised.on_odometry(odometry(0.0))
    waiting = GoalInput(0.1, None, at(0.1))
    supervised.on_transform("odom <- map", "no transform odom <- map: not yet", at(0.1), True)
    held = supervised.on_goal(waiting)
    assert navigator.resets == 1 and supervised.goal is None and supervised.has_goal
    supervised.on_scan(scan(0.2))
    output = supervised.on_odometry(odometry(0.2)).output
    assert output is not None and output.command == STOP and output.state is NavState.IDLE
    assert output.reason == "goal waits for transform odom <- map" and held.output is None
    supervised.on_scan(scan(0.5))
    stale = supervised.on_odometry(odometry(0.5)).output
    assert stale is not None and stale.state is NavState.STALE
    assert stale.reason == "no transform odom <- map: not yet"
    supervised.on_transform("odom <- map", None, at(0.55))
    placed = supervised.on_goal(GoalInput(0.1, Goal(3.0, 1.0), at(0.55)))
    assert causes(placed) == ["new"]
    driven = supervised.on_odometry(odometry(0.6))
    assert causes(driven) == ["resumed"] and driven.output is not None
    assert driven.output.state is not NavState.STALE and supervised.goal == Goal(3.0, 1.0)


def test_a_relocated_goal_is_pursued_where_it_is_now_without_a_goal_notice() -> None:
    supervised, _ = driving()
    supervised.on_goal_relocated(Goal(5.0, 0.2))
    assert supervised.goal == Goal(5.0, 0.2)
    response = supervised.on_odometry(odometry(0.1))
    assert causes(response) == [] and response.output is not None
    assert response.output.answered.goal == 0.0  # the goal message it answers is the same
