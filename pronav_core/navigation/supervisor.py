"""ControlSupervisor: the rules around the navigator that the controller node and the replay share.

The navigator (`pronav_core.navigation.navigator`) answers one Observation at a time. Around
it a robot needs rules that no single observation can tell, and they live here, once:
- timing: with control_frequency 0 the navigator steps on every odometry message. It steps too
  on a goal that comes while the last odometry is still unanswered (a lockstep simulator waits
  for that answer). Otherwise it steps on the ticks of a control timer (`on_timer`).
- staleness: an odometry or a scan older than odom_timeout / scan_timeout on the node clock
  stops the robot (state STALE, zero command) at the next step or watchdog check. So does a
  node clock that stood still for clock_timeout on the steady clock. When the inputs are fresh
  again the goal resumes with a restarted navigator. Ages count on the node clock because the
  robot lives on it. On sim time nothing moves while the sim clock stands still. A lockstep
  simulator holds its clock until the slowest robot has answered, so an input is not old
  because the loop is slow. The steady clock only tells a clock that stopped (a dead
  simulator). That is the wall time since the latest odometry came that the node clock did not
  follow (steady age minus node age), beyond clock_timeout. On the wall clock the two ages
  agree.
- continuity: odometry that does not continue the last one restarts the navigator, so that
  neither its progress timer nor its law spans the break. Its time goes back (a simulation
  reset), or its pose moves farther than the robot can (REP-105: odom is continuous). Or it
  jumps ahead: its stamp leads the node clock at receipt by more than odom_timeout beyond the
  furthest it has led since the last break (or since the start, and at least 0). A node held
  up by a busy CPU takes its queued messages together, stamps apart, and is not fooled.
- goals: a new goal preempts the old one. A goal moved by at most goal_jump_distance is the
  same goal moving (the navigator intercepts it). REACHED and FAILED drop the goal, and the
  next goal starts from IDLE. So every goal's outcome is a change of state (one already reached
  announces REACHED again). A navigator that raises or commands a non-finite value fails the
  goal (FAILED) instead of killing the node.
- commands: zero in REACHED, FAILED and STALE; none at all while there is no goal.
- transforms: the node places goals and scans through TF and tells the supervisor which
  transform it lacks (`on_transform`). One missing for transform_timeout makes the robot STALE
  with the frame pair named; so does one a refused scan needs once scans are stale. A goal
  the node cannot place yet (its frame's transform not there) preempts the last one and holds
  the robot still, IDLE, until it is placed or its transform is missing too long.
- scans: the navigator works out what a scan says (`observe_scan`) as the scan arrives. It does
  so at the pose the robot had at the scan's stamp, from the latest odometry moved along its
  arc (its twist is known): back to a scan that lags it, forward to a scan that leads it. A
  laser and an odometry run on their own clocks. A scan stamped after the latest odometry is
  not held for the next one, so its work never delays the answer to an odometry. At most
  scan_lag_limit either way: a longer lag or lead means clocks out of step, and the scan is
  placed at the latest pose, with a Notice. A scan that comes before any odometry waits for
  the first one. The choice depends on stamps and on the order of arrival only, so a replay
  that feeds the same inputs in the same order observes the same scans.

It is ROS-free: inputs come in as core types with their header stamps and the Instant they were
received. Every call returns a Response: what to publish and what to log. What to publish is a
ControlOutput: command, state, reason, the navigator's StepResult and the stamps of the inputs
it answered. What to log are Notices, each with a cause, so that a node logs each cause once.
The controller node (`pronav_ros.controller_node`) makes these calls from messages and
publishes the results; `pronav replay` makes the very same calls from a bag.
"""

from __future__ import annotations

import enum
import math
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.navigator import Navigator
from pronav_core.paper.kinematics import integrate_unicycle
from pronav_core.types import (
    STOP,
    Command,
    Controller,
    Goal,
    NavState,
    Observation,
    Pose2D,
    Scan,
    StepResult,
    Velocity,
)

