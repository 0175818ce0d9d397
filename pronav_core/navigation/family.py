"""Family-mode avoidance: choose among predicted closed-form paths (42), switch by (54).

Our step beyond the paper's Section 6.3. The law gives, for every (N, a) and every target, the
path it will drive in closed form (42). Each step the navigator predicts a bounded family of
such paths in the robot frame and follows the cheapest collision-free one:

- Targets: the goal; the point the navigation function (`navigation_function`) leads to
  within the horizon; per angular sector, the end of the free ray (before the
  inflated circles of Section 6.1) that leaves the least cost-to-go; the previous target.
- Per target, one path per N in n_values leaving at the current law heading. Its a comes
  from the continuity switch (54), so the heading does not jump. And one straight path after
  turning in place to face the target ((35)(ii); the navigator regulates the heading first).
- A path is rejected when the robot's disc would touch a scanned obstacle on it deeper than it
  does now (the enclosing circles of the clusters, robot_radius + contact_margin). The safety
  margin is a cost, not a wall, so that narrow passages stay passable.
- Cost in metres, the sum of named terms (`_path_costs`). They are the path's length, the
  cost-to-go from its end and the time spent turning (as distance at cruise speed). Then the
  shares of the path within the safety margin and within the comfortable clearance, stopping
  to turn, and changing target (hysteresis). A small preference for the goal itself is taken
  off, so that free space is TRACKING, not AVOIDING.

- Moving obstacles ((V3)(V4) of `pronav_core.navigation.moving`): every path is timed at each
  share of the cruise speed (speed_shares), from the current speed at max_linear_accel. A
  path that turns in place first leaves after the turn. It is rejected where the disc meets a
  moving obstacle where it will be then (within prediction_horizon). Margins to them cost as
  the static ones do, and a slower share costs its lost time. Waiting where the robot stands
  is an option too while no moving obstacle will reach it. When nothing stays clear of them
  all, the free path that keeps farthest from them is taken (escaping).
- Reciprocity. Two robots that each avoid the other's predicted path can dodge the same way
  forever. A rule both follow breaks the tie: keep right. A path that meets an oncoming moving
  obstacle with the obstacle on the robot's right costs keep_right_cost. Oncoming means
  closing on the robot, its closest approach within encounter_distance. So each of two
  oncoming robots passes the other on its left, and their turns do not mirror each other (a
  convention, as the sea's rule of the road; a moving person is given the same courtesy).

The winner becomes the law: (54) switches the deviation so that N1 sigma_G1 + a1 equals the
heading (or (35)(i) restarts it at the actual heading when the two have drifted apart). The
clearance along the first speed_horizon seconds of the chosen path, and the share it was timed
at, scale the speed.
Everything runs over all directions, circles, moving obstacles and candidates at once, in numpy or
in compiled loops (`pronav_core.compiled`); the navigation function is refreshed every nf_period
seconds.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from pronav_core.angles import TWO_PI
from pronav_core.compiled import kernel, kernel_step, read_only, record
from pronav_core.navigation.avoidance import (
    AvoidanceContext,
    AvoidanceSettings,
    Guidance,
    back_to_goal,
)
from pronav_core.navigation.guidance import LawParameters, _candidate_paths, wrap
from pronav_core.navigation.moving import (
    MOVING_DISC,
    MovingObstacles,
    disc_clearances,
    path_arrivals,
)
from pronav_core.navigation.navigation_function import (
    CostToGo,
    GridSettings,
    ObstacleMemory,
    cost_to_go,
)
from pronav_core.navigation.scan_processing import WRAP_TOLERANCE, ScanObstacles
from pronav_core.navigation.tunables import tunable
from pronav_core.paper.law import deviation_for_constant, facing_deviation
from pronav_core.types import FloatArray, Goal, Pose2D


@kernel("(float64[:], int64)")
def sector_minima(values: FloatArray, sectors: int) -> np.ndarray:
    """Index of the smallest finite value in each of `sectors` equal runs of `values` (compiled;
    a run holding a NaN has none, as numpy's argmin takes the NaN)."""
    width = -(-values.size // sectors)
    best = np.empty(sectors, dtype=np.int64)
    found = 0
    for sector in range(sectors):
        index, lowest = -1, np.inf
        for k in range(sector * width, min((sector + 1) * width, values.size)):
            if math.isnan(values[k]):
                index, lowest = k, np.nan
                break
            if index < 0 or values[k] < lowest:
                index, lowest = k, values[k]
        if index >= 0 and math.isfinite(lowest):
            best[found] = index
            found += 1
    return best[:found]


@kernel("(float64[:, :], float64[:], float64[:], float64)")
def _near(
    centres: FloatArray, radii: FloatArray, raw_radii: FloatArray, reach: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The circles (robot frame) whose inflated edge lies within `reach` of the robot: their
    centres, inflated and raw radii (compiled)."""
    near = np.empty(radii.size, dtype=np.bool_)
    for circle in range(radii.size):
        near[circle] = math.hypot(centres[circle, 0], centres[circle, 1]) - radii[circle] < reach
    return centres[near], radii[near], raw_radii[near]


@kernel("(float64[:, :], float64[:, :], float64[:], float64, float64)")
def free_ray_lengths(
    units: FloatArray,
    centres: FloatArray,
    radii: FloatArray,
    limit: float,
    inside_clearance: float,
) -> FloatArray:
    """Distance along each direction (unit vectors (n, 2)) from the origin before entering a
    circle (robot frame), in [0, limit] (compiled).

    A circle that contains the origin is shrunk to pass `inside_clearance` beside it: from inside
    an inflated circle the robot may still move sideways or away, only not deeper.
    """
    free = np.full(units.shape[0], limit)
    for circle in range(centres.shape[0]):
        cx, cy = centres[circle, 0], centres[circle, 1]
        distance2 = cx * cx + cy * cy
        radius = min(radii[circle], math.sqrt(distance2) - inside_clearance)
        for ray in range(units.shape[0]):
            along = units[ray, 0] * cx + units[ray, 1] * cy
            depth2 = radius * radius - (distance2 - along * along)
            if along > 0.0 and depth2 > 0.0:
                free[ray] = min(free[ray], along - math.sqrt(depth2))
    for ray in range(units.shape[0]):
        free[ray] = min(max(free[ray], 0.0), limit)
    return free


@kernel("(float64[:, :, :], float64[:, :], float64[:])")
def surface_clearance(points: FloatArray, centres: FloatArray, raw_radii: FloatArray) -> FloatArray:
    """Distance (m) from each point (n, k, 2) to the nearest enclosing circle's edge (compiled).

    inf without circles; NaN points give NaN.
    """
    rows, samples = points.shape[0], points.shape[1]
    clearance = np.full((rows, samples), np.inf)
    if centres.shape[0] == 0:
        return clearance
    for row in range(rows):
        first = 0  # the previous point's nearest circle, tried first: most others are then skipped
        for k in range(samples):
            x, y = points[row, k, 0], points[row, k, 1]
            if math.isnan(x) or math.isnan(y):
                clearance[row, k] = np.nan
                continue
            dx, dy = x - centres[first, 0], y - centres[first, 1]
            nearest = math.sqrt(dx * dx + dy * dy) - raw_radii[first]
            for circle in range(centres.shape[0]):
                dx, dy = x - centres[circle, 0], y - centres[circle, 1]
                # the distance is at least the larger offset: past the nearest, no need of it
                if max(abs(dx), abs(dy)) - raw_radii[circle] > nearest + 1e-9:
                    continue
                distance = math.sqrt(dx * dx + dy * dy) - raw_radii[circle]
                if distance < nearest:
                    nearest, first = distance, circle
            clearance[row, k] = nearest
    return clearance


@kernel("(float64[:, :, :], float64[:, :], float64[:], float64)")
def _within_box(
    points: FloatArray, centres: FloatArray, raw_radii: FloatArray, margin: float
) -> np.ndarray:
    """Which circles reach into the square around the origin that holds every point (n, k, 2)
    grown by `margin` (compiled): the others are too far to matter to any path's clearance."""
    box = margin
    extent = 0.0
    for row in range(points.shape[0]):
        for k in range(points.shape[1]):
            extent = max(extent, abs(points[row, k, 0]), abs(points[row, k, 1]))  # NaN skipped
    box += extent
    close = np.empty(centres.shape[0], dtype=np.bool_)
    for circle in range(centres.shape[0]):
        close[circle] = (
            max(abs(centres[circle, 0]), abs(centres[circle, 1])) - raw_radii[circle] < box
        )
    return close


_PATH_LIMITS = np.dtype(
    [
        ("contact", np.float64),
        ("fov_low", np.float64),
        ("fov_high", np.float64),
        ("unseen_radius", np.float64),
        ("margin", np.float64),
        ("comfortable", np.float64),
        ("heading", np.float64),
    ]
)
"""What `_path_measures` judges paths by: the contact and margin clearances (m), the field of
view (rad, robot frame), the radius within which unseen points are allowed, and the heading
the paths leave at."""

_PATH_MEASURES = np.dtype(
    [
        ("turning", np.float64),
        ("feasible", np.bool_),
        ("within_margin", np.float64),
        ("uncomfortable", np.float64),
    ]
)
"""What the scan says of a path: how much it turns (rad), whether it is free, and the shares
of its points within the safety margin and closer than comfortable."""

_CANDIDATE = np.dtype(
    [
        ("N", np.float64),
        ("target", np.int64),
        ("realign", np.bool_),
        ("turn", np.float64),
        ("to_face", np.float64),
    ]
)
"""A candidate path: its N, its target's index, whether it turns to face the target first, and
how far (rad) its target lies from the heading and from the robot's yaw."""

_PATHS = {"Limits": _PATH_LIMITS, "Measures": _PATH_MEASURES, "Candidates": _CANDIDATE}


@kernel_step("(float64, float64)")
def _field_of_view(fov_low: float, fov_high: float) -> tuple[bool, bool]:
    """Whether the field of view [fov_low, fov_high] reaches past +-pi (then read modulo 2 pi),
    and whether it sees every point ahead (x > 0) (compiled)."""
    span = fov_high - fov_low
    wrapped = fov_low < -math.pi - WRAP_TOLERANCE or fov_high > math.pi + WRAP_TOLERANCE
    right = (-0.5 * math.pi - fov_low) % (2.0 * math.pi)  # from the field's first beam
    if wrapped:
        ahead_seen = right > 0.0 and right + math.pi < span
    else:
        ahead_seen = fov_low < -0.5 * math.pi and fov_high > 0.5 * math.pi
    return wrapped, ahead_seen


@kernel_step("(float64[:, :], float64[:], float64)")
def _steps_and_turning(points: FloatArray, steps: FloatArray, heading: float) -> float:
    """Fill `steps` with the step lengths of a path's points (k, 2); the path's turning (rad:
    every change of direction, and the first from `heading`) (compiled)."""
    direction = heading
    turning = 0.0
    for k in range(points.shape[0] - 1):
        dx = points[k + 1, 0] - points[k, 0]
        dy = points[k + 1, 1] - points[k, 1]
        steps[k] = math.sqrt(dx * dx + dy * dy)
        along = math.atan2(dy, dx)
        turning += abs(math.pi - (math.pi - (along - direction)) % (2.0 * math.pi))
        direction = along
    return turning


@kernel("(float64[:, :, :], float64[:, :], Limits)", **_PATHS)
def _path_measures(
    points: FloatArray, surface: FloatArray, limits: np.ndarray
) -> tuple[FloatArray, np.ndarray]:
    """Per path of points (n, k, 2) and their clearance (n, k): step lengths (n, k - 1) and
    its _PATH_MEASURES (compiled).

    A path is not free where the disc comes within contact of a circle while closing in on
    it. Nor is it where a point beyond unseen_radius lies out of the field of view, or where
    it has a NaN point (a singular start). Between two samples L apart the chord passes
    nearer an obstacle than both ends. A point obstacle at sqrt(c^2 + L^2 / 4) from the ends
    is at c from the chord's middle, so contact is judged at that distance.
    """
    limit = limits[0]
    rows, samples = points.shape[0], points.shape[1]
    span = limit.fov_high - limit.fov_low
    wrapped, ahead_seen = _field_of_view(limit.fov_low, limit.fov_high)
    steps = np.zeros((rows, max(samples - 1, 0)))
    measures = np.zeros(rows, dtype=_PATH_MEASURES)
    for row in range(rows):
        measure = measures[row]
        measure.turning = _steps_and_turning(points[row], steps[row], limit.heading)
        measure.feasible = True
        start = surface[row, 0]
        for k in range(samples):
            x, y, clear = points[row, k, 0], points[row, k, 1], surface[row, k]
            if not math.isfinite(x):
                measure.feasible = False
            before = steps[row, k - 1] if k > 0 else 0.0
            after = steps[row, k] if k < samples - 1 else 0.0
            half_step = 0.5 * max(before, after)
            reach = math.sqrt(limit.contact * limit.contact + half_step * half_step)
            if clear < reach and clear < start - 1e-3:
                measure.feasible = False
            # what the laser does not see (behind a 270 deg scanner) is not known to be free
            # (a path already not free needs no bearing)
            if measure.feasible and not (ahead_seen and x > 0.0):
                bearing = math.atan2(y, x)
                if wrapped:
                    unseen = (bearing - limit.fov_low) % (2.0 * math.pi) > span
                else:
                    unseen = bearing < limit.fov_low or bearing > limit.fov_high
                if unseen and math.sqrt(x * x + y * y) > limit.unseen_radius:
                    measure.feasible = False
            measure.within_margin += clear < limit.margin
            measure.uncomfortable += clear < limit.comfortable
        measure.within_margin /= samples
        measure.uncomfortable /= samples
    return steps, measures


@dataclass(frozen=True)
class FamilyTunables:
    """The family mode's design constants, fixed by the benchmarks rather than by a robot.

    Not ROS parameters: they set how the family is built and ranked, not a robot's geometry or
    limits (those are NavigatorConfig's). docs/controller.md lists them; a test changes each one
    a little and checks that some reference run notices.
    """

    n_values: tuple[float, ...] = tunable(
        (2.0, 4.0, 7.0),
        "N of the paths per target that leave at the law's heading (besides the straight one).",
    )
    ray_directions: int = tunable(
        91, "Directions over the laser's field of view whose free rays propose targets."
    )
    contact_margin: float = tunable(
        0.03, "m: a path is rejected where the disc comes closer than this to a scanned obstacle."
    )
    inside_clearance: float = tunable(
        0.02, "m: a circle grown over the robot's own position is shrunk to this distance from it."
    )
    clearance_preference: float = tunable(
        0.3, "m beyond the safety margin that counts as comfortable."
    )
    min_subgoal_range: float = tunable(
        0.5, "m: nearer targets are not proposed (and a kept one is done)."
    )
    target_backoff: float = tunable(0.15, "m short of the end of a free ray.")
    margin_weight: float = tunable(3.0, "m of cost for a path entirely within the safety margin.")
    soft_weight: float = tunable(
        1.0, "m of cost for a path entirely within the comfortable clearance."
    )
    switch_cost: float = tunable(0.6, "m of cost for changing target.")
    goal_preference: float = tunable(
        0.2, "m of cost taken off the paths to the goal itself (no subgoal)."
    )
    same_target: float = tunable(0.75, "m: a target this close to the previous one is no change.")
    n_change_cost: float = tunable(0.02, "m of cost per unit of N changed toward the same target.")
    unseen_radius: float = tunable(
        0.3, "m: path points farther out must lie in the laser's field of view."
    )
    turn_weight: float = tunable(
        0.5, "Share of the time spent turning that counts as lost distance."
    )
    realign_cost: float = tunable(0.3, "m of cost for stopping to turn.")
    speed_horizon: float = tunable(1.5, "s of path over which the clearance sets the speed.")
    nf_cell: float = tunable(0.25, "m, cell of the navigation function's grid.")
    nf_half_width: float = tunable(6.0, "m, its grid spans the robot +- this.")
    nf_inflation: float = tunable(
        0.8, "x robot_radius: its blocked cells around returns (optimistic)."
    )
    nf_depth: float = tunable(0.5, "m behind each return also blocked (obstacles have a far side).")
    nf_caution: float = tunable(1.2, "x robot_radius: cells this near a return cost more to cross.")
    nf_caution_cost: float = tunable(2.0, "Extra cost factor of those cells.")
    nf_period: float = tunable(0.25, "s between refreshes of the navigation function.")
    memory_half_width: float = tunable(
        12.0, "m around the robot where past returns are remembered."
    )
    memory_time: float = tunable(
        60.0, "s a return is remembered unless a later scan sees through it."
    )
    speed_shares: tuple[float, ...] = tunable(
        (1.0, 0.55, 0.3),
        "Shares of the cruise speed at which each path is timed against the moving obstacles.",
    )
    moving_sigmas: float = tunable(
        1.5,
        "Standard deviations of a moving obstacle's predicted position added to its radius (V4).",
    )
    moving_margin: float = tunable(
        0.1, "m beyond contact kept from a moving obstacle where it will be (its path is a guess)."
    )
    time_weight: float = tunable(
        1.0, "m of cost per second a slower share takes over the path, at cruise speed."
    )
    wait_cost: float = tunable(
        2.0, "m of cost for stopping where the robot is to let the moving obstacles pass."
    )
    keep_right_cost: float = tunable(
        0.8,
        "m of cost for passing an oncoming moving obstacle on its wrong side (it on the right).",
    )
    encounter_distance: float = tunable(
        1.5, "m: a moving obstacle whose closest approach to a path is nearer is an encounter."
    )
    reference_disc: float = tunable(
        0.3,
        "m: a robot whose inflated disc (robot_radius + safety_margin) is smaller has nf_cell, "
        "nf_depth, same_target and switch_cost scaled down with it: its gaps and targets lie "
        "closer together.",
    )

    def scaled_to(self, inflation: float) -> FamilyTunables:
        """These constants for a robot whose disc inflated by the safety margin is `inflation`
        (m): the grid's and the targets' lengths shrink with a disc below reference_disc."""
        scale = inflation / self.reference_disc
        if scale >= 1.0:
            return self
        return replace(
            self,
            nf_cell=scale * self.nf_cell,
            nf_depth=scale * self.nf_depth,
            same_target=scale * self.same_target,
            switch_cost=scale * self.switch_cost,
        )


@dataclass(frozen=True)
class CandidateFamily:
    """The paths of one family-mode step (robot frame) and their costs (inf: rejected)."""

    points: FloatArray
    cost: FloatArray
    target: np.ndarray
    N: FloatArray
    realign: np.ndarray


def _grid_settings(config: AvoidanceSettings, tunables: FamilyTunables) -> GridSettings:
    """The navigation function's grid, from the nf_ tunables and the robot's radius."""
    return GridSettings(
        cell=tunables.nf_cell,
        half_width=tunables.nf_half_width,
        inflation=tunables.nf_inflation * config.robot_radius,
        depth=tunables.nf_depth,
        caution=tunables.nf_caution * config.robot_radius,
        caution_cost=tunables.nf_caution_cost,
    )


class _RobotFrame:
    """The robot frame at one pose: odometry-frame points in and out."""

    def __init__(self, pose: Pose2D) -> None:
        self.pose = pose
        self.cos_yaw, self.sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)

    def to_local(self, x: float, y: float) -> FloatArray:
        dx, dy = x - self.pose.x, y - self.pose.y
        return np.array(
            [self.cos_yaw * dx + self.sin_yaw * dy, -self.sin_yaw * dx + self.cos_yaw * dy]
        )

    def cost_to_go(self, navigation_function: CostToGo, points: FloatArray) -> FloatArray:
        """The cost-to-go at robot-frame points (..., 2)."""
        return navigation_function.at_local(
            points, self.pose.x, self.pose.y, self.cos_yaw, self.sin_yaw
        )

    def to_odom(self, points: FloatArray) -> FloatArray:
        flat = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        odom: FloatArray = _to_odom(flat, self.pose.x, self.pose.y, self.cos_yaw, self.sin_yaw)
        return odom.reshape(np.shape(points))


@kernel("(float64[:, :], float64, float64, float64, float64)")
def _to_odom(points: FloatArray, x: float, y: float, cos_yaw: float, sin_yaw: float) -> FloatArray:
    """Robot-frame points (k, 2) of the robot at (x, y) heading (cos_yaw, sin_yaw) in the
    odometry frame (compiled)."""
    odom = np.empty_like(points)
    for k in range(points.shape[0]):
        odom[k, 0] = x + cos_yaw * points[k, 0] - sin_yaw * points[k, 1]
        odom[k, 1] = y + sin_yaw * points[k, 0] + cos_yaw * points[k, 1]
    return odom


@dataclass(frozen=True)
class _NearCircles:
    """The scan's circles near enough to matter (robot frame): centres, inflated and raw radii."""

    centres: FloatArray
    radii: FloatArray
    raw: FloatArray


@dataclass(frozen=True)
class _Targets:
    """Candidate targets (robot frame, the goal first), their ranges and LOS angles."""

    points: FloatArray
    ranges: FloatArray
    sigma: FloatArray


@dataclass(frozen=True)
class _Candidates:
    """The family of one step, its paths in the order of the targets.

    paths: a _CANDIDATE record per path. points: the paths' points (n, samples, 2, robot frame).
    heading: the direction they leave in (robot frame). anchored: the law's heading had
    drifted from the actual one, so they leave at the actual one.
    """

    paths: np.ndarray
    points: FloatArray
    heading: float
    anchored: bool

    def family(self, cost: FloatArray) -> CandidateFamily:
        """These paths with their `cost`, as the step's CandidateFamily."""
        paths = self.paths
        return CandidateFamily(self.points, cost, paths["target"], paths["N"], paths["realign"])


@dataclass(frozen=True)
class _Clearance:
    """What the scan says of each path of n, k samples each.

    surface: the disc's distance to the circles at every point (n, k). steps: the step lengths
    (n, k - 1). measures: a _PATH_MEASURES record per path.
    """

    surface: FloatArray
    steps: FloatArray
    measures: np.ndarray

    @property
    def feasible(self) -> np.ndarray:
        """Whether each path is free."""
        return self.measures["feasible"]


@dataclass(frozen=True)
class _Timed:
    """The paths timed against the moving obstacles, per share of the cruise speed (s, n).

    blocked: the disc meets one where it will be. cost: the extra cost (margins, time, keeping
    right). ahead: when each point is reached (s, n, k). moving: the obstacles (robot frame).
    wait_free, wait_cost: whether stopping here stays free, and its extra cost.
    """

    shares: FloatArray
    blocked: np.ndarray
    cost: FloatArray
    ahead: FloatArray
    moving: MovingObstacles
    wait_free: bool
    wait_cost: float


class FamilyAvoidance:
    """Choose among predicted closed-form paths (42) for many (N, target); switch by (54).

    `guide` runs the stages in order: the nearby circles and the free rays, the targets, the
    candidate paths, their clearance, their cost, and the choice (or a turn toward free space
    when no path is free).
    """

    def __init__(self, config: AvoidanceSettings, tunables: FamilyTunables | None = None) -> None:
        self.config = config
        tunables = tunables if tunables is not None else FamilyTunables()
        self.tunables = tunables.scaled_to(config.robot_radius + config.safety_margin)
        self._fov: tuple[float, float] | None = None
        self._directions = (np.empty(0), np.empty((0, 2)))
        self._layouts: dict[int, np.ndarray] = {}
        self._weights = _cost_weights(config, self.tunables)
        self._grid = _grid_settings(config, self.tunables)
        self.reset()

    def reset(self) -> None:
        tunables = self.tunables
        self._choice: tuple[Goal, float] | None = None  # the last target (odom) and its N
        self._turning = False  # turning in place toward the chosen target
        self._navigation_function: CostToGo | None = None
        self._navigation_function_time = -math.inf
        self._way_point_cache: (
            tuple[CostToGo, tuple[int, int, float], tuple[float, float]] | None
        ) = None
        self._memory = ObstacleMemory(
            tunables.nf_cell, tunables.memory_half_width, tunables.memory_time
        )
        self.last_family: CandidateFamily | None = None

    def guide(self, context: AvoidanceContext) -> Guidance:
        """The law to follow from this scan: the cheapest free candidate's (module doc)."""
        obstacles = context.obstacles
        if obstacles is None:
            self._turning = False
            self._choice = None
            return back_to_goal(context, self.config.navigation_constant)
        if self._turning:
            turning = self._continue_turn(context)
            if turning is not None:
                return turning
        frame = _RobotFrame(context.pose)
        horizon = min(self.config.active_region, obstacles.range_max)
        navigation_function = self._cost_to_go(context, obstacles)
        near = self._near_circles(obstacles, horizon)
        directions, units = self._directions_for(obstacles.fov)
        reach = self._free_reach(units, near, horizon)
        targets = self._targets(context, frame, navigation_function, reach, units, horizon)
        candidates = self._candidates(context, targets, horizon)
        clearance = self._clearance(candidates.points, near, obstacles.fov, candidates.heading)
        cost = self._cost(frame, navigation_function, targets, candidates, clearance)
        diagnostics: dict[str, float | str] = {
            "candidates": float(cost.size),
            "feasible": float(clearance.feasible.sum()),
        }
        share = 1.0
        if len(context.moving):
            timed = self._timed(context, candidates, clearance)
            options = np.where(timed.blocked, np.inf, cost[None, :] + timed.cost)
            row, best = divmod(int(np.argmin(options)), cost.size)
            diagnostics["feasible"] = float(np.isfinite(options).any(axis=0).sum())
            if (
                timed.wait_free
                and timed.wait_cost + self._cost_to_go_here(frame, navigation_function)
                < options[row, best]
            ):
                self.last_family = candidates.family(options[row])
                return self._wait(context, diagnostics)
            if np.isfinite(options[row, best]) or not np.isfinite(cost).any():
                cost = options[row]
            else:  # nothing stays clear of them all: the free path keeping farthest from them
                closest = self._closest(context, candidates.points, timed)
                escape = np.where(np.isfinite(cost)[None, :], closest, -np.inf)
                row, best = divmod(int(np.argmax(escape)), cost.size)
                diagnostics["event"] = "escaping"
            share = float(timed.shares[row])
            diagnostics["speed_share"] = share
        else:
            best = int(np.argmin(cost))
        self.last_family = candidates.family(cost)
        if not np.isfinite(cost[best]):
            return self._turn_to_free(context, directions, reach, diagnostics)
        return self._follow(context, targets, candidates, clearance, cost, best, share, diagnostics)

    # ------------------------------------------------------------------ stages
    def _continue_turn(self, context: AvoidanceContext) -> Guidance | None:
        """A turn in place is finished before the family is predicted again (None: done)."""
        law, pose = context.law, context.pose
        if abs(wrap(law.heading() - pose.yaw)) > 0.5 * self.config.heading_tolerance:
            return Guidance(
                law,
                avoiding=law.target != context.goal,
                realign=True,
                diagnostics={"event": "turning"},
            )
        self._turning = False
        return None

    def _near_circles(self, obstacles: ScanObstacles, horizon: float) -> _NearCircles:
        """The circles whose inflated edge lies within the horizon (and the comfort margin)."""
        return _NearCircles(
            *_near(
                obstacles.local_centres,
                obstacles.radii,
                obstacles.raw_radii,
                horizon + self.tunables.clearance_preference,
            )
        )

    def _free_reach(self, units: FloatArray, near: _NearCircles, horizon: float) -> FloatArray:
        """Per direction, how far the free ray goes before the disc would touch a circle (the
        safety margin is left to the cost), less the backoff, at most the horizon."""
        tunables = self.tunables
        touch = near.raw + self.config.robot_radius + tunables.contact_margin
        return np.minimum(
            free_ray_lengths(units, near.centres, touch, horizon, tunables.inside_clearance)
            - tunables.target_backoff,
            horizon,
        )

    def _targets(
        self,
        context: AvoidanceContext,
        frame: _RobotFrame,
        navigation_function: CostToGo,
        reach: FloatArray,
        units: FloatArray,
        horizon: float,
    ) -> _Targets:
        """The goal, the navigation function's way, per sector the free-ray end that leaves the
        least cost-to-go, and the previous target while it is not reached (robot frame)."""
        tunables, goal, pose = self.tunables, context.goal, context.pose
        ends = reach[:, None] * units
        paths_per_target = len(tunables.n_values) + 1
        estimate = np.where(
            reach >= tunables.min_subgoal_range,
            reach + frame.cost_to_go(navigation_function, ends),
            np.inf,
        )
        ends = ends[
            sector_minima(estimate, max(self.config.family_candidates // paths_per_target - 3, 1))
        ]
        way = frame.to_local(*self._way_point(navigation_function, pose.x, pose.y, horizon))
        rows = [frame.to_local(goal.x, goal.y)[None, :], way[None, :], ends]
        if self._choice is not None and self._choice[0] != goal:
            previous = frame.to_local(self._choice[0].x, self._choice[0].y)
            if math.hypot(*previous) > tunables.min_subgoal_range:
                rows.append(previous[None, :])
        points = np.concatenate(rows)
        return _Targets(
            points, np.hypot(points[:, 0], points[:, 1]), np.arctan2(points[:, 1], points[:, 0])
        )

    def _candidates(
        self, context: AvoidanceContext, targets: _Targets, horizon: float
    ) -> _Candidates:
        """Per target a path (42) per N leaving at the law's heading, and a straight one after
        turning to face it.

        a comes from (54), so that the heading does not jump, or from (35)(i) with theta0 =
        sigma0 for the straight one. The paths leave at the actual heading when the law's
        drifted away.
        """
        config = self.config
        heading = wrap(context.law.heading() - context.pose.yaw)
        anchored = abs(heading) > config.heading_tolerance
        if anchored:
            heading = 0.0
        paths, points = _family_paths(
            targets.points,
            targets.ranges,
            targets.sigma,
            self._layout(targets.points.shape[0]),
            heading,
            horizon,
            config.path_samples,
        )
        return _Candidates(paths, points, heading, anchored)

    def _clearance(
        self, points: FloatArray, near: _NearCircles, fov: tuple[float, float], heading: float
    ) -> _Clearance:
        """The disc's clearance along every path: contact rejects a path, margins cost; and how
        much each turns, from the `heading` it leaves at."""
        config, tunables = self.config, self.tunables
        close = _within_box(
            points,
            near.centres,
            near.raw,
            config.robot_radius + config.safety_margin + tunables.clearance_preference,
        )
        surface = surface_clearance(points, near.centres[close], near.raw[close])
        margin = config.robot_radius + config.safety_margin
        limits = record(
            _PATH_LIMITS,
            contact=config.robot_radius + tunables.contact_margin,
            fov_low=fov[0],
            fov_high=fov[1],
            unseen_radius=tunables.unseen_radius,
            margin=margin,
            comfortable=margin + tunables.clearance_preference,
            heading=heading,
        )
        steps, measures = _path_measures(points, surface, limits)
        return _Clearance(surface, steps, measures)

    def _cost(
        self,
        frame: _RobotFrame,
        navigation_function: CostToGo,
        targets: _Targets,
        candidates: _Candidates,
        clearance: _Clearance,
    ) -> FloatArray:
        """Cost in metres of every path (inf: not free): length, cost-to-go from its end,
        turning, margins, stopping to turn, changing target; less the goal preference."""
        choice = self._choice
        previous = frame.to_local(choice[0].x, choice[0].y) if choice is not None else (0.0, 0.0)
        previous_choice = record(
            _PREVIOUS_CHOICE,
            chosen=choice is not None,
            x=float(previous[0]),
            y=float(previous[1]),
            N=choice[1] if choice is not None else 0.0,
        )
        return _path_costs(
            candidates.paths,
            clearance.measures,
            clearance.steps.sum(axis=1),
            frame.cost_to_go(navigation_function, candidates.points[:, -1]),
            targets.points,
            previous_choice,
            self._weights,
        )

    def _timed(
        self, context: AvoidanceContext, candidates: _Candidates, clearance: _Clearance
    ) -> _Timed:
        """Every path timed at each share of the cruise speed, against the moving obstacles
        where they will be then (V4), with its margin, time and keep-right costs.

        The robot speeds up from its current speed at max_linear_accel, after turning in place
        for the paths that turn first. Also whether waiting here stays free (module doc).
        """
        config, tunables = self.config, self.tunables
        moving = context.moving.seen_from(context.pose)
        points = candidates.points  # (n, k, 2)
        shares = np.asarray(tunables.speed_shares, dtype=np.float64)
        ahead, turns = path_arrivals(
            clearance.steps,
            candidates.paths["realign"],
            candidates.paths["to_face"],
            context.velocity.v,
            shares * config.linear_speed,
            config.max_linear_accel,
            config.max_angular_speed,
            config.max_angular_accel,
        )  # (s, n, k), from now
        contact = config.robot_radius + tunables.contact_margin + tunables.moving_margin
        # standing here: free until the first instant a moving obstacle comes within contact
        timing = _timing(
            context.time, moving.time, config.prediction_horizon, float(tunables.moving_sigmas)
        )
        instants = _instants(config.prediction_horizon, 2 * points.shape[1])
        free_until = _free_until(instants, moving.discs, timing, contact)
        margin = config.robot_radius + config.safety_margin
        bands = record(
            _BANDS,
            contact=contact,
            margin=margin,
            comfortable=margin + tunables.clearance_preference,
        )
        touching, within_margin, uncomfortable = _timed_measures(
            points, ahead, moving.discs, timing, bands
        )
        blocked = touching | (turns > free_until)[None, :]
        cost = (
            tunables.margin_weight * within_margin
            + tunables.soft_weight * uncomfortable
            + tunables.time_weight * config.linear_speed * (ahead[:, :, -1] - ahead[:1, :, -1])
            + tunables.keep_right_cost * self._wrong_side(points, ahead, moving, context.time)
        )
        return _Timed(
            shares, blocked, cost, ahead, moving, free_until == math.inf, tunables.wait_cost
        )

    def _closest(self, context: AvoidanceContext, points: FloatArray, timed: _Timed) -> FloatArray:
        """Per share and path (s, n), the closest the moving obstacles come to it (only an
        escape needs it)."""
        moving = timed.moving
        timing = _timing(
            context.time,
            moving.time,
            self.config.prediction_horizon,
            float(self.tunables.moving_sigmas),
        )
        return _timed_closest(points, timed.ahead, moving.discs, timing)

    def _wrong_side(
        self, points: FloatArray, ahead: FloatArray, moving: MovingObstacles, now: float
    ) -> FloatArray:
        """Per share and path (s, n): whether it meets an oncoming moving obstacle with the
        obstacle on the robot's right.

        Oncoming: closing, its closest approach within encounter_distance. That breaks the rule
        that both keep right, by which two robots, each applying it, turn apart instead of into
        each other.
        """
        return _meets_on_the_right(
            points,
            now + ahead,
            moving.time,
            moving.centres,
            moving.velocities,
            self.tunables.encounter_distance,
        )

    def _cost_to_go_here(self, frame: _RobotFrame, navigation_function: CostToGo) -> float:
        """The cost-to-go from where the robot is."""
        return float(frame.cost_to_go(navigation_function, np.zeros((1, 2)))[0])

    def _wait(self, context: AvoidanceContext, diagnostics: dict[str, float | str]) -> Guidance:
        """Stop here and let the moving obstacles pass: the law kept, no speed."""
        law = context.law
        return Guidance(
            law,
            avoiding=law.target != context.goal,
            speed_factor=0.0,
            diagnostics={**diagnostics, "event": "waiting"},
        )

    def _follow(
        self,
        context: AvoidanceContext,
        targets: _Targets,
        candidates: _Candidates,
        clearance: _Clearance,
        cost: FloatArray,
        best: int,
        share: float,
        diagnostics: dict[str, float | str],
    ) -> Guidance:
        """The chosen path's law, its speed from the clearance ahead (and the share of the
        cruise speed it was timed at against the moving obstacles), its plan."""
        config, tunables = self.config, self.tunables
        frame = _RobotFrame(context.pose)
        goal, points = context.goal, candidates.points
        path = candidates.paths[best]
        N, realign, chosen = float(path["N"]), bool(path["realign"]), int(path["target"])
        target = goal if chosen == 0 else Goal(*frame.to_odom(targets.points[chosen]).tolist())
        turn = float(path["turn"])
        self._choice = (target, N)
        self._turning = realign and turn > 0.5 * config.heading_tolerance
        new_law = self._adopt(context, target, N, realign, candidates.anchored)
        ahead = np.hypot(points[best, :, 0], points[best, :, 1]) <= max(
            tunables.speed_horizon * config.linear_speed, 0.5
        )
        clearance_ahead = float(clearance.surface[best][ahead].min()) - config.robot_radius
        diagnostics["clearance"] = clearance_ahead - config.safety_margin
        diagnostics["cost"] = float(cost[best])
        comfortable = 2.0 * (tunables.clearance_preference + config.safety_margin)
        speed = min(max(0.5 + clearance_ahead / comfortable, 0.5), 1.0)
        return Guidance(
            new_law,
            avoiding=chosen != 0,
            speed_factor=min(speed, share),
            realign=realign,
            diagnostics=diagnostics,
            plan=frame.to_odom(points[best]),
        )

    def _adopt(
        self, context: AvoidanceContext, target: Goal, N: float, realign: bool, anchored: bool
    ) -> LawParameters:
        """The law of the chosen candidate, in the odometry frame."""
        pose, law = context.pose, context.law
        if not (realign or anchored):
            if law.target == target and law.N == N:
                return law
            return law.switched(target, N, pose.x, pose.y)  # (54)
        sigma = law.sigma + wrap(math.atan2(target.y - pose.y, target.x - pose.x) - law.sigma)
        if realign:  # face the target: theta = sigma, regulated to first (35)(ii)
            return LawParameters(
                N=N, a=float(facing_deviation(sigma, N)), target=target, sigma=sigma
            )
        # (35)(i): the law restarts at the actual heading instead of regulating back to it
        theta = law.heading() + wrap(pose.yaw - law.heading())
        return LawParameters(
            N=N, a=float(deviation_for_constant(theta, sigma, N)), target=target, sigma=sigma
        )

    # ------------------------------------------------------------ navigation function
    def _cost_to_go(self, context: AvoidanceContext, obstacles: ScanObstacles) -> CostToGo:
        """The navigation function, refreshed every nf_period or when the goal or robot moved."""
        tunables, pose, goal = self.tunables, context.pose, context.goal
        navigation_function = self._navigation_function
        centre = tunables.nf_cell * math.ceil(tunables.nf_half_width / tunables.nf_cell)
        if (
            navigation_function is None
            or not 0.0 <= context.time - self._navigation_function_time < tunables.nf_period
            or math.hypot(
                goal.x - navigation_function.goal[0], goal.y - navigation_function.goal[1]
            )
            > tunables.nf_cell
            or max(
                abs(pose.x - navigation_function.origin[0] - centre),
                abs(pose.y - navigation_function.origin[1] - centre),
            )
            > 0.5 * tunables.nf_half_width
        ):
            cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
            points = obstacles.points
            odom = np.stack(
                (
                    pose.x + cos_yaw * points[:, 0] - sin_yaw * points[:, 1],
                    pose.y + sin_yaw * points[:, 0] + cos_yaw * points[:, 1],
                ),
                axis=-1,
            )
            laser = obstacles.laser_pose()  # the beams start there, in the laser's frame
            self._memory.update(
                context.time,
                (laser.x, laser.y, laser.yaw),
                odom,
                (
                    obstacles.fov[0] - obstacles.mount.yaw,
                    obstacles.angle_increment,
                    obstacles.free_ranges,
                ),
            )
            navigation_function = cost_to_go(
                odom, (pose.x, pose.y), (goal.x, goal.y), self._grid, self._memory, context.time
            )
            self._navigation_function, self._navigation_function_time = (
                navigation_function,
                context.time,
            )
        return navigation_function

    def _way_point(
        self, navigation_function: CostToGo, x: float, y: float, horizon: float
    ) -> tuple[float, float]:
        """The navigation function's way point, computed once per grid and robot cell."""
        cell = self.tunables.nf_cell
        key = (round(x / cell), round(y / cell), horizon)
        cached = self._way_point_cache
        if cached is None or cached[0] is not navigation_function or cached[1] != key:
            cached = self._way_point_cache = (
                navigation_function,
                key,
                navigation_function.descend((x, y), horizon),
            )
        return cached[2]

    # ------------------------------------------------------------------ layouts
    def _layout(self, targets: int) -> np.ndarray:
        """The _CANDIDATE records of a family of `targets` targets, turns left at 0.

        For each target a path per n_values, then the navigation constant's after turning
        (made once per number of targets; read-only).
        """
        layout = self._layouts.get(targets)
        if layout is None:
            n_values = self.tunables.n_values
            per_target = len(n_values) + 1
            layout = np.zeros(targets * per_target, dtype=_CANDIDATE)
            layout["N"] = np.tile(np.array([*n_values, self.config.navigation_constant]), targets)
            layout["target"] = np.repeat(np.arange(targets), per_target)
            layout["realign"] = np.tile(np.arange(per_target) == per_target - 1, targets)
            layout.flags.writeable = False
            self._layouts[targets] = layout
        return layout

    def _directions_for(self, fov: tuple[float, float]) -> tuple[FloatArray, FloatArray]:
        """ray_directions angles over the field of view and their unit vectors (n, 2)."""
        if fov != self._fov:
            self._fov = fov
            directions = np.linspace(fov[0], fov[1], self.tunables.ray_directions)
            self._directions = (
                directions,
                np.stack((np.cos(directions), np.sin(directions)), axis=-1),
            )
        return self._directions

    def _turn_to_free(
        self,
        context: AvoidanceContext,
        directions: FloatArray,
        reach: FloatArray,
        diagnostics: dict[str, float | str],
    ) -> Guidance:
        """No candidate is free: turn in place toward the freest direction of the scan."""
        pose, law = context.pose, context.law
        heading = pose.yaw + float(directions[int(np.argmax(reach))])
        target = Goal(pose.x + math.cos(heading), pose.y + math.sin(heading))
        N = self.config.navigation_constant
        sigma = law.sigma + wrap(heading - law.sigma)
        self._choice = (target, N)
        self._turning = True
        return Guidance(
            LawParameters(N=N, a=float(facing_deviation(sigma, N)), target=target, sigma=sigma),
            avoiding=True,
            speed_factor=0.5,
            realign=True,
            diagnostics={**diagnostics, "event": "no free path"},
        )


@kernel("(float64,)")
def _angle_off(angle: float) -> float:
    """|angles.wrap_to_pi(angle)| (compiled, in its order of operations)."""
    wrapped = (math.pi - angle) % TWO_PI
    return abs(math.pi - (0.0 if wrapped >= TWO_PI else wrapped))


@kernel(
    "(float64[:, :], float64[:], float64[:], readonly(Candidates), float64, float64, int64)",
    **_PATHS,
)
def _family_paths(
    targets: FloatArray,
    ranges: FloatArray,
    sigmas: FloatArray,
    layout: np.ndarray,
    heading: float,
    horizon: float,
    samples: int,
) -> tuple[np.ndarray, FloatArray]:
    """FamilyAvoidance._candidates' paths for a `layout` of _CANDIDATE records (compiled).

    Returns the records with their turns (rad, wrapped as angles.wrap_to_pi) filled in, and
    the points (n, samples, 2, robot frame). Each path is candidate_paths (42) from a of (35)(i)
    facing the target, or else of (54) keeping the heading (law.facing_deviation,
    law.continuity_deviation), in numpy's order of operations.
    """
    paths = layout.copy()
    count = paths.size
    sigma, r0 = np.empty(count), np.empty(count)
    n_values, a = np.empty(count), np.empty(count)
    for c in range(count):
        path = paths[c]
        sigma[c], r0[c], n_values[c] = sigmas[path.target], ranges[path.target], path.N
        if path.realign:
            a[c] = -(path.N - 1.0) * sigma[c]
        else:
            a[c] = 1.0 * heading + 0.0 - path.N * sigma[c]
        path.turn, path.to_face = _angle_off(sigma[c] - heading), _angle_off(sigma[c])
    points = _candidate_paths(r0, sigma, n_values, a, horizon, samples)
    for c in range(count):
        for k in range(samples):
            points[c, k, 0] += targets[paths[c].target, 0]
            points[c, k, 1] += targets[paths[c].target, 1]
    return paths, points


_PREVIOUS_CHOICE = np.dtype(
    [("chosen", np.bool_), ("x", np.float64), ("y", np.float64), ("N", np.float64)]
)
"""The previous step's choice, if any (chosen): its target (robot frame) and its N."""

_COST_WEIGHTS = np.dtype(
    [
        ("seconds_to_metres", np.float64),
        ("turn_weight", np.float64),
        ("margin_weight", np.float64),
        ("soft_weight", np.float64),
        ("realign_cost", np.float64),
        ("same_target", np.float64),
        ("n_change_cost", np.float64),
        ("switch_cost", np.float64),
        ("goal_preference", np.float64),
    ]
)
"""FamilyTunables' cost weights, and the metres a second of turning is worth (cruise speed over
the turn rate)."""


def _cost_weights(config: AvoidanceSettings, tunables: FamilyTunables) -> np.ndarray:
    """The one _COST_WEIGHTS record of this configuration."""
    return record(
        _COST_WEIGHTS,
        seconds_to_metres=config.linear_speed / config.max_angular_speed,
        turn_weight=tunables.turn_weight,
        margin_weight=tunables.margin_weight,
        soft_weight=tunables.soft_weight,
        realign_cost=tunables.realign_cost,
        same_target=tunables.same_target,
        n_change_cost=tunables.n_change_cost,
        switch_cost=tunables.switch_cost,
        goal_preference=tunables.goal_preference,
    )


_COSTS = {**_PATHS, "Previous": _PREVIOUS_CHOICE, "Weights": _COST_WEIGHTS}


@kernel_step("(Previous, float64[:, :], float64)", **_COSTS)
def _same_targets(previous: np.ndarray, targets: FloatArray, same_target: float) -> np.ndarray:
    """Per target whether it is the previous choice's (the goal, or within same_target of the
    previous target: hysteresis against dithering as the navigation function's way moves with
    the robot); none without a previous choice (compiled)."""
    choice = previous[0]
    same = np.zeros(targets.shape[0], dtype=np.bool_)
    if choice.chosen:
        for t in range(targets.shape[0]):
            gap = math.hypot(targets[t, 0] - choice.x, targets[t, 1] - choice.y)
            same[t] = t == 0 or gap < same_target
    return same


@kernel(
    "(readonly(Candidates), Measures, float64[:], float64[:], float64[:, :], Previous, Weights)",
    **_COSTS,
)
def _path_costs(
    paths: np.ndarray,
    measures: np.ndarray,
    length: FloatArray,
    to_go: FloatArray,
    targets: FloatArray,
    previous: np.ndarray,
    weights: np.ndarray,
) -> FloatArray:
    """Cost in metres per path, inf where it is not free (compiled, in numpy's order of
    operations).

    The terms: its length, the cost-to-go from its end, its turning, its margins, stopping to
    turn; with a previous choice, changing target or N; less the goal preference.
    """
    weight, choice = weights[0], previous[0]
    same = _same_targets(previous, targets, weight.same_target)
    cost = np.empty(length.size)
    for c in range(length.size):
        path, measure = paths[c], measures[c]
        turning_cost = weight.turn_weight * measure.turning * weight.seconds_to_metres
        margin_cost = weight.margin_weight * measure.within_margin
        comfort_cost = weight.soft_weight * measure.uncomfortable
        realign_cost = 0.0
        if path.realign:
            realign_cost = weight.realign_cost + path.turn * weight.seconds_to_metres
        value = length[c] + to_go[c] + turning_cost + margin_cost + comfort_cost + realign_cost
        if choice.chosen:
            if same[path.target]:
                change_cost = weight.n_change_cost * abs(path.N - choice.N)
            else:
                change_cost = weight.switch_cost
            value = value + change_cost
        if path.target == 0:
            value = value - weight.goal_preference
        cost[c] = value if measure.feasible else np.inf
    return cost


@functools.lru_cache(maxsize=8)
def _instants(horizon: float, count: int) -> FloatArray:
    """`count` instants from now to `horizon` (s), evenly (read-only, kept per count)."""
    instants = np.linspace(0.0, horizon, count)
    instants.flags.writeable = False
    return instants


_TIMING = np.dtype(
    [
        ("now", np.float64),
        ("seen_at", np.float64),
        ("horizon", np.float64),
        ("kappa", np.float64),
    ]
)
"""How the timed kernels see the moving obstacles: the time now, when the obstacles were seen,
the prediction horizon (s from now) and kappa of (V4)."""

_BANDS = np.dtype([("contact", np.float64), ("margin", np.float64), ("comfortable", np.float64)])
"""The clearances (m) a timed path is judged by: contact rejects it, the others cost."""

_TIMED = {"Discs": MOVING_DISC, "Timing": _TIMING, "Bands": _BANDS}


def _timing(now: float, seen_at: float, horizon: float, kappa: float) -> np.ndarray:
    """The one _TIMING record of these values."""
    return record(_TIMING, now=now, seen_at=seen_at, horizon=horizon, kappa=kappa)


@kernel("(float64[:, :, :], float64[:, :, :], Timing)", **_TIMED)
def _reached_in_time(
    points: FloatArray, ahead: FloatArray, timing: np.ndarray
) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """Per share and path (s, n), its points (n, k, 2) reached within the horizon (ahead: when,
    s from now), first (s, n, k, 2), how long after the obstacles were seen (s, n, k), and how
    many (compiled)."""
    now, seen_at, horizon = timing[0].now, timing[0].seen_at, timing[0].horizon
    shares, paths, samples = ahead.shape
    reached = np.empty((shares, paths, samples, 2))
    after = np.empty((shares, paths, samples))
    counts = np.zeros((shares, paths), dtype=np.int64)
    for s in range(shares):
        for n in range(paths):
            count = 0
            for k in range(samples):
                if ahead[s, n, k] <= horizon:  # NaN: not reached
                    reached[s, n, count, 0] = points[n, k, 0]
                    reached[s, n, count, 1] = points[n, k, 1]
                    after[s, n, count] = (now + ahead[s, n, k]) - seen_at
                    count += 1
            counts[s, n] = count
    return reached, after, counts


@kernel(f"({read_only('float64')}, Discs, Timing, float64)", **_TIMED)
def _free_until(
    instants: FloatArray, discs: np.ndarray, timing: np.ndarray, contact: float
) -> float:
    """The first of the `instants` (s from now) when a moving obstacle comes within `contact`
    of the robot standing where it is (V4, timed_clearance at the origin), inf if none does
    (compiled)."""
    after = np.empty(instants.size)
    for i in range(instants.size):
        after[i] = (timing[0].now + instants[i]) - timing[0].seen_at
    clearance = disc_clearances(
        np.zeros((instants.size, 2)), after, contact, discs, timing[0].kappa
    )
    for i in range(instants.size):
        if clearance[i] < contact:
            return float(instants[i])
    return np.inf


@kernel_step("(float64[:, :], float64[:], int64)")
def _span(
    reached: FloatArray, after: FloatArray, count: int
) -> tuple[float, float, float, float, float, float]:
    """The box (low x, high x, low y, high y) holding the first `count` points reached and the
    span of their times (low, high), NaN points left out (compiled: their clearance is NaN and
    counts nowhere)."""
    low_x = low_y = low_t = np.inf
    high_x = high_y = high_t = -np.inf
    for q in range(count):
        x, y, t = reached[q, 0], reached[q, 1], after[q]
        if math.isnan(x) or math.isnan(y):
            continue
        low_x, high_x = min(x, low_x), max(x, high_x)
        low_y, high_y = min(y, low_y), max(y, high_y)
        low_t, high_t = min(t, low_t), max(t, high_t)
    return low_x, high_x, low_y, high_y, low_t, high_t


@kernel_step("(float64[:, :], float64[:], int64, Discs, float64, float64, Discs)", **_TIMED)
def _nearby_discs(
    reached: FloatArray,
    after: FloatArray,
    count: int,
    discs: np.ndarray,
    kappa: float,
    widest: float,
    kept: np.ndarray,
) -> int:
    """Copy into `kept` the obstacles that can come within `widest` of the first `count` points
    reached, at the times they are reached; how many (compiled).

    None is kept where no point is reached at a finite time.
    """
    low_x, high_x, low_y, high_y, low_t, high_t = _span(reached, after, count)
    nearby = 0
    if not low_t <= high_t:
        return 0  # no point reached in time (or no finite time): nothing counts
    for m in range(discs.size):
        disc = discs[m]
        # the obstacle's centre over the span (linear in time, so between its ends), grown the
        # most at one end: past widest from the box, no point counts it
        start_x, end_x = disc.x + low_t * disc.vx, disc.x + high_t * disc.vx
        start_y, end_y = disc.y + low_t * disc.vy, disc.y + high_t * disc.vy
        gap_x = max(low_x - max(start_x, end_x), min(start_x, end_x) - high_x, 0.0)
        gap_y = max(low_y - max(start_y, end_y), min(start_y, end_y) - high_y, 0.0)
        grown = kappa * max(
            disc.position_sigma + max(low_t, 0.0) * disc.velocity_sigma,
            disc.position_sigma + max(high_t, 0.0) * disc.velocity_sigma,
        )
        # a margin for rounding; NaN compares false and is measured
        if not math.hypot(gap_x, gap_y) - disc.radius - grown > widest + 1e-9:
            copy = kept[nearby]
            copy.x, copy.y, copy.vx, copy.vy = disc.x, disc.y, disc.vx, disc.vy
            copy.radius = disc.radius
            copy.position_sigma, copy.velocity_sigma = disc.position_sigma, disc.velocity_sigma
            nearby += 1
    return nearby


@kernel("(float64[:, :, :], float64[:, :, :], Discs, Timing, Bands)", **_TIMED)
def _timed_measures(
    points: FloatArray,
    ahead: FloatArray,
    discs: np.ndarray,
    timing: np.ndarray,
    bands: np.ndarray,
) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """FamilyAvoidance._timed's measures per share and path (s, n), from the clearances (V4)
    to the moving obstacles at the points (n, k, 2) reached within the horizon (compiled).

    ahead (s, n, k) says when each point is reached, s from now. The measures are whether an
    obstacle comes within contact, and the shares of the points within margin and within
    comfortable. Per path, only the obstacles that can come within the widest of these
    anywhere along it are measured, up to there.
    """
    band = bands[0]
    shares, paths, samples = ahead.shape
    touching = np.zeros((shares, paths), dtype=np.bool_)
    within_margin = np.zeros((shares, paths))
    uncomfortable = np.zeros((shares, paths))
    widest = max(band.contact, band.margin, band.comfortable)
    reached, after, counts = _reached_in_time(points, ahead, timing)
    kept = np.empty(discs.size, dtype=MOVING_DISC)  # the obstacles measured for a path
    for s in range(shares):
        for n in range(paths):
            count = counts[s, n]
            nearby = _nearby_discs(
                reached[s, n], after[s, n], count, discs, timing[0].kappa, widest, kept
            )
            if nearby == 0:
                continue
            clearance = disc_clearances(
                reached[s, n, :count], after[s, n, :count], widest, kept[:nearby], timing[0].kappa
            )
            near = close = 0
            for q in range(count):
                touching[s, n] = touching[s, n] or clearance[q] < band.contact
                near += clearance[q] < band.margin
                close += clearance[q] < band.comfortable
            within_margin[s, n] = near / samples
            uncomfortable[s, n] = close / samples
    return touching, within_margin, uncomfortable


@kernel("(float64[:, :, :], float64[:, :, :], Discs, Timing)", **_TIMED)
def _timed_closest(
    points: FloatArray, ahead: FloatArray, discs: np.ndarray, timing: np.ndarray
) -> FloatArray:
    """Per share and path (s, n), the closest the moving obstacles come (V4, timed_clearance)
    to its points (n, k, 2) reached within the horizon (ahead: when, s from now), inf if none
    is, NaN as numpy's min keeps it (compiled)."""
    shares, paths = ahead.shape[:2]
    closest = np.full((shares, paths), np.inf)
    reached, after, counts = _reached_in_time(points, ahead, timing)
    for s in range(shares):
        for n in range(paths):
            count = counts[s, n]
            clearance = disc_clearances(
                reached[s, n, :count], after[s, n, :count], np.inf, discs, timing[0].kappa
            )
            for q in range(count):
                if not clearance[q] >= closest[s, n]:  # smaller, or NaN (which stays)
                    closest[s, n] = clearance[q]
                    if math.isnan(clearance[q]):
                        break
    return closest


@kernel("(float64[:, :, :], float64[:, :, :], float64, float64[:, :], float64[:, :], float64)")
def _meets_on_the_right(
    points: FloatArray,
    times: FloatArray,
    seen_at: float,
    centres: FloatArray,
    velocities: FloatArray,
    encounter_distance: float,
) -> FloatArray:
    """FamilyAvoidance._wrong_side over paths (n, k, 2) timed (s, n, k), the obstacles in the
    robot frame (compiled).

    Per obstacle, share and path, the encounter is at the path's point nearest to the obstacle
    then: the first of them, NaN first as numpy's argmin takes it.
    """
    shares, paths, samples = times.shape
    wrong = np.zeros((shares, paths))
    gaps = np.empty(samples)  # each point's distance to where the obstacle is seen
    for m in range(centres.shape[0]):
        if centres[m, 0] * velocities[m, 0] + centres[m, 1] * velocities[m, 1] >= 0.0:
            continue  # not closing on the robot: no encounter
        speed = math.hypot(velocities[m, 0], velocities[m, 1])
        for n in range(paths):
            for k in range(samples):
                gap_x, gap_y = centres[m, 0] - points[n, k, 0], centres[m, 1] - points[n, k, 1]
                gaps[k] = math.hypot(gap_x, gap_y)
            for s in range(shares):
                # no encounter where every point stays farther from where the obstacle is seen
                # than the obstacle can come by the time the robot is there (with a margin for
                # rounding; NaN compares false and is worked out)
                apart = np.inf
                for k in range(samples):
                    apart = min(apart, gaps[k] - abs(times[s, n, k] - seen_at) * speed)
                if apart > encounter_distance + 1e-6:
                    continue
                nearest, closest = 0, np.inf
                where_x = where_y = 0.0
                for k in range(samples):
                    ahead = times[s, n, k] - seen_at
                    dx = centres[m, 0] + ahead * velocities[m, 0] - points[n, k, 0]
                    dy = centres[m, 1] + ahead * velocities[m, 1] - points[n, k, 1]
                    distance = math.hypot(dx, dy)
                    if distance < closest or math.isnan(distance):
                        nearest, closest, where_x, where_y = k, distance, dx, dy
                        if math.isnan(distance):
                            break
                if not closest < encounter_distance:
                    continue
                j = min(nearest, samples - 2)
                move_x = points[n, j + 1, 0] - points[n, j, 0]
                move_y = points[n, j + 1, 1] - points[n, j, 1]
                if move_x * where_y - move_y * where_x < 0.0:
                    wrong[s, n] = 1.0
    return wrong


__all__ = [
    "CandidateFamily",
    "FamilyAvoidance",
    "FamilyTunables",
    "free_ray_lengths",
    "sector_minima",
    "surface_clearance",
]
