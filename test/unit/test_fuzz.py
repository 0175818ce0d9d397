"""Fuzzing: arbitrary messages through the conversions, arbitrary observations to the navigator.

The conversions must turn any message into core values that are finite and in range, or refuse
it with ConversionError (never another exception). The navigator must answer any observation
the conversions can produce (any finite velocity, poses and goals up to MAX_COORDINATE, scans of
any REP-117 ranges, time that stalls, jumps or goes back), under any configuration its parameter
table allows, with a finite command within the limits, and never raise.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import Navigator
from pronav_core.types import (
    LASER_AT_ORIGIN,
    STOP,
    Goal,
    NavState,
    Observation,
    Pose2D,
    Scan,
    Velocity,
)
from pronav_ros import conversions
from pronav_ros.conversions import MAX_COORDINATE, MAX_SCAN_BEAMS, ConversionError

FUZZ = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
STEP_FUZZ = settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def mostly(usual: st.SearchStrategy[Any], odd: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    """`usual` three times in four, else `odd`: most runs get far enough to matter."""
    return st.integers(0, 3).flatmap(lambda pick: usual if pick else odd)


any_double = st.floats(allow_nan=True, allow_infinity=True)
any_single = st.floats(allow_nan=True, allow_infinity=True, width=32)
finite_double = st.floats(allow_nan=False, allow_infinity=False)
plausible = st.floats(-10.0, 10.0)
coordinate = mostly(plausible, st.floats(-MAX_COORDINATE, MAX_COORDINATE))
frames = mostly(st.just("odom"), st.sampled_from(["map", "", "odom "]))


# ----------------------------------------------------------------------------- messages
@st.composite
def odometry_messages(draw: st.DrawFn) -> Odometry:
    value = mostly(plausible, any_double)
    message = Odometry()
    message.header.frame_id = draw(frames)
    position = message.pose.pose.position
    position.x, position.y, position.z = draw(value), draw(value), draw(value)
    orientation = message.pose.pose.orientation
    if draw(st.booleans()):  # a unit quaternion, maybe off by float32 rounding
        yaw, tilt = draw(st.floats(-10.0, 10.0)), draw(st.floats(0.0, 0.02))
        norm = draw(st.floats(0.98, 1.02))
        orientation.x, orientation.y = norm * tilt, 0.0
        orientation.z = norm * math.sin(yaw / 2) * math.sqrt(1 - tilt**2)
        orientation.w = norm * math.cos(yaw / 2) * math.sqrt(1 - tilt**2)
    else:
        orientation.x, orientation.y = draw(value), draw(value)
        orientation.z, orientation.w = draw(value), draw(value)
    message.twist.twist.linear.x = draw(value)
    message.twist.twist.angular.z = draw(value)
    return message


@st.composite
def laser_scans(draw: st.DrawFn) -> LaserScan:
    """Half the time a consistent geometry (so that conversion succeeds and ranges are what is
    fuzzed), else any float32 in every field."""
    count = draw(st.integers(0, 400))
    if draw(st.booleans()):
        angle_min = draw(st.floats(-4.0, 4.0))
        increment = draw(st.floats(1e-4, 0.1))
        angle_max = angle_min + increment * (count - 1)
        range_min = draw(st.floats(0.0, 1.0))
        range_max = range_min + draw(st.floats(0.1, 100.0))
    else:
        angle_min, angle_max, increment = draw(any_single), draw(any_single), draw(any_single)
        range_min, range_max = draw(any_single), draw(any_single)
    scan = LaserScan(
        angle_min=float(np.float32(angle_min)),
        angle_max=float(np.float32(angle_max)),
        angle_increment=float(np.float32(increment)),
        range_min=float(np.float32(range_min)),
        range_max=float(np.float32(range_max)),
    )
    scan.ranges = draw(
        st.lists(st.one_of(any_single, st.floats(0.0, 20.0)), min_size=count, max_size=count)
    )
    return scan


@st.composite
def goal_messages(draw: st.DrawFn) -> PoseStamped:
    message = PoseStamped()
    message.header.frame_id = draw(frames)
    value = mostly(plausible, any_double)
    message.pose.position.x, message.pose.position.y = draw(value), draw(value)
    message.pose.orientation.w = draw(value)
    return message


@FUZZ
@given(odometry_messages())
def test_odometry_becomes_a_finite_planar_state_or_is_refused(message: Odometry) -> None:
    try:
        pose, velocity = conversions.odometry_to_state(message, "odom")
    except ConversionError as error:
        assert error.cause and str(error)
        return
    assert message.header.frame_id == "odom"
    assert all(math.isfinite(value) for value in (pose.x, pose.y, pose.yaw, velocity.v, velocity.w))
    assert abs(pose.x) <= MAX_COORDINATE and abs(pose.y) <= MAX_COORDINATE
    assert -math.pi <= pose.yaw <= math.pi


@FUZZ
@given(laser_scans())
def test_a_scan_becomes_a_consistent_core_scan_or_is_refused(message: LaserScan) -> None:
    try:
        scan = conversions.scan_to_core(message)
    except ConversionError as error:
        assert error.cause and str(error)
        return
    assert all(
        math.isfinite(value)
        for value in (scan.angle_min, scan.angle_increment, scan.range_min, scan.range_max)
    )
    assert scan.angle_increment > 0.0 and 0.0 <= scan.range_min < scan.range_max
    assert 1 <= scan.ranges.size <= MAX_SCAN_BEAMS and scan.ranges.size == len(message.ranges)
    assert np.all(np.isfinite(scan.angles))
    usable = np.isinf(scan.ranges) | (
        (scan.ranges >= scan.range_min) & (scan.ranges <= scan.range_max)
    )
    assert usable.any()


@FUZZ
@given(goal_messages())
def test_a_goal_becomes_a_finite_place_in_the_odometry_frame_or_is_refused(
    message: PoseStamped,
) -> None:
    try:
        goal = conversions.goal_from_pose(message, "odom")
    except ConversionError as error:
        assert error.cause and str(error)
        return
    assert message.header.frame_id == "odom"
    assert math.isfinite(goal.x) and math.isfinite(goal.y)
    assert max(abs(goal.x), abs(goal.y)) <= MAX_COORDINATE


# ---------------------------------------------------------------------------- navigator
def _field_strategy(item: dataclasses.Field[Any]) -> st.SearchStrategy[Any]:
    metadata = item.metadata
    if metadata["choices"]:
        return st.sampled_from(metadata["choices"])
    default = item.default
    if isinstance(default, bool):
        return st.booleans()
    low, high = metadata["minimum"], metadata["maximum"]
    if isinstance(default, int) and not isinstance(default, bool):
        return st.integers(int(low), int(high))
    return st.one_of(st.just(float(default)), st.floats(float(low), float(high)))


configs = st.builds(
    NavigatorConfig,
    **{item.name: _field_strategy(item) for item in dataclasses.fields(NavigatorConfig)},
)


@st.composite
def core_scans(draw: st.DrawFn) -> Scan:
    """What scan_to_core can hand over: finite geometry, any float32 ranges."""
    count = draw(st.integers(1, 400))
    ranges = draw(
        st.lists(
            mostly(st.one_of(st.just(math.inf), st.floats(0.0, 5.0)), any_single),
            min_size=count,
            max_size=count,
        )
    )
    if draw(st.booleans()):  # open space but for one arc of returns
        start = draw(st.integers(0, count - 1))
        ranges = [math.inf] * start + ranges[start : start + count // 8] + [math.inf] * count
        ranges = ranges[:count]
    range_min = draw(st.floats(0.0, 1.0))
    mount = draw(
        mostly(
            st.just(LASER_AT_ORIGIN),
            st.builds(  # a mount anywhere within 10 m of the robot, facing anywhere
                Pose2D, st.floats(-10.0, 10.0), st.floats(-10.0, 10.0), st.floats(-math.pi, math.pi)
            ),
        )
    )
    return Scan(
        angle_min=draw(mostly(st.floats(-4.0, 4.0), st.floats(-1e6, 1e6))),
        angle_increment=draw(mostly(st.floats(1e-3, 0.1), st.floats(1e-9, 1e3))),
        range_min=range_min,
        range_max=range_min + draw(mostly(st.floats(1.0, 30.0), st.floats(0.01, 1e4))),
        ranges=np.asarray(ranges, dtype=np.float64),
        mount=mount,
    )


@st.composite
def observation_sequences(draw: st.DrawFn) -> list[tuple[Observation | None, Observation]]:
    """A run of 1-12 steps; each value may change between steps (time may stall, jump ahead or
    go back; the pose may jump; the goal may move, change or disappear). With each step, the
    observation a new scan was planned with first, if any: taken at the last pose, a little
    earlier, as the node plans a scan on arrival."""
    time = draw(st.floats(-1e6, 1e6))
    goals = mostly(st.builds(Goal, coordinate, coordinate), st.none())
    scans = mostly(core_scans(), st.none())
    goal, scan = draw(goals), draw(scans)
    pose = Pose2D(draw(coordinate), draw(coordinate), draw(st.floats(-math.pi, math.pi)))
    observations: list[tuple[Observation | None, Observation]] = []
    for _ in range(draw(st.integers(1, 12))):
        scanned_at, scanned_time = pose, time
        time += draw(
            mostly(
                st.floats(0.0, 0.2),
                st.one_of(st.just(0.0), st.floats(-100.0, 0.0), st.floats(0.0, 1e4)),
            )
        )
        change = draw(st.integers(0, 5))
        if change == 0:  # anywhere, any heading
            pose = Pose2D(draw(coordinate), draw(coordinate), draw(st.floats(-math.pi, math.pi)))
        elif goal is not None and change <= 3:  # a small move, facing about toward the goal
            toward = math.atan2(goal.y - pose.y, goal.x - pose.x)
            pose = Pose2D(
                pose.x + draw(st.floats(-0.1, 0.1)),
                pose.y + draw(st.floats(-0.1, 0.1)),
                math.remainder(toward + draw(st.floats(-0.4, 0.4)), 2 * math.pi),
            )
        if draw(st.integers(0, 3)) == 0:
            goal = draw(goals)
        new_scan = draw(st.integers(0, 3)) == 0
        if new_scan:
            scan = draw(scans)
        velocity = Velocity(
            draw(mostly(plausible, finite_double)), draw(mostly(plausible, finite_double))
        )
        planned = (
            Observation(scanned_time, scanned_at, velocity, goal, scan)
            if (new_scan and draw(st.booleans()))
            else None
        )
        observations.append((planned, Observation(time, pose, velocity, goal, scan)))
    return observations


@STEP_FUZZ
@given(configs, observation_sequences())
def test_the_navigator_answers_anything_with_a_finite_command_within_its_limits(
    config: NavigatorConfig, observations: list[tuple[Observation | None, Observation]]
) -> None:
    navigator = Navigator(config)
    for index, (planned, observation) in enumerate(observations):
        if planned is not None:
            navigator.observe_scan(planned)
        result = navigator.step(observation)
        command = result.command
        where = f"step {index}: {observation.pose}, goal {observation.goal}: {result}"
        assert math.isfinite(command.v) and math.isfinite(command.w), where
        assert 0.0 <= command.v <= config.linear_speed, where
        assert abs(command.w) <= config.max_angular_speed, where
        assert isinstance(result.state, NavState) and result.state is not NavState.STALE, where
        if result.state in (NavState.IDLE, NavState.REACHED, NavState.FAILED):
            assert command == STOP, where
        if observation.goal is None:
            assert result.state is NavState.IDLE, where
        plan = np.asarray(result.plan)
        assert plan.ndim == 2 and plan.shape[1] == 2 and np.all(np.isfinite(plan)), where
        assert all(isinstance(value, float | str) for value in result.diagnostics.values())