POSE_JUMP_DISTANCE = 0.5
"""Metres an odometry pose may move between two messages beyond twice what linear_speed covers
in the time between them; more is a jump (a relocalised or broken source): the law restarts."""
STOPPED_STATES = frozenset({NavState.REACHED, NavState.FAILED, NavState.STALE})
"""States in which the command is zero."""
FINAL_STATES = frozenset({NavState.REACHED, NavState.FAILED})
"""States that end a goal: it is dropped and the navigator restarts."""


@dataclass(frozen=True)
class Instant:
    """A moment on the node clock (s; sim time with use_sim_time) and on the steady clock (s)."""

    node: float
    steady: float

    @classmethod
    def on_one_clock(cls, time: float) -> Instant:
        """A moment of a single timeline (a bag's time): both clocks read the same."""
        return cls(time, time)


@dataclass(frozen=True)
class SupervisorTiming:
    """The node-only parameters the rules use (the names are the node's parameter names).

    control_frequency: 0 = a step on every odometry message (Hz otherwise: the caller's timer).
    odom_timeout, scan_timeout: age (s, node clock) beyond which an input is stale.
    scan_lag_limit: the longest lag or lead (s) of a scan's stamp from the latest odometry's
    that is bridged by moving the pose along the odometry's arc, back or forward. A longer one
    is taken for clocks out of step, and the scan is placed at the latest pose (with a Notice).
    clock_timeout: steady seconds the node clock may stand still (fall behind the steady clock)
    since the latest odometry before the inputs are stale: a stopped clock, not a slow one.
    transform_timeout: age (s, node clock) beyond which a transform missing since is stale.
    """

    control_frequency: float = 0.0
    odom_timeout: float = math.inf
    scan_timeout: float = math.inf
    scan_lag_limit: float = 0.3
    clock_timeout: float = math.inf
    transform_timeout: float = math.inf

    @classmethod
    def from_parameters(cls, values: Mapping[str, object]) -> SupervisorTiming:
        """The timing of parameter values; a name that is missing keeps its default here
        (a bag of a ROS-free run stores no timeouts: its inputs never grow stale)."""
        defaults = cls()

        def number(name: str, default: float) -> float:
            value = values.get(name, default)
            if not isinstance(value, int | float):
                raise TypeError(f"{name} = {value!r} is not a number")
            return float(value)

        return cls(
            control_frequency=number("control_frequency", defaults.control_frequency),
            odom_timeout=number("odom_timeout", defaults.odom_timeout),
            scan_timeout=number("scan_timeout", defaults.scan_timeout),
            scan_lag_limit=number("scan_lag_limit", defaults.scan_lag_limit),
            clock_timeout=number("clock_timeout", defaults.clock_timeout),
            transform_timeout=number("transform_timeout", defaults.transform_timeout),
        )


@dataclass(frozen=True)
class OdometryInput:
    """An odometry message as core values: header stamp (s), pose and velocity, receipt."""

    stamp: float
    pose: Pose2D
    velocity: Velocity
    received: Instant


@dataclass(frozen=True)
class ScanInput:
    """A laser scan as a core Scan with its header stamp (s) and receipt."""

    stamp: float
    scan: Scan
    received: Instant


@dataclass(frozen=True)
class GoalInput:
    """A goal in the odometry frame with its header stamp (s) and receipt; goal None: a goal
    the node cannot place in the odometry frame yet (its transform is missing)."""

    stamp: float
    goal: Goal | None
    received: Instant


class InputKind(enum.Enum):
    """An input that can go stale, and the word a reason names it by."""

    ODOMETRY = "odometry"
    SCAN = "scans"
    GOAL = "goals"


@dataclass(frozen=True)
class Refusal:
    """Why the latest message of an input was refused (its frame, stamp, size, transform) and
    when: kept until the input is accepted again, so that a STALE reason can name it."""

    cause: str
    received: Instant


@dataclass(frozen=True)
class Staleness:
    """Which input is stale (its cause: "odometry", "clock", "scan", "transform odom <- map")
    and why, in words."""

    cause: str
    reason: str


