"""The proportional navigation law (19) and the turn rate it commands (23)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.types import FloatArray


def pn_heading(sigma: ArrayLike, N: ArrayLike, a: ArrayLike) -> FloatArray:
    """Law (19): theta = N sigma + a, for the unwrapped LOS angle sigma (not wrapped here:
    the law is not 2 pi periodic in sigma unless N is an integer, see (24)).
    """
    heading: FloatArray = np.asarray(N, dtype=np.float64) * np.asarray(
        sigma, dtype=np.float64
    ) + np.asarray(a, dtype=np.float64)
    return heading


def pn_turn_rate(sigma_dot: ArrayLike, N: ArrayLike) -> FloatArray:
    """Angular speed (23): w = N sigma', the time derivative of (19)."""
    rate: FloatArray = np.asarray(N, dtype=np.float64) * np.asarray(sigma_dot, dtype=np.float64)
    return rate
