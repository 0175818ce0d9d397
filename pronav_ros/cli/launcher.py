"""Nodes as separate processes on a private DDS domain: what `pronav demo` and the tests use.

There is no `ros2 launch` in a PyPI install of ROS 2, and the demo must not disturb (or hear)
anything else on the machine. This module reserves a ROS_DOMAIN_ID with an OS file lock (the same
pool as the tests' `dds_domain` fixture) and keeps discovery on this machine. It finds the
package's executables, starts them and stops them with a signal, as `ros2 launch` would.
"""

from __future__ import annotations

import atexit
import dataclasses
import fcntl
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import weakref
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

import yaml

from pronav_core.navigation.config import config_for_robot
from pronav_ros.controller_params import NODE_NAME as CONTROLLER_NODE
from pronav_ros.parameters import ParameterValue
from sim_node.world import LaserMountSpec, World, load_world

DOMAIN_IDS = range(1, 102)
"""ROS_DOMAIN_ID values safe on any machine (ros-notes); the tests draw from the same pool."""
DOMAIN_LOCK_DIR = Path(tempfile.gettempdir()) / "pronav_dds_domains"
LOCKSTEP_TIMEOUT = 0.1
"""Wall seconds the lockstep simulator waits for an answer before it steps anyway."""
MOUNTED_LASER_FRAME = "laser"
"""The simulator's laser_frame for a world whose laser is off the robot centre."""
STOP_TIMEOUT = 10.0
"""Seconds a node gets to exit after SIGINT before it is killed."""


class LauncherError(RuntimeError):
    """A node cannot be found or started, or no DDS domain is free."""


@contextmanager
def private_domain() -> Iterator[int]:
    """A ROS_DOMAIN_ID that no other demo or test on this machine uses while we hold it."""
    DOMAIN_LOCK_DIR.mkdir(exist_ok=True)
    for domain_id in DOMAIN_IDS:
        handle = open(DOMAIN_LOCK_DIR / f"{domain_id}.lock", "w")  # noqa: SIM115 - held below
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        try:
            yield domain_id
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
            handle.close()
        return
    raise LauncherError(f"no free ROS_DOMAIN_ID in {DOMAIN_IDS.start}..{DOMAIN_IDS.stop - 1}")


def domain_environment(domain_id: int) -> dict[str, str]:
    """This process's environment with the domain set and discovery kept to this machine."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    env["RCUTILS_LOGGING_BUFFERED_STREAM"] = "0"
    return env


def find_executable(name: str) -> str | None:
    """The package's executable `name`: beside the running `pronav` (venv bin or the colcon
    install's lib/pronav_ros), beside the interpreter, then on PATH; None if not installed."""
    folders = [Path(sys.argv[0]).resolve().parent, Path(sys.executable).parent]
    search = os.pathsep.join([*map(str, folders), os.environ.get("PATH", "")])
    return shutil.which(name, path=search)


def ros_arguments(
    parameters: Mapping[str, ParameterValue], params_file: Path | None = None, namespace: str = ""
) -> list[str]:
    """`--ros-args [-r __ns:=NS] [--params-file FILE] -p name:=value ...` for a node."""
    arguments = ["--ros-args"]
    if namespace:
        arguments += ["-r", f"__ns:={namespace}"]
    if params_file is not None:
        arguments += ["--params-file", str(params_file)]
    for name, value in parameters.items():
        text = ("true" if value else "false") if isinstance(value, bool) else str(value)
        arguments += ["-p", f"{name}:={text}"]
    return arguments


def write_parameters_file(
    path: Path, node_name: str, values: Mapping[str, ParameterValue], namespace: str = ""
) -> Path:
    """A `--params-file` YAML: {[namespace/]node_name: {ros__parameters: values}}."""
    key = f"{namespace.rstrip('/')}/{node_name}" if namespace else node_name
    path.write_text(yaml.safe_dump({key: {"ros__parameters": dict(values)}}, sort_keys=False))
    return path


def parameters_in_file(path: Path, node_name: str) -> dict[str, ParameterValue]:
    """The `ros__parameters` a `--params-file` YAML gives the node `node_name` in any namespace:
    those of every top-level key naming it (`node_name`, `/ns/node_name`, `/**/node_name`) or
    every node (`/**`), merged in file order; LauncherError if the file gives it none."""
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise LauncherError(f"{path}: cannot read parameters: {error}") from error
    values: dict[str, ParameterValue] = {}
    found = False
    entries = document.items() if isinstance(document, dict) else ()
    for key, entry in entries:
        if str(key).rsplit("/", 1)[-1] in (node_name, "**") and isinstance(entry, dict):
            parameters = entry.get("ros__parameters")
            if isinstance(parameters, dict):
                values.update(parameters)
                found = True
    if not found:
        raise LauncherError(f"{path}: no ros__parameters for {node_name!r} (or '/**')")
    return values


