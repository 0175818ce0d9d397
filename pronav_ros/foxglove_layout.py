"""The Foxglove layout shipped as config/foxglove_layout.json, built with foxglove.layouts.

A 3D panel in the fixed frame `odom` with every scene the viewer serves: the scan, the robot's
pose, the goal, the plan, the subgoal, the histogram, the tracked and the simulated obstacles.
Beside it the controller's state over time, a plot of the commands and the raw diagnostics. `python
-m pronav_ros.foxglove_layout` rewrites the file; a test checks that it agrees with this module and
names only channels the viewer serves.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from foxglove import layouts as fl

from pronav_ros.controller_params import NODE_NAME as CONTROLLER

LAYOUT_FILE = Path(__file__).resolve().parents[1] / "config" / "foxglove_layout.json"
FIXED_FRAME = "odom"
COLOURS = {
    f"/{CONTROLLER}/plan": "#1f77b4",
    f"/{CONTROLLER}/subgoal": "#ff7f0e",
    "/goal_pose": "#2ca02c",
    "/odom": "#000000",
}


def scene_topics() -> dict[str, fl.BaseRendererTopicSettings]:
    """The 3D panel's topics, each visible."""
    return {
        "/scan": fl.BaseRendererLaserScanTopicSettings(visible=True),
        "/odom": fl.BaseRendererPoseTopicSettings(
            visible=True, type="arrow", color=COLOURS["/odom"]
        ),
        "/goal_pose": fl.BaseRendererPoseTopicSettings(
            visible=True, type="arrow", color=COLOURS["/goal_pose"]
        ),
        f"/{CONTROLLER}/plan": fl.BaseRendererPosesTopicSettings(
            visible=True, type="line", line_width=0.04
        ),
        f"/{CONTROLLER}/subgoal": fl.BaseRendererPoseTopicSettings(
            visible=True, type="arrow", color=COLOURS[f"/{CONTROLLER}/subgoal"]
        ),
        f"/{CONTROLLER}/histogram": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
        f"/{CONTROLLER}/obstacles": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
        "/obstacles": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
    }


def layout() -> fl.Layout:
    """The layout: the scene on the left, state, commands and diagnostics on the right."""
    scene = fl.ThreeDeePanel(
        title="pronav: odom",
        config=fl.ThreeDeeConfig(
            fixed_frame=FIXED_FRAME, follow_tf=FIXED_FRAME, topics=scene_topics()
        ),
    )
    state = fl.StateTransitionsPanel(
        title="controller state",
        config=fl.StateTransitionsConfig(
            paths=[fl.StateTransitionsSeries(value=f"/{CONTROLLER}/state.data", label="state")]
        ),
    )
    commands = fl.PlotPanel(
        title="cmd_vel",
        config=fl.PlotConfig(
            paths=[
                fl.PlotSeries(value="/cmd_vel.linear", label="v (m/s)"),
                fl.PlotSeries(value="/cmd_vel.angular", label="w (rad/s)"),
            ]
        ),
    )
    raw = fl.RawMessagesPanel(
        title="diagnostics",
        config=fl.RawMessagesConfig(topic_path=f"/{CONTROLLER}/diagnostics"),
    )
    side = fl.SplitContainer(
        direction="column",
        items=[fl.SplitItem(content=panel) for panel in (state, commands, raw)],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[fl.SplitItem(proportion=2, content=scene), fl.SplitItem(content=side)],
        )
    )


def layout_json() -> str:
    """The layout as the shipped file holds it: indented JSON, keys sorted, a final newline."""
    return json.dumps(json.loads(layout().to_json()), indent=2, sort_keys=True) + "\n"


def main() -> int:
    LAYOUT_FILE.write_text(layout_json())
    print(f"wrote {LAYOUT_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
