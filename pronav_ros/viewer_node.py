"""Node `viewer` (pronav_viewer): a run served live to Foxglove over its WebSocket protocol.

Subscribes to the run's topics (relative names, so a namespace selects a robot) and logs each
message, converted by `foxglove_views`, on a typed foxglove-sdk channel of the same topic name,
served by foxglove-sdk's WebSocket server (subprotocol `foxglove.sdk.v1`) on ws://host:port:

  scan                           LaserScan        the laser
  odom                           PoseInFrame      the robot's pose
  /tf, /tf_static                FrameTransforms  the transforms as published (the scan's
                                                  frame placed through them)
  goal_pose                      PoseInFrame      the goal sent
  cmd_vel                        JSON             {linear, angular}
  pronav_controller/state        JSON             {data}: IDLE, TRACKING, ...
  pronav_controller/plan         PosesInFrame     the predicted path (42)
  pronav_controller/subgoal      PoseInFrame      the point steered to
  pronav_controller/histogram    SceneUpdate      the polar histogram (51)
  pronav_controller/obstacles    SceneUpdate      the controller's tracked obstacles
  pronav_controller/diagnostics  JSON             {name, level, message, values}
  obstacles                      SceneUpdate      the simulator's world
A message that cannot be converted is not served, its cause logged once (throttled).
A live server keeps nothing for clients that come later. The last message of each latched topic is
thus logged again every RELOG_PERIOD seconds: the controller's state and the simulator's world,
each published once, and for /tf_static every transform heard, one per child frame. Open Foxglove,
"Open connection", Foxglove WebSocket, ws://127.0.0.1:8765, and import the layout
config/foxglove_layout.json (docs/views.md).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import foxglove
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from foxglove import channels
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry, Path
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from pronav_ros import foxglove_views as views
from pronav_ros.cause_log import CauseLog
from pronav_ros.controller_params import NODE_NAME as CONTROLLER
from pronav_ros.node_runner import spin_until_stopped, stop_on_signals
from pronav_ros.parameters import ParameterSpec, declare_parameters

NODE_NAME = "pronav_viewer"
SPIN_PERIOD = 0.05
"""Wall seconds between checks of the stop request (Ctrl-C, SIGTERM)."""
RELOG_PERIOD = 1.0
"""Wall seconds between two logs of the last message of each latched topic."""

VIEWER_PARAMETER_SPECS: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "port",
        8765,
        "TCP port of the Foxglove WebSocket server (ws://host:port)",
        minimum=1,
        maximum=65535,
        read_only=True,
    ),
    ParameterSpec(
        "host",
        "127.0.0.1",
        "Address the server listens on; 127.0.0.1 keeps it to this machine",
        read_only=True,
    ),
)

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
WORLD = QoSProfile(
    depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
"""The simulator's obstacles: transient local, so the world published once arrives too (the
controller's marker arrays are volatile: a transient local subscription would not match)."""
TF = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
"""/tf as tf2_ros's TransformListener subscribes to it."""


@dataclass(frozen=True)
class Served:
    """One channel the viewer serves: the ROS topic it subscribes to (relative), the Foxglove
    channel's topic (relative, resolved the same way) and kind, and the conversion."""

    topic: str
    msg_type: Any
    qos: QoSProfile
    channel: str
    kind: str
    """A foxglove.channels class name for typed channels, "json:<schema>" for JSON ones."""
    convert: Callable[[Any], Any]
    latched: bool = False
    """Published once (the state, the world): the last message is logged again periodically."""
    accumulate: Callable[[Any, Any], Any] | None = None
    """How a latched topic's messages add up, (kept or None, new) -> kept, before conversion;
    None: the last one stands."""


def _served(
    topic: str,
    msg_type: Any,
    qos: QoSProfile,
    kind: str,
    convert: Callable[[Any], Any],
    latched: bool = False,
    channel: str | None = None,
    accumulate: Callable[[Any, Any], Any] | None = None,
) -> Served:
    return Served(topic, msg_type, qos, channel or topic, kind, convert, latched, accumulate)