@dataclass(frozen=True)
class MissingTransform:
    """A transform the node needs and TF cannot give: the frame pair ("odom <- map"), why
    (naming the pair: "no transform odom <- map: ..."), since when (node clock), and whether
    the goal waits for it."""

    pair: str
    reason: str
    since: Instant
    holds_goal: bool = False


class Trigger(enum.Enum):
    """What made the supervisor answer with a command."""

    ODOMETRY = "odometry"  # control_frequency 0: an odometry message
    SCAN = "scan"  # the navigator failed working out a scan (a fault: the robot is stopped)
    GOAL = "goal"  # control_frequency 0: a goal while the last odometry was unanswered
    TIMER = "timer"  # a tick of the control timer
    WATCHDOG = "watchdog"  # inputs found stale between steps


class NoticeKind(enum.Enum):
    """What a Notice is about; the node logs each kind with its own logger and severity."""

    DISCONTINUITY = "discontinuity"  # odometry that does not continue the last (a warning)
    GOAL = "goal"  # a new, moving or preempting goal (information)
    FAULT = "fault"  # the navigator raised or commanded a non-finite value (an error)
    RESUMED = "resumed"  # inputs fresh again after STALE (information)
    CLOCKS = "clocks"  # scan stamps lag or lead odometry beyond scan_lag_limit (a warning)
    STALE = "stale"  # still STALE, for another input than the one named (a warning)


@dataclass(frozen=True)
class Notice:
    """Something to log: its kind, its cause (the same for every occurrence) and the message."""

    kind: NoticeKind
    cause: str
    message: str


@dataclass(frozen=True)
class AnsweredInputs:
    """Header stamps (s) of the odometry, scan and goal a command answers (None: none held),
    and when each was received: what decided their ages, so that a replay can decide alike."""

    odometry: float | None
    scan: float | None
    goal: float | None
    odometry_received: Instant | None
    scan_received: Instant | None
    goal_received: Instant | None


@dataclass(frozen=True)
class ControlOutput:
    """A command to publish, why, and in which state.

    time: the moment of the answer (the receipt of the input that triggered it, or the tick).
    observation and result: the navigator's step, None when the supervisor stopped the robot
    without one (STALE, a navigator fault).
    """

    command: Command
    state: NavState
    previous_state: NavState
    reason: str
    trigger: Trigger
    time: Instant
    answered: AnsweredInputs
    observation: Observation | None = None
    result: StepResult | None = None

    @property
    def state_changed(self) -> bool:
        return self.state is not self.previous_state


@dataclass(frozen=True)
class Response:
    """The answer to one input or tick: a command to publish (or None) and what to log first."""

    output: ControlOutput | None = None
    notices: tuple[Notice, ...] = ()


NO_RESPONSE = Response()


def input_age(received: Instant, now: Instant) -> float:
    """Age (s) of an input on the node clock; inf when the node clock went back past it (it
    belongs to a timeline that was reset)."""
    node_age = now.node - received.node
    return math.inf if node_age < 0.0 else node_age


def clock_standstill(received: Instant, now: Instant) -> float:
    """Steady seconds since `received` that the node clock did not follow: its steady age minus
    its node age.

    That is about 0 on the wall clock and negative on a sim clock faster than the wall. On a sim
    clock that stopped, it is the wall time since it stopped.
    """
    return (now.steady - received.steady) - (now.node - received.node)


def result_reason(result: StepResult) -> str:
    """The reason shown with a navigator step: the range to the goal (and the heading left to
    turn to at the goal), or the state."""
    goal_range = result.diagnostics.get("range")
    heading_error = result.diagnostics.get("goal_heading_error")
    if isinstance(goal_range, float) and math.isfinite(goal_range):
        if isinstance(heading_error, float):
            return (
                f"{goal_range:.3f} m to the goal, turning to its heading "
                f"({heading_error:+.3f} rad to go)"
            )
        return f"{goal_range:.3f} m to the goal"
    return result.state.value.lower()


