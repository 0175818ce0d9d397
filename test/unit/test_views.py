"""The views: config/pronav.rviz and config/foxglove_layout.json name only what our nodes give.

The topics our nodes publish are read from the `create_publisher` calls of pronav_ros/*_node.py
(ast), resolved in the root namespace with each module's NODE_NAME, so the check follows the
code. The viewer's parameter table, config/viewer.yaml and docs/views.md agree, and the
conversions to Foxglove messages keep what RViz would show.
"""

from __future__ import annotations

import ast
import importlib
import json
import math
import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from builtin_interfaces.msg import Duration, Time
from foxglove_client import decoded
from geometry_msgs.msg import Point, TransformStamped
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from pronav_ros import foxglove_layout, foxglove_views
from pronav_ros.viewer_node import NODE_NAME as VIEWER
from pronav_ros.viewer_node import SERVED, VIEWER_PARAMETER_SPECS

ROOT = Path(__file__).resolve().parents[2]
RVIZ = ROOT / "config" / "pronav.rviz"
TABLE_ROW = re.compile(r"^\| `(?P<name>\w+)` \| `(?P<default>[^`]*)` \|")


def resolve(name: str, node: str) -> str:
    """A topic name as a node in the root namespace resolves it."""
    if name.startswith("~/"):
        return f"/{node}/{name[2:]}"
    return name if name.startswith("/") else f"/{name}"


