"""The path under the law in closed form (42), its final LOS angle and heading (Section 5), the
law that arrives with a given heading, its length and time, and whether it reaches the goal
(Propositions 1-3, (28), (29)).

Frame: the goal-centred polar frame of the paper. r is the robot-goal range and sigma the
(unwrapped) angle of the LOS from the robot to the goal, so the robot sits at
goal - r (cos sigma, sin sigma). The start is (r0, sigma0); the law (19) is assumed to hold at
the start, theta0 = N sigma0 + a (35). With M = N - 1 and x = M sigma + a = theta - sigma (43),
(44) reads alpha x' = -sin x with alpha = r / (M v) > 0. x runs monotonically from x0 to the stable
equilibrium 2 pi n of its basin ((2n - 1) pi, (2n + 1) pi). It never reaches it before the goal.
Everything broadcasts over numpy arrays of sigma0, N and a.
"""

from __future__ import annotations

import enum
import math

import numpy as np
from numpy.typing import ArrayLike
from scipy import special

from pronav_core.angles import TWO_PI, wrap_to_2pi, wrap_to_pi
from pronav_core.errors import DegenerateGeometryError, NavigationConstantError
from pronav_core.paper.kinematics import line_of_sight
from pronav_core.types import BoolArray, FloatArray

SINGULAR_TOLERANCE = 1e-9
"""|x0 - (pi + 2 n pi)| at or below which a start counts as singular (Proposition 3)."""

_PURSUIT_SPIRAL_END = 1e-4
"""Smallest range ratio sampled geometrically on the logarithmic spiral of deviated pursuit."""


class Reach(enum.Enum):
    """What the law does from a start (Propositions 1-3)."""

    REACHES = "reaches"
    """The range goes to zero."""
    SINGULAR = "singular"
    """N > 1 and M sigma0 + a = pi + 2 n pi: the robot heads straight away for ever (Prop. 3)."""
    RECEDES = "recedes"
    """N = 1 with cos a <= 0: the range never decreases (Prop. 2)."""


def navigation_offset(N: ArrayLike) -> FloatArray:
    """M = N - 1 of (22), after checking N >= 1 (law (19)); raises NavigationConstantError."""
    N_ = np.asarray(N, dtype=np.float64)
    bad = ~(N_ >= 1.0)
    if np.any(bad):
        raise NavigationConstantError(N_[bad].flat[0])
    return N_ - 1.0


def initial_offset(sigma0: ArrayLike, N: ArrayLike, a: ArrayLike) -> FloatArray:
    """x0 = M sigma0 + a = theta0 - sigma0 (43) at the start."""
    offset: FloatArray = navigation_offset(N) * np.asarray(sigma0, dtype=np.float64) + np.asarray(
        a, dtype=np.float64
    )
    return offset


def equilibrium_index(x0: ArrayLike) -> FloatArray:
    """n of the stable equilibrium x = 2 pi n whose basin ((2n-1) pi, (2n+1) pi] holds x0 (44)."""
    index: FloatArray = np.floor((np.asarray(x0, dtype=np.float64) + math.pi) / TWO_PI)
    return index


def singular_start(
    sigma0: ArrayLike, N: ArrayLike, a: ArrayLike, tolerance: float = SINGULAR_TOLERANCE
) -> BoolArray:
    """Proposition 3's exception: N > 1 and M sigma0 + a = pi + 2 n pi, within `tolerance`.

    From there x = pi is an equilibrium of (44): the robot moves straight away from the goal.
    Returns a boolean array.
    """
    M = navigation_offset(N)
    x0 = initial_offset(sigma0, N, a)
    singular: BoolArray = (M > 0.0) & (np.abs(wrap_to_pi(x0 - math.pi)) <= tolerance)
    return singular