class ControlSupervisor:
    """The navigator with the node's rules around it (see the module doc): inputs in, commands
    out. `make_controller` builds the navigator from a config (a replay may pass another)."""

    def __init__(
        self,
        config: NavigatorConfig,
        timing: SupervisorTiming | None = None,
        make_controller: Callable[[NavigatorConfig], Controller] = Navigator,
    ) -> None:
        self._make_controller = make_controller
        self._config = config
        self._timing = timing if timing is not None else SupervisorTiming()
        self._controller = make_controller(config)
        self._odometry: OdometryInput | None = None
        self._scan: ScanInput | None = None
        self._goal: GoalInput | None = None
        self._state = NavState.IDLE
        self._reason = "no goal"
        self._stale_cause = ""  # the cause of the last STALE (Staleness.cause)
        self._answered = True  # nothing is waiting for an answer before the first odometry
        self._scan_observed = True  # the held scan was observed (or needs no observing)
        self._lead = 0.0  # furthest (s) an odometry stamp led the node clock (module doc)
        self._refusals: dict[InputKind, Refusal] = {}
        self._missing: dict[str, MissingTransform] = {}

    # ------------------------------------------------------------ configuration
    @property
    def config(self) -> NavigatorConfig:
        return self._config

    @property
    def timing(self) -> SupervisorTiming:
        return self._timing

    def configure(self, config: NavigatorConfig, timing: SupervisorTiming) -> None:
        """Accepted parameters: a new navigator (the law restarts from the current pose); the
        inputs, the goal and the state are kept."""
        self._config = config
        self._timing = timing
        self._controller = self._make_controller(config)

    # ------------------------------------------------------------------- state
    @property
    def state(self) -> NavState:
        """The state of the last command (IDLE before the first)."""
        return self._state

    @property
    def reason(self) -> str:
        return self._reason

    @property
    def goal(self) -> Goal | None:
        """The goal pursued; None before the first, after REACHED or FAILED, and while the
        goal waits for its transform."""
        return None if self._goal is None else self._goal.goal

    @property
    def has_goal(self) -> bool:
        """Whether a goal is held, placed in the odometry frame or waiting for its transform."""
        return self._goal is not None

    def input_ages(self, now: Instant) -> tuple[float, float]:
        """Ages (s, node clock) of the last odometry and scan (inf: none yet)."""
        return (
            math.inf if self._odometry is None else input_age(self._odometry.received, now),
            math.inf if self._scan is None else input_age(self._scan.received, now),
        )

    def refusal(self, kind: InputKind) -> Refusal | None:
        """The refusal of `kind` since it was last accepted (None: none)."""
        return self._refusals.get(kind)

    def stale_reason(self, now: Instant) -> str | None:
        """Why the inputs cannot be used at `now` (none yet, or too old); None when fresh. An
        input refused since it was last accepted is named with the refusal's cause."""
        stale = self._staleness(now)
        return None if stale is None else stale.reason

    def _staleness(self, now: Instant) -> Staleness | None:
        """The stale input at `now` and why (None: all fresh)."""
        timing = self._timing
        if self._odometry is None:
            return Staleness(
                "odometry", self._with_refusal(InputKind.ODOMETRY, "no odometry received yet")
            )
        age = input_age(self._odometry.received, now)
        if age > timing.odom_timeout:
            return Staleness(
                "odometry",
                self._with_refusal(
                    InputKind.ODOMETRY,
                    f"odometry {age:.2f} s old (odom_timeout {timing.odom_timeout:g} s)",
                ),
            )
        standstill = clock_standstill(self._odometry.received, now)
        if standstill > timing.clock_timeout:
            return Staleness(
                "clock",
                f"node clock stood still {standstill:.2f} s since the last odometry "
                f"(clock_timeout {timing.clock_timeout:g} s): is the clock source alive?",
            )
        for missing in self._missing.values():
            if input_age(missing.since, now) > timing.transform_timeout:
                return Staleness(f"transform {missing.pair}", missing.reason)
        if self._scan is None:
            return self._stale_scan("no scan received yet")
        age = input_age(self._scan.received, now)
        if age > timing.scan_timeout:
            return self._stale_scan(
                f"scan {age:.2f} s old (scan_timeout {timing.scan_timeout:g} s)"
            )
        return None

    def _stale_scan(self, reason: str) -> Staleness:
        """Stale scans, named by the missing transform that keeps them out, if any."""
        for missing in self._missing.values():
            return Staleness(f"transform {missing.pair}", missing.reason)
        return Staleness("scan", self._with_refusal(InputKind.SCAN, reason))

    def _with_refusal(self, kind: InputKind, reason: str) -> str:
        """`reason`, led by the cause of the refusals that kept `kind` from arriving."""
        refusal = self._refusals.get(kind)
        if refusal is None:
            return reason
        return f"{kind.value} refused: {refusal.cause} ({reason})"

    # ------------------------------------------------------------------ inputs
    def on_refused(self, kind: InputKind, cause: str, now: Instant) -> None:
        """A message of `kind` was refused for `cause` (frame, stamp, size, a missing
        transform): no step, but a STALE reason names it until `kind` is accepted again."""
        self._refusals[kind] = Refusal(cause, now)

    def on_odometry(self, odometry: OdometryInput, scan: ScanInput | None = None) -> Response:
        """New odometry; with control_frequency 0, a step answering it.

        `scan`: the scan of the same instant, given together (a ROS-free loop, or a bag of one,
        works out a step's scan at the step's pose before the step): observed at the odometry's
        pose before the step. A node gives scans to on_scan as they arrive."""
        if scan is not None:
            self._scan = scan
            self._scan_observed = False
            self._refusals.pop(InputKind.SCAN, None)
        notices: tuple[Notice, ...] = ()
        previous = self._odometry
        lead = odometry.stamp - odometry.received.node
        if previous is not None and (
            discontinuity := self._discontinuity(previous, odometry, lead)
        ):
            notices = (discontinuity,)
            self._controller.reset()
            self._lead = lead
        self._lead = max(self._lead, lead)
        self._odometry = odometry
        self._refusals.pop(InputKind.ODOMETRY, None)
        self._answered = False
        observed = self._observe_scan(Trigger.ODOMETRY, odometry.received)
        notices += observed.notices
        if observed.output is not None:
            return Response(observed.output, notices)
        if self._timing.control_frequency != 0.0:
            return Response(None, notices)
        response = self._step(odometry.received, Trigger.ODOMETRY)
        return Response(response.output, notices + response.notices)

    def on_scan(self, scan: ScanInput) -> Response:
        """A new scan, used from the next step on and observed now, at the pose of its stamp
        (module doc); before any odometry, observed with the first. A command only when
        observing it failed: the robot is stopped."""
        self._scan = scan
        self._scan_observed = False
        self._refusals.pop(InputKind.SCAN, None)
        return self._observe_scan(Trigger.SCAN, scan.received)

    def on_goal(self, goal: GoalInput) -> Response:
        """A goal: new, the same, moving or preempting; with control_frequency 0 and the last
        odometry unanswered (no goal was active), a step answering it now."""
        previous = self.goal
        self._goal = goal
        self._refusals.pop(InputKind.GOAL, None)
        if goal.goal is None and previous is not None:
            self._controller.reset()  # the old goal is preempted by one not yet placed
        if previous is None and self._state in FINAL_STATES:
            # a new goal starts from IDLE: its outcome is a change of state even when it is
            # the last goal's (a goal reached at once announces REACHED again)
            self._state = NavState.IDLE
        notices = self._goal_notices(previous, goal.goal)
        if self._timing.control_frequency != 0.0 or self._answered:
            return Response(None, notices)
        response = self._step(goal.received, Trigger.GOAL)
        return Response(response.output, notices + response.notices)

    def on_goal_relocated(self, goal: Goal) -> None:
        """The goal, given in a frame that moves against the odometry frame (map), is somewhere
        else in it now (a localization correction): pursued there, its stamp and receipt kept."""
        if self._goal is not None:
            self._goal = GoalInput(self._goal.stamp, goal, self._goal.received)

    def on_transform(
        self, pair: str, reason: str | None, now: Instant, holds_goal: bool = False
    ) -> None:
        """A transform the node needs (`pair`, "odom <- map") is missing for `reason` (kept with
        the time it first went missing), or is there again (reason None)."""
        if reason is None:
            self._missing.pop(pair, None)
            return
        previous = self._missing.get(pair)
        since = now if previous is None else previous.since
        self._missing[pair] = MissingTransform(pair, reason, since, holds_goal)

    def on_timer(self, now: Instant) -> Response:
        """A tick of the control timer (control_frequency > 0): a step, if a goal is active."""
        return self._step(now, Trigger.TIMER)

    def on_watchdog(self, now: Instant) -> Response:
        """A check between steps: with a goal, inputs grown stale stop the robot (once)."""
        if self._goal is None or self._state is NavState.STALE:
            return NO_RESPONSE
        stale = self._staleness(now)
        if stale is None:
            return NO_RESPONSE
        return self._stop_stale(stale, Trigger.WATCHDOG, now)

    # ---------------------------------------------------------------- internals
    def _discontinuity(
        self, previous: OdometryInput, odometry: OdometryInput, lead: float
    ) -> Notice | None:
        """A Notice when odometry does not continue the last one.

        Its time went back, or jumped ahead of the node clock (its stamp `lead`s it: module
        doc). Or its pose moved farther than the robot can in the time between the two.
        """
        restart = "the navigator restarts from the current pose"
        stamp, pose = odometry.stamp, odometry.pose
        elapsed = stamp - previous.stamp
        if elapsed < 0.0:
            return Notice(
                NoticeKind.DISCONTINUITY,
                "odom time back",
                f"odometry time went back from {previous.stamp:.3f} s to "
                f"{stamp:.3f} s (simulation reset?): {restart}",
            )
        if lead > self._lead + self._timing.odom_timeout:
            waited = max(odometry.received.node - previous.received.node, 0.0)
            return Notice(
                NoticeKind.DISCONTINUITY,
                "odom time ahead",
                f"odometry time jumped {elapsed:.3f} s ahead while the node clock "
                f"moved {waited:.3f} s: {restart}",
            )
        moved = math.hypot(pose.x - previous.pose.x, pose.y - previous.pose.y)
        if moved > POSE_JUMP_DISTANCE + 2.0 * self._config.linear_speed * elapsed:
            return Notice(
                NoticeKind.DISCONTINUITY,
                "odom jump",
                f"odometry jumped {moved:.3f} m in {elapsed:.3f} s (REP-105: odom is "
                f"continuous): {restart}",
            )
        return None

    def _goal_notices(self, previous: Goal | None, goal: Goal | None) -> tuple[Notice, ...]:
        if goal is None:
            return ()
        if previous is None:
            return (Notice(NoticeKind.GOAL, "new", f"goal ({goal.x:.3f}, {goal.y:.3f}) accepted"),)
        if goal == previous:
            return ()
        if math.hypot(goal.x - previous.x, goal.y - previous.y) <= self._config.goal_jump_distance:
            return (
                Notice(
                    NoticeKind.GOAL,
                    "moving",
                    f"goal moves to ({goal.x:.3f}, {goal.y:.3f}): intercepting it",
                ),
            )
        return (
            Notice(
                NoticeKind.GOAL,
                "preempt",
                f"goal ({goal.x:.3f}, {goal.y:.3f}) replaces ({previous.x:.3f}, {previous.y:.3f})",
            ),
        )

    def _observe_scan(self, trigger: Trigger, now: Instant) -> Response:
        """The held scan to the navigator's observe_scan, at the pose of its stamp (module doc),
        once there is an odometry to place it from."""
        scan, odometry, goal = self._scan, self._odometry, self._goal
        if self._scan_observed or scan is None or odometry is None:
            return NO_RESPONSE
        self._scan_observed = True
        if goal is None or goal.goal is None or self._state is NavState.STALE:
            return NO_RESPONSE  # no goal to observe for; a stale robot's navigator restarts
        pose, notices = self._scan_pose(scan.stamp, odometry)
        time = scan.stamp if not notices else odometry.stamp
        try:
            self._controller.observe_scan(
                Observation(time, pose, odometry.velocity, goal.goal, scan.scan)
            )
        except Exception as error:  # as in a step: a navigator fault stops the robot
            return self._fault(
                type(error).__name__,
                f"navigator observe_scan raised {error!r}\n" + traceback.format_exc(),
                trigger,
                now,
                notices,
            )
        return Response(None, notices)

    def _scan_pose(
        self, stamp: float, odometry: OdometryInput
    ) -> tuple[Pose2D, tuple[Notice, ...]]:
        """Where the robot was at a scan's `stamp`: the latest odometry moved along its arc by
        the scan's lead (back for a lag); the latest pose, with a Notice, beyond
        scan_lag_limit either way (clocks out of step)."""
        pose, velocity = odometry.pose, odometry.velocity
        lead = stamp - odometry.stamp
        limit = self._timing.scan_lag_limit
        if abs(lead) > limit:  # the stamp is not trusted: the latest pose and time
            relation = "before" if lead < 0.0 else "after"
            return pose, (
                Notice(
                    NoticeKind.CLOCKS,
                    "scan lag" if lead < 0.0 else "scan lead",
                    f"scan stamped {abs(lead):.3f} s {relation} the latest odometry (beyond "
                    f"scan_lag_limit {limit:g} s: are the laser's and the odometry's clocks "
                    "in step?): placed at the latest pose",
                ),
            )
        if lead == 0.0:
            return pose, ()
        x, y, yaw = integrate_unicycle(pose.x, pose.y, pose.yaw, velocity.v, velocity.w, lead)
        return Pose2D(float(x), float(y), float(yaw)), ()

    def _step(self, now: Instant, trigger: Trigger) -> Response:
        """One control step at `now`: STALE, or the navigator's answer with the rules applied."""
        goal = self._goal
        if goal is None:
            return NO_RESPONSE
        stale = self._staleness(now)
        if stale is not None:
            return self._stop_stale(stale, trigger, now)
        if goal.goal is None:  # waiting for its transform: held still
            return Response(self._output(STOP, NavState.IDLE, self._waiting_text(), trigger, now))
        odometry, scan = self._odometry, self._scan
        assert odometry is not None and scan is not None
        notices: tuple[Notice, ...] = ()
        if self._state is NavState.STALE:
            notices = (
                Notice(NoticeKind.RESUMED, "resumed", "inputs are fresh again: resuming the goal"),
            )
            self._controller.reset()
        observation = Observation(
            odometry.stamp, odometry.pose, odometry.velocity, goal.goal, scan.scan
        )
        try:
            result = self._controller.step(observation)
        except Exception as error:  # a navigator fault must stop the robot, not kill the node
            return self._fault(
                type(error).__name__,
                f"navigator step raised {error!r}\n" + traceback.format_exc(),
                trigger,
                now,
                notices,
            )
        command = result.command
        if not (math.isfinite(command.v) and math.isfinite(command.w)):
            return self._fault(
                "non-finite command", f"navigator commanded {command}", trigger, now, notices
            )
        if result.state in STOPPED_STATES:
            command = STOP
        output = self._output(
            command, result.state, result_reason(result), trigger, now, observation, result
        )
        if result.state in FINAL_STATES:
            self._drop_goal()
        return Response(output, notices)

    def _stop_stale(self, stale: Staleness, trigger: Trigger, now: Instant) -> Response:
        """Robot stopped, state STALE; a Notice when it was STALE already for another cause."""
        restated = self._state is NavState.STALE and stale.cause != self._stale_cause
        self._stale_cause = stale.cause
        output = self._output(STOP, NavState.STALE, stale.reason, trigger, now)
        if not restated:
            return Response(output)
        return Response(
            output,
            (Notice(NoticeKind.STALE, stale.cause, f"STALE: {stale.reason}; robot still stopped"),),
        )

    def _waiting_text(self) -> str:
        for missing in self._missing.values():
            if missing.holds_goal:
                return f"goal waits for transform {missing.pair}"
        return "goal waits for its transform"

    def _fault(
        self, cause: str, message: str, trigger: Trigger, now: Instant, notices: tuple[Notice, ...]
    ) -> Response:
        """The navigator failed at a step: robot stopped, state FAILED, goal dropped."""
        output = self._output(STOP, NavState.FAILED, message.splitlines()[0], trigger, now)
        self._drop_goal()
        return Response(output, (*notices, Notice(NoticeKind.FAULT, cause, message)))

    def _drop_goal(self) -> None:
        self._goal = None
        self._controller.reset()

    def _output(
        self,
        command: Command,
        state: NavState,
        reason: str,
        trigger: Trigger,
        now: Instant,
        observation: Observation | None = None,
        result: StepResult | None = None,
    ) -> ControlOutput:
        previous, self._state, self._reason = self._state, state, reason
        self._answered = True
        odometry, scan, goal = self._odometry, self._scan, self._goal
        answered = AnsweredInputs(
            odometry=None if odometry is None else odometry.stamp,
            scan=None if scan is None else scan.stamp,
            goal=None if goal is None else goal.stamp,
            odometry_received=None if odometry is None else odometry.received,
            scan_received=None if scan is None else scan.received,
            goal_received=None if goal is None else goal.received,
        )
        return ControlOutput(
            command, state, previous, reason, trigger, now, answered, observation, result
        )


