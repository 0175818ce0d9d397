"""The continuity switch (54) to an intermediary goal, Section 6.3."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.types import FloatArray


def continuity_deviation(
    N0: ArrayLike, sigma0: ArrayLike, a0: ArrayLike, N1: ArrayLike, sigma1: ArrayLike
) -> FloatArray:
    """(54): the deviation a1 for which N0 sigma0 + a0 = N1 sigma1 + a1, so that the heading
    does not jump when the law switches from the goal to an intermediary goal G1.

    sigma0: unwrapped LOS angle robot -> current goal at the switch; sigma1: LOS angle robot -> G1
    at the same instant, on the branch the new phase will track (its LosTracker starts there).
    The equality is exact (no wrapping); only a1 mod 2 pi matters for the new path.
    """
    deviation: FloatArray = (
        np.asarray(N0, dtype=np.float64) * np.asarray(sigma0, dtype=np.float64)
        + np.asarray(a0, dtype=np.float64)
        - np.asarray(N1, dtype=np.float64) * np.asarray(sigma1, dtype=np.float64)
    )
    return deviation