SERVED: tuple[Served, ...] = (
    _served("scan", LaserScan, qos_profile_sensor_data, "LaserScanChannel", views.laser_scan),
    _served("odom", Odometry, RELIABLE, "PoseInFrameChannel", views.odometry_pose),
    _served("/tf", TFMessage, TF, "FrameTransformsChannel", views.frame_transforms),
    _served(
        "/tf_static",
        TFMessage,
        LATCHED,
        "FrameTransformsChannel",
        views.frame_transforms,
        latched=True,
        accumulate=views.merged_transforms,
    ),
    _served("goal_pose", PoseStamped, RELIABLE, "PoseInFrameChannel", views.pose_stamped),
    _served("cmd_vel", Twist, RELIABLE, "json:command", views.twist),
    _served(f"{CONTROLLER}/state", String, LATCHED, "json:state", views.state, latched=True),
    _served(f"{CONTROLLER}/plan", Path, RELIABLE, "PosesInFrameChannel", views.path),
    _served(
        f"{CONTROLLER}/subgoal", PoseStamped, RELIABLE, "PoseInFrameChannel", views.pose_stamped
    ),
    _served(
        f"{CONTROLLER}/histogram", MarkerArray, RELIABLE, "SceneUpdateChannel", views.scene_update
    ),
    _served(
        f"{CONTROLLER}/obstacles", MarkerArray, RELIABLE, "SceneUpdateChannel", views.scene_update
    ),
    _served(
        f"{CONTROLLER}/diagnostics",
        DiagnosticArray,
        RELIABLE,
        "json:diagnostics",
        views.diagnostics,
    ),
    _served("obstacles", MarkerArray, WORLD, "SceneUpdateChannel", views.scene_update, True),
)
"""What the viewer serves: the table behind its subscriptions, config/foxglove_layout.json and
docs/views.md."""


class ViewerStartupError(RuntimeError):
    """The server cannot start: the port is taken or the address cannot be bound."""


class ViewerNode(Node):
    """Subscribes to the run and logs it on Foxglove channels served over WebSocket."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        values = declare_parameters(self, list(VIEWER_PARAMETER_SPECS))
        self.host, self.port = str(values["host"]), int(values["port"])
        self._latched: dict[str, tuple[Any, Any]] = {}
        """Channel topic -> (channel, last message logged) of the latched topics."""
        self._heard: dict[str, Any] = {}
        """Channel topic -> what its messages added up to (Served.accumulate)."""
        self._skipped = CauseLog(self.get_logger().get_child("markers").warning)
        self._refused = CauseLog(self.get_logger().get_child("inputs").warning)
        for served in SERVED:
            self._serve(served)
        # the server last: a client then finds every channel registered (a subscription
        # that follows an advertise too closely can miss a channel still being added)
        try:
            self._server = foxglove.start_server(name="pronav", host=self.host, port=self.port)
        except Exception as error:  # foxglove-sdk raises its own RuntimeError subclasses
            raise ViewerStartupError(
                f"cannot serve on ws://{self.host}:{self.port}: {error}"
            ) from error
        self.create_timer(RELOG_PERIOD, self._relog)
        self.get_logger().info(f"serving the run to Foxglove on ws://{self.host}:{self.port}")

    def _serve(self, served: Served) -> None:
        """Subscribe the ROS topic; log each message, converted, on its channel."""
        name = self.resolve_topic_name(served.channel)
        source = self.resolve_topic_name(served.topic)
        if served.kind.startswith("json:"):
            channel = foxglove.Channel(name, schema=views.JSON_SCHEMAS[served.kind[5:]])
        else:
            channel = getattr(channels, served.kind)(name)

        def show(msg: Any) -> None:
            if served.accumulate is not None:
                msg = self._heard[name] = served.accumulate(self._heard.get(name), msg)
            try:
                message = served.convert(msg)
            except (ValueError, TypeError, OverflowError) as error:
                self._refused.report(
                    f"{source} {type(error).__name__}", f"{source} message not served: {error}"
                )
                return
            if isinstance(message, views.Drawn):
                for marker_type in message.skipped:
                    self._skipped.report(
                        f"{source} {marker_type}",
                        f"{source}: markers of type {marker_type} are not drawn in Foxglove",
                    )
                message = message.update
            channel.log(message)
            if served.latched:
                self._latched[name] = (channel, message)

        self.create_subscription(served.msg_type, served.topic, show, served.qos)

    def _relog(self) -> None:
        """Log the last message of each latched topic again, for clients that came since."""
        for channel, message in self._latched.values():
            channel.log(message)

    def close(self) -> None:
        """Stop the server (the last word before the node goes)."""
        self._server.stop()


def main(args: list[str] | None = None) -> int:
    """Entry point of `viewer`: serve until Ctrl-C or SIGTERM."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals()
    try:
        node = ViewerNode()
    except (ViewerStartupError, ValueError, ParameterException) as error:
        print(f"{NODE_NAME}: {error}", file=sys.stderr)
        try_shutdown()
        return 2
    return spin_until_stopped(node, stop, SPIN_PERIOD, last_word=node.close)


if __name__ == "__main__":
    sys.exit(main())
