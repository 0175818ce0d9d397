"""The law's running state for the navigator: (N, a), the target and the tracked LOS angle.

Angles are in the odometry frame. sigma is unwrapped continuously (the paper's "periodic
aspect", (24)). For a non-integer N, theta = N sigma + a is not invariant under sigma -> sigma +
2 pi, so the branch chosen at the law's start is kept for the whole law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pronav_core.angles import TWO_PI
from pronav_core.compiled import kernel
from pronav_core.errors import NavigationConstantError
from pronav_core.types import FloatArray, Goal


def wrap(angle: float) -> float:
    """A scalar angle wrapped to (-pi, pi]: `angles.wrap_to_pi`'s formula without numpy."""
    return math.pi - (math.pi - angle) % TWO_PI


@dataclass
class LawParameters:
    """The law theta = N sigma + a (19) toward `target`, sigma the last unwrapped LOS angle."""

    N: float
    a: float
    target: Goal
    sigma: float

    def track_sigma(self, x: float, y: float) -> float:
        """Unwrapped LOS angle (2) from (x, y) to the target, continuous with the last one."""
        raw = math.atan2(self.target.y - y, self.target.x - x)
        self.sigma += wrap(raw - self.sigma)
        return self.sigma

    def heading(self) -> float:
        """The law's heading N sigma + a (19) at the last tracked sigma (unwrapped):
        law.pn_heading's arithmetic on floats, as every control step asks for it."""
        return self.N * self.sigma + self.a

    def switched(self, target: Goal, N: float, x: float, y: float) -> LawParameters:
        """The law toward a new target with the deviation of the continuity condition (54).

        N0 sigma_G + a0 = N1 sigma_G1 + a1: the heading is the same on both sides of the
        switch. sigma_G1 takes the branch closest to the current sigma.
        """
        raw = math.atan2(target.y - y, target.x - x)
        sigma1 = self.sigma + wrap(raw - self.sigma)
        a1 = self.N * self.sigma + self.a - N * sigma1  # law.continuity_deviation, on floats
        return LawParameters(N=N, a=a1, target=target, sigma=sigma1)

    def is_singular(self, margin: float) -> bool:
        """Whether the law heads (nearly) straight away from its target: x within `margin` of
        pi (44); closed_form.singular_start's test on floats, as every scan's step asks."""
        M = self.N - 1.0
        if not M >= 0.0:
            raise NavigationConstantError(self.N)
        return M > 0.0 and abs(wrap(M * self.sigma + self.a - math.pi)) <= margin


def los_rate(
    x: float, y: float, yaw: float, v: float, target: Goal, target_velocity: tuple[float, float]
) -> float:
    """sigma' from (18) with the measured speed v, plus the target's own motion across the LOS.

    r sigma' = vG . e_perp - v sin(theta - sigma), e_perp = (-sin sigma, cos sigma).
    """
    dx, dy = target.x - x, target.y - y
    r = math.hypot(dx, dy)
    if r < 1e-9:
        return 0.0
    sigma = math.atan2(dy, dx)
    across = -target_velocity[0] * math.sin(sigma) + target_velocity[1] * math.cos(sigma)
    return (across - v * math.sin(yaw - sigma)) / r


def candidate_paths(
    r0: FloatArray, sigma0: FloatArray, N: FloatArray, a: FloatArray, horizon: float, samples: int
) -> FloatArray:
    """The first `horizon` metres of the paths (42) of many candidates at once.

    Each candidate has its own start (range r0, LOS angle sigma0 to its own target) and its own
    (N, a): a multi-start form of `closed_form.closed_form_paths`, cut where the range has
    fallen by `horizon` (the part a scan can judge). Returns points (n, samples, 2) relative to
    each target, the robot first. For M > 0, let u = |x - 2 pi n| be the distance of
    x = M sigma + a from its stable equilibrium (44); then r = r0 (sin u / sin u0)^(1/M). Half
    the points are evenly spaced in u and half in u0 t^M (t even). That is even in range near
    the target, where r falls steeply, so that no segment jumps across an obstacle. N = 1 (pursuit):
    evenly in range on the spiral sigma = sigma0 + tan(a) ln(r / r0). NaN rows where the law
    does not reach the target (a singular start).
    """
    # the kernel takes only writable float64 arrays: the others are copied
    r0, sigma0, N, a = (np.require(values, np.float64, ["W"]) for values in (r0, sigma0, N, a))
    return _candidate_paths(r0, sigma0, N, a, float(horizon), int(samples))


