"""A recorded run as arrays: what `pronav plot` draws and `pronav bag-info` summarizes.

Times are bag times in seconds from the first message. Poses, goals, subgoals and plans are in
the odometry frame as recorded; scans stay in the robot frame with the pose at their time.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from pronav_core.paper.kinematics import line_of_sight
from pronav_core.types import FloatArray, Goal, Pose2D, Scan
from pronav_ros.bags import topics
from pronav_ros.bags.episode import OUTCOME_KEY
from pronav_ros.bags.reader import Bag, BagMessage


def _yaw(orientation: Any) -> float:
    q = orientation
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _scan(message: Any) -> Scan:
    ranges = np.asarray(message.ranges, dtype=np.float64)
    return Scan(
        float(message.angle_min),
        float(message.angle_increment),
        float(message.range_min),
        float(message.range_max),
        ranges,
    )


@dataclass(frozen=True)
class StampedScan:
    time: float
    pose: Pose2D
    scan: Scan


@dataclass(frozen=True)
class RecordedRun:
    """Odometry, goals, commands, states, subgoals, plans and scans of a bag, as arrays."""

    odom_time: FloatArray
    x: FloatArray
    y: FloatArray
    yaw: FloatArray
    goal_x: FloatArray  # the goal in force at each odometry message (NaN before the first)
    goal_y: FloatArray
    command_time: FloatArray
    v: FloatArray
    w: FloatArray
    states: tuple[tuple[float, str], ...]
    subgoals: tuple[tuple[float, Goal], ...]
    plans: tuple[tuple[float, FloatArray], ...]
    scans: tuple[StampedScan, ...]
    world_file: str | None
    outcome: dict[str, Any] | None

    @classmethod
    def from_bag(cls, bag: Bag) -> RecordedRun:
        start = bag.messages[0].timestamp if bag.messages else 0

        def seconds(message: BagMessage) -> float:
            return (message.timestamp - start) * 1e-9

        odom_time, poses = _odometry(bag, seconds)
        in_force = _goals_in_force(bag, seconds, odom_time)
        commands = bag.on(topics.CMD_VEL)
        twists = [
            m.message.twist if m.msgtype == topics.TWIST_STAMPED_TYPE else m.message
            for m in commands
        ]
        scans = _placed_scans(bag, seconds, odom_time, poses)
        plans = _plans(bag, seconds)
        simulator = bag.parameters(topics.SIMULATOR_NODE) or {}
        outcome = bag.custom_data.get(OUTCOME_KEY)
        return cls(
            odom_time=odom_time,
            x=poses[:, 0],
            y=poses[:, 1],
            yaw=poses[:, 2],
            goal_x=in_force[:, 0],
            goal_y=in_force[:, 1],
            command_time=np.array([seconds(m) for m in commands], dtype=np.float64),
            v=np.array([t.linear.x for t in twists], dtype=np.float64),
            w=np.array([t.angular.z for t in twists], dtype=np.float64),
            states=tuple((seconds(m), str(m.message.data)) for m in bag.on(topics.STATE)),
            subgoals=tuple(
                (seconds(m), Goal(m.message.pose.position.x, m.message.pose.position.y))
                for m in bag.on(topics.SUBGOAL)
            ),
            plans=plans,
            scans=tuple(scans),
            world_file=simulator.get("world_file") or None,
            outcome=json.loads(outcome) if outcome else None,
        )

    def line_of_sight(self) -> tuple[FloatArray, FloatArray]:
        """LOS range r and angle sigma (2) to the goal in force, at each odometry message."""
        return line_of_sight(
            np.column_stack((self.x, self.y)), np.column_stack((self.goal_x, self.goal_y))
        )

    def switches(self) -> tuple[float, ...]:
        """Times the controller's state changed (the first state counts as no switch)."""
        return tuple(time for time, _ in self.states[1:])

    def final_state(self) -> str | None:
        return self.states[-1][1] if self.states else None

    def outcome_text(self) -> str:
        """The outcome: a ROS-free run's stored result, else the controller's last state."""
        if self.outcome is not None:
            flags = [key for key in ("success", "collision", "timeout") if self.outcome.get(key)]
            details = ", ".join(
                f"{key} {value:.4g}"
                for key, value in sorted(self.outcome.items())
                if isinstance(value, int | float) and not isinstance(value, bool)
            )
            return (
                f"{'/'.join(flags) or 'unknown'} ({details})"
                if details
                else ("/".join(flags) or "unknown")
            )
        final = self.final_state()
        return f"last controller state {final}" if final else "unknown (no controller state)"


Seconds = Callable[[BagMessage], float]
"""A message's time in seconds from the bag's first message."""


def _odometry(bag: Bag, seconds: Seconds) -> tuple[FloatArray, FloatArray]:
    """The odometry's times (n,) and poses (n, 3): x, y, yaw."""
    odom = bag.on(topics.ODOM)
    poses = np.array(
        [
            (
                m.message.pose.pose.position.x,
                m.message.pose.pose.position.y,
                _yaw(m.message.pose.pose.orientation),
            )
            for m in odom
        ],
        dtype=np.float64,
    ).reshape(-1, 3)
    return np.array([seconds(m) for m in odom], dtype=np.float64), poses


def _goals_in_force(bag: Bag, seconds: Seconds, odom_time: FloatArray) -> FloatArray:
    """The goal (x, y) in force at each odometry message (n, 2); NaN before the first goal."""
    goals = bag.on(topics.GOAL)
    goal_time = np.array([seconds(m) for m in goals], dtype=np.float64)
    goal_xy = np.array(
        [(m.message.pose.position.x, m.message.pose.position.y) for m in goals],
        dtype=np.float64,
    ).reshape(-1, 2)
    index = np.searchsorted(goal_time, odom_time, side="right") - 1
    padded = np.vstack((goal_xy, [[math.nan, math.nan]]))
    result: FloatArray = padded[np.where(index >= 0, index, -1)]
    return result


def _placed_scans(
    bag: Bag, seconds: Seconds, odom_time: FloatArray, poses: FloatArray
) -> list[StampedScan]:
    """Each scan after the first odometry, at the pose of the odometry before it."""
    scans = []
    for message in bag.on(topics.SCAN):
        at = int(np.searchsorted(odom_time, seconds(message), side="right")) - 1
        if at >= 0:
            pose = Pose2D(*(float(value) for value in poses[at]))
            scans.append(StampedScan(seconds(message), pose, _scan(message.message)))
    return scans


def _plans(bag: Bag, seconds: Seconds) -> tuple[tuple[float, FloatArray], ...]:
    """Each predicted path (k, 2) with its time."""
    return tuple(
        (
            seconds(m),
            np.array(
                [(p.pose.position.x, p.pose.position.y) for p in m.message.poses],
                dtype=np.float64,
            ).reshape(-1, 2),
        )
        for m in bag.on(topics.PLAN)
    )
