"""A bag's inputs through the controller's supervisor; its commands against the recorded cmd_vel.

The replay makes the calls the controller node (`pronav_ros.controller_node`) makes, on the very
same ControlSupervisor (`pronav_core.navigation.supervisor`: staleness, odometry discontinuities,
the goal's lifecycle, control timing) and with the node's own conversions
(`pronav_ros.conversions`, which duck-type rosbags messages as well as rclpy ones):
- /pronav_controller/parameters (see `topics`) configures it: the NavigatorConfig and the node's
  timing (control_frequency, odom_timeout, scan_timeout; a bag without timeouts, a ROS-free
  run's, never grows stale); a change starts a new navigator, as in the node;
- odom, scan and goal_pose become its inputs; a refused message leaves the previous good value
  in use;
- /tf and /tf_static fill a tf2 buffer, each message before any input recorded after it, and
  goals and scans are placed through it as the node places them (`pronav_ros.frames`): the
  goal in the odometry frame, the laser's mount. Static transforms replay exactly; a moving
  one (map -> odom) is looked up as the bag's order has it, which may differ from the order
  in which the node had it;
- each recorded cmd_vel is compared with the supervisor's command for it.

Which inputs a command answered. A recorder receives topics in its own order, not in the order
the controller did (a lockstep simulator's next scan can reach it before the command that
answered the previous one). The node therefore publishes with each command, on ~/diagnostics,
its number, its trigger and the header stamps of the odometry, scan and goal it answered
(`command_record.record_values`).
With these records in the bag, each recorded cmd_vel is paired with its record and fed exactly
the inputs it answered. Those are every input up to the named ones, in bag order, the one that
triggered the step last. Then the call that triggered it is made: that odometry or goal
message, a timer tick, a watchdog check. The record also says when the node received the named
inputs and when it answered, on its node and steady clocks. The replay uses these instants: an
input fed before a named one of its topic takes that one's receipt. Staleness is thus decided
on the node's clocks, not on the recorder's, which may lag or batch on a busy machine. A
command without a record (the zero the node sends at shutdown) is the node's own zero.
Without records, bag order is cause order and bag time is sim time: a ROS-free run's
EpisodeBagWriter writes each step's inputs before its command. Inputs are then fed in bag
order, received at their bag time. A scan goes together with the odometry that follows it: the
ROS-free loop works a step's scan out at the step's pose before the step. A recorded command is
the last one the supervisor gave since the previous cmd_vel. With none, it is a watchdog check
(control timer tick with control_frequency > 0) at its time, or else the node's own zero.
The first mismatching commands are listed as a readable diff.

What a replay promises. On any supported library version (requirements.txt's and Ubuntu
24.04's, both in CI), each replayed command is within `tolerance` of the recorded one. The
navigator's values recorded with a command (N, a, the feasible paths, costs, ...) are compared
too. One that differs where the command agrees is a near tie: a decision that went the other
way on the last bits of an input, since another numpy, numba or LLVM rounds a sine otherwise.
It is reported as a near tie, with the margin (the largest command difference at such steps),
and does not fail the replay. `strict`: every value must agree as well, within `tolerance`.
That is the same-environment check; with tolerance 0 it is exact (`pronav replay --exact`).

Before it compares, the replay checks that the bag holds what it needs (`check_replayable`): the
controller's parameters, a goal, odometry, scans and recorded commands, and, in a recorder's bag,
the command records. A bag without one is refused with IncompleteBagError naming it.
"""

from __future__ import annotations

import bisect
import dataclasses
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.supervisor import (
    ControlOutput,
    ControlSupervisor,
    InputKind,
    Instant,
    OdometryInput,
    Response,
    ScanInput,
    SupervisorTiming,
    Trigger,
)
from pronav_core.types import STOP, Command, Controller
from pronav_ros import command_record, conversions, diagnostics
from pronav_ros.bags import topics
from pronav_ros.bags.errors import BagError, IncompleteBagError
from pronav_ros.bags.reader import Bag, BagMessage
from pronav_ros.frames import (
    Frames,
    GoalPlacement,
    MissingTransformError,
    ScanPlacement,
    apply_placement,
    tf2_module,
    transform_message,
)

