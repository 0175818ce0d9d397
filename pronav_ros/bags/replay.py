"""A bag's inputs through the core navigator, its commands compared with the recorded cmd_vel.

The replay walks the bag in time order, at equal times in the order the messages were written,
which is the order the recorder received them (with sim-time stamps many share a time; a
ROS-free run writes a step's inputs, then its outputs), and does what the controller node
(`pronav_ros.controller_node`) does with each message:
- odom, scan, goal_pose are converted by the node's own functions (`pronav_ros.conversions`,
  which duck-type rosbags messages as well as rclpy ones); a refused message leaves the previous
  good value in use; odometry time going back resets the navigator;
- /pronav_controller/parameters (see `topics`) sets the NavigatorConfig; a change starts a new
  navigator, as an accepted parameter update does in the node;
- each recorded cmd_vel is predicted: without a goal, or when odometry or scan is missing or
  older than odom_timeout / scan_timeout (bag time), the node publishes a zero command without
  stepping; with control_frequency 0 a command that no new odom or goal_pose triggered is the
  node's own zero (watchdog, shutdown); otherwise the navigator steps on an Observation whose
  time is the odometry header stamp, and the command is zero in REACHED, FAILED and STALE;
  REACHED and FAILED drop the goal; fresh inputs after STALE reset the navigator.
A bag of a ROS-free run (EpisodeBagWriter: one odom and one cmd_vel per step) replays the same
way, step for step. The first mismatching commands are listed as a readable diff.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from pronav_core.navigator import Navigator, NavigatorConfig
from pronav_core.types import STOP, Command, Controller, Goal, NavState, Observation, Pose2D, Scan
from pronav_ros import conversions
from pronav_ros.bags import topics
from pronav_ros.bags.errors import BagError
from pronav_ros.bags.reader import Bag, BagMessage

DEFAULT_TOLERANCE = 1e-6
"""Largest |dv| (m/s) or |dw| (rad/s) accepted between a replayed and a recorded command."""
NAVIGATOR_FIELDS = tuple(item.name for item in dataclasses.fields(NavigatorConfig))
STOPPED_STATES = frozenset({NavState.REACHED, NavState.FAILED, NavState.STALE})
FINAL_STATES = frozenset({NavState.REACHED, NavState.FAILED})


@dataclass(frozen=True)
class StepDifference:
    """A compared command: its time (s), both commands and the replayed state."""

    time: float
    recorded: Command
    replayed: Command
    state: str

    @property
    def difference(self) -> float:
        return max(abs(self.recorded.v - self.replayed.v), abs(self.recorded.w - self.replayed.w))


@dataclass(frozen=True)
class Comparison:
    """Recorded against replayed commands, step by step."""

    steps: tuple[StepDifference, ...]
    tolerance: float

    @property
    def max_dv(self) -> float:
        return max((abs(s.recorded.v - s.replayed.v) for s in self.steps), default=0.0)

    @property
    def max_dw(self) -> float:
        return max((abs(s.recorded.w - s.replayed.w) for s in self.steps), default=0.0)

    @property
    def max_difference(self) -> float:
        return max(self.max_dv, self.max_dw)

    @property
    def worst(self) -> StepDifference | None:
        return max(self.steps, key=lambda s: s.difference, default=None)

    @property
    def mismatches(self) -> tuple[StepDifference, ...]:
        return tuple(s for s in self.steps if not s.difference <= self.tolerance)

    @property
    def passed(self) -> bool:
        return bool(self.steps) and not self.mismatches

    def diff_table(self, limit: int = 10) -> str:
        """The first `limit` mismatching commands, one line each, for people."""
        lines = [f"{'time (s)':>10} {'v recorded':>11} {'v replayed':>11} {'w recorded':>11} "
                 f"{'w replayed':>11}  replayed state"]
        for step in self.mismatches[:limit]:
            lines.append(
                f"{step.time:10.3f} {step.recorded.v:11.6f} {step.replayed.v:11.6f} "
                f"{step.recorded.w:11.6f} {step.replayed.w:11.6f}  {step.state}")
        more = len(self.mismatches) - limit
        if more > 0:
            lines.append(f"... and {more} more")
        return "\n".join(lines)

    def as_dict(self) -> dict[str, Any]:
        worst = self.worst
        return {
            "commands": len(self.steps),
            "max_abs_dv": self.max_dv,
            "max_abs_dw": self.max_dw,
            "max_difference": self.max_difference,
            "worst_time": None if worst is None else worst.time,
            "tolerance": self.tolerance,
            "mismatches": len(self.mismatches),
            "first_mismatches": [
                {"time": s.time, "recorded": [s.recorded.v, s.recorded.w],
                 "replayed": [s.replayed.v, s.replayed.w], "state": s.state}
                for s in self.mismatches[:10]
            ],
            "passed": self.passed,
        }


@dataclass(frozen=True)
class Replay:
    """The outcome of replaying a bag: the comparison, and what the node did on its own."""

    comparison: Comparison
    navigator_steps: int
    node_commands: int  # zeros the node sends without a navigator step (no goal, stale, ...)
    refused_inputs: tuple[str, ...]
    defaulted_parameters: tuple[str, ...]


def command_of(message: BagMessage) -> Command:
    """The (v, w) of a recorded cmd_vel, Twist or TwistStamped."""
    stamped = message.msgtype == topics.TWIST_STAMPED_TYPE
    twist = message.message.twist if stamped else message.message
    return Command(float(twist.linear.x), float(twist.angular.z))


def navigator_config(parameters: dict[str, Any]) -> NavigatorConfig:
    """The NavigatorConfig of stored parameters (other names, node-only ones, are left out)."""
    return NavigatorConfig(**{name: parameters[name] for name in NAVIGATOR_FIELDS
                              if name in parameters})




@dataclass
class _Odometry:
    time: float
    pose: Pose2D
    velocity: Any
    received: float


@dataclass
class _NodeMirror:
    """The controller node's inputs and control logic, driven by bag messages."""

    bag: Bag
    make_controller: Callable[[NavigatorConfig], Controller]
    parameters: dict[str, Any] = field(default_factory=dict)
    controller: Controller | None = None
    odometry: _Odometry | None = None
    scan: tuple[Scan, float] | None = None
    goal: Goal | None = None
    triggered: bool = False
    stale: bool = False
    refused: list[str] = field(default_factory=list)
    steps: int = 0
    node_commands: int = 0

    @property
    def frame(self) -> str:
        return str(self.parameters.get("odom_frame", "odom"))

    def on_parameters(self, message: BagMessage) -> None:
        try:
            parameters = topics.parse_parameters_json(message.message.data)
        except ValueError as error:
            raise BagError(f"{self.bag.path}: {message.topic} at {message.timestamp} ns: "
                           f"{error}") from None
        if parameters == self.parameters and self.controller is not None:
            return
        try:
            config = navigator_config(parameters)
        except (TypeError, ValueError) as error:
            raise BagError(f"{self.bag.path}: stored navigator parameters are invalid: "
                           f"{error}") from None
        self.parameters = parameters
        self.controller = self.make_controller(config)

    def on_input(self, message: BagMessage) -> None:
        try:
            if message.topic == topics.ODOM:
                pose, velocity = conversions.odometry_to_state(message.message, self.frame)
                stamp = conversions.stamp_to_seconds(message.message.header.stamp)
                if self.odometry is not None and stamp < self.odometry.time:
                    self._controller().reset()
                self.odometry = _Odometry(stamp, pose, velocity, message.time)
                self.triggered = True
            elif message.topic == topics.SCAN:
                self.scan = (conversions.scan_to_core(message.message), message.time)
            elif message.topic == topics.GOAL:
                self.goal = conversions.goal_from_pose(message.message, self.frame)
                self.triggered = True
        except conversions.ConversionError as error:
            self.refused.append(f"{message.topic} at {message.time:.3f} s: {error}")

    def _controller(self) -> Controller:
        assert self.controller is not None, "replay() sets the parameters first"
        return self.controller

    def _is_stale(self, now: float) -> bool:
        if self.odometry is None or self.scan is None:
            return True
        odom_timeout = float(self.parameters.get("odom_timeout", float("inf")))
        scan_timeout = float(self.parameters.get("scan_timeout", float("inf")))
        return (now - self.odometry.received > odom_timeout
                or now - self.scan[1] > scan_timeout)

    def predict(self, message: BagMessage) -> tuple[Command, str]:
        """The command the node sent for this cmd_vel, and the state it was in."""
        controller = self._controller()
        triggered, self.triggered = self.triggered, False
        per_odometry = float(self.parameters.get("control_frequency", 0.0)) == 0.0
        if self.goal is None or (per_odometry and not triggered):
            self.node_commands += 1
            return STOP, "no step"
        if self._is_stale(message.time):
            self.stale = True
            self.node_commands += 1
            return STOP, NavState.STALE.value
        if self.stale:
            controller.reset()
            self.stale = False
        odometry, scan = self.odometry, self.scan
        assert odometry is not None and scan is not None
        result = controller.step(Observation(odometry.time, odometry.pose, odometry.velocity,
                                             self.goal, scan[0]))
        self.steps += 1
        if result.state in FINAL_STATES:
            self.goal = None
            controller.reset()
        command = STOP if result.state in STOPPED_STATES else result.command
        return command, result.state.value


