"""The launch files run for real: `launch.LaunchService` on `sim.launch.py`, found through the
ament index as `ros2 launch pronav_ros sim.launch.py` finds it; the test process sends a goal on
goal_pose as RViz does, the controller reaches it in the simulator, and SIGINT (Ctrl-C) ends
every process cleanly.

The package prefix is the venv's install laid out as colcon installs it (share/pronav_ros,
lib/pronav_ros/EXECUTABLE, the index's marker), so that the nodes start with the numba kernels
the other tests compiled; test/ros/test_ros2_run.py checks that colcon installs that layout."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from ros_probe import LATCHED, Probe
from std_msgs.msg import String

from pronav_ros import diagnostics
from pronav_ros.controller_params import NODE_NAME

# wall_clock: alone, after the parallel DDS tests. Once in three fresh-clone runs beside them
# the launch took SIGINT after REACHED and no process ended within 60 s (open: docs/launch.md).
pytestmark = [pytest.mark.dds, pytest.mark.slow, pytest.mark.wall_clock]
REPO = Path(__file__).resolve().parents[2]
HELPERS = REPO / "test" / "helpers"
PACKAGE = "pronav_ros"
SHARED_FOLDERS = ("launch", "worlds", "config")  # what setup.py installs to share/pronav_ros
STARTUP = 120.0  # wall seconds: bound on waits, never asserted on
GOAL = (2.0, 0.5)  # in the default world (demo.yaml): free ground before its wall at x = 6
TOLERANCE = 0.25  # demo.yaml's goal_tolerance


@pytest.fixture(scope="module")
def prefix(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A package prefix of links to the repository's files and the venv's executables."""
    root = tmp_path_factory.mktemp("prefix")
    marker = root / "share" / "ament_index" / "resource_index" / "packages" / PACKAGE
    marker.parent.mkdir(parents=True)
    marker.touch()
    share = root / "share" / PACKAGE
    share.mkdir()
    for folder in SHARED_FOLDERS:
        (share / folder).symlink_to(REPO / folder)
    executables = root / "lib" / PACKAGE
    executables.mkdir(parents=True)
    for name in ("simulator", "controller", "recorder", "viewer"):
        (executables / name).symlink_to(Path(sys.executable).with_name(name))
    return root


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain)
    yield probe
    probe.close()


def started_pids(log: str) -> dict[str, int]:
    """Process name -> pid, from launch's "process started with pid [N]" lines."""
    return {
        match["name"]: int(match["pid"])
        for match in re.finditer(
            r"\[INFO\] \[(?P<name>[\w-]+)\]: process started with pid \[(?P<pid>\d+)\]", log
        )
    }


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_sim_launch_reaches_a_goal_and_stops_cleanly_on_sigint(
    prefix: Path,
    probe: Probe,
    dds_env: dict[str, str],
    tmp_path: Path,
) -> None:
    odometry: list[Odometry] = probe.record(Odometry, "/odom", 1000)
    states: list[String] = probe.record(String, f"/{NODE_NAME}/state", LATCHED)
    health: list[DiagnosticArray] = probe.record(DiagnosticArray, f"/{NODE_NAME}/diagnostics")
    goal_pub = probe.publisher(PoseStamped, "/goal_pose")
    log_path = tmp_path / "launch.log"
    with log_path.open("w") as log_file:
        launch = subprocess.Popen(
            [sys.executable, str(HELPERS / "launch_runner.py"), PACKAGE, "sim.launch.py"],
            env=dds_env | {"AMENT_PREFIX_PATH": str(prefix)},
            cwd=tmp_path,
            stdout=log_file,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its nodes in its process group: none outlives the test
        )
    try:
        ready = probe.spin_until(
            lambda: (
                bool(odometry and states and health)
                and goal_pub.get_subscription_count() > 0
                and diagnostics.inputs_fresh(diagnostics.diagnostics_values(health[-1]), 0.5)
            ),
            STARTUP,
        )
        assert ready, log_path.read_text()
        goal = PoseStamped()
        goal.header.frame_id = "odom"
        goal.pose.position.x, goal.pose.position.y = GOAL
        goal.pose.orientation.w = 1.0
        mark = len(states)
        goal_pub.publish(goal)
        probe.spin_until(
            lambda: any(s.data in ("REACHED", "FAILED") for s in states[mark:]), STARTUP
        )
        seen = [state.data for state in states[mark:]]
        assert seen and seen[-1] == "REACHED", (seen, log_path.read_text()[-3000:])
        position = odometry[-1].pose.pose.position
        assert math.hypot(position.x - GOAL[0], position.y - GOAL[1]) <= TOLERANCE + 0.05
    finally:
        launch.send_signal(signal.SIGINT)
        try:
            code = launch.wait(timeout=60)
        finally:
            if launch.poll() is None:
                os.killpg(launch.pid, signal.SIGKILL)  # the runner and every node it started
                launch.wait()
    log = log_path.read_text()
    assert code == 0, log
    pids = started_pids(log)
    assert {name.rsplit("-", 1)[0] for name in pids} == {"simulator", "controller"}, log
    for name, pid in pids.items():
        assert f"[INFO] [{name}]: process has finished cleanly [pid {pid}]" in log, log
        assert not alive(pid), name
    assert "Traceback" not in log and "[ERROR]" not in log, log
