"""The OMPL global planner: paths of the robot's footprint on the known map, as a diff drive drives them.

A pose is free when the footprint, grown by the safety margin, overlaps nothing on the map
(:mod:`lpbench_ompl.collision`). On SE(2) a motion between two poses is by default checked as a
differential drive makes it (:mod:`lpbench_ompl.motion`: turn on the spot, drive straight, turn), and
the path's headings are the directions of travel.

With ``route: grid`` (the default, diff drive only) the path follows the route of
:mod:`lpbench_ompl.route`: Dijkstra's search over the map's distance transform under nav2's inflation
cost, then straightened under the same cost, so that it runs through the middle of doors and passages,
away from walls, the way round obstacles that is shortest in that cost; its corners are rounded into
arcs where the footprint drives them free (:mod:`lpbench_ompl.corners`). Each stretch of the route that
the grown footprint cannot drive (a turn on the spot with no room for it, say) is replaced by OMPL's
search between the route's states at its ends: first within :data:`WINDOW_MARGIN` of the stretch for
:data:`WINDOW_ITERATIONS` iterations, then over the whole map; its solution's vertices are shortcut
where free. The route's cells leave room for the grown footprint's inscribed circle wherever it can be;
where no route does, or OMPL finds no way round a stretch of it, the plan is made again with the
footprint grown by ``min_safety_margin`` instead, so that a passage or a turn narrower than the safety
margin allows is driven close rather than refused (nav2's planners likewise cross the inflation's cost
and stop only at the footprint). No path at that margin means no path.

With ``route: none``, or off the diff drive (``motion_model: holonomic``, where the footprint may slide
sideways as OMPL's SE(2) interpolates, or a Reeds-Shepp / Dubins car space), OMPL plans the whole path
and it is optionally simplified (diff drive: vertex shortcuts, then corner cuts that keep
``smoothing_margin`` off obstacles; otherwise OMPL's simplifier). Paths are resampled every
``waypoint_spacing`` metres; the first pose is the start and the last the goal. A diff drive drives
forwards; only where no forward path is found is one searched that may drive straight stretches backwards
(``allow_reversing``), so a path reverses only where it must. A start where the grown footprint has no
room to turn on the spot is planned from with ``min_safety_margin``, as a narrow passage is; where even
that footprint cannot turn, the plan fails at once, so that the runner can back the robot up first.

Reproducibility: the route is a deterministic function of the map, the start and the goal. Each OMPL
search seeds OMPL's random generators before creating any planner object, and stops on an iteration
count (:data:`WINDOW_ITERATIONS` in a window, ``search_iterations`` otherwise), so one seed gives one
path, or one failure, in any process on any machine. ``time_limit`` is a wall-clock fuse behind that count,
for planners whose iterations are slow; a search it ends depends on the machine's speed, and its failure
says so. Planners that stop at their first solution (RRTConnect, RRT, the KPIECE family) or after a fixed
number of samples (FMT, BFMT) need nothing more. The optimising ones would refine until a limit, so those
that report their best cost (the RRT* family, BIT*, AORRTC) stop ``refine_iterations`` iterations after
their first solution. PRM and PRM* grow their roadmap in a second thread and switch between growing and
expanding on timers, so their paths vary from run to run.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from lpbench_core.errors import PlanningFailed, UserError
from lpbench_core.geometry import FloatArray, Footprint, Path, Pose2D, wrap_angle
from lpbench_core.maps import KnownMap
from lpbench_core.names import unknown_name_message

from .collision import Body, CollisionWorld, PoseChecker, inflate
from .corners import rounded
from .motion import TurnDriveTurn, headed
from .objectives import OBJECTIVES, make_objective
from .paths import poses_of, resample
from .route import Inflation, route, route_costs

Bounds = tuple[float, float, float, float]
"""x_min, y_min, x_max, y_max (m) of a search."""

ROUTES = ("grid", "none")
STATE_SPACES = ("se2", "reeds_shepp", "dubins")
MOTION_MODELS = ("diff_drive", "holonomic")
PLANNERS = tuple(
    sorted(name for name, cls in vars(og).items() if isinstance(cls, type) and issubclass(cls, ob.Planner))
)
"""Names of the geometric planners the OMPL bindings provide."""

TURN_CHECK = 0.5
"""Turn (rad) a diff drive must have room for at its start, either way, for a plan to be tried."""

ENDPOINT_MARGIN_FRACTION = 0.9
"""When the start or goal is closer to an obstacle than the safety margin, the margin for that plan is
this fraction of the endpoint's clearance, so the robot can still leave or reach it."""


