"""Obstacle tracking from a scan: round objects followed by Kalman filters, static or moving.

One `ObstacleTracker.update(scan, pose, time)` per scan, in stages:

1. Objects (`scan_objects.scan_segments`, laser frame, then the odometry frame by `pose` and
   the scan's mount). The candidates are the segments of the scan that may be one round
   object, each with the centre and radius of a circle fit of its visible arc. Walls and
   non-round segments are never measurements. A fitted centre has noise `measurement_noise` per
   axis, an enclosing circle's (a short segment) `fallback_noise`. Partial views (open segments
   with a good fit) have `fallback_noise` too. They may only update a confirmed track whose
   radius they find within `partial_radius_tolerance`. They start no track, change no radius
   and do not count toward moving (stage 7).
2. Prediction to the scan's time (`kalman_predict`). State x = (p_x, p_y, v_x, v_y) in the
   odometry frame, constant velocity driven by white acceleration of spectral density q
   (`acceleration_noise`):

       x- = F x,   P- = F P F^T + Q,   F = [I  dt I],   Q = q [dt^3/3 I  dt^2/2 I]       (T1)
                                           [0     I ]         [dt^2/2 I  dt     I ]

3. Gating and association (`mahalanobis_squared`, `_gate`, `_assignment`). A candidate z with
   noise R = s^2 I against a track: innovation nu = z - H x-, H = [I 0], S = H P- H^T + R,
   squared Mahalanobis distance

       d^2 = nu^T S^-1 nu;                                                               (T2)

   pairs with d^2 > `gate` are impossible, and the assignment problem
   (scipy.optimize.linear_sum_assignment) picks the pairs of least total d^2.
4. Update (`kalman_update`; for this optimal gain the Joseph form
   (I - K H) P- (I - K H)^T + K R K^T equals P- - K S K^T = P- - K H P-):

       K = P- H^T S^-1,   x = x- + K nu,   P = P- - K H P-   (then symmetrized).         (T3)

5. Tracks without a measurement. The beam toward the track's predicted centre decides. If it
   returns nothing, or farther than the centre by `occlusion_margin`, the track is seen absent:
   a miss. If that beam is out of the fan or the disc beyond range_max, it cannot be seen: a
   miss too (an object that leaves the field of view ends). Otherwise something hides it, or it
   merged with a neighbour into a segment that is no candidate: it coasts on its prediction,
   no miss (occlusion-tolerant). A tentative track (fewer than `birth_hits` hits) ends at its
   first scan without a hit. A confirmed one ends after `death_misses` consecutive misses, or
   after `max_unseen_time` without a hit. It ends too once its position uncertainty
   sqrt(P_xx + P_yy) exceeds `max_position_sigma` (it could take a neighbour's measurements).
6. Births: a candidate in no track's gate starts a tentative track at rest, its velocity's
   standard deviation `initial_speed_sigma` per axis; it is reported once confirmed.
7. Static or moving (`_judge_motion`), judged at each hit by a full view. Speed s = |v|, its
   standard deviation s_sigma = sqrt(v^T P_vv v) / s. A streak starts when s - `moving_sigmas`
   s_sigma exceeds `moving_speed`, anchored at that scan's measurement z0 and time t0. The track
   becomes moving once the streak has lasted `moving_time` and the measurement z has moved away
   from z0 faster than `moving_speed`, beyond the noise of that displacement:

       |z - z0| > moving_speed (t - t0) + moving_sigmas sqrt(2) measurement_noise;       (T4)

   a moving track becomes static once s < `moving_speed` has held for `static_time`. Noise, and
   the view-dependent bias of a static object's fitted centre, stay below these bars; a jump of
   a centre (a neighbour's segment taken for this one) is not a lasting displacement.

Outputs (`TrackedObstacles`): the confirmed tracks, as arrays and as frozen `Track`s, and the
predicted positions of the moving ones at future times. And which beams of the scan belong to
moving tracks, which the navigator keeps out of its static obstacle memory. They are the beams
of the segments assigned to them, and the returns within their radius plus `mask_margin`.

Time. A scan at the time of the previous one (time stalls) changes no track. A scan earlier than
the previous one (time went back) or more than `max_unseen_time` after it (every track would
have ended) resets the tracker first. A scan with a non-finite pose or time, or an impossible
geometry (non-finite angles, zero increment, not 0 <= range_min < range_max), is refused and
changes nothing. Tracks whose numbers stop being finite end.

Compiled (`pronav_core.compiled`): the segmentation, the measurements, the prediction and the
gate, the hits and misses and the survival each run as one loop over their tracks and
measurements; the assignment is scipy's.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np
from scipy.optimize import linear_sum_assignment

from pronav_core.compiled import kernel, kernel_step, read_only, record
from pronav_core.navigation.scan_objects import (
    IntArray,
    ScanSegments,
    full_circle,
    segment_limits,
    segments_of,
)
from pronav_core.navigation.tunables import tunable
from pronav_core.types import BoolArray, FloatArray, Pose2D, Scan

TWO_PI = 2.0 * math.pi
_IMPOSSIBLE = 1e12  # assignment cost of a pair outside the gate


class TrackerConfigError(ValueError):
    """A TrackerConfig value outside its documented range."""


@dataclass(frozen=True)
class TrackerConfig:
    """Every tunable value of the obstacle tracker, each with its meaning and accepted range."""

    segment_gap: float = tunable(
        0.25, "returns farther apart than this (m) belong to different segments", 0.01, 5.0
    )
    min_points: int = tunable(3, "fewest returns of a segment that may be an object", 1, 1000)
    max_object_size: float = tunable(
        1.5, "largest bounding-box diagonal (m) of a segment that may be an object", 0.05, 20.0
    )
    min_radius: float = tunable(0.05, "smallest radius (m) an object is given", 0.0, 5.0)
    max_radius: float = tunable(
        0.8, "largest radius (m) of a circle fit; beyond, the segment is not round", 0.01, 10.0
    )
    fit_min_points: int = tunable(
        6, "fewest returns for a circle fit; fewer take the enclosing circle", 3, 1000
    )
    fit_tolerance: float = tunable(
        0.05, "largest RMS distance (m) of a segment's returns from its fitted circle", 0.0, 5.0
    )
    occlusion_margin: float = tunable(
        0.1, "a return nearer than an object by this (m) may hide it; farther, sees past", 0.0, 5.0
    )
    range_margin: float = tunable(
        0.2, "a segment ending within this (m) of range_max may go on unseen", 0.0, 5.0
    )
    measurement_noise: float = tunable(
        0.05, "standard deviation (m) of a fitted centre, per axis", 1e-4, 5.0
    )
    fallback_noise: float = tunable(
        0.1, "standard deviation (m) of an enclosing circle's centre, per axis", 1e-4, 5.0
    )
    acceleration_noise: float = tunable(
        0.25, "spectral density q (m^2/s^3) of an object's white acceleration", 0.0, 100.0
    )
    initial_speed_sigma: float = tunable(
        2.0, "standard deviation (m/s) of a new track's velocity, per axis", 0.01, 20.0
    )
    gate: float = tunable(
        16.0, "largest squared Mahalanobis distance of a candidate to a track", 0.1, 1000.0
    )
    birth_hits: int = tunable(3, "hits that confirm a track (reported from then on)", 1, 100)
    death_misses: int = tunable(
        5, "consecutive misses (seen absent or out of view) that end a track", 1, 1000
    )
    max_unseen_time: float = tunable(
        1.0, "time (s) without a hit that ends a track, hidden or not", 0.01, 60.0
    )
    partial_radius_tolerance: float = tunable(
        0.1, "a partial view must find a track's radius within this (m) to update it", 0.0, 5.0
    )
    max_position_sigma: float = tunable(
        0.3, "position uncertainty sqrt(var x + var y) (m) that ends a track", 0.01, 10.0
    )
    moving_speed: float = tunable(
        0.3, "speed (m/s) a track must exceed, with confidence, to be moving", 0.0, 20.0
    )
    moving_sigmas: float = tunable(
        2.0, "standard deviations by which the speed must clear moving_speed", 0.0, 10.0
    )
    moving_time: float = tunable(
        0.2, "time (s) the confident speed must last before a track is moving", 0.0, 10.0
    )
    static_time: float = tunable(
        0.5, "time (s) below moving_speed before a moving track is static again", 0.0, 60.0
    )
    radius_smoothing: float = tunable(
        0.2, "weight of a new measurement in a track's smoothed radius", 0.0, 1.0
    )
    mask_margin: float = tunable(
        0.1, "returns within a moving track's radius plus this (m) are its own", 0.0, 5.0
    )

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            low, high = item.metadata["minimum"], item.metadata["maximum"]
            if not (isinstance(value, int | float) and math.isfinite(value)):
                raise TrackerConfigError(f"{item.name} = {value!r} must be a finite number")
            if not low <= value <= high:
                raise TrackerConfigError(f"{item.name} = {value} must be in [{low}, {high}]")
        if self.min_radius > self.max_radius:
            raise TrackerConfigError(
                f"min_radius = {self.min_radius} must be <= max_radius = {self.max_radius}"
            )


# ----------------------------------------------------------------------------- Kalman filter
@kernel("(float64[:, :], float64[:, :, :], float64, float64)")
def kalman_predict(
    states: FloatArray, covariances: FloatArray, dt: float, acceleration_noise: float
) -> tuple[FloatArray, FloatArray]:
    """Predict states (n, 4) and covariances (n, 4, 4) over dt (T1): x = F x, P = F P F^T + Q
    (compiled; F = I + dt E adds dt times a velocity to its position)."""
    q = acceleration_noise
    noise_pp, noise_pv, noise_vv = q * dt**3 / 3.0, q * dt**2 / 2.0, q * dt
    predicted = states.copy()
    spread = np.empty_like(covariances)
    for track in range(states.shape[0]):
        predicted[track, 0] += dt * states[track, 2]
        predicted[track, 1] += dt * states[track, 3]
        P = covariances[track]
        for i in range(4):
            for j in range(4):
                # (F P F^T)_ij, F_ik = 1 (k = i), dt (k = i + 2, for a position i < 2)
                value = P[i, j]
                if i < 2:
                    value += dt * P[i + 2, j]
                if j < 2:
                    value += dt * P[i, j + 2]
                    if i < 2:
                        value += dt * dt * P[i + 2, j + 2]
                spread[track, i, j] = value
        for axis in range(2):
            spread[track, axis, axis] += noise_pp
            spread[track, axis, axis + 2] += noise_pv
            spread[track, axis + 2, axis] += noise_pv
            spread[track, axis + 2, axis + 2] += noise_vv
    return predicted, spread


@kernel("(float64[:, :], float64[:, :, :], float64[:, :], float64[:])")
def mahalanobis_squared(
    states: FloatArray, covariances: FloatArray, measurements: FloatArray, variances: FloatArray
) -> FloatArray:
    """d^2 of (T2) for n tracks x m measurements (n, m); inf where it is not a finite number
    (compiled).

    states (n, 4) and covariances (n, 4, 4) predicted to the measurements' time; measurements
    (m, 2) positions with noise variances (m,) per axis.
    """
    distances = np.empty((states.shape[0], measurements.shape[0]))
    for track in range(states.shape[0]):
        b = covariances[track, 0, 1]
        for column in range(measurements.shape[0]):
            nu_x = measurements[column, 0] - states[track, 0]
            nu_y = measurements[column, 1] - states[track, 1]
            a = covariances[track, 0, 0] + variances[column]
            c = covariances[track, 1, 1] + variances[column]
            d2 = (c * nu_x * nu_x - 2.0 * b * nu_x * nu_y + a * nu_y * nu_y) / (a * c - b * b)
            distances[track, column] = d2 if d2 >= 0.0 else np.inf  # NaN too
    return distances


@kernel("(float64[:, :], float64[:, :, :], float64[:, :], float64[:])")
def kalman_update(
    states: FloatArray, covariances: FloatArray, measurements: FloatArray, variances: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Update states (n, 4) and covariances (n, 4, 4) with positions (n, 2) of noise variances
    (n,) per axis (T3; compiled).

    With M = P- H^T (the first two columns of P-), K = M S^-1 and, for this optimal gain, the
    Joseph form equals P- - K M^T, computed as such and symmetrized against rounding.
    """
    updated = np.empty_like(states)
    spread = np.empty_like(covariances)
    gain = np.empty((4, 2))
    for track in range(states.shape[0]):
        P = covariances[track]
        a, b, c = P[0, 0] + variances[track], P[0, 1], P[1, 1] + variances[track]
        det = a * c - b * b
        inverse_a, inverse_b, inverse_c = c / det, -b / det, a / det
        for i in range(4):
            gain[i, 0] = inverse_a * P[i, 0] + inverse_b * P[i, 1]
            gain[i, 1] = inverse_b * P[i, 0] + inverse_c * P[i, 1]
        nu_x = measurements[track, 0] - states[track, 0]
        nu_y = measurements[track, 1] - states[track, 1]
        for i in range(4):
            updated[track, i] = states[track, i] + gain[i, 0] * nu_x + gain[i, 1] * nu_y
        for i in range(4):
            for j in range(i + 1):
                below = P[i, j] - gain[i, 0] * P[j, 0] - gain[i, 1] * P[j, 1]
                above = P[j, i] - gain[j, 0] * P[i, 0] - gain[j, 1] * P[i, 1]
                spread[track, i, j] = spread[track, j, i] = 0.5 * (below + above)
    return updated, spread


