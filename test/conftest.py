"""Shared fixtures: DDS isolation for tests that start real rclpy nodes.

Every DDS test gets a ROS_DOMAIN_ID of its own, held by an OS file lock for the test's duration,
so concurrent test runs on one machine never share a domain (ros-notes: ids 1..101 are safe).
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

DOMAIN_IDS = range(1, 102)
LOCK_DIR = Path(tempfile.gettempdir()) / "pronav_dds_domains"


@pytest.fixture
def dds_domain() -> Iterator[int]:
    """A free ROS_DOMAIN_ID, exclusively ours until the test ends."""
    LOCK_DIR.mkdir(exist_ok=True)
    for domain_id in DOMAIN_IDS:
        handle = open(LOCK_DIR / f"{domain_id}.lock", "w")  # noqa: SIM115 - held for the test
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
    raise RuntimeError("no free ROS_DOMAIN_ID in 1..101")


@pytest.fixture
def dds_env(dds_domain: int) -> dict[str, str]:
    """Environment for child processes: our own domain, discovery kept to this machine."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(dds_domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    return env