DEFAULT_TOLERANCE = 1e-6
"""Largest |dv| (m/s) or |dw| (rad/s) accepted between a replayed and a recorded command."""
NAVIGATOR_FIELDS = tuple(item.name for item in dataclasses.fields(NavigatorConfig))
INPUT_TOPICS = (topics.ODOM, topics.SCAN, topics.GOAL)
TF_TOPICS = (topics.TF, topics.TF_STATIC)
FRAME_DEFAULTS: dict[str, Any] = {
    "odom_frame": "odom",
    "base_frame": "base_link",
    "max_laser_tilt": 0.1,
    "localization_jump_distance": 0.5,
    "transform_timeout": math.inf,
}
"""The node's TF parameters where a bag has none (a ROS-free run's, or one recorded before
they existed): the node's defaults, but a transform never grows old, as inputs never do."""
TRIGGER_TOPICS = {
    Trigger.ODOMETRY: topics.ODOM,
    Trigger.SCAN: topics.SCAN,
    Trigger.GOAL: topics.GOAL,
}
"""The input whose arrival made the node step, for the triggers that are an input."""
TAKEN_NAMES = {topics.ODOM: "odometry", topics.SCAN: "scan", topics.GOAL: "goal"}
"""The names of a command record's input counts (CommandRecord.taken), by topic."""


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
class ValueDifference:
    """A diagnostics value (the navigator's, published with a command) that differs: its time,
    its key, both values as text ("" when the replay has none) and the index of the command it
    came with in Comparison.steps."""

    time: float
    key: str
    recorded: str
    replayed: str
    step: int = -1


def same_value(recorded: str, replayed: str, tolerance: float) -> bool:
    """Whether two diagnostics values agree: numbers within `tolerance`, other text exactly."""
    try:
        a, b = float(recorded), float(replayed)
    except ValueError:
        return recorded == replayed
    return a == b or abs(a - b) <= tolerance or (math.isnan(a) and math.isnan(b))


@dataclass(frozen=True)
class Comparison:
    """Recorded against replayed commands, step by step, and the diagnostics values recorded
    with them (the navigator's N, a, costs, clearances, ... when the bag holds them)."""

    steps: tuple[StepDifference, ...]
    tolerance: float
    values_compared: int = 0
    value_mismatches: tuple[ValueDifference, ...] = ()
    strict: bool = False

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
    def near_ties(self) -> tuple[ValueDifference, ...]:
        """The values that differ where the command they came with agrees within tolerance."""
        return tuple(
            value
            for value in self.value_mismatches
            if 0 <= value.step < len(self.steps)
            and self.steps[value.step].difference <= self.tolerance
        )

    @property
    def near_tie_margin(self) -> float:
        """The largest command difference at the steps of the near ties (0.0 without any)."""
        return max((self.steps[value.step].difference for value in self.near_ties), default=0.0)

    @property
    def passed(self) -> bool:
        """Every command within tolerance; `strict`: every recorded value agreeing too."""
        return (
            bool(self.steps) and not self.mismatches and not (self.strict and self.value_mismatches)
        )

    def diff_table(self, limit: int = 10) -> str:
        """The first `limit` mismatching commands, one line each, for people."""
        lines = [
            f"{'time (s)':>10} {'v recorded':>11} {'v replayed':>11} {'w recorded':>11} "
            f"{'w replayed':>11}  replayed state"
        ]
        for step in self.mismatches[:limit]:
            lines.append(
                f"{step.time:10.3f} {step.recorded.v:11.6f} {step.replayed.v:11.6f} "
                f"{step.recorded.w:11.6f} {step.replayed.w:11.6f}  {step.state}"
            )
        more = len(self.mismatches) - limit
        if more > 0:
            lines.append(f"... and {more} more")
        if self.value_mismatches:
            lines.append(f"{'time (s)':>10} {'value':<16} {'recorded':>24} {'replayed':>24}")
            for value in self.value_mismatches[:limit]:
                lines.append(
                    f"{value.time:10.3f} {value.key:<16} {value.recorded:>24} {value.replayed:>24}"
                )
            more = len(self.value_mismatches) - limit
            if more > 0:
                lines.append(f"... and {more} more values")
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
                {
                    "time": s.time,
                    "recorded": [s.recorded.v, s.recorded.w],
                    "replayed": [s.replayed.v, s.replayed.w],
                    "state": s.state,
                }
                for s in self.mismatches[:10]
            ],
            "values_compared": self.values_compared,
            "value_mismatches": len(self.value_mismatches),
            "first_value_mismatches": [
                {"time": v.time, "key": v.key, "recorded": v.recorded, "replayed": v.replayed}
                for v in self.value_mismatches[:10]
            ],
            "strict": self.strict,
            "near_ties": len(self.near_ties),
            "near_tie_margin": self.near_tie_margin,
            "passed": self.passed,
        }