def worst_variance(blocks: FloatArray) -> FloatArray:
    """Largest eigenvalue of symmetric 2x2 matrices (..., 2, 2): the variance on the worst axis."""
    a, b, c = blocks[..., 0, 0], blocks[..., 0, 1], blocks[..., 1, 1]
    result: FloatArray = 0.5 * (a + c) + np.sqrt(np.maximum(0.25 * (a - c) ** 2 + b * b, 0.0))
    return result


@kernel("(float64[:, :], float64[:, :, :], float64, float64)")
def confidently_faster(
    velocities: FloatArray, covariances: FloatArray, speed: float, sigmas: float
) -> BoolArray:
    """Whether each track's speed s = |v| clears `speed` by `sigmas` of its standard deviation
    s_sigma = sqrt(v^T P_vv v) / s (T4), compiled.

    That is s - sigmas s_sigma > speed, tested without a division as s > speed and
    (s - speed)^2 s^2 > sigmas^2 v^T P_vv v.

    velocities (n, 2), covariances (n, 4, 4) of the full state.
    """
    result = np.zeros(velocities.shape[0], dtype=np.bool_)
    for track in range(velocities.shape[0]):
        v_x, v_y = velocities[track, 0], velocities[track, 1]
        squared = v_x * v_x + v_y * v_y
        P = covariances[track]
        along = v_x * (P[2, 2] * v_x + P[2, 3] * v_y) + v_y * (P[3, 2] * v_x + P[3, 3] * v_y)
        margin = math.sqrt(squared) - speed
        result[track] = margin > 0.0 and margin * margin * squared > sigmas * sigmas * along
    return result


