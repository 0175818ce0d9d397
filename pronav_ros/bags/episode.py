"""EpisodeBagWriter: a ROS-free run recorded as the recorder node records a live one.

    writer = EpisodeBagWriter("bags/run", config, world_file="worlds/demo.yaml")
    with writer:                       # closes (never aborts) the bag, also on Ctrl-C
        result = run_episode(world, writer.wrap(Navigator(config)), on_step=writer.on_step)
        writer.set_outcome({"success": result.success, ...})

Each control step writes, at the step's time (sim time, from 0):
- /clock; goal_pose when the goal changes; scan when a new scan arrived;
- odom (header stamp = observation time); cmd_vel;
- the controller's state and its subgoal, each when it changes;
- its plan when the state changes and at least every `plan_period`;
- its diagnostics: the values of the step's result, as the node publishes them on
  ~/diagnostics, without a command record. `pronav replay` compares them too.
The navigator's parameters go to /pronav_controller/parameters (with control_frequency 0: one
step per odometry message, as the ROS-free loop does). The world file goes to
/pronav_simulator/parameters (world_file). `pronav replay` and `pronav plot` thus find both as
in a live bag.

Bit for bit. A live controller sees its inputs after the trip through messages: ranges and
angles as float32, times as integer nanoseconds, the yaw from a quaternion. `wrap(controller)`
gives the controller exactly those values (it converts the very messages the bag receives with
the node's own conversions), so `pronav replay` of the bag reproduces every command exactly.
Without `wrap` the bag is still complete, and replays within ~1e-5 instead of exactly.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.types import Controller, Goal, NavState, Observation, Scan, StepResult
from pronav_ros import conversions
from pronav_ros.bags import convert, topics
from pronav_ros.bags.writer import BagWriter, serialize, typestore

_TYPES = {spec.name: spec.msgtype for spec in topics.EPISODE_TOPICS}
OUTCOME_KEY = "pronav.outcome"
"""custom_data key of a ROS-free run's outcome (JSON: success, collision, timeout, time, ...)."""


