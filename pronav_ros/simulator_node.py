"""The `simulator` node (`pronav_simulator`): the engine behind odom, scan, /clock and cmd_vel.

A thin adapter: the engine (sim_node.engine) does the physics, pronav_ros.conversions the
messages.

Per robot it subscribes `cmd_vel` (Twist, or TwistStamped with use_stamped_cmd_vel) and
`initialpose` (geometry_msgs/PoseWithCovarianceStamped). It publishes:
- `odom` (nav_msgs/Odometry) at every step: what the robot reports, with the world's odometry
  noise;
- `scan` (sensor_msgs/LaserScan, sensor-data QoS) at the laser's rate, none during the laser's
  dropouts;
- `collision` (std_msgs/String, JSON {robot, time, x, y, obstacle, robot_at_fault}), once per
  contact.
With several robots, or robot_namespaces "always", these live under /<robot name>/ and the
robot frames are prefixed "<name>/". Every robot's odometry is in the one world frame
`odom_frame`.

Transforms:
- /tf (tf2_msgs/TFMessage): odom_frame -> base_frame of every robot, with each odometry (the
  same stamp and pose);
- /tf_static (transient local): base_frame -> laser_frame from the world's laser mount, none
  when the two frames are one;
- in a world with a `localization:` block, map_frame -> each robot's odometry frame, the
  correction of sim_node.localization at its rate and delay. The odometry frame is then
  "<name>/" + odom_frame with a prefix.

The node publishes `/clock` (rosgraph_msgs/Clock) when publish_clock is set. `obstacles`
(MarkerArray, latched) shows the world; with moving circles it is republished at the laser's
rate. In a world with moving circles their true states go on `~/obstacle_states`
(std_msgs/String, JSON {time, obstacles: [{id, x, y, vx, vy, radius}]}) at the laser's rate. They
are for evaluation: a controller must never read them. `~/reset` (std_srvs/Empty) puts the world
back to its start and sim time back to 0. The engine applies the world's dynamics (command
latency, motor lag, odometry noise) to the commands as they arrive, as in a ROS-free run.

Timing: real_time_factor > 0 steps the engine at step_rate in sim time, real_time_factor sim
seconds per wall second. real_time_factor 0 is lockstep:
- After publishing the odometry of a step the node waits until every robot's cmd_vel (its
  answer) arrived, then steps at once.
- After lockstep_timeout wall seconds without an answer it steps anyway with the last commands.
  It then waits no more for a robot that did not answer while its last command was a stop, until
  it answers again. A controller without a goal sends nothing: one idle robot must not hold a
  fleet to a step per lockstep_timeout.
- A robot told to move is always waited for: a slow controller holds the loop rather than fall
  behind it.
- When no robot is waited for (every controller idle, or none), the world runs at real time, a
  step per dt of wall time. A robot's first answer after that does not step (it may answer an
  older odometry); its next one does.
Pair it with a controller that answers every odometry message (control_frequency 0).
Each robot's odometry and scan messages are built once and refilled at every step (rclpy
serializes a message when it is published).
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import (
    DurabilityPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from rclpy.signals import SignalHandlerOptions
from rclpy.time import Time as RosTime
from rclpy.timer import Timer
from rclpy.utilities import remove_ros_args, try_shutdown
from rosgraph_msgs.msg import Clock as ClockMessage
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String
from std_srvs.srv import Empty
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from pronav_core.types import STOP, Command, Pose2D
from pronav_ros import cdr
from pronav_ros.conversions import (
    ConversionError,
    collision_message,
    initial_pose_to_pose,
    mount_transform,
    obstacle_markers,
    obstacle_states_message,
    odometry_message,
    refill_odometry,
    refill_scan,
    scan_message,
    seconds_to_time,
    transform_message,
    twist_to_command,
)
from pronav_ros.node_runner import PUBLISHER_EVENTS, spin_until_stopped, stop_on_signals
from pronav_ros.parameters import (
    ParameterSpec,
    ParameterValue,
    check_updates,
    declare_parameters,
    unknown_parameters,
)
from sim_node.engine import Engine
from sim_node.localization import Correction, Localization
from sim_node.world import LaserMountSpec, World, WorldFileError, load_world

NODE_NAME = "pronav_simulator"
DEFAULT_WORLD = "demo.yaml"
MAX_CATCH_UP_STEPS = 50  # real time: more steps due at once than this and the node falls behind
SPIN_PERIOD = 0.05  # wall seconds between checks of the stop request
MOUNT_KEYS = ("x", "y", "z", "roll", "pitch", "yaw")
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
"""/tf as tf2_ros's TransformBroadcaster offers it."""
TF_STATIC_QOS = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
"""/tf_static as tf2_ros's StaticTransformBroadcaster offers it: a late subscriber gets it."""

