"""What the DDS benchmarks share: a probe node of this process, bounded spins, process figures.

The benchmarks start the real nodes as processes on a private ROS_DOMAIN_ID
(pronav_ros.cli.launcher) and look at them from a probe node in this process; nothing here is
asserted on, it measures.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from rclpy.executors import Executor
from rclpy.node import Node

from pronav_ros.node_runner import EXECUTOR_VARIABLE, make_executor

PROBE_EXECUTOR = "events"
"""The probe's own executor: the cheaper one, the same whichever executor the nodes measured run."""
CLOCK_TICKS = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
PAGE_BYTES = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


class PerfError(RuntimeError):
    """A DDS measurement could not run: a node did not start, discover or answer."""


@dataclass
class Probe:
    """The probe's node and its executor (on their own rclpy context)."""

    node: Node
    executor: Executor

    def spin_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Spin until `done()` or `timeout` seconds; whether it is done."""
        deadline = time.perf_counter() + timeout
        while not done():
            remaining = deadline - time.perf_counter()
            if remaining <= 0.0:
                return False
            self.executor.spin_once(timeout_sec=min(remaining, 0.05))
        return True

    def spin_for(self, seconds: float) -> None:
        """Spin (run callbacks as they come) for `seconds`."""
        self.spin_until(lambda: False, seconds)

    def drain(self, calls: int = 16) -> None:
        """Run the callbacks that are ready now, without waiting."""
        for _ in range(calls):
            self.executor.spin_once(timeout_sec=0.0)


@contextmanager
def probe_session(
    env: Mapping[str, str], domain: int, name: str, executor_name: str = PROBE_EXECUTOR
) -> Iterator[Probe]:
    """A probe node of this process on `domain`, discovery kept to this machine as in `env`,
    spun by the executor named (pronav_ros.node_runner.make_executor)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.utilities import try_shutdown

    saved = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE")
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node(name, context=context)
    executor = make_executor(executor_name, context)
    executor.add_node(node)
    try:
        yield Probe(node, executor)
    finally:
        executor.shutdown()
        node.destroy_node()
        try_shutdown(context=context)
        if saved is None:
            os.environ.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
        else:
            os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = saved


def with_executor(env: Mapping[str, str], executor: str) -> dict[str, str]:
    """`env` with the nodes' executor chosen (pronav_ros.node_runner)."""
    return {**env, EXECUTOR_VARIABLE: executor}


def cpu_seconds(pid: int) -> float:
    """User plus system CPU seconds a process has used (Linux /proc; nan elsewhere)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS  # utime, stime


def resident_mb(pid: int) -> float:
    """A process's resident memory (MB, Linux /proc; nan elsewhere)."""
    try:
        pages = int(Path(f"/proc/{pid}/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return float("nan")
    return pages * PAGE_BYTES / 1e6