def reaches_goal(
    sigma0: ArrayLike, N: ArrayLike, a: ArrayLike, tolerance: float = SINGULAR_TOLERANCE
) -> BoolArray:
    """Whether the law (19) with (N, a) takes the robot from LOS angle sigma0 to the goal.

    N = 1 (pursuit): reaches iff cos a > tolerance (Propositions 1, 2; a = +-pi/2 circles).
    N > 1: reaches unless the start is singular (Proposition 3). Returns a boolean array.
    """
    M = navigation_offset(N)
    pursuit_reaches = np.cos(np.asarray(a, dtype=np.float64)) > tolerance
    reaches: BoolArray = np.where(
        M > 0.0, ~singular_start(sigma0, N, a, tolerance), pursuit_reaches
    )
    return reaches


def reachability(sigma0: float, N: float, a: float, tolerance: float = SINGULAR_TOLERANCE) -> Reach:
    """The verdict of Propositions 1-3 for one start, with its reason."""
    if bool(singular_start(sigma0, N, a, tolerance)):
        return Reach.SINGULAR
    if bool(reaches_goal(sigma0, N, a, tolerance)):
        return Reach.REACHES
    return Reach.RECEDES


def final_los_angle(
    sigma0: ArrayLike, N: ArrayLike, a: ArrayLike, tolerance: float = SINGULAR_TOLERANCE
) -> FloatArray:
    """LOS angle at the goal (Section 5): sigma(tf) = (2 pi n - a) / M, n from x0's basin.

    For x0 in [0, pi) this is -a / M, for x0 in (pi, 2 pi] it is (2 pi - a) / M, as in the
    paper; the value is on the branch of sigma0 (unwrapped). Pure pursuit (N = 1, a = 0 mod
    2 pi) keeps sigma0. NaN where there is no limit: singular starts, pursuit that does not
    reach, and deviated pursuit (a logarithmic spiral whose LOS angle turns without bound).
    """
    M = navigation_offset(N)
    sigma0_ = np.asarray(sigma0, dtype=np.float64)
    a_ = np.asarray(a, dtype=np.float64)
    x0 = M * sigma0_ + a_
    safe_M = np.where(M > 0.0, M, 1.0)
    pn_final = (TWO_PI * equilibrium_index(x0) - a_) / safe_M
    pursuit_final = np.where(np.abs(wrap_to_pi(a_)) == 0.0, sigma0_, np.nan)
    final = np.where(M > 0.0, pn_final, pursuit_final)
    final_los: FloatArray = np.where(singular_start(sigma0, N, a, tolerance), np.nan, final)
    return final_los


def final_heading(sigma0: ArrayLike, N: ArrayLike, a: ArrayLike) -> FloatArray:
    """Heading at the goal, wrapped to (-pi, pi]: the final LOS angle (Section 5, Figs. 8, 9).

    At the goal x = theta - sigma reaches 2 pi n, so the robot arrives along the LOS:
    theta(tf) = sigma(tf) mod 2 pi. NaN where `final_los_angle` is.
    """
    heading: FloatArray = wrap_to_pi(final_los_angle(sigma0, N, a))
    return heading


def arrival_constant(sigma0: ArrayLike, x0: ArrayLike, heading: ArrayLike) -> FloatArray:
    """N of the law whose path (42) from LOS angle sigma0 with x0 = theta0 - sigma0 arrives
    with `heading`; then a = x0 - (N - 1) sigma0 (43).

    For x0 in (-pi, pi), sigma(tf) = sigma0 - x0 / M (Section 5), so M = -x0 / d with
    d = wrap(heading - sigma0) the LOS's turn. NaN where no M > 0 gives it: x0 = 0, d = 0, x0
    and d of one sign, or |x0| >= pi.
    """
    x0_ = np.asarray(x0, dtype=np.float64)
    turn = wrap_to_pi(np.asarray(heading, dtype=np.float64) - np.asarray(sigma0, dtype=np.float64))
    with np.errstate(divide="ignore", invalid="ignore"):
        M = -x0_ / turn
    valid = (M > 0.0) & np.isfinite(M) & (np.abs(x0_) < math.pi)
    constant: FloatArray = np.where(valid, 1.0 + M, np.nan)
    return constant


