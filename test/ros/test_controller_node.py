"""The `controller` node in its own process over real DDS; the test process plays the robot.

The probe publishes odometry and scans of a robot standing still (so the node's inputs are
under the test's control), sends goals, records cmd_vel and ~/state, and sets parameters.
"""

from __future__ import annotations

import copy
import math
import signal
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as NavPath
from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo, SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy, QoSPolicyKind, QoSProfile, qos_profile_sensor_data
from ros_probe import LATCHED, NodeProcess, Probe, executable, ros_arguments
from sensor_msgs.msg import LaserScan
from standing_robot import StandingRobot, is_zero
from std_msgs.msg import String

from pronav_core.navigation.supervisor import Trigger
from pronav_ros.command_record import CommandRecord, parse_record
from pronav_ros.controller_params import NODE_NAME, controller_parameter_specs
from pronav_ros.diagnostics import diagnostics_values
from pronav_ros.parameters import ParameterSpec, ParameterValue

pytestmark = pytest.mark.dds
ROOT = Path(__file__).resolve().parents[2]
STATE_TOPIC = f"/{NODE_NAME}/state"
WAIT = 20.0  # seconds: bound on every wait, never asserted on


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain)
    yield probe
    probe.close()


@pytest.fixture
def start_controller(
    dds_env: dict[str, str], tmp_path: Path
) -> Iterator[Callable[..., NodeProcess]]:
    started: list[NodeProcess] = []

    def start(**parameters: ParameterValue) -> NodeProcess:
        values: dict[str, ParameterValue] = {"control_frequency": 0.0}
        values.update(parameters)
        node = NodeProcess(
            "controller",
            [executable("controller"), *ros_arguments(values)],
            dds_env,
            tmp_path / f"controller{len(started)}.log",
        )
        started.append(node)
        return node

    yield start
    for node in started:
        node.stop()


def last_state(states: list[String]) -> str | None:
    return states[-1].data if states else None


def wait_for_log(probe: Probe, node: NodeProcess, text: str) -> bool:
    return probe.spin_until(lambda: text in node.log(), WAIT)