def predict_positions(
    positions: FloatArray, velocities: FloatArray, stamp: float, times: FloatArray
) -> FloatArray:
    """Positions (n, k, 2) of n tracks at k absolute times (s), constant velocity from `stamp`."""
    ahead = np.asarray(times, dtype=np.float64) - stamp
    result: FloatArray = positions[:, None, :] + ahead[None, :, None] * velocities[:, None, :]
    return result


def position_sigmas(covariances: FloatArray, stamp: float, times: FloatArray) -> FloatArray:
    """Standard deviations (n, k) on the worst axis of the positions predicted at k absolute
    times: P_pp + t (P_pv + P_vp) + t^2 P_vv with t = time - stamp (no process noise)."""
    ahead = (np.asarray(times, dtype=np.float64) - stamp)[None, :, None, None]
    cov = covariances[:, None, :, :]
    spread = (
        cov[..., :2, :2]
        + ahead * (cov[..., :2, 2:] + cov[..., 2:, :2])
        + ahead * ahead * cov[..., 2:, 2:]
    )
    result: FloatArray = np.sqrt(np.maximum(worst_variance(spread), 0.0))
    return result


@kernel("(float64[:, :], float64[:, :], float64[:])")
def points_near(points: FloatArray, centres: FloatArray, reach: FloatArray) -> BoolArray:
    """Mask (k,) of the points (2, k) within `reach` (n,) of any of the centres (n, 2), by the
    squared distance (compiled: each point stops at the first centre it is near)."""
    count = points.shape[1]
    near = np.zeros(count, dtype=np.bool_)
    for k in range(count):
        for centre in range(centres.shape[0]):
            dx, dy = points[0, k] - centres[centre, 0], points[1, k] - centres[centre, 1]
            if dx * dx + dy * dy <= reach[centre] * reach[centre]:
                near[k] = True
                break
    return near


@kernel("(boolean[:], float64[:, :], intp[:], intp[:], boolean[:], float64[:, :], float64[:])")
def _mark_moving(
    mask: BoolArray,
    points: FloatArray,
    beam: IntArray,
    counts: IntArray,
    owned: BoolArray,
    centres: FloatArray,
    reach: FloatArray,
) -> None:
    """Mark in `mask` (per beam) the returns (2, k, in their segments' order: `counts` per
    segment) of the `owned` segments and those within `reach` of the centres (compiled)."""
    near = points_near(points, centres, reach)
    k = 0
    for segment in range(counts.size):
        for _ in range(counts[segment]):
            if owned[segment] or near[k]:
                mask[beam[k]] = True
            k += 1


