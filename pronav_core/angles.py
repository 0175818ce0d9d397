"""Angle helpers: the one wrap to (-pi, pi], the paper's [0, 2 pi) convention, and the LOS tracker.

The law (19) theta = N sigma + a is not invariant under sigma -> sigma + 2 pi unless N is an
integer ((24), the "periodic aspect"), so the LOS angle sigma must be followed continuously:
`LosTracker` unwraps it. All angles are radians, counter-clockwise from the x axis.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.types import FloatArray

TWO_PI = 2.0 * math.pi


def wrap_to_2pi(angle: ArrayLike) -> FloatArray:
    """Wrap angles to [0, 2 pi): the paper's convention for the initial LOS angle sigma(t0)."""
    remainder = np.mod(np.asarray(angle, dtype=np.float64), TWO_PI)
    # np.mod rounds a tiny negative angle up to exactly 2 pi
    wrapped: FloatArray = np.where(remainder >= TWO_PI, 0.0, remainder)
    return wrapped


def wrap_to_pi(angle: ArrayLike) -> FloatArray:
    """Wrap angles to (-pi, pi] (elementwise)."""
    wrapped: FloatArray = np.pi - wrap_to_2pi(np.pi - np.asarray(angle, dtype=np.float64))
    return wrapped


class LosTracker:
    """Follows the LOS angle sigma (2) continuously across +-pi, as the law (19) requires.

    The first angle given is kept as it is (pass it through `wrap_to_2pi` for the paper's
    branch); each later one is moved by a multiple of 2 pi to lie within pi of the previous.
    """

    def __init__(self) -> None:
        self._sigma: float | None = None

    @property
    def sigma(self) -> float | None:
        """The unwrapped LOS angle, or None before the first update."""
        return self._sigma

    def reset(self, sigma: float | None = None) -> None:
        """Forget the history; start again from `sigma` (kept as given) if it is not None."""
        self._sigma = sigma

    def update(self, sigma: float) -> float:
        """Take a new measurement of sigma (any branch) and return the unwrapped value."""
        if self._sigma is None:
            self._sigma = float(sigma)
        else:
            self._sigma += float(wrap_to_pi(sigma - self._sigma))
        return self._sigma
