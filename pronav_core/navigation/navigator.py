"""The navigator: proportional navigation (19)(23) with heading regulation and laser avoidance.

One object with a pure step (the Controller protocol of `pronav_core.types`): an Observation in
(time, pose and velocity in the odometry frame, goal, laser scan), a StepResult out (command,
state, predicted plan, subgoal, diagnostics). The controller node, the bag replay and the
benchmarks all drive this very object.

Scan rate and control rate. What a scan says is worked out once per scan, by `observe_scan` as
the scan arrives, at the pose it was taken from: its obstacles, and the avoidance's choice of
target and (N, a) from them. The steps that follow only apply the law and the safety layer,
which sees the scan's points from the robot's pose at the step. So an odometry message is
answered without the avoidance's work in its way, and no step reads an old scan as if it were
taken where the robot is now. A step whose scan was not observed observes it first, at its own
pose.

The law. With sigma the line-of-sight (LOS) angle robot -> target, tracked continuously, the
robot holds theta = N sigma + a (19) by turning at

    w = N sigma' + k_theta * wrap(N sigma + a - theta)                                 (23)+

where sigma' comes from (18), r sigma' = vG_perp - v sin(theta - sigma). It takes the *measured*
speed v and, for a moving goal, the estimated goal velocity across the LOS (so a goal that moves
is intercepted, as PN was made for). The second term is our feedback. (23) alone only keeps
theta - N sigma constant, so slip, saturation of w and acceleration limits would leave a
permanent offset. The feedback pulls the heading back to the law at rate k_theta
(`heading_gain`). With k_theta = 0 it is the paper's law exactly.

The deviation angle. In the paper sigma is measured in a fixed frame, so the same (N, a) bends
differently depending on where the goal lies in that frame. N = 3, a = 0 with the goal at 90 deg
makes the robot head straight away from it. With `los_reference = "start"` (default) the angles
are measured from the LOS at the moment the law starts. The robot then starts at heading
sigma0 + a (a is the initial deviation from the LOS; a = 0 is a straight path for every N), and
the paper's deviation angle is a - (N - 1) sigma0. `los_reference = "odom"` uses the paper's
convention literally (the odometry x axis), which reproduces the paper's figures.

Heading regulation (35)(ii). The law is applied only once theta = N sigma + a holds within
`heading_tolerance`. Before, the robot turns in place (ALIGNING) until the error is below half
the tolerance: at a new goal, after the safety layer turned the robot, or when the heading has
drifted by more than twice the tolerance. A singular start, where the law's heading points away
from the goal (M sigma0 + a = pi, the unstable equilibrium of (44)), is replaced by the heading
straight at the target ((35)(i) with a = -(N - 1) sigma0).

Speeds. v = linear_speed, slowed in three ways. (i) Near the goal, so that it can stop there
(v <= sqrt(2 a_max (r - tol / 2))). (ii) When w saturates: v is scaled by w_max / |w| so the
curvature, and therefore the path (42), is kept. (iii) By the clearance ahead and the share of
the cruise speed the avoidance chose against moving obstacles. v and w are then limited in
magnitude and in acceleration.

Obstacles. A scan's round objects are followed from scan to scan (`tracking`: constant-velocity
Kalman tracks, static or moving; with `moving_obstacles`). What moves (the moving tracks, and
the fast ones not yet classified) is avoided where it will be ((V1)-(V4) of `moving`). What
stands still is the scan without the moving tracks' returns, so moving obstacles leave no trail
in the navigation function's memory. `scan_processing` turns it into circles: valid beams ->
points -> clusters -> enclosing circles inflated by robot_radius + safety_margin (Section 6.1).

Avoidance (`avoidance_mode`): `paper` (`avoidance`) is Section 6.3 as written, its cone of
collision taken in a moving obstacle's frame. `family` (`family`) predicts closed-form paths (42)
toward many targets, times them against the moving obstacles and picks the cheapest free one
(or waits), ranked by a navigation function of the scans. Both switch continuously by (54).

A safety layer (`safety`) has the last word (passive safety). A command is sent only if the
base, reaching it within its limits and then braking at them, stops short of every return and
of the moving obstacles where they will be. Otherwise it brakes at its limits, and at rest
turns toward free space.

A base that answers late (`command_latency`): the pose and the speed the base will have when it
acts on the command chosen now are predicted from the commands already sent. The whole step
(law, avoidance, safety) is worked out for them.

States: IDLE (no goal), ALIGNING, TRACKING, AVOIDING, REACHED, FAILED (no progress within
`progress_timeout`; the robot is stopped until a new goal). STALE belongs to the node.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np

from pronav_core.angles import TWO_PI
from pronav_core.navigation.avoidance import (
    Avoidance,
    AvoidanceContext,
    Guidance,
    PaperAvoidance,
    PaperTunables,
)
from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.evasion import EvasionTunables, evade, every_track
from pronav_core.navigation.family import FamilyAvoidance, FamilyTunables
from pronav_core.navigation.guidance import LawParameters, los_rate, predicted_path, wrap
from pronav_core.navigation.moving import MovingObstacles
from pronav_core.navigation.safety import (
    SafetyTunables,
    SafetyVerdict,
    Surroundings,
    TrackGuard,
    plausible,
    safe_command,
)
from pronav_core.navigation.scan_processing import ScanObstacles, scan_obstacles
from pronav_core.navigation.tracking import ObstacleTracker, TrackedObstacles, TrackerConfig
from pronav_core.navigation.tunables import tunable
from pronav_core.paper.closed_form import arrival_constant, path_length
from pronav_core.paper.kinematics import integrate_unicycle
from pronav_core.paper.law import facing_deviation
from pronav_core.types import (
    STOP,
    Command,
    FloatArray,
    Goal,
    NavState,
    Observation,
    Pose2D,
    Scan,
    StepResult,
    Velocity,
)


@dataclass(frozen=True)
class NavigatorTunables:
    """The navigator's design constants, part by part: not ROS parameters (they set how the
    navigator works, not a robot's geometry or limits, which are NavigatorConfig's).

    docs/controller.md lists them; test/unit/test_tunables_pinned.py changes each one a little
    and checks that some reference run notices (or says why none can).
    """

    family: FamilyTunables = field(default_factory=FamilyTunables)
    paper: PaperTunables = field(default_factory=PaperTunables)
    safety: SafetyTunables = field(default_factory=SafetyTunables)
    evasion: EvasionTunables = field(default_factory=EvasionTunables)
    tracking: TrackerConfig = field(default_factory=TrackerConfig)
    goal_velocity_memory: float = tunable(
        0.5, "s: a moving goal's velocity estimate older than this is dropped (the goal stopped)."
    )
    max_control_period: float = tunable(
        0.25,
        "s: a control period longer than this (a pause, a replay gap) is not integrated by the "
        "acceleration limits.",
    )
    singular_margin: float = tunable(
        0.2, "rad: |M sigma0 + a - pi| below this is a singular start, the law heading away (44)."
    )
    fast_track_speed: float = tunable(
        0.6,
        "m/s: a track not yet classified moving is avoided where it will be when it is faster "
        "than this by fast_track_sigmas of its speed's uncertainty.",
    )
    fast_track_sigmas: float = tunable(2.0, "Standard deviations of that margin.")
    arrival_max_constant: float = tunable(
        6.0, "Largest N of a law chosen so that its path (42) arrives with the goal's heading."
    )
    arrival_max_offset: float = tunable(
        0.5 * math.pi,
        "rad: largest |theta - sigma| of such a law; beyond pi / 2 its path first moves away.",
    )


_NO_TRACKS = np.empty((0, 6))
_NO_TRACKS.flags.writeable = False


@dataclass(frozen=True)
class _ScanView:
    """A scan's share of the work: what stands still (its obstacles), what moves (the moving
    tracks, odometry frame) and, when a law was in force for the goal, the avoidance's guidance
    from them (None: the next step guides)."""

    scan: Scan
    obstacles: ScanObstacles
    moving: MovingObstacles
    tracks: TrackedObstacles | None
    guidance: Guidance | None
    track_rows: FloatArray = field(default_factory=lambda: _NO_TRACKS)
    """The tracks as StepResult.obstacles rows (read-only: every step of this scan shares them)."""
    guarded: MovingObstacles | None = None
    """What the safety layer predicts: the moving tracks and those that may move (None: the
    moving ones)."""

    def guided(self, guidance: Guidance) -> _ScanView:
        """This view with the avoidance's guidance from it (built directly: dataclasses.replace
        costs more than the step's law)."""
        return _ScanView(
            self.scan,
            self.obstacles,
            self.moving,
            self.tracks,
            guidance,
            self.track_rows,
            self.guarded,
        )


