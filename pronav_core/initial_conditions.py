"""Meeting the law's initial condition (35): theta(t0) = N sigma(t0) + a, Section 4.

Either pick (N, a) so that (35) holds at the start (approach (i)), or regulate the heading
first to the value (35) gives where the law takes over (approach (ii), (38)). Headings and LOS
angles are in the plane frame, radians; sigma takes the paper's [0, 2 pi) branch by default.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.angles import TWO_PI, wrap_to_2pi, wrap_to_pi
from pronav_core.errors import DegenerateGeometryError, NavigationConstantError
from pronav_core.kinematics import line_of_sight
from pronav_core.types import FloatArray


def deviation_for_constant(theta0: ArrayLike, sigma0: ArrayLike, N: ArrayLike) -> FloatArray:
    """(35) solved for a, approach (i): a = theta0 - N sigma0, wrapped to (-pi, pi].

    Only a mod 2 pi matters for the path, so the wrapped value gives the same path.
    Example 1: theta0 = 225 deg, sigma0 = 90 deg: N = 3 gives -pi/4, N = 4 gives -3 pi/4.
    """
    return wrap_to_pi(
        np.asarray(theta0, dtype=np.float64)
        - np.asarray(N, dtype=np.float64) * np.asarray(sigma0, dtype=np.float64)
    )


def constant_for_deviation(
    theta0: ArrayLike, sigma0: ArrayLike, a: ArrayLike, n_min: float = 1.0
) -> FloatArray:
    """(35) solved for N, approach (i): the smallest N >= n_min with N sigma0 + a = theta0
    (mod 2 pi). The solutions are N = (theta0 - a + 2 pi k) / sigma0, spaced 2 pi / |sigma0|.

    Raises DegenerateGeometryError when sigma0 = 0 (no N, or every N, satisfies (35)).
    """
    if n_min < 1.0:
        raise NavigationConstantError(n_min)
    sigma0_ = np.asarray(sigma0, dtype=np.float64)
    if np.any(sigma0_ == 0.0):
        raise DegenerateGeometryError("sigma0 = 0: (35) does not determine N")
    spacing = TWO_PI / np.abs(sigma0_)
    base = (np.asarray(theta0, dtype=np.float64) - np.asarray(a, dtype=np.float64)) / sigma0_
    excess = np.mod(base - n_min, spacing)
    excess = np.where(spacing - excess < 1e-12 * spacing, 0.0, excess)
    constant: FloatArray = n_min + excess
    return constant


def switching_heading(
    point_xy: ArrayLike,
    goal_xy: ArrayLike,
    N: ArrayLike,
    a: ArrayLike,
    sigma: ArrayLike | None = None,
) -> FloatArray:
    """(38): the heading N sigma + a that the robot must reach at `point_xy` before it
    switches to the law (approach (ii)), wrapped to (-pi, pi].

    sigma is the LOS angle from the point to the goal, by default atan2 taken in [0, 2 pi).
    Example 1 with N = 2, a = 0, goal (20, 20): 2.21 rad at (10, 0), 1.92 rad at (6, 0).
    """
    if sigma is None:
        _, sigma_atan = line_of_sight(point_xy, goal_xy)
        sigma = wrap_to_2pi(sigma_atan)
    return wrap_to_pi(
        np.asarray(N, dtype=np.float64) * np.asarray(sigma, dtype=np.float64)
        + np.asarray(a, dtype=np.float64)
    )