@kernel("(int64, int64)")
def _falling(index: int, count: int) -> float:
    """The index-th of `count` values falling evenly from 1 to 0 (np.linspace(1, 0, count))."""
    return 1.0 if count == 1 else 1.0 - index / (count - 1)


@kernel("(float64[:], float64[:], float64[:], float64[:], float64, int64)")
def _candidate_paths(
    r0: FloatArray, sigma0: FloatArray, N: FloatArray, a: FloatArray, horizon: float, samples: int
) -> FloatArray:
    """candidate_paths, one candidate at a time (compiled): the two runs of u, each falling
    from u0 to the cut, are merged in falling order."""
    count = r0.size
    half = samples // 2
    points = np.empty((count, samples, 2))
    u = np.empty(samples)
    for row in range(count):
        M = N[row] - 1.0
        pursuit = M < 1e-9
        safe_M = 1.0 if pursuit else M
        kept = max(1.0 - horizon / max(r0[row], 1e-9), 0.0)  # range ratio at the cut
        x0 = M * sigma0[row] + a[row]
        x_eq = 2.0 * math.pi * math.floor((x0 + math.pi) / (2.0 * math.pi))
        u0 = abs(x0 - x_eq)
        side = 1.0 if x0 >= x_eq else -1.0
        sin_u0 = math.sin(u0)
        line = sin_u0 < 1e-9
        if pursuit or line:  # straight lines and pursuit spirals: evenly in range
            slope = math.tan(a[row]) if pursuit else 0.0
            for k in range(samples):
                fall = (k / (samples - 1) if samples > 1 else 0.0) * (1.0 - kept)
                r = r0[row] * (1.0 - fall)
                sigma = sigma0[row] + slope * math.log(max(1.0 - fall, 1e-6))
                points[row, k, 0] = -r * math.cos(sigma)
                points[row, k, 1] = -r * math.sin(sigma)
        else:
            u_cut = math.asin(min(sin_u0 * kept**safe_M, 1.0))
            span = u0 - u_cut
            evenly, powered = 0, 0
            for k in range(samples):  # both runs fall from u0: take the larger head
                even, power = -1.0, -1.0
                if evenly < samples - half:
                    even = u_cut + span * _falling(evenly, samples - half)
                if powered < half:
                    power = u_cut + span * _falling(powered, half) ** safe_M
                if even >= power:
                    u[k] = even
                    evenly += 1
                else:
                    u[k] = power
                    powered += 1
            for k in range(samples):
                ratio = math.sin(u[k]) / sin_u0
                r = r0[row] * max(ratio, 0.0) ** (1.0 / safe_M)
                sigma = sigma0[row] + side * (u[k] - u0) / safe_M
                points[row, k, 0] = -r * math.cos(sigma)
                points[row, k, 1] = -r * math.sin(sigma)
        if not pursuit and abs(u0 - math.pi) < 1e-9:
            points[row, :, :] = np.nan
    return points


def predicted_path(x: float, y: float, law: LawParameters, samples: int) -> FloatArray:
    """The closed-form path (42) from (x, y) to the law's target, odometry frame (k, 2).

    Empty when the law does not reach the target from here (a singular start).
    """
    r0 = math.hypot(law.target.x - x, law.target.y - y)
    relative = candidate_paths(
        np.array([r0]),
        np.array([law.sigma]),
        np.array([law.N]),
        np.array([law.a]),
        math.inf,
        samples,
    )[0]
    if not np.isfinite(relative).all():
        return np.empty((0, 2))
    path: FloatArray = relative + np.array([law.target.x, law.target.y])
    return path
