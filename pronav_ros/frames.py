"""TF for the controller: goals in the odometry frame, the laser's mount, from a tf2 buffer.

Shared by the node (a `tf2_ros.Buffer` its TransformListener fills) and `pronav replay` (a
`tf2_py.BufferCore` fed the bag's /tf and /tf_static), so that both place goals and scans
alike. Every lookup is immediate (no timeout: a callback never waits for TF); what TF cannot
give raises MissingTransformError, naming the frame pair, and the caller retries later.
tf2_py (which imports rclpy) is imported when a buffer is first used, so that a bag without
transforms replays without rclpy.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, TransformStamped

from pronav_core.navigation.supervisor import (
    NO_RESPONSE,
    ControlSupervisor,
    GoalInput,
    Instant,
    Notice,
    NoticeKind,
    Response,
)
from pronav_core.transforms import Transform, TransformError, planar_mount
from pronav_core.types import LASER_AT_ORIGIN, Goal
from pronav_ros.conversions import LaserMount, goal_from_pose, seconds_to_time, stamp_to_seconds

if TYPE_CHECKING:
    import tf2_py as tf2

LATEST = Time()
"""Time zero: tf2's latest transform."""


def tf2_module() -> ModuleType:
    """tf2_py (BufferCore and tf2's exceptions), imported on first use."""
    return importlib.import_module("tf2_py")


def frame_pair(target: str, source: str) -> str:
    """How a reason names a transform: "odom <- map" (target <- source, as TF's lookup)."""
    return f"{target} <- {source}"


class MissingTransformError(Exception):
    """A transform TF cannot give now (not yet, or no longer), or one that cannot be used;
    since: when it was last good (s, node clock), None when it never was."""

    def __init__(self, pair: str, reason: str, since: float | None = None) -> None:
        super().__init__(reason)
        self.pair = pair
        self.reason = reason
        self.since = since


@dataclass(frozen=True)
class Lookup:
    """A transform from TF: the transform, its stamp (s; 0 for static transforms only) and a
    note when the one asked for was not held and the latest was used instead."""

    transform: Transform
    stamp: float
    note: str | None = None


def transform_message(recorded: Any) -> TransformStamped:
    """A geometry_msgs/TransformStamped of a bag's (rosbags) one, as tf2's buffer takes it."""
    message = TransformStamped()
    header, transform = recorded.header, recorded.transform
    message.header.stamp.sec, message.header.stamp.nanosec = header.stamp.sec, header.stamp.nanosec
    message.header.frame_id, message.child_frame_id = header.frame_id, recorded.child_frame_id
    t, r = transform.translation, transform.rotation
    translation, rotation = message.transform.translation, message.transform.rotation
    translation.x, translation.y, translation.z = t.x, t.y, t.z
    rotation.x, rotation.y, rotation.z, rotation.w = r.x, r.y, r.z, r.w
    return message


def _transform(stamped: object, pair: str) -> Transform:
    t = stamped.transform.translation  # type: ignore[attr-defined]
    r = stamped.transform.rotation  # type: ignore[attr-defined]
    try:
        return Transform.checked((t.x, t.y, t.z), (r.x, r.y, r.z, r.w))
    except TransformError as error:
        raise MissingTransformError(pair, f"transform {pair} refused: {error}") from None


