"""What a run records: topic names, message types and the QoS each publisher offers.

A live run (the recorder node) and a ROS-free run (`pronav run --bag`, EpisodeBagWriter) write
the same topics with the same types, so both kinds of bag replay and plot the same way. Topic
names are absolute (a recorder in a namespace resolves its relative names first).

Parameters are stored as topics too (PARAMETERS_SUFFIX). `<node>/parameters` (std_msgs/String)
holds the JSON `{"node": "/pronav_controller", "parameters": {name: value, ...}}` with every
parameter of that node. It is written when recording starts and again after every change, so a
replay uses the values the run had at each instant.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

CONTROLLER_NODE = "/pronav_controller"
SIMULATOR_NODE = "/pronav_simulator"
PARAMETERS_SUFFIX = "/parameters"

ODOM = "/odom"
SCAN = "/scan"
GOAL = "/goal_pose"
CMD_VEL = "/cmd_vel"
CLOCK = "/clock"
TF = "/tf"
TF_STATIC = "/tf_static"
STATE = f"{CONTROLLER_NODE}/state"
PLAN = f"{CONTROLLER_NODE}/plan"
SUBGOAL = f"{CONTROLLER_NODE}/subgoal"
DIAGNOSTICS = f"{CONTROLLER_NODE}/diagnostics"
"""The controller's diagnostics: with each command, the inputs it answered (replay pairs them)."""
CONTROLLER_PARAMETERS = f"{CONTROLLER_NODE}{PARAMETERS_SUFFIX}"
SIMULATOR_PARAMETERS = f"{SIMULATOR_NODE}{PARAMETERS_SUFFIX}"

ODOMETRY_TYPE = "nav_msgs/msg/Odometry"
SCAN_TYPE = "sensor_msgs/msg/LaserScan"
POSE_TYPE = "geometry_msgs/msg/PoseStamped"
TWIST_TYPE = "geometry_msgs/msg/Twist"
TWIST_STAMPED_TYPE = "geometry_msgs/msg/TwistStamped"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
STRING_TYPE = "std_msgs/msg/String"
PATH_TYPE = "nav_msgs/msg/Path"
DIAGNOSTICS_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
TF_TYPE = "tf2_msgs/msg/TFMessage"

SUBSCRIBED_KEY = "pronav_recorder.subscribed"
"""custom_data key of a recorder's bag: JSON {topic: node-clock ns when its subscription began}.
A message published on a topic before then is not in the bag."""
EMPTY_TOPICS_KEY = "pronav_recorder.empty_topics"
"""custom_data key of a recorder's bag: JSON list of the topics it was asked for that got none."""

PARAMETER_NODES: tuple[str, ...] = (CONTROLLER_NODE, SIMULATOR_NODE)
"""Nodes whose parameters the recorder stores by default, as `<node>/parameters`."""

_INFINITE = QosTime(sec=9223372036, nsec=854775807)  # RMW_DURATION_INFINITE, as rosbag2 writes it


def qos(
    *,
    depth: int,
    reliable: bool = True,
    transient_local: bool = False,
) -> Qos:
    """A rosbag2 offered QoS profile with rclpy's defaults for what is not given."""
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=depth,
        reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        durability=QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
        deadline=_INFINITE,
        lifespan=_INFINITE,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_INFINITE,
        avoid_ros_namespace_conventions=False,
    )


DEFAULT_QOS = qos(depth=10)
SENSOR_DATA_QOS = qos(depth=5, reliable=False)
LATCHED_QOS = qos(depth=1, transient_local=True)


@dataclass(frozen=True)
class TopicSpec:
    """One recorded topic: name, type and the QoS its publisher offers in a live run."""

    name: str
    msgtype: str
    offered_qos: Qos


EPISODE_TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec(CONTROLLER_PARAMETERS, STRING_TYPE, LATCHED_QOS),
    TopicSpec(SIMULATOR_PARAMETERS, STRING_TYPE, LATCHED_QOS),
    TopicSpec(CLOCK, CLOCK_TYPE, DEFAULT_QOS),
    TopicSpec(GOAL, POSE_TYPE, DEFAULT_QOS),
    TopicSpec(SCAN, SCAN_TYPE, SENSOR_DATA_QOS),
    TopicSpec(ODOM, ODOMETRY_TYPE, DEFAULT_QOS),
    TopicSpec(CMD_VEL, TWIST_TYPE, DEFAULT_QOS),
    TopicSpec(STATE, STRING_TYPE, LATCHED_QOS),
    TopicSpec(PLAN, PATH_TYPE, DEFAULT_QOS),
    TopicSpec(SUBGOAL, POSE_TYPE, DEFAULT_QOS),
    TopicSpec(DIAGNOSTICS, DIAGNOSTICS_TYPE, DEFAULT_QOS),
)
"""What a ROS-free run writes, in the order the messages of one control step are written."""


def parameters_json(node: str, parameters: Mapping[str, Any]) -> str:
    """The text of a `<node>/parameters` message: node name and every parameter, sorted."""
    return json.dumps({"node": node, "parameters": dict(parameters)}, sort_keys=True)


class ParametersFormatError(ValueError):
    """A `<node>/parameters` message whose text is not the JSON parameters_json writes."""


def parse_parameters_json(text: str) -> dict[str, Any]:
    """The parameters of a `<node>/parameters` message (see parameters_json)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise ParametersFormatError(f"not JSON: {error}: {text[:80]!r}") from None
    if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
        raise ParametersFormatError(f"no 'parameters' object: {text[:80]!r}")
    return dict(data["parameters"])