class EpisodeBagWriter:
    """Writes the observations and results of `run_episode(on_step=writer.on_step)` to a bag.

    config: the navigator's configuration (None for a controller that is not the navigator: the
    bag then has no controller parameters and replays nothing).
    """

    def __init__(
        self,
        path: str | Path,
        config: NavigatorConfig | None,
        *,
        world_file: str | None = None,
        scan_time: float = 0.05,
        plan_period: float = 0.5,
        split_seconds: float | None = None,
    ) -> None:
        self._bag = BagWriter(path, split_seconds=split_seconds)
        self._config = config
        self._world_file = world_file
        self._scan_time = scan_time
        self._plan_period = plan_period
        self._steps = 0
        self._goal: Goal | None = None
        self._scan: Scan | None = None
        self._state: NavState | None = None
        self._subgoal: Goal | None = None
        self._plan_time = -float("inf")
        self._received: tuple[Observation, list[tuple[str, bytes]]] | None = None
        self._seen_goal: Goal | None = None
        self._seen_scan: Scan | None = None

    @property
    def path(self) -> Path:
        return self._bag.path

    def open(self) -> None:
        self._bag.open()
        for spec in topics.EPISODE_TOPICS:
            self._bag.add_topic(spec.name, spec.msgtype, [spec.offered_qos])

    def set_outcome(self, outcome: Mapping[str, Any]) -> None:
        """Store the run's outcome (JSON-able: success, collision, ...) in custom_data."""
        self._bag.set_custom_data(OUTCOME_KEY, json.dumps(dict(outcome), sort_keys=True))

    def close(self) -> None:
        """Close the bag (idempotent)."""
        self._bag.close()

    def __enter__(self) -> EpisodeBagWriter:
        self.open()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    def wrap(self, controller: Controller) -> Controller:
        """`controller`, fed its observations as a live node receives them (see module doc)."""
        return _AsReceived(self, controller)

    def on_step(self, observation: Observation, result: StepResult) -> None:
        """Record one control step: the inputs the controller saw and what it answered."""
        time_ns = convert.seconds_to_ns(observation.time)
        received = self._received
        inputs = (
            received[1] if received and received[0] is observation else (self._inputs(observation))
        )
        self._received = None
        for topic, data in inputs:
            self._bag.write(topic, time_ns, data)
        self._write(topics.CMD_VEL, time_ns, convert.twist(result.command))
        if result.state != self._state:
            self._write(topics.STATE, time_ns, convert.string(result.state.value))
        if result.subgoal is not None and result.subgoal != self._subgoal:
            self._write(topics.SUBGOAL, time_ns, convert.goal_pose(time_ns, result.subgoal))
        due = observation.time - self._plan_time >= self._plan_period
        if result.plan.shape[0] > 0 and (due or result.state != self._state):
            self._plan_time = observation.time
            self._write(topics.PLAN, time_ns, convert.path(time_ns, result.plan))
        self._write(
            topics.DIAGNOSTICS,
            time_ns,
            convert.diagnostics(time_ns, result.state, result.state.value, result.diagnostics),
        )
        self._state, self._subgoal = result.state, result.subgoal

    def receive(self, observation: Observation) -> Observation:
        """The observation as the controller node builds it from this step's messages."""
        inputs = self._inputs(observation)
        self._received = (observation, inputs)
        odom: Any = None
        for topic, data in inputs:
            message = typestore().deserialize_cdr(data, _TYPES[topic])
            if topic == topics.ODOM:
                odom = message
            elif topic == topics.SCAN:
                self._seen_scan = conversions.scan_to_core(message)
            elif topic == topics.GOAL:
                self._seen_goal = conversions.goal_from_pose(message, convert.ODOM_FRAME)
        assert odom is not None
        pose, velocity = conversions.odometry_to_state(odom, convert.ODOM_FRAME)
        return Observation(
            time=conversions.stamp_to_seconds(odom.header.stamp),
            pose=pose,
            velocity=velocity,
            goal=self._seen_goal if observation.goal is not None else None,
            scan=self._seen_scan if observation.scan is not None else None,
        )

    def _inputs(self, observation: Observation) -> list[tuple[str, bytes]]:
        """This step's input messages (serialized), in the order a recorder receives them."""
        time_ns = convert.seconds_to_ns(observation.time)
        inputs: list[tuple[str, object]] = []
        if self._steps == 0:
            inputs.extend(self._parameters())
        self._steps += 1
        inputs.append((topics.CLOCK, convert.clock(time_ns)))
        if observation.goal is not None and observation.goal != self._goal:
            self._goal = observation.goal
            inputs.append((topics.GOAL, convert.goal_pose(time_ns, observation.goal)))
        if observation.scan is not None and observation.scan is not self._scan:
            self._scan = observation.scan
            inputs.append(
                (topics.SCAN, convert.laser_scan(time_ns, observation.scan, self._scan_time))
            )
        inputs.append(
            (topics.ODOM, convert.odometry(time_ns, observation.pose, observation.velocity))
        )
        return [(topic, serialize(message, _TYPES[topic])) for topic, message in inputs]

    def _parameters(self) -> list[tuple[str, object]]:
        messages: list[tuple[str, object]] = []
        if self._config is not None:
            parameters = {**dataclasses.asdict(self._config), "control_frequency": 0.0}
            messages.append(
                (
                    topics.CONTROLLER_PARAMETERS,
                    convert.string(topics.parameters_json(topics.CONTROLLER_NODE, parameters)),
                )
            )
        if self._world_file is not None:
            messages.append(
                (
                    topics.SIMULATOR_PARAMETERS,
                    convert.string(
                        topics.parameters_json(
                            topics.SIMULATOR_NODE, {"world_file": self._world_file}
                        )
                    ),
                )
            )
        return messages

    def _write(self, topic: str, time_ns: int, message: object) -> None:
        self._bag.write(topic, time_ns, serialize(message, _TYPES[topic]))


class _AsReceived:
    """A controller fed by EpisodeBagWriter.receive: the Controller protocol."""

    def __init__(self, writer: EpisodeBagWriter, controller: Controller) -> None:
        self._writer = writer
        self._controller = controller

        self._received: tuple[Observation, Observation] | None = None

    def reset(self) -> None:
        self._controller.reset()

    def observe_scan(self, observation: Observation) -> None:
        """The scan observed as received; its step reuses that observation
        (the writer records each step's messages once)."""
        received = self._writer.receive(observation)
        self._received = (observation, received)
        self._controller.observe_scan(received)

    def step(self, observation: Observation) -> StepResult:
        received = self._received
        self._received = None
        if received is None or received[0] is not observation:
            return self._controller.step(self._writer.receive(observation))
        return self._controller.step(received[1])
