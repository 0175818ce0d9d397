"""The compiled kernels' contract (pronav_core.compiled): typed at import, cached, or warned."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pronav_core.compiled import KERNEL_MODULES, kernel
from pronav_core.navigation.moving import MovingObstacles, timed_clearance
from pronav_core.navigation.scan_processing import cluster_starts

SOURCE_WITHOUT_A_FILE = """
def total(values):
    result = 0.0
    for value in values:
        result += value
    return result
"""


def test_a_kernel_without_a_cache_folder_is_compiled_all_the_same_and_says_so() -> None:
    namespace: dict[str, object] = {}
    exec(SOURCE_WITHOUT_A_FILE, namespace)  # no file: numba has nowhere to cache it
    with pytest.warns(UserWarning, match="total: .*compiled without a cache"):
        total = kernel("(float64[:],)")(namespace["total"])
    assert total(np.array([1.0, 2.5])) == 3.5


def test_an_argument_of_another_type_is_refused_not_compiled_anew() -> None:
    with pytest.raises(TypeError, match="No matching definition"):
        cluster_starts(np.zeros((3, 2), dtype=np.float32), np.arange(3), 0.1, 0.5)


def test_read_only_inputs_of_a_kernel_wrapper_are_taken() -> None:
    # timed_clearance broadcasts its inputs into writable arrays for the kernel
    obstacles = MovingObstacles(
        0.0,
        np.array([[2.0, 0.0]]),
        np.array([[-1.0, 0.0]]),
        np.array([0.5]),
        np.zeros(1),
        np.zeros(1),
    )
    points = np.zeros((1, 3, 2))
    points.flags.writeable = False
    times = np.broadcast_to(np.array([0.0, 1.0, 2.0]), (1, 3))
    clearance = timed_clearance(points, times, obstacles, kappa=0.0)
    np.testing.assert_allclose(clearance, [[1.5, 0.5, -0.5]])


def test_kernel_modules_lists_every_module_that_defines_kernels() -> None:
    """setup.py compiles the kernels of KERNEL_MODULES at install; one left out would be
    compiled at the first start."""
    root = Path(__file__).resolve().parents[2]
    defining = {
        ".".join(path.relative_to(root).with_suffix("").parts)
        for path in (root / "pronav_core").rglob("*.py")
        if "\n@kernel(" in path.read_text()
    }
    assert defining == set(KERNEL_MODULES)
