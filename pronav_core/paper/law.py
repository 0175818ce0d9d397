"""The proportional navigation law (19), its turn rate (23), its initial condition (35), (38) and
the continuity switch (54).

theta = N sigma + a (19) with sigma the LOS angle robot -> goal; w = N sigma' (23) is its time
derivative. The law needs theta(t0) = N sigma(t0) + a (35). Either (N, a) are chosen so that it
holds at the start (approach (i)). Or the heading is regulated first to the value (38) at the point
where the law takes over (approach (ii)). At a switch to an intermediary goal G1, (54) picks the
new deviation so that the heading does not jump. Headings and LOS angles are in the plane frame,
radians; sigma is unwrapped (the law is not 2 pi periodic in sigma unless N is an integer, see
(24)). Every function broadcasts over numpy arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from pronav_core.angles import TWO_PI, wrap_to_2pi, wrap_to_pi
from pronav_core.errors import DegenerateGeometryError, NavigationConstantError
from pronav_core.paper.kinematics import line_of_sight
from pronav_core.types import FloatArray


def _float(value: ArrayLike) -> FloatArray:
    return np.asarray(value, dtype=np.float64)


def pn_heading(sigma: ArrayLike, N: ArrayLike, a: ArrayLike) -> FloatArray:
    """Law (19): theta = N sigma + a, for the unwrapped LOS angle sigma (not wrapped here)."""
    heading: FloatArray = _float(N) * _float(sigma) + _float(a)
    return heading


def pn_turn_rate(sigma_dot: ArrayLike, N: ArrayLike) -> FloatArray:
    """Angular speed (23): w = N sigma', the time derivative of (19)."""
    rate: FloatArray = _float(N) * _float(sigma_dot)
    return rate


def deviation_for_constant(theta0: ArrayLike, sigma0: ArrayLike, N: ArrayLike) -> FloatArray:
    """(35) solved for a, approach (i): a = theta0 - N sigma0.

    Not wrapped, so that N sigma0 + a is theta0 exactly; only a mod 2 pi matters for the path.
    Example 1: theta0 = 225 deg, sigma0 = 90 deg: N = 3 gives -pi/4, N = 4 gives -3 pi/4 (mod 2 pi).
    """
    deviation: FloatArray = _float(theta0) - _float(N) * _float(sigma0)
    return deviation


def facing_deviation(sigma0: ArrayLike, N: ArrayLike) -> FloatArray:
    """(35)(i) for a robot that faces its target, theta0 = sigma0: a = -(N - 1) sigma0.

    Then x0 = M sigma0 + a = 0 (43): the stable equilibrium of (44), the straight path.
    """
    deviation: FloatArray = -(_float(N) - 1.0) * _float(sigma0)
    return deviation


def constant_for_deviation(
    theta0: ArrayLike, sigma0: ArrayLike, a: ArrayLike, n_min: float = 1.0
) -> FloatArray:
    """(35) solved for N, approach (i): the smallest N >= n_min with N sigma0 + a = theta0
    (mod 2 pi). The solutions are N = (theta0 - a + 2 pi k) / sigma0, spaced 2 pi / |sigma0|.

    Raises DegenerateGeometryError when sigma0 = 0 (no N, or every N, satisfies (35)).
    """
    if n_min < 1.0:
        raise NavigationConstantError(n_min)
    sigma0_ = _float(sigma0)
    if np.any(sigma0_ == 0.0):
        raise DegenerateGeometryError("sigma0 = 0: (35) does not determine N")
    spacing = TWO_PI / np.abs(sigma0_)
    base = (_float(theta0) - _float(a)) / sigma0_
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
    return wrap_to_pi(pn_heading(sigma, N, a))


def continuity_deviation(
    N0: ArrayLike, sigma0: ArrayLike, a0: ArrayLike, N1: ArrayLike, sigma1: ArrayLike
) -> FloatArray:
    """(54): the deviation a1 for which N0 sigma0 + a0 = N1 sigma1 + a1, so that the heading
    does not jump when the law switches from the goal to an intermediary goal G1.

    sigma0: unwrapped LOS angle robot -> current goal at the switch; sigma1: LOS angle robot -> G1
    at the same instant, on the branch the new phase will track (its LosTracker starts there).
    The equality is exact (no wrapping); only a1 mod 2 pi matters for the new path.
    """
    deviation: FloatArray = _float(N0) * _float(sigma0) + _float(a0) - _float(N1) * _float(sigma1)
    return deviation