SIMULATOR_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "world_file",
        "",
        "World YAML file (sim_node.world schema); empty: the shipped worlds/demo.yaml",
        read_only=True,
    ),
    ParameterSpec(
        "step_rate",
        20.0,
        "Engine steps per second of sim time; odometry is published at every step",
        minimum=1.0,
        maximum=1000.0,
        read_only=True,
    ),
    ParameterSpec(
        "real_time_factor",
        1.0,
        "Sim seconds per wall second; 0 is lockstep (step as "
        "soon as every robot answered the last odometry)",
        minimum=0.0,
        maximum=1000.0,
    ),
    ParameterSpec(
        "lockstep_timeout",
        1.0,
        "Lockstep: wall seconds to wait for the cmd_vel "
        "answering the last odometry before stepping with the last commands",
        minimum=0.001,
        maximum=60.0,
    ),
    ParameterSpec(
        "cmd_timeout",
        0.5,
        "Sim seconds without cmd_vel after which a robot is commanded to stop; 0 never stops it",
        minimum=0.0,
        maximum=3600.0,
    ),
    ParameterSpec(
        "publish_clock",
        True,
        "Publish /clock and stamp messages with sim time; false "
        "stamps them with the wall clock (for real_time_factor 1)",
        read_only=True,
    ),
    ParameterSpec(
        "odom_frame",
        "odom",
        "Frame of odometry poses (and of obstacle markers without a localization)",
        read_only=True,
    ),
    ParameterSpec(
        "base_frame",
        "base_link",
        "Child frame of the odometry and of odom_frame -> base_frame on /tf (the robot)",
        read_only=True,
    ),
    ParameterSpec(
        "laser_frame",
        "base_link",
        "Frame of the scans; another than base_frame gets the world's laser mount as "
        "base_frame -> laser_frame on /tf_static (a mount off the robot centre needs one)",
        read_only=True,
    ),
    ParameterSpec(
        "map_frame",
        "map",
        "World frame in a world with a localization block: map_frame -> odom_frame on /tf, "
        "obstacle markers and initial poses in it",
        read_only=True,
    ),
    ParameterSpec(
        "use_stamped_cmd_vel",
        False,
        "Subscribe cmd_vel as TwistStamped instead of Twist",
        read_only=True,
    ),
    ParameterSpec(
        "robot_namespaces",
        "auto",
        "auto: topics under /<robot name>/ when the world "
        "has several robots; always: also for a single robot",
        choices=("auto", "always"),
        read_only=True,
    ),
    ParameterSpec(
        "seed",
        0,
        "Seed of the laser and odometry noise",
        minimum=0,
        maximum=2**31 - 1,
        read_only=True,
    ),
)


class SimulatorStartupError(RuntimeError):
    """The node cannot start: a bad world file or parameter; the message says which."""


def shipped_world(name: str = DEFAULT_WORLD) -> Path:
    """A world file of the package: from the source tree, else from the installed share."""
    source = Path(__file__).resolve().parent.parent / "worlds" / name
    if source.is_file():
        return source
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        return Path(get_package_share_directory("pronav_ros")) / "worlds" / name
    except PackageNotFoundError:
        return source


@dataclass
class _RobotPorts:
    """One robot's topics and its latest command."""

    name: str
    prefix: str  # topic and frame prefix: "" or "<name>/"
    odom: Publisher
    scan: Publisher
    collision: Publisher
    odometry: Odometry
    odom_frame: str
    command: Command = STOP
    command_time: float = -math.inf  # sim time of the latest cmd_vel
    answered: bool = False
    awaited: bool = True  # lockstep: its answer is waited for (not after one it missed)
    stepped_alone: bool = False  # lockstep: stepped at real time since its last answer
    laser: LaserScan | None = None  # built at the first scan, refilled after


_RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
_LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


