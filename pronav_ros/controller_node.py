"""Node `pronav_controller` (executable `controller`): the navigator over ROS 2.

A thin adapter: messages -> `conversions` -> core inputs -> `ControlSupervisor` -> messages. The
supervisor (`pronav_core.navigation.supervisor`, shared with `pronav replay`) holds every rule
around the navigator: input staleness, odometry discontinuities, the goal's lifecycle, control
timing. The node owns what only ROS has: topics and frames, the clocks and timers, parameters and
the log.

Topics (relative names, so a namespace puts a robot's controller beside its simulator):
  subscribes  odom (nav_msgs/Odometry), goal_pose (geometry_msgs/PoseStamped, as RViz's
              "2D Goal Pose", in any frame TF joins to odom_frame), scan (sensor_msgs/LaserScan,
              sensor-data QoS, placed on the robot by TF), /tf and /tf_static (tf2_ros's
              TransformListener; `pronav_ros.frames` places goals and scans)
  publishes   cmd_vel (Twist, or TwistStamped with use_stamped_cmd_vel), ~/state
              (std_msgs/String, transient local: the NavState name), ~/plan (nav_msgs/Path, the
              predicted path (42)), ~/subgoal (PoseStamped: the point steered to now),
              ~/histogram (MarkerArray: the polar histogram (51) of the obstacles the current
              scan shows in the active region, red rays blocked, green free), ~/obstacles
              (MarkerArray: the tracked obstacles, discs, and velocity arrows for the moving),
              ~/diagnostics (diagnostic_msgs/DiagnosticArray: N, a, range, LOS angle, mode, ...,
              the input ages and, with each command, what it answered: its number, trigger and
              value and the header stamps of the odometry, scan and goal it used, so that a
              bag replays in cause order; see command_record.record_values)

Control: a step on every odometry message (control_frequency 0, the lockstep simulator's mode)
or on a timer of the node clock (sim time with use_sim_time). A scan's avoidance work (its
obstacles, the choice of target and (N, a)) is done in the scan callback once the pose it was
taken from is known (the supervisor's scan rule), so that a step only applies the law.
While a goal is active every step publishes a command; REACHED, FAILED, STALE and shutdown
publish a zero Twist. An input older than its timeout, on the node clock or on the steady
clock (a simulator that died stops /clock too), makes the state STALE and stops the robot; the
goal resumes when the inputs return.
A rejected message is logged once per cause, then at most every REJECTION_LOG_PERIOD seconds
with a count (cause_log); the previous good value stays in use until it grows stale. Odometry
that does not continue the last one (time back or ahead, a pose jump) restarts the navigator
from it, logged the same way.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, JumpThreshold
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from rclpy.timer import Timer
from rclpy.utilities import ok, try_shutdown
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String
from tf2_ros import Buffer, TransformListener
from visualization_msgs.msg import MarkerArray

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.scan_processing import scan_obstacles
from pronav_core.navigation.supervisor import (
    STOPPED_STATES,
    ControlOutput,
    ControlSupervisor,
    InputKind,
    Instant,
    Notice,
    NoticeKind,
    OdometryInput,
    Response,
    ScanInput,
    SupervisorTiming,
)
from pronav_core.paper.histogram import sector_histogram
from pronav_core.paper.obstacles import Circles
from pronav_core.types import STOP, Command, NavState, Observation, StepResult
from pronav_ros import cdr, command_record, conversions, diagnostics
from pronav_ros.cause_log import CauseLog
from pronav_ros.controller_params import (
    NODE_NAME,
    NodeSettings,
    controller_parameter_specs,
)
from pronav_ros.frames import (
    Frames,
    GoalPlacement,
    MissingTransformError,
    ScanPlacement,
    apply_placement,
)
from pronav_ros.node_runner import PUBLISHER_EVENTS, spin_until_stopped, stop_on_signals
from pronav_ros.parameters import (
    ParameterValue,
    check_updates,
    declare_parameters,
    unknown_parameters,
)

DIAGNOSTICS_PERIOD = 1.0
"""Seconds (steady clock) between two diagnostics messages while no goal is active (with a
goal, every control step publishes them)."""
GOAL_LOG_PERIOD = 1.0
"""Seconds between two log lines about goals of the same kind (new, moving, preempting)."""
WATCHDOG_PERIOD = 0.05
"""Seconds (steady clock) between two checks of the inputs' age."""
SHUTDOWN_ACK_TIMEOUT = 0.5
"""Seconds to wait at shutdown for the final zero Twist to be acknowledged by subscribers."""


