"""The robot presets: complete parameter files the node accepts, the same robot as their world.

config/robots/NAME.yaml is what `controller.launch.py robot:=NAME` gives the controller;
worlds/robots/NAME.yaml is that robot in the simulator (`sim.launch.py robot:=NAME`, the
bench's robots suite). test/ros/test_controller_node.py starts the node on each preset.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest
import yaml

from pronav_core.navigation.config import NavigatorConfig, config_for_robot
from pronav_ros.cli.launcher import (
    LauncherError,
    parameters_in_file,
    preset_in_simulator,
    robot_preset,
)
from pronav_ros.controller_params import NODE_NAME, NodeSettings, controller_parameter_specs
from sim_node.world import load_world

ROOT = Path(__file__).resolve().parents[2]
PRESETS = ("jackal", "turtlebot3_burger", "turtlebot3_waffle_pi", "turtlebot4")
ROBOT_SECTION = "    # --- this robot ---"


def preset_values(name: str) -> dict[str, object]:
    return parameters_in_file(ROOT / "config" / "robots" / f"{name}.yaml", NODE_NAME)


def test_the_package_ships_a_preset_and_a_world_for_each_robot_and_installs_them() -> None:
    assert sorted(p.stem for p in (ROOT / "config" / "robots").glob("*.yaml")) == list(PRESETS)
    assert sorted(p.stem for p in (ROOT / "worlds" / "robots").glob("*.yaml")) == list(PRESETS)
    setup = (ROOT / "setup.py").read_text()
    assert '("share/{PACKAGE}/config/robots", glob("config/robots/*.yaml"))' in setup.replace(
        'f"share', '"share'
    )
    assert '("share/{PACKAGE}/worlds/robots", glob("worlds/robots/*.yaml"))' in setup.replace(
        'f"share', '"share'
    )


@pytest.mark.parametrize("name", PRESETS)
def test_a_preset_sets_every_parameter_to_a_value_the_node_accepts(name: str) -> None:
    document = yaml.safe_load((ROOT / "config" / "robots" / f"{name}.yaml").read_text())
    values = document[NODE_NAME]["ros__parameters"]
    specs = controller_parameter_specs()
    assert set(values) == {spec.name for spec in specs}
    for spec in specs:
        assert type(values[spec.name]) is type(spec.default), spec.name
        assert spec.check(values[spec.name]) is None, spec.name
    NavigatorConfig.from_parameters(values)  # raises on a combination the navigator refuses
    NodeSettings.from_values(values)


@pytest.mark.parametrize("name", PRESETS)
def test_every_robot_value_of_a_preset_names_its_source_in_a_comment(name: str) -> None:
    lines = (ROOT / "config" / "robots" / f"{name}.yaml").read_text().splitlines()
    start = lines.index(ROBOT_SECTION) + 1
    end = lines.index("", start)
    values = [i for i in range(start, end) if not lines[i].lstrip().startswith("#")]
    assert len(values) >= 12
    for index in values:
        assert lines[index - 1].lstrip().startswith("#"), lines[index]
        comment = " ".join(
            line.strip("# ") for line in lines[start:index] if line.lstrip().startswith("#")
        )
        assert re.search(r"[A-Za-z_]", comment)
        start = index + 1


@pytest.mark.parametrize("name", PRESETS)
def test_a_presets_world_has_the_same_disc_limits_delay_and_tolerance(name: str) -> None:
    values = preset_values(name)
    world = load_world(ROOT / "worlds" / "robots" / f"{name}.yaml")
    limits = world.robot_limits()
    assert values["robot_radius"] == limits.radius
    assert values["linear_speed"] == limits.v_max
    assert values["max_angular_speed"] == limits.w_max
    assert values["max_linear_accel"] == limits.a_max
    assert values["max_angular_accel"] == limits.alpha_max
    assert values["goal_tolerance"] == limits.goal_tolerance
    assert math.isclose(float(values["command_latency"]), limits.latency)
    # the bench's robots suite runs the navigator built from the world: the preset's own
    navigator = {field.name for field in dataclasses.fields(NavigatorConfig)}
    # but the heading's tolerance, which a goal without a heading (the suite's) leaves unused
    preset = NavigatorConfig.from_parameters(
        {key: value for key, value in values.items() if key in navigator}
    )
    assert preset.goal_yaw_tolerance == 0.25
    built = config_for_robot(limits)
    assert dataclasses.replace(preset, goal_yaw_tolerance=built.goal_yaw_tolerance) == built


@pytest.mark.parametrize("name", PRESETS)
def test_a_preset_waits_more_than_two_scan_periods_before_it_calls_the_laser_stale(
    name: str,
) -> None:
    laser = load_world(ROOT / "worlds" / "robots" / f"{name}.yaml").laser
    assert float(preset_values(name)["scan_timeout"]) > 2.0 / laser.rate


@pytest.mark.parametrize(
    ("name", "base_frame", "beams", "rate", "range_min", "range_max", "fov"),
    [
        ("turtlebot3_burger", "base_footprint", 360, 5.0, 0.12, 3.5, 360.0),
        ("turtlebot3_waffle_pi", "base_footprint", 360, 5.0, 0.12, 3.5, 360.0),
        ("turtlebot4", "base_link", 720, 5.5, 0.15, 12.0, 360.0),
        ("jackal", "base_link", 1081, 40.0, 0.06, 10.0, 270.0),
    ],
)
def test_a_preset_has_its_robots_frames_and_laser(
    name: str,
    base_frame: str,
    beams: int,
    rate: float,
    range_min: float,
    range_max: float,
    fov: float,
) -> None:
    values = preset_values(name)
    assert (values["odom_frame"], values["base_frame"]) == ("odom", base_frame)
    laser = load_world(ROOT / "worlds" / "robots" / f"{name}.yaml").laser
    assert (laser.beams, laser.rate, laser.range_min, laser.range_max) == (
        beams,
        rate,
        range_min,
        range_max,
    )
    assert math.isclose(math.degrees(laser.fov), fov)


def test_robot_preset_finds_the_files_of_a_preset_and_refuses_another_name() -> None:
    config, world = robot_preset(ROOT, "turtlebot4")
    assert (config, world) == (
        ROOT / "config" / "robots" / "turtlebot4.yaml",
        ROOT / "worlds" / "robots" / "turtlebot4.yaml",
    )
    with pytest.raises(LauncherError, match="known: jackal, turtlebot3_burger, "):
        robot_preset(ROOT, "turtlebot2")


@pytest.mark.parametrize("name", PRESETS)
def test_a_preset_in_the_simulator_has_its_frames(name: str) -> None:
    config, world_file = robot_preset(ROOT, name)
    values, frames = preset_in_simulator(config, load_world(world_file))
    preset = preset_values(name)
    assert frames == {key: preset[key] for key in ("odom_frame", "base_frame")}
    assert values["use_sim_time"] is True
    assert values["control_frequency"] == 0.0
    for key in ("robot_radius", "linear_speed", "scan_timeout", "base_frame"):
        assert values[key] == preset[key]