class Frames:
    """The controller's lookups: goal frame -> odometry frame, scan frame -> robot frame.

    A static laser mount is looked up once per frame and kept (the odometry and scan paths do
    no lookup for it again); a moving one at each scan's stamp."""

    def __init__(
        self, buffer: tf2.BufferCore | None, odom_frame: str, base_frame: str, max_tilt: float
    ) -> None:
        self.buffer = buffer
        self.odom_frame = odom_frame
        self.base_frame = base_frame
        self.max_tilt = max_tilt
        self._mounts: dict[str, LaserMount] = {}

    def lookup(self, target: str, source: str, stamp: float | None) -> Lookup:
        """target <- source at `stamp` (s; None or 0: the latest). A stamp the buffer no longer
        holds, or not yet, takes the latest, with a note."""
        pair = frame_pair(target, source)
        if self.buffer is None:
            raise MissingTransformError(pair, f"no transform {pair}: no TF data")
        tf2 = tf2_module()
        note = None
        try:
            if stamp:
                try:
                    return self._lookup(target, source, seconds_to_time(stamp), pair)
                except tf2.ExtrapolationException as error:
                    note = (
                        f"transform {pair} at {stamp:.3f} s is not held ({_first_line(error)}): "
                        "the latest used"
                    )
            found = self._lookup(target, source, LATEST, pair)
        except tf2.TransformException as error:
            raise MissingTransformError(
                pair, f"no transform {pair}: {_first_line(error)}"
            ) from None
        return Lookup(found.transform, found.stamp, note)

    def _lookup(self, target: str, source: str, time: Time, pair: str) -> Lookup:
        assert self.buffer is not None
        stamped = self.buffer.lookup_transform_core(target, source, time)
        return Lookup(_transform(stamped, pair), stamp_to_seconds(stamped.header.stamp))

    def moves_with_robot(self, frame: str) -> bool:
        """Whether `frame` is the robot frame or joined to the odometry frame through it (a
        goal there, "2 m ahead of me", is placed once, not followed as the robot moves)."""
        if frame == self.base_frame:
            return True
        if self.buffer is None:
            return False
        tf2 = tf2_module()
        try:
            chain = self.buffer._chain(self.odom_frame, LATEST, frame, LATEST, self.odom_frame)
        except tf2.TransformException:
            return False
        return self.base_frame in chain

    def laser_mount(self, frame: str, stamp: float) -> LaserMount:
        """The planar mount of a laser whose scans are in `frame`, taken at `stamp` (s): the
        origin for scans in the robot frame (no lookup); MissingTransformError when TF cannot give
        it or it is tilted beyond max_tilt."""
        if frame == self.base_frame:
            return LaserMount(frame, LASER_AT_ORIGIN)
        kept = self._mounts.get(frame)
        if kept is not None:
            return kept
        found = self.lookup(self.base_frame, frame, None)
        static = found.stamp == 0.0
        if not static:
            found = self.lookup(self.base_frame, frame, stamp)
        try:
            planar = planar_mount(found.transform, self.max_tilt)
        except TransformError as error:
            pair = frame_pair(self.base_frame, frame)
            raise MissingTransformError(pair, f"transform {pair} refused: {error}") from None
        mount = LaserMount(frame, planar.pose, planar.mirrored)
        if static:
            self._mounts[frame] = mount
        return mount


class ScanPlacement:
    """Scans placed on the robot for the supervisor: the mount of their frame (the origin for
    scans in the robot frame: no lookup), and the frame pair TF cannot give reported missing
    until a scan is placed again."""

    def __init__(self, frames: Frames) -> None:
        self.frames = frames
        self.missing_pair: str | None = None
        self._origin = LaserMount(frames.base_frame, LASER_AT_ORIGIN)

    def mount(
        self, supervisor: ControlSupervisor, frame: str, stamp: float, now: Instant
    ) -> LaserMount:
        """The mount of a scan in `frame` at `stamp`; MissingTransformError (told to the
        supervisor) when TF cannot give it."""
        if frame == self._origin.frame:
            mount = self._origin
        else:
            try:
                mount = self.frames.laser_mount(frame, stamp)
            except MissingTransformError as missing:
                if self.missing_pair not in (None, missing.pair):
                    supervisor.on_transform(str(self.missing_pair), None, now)
                self.missing_pair = missing.pair
                supervisor.on_transform(missing.pair, missing.reason, now)
                raise
        if self.missing_pair is not None:
            supervisor.on_transform(self.missing_pair, None, now)
            self.missing_pair = None
        return mount

    def reframe(self) -> None:
        """The robot frame changed (a replay's parameters)."""
        self._origin = LaserMount(self.frames.base_frame, LASER_AT_ORIGIN)


@dataclass(frozen=True)
class Placement:
    """Where the goal is in the odometry frame now: goal None while TF cannot place it
    (`missing` says why); notes to log (a stamp not held, a correction that jumped)."""

    goal: Goal | None
    missing: MissingTransformError | None = None
    notes: tuple[str, ...] = ()
    first: bool = False
    """The goal's first placement (it waited for its transform until now)."""