@dataclass(frozen=True)
class Replay:
    """The outcome of replaying a bag: the comparison, and what the node did on its own.

    paired_commands: recorded commands fed the inputs their record names (0: bag order).
    first_command: the node's number of the first recorded command (paired bags; None
    otherwise): above 1, the recording began after the run did, and the first commands
    recorded answer a navigator whose history the bag does not hold."""

    comparison: Comparison
    navigator_steps: int
    node_commands: int  # zeros the node sends without a navigator step (no goal, stale, ...)
    refused_inputs: tuple[str, ...]
    defaulted_parameters: tuple[str, ...]
    paired_commands: int = 0
    first_command: int | None = None
    untaken_inputs: int = 0  # inputs in the bag the node never took (dropped from its queue)


def command_of(message: BagMessage) -> Command:
    """The (v, w) of a recorded cmd_vel, Twist or TwistStamped."""
    stamped = message.msgtype == topics.TWIST_STAMPED_TYPE
    twist = message.message.twist if stamped else message.message
    return Command(float(twist.linear.x), float(twist.angular.z))


def command_records(bag: Bag) -> dict[int, command_record.CommandRecord]:
    """The records of the controller's diagnostics, by the position in bag.messages of the
    recorded cmd_vel each belongs to; empty when the bag has none or they do not line up.

    The node numbers its commands 1, 2, ...; the recorder has a contiguous run of them on
    cmd_vel and another on the diagnostics, each from the moment its subscription matched. The
    alignment is the one under which every record carries the very command recorded beside it
    (the first record's command places it; the most records paired decides between places)."""
    records: dict[int, command_record.CommandRecord] = {}
    for message in bag.on(topics.DIAGNOSTICS):
        try:
            record = command_record.parse_record(diagnostics.diagnostics_values(message.message))
        except conversions.ConversionError as error:
            raise BagError(
                f"{bag.path}: {message.topic} at {message.timestamp} ns: {error}"
            ) from None
        if record is not None:
            records[record.sequence] = record
    if not records:
        return {}
    positions = [
        position for position, message in enumerate(bag.messages) if message.topic == topics.CMD_VEL
    ]
    commands = [command_of(bag.messages[position]) for position in positions]
    first = records[min(records)]
    best: dict[int, command_record.CommandRecord] = {}
    for index, command in enumerate(commands):
        if command != first.command:
            continue
        offset = first.sequence - index  # the number of the first recorded cmd_vel
        paired = {
            position: records[offset + at]
            for at, position in enumerate(positions)
            if offset + at in records
        }
        if len(paired) > len(best) and all(
            commands[record.sequence - offset] == record.command for record in paired.values()
        ):
            best = paired
    return best


REQUIRED_TOPICS = (
    (topics.CONTROLLER_PARAMETERS, "the controller's parameters"),
    (topics.GOAL, "the goal"),
    (topics.ODOM, "odometry"),
    (topics.SCAN, "scans"),
    (topics.CMD_VEL, "the recorded commands"),
)
"""What every replay needs, with the words the refusal uses."""


