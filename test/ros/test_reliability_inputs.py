"""Bad input over real DDS: the `controller` node in its own process, the test process its robot.

The probe plays a robot standing at the origin facing +x: it publishes odometry and a 360-beam
scan at 50 Hz, sends goals, and records cmd_vel, ~/state and ~/diagnostics (whose `range`
tells which goal the node pursues: the robot stands at the origin); the node's log (its
stdout and stderr) is counted line by line. Each test runs one node through a sequence of cases
(a bad scan, then the next, ...); after each case the inputs are made good again and the robot
must drive again before the next case starts, so a case cannot hide behind the previous one.

In every case: the node keeps running, every command is a safe unicycle command (finite,
0 <= v <= linear_speed, |w| <= max_angular_speed), the cause is logged once (not once per
message), and ~/state says what happened (STALE and a zero Twist when a refused input leaves
the node without a fresh one; the navigation state otherwise).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.msg import ParameterValue as ParameterValueMsg
from rcl_interfaces.srv import SetParameters
from rclpy.qos import qos_profile_sensor_data
from reliability_rig import DRIVING, Arrivals, first_index, log_count, unsafe_commands
from ros_probe import LATCHED, NodeProcess, Probe, executable, ros_arguments
from sensor_msgs.msg import LaserScan
from standing_robot import is_zero
from std_msgs.msg import String

from pronav_core.navigation.config import NavigatorConfig
from pronav_ros.controller_node import GOAL_LOG_PERIOD
from pronav_ros.controller_params import NODE_NAME, controller_parameter_specs
from pronav_ros.conversions import MAX_COORDINATE, MAX_SCAN_BEAMS
from pronav_ros.diagnostics import diagnostics_values
from pronav_ros.parameters import ParameterSpec

pytestmark = pytest.mark.dds

WAIT = 20.0  # wall seconds: bound on every wait, never asserted on
INPUT_TIMEOUT = 0.3  # odom_timeout and scan_timeout of the node under test (s)
LINGER = 2.0 * INPUT_TIMEOUT  # how long a case keeps its input up after its effect showed
DEFAULTS = NavigatorConfig()
LIMITS = (DEFAULTS.linear_speed, DEFAULTS.max_angular_speed)
BEAMS = 360
INCREMENT = 2.0 * math.pi / BEAMS
ANGLES = -math.pi + INCREMENT * np.arange(BEAMS)
GOAL = (5.0, 0.0)
STATE_TOPIC = f"/{NODE_NAME}/state"
DIAGNOSTICS_TOPIC = f"/{NODE_NAME}/diagnostics"
REFUSED = "message refused"


# ------------------------------------------------------------------------------ messages
def laser_scan(
    ranges: list[float] | np.ndarray,
    angle_min: float = -math.pi,
    increment: float = INCREMENT,
    angle_max: float | None = None,
    range_min: float = 0.05,
    range_max: float = 10.0,
) -> LaserScan:
    values = [float(r) for r in ranges]
    if angle_max is None:
        angle_max = angle_min + increment * (len(values) - 1)
    scan = LaserScan(
        angle_min=angle_min,
        angle_max=angle_max,
        angle_increment=increment,
        range_min=range_min,
        range_max=range_max,
    )
    scan.ranges = values
    scan.header.frame_id = "base_link"
    return scan


def clear_ranges(count: int = BEAMS) -> np.ndarray:
    return np.full(count, math.inf)


def ranges_to_circle(
    centre: tuple[float, float], radius: float, angles: np.ndarray = ANGLES
) -> np.ndarray:
    """The exact ranges of beams from the origin to a disc (+inf where they miss it)."""
    along = np.cos(angles) * centre[0] + np.sin(angles) * centre[1]
    discriminant = along**2 - (centre[0] ** 2 + centre[1] ** 2 - radius**2)
    hit = (discriminant >= 0.0) & (along > 0.0)
    return np.where(hit, along - np.sqrt(np.maximum(discriminant, 0.0)), math.inf)


def odometry(
    x: float = 0.0,
    y: float = 0.0,
    frame: str = "odom",
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
) -> Odometry:
    message = Odometry()
    message.header.frame_id = frame
    message.child_frame_id = "base_link"
    message.pose.pose.position.x = x
    message.pose.pose.position.y = y
    orientation = message.pose.pose.orientation
    orientation.x, orientation.y, orientation.z, orientation.w = quaternion
    return message


def shifted(stamp: Time, seconds: float) -> Time:
    nanoseconds = stamp.sec * 1_000_000_000 + stamp.nanosec + round(seconds * 1e9)
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


OdometrySource = Callable[[int, Time], Odometry]
ScanSource = Callable[[int, Time], LaserScan]


def good_odometry(tick: int, stamp: Time) -> Odometry:
    del tick
    message = odometry()
    message.header.stamp = stamp
    return message


def fixed_scan(scan: LaserScan) -> ScanSource:
    def source(tick: int, stamp: Time) -> LaserScan:
        del tick
        scan.header.stamp = stamp
        return scan

    return source


def fixed_odometry(message: Odometry) -> OdometrySource:
    def source(tick: int, stamp: Time) -> Odometry:
        del tick
        message.header.stamp = stamp
        return message

    return source


# --------------------------------------------------------------------------------- bench
@dataclass(frozen=True)
class Mark:
    """Where a case started in each record."""

    name: str
    commands: int
    states: int
    log_lines: int
    time: float


class Bench:
    """The controller process and the probe standing in for its robot."""

    def __init__(self, probe: Probe, controller: NodeProcess) -> None:
        self.probe = probe
        self.controller = controller
        self.commands: Arrivals[Twist] = Arrivals(probe, Twist, "cmd_vel")
        self.states: Arrivals[String] = Arrivals(probe, String, STATE_TOPIC, LATCHED)
        self.diagnostics: Arrivals[DiagnosticArray] = Arrivals(
            probe, DiagnosticArray, DIAGNOSTICS_TOPIC
        )
        self.odom_pub = probe.publisher(Odometry, "odom")
        self.scan_pub = probe.publisher(LaserScan, "scan", qos_profile_sensor_data)
        self.goal_pub = probe.publisher(PoseStamped, "goal_pose")
        self.odometry_source: OdometrySource = good_odometry
        self.scan_source: ScanSource = fixed_scan(laser_scan(clear_ranges()))
        self.tick = 0
        probe.node.create_timer(0.02, self._publish)
        assert probe.wait_for_subscribers([self.odom_pub, self.scan_pub, self.goal_pub]), (
            controller.log()
        )
        assert probe.spin_until(lambda: self.states.last is not None, WAIT), controller.log()

    def _publish(self) -> None:
        stamp = self.probe.node.get_clock().now().to_msg()
        self.tick += 1
        self.odom_pub.publish(self.odometry_source(self.tick, stamp))
        self.scan_pub.publish(self.scan_source(self.tick, stamp))

    # -- inputs
    def goal(self, x: float, y: float, frame: str = "odom") -> PoseStamped:
        message = PoseStamped()
        message.header.frame_id = frame
        message.header.stamp = self.probe.node.get_clock().now().to_msg()
        message.pose.position.x = x
        message.pose.position.y = y
        message.pose.orientation.w = 1.0
        return message

    def send_goal(self, x: float, y: float, frame: str = "odom") -> None:
        self.goal_pub.publish(self.goal(x, y, frame))

    def burst(self, goals: list[PoseStamped], seconds: float) -> float:
        """Publish `goals` evenly over `seconds` (the probe keeps spinning: odometry and scans
        keep coming); the wall time it took."""
        started = time.monotonic()
        for index, goal in enumerate(goals):
            self.goal_pub.publish(goal)
            pause = started + seconds * (index + 1) / len(goals)
            while time.monotonic() < pause:
                self.probe.executor.spin_once(timeout_sec=0.0)
        return time.monotonic() - started

    def restore(self) -> None:
        self.odometry_source = good_odometry
        self.scan_source = fixed_scan(laser_scan(clear_ranges()))

    # -- what the node did
    @property
    def state(self) -> str | None:
        last = self.states.last
        return None if last is None else last.data

    def pursues(self, x: float, y: float) -> bool:
        """The last diagnostics give the range of the goal (x, y) from the robot (origin)."""
        last = self.diagnostics.last
        if last is None:
            return False
        goal_range = diagnostics_values(last).get("range")
        return goal_range is not None and float(goal_range) == pytest.approx(math.hypot(x, y))

    def driving(self) -> bool:
        last = self.commands.last
        return self.state in DRIVING and last is not None and last.linear.x > 0.0

    def wait_driving(self, context: str) -> None:
        assert self.probe.spin_until(self.driving, WAIT), (
            f"{context}: the robot does not drive again: state {self.state}, last command "
            f"{self.commands.last}\n{self.log_tail()}"
        )

    def log_tail(self, lines: int = 15) -> str:
        return "\n".join(self.controller.log().splitlines()[-lines:])

    def log_since(self, mark: Mark) -> list[str]:
        return self.controller.log().splitlines()[mark.log_lines :]

    def states_since(self, mark: Mark) -> list[str]:
        return [state.data for state in self.states.since(mark.states)]

    @contextmanager
    def case(self, name: str, restore: bool = True) -> Iterator[Mark]:
        """A case: its checks run inside; then every command it saw is checked safe and the
        inputs are made good again (unless `restore` is False)."""
        mark = Mark(
            name,
            len(self.commands),
            len(self.states),
            len(self.controller.log().splitlines()),
            time.monotonic(),
        )
        yield mark
        assert self.controller.running(), f"{name}: the node died\n{self.log_tail()}"
        problems = unsafe_commands(self.commands.since(mark.commands), *LIMITS)
        assert not problems, f"{name}: unsafe commands {problems[:5]}"
        if restore:
            self.restore()

    # -- expectations
    def refusals_since(self, mark: Mark, fragment: str) -> list[str]:
        """Refusal lines with `fragment` (not the STALE line, whose reason names the refusal)."""
        return [line for line in self.log_since(mark) if fragment in line and "STALE:" not in line]

    def expect_refused_then_stale(self, mark: Mark, fragment: str, new_cause: bool = True) -> None:
        """The input is refused with `fragment` in one log line (none when the previous case
        had the same cause: logged once per cause), the node goes STALE with a zero Twist, and
        nothing more is logged however long the input keeps coming."""
        name = mark.name
        if new_cause:
            assert self.probe.spin_until(lambda: bool(self.refusals_since(mark, fragment)), WAIT), (
                f"{name}: no log line with {fragment!r}\n{self.log_tail()}"
            )
        assert self.probe.spin_until(
            lambda: self.state == "STALE" and is_zero(self.commands.items[-1].message), WAIT
        ), (
            f"{name}: not STALE with a zero Twist: state {self.state}, "
            f"last command {self.commands.last}\n{self.log_tail()}"
        )
        self.probe.spin_for(LINGER)
        assert self.state == "STALE", f"{name}: state {self.state} with the input still bad"
        lines = self.refusals_since(mark, fragment)
        assert len(lines) == int(new_cause), f"{name}: {fragment!r} logged {lines}"
        stale_lines = [line for line in self.log_since(mark) if "STALE:" in line]
        assert len(stale_lines) == 1, f"{name}: STALE logged {stale_lines}"
        # the refusal is logged once; the STALE lines name the refusal too (their reason)
        refusals = [
            line
            for line in self.controller.log().splitlines()
            if fragment in line and "STALE:" not in line
        ]
        assert len(refusals) == 1, f"{name}: {fragment!r} logged again: {refusals}"

    def expect_keeps_driving(self, mark: Mark, unrefused: bool = True) -> None:
        """The input is taken as valid: the robot keeps driving, never STALE."""
        self.probe.spin_for(LINGER)
        assert self.driving(), (
            f"{mark.name}: state {self.state}, last command {self.commands.last}\n{self.log_tail()}"
        )
        assert "STALE" not in self.states_since(mark), (
            f"{mark.name}: states {self.states_since(mark)}"
        )
        if unrefused:
            refusals = [line for line in self.log_since(mark) if REFUSED in line]
            assert refusals == [], f"{mark.name}: refused {refusals}"


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain, "reliability_probe")
    yield probe
    probe.close()


@pytest.fixture
def bench(probe: Probe, dds_env: dict[str, str], tmp_path: Path) -> Iterator[Bench]:
    parameters = {"odom_timeout": INPUT_TIMEOUT, "scan_timeout": INPUT_TIMEOUT}
    controller = NodeProcess(
        "controller",
        [executable("controller"), *ros_arguments(parameters)],
        dds_env,
        tmp_path / "controller.log",
    )
    try:
        yield Bench(probe, controller)
    finally:
        assert controller.stop() == 0, controller.log()


# --------------------------------------------------------------------------------- scans
def geometry_cases() -> list[tuple[str, LaserScan, str, bool]]:
    """Scans that cannot be trusted: (case, scan, the cause logged, whether it is new)."""
    clear = clear_ranges()
    huge = 5 * MAX_SCAN_BEAMS
    return [
        ("empty scan", laser_scan([], angle_min=0.0, angle_max=0.0), "empty scan", True),
        (
            "fewer ranges than the angles span",
            laser_scan(clear[:100], angle_max=math.pi - INCREMENT),
            "span 360.0 beams",
            True,
        ),
        (
            "more ranges than the angles span (same cause)",
            laser_scan(clear_ranges(720), angle_max=math.pi - INCREMENT),
            "span 360.0 beams",
            False,
        ),
        (
            "angle_increment 0",
            laser_scan(clear, increment=0.0, angle_max=math.pi),
            "angle_increment = 0.0: must not be 0",
            True,
        ),
        (
            "angle_min NaN",
            laser_scan(clear, angle_min=math.nan, angle_max=math.pi),
            "angle_min = nan: not a finite number",
            True,
        ),
        (
            "range_max below range_min",
            laser_scan(clear, range_min=2.0, range_max=1.0),
            "range_max = 1.0: must be > range_min",
            True,
        ),
        (
            f"huge scan ({huge} beams)",
            laser_scan(clear_ranges(huge), increment=2 * math.pi / huge),
            f"more than {MAX_SCAN_BEAMS} beams",
            True,
        ),
        (
            "only NaN ranges (REP-117: invalid)",
            laser_scan(np.full(BEAMS, math.nan)),
            "no usable beam",
            True,
        ),
        (
            "every range above range_max (same cause: nothing usable)",
            laser_scan(np.full(BEAMS, 50.0)),
            "no usable beam",
            False,
        ),
        (
            "in frame 'laser', which TF does not know",
            in_frame(laser_scan(clear), "laser"),
            "scan message refused: no transform base_link <- laser",
            True,
        ),
    ]


def in_frame(scan: LaserScan, frame: str) -> LaserScan:
    scan.header.frame_id = frame
    return scan


def test_scans_that_cannot_be_trusted_are_refused_once_and_stop_the_robot(bench: Bench) -> None:
    bench.send_goal(*GOAL)
    bench.wait_driving("start")
    for name, scan, cause, new_cause in geometry_cases():
        with bench.case(name) as mark:
            bench.scan_source = fixed_scan(scan)
            bench.expect_refused_then_stale(mark, cause, new_cause)
        bench.wait_driving(name)


def test_rep117_ranges_are_taken_as_they_are_meant(bench: Bench) -> None:
    """NaN (invalid) beams and ranges outside [range_min, range_max] are ignored, +inf is
    free space, -inf is an obstacle closer than range_min: the robot does not drive into it."""
    bench.send_goal(*GOAL)
    bench.wait_driving("start")
    ahead = np.abs(ANGLES) <= math.radians(20.0)
    sprinkled = clear_ranges()
    sprinkled[::2] = math.nan
    with bench.case("every other beam NaN, the rest +inf") as mark:
        bench.scan_source = fixed_scan(laser_scan(sprinkled))
        bench.expect_keeps_driving(mark)
    outside = clear_ranges()
    outside[ahead] = 0.01  # below range_min = 0.05: invalid
    outside[~ahead] = 50.0  # above range_max = 10: invalid
    outside[::7] = math.inf
    with bench.case("ranges below range_min ahead, above range_max elsewhere") as mark:
        bench.scan_source = fixed_scan(laser_scan(outside))
        bench.expect_keeps_driving(mark)
    too_close = clear_ranges()
    too_close[ahead] = -math.inf
    with bench.case("-inf ahead (an object closer than range_min)") as mark:
        bench.scan_source = fixed_scan(laser_scan(too_close))
        assert bench.probe.spin_until(
            lambda: bench.commands.last is not None and bench.commands.last.linear.x == 0.0, WAIT
        ), f"{mark.name}: still driving: {bench.commands.last}\n{bench.log_tail()}"
        stopped_at = len(bench.commands)
        bench.probe.spin_for(LINGER)
        forward = [c.linear.x for c in bench.commands.since(stopped_at) if c.linear.x != 0.0]
        assert forward == [], f"{mark.name}: drove toward the object: v = {forward[:5]}"
        assert bench.state == "AVOIDING", f"{mark.name}: state {bench.state}"
        assert "STALE" not in bench.states_since(mark)
    bench.wait_driving("-inf ahead")
    wall = ranges_to_circle(
        (1.2, 0.0), 0.5, -math.pi + 2 * math.pi / MAX_SCAN_BEAMS * np.arange(MAX_SCAN_BEAMS)
    )
    with bench.case(
        f"the longest scan accepted ({MAX_SCAN_BEAMS} beams), an obstacle ahead"
    ) as mark:
        bench.scan_source = fixed_scan(laser_scan(wall, increment=2 * math.pi / MAX_SCAN_BEAMS))
        bench.probe.spin_for(LINGER)
        states = bench.states_since(mark)
        assert "STALE" not in states, f"{mark.name}: the node fell behind: {states}"
        assert bench.state in DRIVING, f"{mark.name}: state {bench.state}"
        assert len(bench.commands) - mark.commands >= 10, f"{mark.name}: too few commands"


# ------------------------------------------------------------------------------ odometry
def test_odometry_that_cannot_be_trusted_is_refused_once_and_stops_the_robot(bench: Bench) -> None:
    bench.send_goal(*GOAL)
    bench.wait_driving("start")
    refused = [
        ("NaN x", odometry(x=math.nan), "odom message refused: pose.position.x = nan"),
        ("+inf y", odometry(y=math.inf), "odom message refused: pose.position.y = inf"),
        (
            "x beyond the coordinate limit",
            odometry(x=10 * MAX_COORDINATE),
            f"beyond {MAX_COORDINATE:g} m",
        ),
        (
            "zero quaternion",
            odometry(quaternion=(0.0, 0.0, 0.0, 0.0)),
            "pose.orientation = (0.0, 0.0, 0.0, 0.0): quaternion norm 0 is not 1",
        ),
        (
            "NaN in the quaternion",
            odometry(quaternion=(0.0, 0.0, math.nan, 1.0)),
            "quaternion with a non-finite component",
        ),
        (
            "frame changes to 'map'",
            odometry(frame="map"),
            "odom message refused: header.frame_id = 'map'",
        ),
    ]
    for name, message, cause in refused:
        with bench.case(name) as mark:
            bench.odometry_source = fixed_odometry(message)
            bench.expect_refused_then_stale(mark, cause)
        bench.wait_driving(name)

    first_tick = bench.tick

    def norm_drifts(tick: int, stamp: Time) -> Odometry:
        scale = 2.5 + 0.001 * (tick - first_tick)  # a broken source: a new norm every message
        message = odometry(quaternion=(0.0, 0.0, 0.0, scale))
        message.header.stamp = stamp
        return message

    with bench.case("non-unit quaternion, its norm changing in every message") as mark:
        bench.odometry_source = norm_drifts
        bench.expect_refused_then_stale(mark, "quaternion norm 2.5")
    bench.wait_driving("non-unit quaternion")

    def frame_alternates(tick: int, stamp: Time) -> Odometry:
        message = odometry(frame="odom" if tick % 2 else "odom_other")
        message.header.stamp = stamp
        return message

    with bench.case(
        "two sources: every other message in another frame (same cause as 'map')"
    ) as mark:
        bench.odometry_source = frame_alternates
        bench.expect_keeps_driving(mark, unrefused=False)
        frame_lines = log_count(bench.controller, "odometry must be in odom_frame 'odom'")
        named_by_stale = log_count(bench.controller, "STALE: odometry refused: header.frame_id")
        assert frame_lines - named_by_stale == 1, f"{mark.name}: {bench.log_tail()}"


def test_odometry_time_going_back_and_pose_jumps_restart_the_law_once(bench: Bench) -> None:
    bench.send_goal(*GOAL)
    bench.wait_driving("start")

    def clock(offset: Callable[[int], float]) -> OdometrySource:
        def source(tick: int, stamp: Time) -> Odometry:
            message = odometry()
            message.header.stamp = shifted(stamp, offset(tick))
            return message

        return source

    def lines(mark: Mark, fragment: str) -> list[str]:
        return [line for line in bench.log_since(mark) if fragment in line]

    back, ahead = "odometry time went back", "odometry time jumped"
    with bench.case("time goes back 100 s and runs on (simulator reset)", restore=False) as mark:
        bench.odometry_source = clock(lambda tick: -100.0)
        bench.expect_keeps_driving(mark)
        assert len(lines(mark, back)) == 1, lines(mark, back) or bench.log_tail()
    with bench.case("time jumps 100 s ahead (a clock set forward)") as mark:
        bench.odometry_source = good_odometry
        bench.expect_keeps_driving(mark)
        assert len(lines(mark, ahead)) == 1, lines(mark, ahead) or bench.log_tail()
        assert lines(mark, back) == []
    with bench.case("two clocks: time back and ahead in every other message") as mark:
        bench.odometry_source = clock(lambda tick: -100.0 * (tick % 2))
        bench.probe.spin_for(LINGER)
        assert lines(mark, back) == [] and lines(mark, ahead) == [], (
            f"{mark.name}: logged again within REJECTION_LOG_PERIOD: {bench.log_since(mark)}"
        )
        assert "STALE" not in bench.states_since(mark), bench.states_since(mark)
    bench.wait_driving("two clocks")

    with bench.case("the pose jumps 3 m (odom must be continuous, REP-105)") as mark:
        bench.odometry_source = fixed_odometry(odometry(x=3.0))
        bench.expect_keeps_driving(mark)
        jumps = lines(mark, "odometry jumped")
        assert len(jumps) == 1, f"{mark.name}: {jumps or bench.log_tail()}"
        assert bench.pursues(GOAL[0] - 3.0, 0.0), f"{mark.name}: {bench.diagnostics.last}"


# --------------------------------------------------------------------------------- goals
def expect_held_then_stale_for_map(bench: Bench, mark: Mark) -> None:
    """A goal TF cannot place: zero Twist from its arrival (the goal before it preempted), STALE
    after transform_timeout naming the frame pair, logged once."""
    probe = bench.probe
    assert probe.spin_until(
        lambda: bench.state == "STALE" and is_zero(bench.commands.items[-1].message), WAIT
    ), f"{mark.name}: state {bench.state}\n{bench.log_tail()}"
    probe.spin_for(LINGER)
    since = bench.commands.since(mark.commands)
    held = first_index(since, is_zero)  # commands answered before the goal came may drive
    assert held is not None and all(is_zero(c) for c in since[held:]), f"{mark.name}: drove on"
    stale = [line for line in bench.log_since(mark) if "STALE:" in line]
    assert len(stale) == 1 and "no transform odom <- map" in stale[0], stale
    assert bench.state == "STALE"


@pytest.mark.wall_clock
def test_goals_that_cannot_be_pursued_are_refused_and_odd_goals_end_safely(bench: Bench) -> None:
    probe = bench.probe
    with bench.case("a NaN goal, 300 times in 0.6 s") as mark:
        bench.burst([bench.goal(math.nan, 0.0)] * 300, 0.6)
        assert probe.spin_until(
            lambda: (
                log_count(bench.controller, "goal_pose message refused: pose.position.x = nan") > 0
            ),
            WAIT,
        )
        probe.spin_for(LINGER)
        assert log_count(bench.controller, "pose.position.x = nan") == 1, bench.log_tail()
        assert bench.state == "IDLE" and bench.commands.since(mark.commands) == []
    refused = [
        ("an infinite goal", (0.0, math.inf, "odom"), "pose.position.y = inf"),
        (
            "a goal beyond the coordinate limit",
            (2 * MAX_COORDINATE, 0.0, "odom"),
            f"beyond {MAX_COORDINATE:g} m",
        ),
    ]
    for name, (x, y, frame), cause in refused:
        with bench.case(name) as mark:
            bench.send_goal(x, y, frame)
            assert probe.spin_until(lambda c=cause: log_count(bench.controller, c) > 0, WAIT), (
                f"{name}: {bench.log_tail()}"
            )
            probe.spin_for(LINGER)
            assert log_count(bench.controller, cause) == 1
            assert bench.state == "IDLE", f"{name}: state {bench.state}"
            assert bench.commands.since(mark.commands) == [], f"{name}: commands sent"

    waiting = "goal_pose in 'map' waits for its transform"
    with bench.case("a goal in 'map' with no map -> odom (no localization)") as mark:
        bench.send_goal(*GOAL, "map")
        expect_held_then_stale_for_map(bench, mark)
        assert log_count(bench.controller, waiting) == 1, bench.log_tail()

    far = 0.9 * MAX_COORDINATE
    with bench.case(f"a goal {far:g} m away") as mark:
        bench.send_goal(far, 0.0)
        bench.wait_driving(mark.name)
        bench.expect_keeps_driving(mark)
    with bench.case("a goal in 'map' while driving (same cause: not logged again)") as mark:
        bench.send_goal(*GOAL, "map")
        expect_held_then_stale_for_map(bench, mark)
        assert log_count(bench.controller, waiting) == 1, bench.log_tail()

    with bench.case("a goal at the robot") as mark:
        bench.send_goal(0.0, 0.0)
        assert probe.spin_until(lambda: bench.state == "REACHED", WAIT), bench.log_tail()
        assert probe.spin_until(lambda: is_zero(bench.commands.items[-1].message), WAIT)
        probe.spin_for(LINGER)
        assert [line for line in bench.log_since(mark) if "REACHED" in line] != []
        assert bench.state == "REACHED" and is_zero(bench.commands.items[-1].message)

    progress_timeout = 1.5
    results = probe.set_parameters(NODE_NAME, {"progress_timeout": progress_timeout})
    assert [r.successful for r in results] == [True]
    centre, radius = (0.5, 0.0), 0.28  # its edge 0.02 m in front of the robot's disc
    with bench.case("a goal inside an obstacle 0.02 m ahead of the robot's disc") as mark:
        bench.scan_source = fixed_scan(laser_scan(ranges_to_circle(centre, radius)))
        probe.spin_for(0.2)
        sent = time.monotonic()
        bench.send_goal(*centre)
        assert probe.spin_until(lambda: bench.state == "FAILED", WAIT), (
            f"{mark.name}: states {bench.states_since(mark)}\n{bench.log_tail()}"
        )
        failed_after = time.monotonic() - sent
        assert probe.spin_until(lambda: is_zero(bench.commands.items[-1].message), WAIT)
        forward = [c.linear.x for c in bench.commands.since(mark.commands) if c.linear.x > 0.0]
        assert forward == [], f"{mark.name}: drove into the obstacle: v = {forward[:5]}"
        # margin: 1 s of DDS and scheduling on a loaded machine
        assert progress_timeout - 0.1 <= failed_after <= progress_timeout + 1.0, failed_after
        assert [line for line in bench.log_since(mark) if "FAILED" in line] != []
    results = probe.set_parameters(NODE_NAME, {"progress_timeout": DEFAULTS.progress_timeout})
    assert [r.successful for r in results] == [True]

    corners = [(4.0, 3.0), (-4.0, 3.0), (-4.0, -3.0), (4.0, -3.0)]
    with bench.case("300 goals in 0.6 s, each far from the last (preemption)") as mark:
        last = (6.0, 0.0)  # straight ahead: the standing robot need not turn to drive
        goals = [bench.goal(*corners[index % 4]) for index in range(299)] + [bench.goal(*last)]
        burst = bench.burst(goals, 0.6)
        assert probe.spin_until(lambda: bench.pursues(*last) and bench.driving(), WAIT), (
            f"{mark.name}: not pursuing {last}\n{bench.log_tail()}"
        )
        preempts = [line for line in bench.log_since(mark) if "replaces" in line]
        assert 1 <= len(preempts) <= 2 + burst / GOAL_LOG_PERIOD, preempts
    with bench.case("300 goals in 0.6 s, each 1 cm from the last (a moving goal)") as mark:
        burst = bench.burst([bench.goal(3.0 + 0.01 * index, 0.0) for index in range(300)], 0.6)
        assert probe.spin_until(lambda: bench.pursues(3.0 + 0.01 * 299, 0.0), WAIT), (
            f"{mark.name}: {bench.log_tail()}"
        )
        moving = [line for line in bench.log_since(mark) if "goal moves" in line]
        assert len(moving) <= 2 + burst / GOAL_LOG_PERIOD, moving
        assert bench.driving()
    total = log_count(bench.controller, "")
    assert total < 60, f"{total} log lines: flooded?\n{bench.log_tail(60)}"


# ---------------------------------------------------------------------------- parameters
def parameter_value(value: object) -> ParameterValueMsg:
    """Any value as an rcl_interfaces/ParameterValue, None meaning PARAMETER_NOT_SET."""
    if value is None:
        return ParameterValueMsg(type=ParameterType.PARAMETER_NOT_SET)
    if isinstance(value, bool):
        return ParameterValueMsg(type=ParameterType.PARAMETER_BOOL, bool_value=value)
    if isinstance(value, int):
        return ParameterValueMsg(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
    if isinstance(value, float):
        return ParameterValueMsg(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    if isinstance(value, str):
        return ParameterValueMsg(type=ParameterType.PARAMETER_STRING, string_value=value)
    assert isinstance(value, list)
    return ParameterValueMsg(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=value)


def wrong_values(spec: ParameterSpec) -> list[object]:
    """Values of every wrong type, and every out-of-range value, for one parameter."""
    default = spec.default
    values: list[object] = [None, [1.0, 2.0]]  # NOT_SET (deletion) and an array
    values += [
        value
        for value in ("text", 1.5, 7, True)
        if type(value) is not type(default)
        and not (isinstance(default, float) and type(value) is int)
    ]
    if isinstance(default, float):
        values += [math.nan, math.inf, -math.inf]
    if spec.minimum is not None:
        values.append(type(default)(spec.minimum) - (1e-6 if isinstance(default, float) else 1))
    if spec.maximum is not None:
        values.append(type(default)(spec.maximum) + (1e-6 if isinstance(default, float) else 1))
    if isinstance(default, int) and not isinstance(default, bool):
        values += [2**62, -(2**62)]
    if spec.choices:
        values += ["not-a-choice", ""]
    if spec.read_only:
        values.append(default)  # even its own value: read-only after start-up
    return values


def test_every_parameter_refuses_wrong_types_and_out_of_range_values_while_driving(
    bench: Bench,
) -> None:
    probe = bench.probe
    specs = controller_parameter_specs()
    started_with = {spec.name: spec.default for spec in specs} | {
        "odom_timeout": INPUT_TIMEOUT,
        "scan_timeout": INPUT_TIMEOUT,
    }
    attempts = [(spec.name, value) for spec in specs for value in wrong_values(spec)]
    request = SetParameters.Request(
        parameters=[
            ParameterMsg(name=name, value=parameter_value(value)) for name, value in attempts
        ]
    )
    client = probe.node.create_client(SetParameters, f"/{NODE_NAME}/set_parameters")
    assert client.wait_for_service(timeout_sec=WAIT)

    def set_all() -> list[object]:
        future = client.call_async(request)
        assert probe.spin_until(future.done, WAIT), "set_parameters did not answer"
        return list(future.result().results)

    bench.send_goal(*GOAL)
    bench.wait_driving("start")
    with bench.case(f"{len(attempts)} wrong values for {len(specs)} parameters") as mark:
        results = set_all()
        accepted = [
            attempt
            for attempt, result in zip(attempts, results, strict=True)
            if result.successful or not result.reason
        ]
        assert accepted == [], f"accepted, or refused without a reason: {accepted}"
        refusals = [line for line in bench.log_since(mark) if "parameter update refused" in line]
        unlogged = sorted(
            {name for name, _ in attempts}
            - {line.split("parameter update refused: ")[1].split()[0] for line in refusals}
        )
        assert unlogged == [], f"refused without a log line: {unlogged}"
        logged = len(refusals)
        set_all()
        probe.spin_for(0.2)
        again = [line for line in bench.log_since(mark) if "parameter update refused" in line]
        assert len(again) == logged, f"the same refusals logged again: {again[logged:][:5]}"
        names = [spec.name for spec in specs]
        assert probe.get_parameters(NODE_NAME, names) == [started_with[n] for n in names]
        bench.expect_keeps_driving(mark)
    probe.node.destroy_client(client)

    slow = dataclasses.replace(DEFAULTS, linear_speed=0.2, max_angular_speed=0.5)
    results = probe.set_parameters(
        NODE_NAME, {"linear_speed": slow.linear_speed, "max_angular_speed": slow.max_angular_speed}
    )
    assert [r.successful for r in results] == [True, True]
    mark = len(bench.commands)
    bench.send_goal(0.0, 5.0)  # to the left: the robot turns
    probe.spin_for(LINGER)
    problems = unsafe_commands(
        bench.commands.since(mark), slow.linear_speed, slow.max_angular_speed
    )
    assert problems == [] and len(bench.commands) > mark, problems[:5]