class SimulatorNode(Node):
    """The `pronav_simulator` node."""

    def __init__(self, parameter_overrides: Sequence[Parameter] = ()) -> None:
        super().__init__(
            NODE_NAME,
            parameter_overrides=list(parameter_overrides),
            automatically_declare_parameters_from_overrides=True,
        )
        self._values = self._declare_parameters()
        world_file = str(self._values["world_file"]) or str(shipped_world())
        self._world = self._load_world(world_file)
        self._engine = Engine(self._world, seed=int(self._values["seed"]))
        self._dt = 1.0 / float(self._values["step_rate"])
        self._laser_period = 1.0 / self._world.laser.rate
        self._last_scan_period = -1
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._localization = (
            Localization(self._world.localization) if self._world.localization else None
        )
        odom_frame = str(self._values["odom_frame"])
        self._world_frame = str(self._values["map_frame"]) if self._localization else odom_frame
        self._robots = self._open_robots()
        self._open_clock_and_transforms()
        self._open_world_views()
        self._rejections: set[str] = set()
        self._timer: Timer | None = None
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._restart()
        self.get_logger().info(
            f"world {world_file}: {len(self._world.robots)} robot(s), "
            f"{len(self._world.circles)} circle(s), "
            f"{len(self._world.moving_circles)} moving circle(s), "
            f"{len(self._world.polygons)} polygon(s); "
            f"{self._describe_timing()}"
        )

    # ------------------------------------------------------------ start-up
    def _declare_parameters(self) -> dict[str, ParameterValue]:
        """Declare the table; an unknown or invalid start-up value stops the node."""
        self._specs = {spec.name: spec for spec in SIMULATOR_PARAMETERS}
        unknown = unknown_parameters(self, SIMULATOR_PARAMETERS)
        if unknown:
            raise SimulatorStartupError(
                f"unknown parameter(s) {', '.join(unknown)}; known: {', '.join(self._specs)}"
            )
        try:
            return declare_parameters(self, SIMULATOR_PARAMETERS)
        except (ValueError, ParameterException) as error:
            raise SimulatorStartupError(f"parameter {error}") from None

    def _load_world(self, world_file: str) -> World:
        """The world of `world_file`, refused where /tf_static could not place its laser."""
        try:
            world = load_world(world_file)
        except WorldFileError as error:
            raise SimulatorStartupError(str(error)) from None
        base_frame, laser_frame = str(self._values["base_frame"]), str(self._values["laser_frame"])
        mount = world.laser.mount
        if laser_frame == base_frame and mount != LaserMountSpec():
            where = ", ".join(f"{name} {getattr(mount, name):g}" for name in MOUNT_KEYS)
            raise SimulatorStartupError(
                f"{world_file}: the laser is mounted off the robot centre ({where}): give "
                f"laser_frame a name other than base_frame '{base_frame}' (e.g. "
                "-p laser_frame:=laser) so that /tf_static can say where it is"
            )
        return world

    def _open_robots(self) -> dict[str, _RobotPorts]:
        """Each robot's publishers and subscriptions, under /<name>/ where namespaced."""
        namespaced = len(self._world.robots) > 1 or self._values["robot_namespaces"] == "always"
        odom_frame, base_frame = str(self._values["odom_frame"]), str(self._values["base_frame"])
        start = seconds_to_time(0.0)
        robots: dict[str, _RobotPorts] = {}
        for spec in self._world.robots:
            prefix = f"{spec.name}/" if namespaced else ""
            robot_odom = prefix + odom_frame if self._localization else odom_frame
            pose, velocity = self._engine.odometry(spec.name)
            ports = _RobotPorts(
                name=spec.name,
                prefix=prefix,
                odom=self.create_publisher(
                    Odometry, f"{prefix}odom", _RELIABLE, event_callbacks=PUBLISHER_EVENTS
                ),
                scan=self.create_publisher(
                    LaserScan,
                    f"{prefix}scan",
                    qos_profile_sensor_data,
                    event_callbacks=PUBLISHER_EVENTS,
                ),
                collision=self.create_publisher(
                    String, f"{prefix}collision", _RELIABLE, event_callbacks=PUBLISHER_EVENTS
                ),
                odometry=odometry_message(pose, velocity, start, robot_odom, prefix + base_frame),
                odom_frame=robot_odom,
            )
            robots[spec.name] = ports
            self._subscribe_robot(ports)
        return robots

    def _subscribe_robot(self, ports: _RobotPorts) -> None:
        command_type = TwistStamped if self._values["use_stamped_cmd_vel"] else Twist
        self.create_subscription(
            command_type,
            f"{ports.prefix}cmd_vel",
            functools.partial(self._on_command, ports),
            _RELIABLE,
        )
        self.create_subscription(
            PoseWithCovarianceStamped,
            f"{ports.prefix}initialpose",
            functools.partial(self._on_initial_pose, ports),
            _RELIABLE,
        )

    def _open_clock_and_transforms(self) -> None:
        """/clock (with publish_clock), /tf, and /tf_static with every robot's laser mount."""
        self._clock_pub = (
            self.create_publisher(
                ClockMessage, "/clock", _RELIABLE, event_callbacks=PUBLISHER_EVENTS
            )
            if self._values["publish_clock"]
            else None
        )
        self._clock_message = ClockMessage()
        self._tf_pub = self.create_publisher(
            TFMessage, "/tf", TF_QOS, event_callbacks=PUBLISHER_EVENTS
        )
        self._tf_frames = [
            (ports.odom_frame, ports.odometry.child_frame_id) for ports in self._robots.values()
        ]
        self._tf_static_pub = self.create_publisher(
            TFMessage, "/tf_static", TF_STATIC_QOS, event_callbacks=PUBLISHER_EVENTS
        )
        base_frame, laser_frame = str(self._values["base_frame"]), str(self._values["laser_frame"])
        if laser_frame != base_frame:
            start, mount = seconds_to_time(0.0), self._world.laser.mount
            self._tf_static_pub.publish(
                TFMessage(
                    transforms=[
                        mount_transform(
                            ports.prefix + base_frame, ports.prefix + laser_frame, start, mount
                        )
                        for ports in self._robots.values()
                    ]
                )
            )

    def _open_world_views(self) -> None:
        """The obstacle markers (latched), the moving obstacles' states and ~/reset."""
        self._markers_pub = self.create_publisher(
            MarkerArray, "obstacles", _LATCHED, event_callbacks=PUBLISHER_EVENTS
        )
        self._states_pub = (
            self.create_publisher(
                String, "~/obstacle_states", _RELIABLE, event_callbacks=PUBLISHER_EVENTS
            )
            if self._world.moving_circles
            else None
        )
        self.create_service(Empty, "~/reset", self._on_reset)

    # ------------------------------------------------------------ timing
    def _describe_timing(self) -> str:
        factor = float(self._values["real_time_factor"])
        rate = f"steps at {1.0 / self._dt:g} Hz"
        return f"{rate}, lockstep" if factor == 0.0 else f"{rate}, real-time factor {factor:g}"

    def _restart(self) -> None:
        """(Re)start the timing from the current sim time and publish the current state."""
        if self._timer is not None:
            self.destroy_timer(self._timer)
        factor = float(self._values["real_time_factor"])
        self._wall_start = self._steady.now().nanoseconds * 1e-9
        self._sim_start = self._engine.time
        if factor == 0.0:
            period = min(float(self._values["lockstep_timeout"]) / 4.0, 0.05)
            self._timer = self.create_timer(period, self._lockstep_watchdog, clock=self._steady)
        else:
            period = max(self._dt / factor, 0.001)
            self._timer = self.create_timer(period, self._real_time_tick, clock=self._steady)
        self._publish_markers()
        self._publish_state()

    def _wall_now(self) -> float:
        return float(self._steady.now().nanoseconds) * 1e-9

    def _real_time_tick(self) -> None:
        factor = float(self._values["real_time_factor"])
        target = self._sim_start + (self._wall_now() - self._wall_start) * factor
        due = math.floor((target - self._engine.time) / self._dt + 1e-9)
        if due > MAX_CATCH_UP_STEPS:
            self._reject(
                "timing",
                f"cannot keep up with real_time_factor {factor:g}: {due} steps behind, slipping",
            )
            self._wall_start, self._sim_start = self._wall_now(), self._engine.time
            due = MAX_CATCH_UP_STEPS
        for _ in range(due):
            self._advance()

    def _lockstep_watchdog(self) -> None:
        """Step after lockstep_timeout without every awaited answer; a robot that missed its
        answer while told to stand still (its controller idle, ended, or gone for cmd_timeout)
        is not awaited until it answers again; a driving one stays awaited however slow. With
        no robot awaited, step every dt of wall time: an idle world runs at real time."""
        waited = self._wall_now() - self._waiting_since
        if waited >= float(self._values["lockstep_timeout"]):
            for ports in self._robots.values():
                ports.awaited = ports.awaited and (ports.answered or self._command(ports) != STOP)
            self._advance()
        elif not any(ports.awaited for ports in self._robots.values()):
            # no robot to wait for (every controller idle): the steps of the wall time waited
            for _ in range(min(round(waited / self._dt), MAX_CATCH_UP_STEPS)):
                self._advance()
            for ports in self._robots.values():
                ports.stepped_alone = True

    def _command(self, ports: _RobotPorts) -> Command:
        """The robot's command now: its last cmd_vel, or STOP once that is cmd_timeout old."""
        timeout = float(self._values["cmd_timeout"])
        fresh = timeout == 0.0 or self._engine.time - ports.command_time <= timeout
        return ports.command if fresh else STOP

    def _advance(self) -> None:
        """One engine step with the robots' current commands, then publish the new state."""
        commands = {name: self._command(ports) for name, ports in self._robots.items()}
        for event in self._engine.step(commands, self._dt):
            self.get_logger().warning(
                f"collision: robot {event.robot} touched {event.obstacle} at "
                f"({event.x:.3f}, {event.y:.3f}), t = {event.time:.3f} s"
            )
            self._robots[event.robot].collision.publish(collision_message(event))
        self._publish_state()

    def _publish_state(self) -> None:
        """Publish /clock, then every robot's odometry, then their scans (when due).

        The scan comes after the odometry of its instant, as a laser driver publishes at the end
        of its sweep. A controller answers the odometry with what it knows, and works out the
        scan while the simulator steps (in lockstep the two overlap). Every odometry goes out
        before the first scan is cast, so that no robot's answer waits for the others' lasers."""
        now = self._engine.time
        if self._clock_pub is not None:
            stamp = seconds_to_time(now)
            self._clock_message.clock = stamp
            self._clock_pub.publish(self._clock_message)
        else:
            stamp = self.get_clock().now().to_msg()
        scan_period = math.floor(now / self._laser_period + 1e-9)
        scan_due = scan_period != self._last_scan_period
        self._last_scan_period = scan_period
        if scan_due and self._world.moving_circles:
            self._publish_moving(stamp)
        scan_due = scan_due and self._world.laser.publishes(now)
        poses = []
        for name, ports in self._robots.items():
            ports.answered = False
            pose, velocity = self._engine.odometry(name)
            refill_odometry(ports.odometry, pose, velocity, stamp)
            ports.odom.publish(ports.odometry)
            poses.append((pose.x, pose.y, pose.yaw))
        self._tf_pub.publish(cdr.planar_transforms(stamp, self._tf_frames, poses))
        if self._localization is not None:
            for correction in self._localization.update(now, self._corrections):
                self._tf_pub.publish(self._correction_message(correction, stamp))
        if scan_due:
            for ports in self._robots.values():
                ports.scan.publish(self._scan_message(ports, stamp))
        self._waiting_since = self._wall_now()

    def _corrections(self) -> dict[str, Pose2D]:
        return {name: self._engine.map_to_odom(name) for name in self._robots}

    def _correction_message(self, correction: Correction, now: Time) -> TFMessage:
        """map -> odom of every robot, stamped with the instant the correction describes."""
        if self._clock_pub is not None:
            stamp = seconds_to_time(correction.stamp)
        else:  # wall-clock stamps (real_time_factor 1): as long before now as in sim time
            late = Duration(seconds=self._engine.time - correction.stamp)
            stamp = (RosTime.from_msg(now) - late).to_msg()
        map_frame = str(self._values["map_frame"])
        return TFMessage(
            transforms=[
                transform_message(map_frame, self._robots[name].odom_frame, stamp, pose)
                for name, pose in correction.transforms.items()
            ]
        )

    def _scan_message(self, ports: _RobotPorts, stamp: Time) -> LaserScan:
        """The robot's scan now, in the message built at its first scan."""
        scan = self._engine.laser_scan(ports.name)
        if ports.laser is None:
            frame = ports.prefix + str(self._values["laser_frame"])
            ports.laser = scan_message(scan, stamp, frame, self._laser_period)
        else:
            refill_scan(ports.laser, scan, stamp)
        return ports.laser

    def _publish_markers(self) -> None:
        moving = self._engine.moving_obstacles()[0] if self._world.moving_circles else None
        self._markers_pub.publish(
            obstacle_markers(
                self._world, self._world_frame, seconds_to_time(self._engine.time), moving
            )
        )

    def _publish_moving(self, stamp: Time) -> None:
        """The moving circles where they are now: the markers and their true states."""
        circles, velocities = self._engine.moving_obstacles()
        self._markers_pub.publish(obstacle_markers(self._world, self._world_frame, stamp, circles))
        if self._states_pub is not None:
            self._states_pub.publish(
                obstacle_states_message(self._engine.time, circles, velocities)
            )

    # ------------------------------------------------------------ inputs
    def _reject(self, cause: str, message: str) -> None:
        """Log a refused input once per cause."""
        if cause not in self._rejections:
            self._rejections.add(cause)
            self.get_logger().warning(message)

    def _on_command(self, ports: _RobotPorts, message: Twist | TwistStamped) -> None:
        try:
            ports.command = twist_to_command(message)
        except ConversionError as error:
            self._reject(f"cmd_vel {error.cause}", f"{ports.prefix}cmd_vel refused: {error}")
            return
        ports.command_time = self._engine.time
        # after steps of its own the simulator may be a step ahead of this first answer (it
        # answers an older odometry): it does not step, the answer to the newest one does (or
        # lockstep_timeout), so that the loop does not run a step out of phase for good
        ports.answered, ports.awaited = not ports.stepped_alone, True
        ports.stepped_alone = False
        if float(self._values["real_time_factor"]) == 0.0 and all(
            robot.answered or not robot.awaited for robot in self._robots.values()
        ):
            self._advance()

    def _on_initial_pose(self, ports: _RobotPorts, message: PoseWithCovarianceStamped) -> None:
        try:
            pose = initial_pose_to_pose(message, self._world_frame)
            self._engine.set_pose(ports.name, pose)
        except ValueError as error:
            self.get_logger().warning(f"{ports.prefix}initialpose refused: {error}")
            return
        if self._localization is not None:
            self._localization.forget(ports.name)  # its odometry starts there again
        self.get_logger().info(
            f"robot {ports.name} placed at ({pose.x:.3f}, {pose.y:.3f}, {pose.yaw:.3f})"
        )

    def _on_reset(self, request: Empty.Request, response: Empty.Response) -> Empty.Response:
        del request
        self._engine.reset()
        if self._localization is not None:
            self._localization.reset()
        self._last_scan_period = -1
        for ports in self._robots.values():
            ports.command, ports.command_time = STOP, -math.inf
            ports.awaited = True  # a new start: every robot's answer is waited for again
        self.get_logger().info("world reset: sim time 0, robots at their start poses")
        self._restart()
        return response

    # ------------------------------------------------------------ parameters
    def _check_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        verdict = check_updates(self._specs, parameters)
        if not verdict.successful:
            self.get_logger().warning(f"parameter update refused: {verdict.reason}")
        return verdict

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        timing_changed = False
        for parameter in parameters:
            spec = self._specs.get(parameter.name)
            if spec is None:
                continue
            value: ParameterValue = parameter.value
            if isinstance(spec.default, float):
                value = float(value)
            self._values[parameter.name] = value
            timing_changed |= parameter.name in ("real_time_factor", "lockstep_timeout")
        if timing_changed:
            self._restart()
            self.get_logger().info(self._describe_timing())


def main(args: list[str] | None = None) -> int:
    """Entry point of `simulator [WORLD_FILE] [--ros-args ...]`: spin until Ctrl-C or SIGTERM.

    A bad world file or parameter prints one line naming it and exits with status 2.
    """
    arguments = sys.argv if args is None else args
    rclpy.init(args=arguments, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals()
    plain = remove_ros_args(arguments)[1:]
    if len(plain) > 1 or any(argument.startswith("-") for argument in plain):
        print(f"usage: simulator [WORLD_FILE] [--ros-args ...] (got {plain})", file=sys.stderr)
        try_shutdown()
        return 2
    overrides = [Parameter("world_file", value=plain[0])] if plain else []
    try:
        node = SimulatorNode(overrides)
    except SimulatorStartupError as error:
        print(f"{NODE_NAME}: {error}", file=sys.stderr)
        try_shutdown()
        return 2
    return spin_until_stopped(node, stop, SPIN_PERIOD)


if __name__ == "__main__":
    sys.exit(main())