@dataclass
class _GoalTrack:
    """The goal being pursued, its estimated velocity and the progress made toward it."""

    goal: Goal
    velocity: tuple[float, float] = (0.0, 0.0)
    changed_at: float = 0.0
    best_range: float = math.inf
    progress_at: float = 0.0
    arrived: bool = False
    """Within goal_tolerance (kept within twice it): only the goal's heading is left."""


def make_avoidance(config: NavigatorConfig, tunables: NavigatorTunables) -> Avoidance:
    """The avoidance of `config.avoidance_mode`."""
    if config.avoidance_mode == "paper":
        return PaperAvoidance(config, tunables.paper)
    return FamilyAvoidance(config, tunables.family)


ARRIVAL_EVENT = "arriving with the goal's heading"
"""The diagnostics' event while the law in force arrives with the goal's heading."""

FINAL_HEADING_EVENT = "turning to the goal's heading"
"""The diagnostics' event while the robot turns in place to the goal's heading."""

DRIVE_SUBSTEP = 0.02
"""s: the pieces in which the latency's prediction integrates the base's ramps."""


def _drive(
    x: float,
    y: float,
    yaw: float,
    v: float,
    w: float,
    command: Command,
    duration: float,
    config: NavigatorConfig,
) -> tuple[float, float, float, float, float]:
    """The base following `command` for `duration` from (x, y, yaw) at (v, w): its speeds
    move toward it within max_linear_accel and max_angular_accel, the pose follows (1)."""
    pieces = max(1, math.ceil(duration / DRIVE_SUBSTEP))
    step = duration / pieces
    dv, dw = config.max_linear_accel * step, config.max_angular_accel * step
    for _ in range(pieces):
        v_next = v + min(max(command.v - v, -dv), dv)
        w_next = w + min(max(command.w - w, -dw), dw)
        x_, y_, yaw_ = integrate_unicycle(x, y, yaw, 0.5 * (v + v_next), 0.5 * (w + w_next), step)
        x, y, yaw, v, w = float(x_), float(y_), float(yaw_), v_next, w_next
    return x, y, yaw, v, w