def closed_form_range(
    sigma: ArrayLike, r0: ArrayLike, sigma0: ArrayLike, N: ArrayLike, a: ArrayLike
) -> FloatArray:
    """Range at LOS angle sigma on the path (42), M > 0:
    r = r0 (sin(M sigma + a) / sin(M sigma0 + a)) ** (1 / M).

    NaN where the ratio of sines is negative (sigma is not on this path's branch).
    """
    M = navigation_offset(N)
    safe_M = np.where(M > 0.0, M, np.nan)
    a_ = np.asarray(a, dtype=np.float64)
    ratio = np.sin(safe_M * np.asarray(sigma, dtype=np.float64) + a_) / np.sin(
        safe_M * np.asarray(sigma0, dtype=np.float64) + a_
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        r: FloatArray = np.where(
            ratio >= 0.0, np.asarray(r0, dtype=np.float64) * ratio ** (1.0 / safe_M), np.nan
        )
    return r


def _distance_to_equilibrium(x0: FloatArray) -> FloatArray:
    """u0 = |x0 - 2 pi n| in [0, pi]: the path only depends on it and on its sign."""
    distance: FloatArray = np.abs(x0 - TWO_PI * equilibrium_index(x0))
    return distance


def peak_range_ratio(sigma0: ArrayLike, N: ArrayLike, a: ArrayLike) -> FloatArray:
    """max r / r0 along the path (42): 1 / sin(u0) ** (1 / M) when u0 = |x0 - 2 pi n| > pi / 2
    (the robot first moves away, r' = -v cos x > 0), else 1. inf for singular starts, 1 for N = 1
    starts that reach (the range decreases at once), inf for those that do not.
    """
    M = navigation_offset(N)
    safe_M = np.where(M > 0.0, M, 1.0)
    u0 = _distance_to_equilibrium(initial_offset(sigma0, N, a))
    with np.errstate(divide="ignore", over="ignore"):
        pn_peak = np.where(u0 > 0.5 * math.pi, np.sin(u0) ** (-1.0 / safe_M), 1.0)
    peak = np.where(M > 0.0, pn_peak, 1.0)
    peak_ratio: FloatArray = np.where(reaches_goal(sigma0, N, a), peak, np.inf)
    return peak_ratio


def path_length(r0: ArrayLike, sigma0: ArrayLike, N: ArrayLike, a: ArrayLike) -> FloatArray:
    """Length of the path (42) from the start to the goal; inf where the goal is not reached.

    The arc length ds = r dsigma / |sin x| integrates in closed form. Let u0 = |x0 - 2 pi n|, s
    = sin u0, p = 1 / M and F = 2F1(p/2, 1/2; p/2 + 1; s^2). Then L = r0 F for u0 <= pi/2. For
    u0 > pi/2 the path first swings out, then comes back: L = r0 (B(p/2, 1/2) / (M s^p) - F). N
    = 1: L = r0 / cos a (the path behind (28), (29))."""
    M = navigation_offset(N)
    r0_ = np.asarray(r0, dtype=np.float64)
    a_ = np.asarray(a, dtype=np.float64)
    safe_M = np.where(M > 0.0, M, 1.0)
    p = 1.0 / safe_M
    u0 = _distance_to_equilibrium(initial_offset(sigma0, N, a))
    s = np.sin(u0)
    hyper = special.hyp2f1(0.5 * p, 0.5, 0.5 * p + 1.0, s * s)
    # the swing-out term is selected below only where it applies (M > 0, u0 > pi / 2)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        swing = np.exp(special.betaln(0.5 * p, 0.5) - np.log(safe_M) - p * np.log(s))
    pn_length = np.where(u0 <= 0.5 * math.pi, hyper, swing - hyper)
    with np.errstate(divide="ignore"):
        pursuit_length = 1.0 / np.cos(a_)
    ratio = np.where(M > 0.0, pn_length, pursuit_length)
    length: FloatArray = np.where(reaches_goal(sigma0, N, a), r0_ * ratio, np.inf)
    return length


def time_to_goal(
    r0: ArrayLike, sigma0: ArrayLike, N: ArrayLike, a: ArrayLike, v: ArrayLike
) -> FloatArray:
    """Time to the goal at constant speed v: path length / v; (28), (29) when N = 1."""
    time: FloatArray = path_length(r0, sigma0, N, a) / np.asarray(v, dtype=np.float64)
    return time


def pursuit_time(r0: ArrayLike, v: ArrayLike) -> FloatArray:
    """Pure pursuit (N = 1, a = 0) reaches the goal at tf = r0 / v (28)."""
    time: FloatArray = np.asarray(r0, dtype=np.float64) / np.asarray(v, dtype=np.float64)
    return time


def deviated_pursuit_time(r0: ArrayLike, a: ArrayLike, v: ArrayLike) -> FloatArray:
    """Deviated pursuit (N = 1, |a| < pi/2) reaches the goal at tf = r0 / (v cos a) (29)."""
    time: FloatArray = np.asarray(r0, dtype=np.float64) / (
        np.asarray(v, dtype=np.float64) * np.cos(np.asarray(a, dtype=np.float64))
    )
    return time


def _law_points(
    r0: float, sigma0: float, M: FloatArray, a: FloatArray, n_range: int, n_angle: int
) -> tuple[FloatArray, FloatArray]:
    """(r, sigma) samples (m, n_range + n_angle) of (42) for M > 0 and u0 > 0, start to goal."""
    x0 = M * sigma0 + a
    n_eq = equilibrium_index(x0)
    toward = np.where(x0 >= TWO_PI * n_eq, 1.0, -1.0)
    u0 = np.abs(x0 - TWO_PI * n_eq)
    s = np.sin(u0)
    # Range-spaced samples: tau runs over the total range variation V = (peak - 1) + peak,
    # rising from r0 to the peak while u > pi/2 (r' = -v cos x > 0), then falling to zero.
    with np.errstate(over="ignore", invalid="ignore"):
        peak = np.where(u0 > 0.5 * math.pi, s ** (-1.0 / M), 1.0)
        tau = (2.0 * peak - 1.0) * np.linspace(0.0, 1.0, n_range)[None, :]
        rising = tau < peak - 1.0
        rho = np.where(rising, 1.0 + tau, np.maximum(2.0 * peak - 1.0 - tau, 0.0))
        arcsin = np.arcsin(np.minimum(s * rho**M, 1.0))
    u_range = np.where(rising, math.pi - arcsin, arcsin)
    u_range[:, 0] = u0[:, 0]
    u_range[:, -1] = 0.0
    u_angle = u0 * np.linspace(1.0, 0.0, n_angle + 2)[None, 1:-1]
    u = -np.sort(-np.concatenate([u_range, u_angle], axis=1), axis=1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r = r0 * np.exp((np.log(np.sin(u)) - np.log(s)) / M)
    r[:, 0] = r0
    r[:, -1] = 0.0
    sigma = (TWO_PI * n_eq + toward * u - a) / M
    return r, sigma


def _pursuit_points(
    r0: float, sigma0: float, a: FloatArray, n_range: int, n_angle: int
) -> tuple[FloatArray, FloatArray]:
    """(r, sigma) samples of a straight approach (a = 0) or of the logarithmic spiral
    sigma = sigma0 + tan(a) ln(r / r0) of deviated pursuit (N = 1, from (22))."""
    rho_line = np.linspace(1.0, 0.0, n_range)
    rho_spiral = np.geomspace(1.0, _PURSUIT_SPIRAL_END, n_angle + 2)[1:-1]
    rho = -np.sort(-np.concatenate([rho_line, rho_spiral]))[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        turn = np.where(rho > 0.0, np.tan(a) * np.log(rho), 0.0)
    return np.broadcast_to(r0 * rho, turn.shape), sigma0 + turn


def closed_form_paths(
    r0: float, sigma0: float, N: ArrayLike, a: ArrayLike, samples: int = 64
) -> FloatArray:
    """Paths (42) for many candidates (N_i, a_i) from one start: shape (n, samples, 2).

    Points are robot positions relative to the goal, -r (cos sigma, sin sigma), from the start
    (row 0) to the goal (last row, exactly (0, 0)); rows of candidates that do not reach the goal
    are NaN. Half the samples are evenly spaced in range travelled (r swings out and back when
    u0 > pi/2), half evenly spaced in LOS angle. They are merged in order along the path, so
    that no segment is long in range or in angle. N = 1: the straight line (a = 0) or the
    logarithmic spiral of deviated pursuit; N > 1 with x0 = 2 pi n: the straight line."""
    if samples < 4:
        raise ValueError(f"samples = {samples} must be >= 4")
    N_, a_ = np.broadcast_arrays(
        np.atleast_1d(np.asarray(N, dtype=np.float64)),
        np.atleast_1d(np.asarray(a, dtype=np.float64)),
    )
    M = navigation_offset(N_)
    x0 = M * sigma0 + a_
    straight = (M > 0.0) & (_distance_to_equilibrium(x0) == 0.0)
    reaches = reaches_goal(sigma0, N_, a_) & np.isfinite(peak_range_ratio(sigma0, N_, a_))
    law = reaches & (M > 0.0) & ~straight
    pursuit = reaches & ((M == 0.0) | straight)
    n_range = samples // 2
    r = np.full((N_.shape[0], samples), np.nan)
    sigma = np.full((N_.shape[0], samples), np.nan)
    if np.any(law):
        r[law], sigma[law] = _law_points(
            r0, sigma0, M[law][:, None], a_[law][:, None], n_range, samples - n_range
        )
    if np.any(pursuit):
        deviation = np.where(straight, 0.0, a_)[pursuit][:, None]
        r[pursuit], sigma[pursuit] = _pursuit_points(
            r0, sigma0, deviation, n_range, samples - n_range
        )
    paths: FloatArray = np.stack([-r * np.cos(sigma), -r * np.sin(sigma)], axis=-1)
    return paths


def start_line_of_sight(
    start_xy: ArrayLike, goal_xy: ArrayLike, sigma0: float | None = None
) -> tuple[float, float]:
    """(r0, sigma0) of a start (2): sigma0 on the branch the law will track.

    By default atan2 taken in [0, 2 pi), the paper's convention; a given sigma0 must equal the
    LOS angle + 2 pi k. Raises DegenerateGeometryError otherwise, or when start = goal.
    """
    r0, sigma_atan = line_of_sight(start_xy, goal_xy)
    if float(r0) == 0.0:
        raise DegenerateGeometryError(f"start {start_xy!r} is the goal {goal_xy!r}: no LOS (2)")
    if sigma0 is None:
        return float(r0), float(wrap_to_2pi(sigma_atan))
    if abs(float(wrap_to_pi(sigma0 - sigma_atan))) > 1e-9:
        raise DegenerateGeometryError(
            f"sigma0 = {sigma0} is not the LOS angle {float(sigma_atan)} + 2 pi k of the start"
        )
    return float(r0), float(sigma0)


def closed_form_path(
    start_xy: ArrayLike,
    goal_xy: ArrayLike,
    N: float,
    a: float,
    sigma0: float | None = None,
    samples: int = 200,
) -> FloatArray:
    """The path (42) from start to goal as a (samples, 2) polyline in the plane frame.

    sigma0 as in `start_line_of_sight` (default: atan2 in [0, 2 pi)). NaN rows when the goal
    is not reached.
    """
    r0, start_sigma = start_line_of_sight(start_xy, goal_xy, sigma0)
    relative = closed_form_paths(r0, start_sigma, [N], [a], samples)[0]
    path: FloatArray = relative + np.asarray(goal_xy, dtype=np.float64)
    return path