# ----------------------------------------------------------------------------- outputs
@dataclass(frozen=True)
class Track:
    """One confirmed track at `stamp` (the scan's time, s), in the odometry frame.

    position (m), velocity (m/s); covariance (4, 4) of (p_x, p_y, v_x, v_y), read-only;
    radius (m), smoothed; moving: classified moving (module doc, stage 7); age (s) since its
    first hit; hits: scans in which it was measured.
    """

    id: int
    position: tuple[float, float]
    velocity: tuple[float, float]
    covariance: FloatArray
    radius: float
    moving: bool
    age: float
    hits: int
    stamp: float

    @property
    def speed(self) -> float:
        """|velocity| (m/s)."""
        return math.hypot(*self.velocity)


class TrackingStatus(enum.Enum):
    """What a scan did to the tracker."""

    UPDATED = "updated"  # predicted, associated, updated
    STALLED = "stalled"  # the time of the previous scan: tracks unchanged
    RESET = "reset"  # time went back or jumped past max_unseen_time: tracks dropped, then updated
    REFUSED = "refused"  # non-finite pose or time, impossible scan geometry: nothing changed


@dataclass(frozen=True)
class TrackedObstacles:
    """The confirmed tracks after one scan, as arrays over tracks, and the moving tracks' beams.

    ids (n,), positions (n, 2), velocities (n, 2), covariances (n, 4, 4), radii, moving, ages,
    hits (n,): at `time` (the last scan's, s), odometry frame. moving_beams: per beam of the
    scan, whether its return belongs to a moving track (all False for a refused scan).
    """

    time: float
    status: TrackingStatus
    ids: IntArray
    positions: FloatArray
    velocities: FloatArray
    covariances: FloatArray
    radii: FloatArray
    moving: BoolArray
    ages: FloatArray
    hits: IntArray
    moving_beams: BoolArray

    def tracks(self) -> tuple[Track, ...]:
        """The confirmed tracks as frozen Tracks, in the order of the arrays."""
        result = []
        for index in range(self.ids.size):
            covariance = self.covariances[index].copy()
            covariance.flags.writeable = False
            position, velocity = self.positions[index], self.velocities[index]
            result.append(
                Track(
                    int(self.ids[index]),
                    (float(position[0]), float(position[1])),
                    (float(velocity[0]), float(velocity[1])),
                    covariance,
                    float(self.radii[index]),
                    bool(self.moving[index]),
                    float(self.ages[index]),
                    int(self.hits[index]),
                    self.time,
                )
            )
        return tuple(result)

    def moving_positions(self, times: Sequence[float] | FloatArray) -> FloatArray:
        """Predicted positions (n_moving, k, 2) of the moving tracks at k absolute times (s)."""
        moving = self.moving
        return predict_positions(
            self.positions[moving], self.velocities[moving], self.time, np.asarray(times)
        )

    def moving_position_sigmas(self, times: Sequence[float] | FloatArray) -> FloatArray:
        """Standard deviations (n_moving, k) of those predicted positions (position_sigmas)."""
        return position_sigmas(self.covariances[self.moving], self.time, np.asarray(times))


_TRACK = np.dtype(
    [
        ("radius", np.float64),
        ("hits", np.int64),
        ("misses", np.int64),
        ("born", np.float64),
        ("last_hit", np.float64),
        ("moving", np.bool_),
        ("anchor_x", np.float64),
        ("anchor_y", np.float64),
        ("anchor_time", np.float64),
        ("slow_since", np.float64),
    ]
)
"""A track's record besides its filter: its smoothed radius (m), hits and consecutive misses,
the times of its birth and last hit, and whether it is moving (stage 7).

The anchor is the measurement z0 and time t0 of (T4) that start the current confident streak
(anchor_time NaN: no streak). slow_since: since when the speed is below moving_speed (NaN: it
is not).
"""

_MEASUREMENT = np.dtype(
    [
        ("segment", np.intp),
        ("x", np.float64),
        ("y", np.float64),
        ("variance", np.float64),
        ("radius", np.float64),
        ("partial", np.bool_),
    ]
)
"""A measurement of stage 1: its segment, its centre (odometry frame), the noise variance per
axis, its radius and whether it is a partial view."""

_SCAN_VIEW = np.dtype(
    [
        ("time", np.float64),
        ("angle_min", np.float64),
        ("angle_increment", np.float64),
        ("range_max", np.float64),
        ("full_circle", np.bool_),
        ("laser_x", np.float64),
        ("laser_y", np.float64),
        ("laser_yaw", np.float64),
    ]
)
"""How a scan sees: its time, its beams' geometry and the laser's pose in the odometry frame."""

_LIMITS = np.dtype(
    [
        ("fallback_variance", np.float64),
        ("precise_variance", np.float64),
        ("acceleration_noise", np.float64),
        ("gate", np.float64),
        ("partial_radius_tolerance", np.float64),
        ("birth_hits", np.int64),
        ("radius_smoothing", np.float64),
        ("moving_speed", np.float64),
        ("moving_sigmas", np.float64),
        ("moving_time", np.float64),
        ("static_time", np.float64),
        ("anchor_noise", np.float64),
        ("occlusion_margin", np.float64),
        ("death_misses", np.int64),
        ("max_unseen_time", np.float64),
        ("max_position_variance", np.float64),
    ]
)
"""The TrackerConfig values the stages read, as the kernels take them.

anchor_noise is the noise bar of (T4), moving_sigmas sqrt(2) measurement_noise; the variances
are the squares of the noises and of max_position_sigma.
"""