def check_replayable(bag: Bag) -> None:
    """Raise IncompleteBagError naming every input or record the replay needs and the bag lacks.

    A recorder's bag (its custom_data says when each subscription began) must also hold the
    controller's command records: without them its commands cannot be paired with their inputs."""
    subscribed = _subscribed_at(bag)
    counts = {topic: summary.count for topic, summary in bag.topics.items()}
    missing = [
        (topic, f"no {topic} message ({what}){_late(topic, subscribed)}")
        for topic, what in REQUIRED_TOPICS
        if not counts.get(topic)
    ]
    if subscribed is not None and counts.get(topics.CMD_VEL) and not command_records(bag):
        missing.append(
            (
                topics.DIAGNOSTICS,
                f"no command records on {topics.DIAGNOSTICS}: the recorded commands cannot be "
                f"paired with the inputs they answered{_late(topics.DIAGNOSTICS, subscribed)}",
            )
        )
    if missing:
        reasons = "; ".join(reason for _, reason in missing)
        raise IncompleteBagError(
            f"{bag.path}: cannot replay: {reasons}", tuple(topic for topic, _ in missing)
        )


def _subscribed_at(bag: Bag) -> dict[str, int] | None:
    """When the recorder subscribed to each topic (ns), None for a bag not from the recorder."""
    text = bag.custom_data.get(topics.SUBSCRIBED_KEY)
    if text is None:
        return None
    try:
        return {str(topic): int(ns) for topic, ns in json.loads(text).items()}
    except (ValueError, AttributeError, TypeError):
        raise BagError(f"{bag.path}: custom_data {topics.SUBSCRIBED_KEY} = {text[:80]!r}") from None


def _late(topic: str, subscribed: Mapping[str, int] | None) -> str:
    """What the recorder's metadata tells of a topic it has no message of."""
    if subscribed is None:
        return ""
    if topic not in subscribed:
        return ": the recorder never subscribed to it (no publisher appeared while it ran)"
    return (
        f": the recorder subscribed to it at t = {subscribed[topic] / 1e9:.3f} s; anything "
        "published before that is not in the bag"
    )


def _stamp(message: BagMessage) -> float:
    return conversions.stamp_to_seconds(message.message.header.stamp)


def _answered_stamp(message: BagMessage) -> float:
    """The stamp a command record names for an input message: a scan's time as the controller
    took it (conversions.scan_time_of), any other message's header stamp."""
    if message.topic != topics.SCAN:
        return _stamp(message)
    try:
        return conversions.scan_time_of(conversions.scan_fields(message.message))
    except conversions.ConversionError:
        return _stamp(message)


class _Inputs:
    """One input topic of the bag (messages with their positions in bag.messages), each fed
    once, in bag order, up to a named message."""

    def __init__(self, bag: Bag, topic: str) -> None:
        self.messages = [
            (position, message)
            for position, message in enumerate(bag.messages)
            if message.topic == topic
        ]
        self.next = 0
        self._by_stamp: dict[float, list[int]] = {}
        for index, (_, message) in enumerate(self.messages):
            self._by_stamp.setdefault(_answered_stamp(message), []).append(index)

    def up_to(self, stamp: float | None) -> list[tuple[int, BagMessage]]:
        """The messages not fed yet up to the first one with header stamp `stamp`, that one
        last (none when no message still to feed has it: fed already, or never recorded)."""
        indices = self._by_stamp.get(stamp, []) if stamp is not None else []
        found = bisect.bisect_left(indices, self.next)
        if found == len(indices):
            return []
        end = indices[found] + 1
        messages, self.next = self.messages[self.next : end], end
        return messages


def _receipt(received: dict[str, Instant | None], topic: str) -> Instant:
    """The receipt a command record names for `topic` (a record names one for each input it
    names a stamp of, and only those are fed)."""
    instant = received[topic]
    assert instant is not None, f"a command record names a {topic} stamp without its receipt"
    return instant