def _track_rows(tracks: TrackedObstacles) -> FloatArray:
    """The tracks as StepResult.obstacles rows: x, y, vx, vy, radius, moving (1 or 0);
    read-only."""
    rows = np.empty((tracks.radii.size, 6))
    rows[:, :2], rows[:, 2:4], rows[:, 4], rows[:, 5] = (
        tracks.positions,
        tracks.velocities,
        tracks.radii,
        tracks.moving,
    )
    rows.flags.writeable = False
    return rows


def _finite(observation: Observation) -> bool:
    """Whether pose, velocity and goal are all finite numbers."""
    pose, velocity, goal = observation.pose, observation.velocity, observation.goal
    isfinite = math.isfinite
    return (
        isfinite(observation.time)
        and isfinite(pose.x)
        and isfinite(pose.y)
        and isfinite(pose.yaw)
        and isfinite(velocity.v)
        and isfinite(velocity.w)
        and (
            goal is None
            or (isfinite(goal.x) and isfinite(goal.y) and (goal.yaw is None or isfinite(goal.yaw)))
        )
    )


class Navigator:
    """Proportional navigation to a goal with laser avoidance: the Controller protocol."""

    def __init__(
        self, config: NavigatorConfig | None = None, tunables: NavigatorTunables | None = None
    ) -> None:
        self.config = config if config is not None else NavigatorConfig()
        self.tunables = tunables if tunables is not None else NavigatorTunables()
        self._avoidance = make_avoidance(self.config, self.tunables)
        self._tracker = ObstacleTracker(self.tunables.tracking)
        self._guard = TrackGuard(self.tunables.safety)
        self.reset()

    def reset(self) -> None:
        """Forget the goal, the law's parameters and every internal state."""
        self._track: _GoalTrack | None = None
        self._state = NavState.IDLE
        self._law: LawParameters | None = None  # (N, a) in the odometry frame, the target
        self._law_to_goal = True
        self._aligning = False
        self._last_time: float | None = None
        self._last_command = STOP
        self._sent: deque[tuple[float, Command]] = deque()
        self._now: float | None = None
        self._scan_view: _ScanView | None = None
        self._evasive: float | None = None  # the heading the last step evaded to (odometry)
        self._avoidance.reset()
        self._tracker.reset()
        self._guard.reset()

    # ------------------------------------------------------------------ observe_scan
    def observe_scan(self, observation: Observation) -> None:
        """A new scan, `observation.pose` the pose it was taken from: what stands still and what
        moves in it now and, with a law in force for this goal, the avoidance's choice of law
        (module doc)."""
        scan = observation.scan
        if scan is None or not _finite(observation):
            return
        view = self._see(scan, observation.pose, observation.time)
        track, law = self._track, self._law
        if (
            track is not None
            and law is not None
            and observation.goal == track.goal
            and self._state not in (NavState.FAILED, NavState.REACHED)
        ):
            if self._law_to_goal:
                law.target = track.goal
            guidance = self._guide(observation, law, track.goal, view.obstacles, view.moving)
            view = view.guided(guidance)
        self._scan_view = view

    def _see(self, scan: Scan, pose: Pose2D, time: float) -> _ScanView:
        """The scan's moving tracks (when moving_obstacles is on) and its still obstacles."""
        if not self.config.moving_obstacles:
            return _ScanView(
                scan,
                scan_obstacles(scan, pose, self.config),
                MovingObstacles.none(time),
                None,
                None,
            )
        tracks = self._tracker.update(scan, pose, time)
        obstacles = scan_obstacles(scan, pose, self.config, tracks.moving_beams)
        moving = MovingObstacles.of_tracks(
            tracks, self.tunables.fast_track_speed, self.tunables.fast_track_sigmas
        )
        guarded = self._guard.update(tracks, scan, pose)
        return _ScanView(scan, obstacles, moving, tracks, None, _track_rows(tracks), guarded)

    # ------------------------------------------------------------------ step
    def step(self, observation: Observation) -> StepResult:
        """One control step: the command, the state, the predicted path (42) and diagnostics."""
        if not _finite(observation):
            return self._stopped(self._state, event="non-finite observation")
        velocity = observation.velocity
        measured = plausible(Command(velocity.v, velocity.w), self.config)
        if (measured.v, measured.w) != (velocity.v, velocity.w):
            observation = replace(observation, velocity=Velocity(measured.v, measured.w))
        dt = self._control_period(observation.time)
        self._now = observation.time
        if observation.goal is None:
            self._track = None
            self._state = NavState.IDLE
            return self._stopped(NavState.IDLE)
        track = self._update_goal(observation)
        pose = observation.pose
        goal_range = math.hypot(track.goal.x - pose.x, track.goal.y - pose.y)
        ended = self._goal_ended(track, goal_range, observation.time)
        if ended is NavState.REACHED:
            heading_error = self._goal_heading_error(track.goal, pose.yaw)
            if heading_error is not None:
                return self._turn_to_goal_heading(observation, heading_error, goal_range, dt)
        if ended is not None:
            return self._stopped(ended, goal_range)
        started = self._law is None
        ahead = self._ahead(observation)
        guidance, view = self._step_guidance(ahead, track.goal)
        return self._command(ahead, guidance, view, goal_range, dt, started or guidance.realign)

    def _ahead(self, observation: Observation) -> Observation:
        """The observation command_latency later: where the base will be, and how fast, when it
        acts on the command chosen now.

        Until then it drives the commands already sent: the one it follows now, then each
        queued one from its own time (the measured velocity while none is known). It reaches
        each within the acceleration limits from the measured velocity, the unicycle (1) along
        each piece.
        """
        config = self.config
        latency, now = config.command_latency, observation.time
        if latency <= 0.0:
            return observation
        while len(self._sent) > 1 and self._sent[1][0] + latency <= now:
            self._sent.popleft()  # the base follows the newest command already in force
        pose, velocity = observation.pose, observation.velocity
        x, y, yaw, v, w = pose.x, pose.y, pose.yaw, velocity.v, velocity.w
        pieces = [(sent + latency, command) for sent, command in self._sent]
        if not pieces or pieces[0][0] > now:  # nothing it follows is known: it holds its speed
            pieces.insert(0, (now, Command(v, w)))
        for index, (start, command) in enumerate(pieces):
            end = pieces[index + 1][0] if index + 1 < len(pieces) else now + latency
            duration = end - max(start, now)
            if duration > 0.0:
                x, y, yaw, v, w = _drive(x, y, yaw, v, w, command, duration, config)
        ahead = Pose2D(x, y, yaw)
        return replace(observation, time=now + latency, pose=ahead, velocity=Velocity(v, w))

    def _goal_ended(self, track: _GoalTrack, goal_range: float, time: float) -> NavState | None:
        """REACHED (within goal_tolerance; kept within twice it), FAILED (no progress within
        progress_timeout, or failed before), or None while the goal is pursued. REACHED here is
        the position's: the goal's heading may still be to turn to (`step`)."""
        config = self.config
        if self._state is NavState.FAILED:
            return NavState.FAILED
        if goal_range <= config.goal_tolerance:
            track.arrived = True
            return NavState.REACHED
        if track.arrived and goal_range <= 2.0 * config.goal_tolerance:
            return NavState.REACHED
        track.arrived = False
        if goal_range < track.best_range - config.progress_distance or not math.isfinite(
            track.best_range
        ):
            track.best_range = goal_range
            track.progress_at = time
        elif time - track.progress_at > config.progress_timeout:
            return NavState.FAILED
        return None

    def _goal_heading_error(self, goal: Goal, yaw: float) -> float | None:
        """wrap(goal heading - yaw) while it is to be turned to: beyond goal_yaw_tolerance (twice
        it once REACHED), None without a heading to reach."""
        config = self.config
        if goal.yaw is None or not config.uses_goal_heading:
            return None
        error = wrap(goal.yaw - yaw)
        limit = config.goal_yaw_tolerance
        if self._state is NavState.REACHED:
            limit = min(2.0 * limit, math.pi)
        return error if abs(error) > limit else None

    def _turn_to_goal_heading(
        self, observation: Observation, heading_error: float, goal_range: float, dt: float
    ) -> StepResult:
        """At the goal's position, the turn in place to its heading (ALIGNING): as fast as it can
        stop on the heading within max_angular_accel, at least 0.3 max_angular_speed; the speed
        brakes within the limits, the safety layer has the last word."""
        config = self.config
        stopping = math.sqrt(2.0 * config.max_angular_accel * abs(heading_error))
        turn = min(
            config.max_angular_speed,
            stopping,
            max(config.heading_gain * abs(heading_error), 0.3 * config.max_angular_speed),
        )
        wanted = Command(0.0, math.copysign(turn, heading_error))
        view = self._scan_view
        verdict = self._safe(observation, self._limited(wanted, dt), view, dt)
        self._last_command = verdict.command
        self._record(verdict.command)
        self._aligning = False
        self._law = None  # a law that starts again (the goal moved off) starts from here
        self._state = NavState.ALIGNING
        diagnostics: dict[str, float | str] = {
            "range": goal_range,
            "goal_heading_error": heading_error,
            "mode": config.avoidance_mode,
            "event": FINAL_HEADING_EVENT,
            "safety": self._safety_event(verdict),
        }
        rows = _NO_TRACKS if view is None else view.track_rows
        return StepResult(verdict.command, self._state, np.empty((0, 2)), None, diagnostics, rows)

    def _arrival(self, law: LawParameters, pose: Pose2D, offset: float | None) -> bool:
        """Make `law` toward the goal arrive with the goal's heading, where the closed form
        allows (Section 5: the heading at the goal is the final LOS angle).

        It allows an N within [2, arrival_max_constant] and |theta - sigma| within
        arrival_max_offset. Its path (42) must be no slower (at linear_speed, turns at
        max_angular_speed) than the straight line to the goal with turns in place to it and,
        there, to the heading.

        offset None keeps the law's heading (54); a number is the robot's theta - sigma, the
        law's taken as near it as those bounds allow (at the law's start, the robot turning
        first). Returns whether (N, a) changed.
        """
        goal, config, tunables = law.target, self.config, self.tunables
        if goal.yaw is None or not config.uses_goal_heading:
            return False
        sigma = law.track_sigma(pose.x, pose.y)
        if self._arrives_with_heading(law):
            return False
        turn = wrap(goal.yaw - sigma)
        if abs(turn) < 1e-6:
            return False
        highest = min(
            tunables.arrival_max_offset, (tunables.arrival_max_constant - 1.0) * abs(turn)
        )
        lowest = abs(turn)  # M >= 1: the turn rate N sigma' stays bounded at the goal
        if lowest > highest:
            return False
        current = wrap(law.heading() - sigma) if offset is None else offset
        size = min(max(-math.copysign(1.0, turn) * current, lowest), highest)
        chosen = -math.copysign(size, turn)
        if offset is None and chosen != current:
            return False  # (54): the heading stays
        N = float(arrival_constant(sigma, chosen, goal.yaw))
        if not math.isfinite(N):
            return False
        a = chosen - (N - 1.0) * sigma
        # no slower than the straight line with a turn in place at either end
        r = math.hypot(goal.x - pose.x, goal.y - pose.y)
        v, w = config.linear_speed, config.max_angular_speed
        arc = float(path_length(r, sigma, N, a)) / v + abs(chosen - current) / w
        if arc > r / v + (abs(current) + abs(turn)) / w:
            return False
        law.N, law.a = N, a
        return True

    def _step_guidance(
        self, observation: Observation, goal: Goal
    ) -> tuple[Guidance, _ScanView | None]:
        """The guidance this step follows and the scan's view it sees: the scan's own when it
        was observed with this law in force, else worked out now (a new law, or a scan not
        observed)."""
        pose = observation.pose
        law = self._law
        started = law is None
        if law is None:
            law = self._start_law(pose.x, pose.y, goal)
            self._arrival(law, pose, wrap(pose.yaw - law.sigma))
        elif self._law_to_goal:
            law.target = goal
        view = self._scan_view
        if (
            not started
            and view is not None
            and view.scan is observation.scan
            and view.guidance is not None
        ):
            law.track_sigma(pose.x, pose.y)
            return view.guidance, view
        if observation.scan is None:
            return self._guide(observation, law, goal, None, MovingObstacles.none()), None
        if view is None or view.scan is not observation.scan:
            view = self._see(observation.scan, pose, observation.time)
        guidance = self._guide(observation, law, goal, view.obstacles, view.moving)
        self._scan_view = view = view.guided(guidance)
        return guidance, view

    def _guide(
        self,
        observation: Observation,
        law: LawParameters,
        goal: Goal,
        obstacles: ScanObstacles | None,
        moving: MovingObstacles,
    ) -> Guidance:
        """The avoidance's guidance at the observation's pose; its law becomes the law in force.

        A law that would head away from its target (a singular start of (44)) is replaced by
        the one facing it, and the guidance's predicted path with it. Toward a goal with a
        heading, a law whose path (42) arrives with it is kept while that path is clear of the
        scan's circles and nothing moves. The avoidance's law to the goal is made to arrive
        with it where (54) allows (`_arrival`).
        """
        pose = observation.pose
        law.track_sigma(pose.x, pose.y)
        if (
            law.target == goal
            and not len(moving)
            and self._arrives_with_heading(law)
            and self._clear(law, pose, obstacles)
        ):
            self._law, self._law_to_goal = law, True
            return Guidance(law, avoiding=False, diagnostics={"event": ARRIVAL_EVENT})
        guidance = self._avoidance.guide(
            AvoidanceContext(
                pose=pose,
                velocity=observation.velocity,
                goal=goal,
                law=law,
                obstacles=obstacles,
                time=observation.time,
                moving=moving,
            )
        )
        if guidance.law.is_singular(self.tunables.singular_margin):
            facing = self._start_law(pose.x, pose.y, guidance.law.target, facing=True)
            guidance = replace(guidance, law=facing, plan=None)
        if not guidance.avoiding and guidance.law.target == goal and goal.yaw is not None:
            arriving = replace(guidance.law)
            if self._arrival(arriving, pose, None) and self._clear(arriving, pose, obstacles):
                diagnostics = {**guidance.diagnostics, "event": ARRIVAL_EVENT}
                guidance = replace(guidance, law=arriving, plan=None, diagnostics=diagnostics)
        self._law = guidance.law
        self._law_to_goal = not guidance.avoiding
        return guidance

    def _arrives_with_heading(self, law: LawParameters) -> bool:
        """Whether the law's path (42) from its last sigma arrives within half the
        goal_yaw_tolerance of its target's heading (N > 1; the heading at the goal is the final
        LOS angle, Section 5)."""
        goal, config = law.target, self.config
        M = law.N - 1.0
        if goal.yaw is None or not config.uses_goal_heading or M <= 0.0:
            return False
        n = math.floor((M * law.sigma + law.a + math.pi) / TWO_PI)
        final = (TWO_PI * n - law.a) / M  # closed_form.final_los_angle on floats
        return abs(wrap(final - goal.yaw)) <= 0.5 * config.goal_yaw_tolerance

    def _clear(self, law: LawParameters, pose: Pose2D, obstacles: ScanObstacles | None) -> bool:
        """Whether the law's path (42) from here stays out of the scan's inflated circles."""
        path = predicted_path(pose.x, pose.y, law, self.config.path_samples)
        if path.size == 0:
            return False
        if obstacles is None or obstacles.radii.size == 0:
            return True
        gaps = np.hypot(*(path[:, None, :] - obstacles.centres[None, :, :]).transpose(2, 0, 1))
        return bool(np.all(gaps > obstacles.radii[None, :]))

    # ------------------------------------------------------------- internals
    def _control_period(self, time: float) -> float:
        last, self._last_time = self._last_time, time
        if last is None:
            return 0.0
        return min(max(time - last, 0.0), self.tunables.max_control_period)

    def _update_goal(self, observation: Observation) -> _GoalTrack:
        """Preempt on a new goal, estimate the velocity of a goal that moves (interception)."""
        goal = observation.goal
        assert goal is not None
        track = self._track
        if track is None or math.hypot(goal.x - track.goal.x, goal.y - track.goal.y) > (
            self.config.goal_jump_distance
        ):
            self._track = _GoalTrack(
                goal, changed_at=observation.time, progress_at=observation.time
            )
            self._law = None
            self._aligning = False
            self._state = NavState.TRACKING
            self._avoidance.reset()
            return self._track
        if goal != track.goal:
            elapsed = observation.time - track.changed_at
            if elapsed > 0.0:
                track.velocity = (
                    (goal.x - track.goal.x) / elapsed,
                    (goal.y - track.goal.y) / elapsed,
                )
            track.goal = goal
            track.changed_at = observation.time
            track.arrived = False
            if self._state is NavState.REACHED:
                self._state = NavState.TRACKING
        elif observation.time - track.changed_at > self.tunables.goal_velocity_memory:
            track.velocity = (0.0, 0.0)
        return track

    def _start_law(self, x: float, y: float, target: Goal, facing: bool = False) -> LawParameters:
        """(N, a) in the odometry frame at the law's start (35).

        los_reference 'start': a_paper = a - (N - 1) sigma0; 'odom': a as given, sigma0 in
        [0, 2 pi) as the paper measures it. A singular start, or `facing`, gives the heading
        straight at the target instead ((35)(i) with theta0 = sigma0).
        """
        config = self.config
        N = config.navigation_constant
        sigma0 = math.atan2(target.y - y, target.x - x)
        if config.los_reference == "odom":
            sigma0 = sigma0 % (2.0 * math.pi)
            a = config.deviation_angle
        else:
            a = config.deviation_angle + float(facing_deviation(sigma0, N))
        law = LawParameters(N=N, a=a, target=target, sigma=sigma0)
        if facing or law.is_singular(self.tunables.singular_margin):
            law.a = float(facing_deviation(sigma0, N))
        return law

    def _command(
        self,
        observation: Observation,
        guidance: Guidance,
        view: _ScanView | None,
        goal_range: float,
        dt: float,
        law_started: bool,
    ) -> StepResult:
        """The law's command with regulation, limits and the safety layer's last word."""
        law, pose = guidance.law, observation.pose
        heading_error = wrap(law.heading() - pose.yaw)
        self._update_aligning(heading_error, law_started)
        wanted = (
            self._turn_in_place(heading_error)
            if self._aligning
            else self._law_command(observation, guidance, heading_error, goal_range)
        )
        verdict = self._safe(observation, self._limited(wanted, dt), view, dt)
        if verdict.stopped:
            # re-anchor the law at the heading the robot turns to (35)(i), so that it does not
            # regulate back into the obstacle once it is free
            law.a += wrap(pose.yaw - law.heading())
            self._aligning = False
        self._last_command = verdict.command
        self._record(verdict.command)
        if self._aligning:
            self._state = NavState.ALIGNING
        elif guidance.avoiding or verdict.stopped:
            self._state = NavState.AVOIDING
        else:
            self._state = NavState.TRACKING
        return self._result(observation, guidance, verdict, view, heading_error, goal_range)

    def _safe(
        self, observation: Observation, command: Command, view: _ScanView | None, dt: float
    ) -> SafetyVerdict:
        """The safety layer on the scan's still returns and moving obstacles, seen from here,
        and active evasion after it (`pronav_core.navigation.evasion`)."""
        previous, self._evasive = self._evasive, None
        if view is None:
            return SafetyVerdict(command, False, False)
        pose, obstacles = observation.pose, view.obstacles
        velocity = observation.velocity
        measured = Command(velocity.v, velocity.w)
        surroundings = Surroundings(
            obstacles.points_from(pose),
            obstacles.fov_from(pose),
            obstacles.range_max,
            (view.moving if view.guarded is None else view.guarded).seen_from(pose),
            observation.time,
        )
        verdict = safe_command(
            command, measured, surroundings, self.config, dt, self.tunables.safety
        )
        if len(surroundings.moving) == 0 or not self.tunables.evasion.enabled:
            return verdict
        goal = observation.goal
        toward = 0.0 if goal is None else math.atan2(goal.y - pose.y, goal.x - pose.x) - pose.yaw
        if view.tracks is not None:  # evading, it comes no closer to a person standing either
            surroundings = replace(surroundings, moving=every_track(view.tracks).seen_from(pose))
        evasion = evade(
            verdict,
            measured,
            surroundings,
            self.config,
            dt,
            toward,
            self.tunables.safety,
            self.tunables.evasion,
            None if previous is None else wrap(previous - pose.yaw),
            view.moving.seen_from(pose),  # the tracks sure to move: not a still one's noise
        )
        if evasion.direction is not None:
            self._evasive = pose.yaw + evasion.direction
        return evasion.verdict

    def _safety_event(self, verdict: SafetyVerdict) -> str:
        """The safety layer's word on this step: evade, stop, limit or nothing."""
        if self._evasive is not None:
            return "evade"
        return "stop" if verdict.stopped else "limit" if verdict.limited else ""

    def _update_aligning(self, heading_error: float, law_started: bool) -> None:
        """Regulation (35)(ii): turn in place once the heading is off the law's by more than
        heading_tolerance (twice it while the law runs), until within half of it."""
        config = self.config
        limit = config.heading_tolerance if law_started else 2.0 * config.heading_tolerance
        if abs(heading_error) > limit:
            self._aligning = True
        elif self._aligning and abs(heading_error) < 0.5 * config.heading_tolerance:
            self._aligning = False

    def _turn_in_place(self, heading_error: float) -> Command:
        """The turn toward the law's heading, at least 0.3 max_angular_speed."""
        config = self.config
        turn = max(abs(config.heading_gain * heading_error), 0.3 * config.max_angular_speed)
        return Command(0.0, math.copysign(turn, heading_error))

    def _law_command(
        self, observation: Observation, guidance: Guidance, heading_error: float, goal_range: float
    ) -> Command:
        """(23) with the heading feedback, w = N sigma' + k_theta (N sigma + a - theta).

        The speed is the cruise speed scaled by the guidance, slowed to stop at the goal and to
        keep the curvature when w saturates (module doc).
        """
        config, law = self.config, guidance.law
        pose, velocity = observation.pose, observation.velocity
        moving = self._track.velocity if self._track and not guidance.avoiding else (0.0, 0.0)
        sigma_rate = los_rate(pose.x, pose.y, pose.yaw, velocity.v, law.target, moving)
        w = law.N * sigma_rate + config.heading_gain * heading_error
        v = config.linear_speed * guidance.speed_factor
        braking = math.sqrt(
            2.0 * config.max_linear_accel * max(goal_range - 0.5 * config.goal_tolerance, 0.0)
        )
        v = min(v, max(braking, config.min_linear_speed))
        if abs(w) > config.max_angular_speed:
            v *= config.max_angular_speed / abs(w)
        return Command(v, w)

    def _result(
        self,
        observation: Observation,
        guidance: Guidance,
        verdict: SafetyVerdict,
        view: _ScanView | None,
        heading_error: float,
        goal_range: float,
    ) -> StepResult:
        """The step's result: the command, the state, the plan (the guidance's predicted path,
        or the law's from here once the safety layer stopped it), the tracked obstacles and the
        diagnostics."""
        config, law, pose = self.config, guidance.law, observation.pose
        target_range = math.hypot(law.target.x - pose.x, law.target.y - pose.y)
        tracks = None if view is None else view.tracks
        rows = _NO_TRACKS if view is None else view.track_rows
        diagnostics: dict[str, float | str] = {
            "N": law.N,
            "a": law.a,
            "range": goal_range,
            "target_range": target_range,
            "los_angle": law.sigma,
            "heading_error": heading_error,
            "mode": config.avoidance_mode,
            "safety": self._safety_event(verdict),
            "tracks": float(0 if tracks is None else tracks.ids.size),
            "moving": float(0 if view is None else len(view.moving)),
            **guidance.diagnostics,
        }
        plan = (
            guidance.plan
            if guidance.plan is not None and not verdict.stopped
            else predicted_path(pose.x, pose.y, law, config.path_samples)
        )
        subgoal = law.target if guidance.avoiding else None
        return StepResult(verdict.command, self._state, plan, subgoal, diagnostics, rows)

    def _record(self, command: Command) -> None:
        """Keep what was sent when, for the latency's prediction (a command sent at the
        step's true time, before `_ahead` moved it)."""
        if self.config.command_latency > 0.0 and self._now is not None:
            self._sent.append((self._now, command))

    def _limited(self, wanted: Command, dt: float) -> Command:
        """|v|, |w| and their accelerations within the configured limits."""
        config = self.config
        last = self._last_command
        dv = config.max_linear_accel * dt
        dw = config.max_angular_accel * dt
        v = min(max(wanted.v, last.v - dv, 0.0), last.v + dv, config.linear_speed)
        w = min(
            max(wanted.w, last.w - dw, -config.max_angular_speed),
            last.w + dw,
            config.max_angular_speed,
        )
        return Command(float(v), float(w))

    def _stopped(
        self, state: NavState, goal_range: float = math.nan, event: str = ""
    ) -> StepResult:
        """The zero command in `state` (REACHED, FAILED, IDLE, or kept on a bad input)."""
        self._state = state
        self._last_command = STOP
        self._record(STOP)
        self._aligning = False
        diagnostics: dict[str, float | str] = {
            "range": goal_range,
            "mode": self.config.avoidance_mode,
        }
        if event:
            diagnostics["event"] = event
        return StepResult(STOP, state, np.empty((0, 2)), None, diagnostics)

    @property
    def state(self) -> NavState:
        """The state of the last step."""
        return self._state


__all__ = [
    "ARRIVAL_EVENT",
    "FINAL_HEADING_EVENT",
    "Navigator",
    "NavigatorTunables",
    "make_avoidance",
]