def _limits(config: TrackerConfig) -> np.ndarray:
    """The one record of _LIMITS that `config` sets."""
    return record(
        _LIMITS,
        fallback_variance=config.fallback_noise**2,
        precise_variance=config.measurement_noise**2,
        acceleration_noise=config.acceleration_noise,
        gate=config.gate,
        partial_radius_tolerance=config.partial_radius_tolerance,
        birth_hits=config.birth_hits,
        radius_smoothing=config.radius_smoothing,
        moving_speed=config.moving_speed,
        moving_sigmas=config.moving_sigmas,
        moving_time=config.moving_time,
        static_time=config.static_time,
        anchor_noise=config.moving_sigmas * math.sqrt(2.0) * config.measurement_noise,
        occlusion_margin=config.occlusion_margin,
        death_misses=config.death_misses,
        max_unseen_time=config.max_unseen_time,
        max_position_variance=config.max_position_sigma**2,
    )


_RECORDS = {"Tracks": _TRACK, "Measurements": _MEASUREMENT, "View": _SCAN_VIEW, "Limits": _LIMITS}


# ----------------------------------------------------------------------------- one scan's stages
@kernel("(float64[:, :], float64[:], boolean[:], boolean[:], boolean[:], View, Limits)", **_RECORDS)
def _measurements(
    centres: FloatArray,
    radii: FloatArray,
    fitted: BoolArray,
    candidate: BoolArray,
    partial: BoolArray,
    view: np.ndarray,
    limits: np.ndarray,
) -> np.ndarray:
    """Stage 1's measurements, one per candidate or partial view (compiled).

    The centres go to the odometry frame; a fitted full view has the precise variance, the
    others the fallback one.
    """
    laser, limit = view[0], limits[0]
    chosen = np.flatnonzero(candidate | partial)
    measured = np.empty(chosen.size, dtype=_MEASUREMENT)
    cos_yaw, sin_yaw = math.cos(laser.laser_yaw), math.sin(laser.laser_yaw)
    for j in range(chosen.size):
        segment = chosen[j]
        x, y = centres[segment, 0], centres[segment, 1]
        measured[j].segment = segment
        measured[j].x = laser.laser_x + (cos_yaw * x - sin_yaw * y)
        measured[j].y = laser.laser_y + (sin_yaw * x + cos_yaw * y)
        precise = fitted[segment] and not partial[segment]
        measured[j].variance = limit.precise_variance if precise else limit.fallback_variance
        measured[j].radius = radii[segment]
        measured[j].partial = partial[segment]
    return measured


@kernel_step("(Measurements,)", **_RECORDS)
def _positions(measured: np.ndarray) -> tuple[FloatArray, FloatArray]:
    """The measurements' centres (m, 2) and variances (m,), as the Kalman kernels take them."""
    positions = np.empty((measured.size, 2))
    variances = np.empty(measured.size)
    for j in range(measured.size):
        positions[j, 0], positions[j, 1] = measured[j].x, measured[j].y
        variances[j] = measured[j].variance
    return positions, variances


@kernel("(float64[:, :], float64[:, :, :], Tracks, Measurements, float64, Limits)", **_RECORDS)
def _gate(
    states: FloatArray,
    covariances: FloatArray,
    tracks: np.ndarray,
    measured: np.ndarray,
    dt: float,
    limits: np.ndarray,
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray, bool]:
    """Stages 2 and 3 up to the assignment (compiled).

    Returns the tracks predicted over dt (T1) and the assignment's cost per track and
    measurement. Then the measurements in no track's gate that are full views (they may start
    a track), and whether two gated pairs share a track or a measurement (`_assignment`). The
    cost is d^2 (T2) within the gate, _IMPOSSIBLE outside it. It is _IMPOSSIBLE too for a
    partial view that the track may not take: a tentative track, or one whose radius the view
    does not find within partial_radius_tolerance.
    """
    limit = limits[0]
    predicted, spread = kalman_predict(states, covariances, dt, limit.acceleration_noise)
    positions, variances = _positions(measured)
    cost = mahalanobis_squared(predicted, spread, positions, variances)
    free = np.empty(measured.size, dtype=np.bool_)
    for column in range(measured.size):
        free[column] = not measured[column].partial
    taken = np.zeros(cost.shape[1], dtype=np.bool_)  # in some track's gate
    shared = False  # two gated pairs share a track or a measurement
    for track in range(cost.shape[0]):
        tentative = tracks[track].hits < limit.birth_hits
        in_gate = False
        for column in range(cost.shape[1]):
            barred = measured[column].partial and (
                tentative
                or abs(measured[column].radius - tracks[track].radius)
                > limit.partial_radius_tolerance
            )
            if not barred and cost[track, column] <= limit.gate:
                shared = shared or in_gate or taken[column]
                in_gate = taken[column] = True
                free[column] = False
            else:
                cost[track, column] = _IMPOSSIBLE
    return predicted, spread, cost, free, shared


@kernel("(float64[:, :],)")
def _gated_pairs(cost: FloatArray) -> tuple[IntArray, IntArray]:
    """Track and measurement indices of every gated pair (cost < _IMPOSSIBLE), in the order of
    the tracks, then of the measurements (numpy's nonzero; compiled)."""
    count = 0
    for track in range(cost.shape[0]):
        for column in range(cost.shape[1]):
            count += cost[track, column] < _IMPOSSIBLE
    rows, columns = np.empty(count, dtype=np.intp), np.empty(count, dtype=np.intp)
    pair = 0
    for track in range(cost.shape[0]):
        for column in range(cost.shape[1]):
            if cost[track, column] < _IMPOSSIBLE:
                rows[pair], columns[pair] = track, column
                pair += 1
    return rows, columns