class _MismatchError(Exception):
    """A command differed and the replay was asked to end there."""


class _Player:
    """The controller node's calls on a ControlSupervisor, made from bag messages."""

    def __init__(
        self,
        bag: Bag,
        make_controller: Callable[[NavigatorConfig], Controller],
        tolerance: float,
        stop_at_mismatch: bool,
        scans_apart: bool = False,
        strict: bool = False,
    ) -> None:
        self.bag = bag
        self.strict = strict
        self.scans_apart = scans_apart
        self.make_controller = make_controller
        self.tolerance = tolerance
        self.stop_at_mismatch = stop_at_mismatch
        self.parameters: dict[str, Any] = {}
        self.buffer: Any = None  # a tf2_py.BufferCore, made at the bag's first transform
        self.frames = Frames(None, "odom", "base_link", 0.0)
        self.goals = GoalPlacement(self.frames, 0.0, math.inf)
        self.scans = ScanPlacement(self.frames)
        self._positions = {id(message): position for position, message in enumerate(bag.messages)}
        self._transforms = [
            (position, message)
            for position, message in enumerate(bag.messages)
            if message.topic in TF_TOPICS
        ]
        self._transforms_fed = 0
        self.supervisor: ControlSupervisor | None = None
        self.refused: list[str] = []
        self.steps = 0
        self.node_commands = 0
        self.compared: list[StepDifference] = []
        self.values_compared = 0
        self.value_mismatches: list[ValueDifference] = []
        self._last_output: ControlOutput | None = None
        self._taken: Mapping[str, int] | None = None
        self.untaken = 0

    @property
    def frame(self) -> str:
        return str(self.parameters.get("odom_frame", "odom"))

    def _setting(self, name: str) -> Any:
        """A TF parameter of the bag, or FRAME_DEFAULTS'."""
        return self.parameters.get(name, FRAME_DEFAULTS[name])

    def _transforms_before(self, message: BagMessage) -> None:
        """Every /tf and /tf_static message recorded before `message` into the buffer."""
        position = self._positions[id(message)]
        while (
            self._transforms_fed < len(self._transforms)
            and self._transforms[self._transforms_fed][0] < position
        ):
            recorded = self._transforms[self._transforms_fed][1]
            self._transforms_fed += 1
            tf2 = tf2_module()
            if self.buffer is None:
                self.buffer = tf2.BufferCore()
                self.frames.buffer = self.buffer
            static = recorded.topic == topics.TF_STATIC
            for recorded_transform in recorded.message.transforms:
                transform = transform_message(recorded_transform)
                try:
                    if static:
                        self.buffer.set_transform_static(transform, "bag")
                    else:
                        self.buffer.set_transform(transform, "bag")
                except tf2.TransformException as error:
                    self.refused.append(f"{recorded.topic} at {recorded.time:.3f} s: {error}")

    def _supervisor(self) -> ControlSupervisor:
        assert self.supervisor is not None, "replay() sets the parameters first"
        return self.supervisor

    def on_parameters(self, message: BagMessage) -> None:
        try:
            parameters = topics.parse_parameters_json(message.message.data)
        except ValueError as error:
            raise BagError(
                f"{self.bag.path}: {message.topic} at {message.timestamp} ns: {error}"
            ) from None
        if parameters == self.parameters and self.supervisor is not None:
            return
        try:
            config = NavigatorConfig.from_parameters(parameters)
            timing = SupervisorTiming.from_parameters(parameters)
        except (TypeError, ValueError) as error:
            raise BagError(
                f"{self.bag.path}: stored navigator parameters are invalid: {error}"
            ) from None
        self.parameters = parameters
        self.frames.odom_frame = str(self._setting("odom_frame"))
        self.frames.base_frame = str(self._setting("base_frame"))
        self.frames.max_tilt = float(self._setting("max_laser_tilt"))
        self.goals.jump_distance = float(self._setting("localization_jump_distance"))
        self.goals.timeout = float(self._setting("transform_timeout"))
        self.scans.reframe()
        if self.supervisor is None:
            self.supervisor = ControlSupervisor(config, timing, self.make_controller)
        else:
            self.supervisor.configure(config, timing)

    def feed(
        self, message: BagMessage, received: Instant, scan: BagMessage | None = None
    ) -> ControlOutput | None:
        """One input message, received at `received`, to the supervisor; the command it
        answers with, if any. `scan`: with an odometry message, the scan given together
        (ControlSupervisor.on_odometry), received at the same instant."""
        supervisor = self._supervisor()
        msg = message.message
        self._transforms_before(message if scan is None else scan)
        try:
            if message.topic == topics.ODOM:
                pose, velocity = conversions.odometry_to_state(msg, self.frame)
                together = None if scan is None else self._scan_input(scan, received)
                output = self._counted(
                    supervisor.on_odometry(
                        OdometryInput(_stamp(message), pose, velocity, received), together
                    )
                )
                return self._refreshed(output, received) if together is not None else output
            if message.topic == topics.SCAN:
                scan_input = self._scan_input(message, received)
                if scan_input is None:
                    return None
                return self._refreshed(self._counted(supervisor.on_scan(scan_input)), received)
            placement = self.goals.receive(msg)
            return self._counted(apply_placement(supervisor, self.goals, placement, received, msg))
        except conversions.ConversionError as error:
            self.refused.append(f"{message.topic} at {message.time:.3f} s: {error}")
            kind = InputKind.ODOMETRY if message.topic == topics.ODOM else InputKind.GOAL
            supervisor.on_refused(kind, str(error), received)
            return None if scan is None else self.feed(scan, received)  # the scan on its own

    def _refreshed(self, output: ControlOutput | None, now: Instant) -> ControlOutput | None:
        """After a scan, as the node: a goal in a frame that moves against odom placed anew."""
        supervisor = self._supervisor()
        if not supervisor.has_goal:
            return output
        refreshed = self._counted(
            apply_placement(supervisor, self.goals, self.goals.refresh(now.node), now)
        )
        return output if refreshed is None else refreshed

    def _scan_input(self, message: BagMessage, received: Instant) -> ScanInput | None:
        """A scan message as the supervisor's input, placed on the robot through the bag's TF;
        None (and noted) when it is refused."""
        msg = message.message
        try:
            fields = conversions.scan_fields(msg)
            mount = self.scans.mount(
                self._supervisor(), msg.header.frame_id, _stamp(message), received
            )
            scan = conversions.fields_to_scan(fields, mount)
            scan_time = conversions.scan_time_of(fields)
        except conversions.ConversionError as error:
            self.refused.append(f"{message.topic} at {message.time:.3f} s: {error}")
            self._supervisor().on_refused(InputKind.SCAN, str(error), received)
            return None
        except MissingTransformError as missing:
            self.refused.append(f"{message.topic} at {message.time:.3f} s: {missing.reason}")
            return None
        return ScanInput(scan_time, scan, received)

    def between_steps(self, now: Instant, trigger: Trigger | None = None) -> ControlOutput | None:
        """The command at `now` that no input triggered: a control timer tick (`trigger`
        TIMER; without a trigger, whenever control_frequency > 0) or a watchdog check."""
        supervisor = self._supervisor()
        if trigger is Trigger.TIMER or (
            trigger is None and supervisor.timing.control_frequency > 0.0
        ):
            return self._counted(supervisor.on_timer(now))
        if supervisor.has_goal and supervisor.goal is None:  # as the node's watchdog
            placed = self._counted(
                apply_placement(supervisor, self.goals, self.goals.refresh(now.node), now)
            )
            if placed is not None:
                return placed
        return self._counted(supervisor.on_watchdog(now))

    def _counted(self, response: Response) -> ControlOutput | None:
        if response.output is not None and response.output.result is not None:
            self.steps += 1
        return response.output

    def compare(self, message: BagMessage, output: ControlOutput | None) -> None:
        """The recorded cmd_vel `message` against the supervisor's command for it."""
        if output is None or output.result is None:
            self.node_commands += 1
        command, state = (
            (STOP, "no step") if output is None else (output.command, output.state.value)
        )
        step = StepDifference(message.time - self.bag.start, command_of(message), command, state)
        self.compared.append(step)
        self._last_output = output
        if self.stop_at_mismatch and not step.difference <= self.tolerance:
            raise _MismatchError

    def compare_values(self, time: float, recorded: Mapping[str, str]) -> None:
        """The diagnostics values published with the last compared command against the replayed
        ones: the state and every value of the navigator's step (other keys are the node's)."""
        output, tolerance = self._last_output, self.tolerance
        if output is None:
            return
        replayed = {"state": output.state.value}
        if output.result is not None:
            replayed.update(
                (key, diagnostics.value_text(value))
                for key, value in output.result.diagnostics.items()
            )
        mismatched = False
        for key, text in replayed.items():
            self.values_compared += 1
            if not same_value(recorded.get(key, ""), text, tolerance):
                self.value_mismatches.append(
                    ValueDifference(
                        time - self.bag.start,
                        key,
                        recorded.get(key, ""),
                        text,
                        len(self.compared) - 1,
                    )
                )
                mismatched = True
        if mismatched and self.strict and self.stop_at_mismatch:
            raise _MismatchError

    def in_bag_order(self) -> None:
        """Inputs fed as they come, a scan with the odometry after it (on its own before it
        with scans_apart); each command the last one given since the previous."""
        given: ControlOutput | None = None
        held: BagMessage | None = None  # a scan waiting for the odometry of its step
        for message in self.bag.messages:
            if message.topic == topics.CONTROLLER_PARAMETERS:
                self.on_parameters(message)
            elif message.topic == topics.SCAN:
                if held is not None:  # two scans in one step: the first on its own
                    self.feed(held, Instant.on_one_clock(held.time))
                held = message
                if self.scans_apart:
                    self.feed(held, Instant.on_one_clock(held.time))
                    held = None
            elif message.topic in INPUT_TOPICS:
                together = held if message.topic == topics.ODOM else None
                held = None if together is not None else held
                output = self.feed(message, Instant.on_one_clock(message.time), together)
                given = output if output is not None else given
            elif message.topic == topics.CMD_VEL:
                if held is not None:  # a scan no odometry followed: on its own
                    output = self.feed(held, Instant.on_one_clock(held.time))
                    given, held = output if output is not None else given, None
                self.compare(
                    message,
                    given
                    if given is not None
                    else self.between_steps(Instant.on_one_clock(message.time)),
                )
                given = None
            elif message.topic == topics.DIAGNOSTICS:
                self.compare_values(message.time, diagnostics.diagnostics_values(message.message))

    def as_answered(self, records: dict[int, command_record.CommandRecord]) -> None:
        """Each recorded command fed the inputs its record names (see the module doc)."""
        inputs = {topic: _Inputs(self.bag, topic) for topic in INPUT_TOPICS}
        for position, message in enumerate(self.bag.messages):
            if message.topic == topics.CONTROLLER_PARAMETERS:
                self.on_parameters(message)
            elif message.topic == topics.CMD_VEL:
                record = records.get(position)
                self.compare(message, None if record is None else self.answer(record, inputs))
                if record is not None:
                    self.compare_values(message.time, record.values)

    def answer(
        self, record: command_record.CommandRecord, inputs: dict[str, _Inputs]
    ) -> ControlOutput | None:
        """The command of `record`: the inputs it names fed (the trigger last) at the
        receipts it names, then the call that made the node answer."""
        answered = record.answered
        named = {
            topics.ODOM: inputs[topics.ODOM].up_to(answered.odometry),
            topics.SCAN: inputs[topics.SCAN].up_to(answered.scan),
            topics.GOAL: inputs[topics.GOAL].up_to(answered.goal),
        }
        self._keep_taken(named, record.taken)
        received = {
            topics.ODOM: answered.odometry_received,
            topics.SCAN: answered.scan_received,
            topics.GOAL: answered.goal_received,
        }
        trigger_topic = TRIGGER_TOPICS.get(record.trigger)
        trigger = named[trigger_topic].pop() if trigger_topic and named[trigger_topic] else None
        for _, message in sorted(item for items in named.values() for item in items):
            self.feed(message, _receipt(received, message.topic))
        if trigger is not None:
            return self.feed(trigger[1], _receipt(received, trigger[1].topic))
        return self.between_steps(record.time, record.trigger)

    def _keep_taken(
        self, named: dict[str, list[tuple[int, BagMessage]]], taken: Mapping[str, int] | None
    ) -> None:
        """Drop from `named` the messages the node never took, by its counts since the last
        record: a node behind its inputs loses the oldest of a full queue, the recorder not."""
        if taken is not None and self._taken is not None:
            for topic, name in TAKEN_NAMES.items():
                arrived = taken[name] - self._taken[name]
                surplus = len(named[topic]) - arrived
                if arrived >= 0 and surplus > 0:
                    self.untaken += surplus
                    del named[topic][:surplus]
        self._taken = taken


