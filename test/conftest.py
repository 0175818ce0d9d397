"""Shared fixtures: DDS isolation for tests that start real rclpy nodes.

Every DDS test gets a ROS_DOMAIN_ID of its own, held by an OS file lock for the test's duration
(`pronav_ros.cli.launcher.private_domain`, the same pool `pronav demo` draws from), so
concurrent test runs and demos on one machine never share a domain.

Property tests run the same examples on every machine (profile "ci", the default), so a verdict
of `make test` reproduces anywhere; HYPOTHESIS_PROFILE=explore draws fresh examples each run, to
search for new counterexamples (add what it finds as a regression example or a fix).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import settings

from pronav_ros.cli.launcher import domain_environment, private_domain

# the test-side helpers (probe, rigs, helper processes) import by module name
sys.path.insert(0, str(Path(__file__).resolve().parent / "helpers"))

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.register_profile("explore", print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def dds_domain() -> Iterator[int]:
    """A free ROS_DOMAIN_ID, exclusively ours until the test ends."""
    with private_domain() as domain_id:
        yield domain_id


@pytest.fixture
def dds_env(dds_domain: int) -> dict[str, str]:
    """Environment for child processes: our own domain, discovery kept to this machine."""
    return domain_environment(dds_domain)