class ControllerStartupError(RuntimeError):
    """The node cannot start: a parameter from YAML or the command line is unknown or invalid."""


class ControllerNode(Node):
    """The `pronav_controller` node: odometry, scan and goal in; cmd_vel and views out."""

    def __init__(self, *, managed: bool = False) -> None:
        """Declare the parameters and build the supervisor; then open the topics and timers,
        unless `managed` (the lifecycle node opens them on configure and activate)."""
        super().__init__(NODE_NAME, automatically_declare_parameters_from_overrides=True)
        self._specs = {spec.name: spec for spec in controller_parameter_specs()}
        self._values = self._declare_parameters()
        self._settings = NodeSettings.from_values(self._values)
        self._supervisor = ControlSupervisor(
            NavigatorConfig.from_parameters(self._values),
            SupervisorTiming.from_parameters(self._values),
        )
        logger = self.get_logger()
        self._parameter_log = CauseLog(logger.get_child("parameters").warning)
        self.add_pre_set_parameters_callback(self._log_refusals)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        # rclpy fixes one severity per logger and call site: one child logger per CauseLog
        self._rejections = CauseLog(logger.get_child("inputs").warning)
        self._notice_logs = {
            NoticeKind.DISCONTINUITY: self._rejections,
            NoticeKind.CLOCKS: self._rejections,
            NoticeKind.GOAL: CauseLog(logger.get_child("goals").info, GOAL_LOG_PERIOD),
            NoticeKind.FAULT: CauseLog(logger.get_child("navigator").error),
            NoticeKind.STALE: CauseLog(logger.warning),
        }
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        # TF: filled by a listener on this node (its callbacks never wait: lookups are
        # immediate and retried), kept across a managed node's deactivation
        self._tf_buffer = Buffer()
        self._tf_listener: TransformListener | None = None
        # a node clock that goes back (a simulation reset) leaves transforms of a timeline
        # that is gone: tf2 would ignore the new ones as old data (static ones stay)
        self._clock_jump = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(seconds=-1.0)),
            post_callback=lambda jump: self._tf_buffer.clear(),
        )
        self._frames = Frames(
            self._tf_buffer,
            self._settings.odom_frame,
            self._settings.base_frame,
            self._settings.max_laser_tilt,
        )
        self._goals = GoalPlacement(
            self._frames,
            self._settings.localization_jump_distance,
            self._settings.transform_timeout,
        )
        self._scans = ScanPlacement(self._frames)
        self._commands_sent = 0
        self._taken = {"odometry": 0, "scan": 0, "goal": 0}  # messages of each input taken
        self._diagnostics_time = -math.inf
        self._control_timer: Timer | None = None
        if not managed:
            self._open_outputs()
            self._open_inputs()

    def _open_outputs(self) -> None:
        """Create the publishers: cmd_vel and the views."""
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        command_type = TwistStamped if self._settings.use_stamped_cmd_vel else Twist
        self._cmd_pub = self.create_publisher(
            command_type, "cmd_vel", reliable, event_callbacks=PUBLISHER_EVENTS
        )
        self._state_pub = self.create_publisher(
            String, "~/state", latched, event_callbacks=PUBLISHER_EVENTS
        )
        self._plan_pub = self.create_publisher(
            Path, "~/plan", reliable, event_callbacks=PUBLISHER_EVENTS
        )
        self._subgoal_pub = self.create_publisher(
            PoseStamped, "~/subgoal", reliable, event_callbacks=PUBLISHER_EVENTS
        )
        self._histogram_pub = self.create_publisher(
            MarkerArray, "~/histogram", reliable, event_callbacks=PUBLISHER_EVENTS
        )
        self._obstacles_pub = self.create_publisher(
            MarkerArray, "~/obstacles", reliable, event_callbacks=PUBLISHER_EVENTS
        )
        self._diagnostics_pub = self.create_publisher(
            DiagnosticArray, "~/diagnostics", reliable, event_callbacks=PUBLISHER_EVENTS
        )

    def _open_inputs(self) -> None:
        """Create the subscriptions, the control timer and the watchdog; publish the state."""
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        # raw: the bytes, read by cdr.read_odometry (rclpy builds no message in the answer)
        self.create_subscription(Odometry, "odom", self._on_odometry, reliable, raw=True)
        self.create_subscription(
            LaserScan, "scan", self._on_scan, qos_profile_sensor_data, raw=True
        )
        self.create_subscription(PoseStamped, "goal_pose", self._on_goal, reliable)
        self._tf_listener = TransformListener(self._tf_buffer, self)
        self._restart_control_timer()
        self.create_timer(WATCHDOG_PERIOD, self._watchdog, clock=self._steady)
        self._publish_state()
        self.get_logger().info(
            f"ready: odometry in '{self._settings.odom_frame}', "
            f"{self._describe_control()}, mode {self._supervisor.config.avoidance_mode}"
        )

    # ------------------------------------------------------------ parameters
    def _declare_parameters(self) -> dict[str, ParameterValue]:
        """Declare the table; an unknown, mistyped or out-of-range start-up value stops the node."""
        unknown = unknown_parameters(self, list(self._specs.values()))
        if unknown:
            raise ControllerStartupError(
                f"unknown parameter(s) {', '.join(unknown)}; "
                f"known: {', '.join(sorted(self._specs))}"
            )
        try:
            values = declare_parameters(self, list(self._specs.values()))
            NavigatorConfig.from_parameters(values)
        except (ValueError, ParameterException) as error:
            raise ControllerStartupError(str(error)) from error
        return values

    def _log_refusals(self, parameters: list[Parameter]) -> list[Parameter]:
        """Before rclpy's checks: an integer for a double parameter becomes that double
        (`ros2 param set ... linear_speed 1`), and the reason of every refusal is logged, since
        rclpy refuses wrong types, ranges and read-only parameters silently."""
        updates = []
        for parameter in parameters:
            spec = self._specs.get(parameter.name)
            if (
                spec is not None
                and isinstance(spec.default, float)
                and (parameter.type_ is Parameter.Type.INTEGER)
            ):
                parameter = Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
            updates.append(parameter)
            if spec is None:
                continue
            reason = (
                f"{spec.name} is read-only (set it at start-up)"
                if spec.read_only
                else spec.check(parameter.value)
            )
            if reason is not None:
                self._parameter_log.report(reason, f"parameter update refused: {reason}")
        return updates

    def _check_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """Run-time update: each value checked against its row, then the whole config built."""
        verdict = check_updates(self._specs, parameters)
        if verdict.successful:
            try:
                NavigatorConfig.from_parameters(self._updated_values(parameters))
            except ValueError as error:
                verdict = SetParametersResult(successful=False, reason=str(error))
                self._parameter_log.report(str(error), f"parameter update refused: {error}")
        return verdict

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Accepted update: a new NavigatorConfig; the law restarts from the current pose."""
        changed = [p.name for p in parameters if p.name in self._specs]
        if not changed:
            return
        self._values = self._updated_values(parameters)
        control_frequency = self._settings.control_frequency
        self._settings = NodeSettings.from_values(self._values)
        self._supervisor.configure(
            NavigatorConfig.from_parameters(self._values),
            SupervisorTiming.from_parameters(self._values),
        )
        self._goals.jump_distance = self._settings.localization_jump_distance
        self._goals.timeout = self._settings.transform_timeout
        if self._settings.control_frequency != control_frequency:
            self._restart_control_timer()
        self.get_logger().info(
            "parameters set: " + ", ".join(f"{name} = {self._values[name]!r}" for name in changed)
        )

    def _updated_values(self, parameters: Sequence[Parameter]) -> dict[str, ParameterValue]:
        values = dict(self._values)
        for parameter in parameters:
            spec = self._specs.get(parameter.name)
            if spec is not None:
                value = parameter.value
                values[parameter.name] = float(value) if isinstance(spec.default, float) else value
        return values

    def _restart_control_timer(self) -> None:
        if self._control_timer is not None:
            self.destroy_timer(self._control_timer)
            self._control_timer = None
        if self._settings.control_frequency > 0.0:
            self._control_timer = self.create_timer(
                1.0 / self._settings.control_frequency, self._control_step
            )

    def _describe_control(self) -> str:
        if self._settings.control_frequency > 0.0:
            return f"control at {self._settings.control_frequency:g} Hz"
        return "control on every odometry message"

    # ---------------------------------------------------------------- inputs
    def _now(self) -> Instant:
        return Instant(
            self.get_clock().now().nanoseconds * 1e-9, self._steady.now().nanoseconds * 1e-9
        )

    def _reject(self, topic: str, kind: InputKind, error: conversions.ConversionError) -> None:
        self._rejections.report(f"{topic} {error.cause}", f"{topic} message refused: {error}")
        self._supervisor.on_refused(kind, str(error), self._now())

    def _on_odometry(self, data: bytes) -> None:
        self._taken["odometry"] += 1
        try:
            odometry = cdr.read_odometry(data)
            pose, velocity = conversions.fields_to_state(odometry, self._settings.odom_frame)
        except conversions.ConversionError as error:
            self._reject("odom", InputKind.ODOMETRY, error)
            return
        self._respond(
            self._supervisor.on_odometry(OdometryInput(odometry.stamp, pose, velocity, self._now()))
        )

    def _on_scan(self, data: bytes) -> None:
        self._taken["scan"] += 1
        now = self._now()
        try:
            fields = cdr.read_scan(data)
            mount = self._scans.mount(self._supervisor, fields.frame_id, fields.stamp, now)
            scan = conversions.fields_to_scan(fields, mount)
            scan_time = conversions.scan_time_of(fields)
        except conversions.ConversionError as error:
            self._reject("scan", InputKind.SCAN, error)
            return
        except MissingTransformError as missing:
            self._rejections.report(
                f"scan {missing.pair}", f"scan message refused: {missing.reason}"
            )
            return
        self._respond(self._supervisor.on_scan(ScanInput(scan_time, scan, now)))
        if self._supervisor.has_goal:  # a goal in map follows map -> odom
            self._respond(
                apply_placement(self._supervisor, self._goals, self._goals.refresh(now.node), now)
            )

    def _on_goal(self, msg: PoseStamped) -> None:
        self._taken["goal"] += 1
        now = self._now()
        try:
            placement = self._goals.receive(msg)
        except conversions.ConversionError as error:
            self._reject("goal_pose", InputKind.GOAL, error)
            return
        if placement.missing is not None:
            self._rejections.report(
                f"goal_pose {placement.missing.pair}",
                f"goal_pose in '{msg.header.frame_id}' waits for its transform (up to "
                f"transform_timeout {self._settings.transform_timeout:g} s): "
                f"{placement.missing.reason}",
            )
        self._respond(apply_placement(self._supervisor, self._goals, placement, now, msg))

    # --------------------------------------------------------------- control
    def _control_step(self) -> None:
        self._respond(self._supervisor.on_timer(self._now()))

    def _watchdog(self) -> None:
        """Stop the robot when inputs grow stale even if no control step runs (no odometry);
        without a goal, publish the diagnostics (input ages) every DIAGNOSTICS_PERIOD."""
        if self._supervisor.has_goal and self._supervisor.goal is None:
            now_instant = self._now()  # a goal waiting for its transform: try again
            self._respond(
                apply_placement(
                    self._supervisor,
                    self._goals,
                    self._goals.refresh(now_instant.node),
                    now_instant,
                )
            )
        if not self._supervisor.has_goal:
            now = self._steady.now().nanoseconds * 1e-9
            if now - self._diagnostics_time >= DIAGNOSTICS_PERIOD:
                self._publish_diagnostics(self._supervisor.state, self._supervisor.reason, {})
            return
        self._respond(self._supervisor.on_watchdog(self._now()))

    def _respond(self, response: Response) -> None:
        """Log the supervisor's notices, then publish its command, state and views."""
        for notice in response.notices:
            self._log(notice)
        output = response.output
        if output is None:
            return
        sequence = self._publish_command(output.command)
        self._show_state(output)
        observation, result = output.observation, output.result
        stepped = observation is not None and result is not None
        if observation is not None and result is not None:
            self._publish_views(observation, result)
        if self._diagnostics_pub.get_subscription_count() == 0:
            return  # the record and the values cost a lockstep loop: only for a listener
        record: Mapping[str, float | str] = command_record.record_values(
            sequence, output, self._taken
        )
        if stepped and result is not None:
            record = {**result.diagnostics, **record}
        self._publish_diagnostics(output.state, output.reason, record)

    def _log(self, notice: Notice) -> None:
        cause_log = self._notice_logs.get(notice.kind)
        if cause_log is None:
            self.get_logger().info(notice.message)
        else:
            cause_log.report(notice.cause, notice.message)

    # -------------------------------------------------------------- outputs
    def _publish_command(self, command: Command) -> int:
        """Publish a command; its number (1 for the first this node sends)."""
        self._commands_sent += 1
        v, w = float(command.v), float(command.w)
        if self._settings.use_stamped_cmd_vel:
            stamp = self.get_clock().now().to_msg()
            self._cmd_pub.publish(cdr.twist_stamped(v, w, stamp, self._settings.base_frame))
        else:
            self._cmd_pub.publish(cdr.twist(v, w))
        return self._commands_sent

    def _show_state(self, output: ControlOutput) -> None:
        """Log and publish a change of state."""
        if not output.state_changed:
            return
        state, reason = output.state, output.reason
        logger = self.get_logger()
        if state is NavState.REACHED:
            logger.info(f"REACHED: {reason}")
        elif state in STOPPED_STATES:
            logger.warning(f"{state.value}: {reason}; robot stopped")
        else:
            logger.debug(f"{output.previous_state.value} -> {state.value}: {reason}")
        self._publish_state()

    def _publish_state(self) -> None:
        self._state_pub.publish(String(data=self._supervisor.state.value))

    def _publish_views(self, observation: Observation, result: StepResult) -> None:
        """Plan, subgoal, histogram and tracked obstacles of a step, each only when someone
        listens."""
        plan = self._plan_pub.get_subscription_count() > 0
        subgoal = self._subgoal_pub.get_subscription_count() > 0 and observation.goal is not None
        histogram = (
            self._histogram_pub.get_subscription_count() > 0 and observation.scan is not None
        )
        obstacles = self._obstacles_pub.get_subscription_count() > 0
        if not (plan or subgoal or histogram or obstacles):
            return
        stamp = self.get_clock().now().to_msg()
        frame = self._settings.odom_frame
        if plan:
            self._plan_pub.publish(cdr.path(result.plan, stamp, frame))
        if subgoal and observation.goal is not None:
            target = result.subgoal if result.subgoal is not None else observation.goal
            self._subgoal_pub.publish(conversions.goal_to_pose(target, stamp, frame))
        if histogram:
            self._histogram_pub.publish(self._histogram(observation, stamp))
        if obstacles:
            self._obstacles_pub.publish(
                conversions.tracks_to_markers(result.obstacles, stamp, frame)
            )

    def _histogram(self, observation: Observation, stamp: Time) -> MarkerArray:
        """The polar histogram (51) of the scan's obstacles in the active region, as rays."""
        assert observation.scan is not None
        config = self._supervisor.config
        pose = observation.pose
        obstacles = scan_obstacles(observation.scan, pose, config)
        histogram = sector_histogram(
            (pose.x, pose.y),
            Circles(obstacles.centres, obstacles.radii),
            active_range=config.active_region,
        )
        return conversions.histogram_to_markers(
            histogram.centres,
            histogram.counts,
            pose,
            config.active_region,
            stamp,
            self._settings.odom_frame,
        )

    def _publish_diagnostics(
        self, state: NavState, reason: str, values: Mapping[str, float | str]
    ) -> None:
        """The given values and the age (s) of the last odometry and scan (inf: none)."""
        self._diagnostics_time = self._steady.now().nanoseconds * 1e-9
        if self._diagnostics_pub.get_subscription_count() == 0:
            return
        odometry_age, scan_age = self._supervisor.input_ages(self._now())
        self._diagnostics_pub.publish(
            diagnostics.serialized_diagnostics(
                f"{self.get_fully_qualified_name()}: navigation",
                state,
                f"{state.value}: {reason}",
                {**values, "odometry_age": odometry_age, "scan_age": scan_age},
                self.get_clock().now().to_msg(),
            )
        )

    def stop_robot(self) -> None:
        """Publish a zero Twist and wait (bounded) until subscribers have it: the shutdown path."""
        if not ok():
            return  # rclpy was shut down elsewhere: nothing can be sent any more
        self._publish_command(STOP)
        self._cmd_pub.wait_for_all_acked(Duration(seconds=SHUTDOWN_ACK_TIMEOUT))


def main(args: list[str] | None = None) -> int:
    """Entry point of `controller`: spin until Ctrl-C or SIGTERM, then stop the robot and exit.

    rclpy's own signal handlers would shut the context down before the zero Twist could be
    sent, so the node installs its own and leaves the spin loop itself.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals()
    try:
        node = ControllerNode()
    except ControllerStartupError as error:
        print(f"{NODE_NAME}: {error}", file=sys.stderr)
        try_shutdown()
        return 2
    return spin_until_stopped(node, stop, WATCHDOG_PERIOD, last_word=node.stop_robot)


if __name__ == "__main__":
    sys.exit(main())
