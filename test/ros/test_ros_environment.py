"""tf2 and launch in the environment `make venv` builds: importable and working in a fresh
process with none of a ROS installation's variables (no setup.bash sourced), and transforms
exchanged between two processes through tf2_ros over DDS."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

HELPERS = Path(__file__).resolve().parents[1] / "helpers"
# what sourcing a ROS setup.bash (or the ROS wheels' own start-up) sets
ROS_VARIABLES = (
    "AMENT_PREFIX_PATH",
    "CMAKE_PREFIX_PATH",
    "COLCON_PREFIX_PATH",
    "LD_LIBRARY_PATH",
    "PYTHONPATH",
    "_ROS_WHEELS_BOOTSTRAP_COMPLETE",
)

pytestmark = pytest.mark.dds


def bare(env: dict[str, str]) -> dict[str, str]:
    return {key: value for key, value in env.items() if key not in ROS_VARIABLES}


def test_tf2_and_launch_import_in_a_process_with_no_ros_variables() -> None:
    code = (
        "import tf2_ros, tf2_py, tf2_msgs.msg, launch, launch_ros, composition_interfaces.srv; "
        "tf2_ros.Buffer(); print(launch.LaunchService.__name__)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        env=bare(dict(os.environ)),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "LaunchService"


def test_a_static_and_a_moving_transform_compose_across_processes(
    dds_env: dict[str, str],
) -> None:
    env = bare(dds_env)
    talker = subprocess.Popen(
        [sys.executable, str(HELPERS / "tf_talker.py")],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        lookup = subprocess.run(
            [sys.executable, str(HELPERS / "tf_lookup.py"), "odom", "laser", "30"],
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
    finally:
        talker.terminate()
        talker_err = talker.communicate(timeout=30)[1]
    assert lookup.returncode == 0, lookup.stderr + talker_err
    found = json.loads(lookup.stdout)
    # base_link at (1, 2) facing +y; the laser 0.2 m ahead of it (so +y in odom), 0.1 m up
    assert found["translation"] == pytest.approx([1.0, 2.2, 0.1], abs=1e-9)
    # yaw pi/2 then roll pi: the quaternion (cos pi/4, sin pi/4, 0, 0), up to its sign
    half = math.sqrt(0.5)
    rotation = found["rotation"]
    sign = math.copysign(1.0, rotation[0])
    assert [sign * value for value in rotation] == pytest.approx([half, half, 0, 0], abs=1e-9)
