"""The OMPL global planner: sampling-based planning of the robot's footprint on the known map.

Plans on SE(2) (or a Reeds-Shepp / Dubins car space) over the map's bounds. A state is valid when the
footprint, grown by the safety margin, overlaps nothing on the map (:mod:`lpbench_ompl.collision`). On
SE(2) a motion between two states is by default checked as a differential drive makes it
(:mod:`lpbench_ompl.motion`: turn on the spot, drive straight, turn), and the path's headings are the
directions of travel; ``motion_model: holonomic`` keeps OMPL's own SE(2) interpolation, where the
footprint may slide sideways. The solution is optionally simplified (diff drive: by vertex shortcuts
checked as diff-drive motions, then corner cuts that keep ``smoothing_margin`` off obstacles; holonomic:
by OMPL's simplifier), then resampled every ``waypoint_spacing`` metres; its first pose is the start and
its last the goal. A diff drive drives forwards; only when no forward path is found is one searched that
may drive straight stretches backwards (``allow_reversing``), so a path reverses only where it must. A
start with no room to turn on the spot fails at once, so that the runner can back the robot up first.

Reproducibility: each plan seeds OMPL's random generators before creating any planner object, so one
seed gives one path in any process. Planners that stop at their first solution (RRTConnect, RRT, the
KPIECE family) or after a fixed number of samples (FMT, BFMT) are reproducible as they stand. The
optimising ones would refine until the time limit, so those that report their best cost (the RRT* family,
BIT*, AORRTC) stop ``refine_iterations`` iterations after their first solution instead, unless
``time_limit`` strikes first. PRM and PRM* grow their roadmap in a second thread and switch between
growing and expanding on timers, so their paths vary from run to run.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from lpbench_core.errors import PlanningFailed, UserError
from lpbench_core.geometry import Footprint, Path, Pose2D
from lpbench_core.maps import KnownMap
from lpbench_core.names import unknown_name_message

from .collision import Body, CollisionWorld, PoseChecker, inflate
from .objectives import OBJECTIVES, make_objective
from .motion import TurnDriveTurn
from .paths import poses_of, resample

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


@dataclass(frozen=True)
class Settings:
    """The planner's parameters (see the component's defaults); lengths in m, times in s."""

    planner: str
    time_limit: float
    refine_iterations: int
    objective: str
    clearance_weight: float
    simplify: bool
    smoothing_margin: float
    waypoint_spacing: float
    safety_margin: float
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
        for name in ("refine_iterations", "safety_margin", "smoothing_margin", "clearance_weight"):
            if not getattr(settings, name) >= 0:
                raise UserError(f"ompl: {name} must not be negative, got {getattr(settings, name)}")
        return settings


class RefinementBudget:
    """A termination callback for an optimising planner: true once the planner has spent ``limit``
    evaluations of it (one per iteration) improving its first solution."""

    def __init__(self, planner: ob.Planner, objective: ob.OptimizationObjective, limit: int) -> None:
        self.planner, self.objective, self.limit = planner, objective, limit
        self.spent = 0

    @property
    def exhausted(self) -> bool:
        return self.spent >= self.limit

    def __call__(self) -> bool:
        if self.spent or self.objective.isFinite(self.planner.bestCost()):
            self.spent += 1
        return self.exhausted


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
        """The last plan: ``planning_time_s`` (wall time of :meth:`plan`), ``solve_time_s`` (OMPL's search),
        ``status``, ``path_length`` (m, NaN on failure) and the ``safety_margin`` (m) it used."""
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
        self._diagnostics["safety_margin"] = margin
        grown = Body(inflate(self.footprint.vertices, margin))
        wide = Body(inflate(self.footprint.vertices, max(margin, s.smoothing_margin)))

        space = self._space(known_map.bounds)
        if not self.diff_drive:
            return self._search(space, world, footprint, grown, wide, start, goal, seed, reversing=False)
        if not self._can_turn(world, grown, start):
            raise self._fail("invalid start", f"start {_describe(start)} has no room to turn on the spot "
                                              f"(a diff drive leaves it turning): back up first")
        try:
            return self._search(space, world, footprint, grown, wide, start, goal, seed, reversing=False)
        except PlanningFailed:
            if not s.allow_reversing:
                raise
        # No forward path leaves the start: one that backs out of it may.
        path = self._search(space, world, footprint, grown, wide, start, goal, seed, reversing=True)
        self._diagnostics["status"] = f"{self._diagnostics['status']} (reversing)"
        return path

    def _can_turn(self, world: CollisionWorld, body: Body, pose: Pose2D) -> bool:
        """Whether the footprint can turn by :data:`TURN_CHECK` either way at ``pose``."""
        steps = np.linspace(0.0, TURN_CHECK, 8)[1:]
        return any(
            not any(world.collides(body.at(pose.x, pose.y, pose.yaw + sign * a)) for a in steps) for sign in (1, -1)
        )

    def _search(self, space: ob.SE2StateSpace, world: CollisionWorld, footprint: Body, grown: Body, wide: Body,
                start: Pose2D, goal: Pose2D, seed: int, reversing: bool) -> Path:
        s = self.settings
        # Seed first: OMPL hands each random generator a seed when the generator is created. Re-seeding
        # logs an error about it although it takes effect, hence the silence around it.
        ou.setLogLevel(ou.LOG_NONE)
        ou.RNG.setSeed(ompl_seed(seed))
        ou.setLogLevel(ou.LOG_INFO if s.verbose else ou.LOG_NONE)
        setup = og.SimpleSetup(space)
        si = setup.getSpaceInformation()
        check = PoseChecker(world, grown)
        setup.setStateValidityChecker(lambda state: check(state.getX(), state.getY(), state.getYaw()))
        si.setStateValidityCheckingResolution(s.collision_check_resolution / space.getMaximumExtent())
        motions = None
        if self.diff_drive:
            radius = Footprint(grown.vertices).circumscribed_radius
            motions = TurnDriveTurn(si, check.all_free, s.collision_check_resolution, radius, reversing)
            si.setMotionValidator(motions)
        setup.setStartAndGoalStates(self._state(space, start), self._state(space, goal))
        objective = make_objective(
            s.objective,
            si,
            lambda state: world.nearest(footprint.at(state.getX(), state.getY(), state.getYaw())).distance,
            s.clearance_weight,
        )
        setup.setOptimizationObjective(objective)
        planner = getattr(og, s.planner)(si)
        setup.setPlanner(planner)

        deadline = ob.timedPlannerTerminationCondition(s.time_limit)
        if hasattr(planner, "bestCost") and s.refine_iterations:
            budget = RefinementBudget(planner, objective, s.refine_iterations)
            status = setup.solve(ob.plannerOrTerminationCondition(deadline, ob.PlannerTerminationCondition(budget)))
        else:
            status = setup.solve(deadline)
        self._diagnostics["solve_time_s"] = setup.getLastPlanComputationTime()
        if not setup.haveExactSolutionPath():
            raise self._fail(str(status), f"no path found within {s.time_limit:g} s by {s.planner}")
        self._diagnostics["status"] = str(status)
        if motions is not None:
            states = poses_of(setup.getSolutionPath())
            if s.simplify:
                states = motions.shortcut(states)
                cuts = np.random.default_rng(seed)
                states = motions.cut_corners(states, PoseChecker(world, wide).all_free, cuts, CORNER_CUTS)
            return motions.path(motions.align_headings(states), s.waypoint_spacing)
        if s.simplify:
            setup.simplifySolution()
        solution = setup.getSolutionPath()
        solution.interpolate()
        return Path(resample(poses_of(solution), s.waypoint_spacing))

    @property
    def diff_drive(self) -> bool:
        """Whether motions are checked as a differential drive moves (the SE(2) space only)."""
        return self.settings.state_space == "se2" and self.settings.motion_model == "diff_drive"

    def _space(self, bounds: tuple[float, float, float, float]) -> ob.SE2StateSpace:
        """The state space of the settings over the map's bounds (m)."""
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
    def _state(space: ob.SE2StateSpace, pose: Pose2D) -> ob.State:
        state = space.allocState()
        state.setX(pose.x)
        state.setY(pose.y)
        state.setYaw(pose.yaw)
        return state