def _assignment(cost: FloatArray, shared: bool) -> tuple[IntArray, IntArray]:
    """Track and measurement indices of the gated assignment of least total d^2 (stage 3), in
    the order of the tracks. Where no two gated pairs share a track or a measurement (`shared`
    false: most scans), it is every gated pair, as any other would give one of them up for an
    _IMPOSSIBLE pair; otherwise scipy solves it."""
    if not shared:
        return _gated_pairs(cost)
    rows, columns = linear_sum_assignment(cost)
    kept = cost[rows, columns] < _IMPOSSIBLE
    return rows[kept].astype(np.intp), columns[kept].astype(np.intp)


@kernel_step("(Tracks, int64, float64, float64, float64, float64, boolean, Limits)", **_RECORDS)
def _judge_motion(
    tracks: np.ndarray,
    track: int,
    time: float,
    x: float,
    y: float,
    squared_speed: float,
    confident: bool,
    limits: np.ndarray,
) -> None:
    """Stage 7 for a track hit at `time` by a measurement at (x, y), its updated speed squared
    and whether it is confidently faster: the streak, (T4) and the way back to static
    (compiled)."""
    row, limit = tracks[track], limits[0]
    if confident and math.isnan(row.anchor_time):  # a streak starts here
        row.anchor_x, row.anchor_y = x, y
        row.anchor_time = time
    elif not confident:
        row.anchor_time = np.nan
    elapsed = time - row.anchor_time
    moved_x = x - row.anchor_x
    moved_y = y - row.anchor_y
    reach = limit.moving_speed * elapsed + limit.anchor_noise
    if elapsed >= limit.moving_time and moved_x * moved_x + moved_y * moved_y > reach * reach:
        row.moving = True
    slow_since = time if math.isnan(row.slow_since) else min(row.slow_since, time)
    if squared_speed >= limit.moving_speed**2:
        slow_since = np.nan
    row.slow_since = slow_since
    if time - slow_since >= limit.static_time:
        row.moving = False


@kernel_step(
    "(float64[:, :], float64[:, :, :], Tracks, int64[:], Measurements, float64, Limits)", **_RECORDS
)
def _hits(
    states: FloatArray,
    covariances: FloatArray,
    tracks: np.ndarray,
    rows: IntArray,
    hits: np.ndarray,
    time: float,
    limits: np.ndarray,
) -> None:
    """Stages 4 and 7 in place for the tracks `rows` hit by the measurements `hits` (compiled).

    The Kalman update (T3) and the counts; for full views the radius and static or moving
    (T4), while a partial view ends a confident streak.
    """
    limit = limits[0]
    measurements, variances = _positions(hits)
    updated, spread = kalman_update(states[rows], covariances[rows], measurements, variances)
    confident = confidently_faster(updated[:, 2:], spread, limit.moving_speed, limit.moving_sigmas)
    judged = False  # a batch of tracks neither moving, nor on a streak, nor confident stays
    for j in range(rows.size):
        row, full = tracks[rows[j]], not hits[j].partial
        states[rows[j]], covariances[rows[j]] = updated[j], spread[j]
        row.hits += 1
        row.misses = 0
        row.last_hit = time
        row.radius += (limit.radius_smoothing * full) * (hits[j].radius - row.radius)
        confident[j] = full and confident[j]
        judged = judged or confident[j] or row.moving or row.anchor_time == row.anchor_time
    for j in range(rows.size if judged else 0):
        squared_speed = updated[j, 2] * updated[j, 2] + updated[j, 3] * updated[j, 3]
        _judge_motion(
            tracks, rows[j], time, hits[j].x, hits[j].y, squared_speed, confident[j], limits
        )


@kernel_step(f"(float64[:, :], Tracks, int64[:], {read_only('float64')}, View, Limits)", **_RECORDS)
def _misses(
    states: FloatArray,
    tracks: np.ndarray,
    rows: IntArray,
    ranges: FloatArray,
    view: np.ndarray,
    limits: np.ndarray,
) -> None:
    """Stage 5 in place: a miss for each track not in `rows` that is seen absent or out of view
    (compiled).

    The beam toward the track's centre decides. It is out of the fan, or the disc is beyond
    range_max (out of view). It returns farther than the centre by occlusion_margin, or
    nothing (absent). Otherwise (nearer, or NaN) the track is hidden and coasts.
    """
    laser, limit = view[0], limits[0]
    matched = np.zeros(states.shape[0], dtype=np.bool_)
    matched[rows] = True
    beams = ranges.size
    increment = abs(laser.angle_increment)
    direction = math.copysign(1.0, laser.angle_increment)
    for track in range(states.shape[0]):
        if matched[track]:
            continue
        if beams == 0:  # a scan of no beam sees nothing
            tracks[track].misses += 1
            continue
        dx, dy = states[track, 0] - laser.laser_x, states[track, 1] - laser.laser_y
        distance = math.sqrt(dx * dx + dy * dy)
        bearing = (math.atan2(dy, dx) - (laser.laser_yaw + laser.angle_min)) * direction
        beam = np.rint((bearing % TWO_PI) / increment)
        if laser.full_circle:
            beam %= beams
        in_fan = beam <= beams - 1  # NaN compares False
        seen = ranges[int(beam)] if in_fan else ranges[0]
        absent = seen > distance + limit.occlusion_margin
        beyond = distance - tracks[track].radius > laser.range_max
        if not in_fan or beyond or absent:
            tracks[track].misses += 1


@kernel(
    f"(float64[:, :], float64[:, :, :], Tracks, int64[:], Measurements, {read_only('float64')},"
    " View, Limits)",
    **_RECORDS,
)
def _hit_and_miss(
    states: FloatArray,
    covariances: FloatArray,
    tracks: np.ndarray,
    rows: IntArray,
    hits: np.ndarray,
    ranges: FloatArray,
    view: np.ndarray,
    limits: np.ndarray,
) -> None:
    """Stages 4, 5 and 7 in place: `_hits` for the tracks `rows`, then `_misses` (compiled)."""
    _hits(states, covariances, tracks, rows, hits, view[0].time, limits)
    _misses(states, tracks, rows, ranges, view, limits)