class SupervisedController:
    """A controller under the node's rules, for ROS-free runs: the Controller protocol.

    Each control step's observation becomes the inputs the node would receive: a new or moved
    goal, then the odometry with the step's new scan given together (the ROS-free loop works
    the scan out at the step's pose). Each is stamped and received at the observation's time on
    one clock, and the supervisor's answer to the odometry is the step's. So a ROS-free run
    (`sim_node.episode`) sees what the node does. A laser that stops publishing leaves the robot
    STALE with a zero command after scan_timeout, and the goal resumes from a restarted
    controller when scans return. With fresh inputs the answers are the controller's own, bit
    for bit.

    scans_apart: each scan goes to on_scan on its own before the step's odometry, as a node's
    callbacks give it (placed from the previous odometry, moved along its arc), instead of
    together with the odometry.
    """

    def __init__(
        self,
        config: NavigatorConfig,
        timing: SupervisorTiming,
        make_controller: Callable[[NavigatorConfig], Controller] = Navigator,
        scans_apart: bool = False,
    ) -> None:
        self.config = config
        self.timing = timing
        self.scans_apart = scans_apart
        self._make_controller = make_controller
        self.reset()

    def reset(self) -> None:
        self._supervisor = ControlSupervisor(self.config, self.timing, self._make_controller)
        self._goal: Goal | None = None
        self._scan: tuple[float, Scan] | None = None

    def observe_scan(self, observation: Observation) -> None:
        """The scan goes to the supervisor with the step's other inputs, as the node gets it."""
        if observation.scan is not None:
            self._scan = (observation.time, observation.scan)

    def step(self, observation: Observation) -> StepResult:
        now = Instant.on_one_clock(observation.time)
        if observation.goal is not None and observation.goal != self._goal:
            self._goal = observation.goal
            self._supervisor.on_goal(GoalInput(observation.time, observation.goal, now))
        scan = None
        if self._scan is not None:
            stamp, taken = self._scan
            scan = ScanInput(stamp, taken, Instant.on_one_clock(stamp))
            self._scan = None
        if scan is not None and self.scans_apart:
            self._supervisor.on_scan(scan)
            scan = None
        response = self._supervisor.on_odometry(
            OdometryInput(observation.time, observation.pose, observation.velocity, now), scan
        )
        output = response.output
        if output is None:  # no goal: the node sends nothing, a base holds still
            return StepResult(STOP, self._supervisor.state)
        if output.result is not None and output.result.command == output.command:
            return output.result
        return StepResult(output.command, output.state, diagnostics={"reason": output.reason})
