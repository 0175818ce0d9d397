"""Moving obstacles for the navigator: predicted discs, the relative-velocity cone, timed paths.

The paper's cone of collision (45)-(49) takes an obstacle at rest. The robot at p_A with heading
theta is on a collision course with the circle F_i (centre p_i, radius d_i, grown by the robot's
own radius) when theta lies in [sigma_i - beta_i, sigma_i + beta_i]. There beta_i =
asin(d_i / r_i) and r_i = |p_i - p_A| (46)(47). For an obstacle that moves at v_i the same cone
holds in the obstacle's frame, for the velocity of the robot relative to it (a velocity
obstacle, Fiorini and Shiller 1998):

    u = v_A - v_i,    v_A = v (cos theta, sin theta)                                       (V1)
    collision course  <=>  angle(u) in [sigma_i - beta_i, sigma_i + beta_i]  and  r_i > d_i

and the contact, if nothing changes, comes after

    t* = (p.u - sqrt((p.u)^2 - |u|^2 (|p|^2 - d_i^2))) / |u|^2,    p = p_i - p_A          (V2)

With v_i = 0, (V1) is (47). A constant LOS angle sigma_i with a closing range is the same
statement in the robot's frame (the sailors' rule; PN's sigma' = 0).

Predicted discs. A moving obstacle is a track of `pronav_core.navigation.tracking` (constant
velocity Kalman filter): at a time t after its last scan it is at p_i + v_i t, with a position
uncertainty no larger than

    s_i(t) = s_p + s_v t                                                                  (V3)

(s_p, s_v the standard deviations of position and velocity on their worst axis; the bound
follows from Cauchy-Schwarz on the predicted covariance P_pp + t (P_pv + P_vp) + t^2 P_vv).

Timed paths (family mode, the safety layer). A path sampled at points x_k reached at times t_k
keeps from obstacle i the clearance

    c_ik = |x_k - p_i - v_i t_k| - d_i - kappa s_i(t_k)                                   (V4)

where d_i is the obstacle's own radius: the robot's is compared by the caller.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from pronav_core.compiled import kernel, read_only
from pronav_core.navigation.tracking import TrackedObstacles, confidently_faster, worst_variance
from pronav_core.types import BoolArray, FloatArray, Pose2D

MOVING_DISC = np.dtype(
    [
        ("x", np.float64),
        ("y", np.float64),
        ("vx", np.float64),
        ("vy", np.float64),
        ("radius", np.float64),
        ("position_sigma", np.float64),
        ("velocity_sigma", np.float64),
    ]
)
"""A moving obstacle as the kernels take it: centre, velocity, radius, and the standard
deviations s_p and s_v of (V3)."""


@dataclass(frozen=True)
class MovingObstacles:
    """Moving obstacles at `time` (s): centres (m, 2) and velocities (m, 2) in one frame (the
    odometry frame, or a robot frame after `seen_from`), radii (m,), and the standard deviations
    of position and velocity (m,) of (V3).

    unseen: per obstacle, how long (s) before `time` it was last seen (None: all at `time`);
    its centre is then predicted to `time`, its uncertainty is not (the safety layer grows it).
    starts: per obstacle, whether it was seen moving: it may stop, turn back or start at once
    (None: none; the safety layer's).
    """

    time: float
    centres: FloatArray
    velocities: FloatArray
    radii: FloatArray
    position_sigmas: FloatArray
    velocity_sigmas: FloatArray
    unseen: FloatArray | None = None
    starts: BoolArray | None = None

    @functools.cached_property
    def discs(self) -> np.ndarray:
        """The obstacles as MOVING_DISC records, as the kernels take them."""
        discs = np.empty(self.radii.size, dtype=MOVING_DISC)
        discs["x"], discs["y"] = self.centres[:, 0], self.centres[:, 1]
        discs["vx"], discs["vy"] = self.velocities[:, 0], self.velocities[:, 1]
        discs["radius"] = self.radii
        discs["position_sigma"] = self.position_sigmas
        discs["velocity_sigma"] = self.velocity_sigmas
        return discs

    @classmethod
    def none(cls, time: float = 0.0) -> MovingObstacles:
        empty = np.empty(0)
        return cls(time, np.empty((0, 2)), np.empty((0, 2)), empty, empty, empty)

    @classmethod
    def of_tracks(
        cls, tracked: TrackedObstacles, fast_speed: float, sigmas: float
    ) -> MovingObstacles:
        """The tracks classified moving, and those whose speed exceeds `fast_speed` by `sigmas`
        of its uncertainty, with their uncertainty on its worst axis (V3).

        An obstacle that just appeared and comes fast is so avoided where it will be before the
        tracker is sure it moves.
        """
        fast = confidently_faster(tracked.velocities, tracked.covariances, fast_speed, sigmas)
        moving = tracked.moving | fast
        if not moving.any():  # the common case among still things: nothing to select
            return cls.none(tracked.time)
        covariances = tracked.covariances[moving]
        return cls(
            tracked.time,
            tracked.positions[moving],
            tracked.velocities[moving],
            tracked.radii[moving],
            np.sqrt(np.maximum(worst_variance(covariances[:, :2, :2]), 0.0)),
            np.sqrt(np.maximum(worst_variance(covariances[:, 2:, 2:]), 0.0)),
        )

    def __len__(self) -> int:
        return int(self.radii.size)

    def seen_from(self, pose: Pose2D) -> MovingObstacles:
        """The same obstacles in the robot frame at `pose` (x forward, y left)."""
        if len(self) == 0:
            return self
        cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
        rotation = np.array([[cos_yaw, sin_yaw], [-sin_yaw, cos_yaw]])
        offsets = self.centres - np.array([pose.x, pose.y])
        return MovingObstacles(
            self.time,
            offsets @ rotation.T,
            self.velocities @ rotation.T,
            self.radii,
            self.position_sigmas,
            self.velocity_sigmas,
            self.unseen,
            self.starts,
        )


def contact_time(relative: FloatArray, closing: FloatArray, reach: FloatArray) -> FloatArray:
    """(V2): the first time t >= 0 at which |relative - closing t| = reach, inf if never.

    relative: obstacle centre minus robot (..., 2); closing: robot velocity minus obstacle
    velocity (..., 2); reach: the sum of the radii (...). 0 where they already overlap.
    """
    pu = np.einsum("...i,...i->...", relative, closing)
    uu = np.einsum("...i,...i->...", closing, closing)
    gap = np.einsum("...i,...i->...", relative, relative) - reach * reach
    discriminant = pu * pu - uu * gap
    with np.errstate(divide="ignore", invalid="ignore"):
        first = (pu - np.sqrt(np.maximum(discriminant, 0.0))) / uu
    hits = (discriminant >= 0.0) & (pu > 0.0) & (uu > 0.0)
    result: FloatArray = np.where(gap <= 0.0, 0.0, np.where(hits, np.maximum(first, 0.0), np.inf))
    return result


def on_relative_collision_course(
    robot: FloatArray,
    headings: FloatArray,
    speed: float,
    obstacles: MovingObstacles,
    inflation: float,
) -> FloatArray:
    """(V1)-(V2) for each heading (h,) against each obstacle: the time of contact (h, m) of the
    robot at `robot` (2,) moving at `speed` along the heading, inf when the relative velocity
    lies outside the cone. The obstacles' radii are grown by `inflation` (the robot's radius)."""
    relative = obstacles.centres - robot
    own = speed * np.stack((np.cos(headings), np.sin(headings)), axis=-1)
    closing = own[:, None, :] - obstacles.velocities[None, :, :]
    return contact_time(
        np.broadcast_to(relative, closing.shape), closing, obstacles.radii + inflation
    )


@kernel("(float64, float64, float64, float64)")
def arrival_time(length: float, v0: float, cruise: float, accel: float) -> float:
    """Time (s) at which the robot reaches arc length `length` along a path, from speed v0
    accelerating at `accel` to `cruise` and holding it (a start above the cruise speed is taken
    at the cruise speed; compiled)."""
    cruise = max(cruise, 1e-3)
    start = min(max(v0, 0.0), cruise)
    ramp = (cruise * cruise - start * start) / (2.0 * accel)  # metres to reach cruise
    during = (math.sqrt(start * start + 2.0 * accel * min(length, ramp)) - start) / accel
    return during + max(length - ramp, 0.0) / cruise


@kernel("(float64, float64, float64)")
def turning_time(angle: float, rate: float, accel: float) -> float:
    """Time (s) to turn in place by `angle` (rad, >= 0) from rest to rest, at most `rate`
    (rad/s), speeding up and slowing down at `accel` (rad/s^2; compiled)."""
    peak = rate * rate / accel  # the angle turned while reaching the rate and leaving it
    return angle / rate + rate / accel if angle >= peak else 2.0 * math.sqrt(angle / accel)


@kernel(
    f"(float64[:, :], {read_only('boolean')}, float64[:], float64, float64[:], float64, float64,"
    " float64)"
)
def path_arrivals(
    steps: FloatArray,
    realign: BoolArray,
    turns: FloatArray,
    v0: float,
    cruise: FloatArray,
    accel: float,
    rate: float,
    angular_accel: float,
) -> tuple[FloatArray, FloatArray]:
    """When (s from now) each point of n paths (their steps, (n, k - 1)) is reached at each
    cruise speed (c,): (c, n, k); and the time spent turning first (n,). A path that realigns
    first turns in place by its `turns` (rad, at `rate` and `angular_accel`) then leaves from
    rest; the others leave at v0 (compiled)."""
    paths, samples = steps.shape[0], steps.shape[1] + 1
    ahead = np.empty((cruise.size, paths, samples))
    turned = np.zeros(paths)
    for n in range(paths):
        if realign[n]:
            turned[n] = turning_time(turns[n], rate, angular_accel)
        start = 0.0 if realign[n] else v0
        for c in range(cruise.size):
            length = 0.0  # the arc length so far: the steps' running sum, as numpy's cumsum
            for k in range(samples):
                if k > 0:
                    length += steps[n, k - 1]
                ahead[c, n, k] = turned[n] + arrival_time(length, start, cruise[c], accel)
    return ahead, turned


def timed_clearance(
    points: FloatArray, times: FloatArray, obstacles: MovingObstacles, kappa: float
) -> FloatArray:
    """(V4): the distance (..., k) from each path point (..., k, 2) to the nearest moving
    obstacle's disc where it is predicted at that point's time (..., k), its uncertainty
    grown by kappa sigmas; inf without obstacles. Points and obstacles in one frame."""
    times = np.asarray(times, dtype=np.float64)
    shape = points.shape[:-1]
    if times.shape != shape:
        shape = np.broadcast_shapes(shape, times.shape)
    if len(obstacles) == 0:
        return np.full(shape, np.inf)
    if times.shape == points.shape[:-1]:  # the kernel's types: writable, float64, contiguous
        flat_points = np.require(points, np.float64, ["C", "W"])
    else:
        flat_points, times = np.empty((*shape, 2)), np.broadcast_to(times, shape)
        flat_points[...] = points  # broadcast
    clearance = disc_clearances(
        flat_points.reshape(-1, 2),
        times.reshape(-1) - obstacles.time,
        np.inf,
        obstacles.discs,
        float(kappa),
    )
    return clearance.reshape(shape)


@kernel("(float64[:, :], float64[:], float64, Discs, float64)", Discs=MOVING_DISC)
def disc_clearances(
    points: FloatArray, ahead: FloatArray, bound: float, discs: np.ndarray, kappa: float
) -> FloatArray:
    """(V4) at points (q, 2), each `ahead` (q,) seconds after the obstacles `discs` were seen:
    the clearance to the nearest disc (compiled: one pass, no (m, q) array).

    Each obstacle is predicted at constant velocity, its uncertainty bounded by (V3). The
    clearance is `bound` where none comes nearer (a caller that needs no more skips the rest),
    and NaN where a point is NaN, as numpy's minimum keeps it.
    """
    clearance = np.empty(points.shape[0])
    first = 0  # the previous point's nearest obstacle, tried first: most others are then skipped
    for q in range(points.shape[0]):
        x, y, after = points[q, 0], points[q, 1], ahead[q]
        nearest, start = bound, first
        for k in range(discs.size):
            m = start if k == 0 else k - 1 if k <= start else k
            disc = discs[m]
            dx = x - (disc.x + after * disc.vx)
            dy = y - (disc.y + after * disc.vy)
            grown = kappa * (disc.position_sigma + max(after, 0.0) * disc.velocity_sigma)
            # the distance is at least either offset: past the nearest, no need of it (a NaN
            # offset compares false and is worked out)
            if abs(dx) - disc.radius - grown > nearest or abs(dy) - disc.radius - grown > nearest:
                continue
            value = math.hypot(dx, dy) - disc.radius - grown
            if value < nearest or math.isnan(value):
                nearest, first = value, m
                if math.isnan(value):
                    break
        clearance[q] = nearest
    return clearance


__all__ = [
    "MOVING_DISC",
    "MovingObstacles",
    "arrival_time",
    "contact_time",
    "disc_clearances",
    "on_relative_collision_course",
    "path_arrivals",
    "timed_clearance",
    "turning_time",
]