def replay(
    bag: Bag,
    tolerance: float = DEFAULT_TOLERANCE,
    make_controller: Callable[[NavigatorConfig], Controller] = Navigator,
    *,
    stop_at_mismatch: bool = False,
    scans_apart: bool = False,
    strict: bool = False,
) -> Replay:
    """Replay the bag through a fresh supervisor, as the node would, and compare the commands.

    strict: the navigator's recorded values must agree too (see the module doc's promise).
    stop_at_mismatch: end at the first command beyond `tolerance` (strict: or value that
    differs), a quick verdict on whether a controller reproduces the bag; the comparison then
    holds the commands up to that one.
    scans_apart (bags without command records): each scan is given on its own as it comes, as a
    node takes a scan published before the odometry of its instant. It is placed forward from
    the previous odometry instead of at the pose of its step, as a ROS-free run observed it. The
    recorded commands then differ from the replayed ones by that placement."""
    check_replayable(bag)
    player = _Player(bag, make_controller, tolerance, stop_at_mismatch, scans_apart, strict)
    # in force from the start, also if recorded late
    player.on_parameters(bag.on(topics.CONTROLLER_PARAMETERS)[0])
    records = command_records(bag)
    first_command = None
    try:
        if records:
            player.as_answered(records)
        else:
            player.in_bag_order()
    except _MismatchError:
        pass
    if records:
        commands = [
            position
            for position, message in enumerate(bag.messages)
            if message.topic == topics.CMD_VEL
        ]
        position, record = min(records.items(), key=lambda item: item[1].sequence)
        first_command = record.sequence - commands.index(position)
    defaulted = tuple(name for name in NAVIGATOR_FIELDS if name not in player.parameters)
    return Replay(
        Comparison(
            tuple(player.compared),
            tolerance,
            player.values_compared,
            tuple(player.value_mismatches),
            strict,
        ),
        player.steps,
        player.node_commands,
        tuple(player.refused),
        defaulted,
        len(records),
        first_command,
        player.untaken,
    )


def compare(
    times: Sequence[float],
    recorded: Iterable[Command],
    replayed: Iterable[Command],
    tolerance: float,
    states: Sequence[str] | None = None,
) -> Comparison:
    """Two command sequences of the same steps, compared (for a replay through a live node)."""
    recorded, replayed = list(recorded), list(replayed)
    if len(recorded) != len(replayed) or len(recorded) != len(times):
        raise ValueError(
            f"{len(times)} times, {len(recorded)} recorded and {len(replayed)} "
            "replayed commands: the sequences do not line up"
        )
    labels = states if states is not None else [""] * len(times)
    return Comparison(
        tuple(
            StepDifference(time, a, b, label)
            for time, a, b, label in zip(times, recorded, replayed, labels, strict=True)
        ),
        tolerance,
    )