def controller_parameters_for(
    world: World, avoidance_mode: str | None = None, robot: str | None = None
) -> dict[str, ParameterValue]:
    """The controller's parameters for a world's robot: its limits, radius and tolerance (as
    `pronav run` and `pronav bench` configure the navigator), lockstep sim time, and the
    robot's frames as the simulator names them."""
    spec = world.robot(robot)
    config = config_for_robot(world.robot_limits(spec), avoidance_mode)
    values: dict[str, ParameterValue] = dict(dataclasses.asdict(config))
    values.update(use_sim_time=True, control_frequency=0.0)
    if len(world.robots) > 1:  # the simulator (robot_namespaces auto) prefixes their frames
        frame = f"{spec.name}/base_link"
        values.update(base_frame=frame)  # its scans are in it: no transform needed
    return values


ROBOT_PRESETS = Path("config") / "robots"
"""Folder of the robot presets (controller parameter files) in the package's share."""
ROBOT_WORLDS = Path("worlds") / "robots"
"""Folder of the presets' robots in the simulator (world files) in the package's share."""
SIMULATOR_FRAMES = ("odom_frame", "base_frame")


def robot_preset(share: Path, name: str) -> tuple[Path, Path]:
    """The controller parameters (config/robots/NAME.yaml) and the simulator's world
    (worlds/robots/NAME.yaml) of the robot preset `name` in the package's `share` folder;
    LauncherError naming the presets there for any other name."""
    known = sorted(path.stem for path in (share / ROBOT_PRESETS).glob("*.yaml"))
    if name not in known:
        raise LauncherError(
            f"robot {name!r} has no preset in {share / ROBOT_PRESETS} "
            f"(known: {', '.join(known) or 'none'})"
        )
    return share / ROBOT_PRESETS / f"{name}.yaml", share / ROBOT_WORLDS / f"{name}.yaml"


def preset_in_simulator(
    preset: Path, world: World
) -> tuple[dict[str, ParameterValue], dict[str, ParameterValue]]:
    """A robot preset's controller parameters for a lockstep run of its world, and the
    simulator's frame parameters. The preset's values go over the world's
    (controller_parameters_for). The simulator names the frames as the preset does: the laser's
    mount reaches the controller through the simulator's /tf_static."""
    values = controller_parameters_for(world) | parameters_in_file(preset, CONTROLLER_NODE)
    values.update(use_sim_time=True, control_frequency=0.0)
    frames = {name: values[name] for name in SIMULATOR_FRAMES}
    return values, frames


def simulator_parameters_for(world_file: Path) -> dict[str, ParameterValue]:
    """The simulator's parameters for a lockstep run of `world_file` that publishes /clock.

    A short lockstep_timeout keeps the sim clock moving (slowly) while the controller is idle,
    so that its inputs never look stale when the goal comes. A world whose laser is mounted off
    the robot centre gets laser_frame "laser", whose mount /tf_static then gives."""
    values: dict[str, ParameterValue] = {
        "world_file": str(world_file.resolve()),
        "real_time_factor": 0.0,
        "lockstep_timeout": LOCKSTEP_TIMEOUT,
        "publish_clock": True,
    }
    if load_world(world_file).laser.mount != LaserMountSpec():
        values["laser_frame"] = MOUNTED_LASER_FRAME
    return values


_RUNNING: weakref.WeakSet[NodeProcess] = weakref.WeakSet()
"""Node processes not stopped yet: killed when this interpreter exits, so that no node outlives
the demo or test that started it (and talks to whoever takes its DDS domain next)."""


@atexit.register
def _kill_leftovers() -> None:
    for process in list(_RUNNING):
        process.stop(signal.SIGKILL, timeout=1.0)


class NodeProcess:
    """A node in its own process; its stdout and stderr go to `log_path`."""

    def __init__(
        self, name: str, command: list[str], env: Mapping[str, str], log_path: Path
    ) -> None:
        self.name = name
        self.log_path = log_path
        self._log = open(log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.process = subprocess.Popen(
            command, env=dict(env), stdout=self._log, stderr=subprocess.STDOUT
        )
        _RUNNING.add(self)

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")

    def running(self) -> bool:
        return self.process.poll() is None

    def stop(self, sig: int = signal.SIGINT, timeout: float = STOP_TIMEOUT) -> int:
        """Send `sig`, wait for the exit (SIGKILL after `timeout` s); the exit status."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if not self._log.closed:
            self._log.close()
        _RUNNING.discard(self)
        return self.process.returncode


def start_node(
    executable: str,
    parameters: Mapping[str, ParameterValue],
    env: Mapping[str, str],
    log_dir: Path,
    params_file: Path | None = None,
    namespace: str = "",
) -> NodeProcess:
    """Start the package's `executable` with parameters; LauncherError if it is not installed."""
    path = find_executable(executable)
    if path is None:
        raise LauncherError(f"executable {executable!r} is not installed (run `make venv`)")
    log_name = (
        f"{namespace.strip('/').replace('/', '_')}_{executable}" if namespace else (executable)
    )
    return NodeProcess(
        executable,
        [path, *ros_arguments(parameters, params_file, namespace)],
        env,
        log_dir / f"{log_name}.log",
    )


__all__ = [
    "CONTROLLER_NODE",
    "LauncherError",
    "NodeProcess",
    "controller_parameters_for",
    "domain_environment",
    "find_executable",
    "parameters_in_file",
    "private_domain",
    "ros_arguments",
    "simulator_parameters_for",
    "start_node",
    "write_parameters_file",
]