CORNER_CUTS = 200
"""Corner cuts a diff-drive path's simplification tries (OMPL's shortcutPath tries one per state)."""

WINDOW_MARGIN = 2.0
"""Margin (m) around a stretch of the route that the footprint cannot drive, within which OMPL first
searches for a way round it."""
WINDOW_ITERATIONS = 1000
"""Iterations OMPL's search in that window may take before the whole map is searched."""


@dataclass(frozen=True)
class Settings:
    """The planner's parameters (see the component's defaults); lengths in m, times in s."""

    route: str
    inflation_radius: float
    cost_scaling_factor: float
    cost_travel_multiplier: float
    planner: str
    time_limit: float
    search_iterations: int
    refine_iterations: int
    objective: str
    clearance_weight: float
    simplify: bool
    smoothing_margin: float
    waypoint_spacing: float
    safety_margin: float
    min_safety_margin: float
    state_space: str
    motion_model: str
    allow_reversing: bool
    turning_radius: float
    collision_check_resolution: float
    verbose: bool

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> Settings:
        """Check and type the parameters; a bad value is a :class:`UserError` naming it."""
        settings = cls(**{name: params[name] for name in cls.__dataclass_fields__})
        for what, value, choices in (
            ("route", settings.route, ROUTES),
            ("OMPL planner", settings.planner, PLANNERS),
            ("OMPL objective", settings.objective, OBJECTIVES),
            ("OMPL state space", settings.state_space, STATE_SPACES),
            ("OMPL motion model", settings.motion_model, MOTION_MODELS),
        ):
            if value not in choices:
                raise UserError(unknown_name_message(what, value, choices))
        for name in ("time_limit", "waypoint_spacing", "turning_radius", "collision_check_resolution"):
            if not getattr(settings, name) > 0.0:
                raise UserError(f"ompl: {name} must be positive, got {getattr(settings, name)}")
        for name in ("search_iterations", "refine_iterations", "safety_margin", "min_safety_margin", "smoothing_margin", "clearance_weight", "inflation_radius",
                     "cost_scaling_factor", "cost_travel_multiplier"):
            if not getattr(settings, name) >= 0:
                raise UserError(f"ompl: {name} must not be negative, got {getattr(settings, name)}")
        return settings


class IterationBudget:
    """A termination callback: true once a planner has spent ``limit`` iterations (it calls this once per
    iteration) since ``started()`` first held."""

    def __init__(self, limit: int, started: Callable[[], bool] = lambda: True) -> None:
        self.limit, self.started = limit, started
        self.spent = 0

    @property
    def exhausted(self) -> bool:
        return self.spent >= self.limit

    def __call__(self) -> bool:
        if self.spent or self.started():
            self.spent += 1
        return self.exhausted


@dataclass(frozen=True)
class Problem:
    """One plan's collision world and bodies: the footprint as it is, grown by the plan's safety margin,
    and grown by at least the smoothing margin (where corner cuts may take the path)."""

    world: CollisionWorld
    footprint: Body
    grown: Body
    wide: Body
    seed: int


class NoRoute(PlanningFailed):
    """No route on the map leaves room for the grown footprint's inscribed circle."""


class NoStretch(PlanningFailed):
    """OMPL found no way round a stretch of the route that the grown footprint cannot drive."""


class NoTurn(PlanningFailed):
    """The grown footprint has no room to turn on the spot at the start of a diff drive's plan."""


def ompl_seed(seed: int) -> int:
    """OMPL's seeds are non-zero 32-bit integers (it ignores 0); map any integer onto them."""
    return seed % (2**32 - 1) + 1


def _describe(pose: Pose2D) -> str:
    return f"({pose.x:.2f}, {pose.y:.2f})"