@kernel("(float64[:, :], float64[:, :, :], Tracks, float64, Limits)", **_RECORDS)
def _alive(
    states: FloatArray,
    covariances: FloatArray,
    tracks: np.ndarray,
    time: float,
    limits: np.ndarray,
) -> BoolArray:
    """Which tracks live on (stage 5, compiled).

    A tentative one only from hit to hit; a confirmed one while missed fewer than death_misses
    times in a row, seen within max_unseen_time and known within max_position_variance; none
    whose numbers are not finite.
    """
    limit = limits[0]
    count = states.shape[0]
    alive = np.empty(count, dtype=np.bool_)
    for track in range(count):
        row = tracks[track]
        alive[track] = (
            row.misses < limit.death_misses
            and time - row.last_hit <= limit.max_unseen_time
            and (row.hits >= limit.birth_hits or row.last_hit == time)
            and covariances[track, 0, 0] + covariances[track, 1, 1] <= limit.max_position_variance
            and np.isfinite(states[track].sum() + covariances[track].sum())
        )
    return alive


@kernel("(boolean[:], Measurements, int64[:], boolean[:], Tracks, Limits)", **_RECORDS)
def _own_moving(
    owned: BoolArray,
    hits: np.ndarray,
    rows: IntArray,
    alive: BoolArray,
    tracks: np.ndarray,
    limits: np.ndarray,
) -> None:
    """Mark in `owned` the segments of the measurements `hits` that the tracks `rows` took,
    where such a track lives on, moving and confirmed (compiled)."""
    for j in range(rows.size):
        track = rows[j]
        if alive[track] and tracks[track].moving and tracks[track].hits >= limits[0].birth_hits:
            owned[hits[j].segment] = True


# ----------------------------------------------------------------------------- the tracker


@dataclass
class _Tracks:
    """Every track, tentative ones included: ids (n,), the filters' states (n, 4) and
    covariances (n, 4, 4), and a _TRACK record each (n,)."""

    ids: IntArray = field(default_factory=lambda: np.empty(0, dtype=np.intp))
    states: FloatArray = field(default_factory=lambda: np.empty((0, 4)))
    covariances: FloatArray = field(default_factory=lambda: np.empty((0, 4, 4)))
    records: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=_TRACK))

    def keep(self, mask: BoolArray) -> _Tracks:
        """The tracks where mask holds."""
        return _Tracks(
            self.ids[mask], self.states[mask], self.covariances[mask], self.records[mask]
        )

    def extend(self, other: _Tracks) -> _Tracks:
        """These tracks, then the other's."""
        return _Tracks(
            np.concatenate((self.ids, other.ids)),
            np.concatenate((self.states, other.states)),
            np.concatenate((self.covariances, other.covariances)),
            np.concatenate((self.records, other.records)),
        )


def laser_pose(pose: Pose2D, mount: Pose2D) -> Pose2D:
    """The laser's pose in the odometry frame, for the robot at `pose` and the laser at `mount`
    in the robot frame."""
    cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
    return Pose2D(
        pose.x + cos_yaw * mount.x - sin_yaw * mount.y,
        pose.y + sin_yaw * mount.x + cos_yaw * mount.y,
        pose.yaw + mount.yaw,
    )


def _to_frame(odometry: FloatArray, frame: Pose2D) -> FloatArray:
    """Odometry-frame points (k, 2) in the frame at `frame`."""
    cos_yaw, sin_yaw = math.cos(frame.yaw), math.sin(frame.yaw)
    rotation = np.array([[cos_yaw, -sin_yaw], [sin_yaw, cos_yaw]])
    result: FloatArray = (odometry - np.array([frame.x, frame.y])) @ rotation
    return result


def _acceptable(scan: Scan, pose: Pose2D, time: float) -> bool:
    """Whether the tracker can use this input at all (module doc, Time)."""
    mount = scan.mount
    numbers = (
        time, pose.x, pose.y, pose.yaw, scan.angle_min, scan.angle_increment, scan.range_min,
        scan.range_max, mount.x, mount.y, mount.yaw,
    )  # fmt: skip
    return (
        all(map(math.isfinite, numbers))
        and scan.angle_increment != 0.0
        and 0.0 <= scan.range_min < scan.range_max
        and scan.ranges.ndim == 1
    )