def test_stale_odometry_stops_the_robot_and_the_goal_resumes_when_it_returns(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel")
    states = probe.record(String, STATE_TOPIC, LATCHED)
    controller = start_controller(odom_timeout=0.3, scan_timeout=0.3)
    robot = StandingRobot(probe)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(
        lambda: bool(commands) and commands[-1].linear.x > 0.0 and last_state(states) == "TRACKING",
        WAIT,
    )

    robot.sending_odometry = False
    assert probe.spin_until(lambda: last_state(states) == "STALE", WAIT)
    assert probe.spin_until(lambda: is_zero(commands[-1]), WAIT)
    assert "STALE: odometry" in controller.log()

    robot.sending_odometry = True
    assert probe.spin_until(
        lambda: last_state(states) == "TRACKING" and commands[-1].linear.x > 0.0, WAIT
    )

    robot.sending_scans = False
    assert probe.spin_until(lambda: last_state(states) == "STALE", WAIT)
    assert probe.spin_until(lambda: is_zero(commands[-1]), WAIT)
    assert "STALE: scan" in controller.log()
    assert controller.running()


def refused_values(spec: ParameterSpec) -> list[object]:
    """A value of the wrong type and every out-of-range or unknown value for `spec`."""
    default = spec.default
    values: list[object] = ["text" if not isinstance(default, str) else 1.5]
    if isinstance(default, int) and not isinstance(default, bool):
        values.append(1.5)
    if spec.minimum is not None:
        values.append(type(default)(spec.minimum - 1))
    if spec.maximum is not None:
        values.append(type(default)(spec.maximum + 1))
    if spec.choices:
        values.append("not-a-choice")
    if spec.read_only:
        values.append(default)
    return values


def test_every_parameter_refuses_wrong_types_and_out_of_range_values_at_run_time(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    controller = start_controller()
    specs = controller_parameter_specs()
    attempts = [(spec.name, value) for spec in specs for value in refused_values(spec)]
    results = probe.set_parameters(NODE_NAME, attempts)
    assert len(results) == len(attempts)
    log = controller.log()
    for (name, value), result in zip(attempts, results, strict=True):
        assert not result.successful, f"{name} = {value!r} was accepted"
        assert result.reason
        assert f"parameter update refused: {name} " in log
    names = [spec.name for spec in specs]
    started_with = {spec.name: spec.default for spec in specs} | {"control_frequency": 0.0}
    assert probe.get_parameters(NODE_NAME, names) == [started_with[name] for name in names]

    accepted = probe.set_parameters(NODE_NAME, {"navigation_constant": 2.0, "linear_speed": 1})
    assert [result.successful for result in accepted] == [True, True]
    assert probe.get_parameters(NODE_NAME, ["navigation_constant", "linear_speed"]) == [2.0, 1.0]
    assert "parameters set: navigation_constant = 2.0" in controller.log()
    assert controller.running()


def test_sigterm_sends_a_zero_twist_and_exits_cleanly(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel")
    controller = start_controller()
    robot = StandingRobot(probe)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(lambda: bool(commands) and commands[-1].linear.x > 0.0, WAIT)
    robot.sending_odometry = False  # no more control steps: the last command is the shutdown's
    probe.spin_for(0.1)
    driving = len(commands)
    assert controller.stop(signal.SIGTERM) == 0
    assert probe.spin_until(lambda: len(commands) > driving, WAIT)
    assert is_zero(commands[-1])


@pytest.mark.parametrize(
    ("parameters", "message"),
    [
        ({"navigation_constant": 0.5}, "navigation_constant"),
        ({"navigaton_constant": 3.0}, "unknown parameter(s) navigaton_constant"),
        (
            {"avoidance_mode": "sideways"},
            "avoidance_mode = 'sideways' must be one of family, paper",
        ),
    ],
)
def test_bad_parameter_file_stops_the_node_with_the_reason(
    dds_env: dict[str, str], tmp_path: Path, parameters: dict[str, object], message: str
) -> None:
    params_file = tmp_path / "bad.yaml"
    params_file.write_text(yaml.safe_dump({NODE_NAME: {"ros__parameters": parameters}}))
    node = NodeProcess(
        "controller",
        [executable("controller"), "--ros-args", "--params-file", str(params_file)],
        dds_env,
        tmp_path / "bad.log",
    )
    node.process.wait(WAIT)
    assert node.stop() == 2
    assert message in node.log()


def bad_scans(good: LaserScan) -> list[tuple[str, LaserScan]]:
    """(logged cause, message) for each way a scan can be inconsistent."""

    def changed(**fields: object) -> LaserScan:
        msg = copy.deepcopy(good)
        for name, value in fields.items():
            setattr(msg, name, value)
        return msg

    other_frame = changed()
    other_frame.header.frame_id = "laser"
    return [
        ("scan message refused: no transform base_link <- laser", other_frame),
        ("len(ranges) = 100", changed(ranges=[1.0] * 100)),
        ("angle_increment = 0.0: must not be 0", changed(angle_increment=0.0)),
        ("time_increment = 0.01: its 360 beams would span", changed(time_increment=0.01)),
        ("ranges = '[]': empty scan", changed(ranges=[])),
        ("range_max = 0.01: must be > range_min", changed(range_max=0.01)),
        (
            "len(ranges) = 30000: more than",
            changed(ranges=[1.0] * 30000, angle_increment=2 * math.pi / 30000),
        ),
    ]


def bad_odometry(good: Odometry) -> list[tuple[str, Odometry]]:
    def changed(edit: Callable[[Odometry], None]) -> Odometry:
        msg = copy.deepcopy(good)
        edit(msg)
        return msg

    def zero_quaternion(msg: Odometry) -> None:
        msg.pose.pose.orientation.w = 0.0

    def long_quaternion(msg: Odometry) -> None:
        msg.pose.pose.orientation.w = 2.0

    def nan_position(msg: Odometry) -> None:
        msg.pose.pose.position.x = math.nan

    def infinite_position(msg: Odometry) -> None:
        msg.pose.pose.position.y = -math.inf

    def other_frame(msg: Odometry) -> None:
        msg.header.frame_id = "map"

    return [
        ("quaternion norm 0 is not 1", changed(zero_quaternion)),
        ("quaternion norm 2 is not 1", changed(long_quaternion)),
        ("pose.position.x = nan: not a finite number", changed(nan_position)),
        ("pose.position.y = -inf: not a finite number", changed(infinite_position)),
        ("header.frame_id = 'map': odometry must be in odom_frame 'odom'", changed(other_frame)),
    ]


def test_bad_scans_and_odometry_are_refused_once_per_cause_and_the_robot_stops(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    commands = probe.record(Twist, "cmd_vel")
    states = probe.record(String, STATE_TOPIC, LATCHED)
    controller = start_controller(odom_timeout=0.3, scan_timeout=0.3)
    robot = StandingRobot(probe)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(lambda: last_state(states) == "TRACKING", WAIT)
    for bad, publish, good in (
        (bad_scans(robot.scan), robot.scan_pub, "sending_scans"),
        (bad_odometry(robot.odometry), robot.odom_pub, "sending_odometry"),
    ):
        setattr(robot, good, False)
        for _ in range(3):
            for _, msg in bad:
                publish.publish(msg)
                probe.spin_for(0.02)
        assert probe.spin_until(lambda: last_state(states) == "STALE", WAIT)
        assert probe.spin_until(lambda: is_zero(commands[-1]), WAIT)
        for cause in {cause for cause, _ in bad}:
            assert wait_for_log(probe, controller, cause), cause
            refusals = [line for line in controller.log().splitlines() if "message refused" in line]
            assert sum(cause in line for line in refusals) == 1, cause
        # the STALE reason names the last refusal (docs/controller.md)
        stale = [line for line in controller.log().splitlines() if "STALE:" in line][-1]
        assert "refused: " in stale and any(cause in stale for cause, _ in bad), stale
        setattr(robot, good, True)
        assert probe.spin_until(
            lambda: last_state(states) == "TRACKING" and commands[-1].linear.x > 0.0, WAIT
        )
    assert controller.running()


@pytest.mark.parametrize(
    ("x", "y", "cause"),
    [
        (math.nan, 0.0, "pose.position.x = nan: not a finite number"),
        (0.0, 1e9, "pose.position.y = 1000000000.0: beyond 1e+06 m"),
    ],
)
def test_goal_that_is_not_a_place_is_refused_and_the_robot_keeps_still(
    probe: Probe, start_controller: Callable[..., NodeProcess], x: float, y: float, cause: str
) -> None:
    commands = probe.record(Twist, "cmd_vel")
    states = probe.record(String, STATE_TOPIC, LATCHED)
    controller = start_controller()
    robot = StandingRobot(probe)
    robot.send_goal(x, y)
    assert wait_for_log(probe, controller, cause)
    assert probe.spin_until(lambda: last_state(states) is not None, WAIT)
    assert commands == [] and last_state(states) == "IDLE"


def test_a_burst_of_goals_is_followed_without_flooding_the_log(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    states = probe.record(String, STATE_TOPIC, LATCHED)
    controller = start_controller()
    robot = StandingRobot(probe)
    for index in range(300):
        robot.send_goal(5.0 + 3.0 * (index % 2), 2.0 * (index % 3))
        probe.spin_for(0.002)
    robot.send_goal(0.1, 0.0)  # at the robot: reached at once
    assert probe.spin_until(lambda: last_state(states) == "REACHED", WAIT)
    goal_lines = [line for line in controller.log().splitlines() if ".goals]" in line]
    assert 1 <= len(goal_lines) <= 10, goal_lines
    assert controller.running()


def test_stamped_commands_come_in_the_robot_frame(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    commands = probe.record(TwistStamped, "cmd_vel")
    start_controller(use_stamped_cmd_vel=True, base_frame="robot_base")
    robot = StandingRobot(probe)
    robot.scan.header.frame_id = "robot_base"  # the laser at the robot's origin: no TF needed
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(lambda: bool(commands) and commands[-1].twist.linear.x > 0.0, WAIT)
    assert commands[-1].header.frame_id == "robot_base"


def test_a_control_timer_steps_between_odometry_messages(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    """control_frequency 20 Hz with odometry at 4 Hz: several commands per odometry message
    (with control_frequency 0 there is exactly one)."""
    commands = probe.record(Twist, "cmd_vel")
    start_controller(control_frequency=20.0, odom_timeout=1.0, scan_timeout=1.0)
    robot = StandingRobot(probe, period=0.25)
    robot.send_goal(5.0, 0.0)
    assert probe.spin_until(lambda: bool(commands), WAIT)
    odometry_before = robot.published
    assert probe.spin_until(lambda: robot.published >= odometry_before + 8, WAIT)
    assert len(commands) > 2 * (robot.published - odometry_before)


def test_each_command_names_in_the_diagnostics_the_inputs_it_answered(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    """What `pronav replay` pairs a recorded command with: its number, trigger and value, the
    header stamps of the odometry, scan and goal it answered, their receipts and its time."""
    commands = probe.record(Twist, "cmd_vel", 100)
    diagnostics = probe.record(DiagnosticArray, f"/{NODE_NAME}/diagnostics", 100)
    start_controller()
    robot = StandingRobot(probe)
    robot.send_goal(5.0, 0.0)

    def records() -> list[CommandRecord]:
        found = (parse_record(diagnostics_values(array)) for array in diagnostics)
        return [record for record in found if record is not None]

    assert probe.spin_until(lambda: len(records()) >= 20 and len(commands) >= 20, WAIT)
    answered = records()
    sequences = [record.sequence for record in answered]
    assert sequences == list(range(sequences[0], sequences[0] + len(sequences)))
    # until the goal arrives the watchdog may send its zeros; the goal answers the odometry
    # before it, and from then on every command answers an odometry message
    start = next(
        (index for index, record in enumerate(answered) if record.trigger is not Trigger.WATCHDOG),
        len(answered),
    )
    driving = answered[start:]
    assert driving and driving[0].trigger in (Trigger.GOAL, Trigger.ODOMETRY), answered
    assert {record.trigger for record in driving[1:]} == {Trigger.ODOMETRY}
    # (a loaded machine may deliver the goal and odometry before the first scan: STALE)
    assert all(
        record.answered.odometry in robot.stamps
        and record.answered.goal == robot.goal_stamps[-1]
        and (
            record.answered.scan in robot.stamps
            or (record.answered.scan is None and record.state == "STALE")
        )
        for record in driving
    ), driving
    # when the node received them and answered, on its two clocks: what decided their ages
    for record in driving[1:]:
        received = record.answered
        assert record.time == received.odometry_received
        for receipt in (received.scan_received, received.goal_received):
            assert receipt is not None or record.state == "STALE"
            if receipt is not None:
                assert receipt.node <= record.time.node and receipt.steady <= record.time.steady
    times = [record.time.steady for record in driving]
    assert times == sorted(times) and len(set(times)) == len(times)
    sent = [(twist.linear.x, twist.angular.z) for twist in commands]
    told = [(record.command.v, record.command.w) for record in answered[:10]]
    assert any(sent[start : start + len(told)] == told for start in range(len(sent)))


@pytest.mark.parametrize("executor", ["single", "events"])
def test_the_controller_drives_on_the_executor_pronav_executor_names(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path, executor: str
) -> None:
    commands = probe.record(Twist, "cmd_vel")
    plans = probe.record(NavPath, f"/{NODE_NAME}/plan")  # sent as CDR packed by the node
    controller = NodeProcess(
        "controller",
        [executable("controller"), *ros_arguments({"control_frequency": 0.0})],
        {**dds_env, "PRONAV_EXECUTOR": executor},
        tmp_path / "controller.log",
    )
    try:
        robot = StandingRobot(probe, x=1.0, y=2.0)
        robot.send_goal(5.0, 2.0)
        assert probe.spin_until(lambda: bool(commands) and commands[-1].linear.x > 0.0, WAIT)
        assert f"spinning on the {executor} executor" in controller.log()
        assert probe.spin_until(lambda: bool(plans), WAIT)
        plan = plans[-1]
        assert plan.header.frame_id == "odom" and len(plan.poses) > 2
        assert all(pose.header == plan.header for pose in plan.poses)
        start, end = plan.poses[0].pose, plan.poses[-1].pose
        assert (start.position.x, start.position.y) == pytest.approx((1.0, 2.0), abs=0.05)
        assert end.position.x > start.position.x + 0.5  # toward the goal, straight ahead
        assert end.position.y == pytest.approx(2.0, abs=0.05)
        assert start.orientation.w == pytest.approx(1.0, abs=1e-3)  # facing +x, along it
    finally:
        assert controller.stop(signal.SIGTERM) == 0, controller.log()


def test_an_incompatible_qos_is_told_by_the_subscribing_end_the_controllers_inputs_too(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    # the controller's publishers have no event callbacks (node_runner.PUBLISHER_EVENTS): the
    # subscriber hears of an incompatible QoS, here a probe asking cmd_vel for the past
    told: list[QoSRequestedIncompatibleQoSInfo] = []
    probe.node.create_subscription(
        Twist,
        "cmd_vel",
        lambda message: None,
        QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL),
        event_callbacks=SubscriptionEventCallbacks(incompatible_qos=told.append),
    )
    # and the controller's subscriptions keep theirs: best-effort odometry cannot reach it
    odometry = probe.publisher(Odometry, "odom", qos_profile_sensor_data)
    controller = start_controller()
    warning = "New publisher discovered on topic 'odom', offering incompatible QoS"
    assert probe.spin_until(lambda: bool(told) and warning in controller.log(), WAIT), (
        controller.log()
    )
    assert told[0].last_policy_kind == QoSPolicyKind.DURABILITY
    assert "Last incompatible policy: RELIABILITY" in controller.log()
    assert odometry.get_subscription_count() == 0
    assert "New subscription discovered" not in controller.log()  # cmd_vel's is the probe's


def test_an_unknown_executor_stops_the_node_naming_the_variable_and_the_choices(
    dds_env: dict[str, str], tmp_path: Path
) -> None:
    node = NodeProcess(
        "controller",
        [executable("controller")],
        {**dds_env, "PRONAV_EXECUTOR": "multi"},
        tmp_path / "bad.log",
    )
    node.process.wait(WAIT)
    assert node.stop() == 2
    assert "PRONAV_EXECUTOR = 'multi' must be one of events, single" in node.log()


def preset_scan(preset: str, laser_frame: str) -> tuple[LaserScan, float]:
    """A scan as the preset's laser driver sends it, of a wall 1.5 m behind the robot and no
    return elsewhere, and the driver's rate (Hz)."""
    if preset.startswith("turtlebot3"):  # hls_lfcd_lds_driver: from the heading, 0 = no return
        ranges = [0.0] * 360
        ranges[170:190] = [1.5] * 20
        scan = LaserScan(
            angle_min=0.0, angle_max=2.0 * math.pi, angle_increment=2.0 * math.pi / 360,
            time_increment=1.0 / 1800, scan_time=0.2, range_min=0.12, range_max=3.5,
            ranges=ranges, intensities=[200.0] * 360,
        )  # fmt: skip
        rate = 5.0
    elif preset == "turtlebot4":  # clockwise from behind, range_max = no return, no intensities
        ranges = [12.0] * 720
        ranges[0:20] = ranges[700:720] = [1.5] * 20
        scan = LaserScan(
            angle_min=math.pi, angle_max=math.pi - 2.0 * math.pi * 719 / 720,
            angle_increment=-2.0 * math.pi / 720, time_increment=1.0 / (5.5 * 720),
            scan_time=1.0 / 5.5, range_min=0.15, range_max=12.0, ranges=ranges,
        )  # fmt: skip
        rate = 5.5
    else:  # urg_node: 270 deg, +inf for no return, runs of NaN
        ranges = [math.inf] * 1081
        ranges[500:520] = [math.nan] * 20
        scan = LaserScan(
            angle_min=-0.75 * math.pi, angle_max=0.75 * math.pi,
            angle_increment=1.5 * math.pi / 1080, time_increment=1.0 / (40.0 * 1440),
            scan_time=0.025, range_min=0.06, range_max=10.0, ranges=ranges,
        )  # fmt: skip
        rate = 40.0
    scan.header.frame_id = laser_frame
    return scan, rate


@pytest.mark.parametrize(
    "preset", ["turtlebot3_burger", "turtlebot3_waffle_pi", "turtlebot4", "jackal"]
)
def test_a_robot_preset_drives_the_node_on_its_lasers_scans_with_nothing_refused(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path, preset: str
) -> None:
    """The preset file as the node's only parameters, its frames on the inputs, its laser's
    habits and rate on the scans: the robot drives toward the goal, never STALE."""
    path = ROOT / "config" / "robots" / f"{preset}.yaml"
    values = yaml.safe_load(path.read_text())[NODE_NAME]["ros__parameters"]
    commands = probe.record(Twist, "cmd_vel")
    states = probe.record(String, STATE_TOPIC, LATCHED)
    controller = NodeProcess(
        "controller",
        [executable("controller"), "--ros-args", "--params-file", str(path)],
        dds_env,
        tmp_path / "controller.log",
    )
    try:
        robot = StandingRobot(probe, wait=False)  # no scan of its own in base_link
        robot.odometry.child_frame_id = values["base_frame"]
        robot.sending_scans = False
        assert probe.wait_for_subscribers([robot.odom_pub, robot.scan_pub, robot.goal_pub])
        scan, rate = preset_scan(preset, values["base_frame"])  # no TF here: the mount is 0

        def publish_scan() -> None:
            scan.header.stamp = probe.node.get_clock().now().to_msg()
            robot.scan_pub.publish(scan)

        probe.node.create_timer(1.0 / rate, publish_scan)
        robot.send_goal(3.0, 0.0)
        assert probe.spin_until(
            lambda: (
                bool(commands) and commands[-1].linear.x > 0.0 and last_state(states) == "TRACKING"
            ),
            WAIT,
        ), controller.log()
        probe.spin_for(3.0)
        assert commands[-1].linear.x > 0.0
        assert max(command.linear.x for command in commands) <= values["linear_speed"] + 1e-9
        seen = [state.data for state in states]
        assert "STALE" not in seen[seen.index("TRACKING") :]  # a 5 Hz laser is never late
        assert "refused" not in controller.log()
    finally:
        assert controller.stop(signal.SIGTERM) == 0, controller.log()


def test_a_scan_stamped_at_its_first_beam_is_taken_at_its_middle_beam(
    probe: Probe, start_controller: Callable[..., NodeProcess]
) -> None:
    """With time_increment set, the scan a command answered is named by its middle beam's
    time (the stamp the replay looks it up by), half a sweep after its header stamp."""
    diagnostics = probe.record(DiagnosticArray, f"/{NODE_NAME}/diagnostics", 100)
    start_controller()
    robot = StandingRobot(probe)
    robot.scan.time_increment = 1e-4  # 360 beams: 35.9 ms of sweep
    robot.send_goal(5.0, 0.0)
    half_sweep = 0.5 * 359 * float(np.float32(1e-4))

    def scan_stamps() -> list[float]:
        found = (parse_record(diagnostics_values(array)) for array in diagnostics)
        return [r.answered.scan for r in found if r is not None and r.answered.scan is not None]

    assert probe.spin_until(lambda: len(scan_stamps()) >= 10, WAIT)
    for stamp in scan_stamps():
        assert any(abs(stamp - (sent + half_sweep)) < 1e-6 for sent in robot.stamps), stamp
        assert stamp not in robot.stamps


def test_a_preset_frame_beside_the_simulator_is_stale_naming_the_missing_transform(
    probe: Probe,
    start_controller: Callable[..., NodeProcess],
    dds_env: dict[str, str],
    tmp_path: Path,
) -> None:
    """A TurtleBot's `base_frame:=base_footprint` beside the simulator, whose scans are in
    base_link and which publishes no base_footprint: every scan is refused, and the STALE
    reason names the transform it lacks, in the log and in the diagnostics."""
    diagnostics: list[DiagnosticArray] = probe.record(DiagnosticArray, f"/{NODE_NAME}/diagnostics")
    states = probe.record(String, STATE_TOPIC, LATCHED)
    odometry = probe.record(Odometry, "odom")
    simulator = NodeProcess(
        "simulator",
        [
            executable("simulator"),
            *ros_arguments({"world_file": str(ROOT / "worlds" / "demo.yaml")}),
        ],
        dds_env,
        tmp_path / "simulator.log",
    )
    try:
        controller = start_controller(base_frame="base_footprint", use_sim_time=True)
        goal = probe.publisher(PoseStamped, "goal_pose")
        assert probe.wait_for_subscribers([goal])
        assert probe.spin_until(lambda: "scan message refused" in controller.log(), WAIT)
        # the probe's odometry does not prove the controller's: a goal before the controller
        # has odometry is STALE for it first, then says the missing transform
        assert probe.spin_until(lambda: len(odometry) >= 5, WAIT)
        missing = "no transform base_footprint <- base_link"
        message = PoseStamped()
        message.header.frame_id = "odom"
        message.pose.position.x = 18.0
        message.pose.orientation.w = 1.0
        goal.publish(message)
        assert probe.spin_until(lambda: last_state(states) == "STALE", WAIT)
        assert wait_for_log(probe, controller, f"STALE: {missing}"), controller.log()
        assert probe.spin_until(
            lambda: any(missing in status.message for d in diagnostics for status in d.status),
            WAIT,
        )
    finally:
        simulator.stop()