def replay(
    bag: Bag,
    tolerance: float = DEFAULT_TOLERANCE,
    make_controller: Callable[[NavigatorConfig], Controller] = Navigator,
) -> Replay:
    """Replay the bag through a fresh navigator, as the node would, and compare the commands."""
    mirror = _NodeMirror(bag, make_controller)
    stored = bag.on(topics.CONTROLLER_PARAMETERS)
    if not stored:
        raise BagError(f"{bag.path}: no {topics.CONTROLLER_PARAMETERS}: not recorded from the "
                       "pronav navigator, nothing to replay")
    mirror.on_parameters(stored[0])  # in force from the start, also if recorded late
    compared: list[StepDifference] = []
    for message in bag.messages:
        if message.topic == topics.CONTROLLER_PARAMETERS:
            mirror.on_parameters(message)
        elif message.topic in (topics.ODOM, topics.SCAN, topics.GOAL):
            mirror.on_input(message)
        elif message.topic == topics.CMD_VEL:
            command, state = mirror.predict(message)
            compared.append(StepDifference(message.time - bag.start, command_of(message),
                                           command, state))
    if not compared:
        raise BagError(f"{bag.path}: no {topics.CMD_VEL} messages to compare")
    defaulted = tuple(name for name in NAVIGATOR_FIELDS if name not in mirror.parameters)
    return Replay(Comparison(tuple(compared), tolerance), mirror.steps, mirror.node_commands,
                  tuple(mirror.refused), defaulted)


def compare(
    times: Sequence[float], recorded: Iterable[Command], replayed: Iterable[Command],
    tolerance: float, states: Sequence[str] | None = None,
) -> Comparison:
    """Two command sequences of the same steps, compared (for a replay through a live node)."""
    recorded, replayed = list(recorded), list(replayed)
    if len(recorded) != len(replayed) or len(recorded) != len(times):
        raise ValueError(f"{len(times)} times, {len(recorded)} recorded and {len(replayed)} "
                         "replayed commands: the sequences do not line up")
    labels = states if states is not None else [""] * len(times)
    return Comparison(tuple(
        StepDifference(time, a, b, label)
        for time, a, b, label in zip(times, recorded, replayed, labels, strict=True)
    ), tolerance)