class GoalPlacement:
    """A goal message placed in the odometry frame through TF, and kept there as TF changes.

    A goal in the odometry frame needs no lookup. One in another frame is transformed at its
    stamp (the latest for stamp 0, or when the stamp is no longer held). A frame that moves
    against the odometry frame without the robot (map) is followed. `refresh` looks the latest
    transform up and moves the goal when it changed. It notes a correction that moved the goal
    by more than `jump_distance`. It calls the transform missing when its latest is older than
    `timeout` on the node clock. A frame that moves with the robot (base_link: "2 m ahead of
    me") is placed once. A goal TF cannot place yet is retried at each refresh."""

    def __init__(self, frames: Frames, jump_distance: float, timeout: float) -> None:
        self.frames = frames
        self.jump_distance = jump_distance
        self.timeout = timeout
        self.message: PoseStamped | None = None
        self.pair: str | None = None
        self.replaced_pair: str | None = None
        """The transform the previous goal needed (its missing entry is cleared)."""
        self._follow = False
        self._used: Transform | None = None
        self._goal: Goal | None = None
        self._missing = False  # the last placement said the transform was missing

    def receive(self, message: PoseStamped) -> Placement:
        """A new goal message; ConversionError when its values cannot be a goal."""
        frame, odom = message.header.frame_id, self.frames.odom_frame
        if frame == odom:
            goal = goal_from_pose(message, odom)  # refused values raise before any state
            self.replaced_pair, self.pair = self.pair, None
            self.message, self._follow, self._used, self._goal = message, False, None, goal
            self._missing = False
            return Placement(goal)
        goal_from_pose(message, odom, Transform())  # the message's own values checked first
        self.replaced_pair, self.pair = self.pair, frame_pair(odom, frame)
        self.message, self._follow, self._used, self._goal = message, False, None, None
        self._missing = False
        placement = self._place(stamp_to_seconds(message.header.stamp), None)
        assert placement is not None  # a goal not placed before is always a new placement
        return placement

    def refresh(self, now: float) -> Placement | None:
        """The goal again at node time `now` (s): a new Placement when it moved, was placed at
        last, or its transform went missing or old; None when nothing changed."""
        if self.message is None or self.pair is None:
            return None
        if self._goal is None:  # not placed yet: at its stamp, as when it came
            return self._place(stamp_to_seconds(self.message.header.stamp), now)
        if not self._follow:
            return None
        return self._place(None, now)

    def _place(self, stamp: float | None, now: float | None) -> Placement | None:
        assert self.message is not None and self.pair is not None
        frame = self.message.header.frame_id
        try:
            found = self.frames.lookup(self.frames.odom_frame, frame, stamp)
        except MissingTransformError as missing:
            self._missing = True
            return Placement(self._goal, missing)
        if (
            stamp is None
            and now is not None
            and found.stamp != 0.0
            and now - found.stamp > self.timeout
        ):
            # the goal stays where the last transform put it; the supervisor stops the robot
            self._missing = True
            return Placement(
                self._goal,
                MissingTransformError(
                    self.pair,
                    f"transform {self.pair} is {now - found.stamp:.2f} s old "
                    f"(transform_timeout {self.timeout:g} s)",
                    since=found.stamp,
                ),
            )
        if self._goal is not None and found.transform == self._used:
            if not self._missing:
                return None
            self._missing = False  # fresh again, unchanged: the supervisor is told so
            return Placement(self._goal)
        self._missing = False
        goal = goal_from_pose(self.message, self.frames.odom_frame, found.transform)
        notes: tuple[str, ...] = () if found.note is None else (found.note,)
        previous = self._goal
        if previous is not None:
            moved = math.hypot(goal.x - previous.x, goal.y - previous.y)
            if moved > self.jump_distance:
                notes += (
                    f"transform {self.pair} jumped: the goal moves {moved:.3f} m in "
                    f"'{self.frames.odom_frame}' (localization_jump_distance "
                    f"{self.jump_distance:g} m)",
                )
        first = previous is None
        if first:  # decided once TF knows the frame
            self._follow = not self.frames.moves_with_robot(frame)
        self._used, self._goal = found.transform, goal
        return Placement(goal, None, notes, first)


def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def apply_placement(
    supervisor: ControlSupervisor,
    goals: GoalPlacement,
    placement: Placement | None,
    now: Instant,
    message: PoseStamped | None = None,
) -> Response:
    """A placement to the supervisor: a new goal `message` (received at `now`) or, without
    one, a refresh of the goal held; its missing transform reported, its notes as Notices."""
    if placement is None:
        return NO_RESPONSE
    # one cause per kind of note: a localization jumping at every scan is not a log line each
    notices = tuple(
        Notice(NoticeKind.GOAL, "goal stamp not held", note)
        if "not held" in note
        else Notice(NoticeKind.DISCONTINUITY, f"transform {goals.pair} jumped", note)
        for note in placement.notes
    )
    pair = goals.pair
    if message is not None and goals.replaced_pair not in (None, pair):
        supervisor.on_transform(str(goals.replaced_pair), None, now)
    missing = placement.missing
    if missing is not None:
        since = now if missing.since is None else Instant(missing.since, now.steady)
        supervisor.on_transform(missing.pair, missing.reason, since, placement.goal is None)
    elif pair is not None:
        supervisor.on_transform(pair, None, now)
    if message is not None:
        stamp = stamp_to_seconds(message.header.stamp)
        response = supervisor.on_goal(GoalInput(stamp, placement.goal, now))
        return Response(response.output, notices + response.notices)
    if placement.goal is None:
        return Response(None, notices)
    if placement.first and goals.message is not None:  # placed at last
        held = goals.message
        response = supervisor.on_goal(
            GoalInput(stamp_to_seconds(held.header.stamp), placement.goal, now)
        )
        return Response(response.output, notices + response.notices)
    supervisor.on_goal_relocated(placement.goal)
    return Response(None, notices)