class ObstacleTracker:
    """Tracks the round objects of successive scans (module doc): one update per scan."""

    def __init__(self, config: TrackerConfig | None = None) -> None:
        self.config = config if config is not None else TrackerConfig()
        self._limits = _limits(self.config)
        self._segment_limits = segment_limits(self.config)
        self._tracks = _Tracks()
        self._time: float | None = None
        self._next_id = 1

    def reset(self) -> None:
        """Forget every track and the last scan's time (ids keep counting up)."""
        self._tracks = _Tracks()
        self._time = None

    def update(self, scan: Scan, pose: Pose2D, time: float) -> TrackedObstacles:
        """Track the objects of a scan taken at `pose` (odometry frame) at `time` (s)."""
        if not _acceptable(scan, pose, time):
            return self._report(TrackingStatus.REFUSED, np.zeros(scan.ranges.size, dtype=bool))
        segments = segments_of(scan, self._segment_limits)
        laser = laser_pose(pose, scan.mount)
        owned = np.zeros(segments.counts.size, dtype=bool)
        with np.errstate(all="ignore"):  # tracks whose numbers are not finite are dropped
            if time == self._time:
                status = TrackingStatus.STALLED
            else:
                status = TrackingStatus.UPDATED
                if self._time is not None and not (
                    0.0 < time - self._time <= self.config.max_unseen_time
                ):
                    self.reset()
                    status = TrackingStatus.RESET
                dt = 0.0 if self._time is None else time - self._time
                self._time = time
                self._track(segments, laser, dt, time, scan, owned)
            return self._report(status, self._moving_beams(scan, segments, laser, owned))

    # stages ------------------------------------------------------------------------------
    def _track(
        self,
        segments: ScanSegments,
        laser: Pose2D,
        dt: float,
        time: float,
        scan: Scan,
        owned: BoolArray,
    ) -> None:
        """Stages 2-7 for one scan; marks in `owned` the segments assigned to moving tracks."""
        limits = self._limits
        view = record(
            _SCAN_VIEW,
            time=time,
            angle_min=scan.angle_min,
            angle_increment=scan.angle_increment,
            range_max=scan.range_max,
            full_circle=full_circle(scan),
            laser_x=laser.x,
            laser_y=laser.y,
            laser_yaw=laser.yaw,
        )
        measured = _measurements(
            segments.centres, segments.radii, segments.fitted, segments.candidate,
            segments.partial, view, limits,
        )  # fmt: skip
        tracks = self._tracks
        if tracks.ids.size == 0:
            self._bear(measured[~measured["partial"]], time)
            return
        tracks.states, tracks.covariances, cost, free, shared = _gate(
            tracks.states, tracks.covariances, tracks.records, measured, dt, limits
        )
        rows, columns = _assignment(cost, shared)
        hits = measured[columns]
        ranges = np.require(scan.ranges, np.float64)
        _hit_and_miss(
            tracks.states, tracks.covariances, tracks.records, rows, hits, ranges, view, limits
        )
        if free.any():
            self._bear(measured[free], time)
        tracks = self._tracks
        alive = _alive(tracks.states, tracks.covariances, tracks.records, time, limits)
        _own_moving(owned, hits, rows, alive, tracks.records, limits)
        if not alive.all():
            self._tracks = tracks.keep(alive)

    def _bear(self, measured: np.ndarray, time: float) -> None:
        """A tentative track at rest at each measurement (stage 6)."""
        count = measured.size
        if count == 0:
            return
        states = np.zeros((count, 4))
        states[:, 0], states[:, 1] = measured["x"], measured["y"]
        covariances = np.zeros((count, 4, 4))
        covariances[:, 0, 0] = covariances[:, 1, 1] = measured["variance"]
        covariances[:, 2, 2] = covariances[:, 3, 3] = self.config.initial_speed_sigma**2
        records = np.zeros(count, dtype=_TRACK)
        records["radius"] = measured["radius"]
        records["hits"] = 1
        records["born"] = records["last_hit"] = time
        records["anchor_time"] = records["slow_since"] = np.nan
        ids = np.arange(self._next_id, self._next_id + count, dtype=np.intp)
        self._next_id += count
        born = _Tracks(ids, states, covariances, records)
        self._tracks = self._tracks.extend(born) if self._tracks.ids.size else born

    def _moving_beams(
        self, scan: Scan, segments: ScanSegments, laser: Pose2D, owned: BoolArray
    ) -> BoolArray:
        """Per beam, whether its return belongs to a moving track: its segment is `owned`
        (assigned to a moving track), or it lies within a moving track's radius plus
        mask_margin."""
        mask = np.zeros(scan.ranges.size, dtype=bool)
        tracks = self._tracks
        records = tracks.records
        moving = records["moving"] & (records["hits"] >= self.config.birth_hits)
        if not moving.any() or segments.beam.size == 0:
            return mask
        centres = _to_frame(tracks.states[moving, :2], laser)
        reach = records["radius"][moving] + self.config.mask_margin
        _mark_moving(mask, segments.points, segments.beam, segments.counts, owned, centres, reach)
        return mask

    def _report(self, status: TrackingStatus, moving_beams: BoolArray) -> TrackedObstacles:
        """The confirmed tracks, as TrackedObstacles at the last scan's time."""
        tracks = self._tracks
        stamp = self._time if self._time is not None else 0.0
        confirmed = _confirmed(
            tracks.ids, tracks.states, tracks.covariances, tracks.records,
            self.config.birth_hits, stamp,
        )  # fmt: skip
        return TrackedObstacles(stamp, status, *confirmed, moving_beams)


@kernel("(intp[:], float64[:, :], float64[:, :, :], Tracks, int64, float64)", **_RECORDS)
def _confirmed(
    ids: IntArray,
    states: FloatArray,
    covariances: FloatArray,
    tracks: np.ndarray,
    birth_hits: int,
    stamp: float,
) -> tuple[
    IntArray, FloatArray, FloatArray, FloatArray, FloatArray, BoolArray, FloatArray, IntArray
]:
    """The confirmed tracks' ids, positions, velocities, covariances, radii, moving flags, ages
    at `stamp` and hits, in the order of the tracks (compiled; fresh arrays)."""
    count = 0
    for track in range(tracks.size):
        count += tracks[track].hits >= birth_hits
    shown = np.empty(count, dtype=np.intp)
    k = 0
    for track in range(tracks.size):
        if tracks[track].hits >= birth_hits:
            shown[k] = track
            k += 1
    positions, velocities = np.empty((count, 2)), np.empty((count, 2))
    radii, ages = np.empty(count), np.empty(count)
    moving = np.empty(count, dtype=np.bool_)
    hits = np.empty(count, dtype=np.intp)
    for k in range(count):
        track = shown[k]
        positions[k, 0], positions[k, 1] = states[track, 0], states[track, 1]
        velocities[k, 0], velocities[k, 1] = states[track, 2], states[track, 3]
        radii[k] = tracks[track].radius
        moving[k] = tracks[track].moving
        ages[k] = stamp - tracks[track].born
        hits[k] = tracks[track].hits
    return ids[shown], positions, velocities, covariances[shown], radii, moving, ages, hits