class OmplPlanner:
    """An OMPL planner for one robot footprint; implements :class:`lpbench_core.interfaces.GlobalPlanner`."""

    def __init__(self, settings: Settings, footprint: Footprint) -> None:
        self.settings = settings
        self.footprint = footprint
        self._world: CollisionWorld | None = None
        self._diagnostics: dict[str, float | str] = {}

    def diagnostics(self) -> dict[str, float | str]:
        """The last plan: ``planning_time_s`` (wall time of :meth:`plan`), ``route_time_s`` (the route's
        search and straightening, with ``route: grid``), ``solve_time_s`` (OMPL's searches), ``status``,
        ``path_length`` (m, NaN on failure) and the ``safety_margin`` (m) it used."""
        return dict(self._diagnostics)

    def world(self, known_map: KnownMap) -> CollisionWorld:
        """The collision world of ``known_map``, built once per map object."""
        if self._world is None or self._world.known_map is not known_map:
            self._world = CollisionWorld(known_map)
        return self._world

    def plan(self, start: Pose2D, goal: Pose2D, known_map: KnownMap, seed: int) -> Path:
        """A path (map frame) from ``start`` to ``goal`` for the footprint; ``PlanningFailed`` if there is none."""
        started = time.perf_counter()
        self._diagnostics = {"status": "started", "path_length": math.nan, "solve_time_s": 0.0}
        try:
            path = self._plan(start, goal, known_map, seed)
        finally:
            self._diagnostics["planning_time_s"] = time.perf_counter() - started
        self._diagnostics["path_length"] = path.length()
        return path

    def _fail(self, status: str, reason: str) -> PlanningFailed:
        self._diagnostics["status"] = status
        return PlanningFailed(reason)

    def _endpoint_clearance(self, world: CollisionWorld, body: Body, what: str, pose: Pose2D) -> float:
        """Clearance (m) of the footprint at a start or goal pose; fails if it is off the map or in collision."""
        x0, y0, x1, y1 = world.known_map.bounds
        if not (x0 <= pose.x <= x1 and y0 <= pose.y <= y1):
            raise self._fail(
                f"invalid {what}",
                f"{what} {_describe(pose)} is outside the map [{x0:g}, {x1:g}] x [{y0:g}, {y1:g}]",
            )
        nearest = world.nearest(body.at(pose.x, pose.y, pose.yaw))
        if nearest.distance <= 0.0:
            names = world.overlapping(body.at(pose.x, pose.y, pose.yaw)) or [nearest.name]
            raise self._fail(f"invalid {what}", f"{what} {_describe(pose)} is in collision with {', '.join(names)}")
        return nearest.distance

    def _plan(self, start: Pose2D, goal: Pose2D, known_map: KnownMap, seed: int) -> Path:
        s = self.settings
        world = self.world(known_map)
        footprint = Body(self.footprint.vertices)
        clearance = min(
            self._endpoint_clearance(world, footprint, "start", start),
            self._endpoint_clearance(world, footprint, "goal", goal),
        )
        margin = min(s.safety_margin, ENDPOINT_MARGIN_FRACTION * clearance)
        narrow = min(margin, s.min_safety_margin)
        try:
            return self._plan_at(margin, start, goal, world, footprint, seed)
        except (NoRoute, NoStretch, NoTurn) as failed:
            if narrow == margin:
                raise
            missing = "room to turn at the start" if isinstance(failed, NoTurn) else "path"
        path = self._plan_at(narrow, start, goal, world, footprint, seed)
        self._diagnostics["status"] = f"{self._diagnostics['status']} (no {missing} at margin {margin:g} m)"
        return path

    def _plan_at(self, margin: float, start: Pose2D, goal: Pose2D, world: CollisionWorld, footprint: Body,
                 seed: int) -> Path:
        """The path for the footprint grown by ``margin`` (m)."""
        s = self.settings
        known_map = world.known_map
        self._diagnostics["safety_margin"] = margin
        problem = Problem(world, footprint, Body(inflate(self.footprint.vertices, margin)),
                          Body(inflate(self.footprint.vertices, max(margin, s.smoothing_margin))), seed)
        ends = start.as_array(), goal.as_array()
        if not self.diff_drive:
            setup, _ = self._solve(problem, known_map.bounds, *ends, reversing=False)
            if s.simplify:
                setup.simplifySolution()
            solution = setup.getSolutionPath()
            solution.interpolate()
            return Path(resample(poses_of(solution), s.waypoint_spacing))
        if not self._can_turn(world, problem.grown, start):
            self._diagnostics["status"] = "invalid start"
            raise NoTurn(f"start {_describe(start)} has no room to turn on the spot (a diff drive leaves it "
                         f"turning): back up first")
        if s.route == "grid":
            states, motions = self._along_route(problem, known_map.bounds, start, goal)
        else:
            states, motions = self._search(problem, known_map.bounds, *ends)
            if s.simplify:
                cuts = np.random.default_rng(seed)
                states = motions.cut_corners(motions.shortcut(states), PoseChecker(world, problem.wide).all_free,
                                             cuts, CORNER_CUTS)
        return motions.path(motions.align_headings(states), s.waypoint_spacing)

    def _can_turn(self, world: CollisionWorld, body: Body, pose: Pose2D) -> bool:
        """Whether the footprint can turn by :data:`TURN_CHECK` either way at ``pose``."""
        steps = np.linspace(0.0, TURN_CHECK, 8)[1:]
        return any(
            not any(world.collides(body.at(pose.x, pose.y, pose.yaw + sign * a)) for a in steps) for sign in (1, -1)
        )

    def _along_route(self, problem: Problem, bounds: Bounds, start: Pose2D,
                     goal: Pose2D) -> tuple[FloatArray, TurnDriveTurn]:
        """States (N, 3) along the route (:mod:`lpbench_ompl.route`), its corners rounded where that is free
        and pays (:mod:`lpbench_ompl.corners`), each run of its motions that is not free for the grown
        footprint replaced by OMPL's search between the states it joins (first within
        :data:`WINDOW_MARGIN` of them for :data:`WINDOW_ITERATIONS` iterations, then over the whole map),
        and the motions that drive them."""
        s = self.settings
        started = time.perf_counter()
        grid = problem.world.clearance
        cells, cost = route_costs(grid, self.inflation, Footprint(problem.grown.vertices))
        vertices = route(grid, cells, cost, start, goal)
        if vertices is None:
            self._diagnostics["status"] = "no route"
            raise NoRoute(f"no way from start {_describe(start)} to goal {_describe(goal)} on the "
                                         f"map leaves room for the footprint's inscribed circle")
        si = ob.SpaceInformation(self._space(bounds))
        motions = self._motions(si, problem, reversing=False)
        states = rounded(headed(vertices, start.yaw, goal.yaw), cost, lambda a, b: motions.reverse(a, b) is not None)
        self._diagnostics["route_time_s"] = time.perf_counter() - started
        runs = motions.blocked(states)
        reversing = False
        for a, b in reversed(runs):  # from the goal back, so that earlier indices stay
            piece, reversed_piece = self._piece(problem, bounds, states, a, b)
            reversing |= reversed_piece
            states = np.vstack([states[:a], piece, states[b + 1:]])
        stretches = f" with {len(runs)} stretch{'es' if len(runs) > 1 else ''} by {s.planner}" if runs else ""
        self._diagnostics["status"] = f"route{stretches}" + (" (reversing)" if reversing else "")
        return states, self._motions(si, problem, reversing) if reversing else motions

    def _piece(self, problem: Problem, bounds: Bounds, states: FloatArray, a: int, b: int) -> tuple[FloatArray, bool]:
        """OMPL's path (M, 3) from ``states[a]`` to ``states[b]``, its vertices shortcut where free, and
        whether it may drive backwards."""
        low = np.maximum(states[a:b + 1, :2].min(axis=0) - WINDOW_MARGIN, bounds[:2])
        high = np.minimum(states[a:b + 1, :2].max(axis=0) + WINDOW_MARGIN, bounds[2:])
        try:
            piece, motions = self._search(problem, (*low, *high), states[a], states[b], WINDOW_ITERATIONS)
        except PlanningFailed:
            try:
                piece, motions = self._search(problem, bounds, states[a], states[b])
            except PlanningFailed as failed:
                raise NoStretch(str(failed)) from None
        return (motions.shortcut(piece) if self.settings.simplify else piece), len(motions.directions) > 1

    def _search(self, problem: Problem, bounds: Bounds, start: FloatArray, goal: FloatArray,
                iterations: int = 0) -> tuple[FloatArray, TurnDriveTurn]:
        """OMPL's diff-drive path (N, 3) from ``start`` to ``goal`` (x, y, yaw) over ``bounds``, and the
        motions that drive it: forwards, or, where no forward path is found and ``allow_reversing`` is set,
        one that may drive straight stretches backwards."""
        try:
            setup, motions = self._solve(problem, bounds, start, goal, False, iterations)
        except PlanningFailed:
            if not self.settings.allow_reversing:
                raise
            # No forward path leaves the start: one that backs out of it may.
            setup, motions = self._solve(problem, bounds, start, goal, True, iterations)
            self._diagnostics["status"] = f"{self._diagnostics['status']} (reversing)"
        return poses_of(setup.getSolutionPath()), motions

    def _motions(self, si: ob.SpaceInformation, problem: Problem, reversing: bool) -> TurnDriveTurn:
        """The diff-drive motions of the grown footprint, as a motion validator on ``si``."""
        radius = Footprint(problem.grown.vertices).circumscribed_radius
        check = PoseChecker(problem.world, problem.grown)
        return TurnDriveTurn(si, check.all_free, self.settings.collision_check_resolution, radius, reversing)

    def _solve(self, problem: Problem, bounds: Bounds, start: FloatArray, goal: FloatArray, reversing: bool,
               iterations: int = 0) -> tuple[og.SimpleSetup, TurnDriveTurn | None]:
        """OMPL's exact solution from ``start`` to ``goal`` (x, y, yaw) over ``bounds``, within ``iterations``
        (by default ``search_iterations``; 0: no count) and ``time_limit``, and the diff-drive motions it was
        checked with (``None`` off the diff drive); :class:`PlanningFailed` when there is none."""
        s = self.settings
        space = self._space(bounds)
        # Seed first: OMPL hands each random generator a seed when the generator is created. Re-seeding
        # logs an error about it although it takes effect, hence the silence around it.
        ou.setLogLevel(ou.LOG_NONE)
        ou.RNG.setSeed(ompl_seed(problem.seed))
        ou.setLogLevel(ou.LOG_INFO if s.verbose else ou.LOG_NONE)
        setup = og.SimpleSetup(space)
        si = setup.getSpaceInformation()
        check = PoseChecker(problem.world, problem.grown)
        setup.setStateValidityChecker(lambda state: check(state.getX(), state.getY(), state.getYaw()))
        si.setStateValidityCheckingResolution(s.collision_check_resolution / space.getMaximumExtent())
        motions = None
        if self.diff_drive:
            motions = self._motions(si, problem, reversing)
            si.setMotionValidator(motions)
        setup.setStartAndGoalStates(self._state(space, start), self._state(space, goal))
        footprint, world = problem.footprint, problem.world
        objective = make_objective(
            s.objective,
            si,
            lambda state: world.nearest(footprint.at(state.getX(), state.getY(), state.getYaw())).distance,
            s.clearance_weight,
        )
        setup.setOptimizationObjective(objective)
        planner = getattr(og, s.planner)(si)
        setup.setPlanner(planner)

        started = time.perf_counter()  # the timed condition's clock starts here, before solve() times anything
        stop = ob.timedPlannerTerminationCondition(s.time_limit)
        budget = IterationBudget(iterations or s.search_iterations)
        if budget.limit:
            stop = ob.plannerOrTerminationCondition(stop, ob.PlannerTerminationCondition(budget))
        if hasattr(planner, "bestCost") and s.refine_iterations:
            refined = IterationBudget(s.refine_iterations, lambda: objective.isFinite(planner.bestCost()))
            stop = ob.plannerOrTerminationCondition(stop, ob.PlannerTerminationCondition(refined))
        status = setup.solve(stop)
        self._diagnostics["solve_time_s"] += setup.getLastPlanComputationTime()
        if not setup.haveExactSolutionPath():
            if budget.limit and budget.exhausted:
                within = f" in {budget.limit} iterations"
            elif time.perf_counter() - started >= s.time_limit:  # the machine's speed decided this one
                within = f" within the time limit of {s.time_limit:g} s"
            else:  # the planner ended its search itself
                within = ""
            raise self._fail(str(status), f"no path found{within} by {s.planner}")
        self._diagnostics["status"] = str(status)
        return setup, motions

    @property
    def diff_drive(self) -> bool:
        """Whether motions are checked as a differential drive moves (the SE(2) space only)."""
        return self.settings.state_space == "se2" and self.settings.motion_model == "diff_drive"

    @property
    def inflation(self) -> Inflation:
        """How the route's cost grows near obstacles, from the settings."""
        s = self.settings
        return Inflation(s.inflation_radius, s.cost_scaling_factor, s.cost_travel_multiplier)

    def _space(self, bounds: Bounds) -> ob.SE2StateSpace:
        """The state space of the settings over ``bounds`` (m)."""
        s = self.settings
        if s.state_space == "reeds_shepp":
            space = ob.ReedsSheppStateSpace(s.turning_radius)
        elif s.state_space == "dubins":
            space = ob.DubinsStateSpace(s.turning_radius)
        else:
            space = ob.SE2StateSpace()
        x0, y0, x1, y1 = bounds
        limits = ob.RealVectorBounds(2)
        limits.setLow(0, x0)
        limits.setHigh(0, x1)
        limits.setLow(1, y0)
        limits.setHigh(1, y1)
        space.setBounds(limits)
        return space

    @staticmethod
    def _state(space: ob.SE2StateSpace, pose: FloatArray) -> ob.State:
        """The state of an (x, y, yaw) pose, its yaw in [-pi, pi) as OMPL's bounds take it."""
        state = space.allocState()
        state.setX(float(pose[0]))
        state.setY(float(pose[1]))
        state.setYaw(float(wrap_angle(pose[2])))
        return state