def topic_text(node: ast.expr) -> str | None:
    """A topic argument: a string, or an f-string whose placeholders are a robot's namespace
    prefix (empty for the single robot in the root namespace)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(
            part.value
            for part in node.values
            if isinstance(part, ast.Constant) and isinstance(part.value, str)
        )
    return None


def node_calls(method: str) -> set[str]:
    """Resolved topics of every `self.create_<method>(Type, topic, ...)` in the node modules."""
    found = set()
    for path in sorted((ROOT / "pronav_ros").glob("*_node.py")):
        node_name = importlib.import_module(f"pronav_ros.{path.stem}").NODE_NAME
        for call in ast.walk(ast.parse(path.read_text())):
            if (
                isinstance(call, ast.Call)
                and isinstance(call.func, ast.Attribute)
                and call.func.attr == method
                and len(call.args) >= 2
            ):
                topic = topic_text(call.args[1])
                if topic is not None:
                    found.add(resolve(topic, node_name))
    return found


PUBLISHED = node_calls("create_publisher")
SUBSCRIBED = node_calls("create_subscription")


def rviz_topics(section: Any) -> set[str]:
    """Every topic named under a `Topic:` key of an RViz config section."""
    found: set[str] = set()
    if isinstance(section, dict):
        for key, value in section.items():
            if key == "Topic":
                found.add(value["Value"] if isinstance(value, dict) else value)
            else:
                found |= rviz_topics(value)
    elif isinstance(section, list):
        for item in section:
            found |= rviz_topics(item)
    return found


def rviz() -> dict[str, Any]:
    document = yaml.safe_load(RVIZ.read_text())
    assert isinstance(document, dict)
    return document["Visualization Manager"]


def test_the_published_topics_are_read_from_the_node_modules() -> None:
    assert {"/cmd_vel", "/odom", "/scan", "/obstacles", "/clock"} <= PUBLISHED
    assert {"/pronav_controller/plan", "/pronav_controller/histogram"} <= PUBLISHED
    assert "/goal_pose" in SUBSCRIBED and "/goal_pose" not in PUBLISHED


def test_the_rviz_config_views_the_run_in_the_odometry_frame() -> None:
    manager = rviz()
    assert manager["Global Options"]["Fixed Frame"] == "odom"
    shown = rviz_topics(manager["Displays"])
    assert shown == {
        "/scan",
        "/odom",
        "/pronav_controller/plan",
        "/pronav_controller/subgoal",
        "/pronav_controller/histogram",
        "/pronav_controller/obstacles",
        "/obstacles",
    }


def test_every_topic_the_rviz_config_shows_is_published_by_one_of_our_nodes() -> None:
    assert rviz_topics(rviz()["Displays"]) <= PUBLISHED


def test_every_topic_an_rviz_tool_sends_is_subscribed_by_one_of_our_nodes() -> None:
    assert rviz_topics(rviz()["Tools"]) == {"/goal_pose", "/initialpose"}
    assert rviz_topics(rviz()["Tools"]) <= SUBSCRIBED


def test_the_scan_is_subscribed_best_effort_and_the_world_transient_local() -> None:
    """Else RViz's subscription would not match the sensor-data scan, or miss the world that
    the simulator publishes once."""
    displays = {display.get("Topic", {}).get("Value"): display for display in rviz()["Displays"]}
    assert displays["/scan"]["Topic"]["Reliability Policy"] == "Best Effort"
    assert displays["/obstacles"]["Topic"]["Durability Policy"] == "Transient Local"


def test_the_viewer_serves_only_topics_our_nodes_publish_or_take() -> None:
    topics = {resolve(served.topic, VIEWER) for served in SERVED}
    assert topics <= PUBLISHED | SUBSCRIBED


def test_the_shipped_foxglove_layout_is_what_the_layout_module_writes() -> None:
    """After a change of the layout: `python -m pronav_ros.foxglove_layout` rewrites it."""
    shipped = (ROOT / "config" / "foxglove_layout.json").read_text()
    assert shipped == foxglove_layout.layout_json()


def layout_topics(value: Any) -> set[str]:
    """Topics the layout names: 3D panel topic keys and the topic of every message path."""
    found: set[str] = set()
    if isinstance(value, dict):
        for key, item in value.items():
            if key == "topics" and isinstance(item, dict):
                found |= set(item)
            elif key in ("value", "topicPath") and isinstance(item, str):
                found.add(item.split(".", 1)[0])
            else:
                found |= layout_topics(item)
    elif isinstance(value, list):
        for item in value:
            found |= layout_topics(item)
    return found


def test_the_foxglove_layout_names_only_channels_the_viewer_serves() -> None:
    layout = json.loads((ROOT / "config" / "foxglove_layout.json").read_text())
    served = {resolve(served.channel, VIEWER) for served in SERVED}
    named = layout_topics(layout)
    assert named <= served
    assert {"/scan", "/obstacles", "/pronav_controller/plan", "/cmd_vel"} <= named


def test_the_viewer_config_file_sets_every_parameter_to_its_default() -> None:
    document = yaml.safe_load((ROOT / "config" / "viewer.yaml").read_text())
    defaults = {spec.name: spec.default for spec in VIEWER_PARAMETER_SPECS}
    assert document[VIEWER]["ros__parameters"] == defaults


def test_the_views_doc_lists_every_viewer_parameter_with_its_default() -> None:
    text = (ROOT / "docs" / "views.md").read_text()
    section = text.split("\n## Viewer parameters\n", 1)[1].split("\n## ", 1)[0]
    rows = [TABLE_ROW.match(line) for line in section.splitlines()]
    documented = {row["name"]: yaml.safe_load(row["default"]) for row in rows if row}
    assert documented == {spec.name: spec.default for spec in VIEWER_PARAMETER_SPECS}


# ------------------------------------------------------------- conversions


def test_a_scan_keeps_its_beams_and_ends_at_its_last_beam() -> None:
    scan = LaserScan(
        angle_min=-math.pi,
        angle_increment=math.pi / 180,
        range_min=0.05,
        range_max=10.0,
        ranges=[1.0, math.inf, 2.5] + [3.0] * 357,
    )
    scan.header.frame_id = "base_link"
    scan.header.stamp = Time(sec=3, nanosec=5)
    served = decoded(foxglove_views.laser_scan(scan))
    assert served.frame_id == "base_link"
    assert (served.timestamp.seconds, served.timestamp.nanos) == (3, 5)
    assert served.start_angle == pytest.approx(-math.pi)
    assert served.end_angle == pytest.approx(-math.pi + 359 * math.pi / 180)  # float32 fields
    assert served.ranges[:3] == [1.0, math.inf, 2.5] and len(served.ranges) == 360


def transform(parent: str, child: str, x: float, stamp: Time) -> TransformStamped:
    message = TransformStamped(child_frame_id=child)
    message.header.frame_id, message.header.stamp = parent, stamp
    message.transform.translation.x, message.transform.translation.z = x, 0.15
    message.transform.rotation.x, message.transform.rotation.w = 1.0, 0.0
    return message


def test_tf_messages_become_frame_transforms_as_published() -> None:
    message = TFMessage(
        transforms=[
            transform("odom", "base_link", 1.5, Time(sec=2, nanosec=7)),
            transform("base_link", "laser", 0.1, Time(sec=0)),
        ]
    )
    first, second = decoded(foxglove_views.frame_transforms(message)).transforms
    assert (first.parent_frame_id, first.child_frame_id) == ("odom", "base_link")
    assert (first.timestamp.seconds, first.timestamp.nanos) == (2, 7)
    assert (first.translation.x, first.translation.z) == (1.5, 0.15)
    assert (first.rotation.x, first.rotation.w) == (1.0, 0.0)  # upside down, kept as sent
    assert (second.parent_frame_id, second.child_frame_id) == ("base_link", "laser")


def test_static_transforms_from_several_publishers_are_all_kept_the_newest_per_frame() -> None:
    laser = TFMessage(transforms=[transform("base_link", "laser", 0.1, Time())])
    camera = TFMessage(transforms=[transform("base_link", "camera", 0.2, Time())])
    moved = TFMessage(transforms=[transform("base_link", "laser", 0.3, Time())])
    kept = foxglove_views.merged_transforms(foxglove_views.merged_transforms(None, laser), camera)
    kept = foxglove_views.merged_transforms(kept, moved)
    served = decoded(foxglove_views.frame_transforms(kept)).transforms
    assert {t.child_frame_id: t.translation.x for t in served} == {"laser": 0.3, "camera": 0.2}
    static = next(entry for entry in SERVED if entry.topic == "/tf_static")
    assert static.latched and static.accumulate is foxglove_views.merged_transforms


def marker(kind: int, action: int = Marker.ADD, ns: str = "m", index: int = 0) -> Marker:
    msg = Marker(ns=ns, id=index, type=kind, action=action, lifetime=Duration())
    msg.header.frame_id = "odom"
    msg.pose.orientation.w = 1.0
    msg.scale.x = msg.scale.y = 2.0
    msg.scale.z = 0.5
    return msg


def test_markers_become_scene_entities_and_deletions() -> None:
    lines = marker(Marker.LINE_LIST, ns="rays")
    lines.points = [Point(x=0.0, y=0.0), Point(x=1.0, y=0.0)]
    drawn = foxglove_views.scene_update(
        MarkerArray(
            markers=[
                marker(Marker.CYLINDER, action=Marker.DELETEALL),
                marker(Marker.CYLINDER, ns="circles", index=4),
                lines,
                marker(Marker.CUBE, action=Marker.DELETE, ns="old", index=2),
                marker(Marker.MESH_RESOURCE, ns="mesh"),
            ]
        )
    )
    update = decoded(drawn.update)
    assert [(d.type, d.id) for d in update.deletions] == [
        (1, ""),  # ALL
        (0, "old/2"),  # MATCHING_ID
    ]
    entities = {entity.id: entity for entity in update.entities}
    assert sorted(entities) == ["circles/4", "rays/0"]
    [cylinder] = entities["circles/4"].cylinders
    assert (cylinder.size.x, cylinder.size.z, cylinder.top_scale) == (2.0, 0.5, 1.0)
    [line] = entities["rays/0"].lines
    assert line.type == 2  # LINE_LIST
    assert [(p.x, p.y) for p in line.points] == [(0.0, 0.0), (1.0, 0.0)]
    assert drawn.skipped == (Marker.MESH_RESOURCE,)
