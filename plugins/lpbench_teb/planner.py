"""The TEB local planner: one band, re-optimised every cycle from the last one.

Each :meth:`TebPlanner.compute`:

1. advances along the global path and takes the local goal ``max_global_plan_lookahead_dist`` ahead
   (or the task's goal when nearer);
2. re-anchors the previous band at the robot's pose and the new local goal (warm start), or builds a
   new one along the path when there is none or the goal jumped by more than
   ``force_reinit_new_goal_dist`` / ``force_reinit_new_goal_angular``;
3. runs up to ``no_outer_iterations`` rounds (four times as many for a fresh band) of resize
   (``dt_ref`` ± ``dt_hysteresis``) → associate scan points → IPOPT solve of at most
   ``no_inner_iterations`` iterations and ``ipopt.max_cpu_time`` s, stopping early once a solve
   converges and the band needs no resizing. With a ``weight_adapt_factor`` other than 1 every round
   runs, as in teb, and each multiplies the obstacle weights (``weight_obstacle``,
   ``weight_dynamic_obstacle``) by the factor once more: by 1, f, f², … over teb's
   ``no_outer_iterations`` rounds, starting again at 1 for each further such block a fresh band gets.
   The time limit is a safety net: a solve it cuts short depends on the machine's speed, which the
   iteration limit alone would not;
4. checks the first ``feasibility_check_no_poses`` poses after the start (all with -1), and with
   ``feasibility_check_lookahead_distance`` those before the first pose farther than that from the
   start, whatever their number (as teb's code does), for footprint collisions with the scan; a failed
   solve or a colliding band is retried once from a fresh band, then
   :class:`~lpbench_core.errors.PlanningFailed` is raised;
5. commands the velocity towards a pose of the band, saturated to the limits (:mod:`lpbench_teb.command`).

A cycle that starts within ``xy_goal_tolerance`` and ``yaw_goal_tolerance`` of the goal, with the odometry's
speed and turn rate at most ``trans_stopped_vel`` and ``theta_stopped_vel`` (or whatever they are, with
``free_goal_vel``), commands zero: the goal is reached.

Before step 1 teb's oscillation recovery (:mod:`lpbench_teb.oscillation`) takes the previous command;
while it prefers a turning direction, the solves of step 3 are those of problems with that preference.

Tracked people (``Observation.people``, given when the run setting ``track_people`` is on) are teb's
dynamic obstacles when ``include_dynamic_obstacles`` is true: the ``max_dynamic_obstacles`` of them
predicted (at constant velocity, at the band's pose times) to come nearest the cycle's first band go
into the problem, each kept ``min_obstacle_dist`` (and, softly, ``dynamic_obstacle_inflation_dist``)
from the band where it will be when the band gets there. Their scan returns — those within the person's
radius plus ``dynamic_obstacle_clearing_margin`` of their tracked position — are taken out of the static
points, as a costmap a tracker clears would do; otherwise a person would count twice, once moving and
once as a cloud of points that stays where it was seen. People beyond ``max_dynamic_obstacles`` keep
their returns and count as static points. The feasibility check (4.) tests the footprint against those
static points and against each used person's disc where it is predicted at that pose's time. A cycle
without tracked people (``people`` is ``None`` or empty, or ``include_dynamic_obstacles`` false) solves
the problem without dynamic obstacles, exactly as before they existed.

With ``enable_homotopy_class_planning`` (teb's homotopy-class planning; off by default) a cycle works on
bands in up to ``max_number_classes`` homotopy classes instead of one: last cycle's, the global plan's
band of step 2 and bands along the paths of a probabilistic roadmap, one per class
(:mod:`lpbench_teb.homotopy`). Each is optimised as in step 3, and the command comes from the cheapest by
teb's selection rule (:mod:`lpbench_teb.selection`) that passes the check of step 4; one that fails it is
dropped and the next cheapest tried, unless it was last cycle's band, in place of step 4's retry. With no
obstacle in sight there is one class, and the commands are those of the one band.

Everything is in ``map`` except the command, which is in ``base_link``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Path, Pose2D, Twist, wrap_angle
from lpbench_core.maps import KnownMap
from lpbench_core.observation import Observation
from lpbench_core.people import TrackedPeople
from lpbench_core.robot import RobotModel

from .band import Band
from .command import CommandRule
from .config import TebConfig
from .footprint import densified, footprint_collides, footprint_model, footprint_touches_discs
from .homotopy import roadmap_nodes, roadmap_paths, same_class, winding
from .obstacles import ObstacleField
from .oscillation import NONE, OscillationRecovery
from .problem import FAILED, SOLVED, BandProblem, ProblemSpec, Solution, built_solver, predicted_positions
from .route import LocalPlan, Route
from .selection import SelectionRule, is_detour, start_heading

DIAGNOSTICS = (
    "status", "iterations", "cost", "band_size", "band_duration", "obstacles", "solve_time", "reinitialised",
    "goal_reached", "dynamic_obstacles", "preferred_turn",
)
CLASS_DIAGNOSTICS = ("bands", "switched")
"""The diagnostics homotopy-class planning adds."""
ROADMAP_STREAM = 0x54454248
"""Mixed with the trial's seed into the roadmap's sampling seed ("TEBH"): a stream of the planner's own."""
FRESH_BAND_ROUNDS = 4
"""Factor on the optimisation rounds of a band built afresh (first cycle, goal jump, retry)."""
PROGRESS_WINDOW = 2.0
"""How far (m of arc) ahead of its last progress the robot is searched for on the global path."""


@dataclass(frozen=True)
class Outcome:
    """The result of optimising one band in one cycle: the last solve and totals over its rounds."""

    solution: Solution
    iterations: int
    solve_time: float
    obstacles: int
    dynamic_obstacles: int = 0


@dataclass(eq=False)
class Candidate:
    """A band homotopy-class planning keeps from cycle to cycle, with what the current cycle found of it:
    its winding angles about the cycle's obstacle points (:mod:`lpbench_teb.homotopy`), whether it was
    built this cycle, and its optimisation (``None`` before it); ``optimised`` is false when its last
    optimisation failed."""

    band: Band
    angles: FloatArray
    fresh: bool = False
    outcome: Outcome | None = None
    optimised: bool = True


class TebPlanner:
    """Timed elastic band local planner (Rösmann et al.) solved with IPOPT through CasADi, called every
    ``control_period`` s."""

    def __init__(
        self, config: TebConfig, robot: RobotModel, control_period: float, prebuild_dynamic: bool = True,
        seed: int = 0,
    ) -> None:
        self.config = config
        self.robot = robot
        self.limits = config.limits
        self.command_rule = CommandRule.from_config(config)
        self.spec = ProblemSpec(
            limits=config.limits,
            weights=config.weights,
            penalty_epsilon=float(config["penalty_epsilon"]),
            min_obstacle_dist=float(config["min_obstacle_dist"]),
            inflation_dist=float(config["inflation_dist"]),
            dynamic_obstacle_inflation_dist=float(config["dynamic_obstacle_inflation_dist"]),
            obstacle_cost_exponent=float(config["obstacle_cost_exponent"]),
            footprint=footprint_model(config.params, robot.footprint),
            obstacles_per_pose=int(config["obstacles_per_pose"]),
            dynamic_obstacles=0,
            max_iter=int(config["no_inner_iterations"]),
            max_cpu_time=float(config["ipopt.max_cpu_time"]),
            hessian_approximation=str(config["ipopt.hessian_approximation"]),
        )
        self.dynamic_spec: ProblemSpec | None = None
        """The problem with slots for tracked people (``None`` when ``include_dynamic_obstacles`` is off)."""
        if config["include_dynamic_obstacles"]:
            self.dynamic_spec = dataclasses.replace(self.spec, dynamic_obstacles=int(config["max_dynamic_obstacles"]))
        for size in self.expected_sizes():
            built_solver(self.spec.shape, size)
            if self.dynamic_spec is not None and prebuild_dynamic:
                built_solver(self.dynamic_spec.shape, size)
        self._turning_specs: dict[ProblemSpec, ProblemSpec] = {}
        self._adapted_specs: dict[tuple[ProblemSpec, int], ProblemSpec] = {}
        self._oscillation = OscillationRecovery.from_config(config, control_period)
        self._last_command = Twist()
        self._route: Route | None = None
        self._band: Band | None = None
        self._diagnostics: dict[str, float] = {}
        self.last_band: FloatArray | None = None
        self._classes = bool(config["enable_homotopy_class_planning"])
        self._candidates: list[Candidate] = []
        self._best: Candidate | None = None
        self._switched_at = -math.inf
        self._rng = np.random.default_rng([seed, ROADMAP_STREAM])
        self._selection = SelectionRule.from_config(config)

    # -- LocalPlanner -------------------------------------------------------------------------------

    def set_plan(self, path: Path, goal: Pose2D, known_map: KnownMap) -> None:
        """Follow ``path`` to ``goal`` (``map``); the band is kept unless the goal moved far (teb's reinit)."""
        previous = self._route.goal if self._route else None
        self._route = Route(path, goal, bool(self.config["global_plan_overwrite_orientation"]))
        if previous is not None and self._goal_jumped(previous, goal):
            self._band = None

    def compute(self, obs: Observation) -> Twist:
        if self._route is None:
            raise PlanningFailed("TEB has no global plan")
        start = obs.pose
        if self._reached(obs):
            keys = DIAGNOSTICS + (CLASS_DIAGNOSTICS if self._classes else ())
            self._diagnostics = dict.fromkeys(keys, 0.0) | {"cost": math.nan, "goal_reached": 1.0}
            return Twist()
        turn = NONE
        if self._oscillation is not None:
            turn = self._oscillation.update(self._last_command, obs.velocity.wz, obs.t)
        self._last_command = Twist()  # what teb counts for a cycle that finds no command
        cfg = self.config
        self._route.advance(start, PROGRESS_WINDOW)
        local = self._route.local_plan(
            float(cfg["max_global_plan_lookahead_dist"]),
            float(cfg["dt_ref"]) * self.limits.max_vel_x,
            float(cfg["global_plan_viapoint_sep"]),
        )
        warm = self._band is not None and not self._goal_jumped(Pose2D(*self._band.poses[-1]), local.goal)
        band = self._band.moved_to(start, local.goal) if warm else self._fresh_band(start, local)
        points = obs.scan_points_in_map()
        people = self._dynamic_obstacles(obs.people, band)
        if people is not None:
            points = points[~self._on_people(points, people)]
        cutoff = float(cfg["obstacle_association_cutoff_factor"]) * float(cfg["min_obstacle_dist"])
        sensed = ObstacleField(points, start, math.inf, cutoff)
        planning = ObstacleField(
            points if cfg["include_costmap_obstacles"] else np.empty((0, 2)),
            start,
            float(cfg["costmap_obstacles_behind_robot_dist"]),
            cutoff,
        )
        velocity = (obs.velocity.vx, obs.velocity.wz)
        if self._classes:
            return self._follow_cheapest_class(obs.t, start, local, planning, sensed, velocity, people, turn)
        outcome = self._optimise(band, velocity, local, planning, fresh=not warm, people=people, turn=turn)
        problem = self._problem_with(outcome, sensed, people)
        if problem and warm:
            outcome = self._optimise(self._fresh_band(start, local), velocity, local, planning, fresh=True,
                                     people=people, turn=turn)
            problem = self._problem_with(outcome, sensed, people)
        self._record(outcome, reinitialised=bool(problem) or not warm, turn=turn)
        if problem:
            self._band = None
            raise PlanningFailed(f"TEB: {problem}")
        self._band = outcome.solution.band
        self.last_band = self._band.as_array()
        self._last_command = self.command_rule.command(self._band)
        return self._last_command

    def diagnostics(self) -> Mapping[str, float]:
        """Of the last cycle: ``status`` (0 converged, 1 stopped at the iteration/time limit with a usable
        band, 2 failed), ``iterations`` (IPOPT, all rounds), ``cost`` (objective), ``band_size`` (poses),
        ``band_duration`` (s), ``obstacles`` (distinct scan points in the problem), ``solve_time`` (s,
        IPOPT wall time, all rounds), ``reinitialised`` (1 when the band was built afresh),
        ``goal_reached`` (1 when the robot is within the goal tolerances and the command is zero),
        ``dynamic_obstacles`` (tracked people in the problem, at most ``max_dynamic_obstacles``),
        ``preferred_turn`` (the oscillation recovery's turning direction: 1 left, -1 right, 0 none)."""
        return dict(self._diagnostics)

    def local_plan(self) -> FloatArray | None:
        """The band the last command came from, (N, 3) poses in ``map``; ``None`` after a failed cycle."""
        return None if self._band is None else self._band.as_array()[:, :3]

    def class_bands(self) -> list[FloatArray]:
        """With homotopy-class planning, the bands the last cycle kept, one per class (teb publishes them as
        its TEB container), the followed one first; each (N, 4) as :meth:`Band.as_array`. Without it, the
        followed band alone; none after a failed cycle."""
        if not self._classes:
            return [] if self._band is None else [self._band.as_array()]
        return [c.band.as_array() for c in sorted(self._candidates, key=lambda c: c is not self._best)]

    def expected_sizes(self) -> range:
        """Band sizes a cycle is likely to need, built up front so no cycle pays for building a problem:
        from ``min_samples`` to three times the poses of a lookahead-long band at full speed, plus three
        (a band bent around an obstacle near the local goal grows that long); larger ones are built when
        first needed (about 3 ms per pose). With ``include_dynamic_obstacles`` the problems with slots for
        tracked people are built too (about 5 ms per pose) unless the planner was made with
        ``prebuild_dynamic`` false (the run does not track people)."""
        cfg = self.config
        full_speed = float(cfg["max_global_plan_lookahead_dist"]) / (self.limits.max_vel_x * float(cfg["dt_ref"]))
        top = min(3 * math.ceil(full_speed) + 3, int(cfg["max_samples"]))
        return range(int(cfg["min_samples"]), top + 1)

    # -- internals ----------------------------------------------------------------------------------

    def _reached(self, obs: Observation) -> bool:
        cfg, goal, pose, velocity = self.config, self._route.goal, obs.pose, obs.velocity
        stopped = cfg["free_goal_vel"] or (
            max(abs(velocity.vx), abs(velocity.vy)) <= float(cfg["trans_stopped_vel"])
            and abs(velocity.wz) <= float(cfg["theta_stopped_vel"])
        )
        return (
            stopped
            and self._route.distance_to_goal(pose) <= float(cfg["xy_goal_tolerance"])
            and abs(float(wrap_angle(pose.yaw - goal.yaw))) <= float(cfg["yaw_goal_tolerance"])
        )

    def _goal_jumped(self, old: Pose2D, new: Pose2D) -> bool:
        return old.distance_to(new) > float(self.config["force_reinit_new_goal_dist"]) or abs(
            float(wrap_angle(old.yaw - new.yaw))
        ) > float(self.config["force_reinit_new_goal_angular"])

    def _fresh_band(self, start: Pose2D, local: LocalPlan) -> Band:
        return Band.along(start, local.waypoints, self.limits.max_vel_x, self.limits.max_vel_theta)

    def _optimise(
        self,
        band: Band,
        velocity: tuple[float, float],
        local: LocalPlan,
        field: ObstacleField,
        fresh: bool,
        people: FloatArray | None = None,
        turn: int = NONE,
        with_terms: bool = False,
    ) -> Outcome:
        """Rounds of resize, associate, solve; a fresh band, far from any optimum, gets
        :data:`FRESH_BAND_ROUNDS` times ``no_outer_iterations`` rounds. ``people`` (P, 5: x, y, vx, vy,
        radius), when given, are the dynamic obstacles of the problem with slots for them; ``turn``, when
        not :data:`~lpbench_teb.oscillation.NONE`, the turning direction the band prefers (unless
        ``weight_prefer_rotdir`` is 0, as teb then adds no such term); ``with_terms``, that the solutions
        carry their cost terms."""
        cfg = self.config
        stop = local.final and not cfg["free_goal_vel"]
        k, affected = int(cfg["obstacles_per_pose"]), int(cfg["obstacle_poses_affected"])
        spec = self.spec if people is None else self.dynamic_spec
        if turn != NONE and self.config.weights.prefer_rotdir > 0.0:
            if spec not in self._turning_specs:
                self._turning_specs[spec] = dataclasses.replace(spec, preferred_turn=True)
            spec = self._turning_specs[spec]
        else:
            turn = NONE
        iterations, solve_time = 0, 0.0
        band = self._resized(band)
        outer, adapt = int(cfg["no_outer_iterations"]), float(cfg["weight_adapt_factor"])
        for round_ in range(outer * (FRESH_BAND_ROUNDS if fresh else 1)):
            association = field.associate(band.poses, k, affected)
            via, via_on = self._attach_via(band, local.via)
            problem = BandProblem(spec if adapt == 1.0 else self._adapted(spec, round_ % outer), len(band))
            solution = problem.solve(band, velocity, stop, association.points, via, via_on, people, turn, with_terms)
            iterations += solution.iterations
            solve_time += solution.solve_time
            if solution.status == FAILED:
                break
            band = self._resized(solution.band)
            if adapt == 1.0 and solution.status == SOLVED and len(band) == len(solution.band):
                break
        return Outcome(solution, iterations, solve_time, association.count, 0 if people is None else len(people))

    def _follow_cheapest_class(
        self,
        t: float,
        start: Pose2D,
        local: LocalPlan,
        field: ObstacleField,
        sensed: ObstacleField,
        velocity: tuple[float, float],
        people: FloatArray | None,
        turn: int,
    ) -> Twist:
        """A cycle of homotopy-class planning (teb's ``HomotopyClassPlanner::plan``): keep last cycle's
        bands, one per class; add the global plan's band and the roadmap's if their classes are new, up to
        ``max_number_classes``; optimise them all; command from the cheapest (:mod:`lpbench_teb.selection`)
        that passes the feasibility check. A band that fails the check is dropped and the next cheapest
        tried, unless it was last cycle's: then, or when none is left, every band is dropped and
        :class:`~lpbench_core.errors.PlanningFailed` raised, as teb does. ``t`` is the cycle's time (s)."""
        cfg = self.config
        clearance = float(cfg["min_obstacle_dist"])
        markers, clearances = field.points, np.full(len(field.points), clearance)
        if people is not None:  # where they are now, kept clearance beyond their radius
            markers = np.vstack([markers, people[:, :2]])
            clearances = np.concatenate([clearances, clearance + people[:, 4]])
        candidates = self._renewed(start, local.goal, markers)
        best = self._best
        plan_band = self._fresh_band(start, local)
        initial = Candidate(plan_band, winding(plan_band.poses[:, :2], markers), fresh=True, optimised=False)
        self._add_if_new(candidates, initial, best)
        self._add_roadmap_bands(candidates, start, local.goal, markers, clearances, best)
        no_via = dataclasses.replace(local, via=np.empty((0, 2)))
        for candidate in candidates:
            own_plan = cfg["viapoints_all_candidates"] or same_class(candidate.angles, initial.angles)
            candidate.outcome = self._optimise(candidate.band, velocity, local if own_plan else no_via, field,
                                               fresh=candidate.fresh, people=people, turn=turn, with_terms=True)
            candidate.optimised = candidate.outcome.solution.status != FAILED
            if candidate.optimised:
                candidate.band = candidate.outcome.solution.band
        optimised_count = len(candidates)
        usable = [candidate for candidate in candidates if candidate.optimised]
        problem = self._problem_with(candidates[0].outcome, sensed, people) if not usable else ""
        chosen = candidates[0]
        while usable:
            chosen = self._chosen(usable, best, initial, t)
            problem = self._problem_with(chosen.outcome, sensed, people)
            if not problem:
                break
            usable.remove(chosen)
            candidates.remove(chosen)
            if chosen is best:
                break
        diagnostics = {"bands": float(optimised_count), "switched": float(best is not None and chosen is not best)}
        self._record(chosen.outcome, reinitialised=bool(problem) or chosen.fresh, turn=turn, extra=diagnostics)
        if problem:
            self._candidates, self._best, self._band = [], None, None
            raise PlanningFailed(f"TEB: {problem}")
        self._candidates, self._best, self._band = candidates, chosen, chosen.band
        self.last_band = chosen.band.as_array()
        self._last_command = self.command_rule.command(chosen.band)
        return self._last_command

    def _renewed(self, start: Pose2D, goal: Pose2D, markers: FloatArray) -> list[Candidate]:
        """Last cycle's bands moved to ``start`` and ``goal``, last cycle's best first, one per class (teb's
        ``renewAndAnalyzeOldTebs``, with ``max_number_plans_in_current_class`` in the best band's class);
        then, with ``delete_detours_backwards``, without the detours and the bands whose optimisation
        failed; then each band but the best dropped with ``selection_dropping_probability``. None when the
        goal jumped (teb's reinitialisation). Sets :attr:`_best` to the renewed best band, or ``None``."""
        cfg = self.config
        if self._candidates and self._goal_jumped(Pose2D(*self._candidates[0].band.poses[-1]), goal):
            self._candidates, self._best = [], None
        kept: list[Candidate] = []
        best = self._best
        for candidate in sorted(self._candidates, key=lambda c: c is not best):
            band = candidate.band.moved_to(start, goal)
            renewed = Candidate(band, winding(band.poses[:, :2], markers), optimised=candidate.optimised)
            if candidate is best:
                best = renewed
            self._add_if_new(kept, renewed, best, limit=False)
        length = float(cfg["length_start_orientation_vector"])
        heading = start_heading(best.band, length) if best in kept else None
        if cfg["delete_detours_backwards"] and len(kept) > 1 and heading is not None:
            kept = [c for c in kept if c is best or (c.optimised and not is_detour(
                c.band, heading, best.band.duration, length, float(cfg["detours_orientation_tolerance"]),
                float(cfg["max_ratio_detours_duration_best_duration"])))]
        dropping = float(cfg["selection_dropping_probability"])
        if dropping > 0.0:
            kept = [c for c in kept if c is best or self._rng.random() >= dropping]
        self._best = best if best in kept else None
        return kept

    def _add_if_new(self, candidates: list[Candidate], candidate: Candidate, best: Candidate | None,
                    limit: bool = True) -> None:
        """Append ``candidate`` unless ``candidates`` already hold ``max_number_classes`` bands (with
        ``limit``) or one in its class: more than one only in the ``best`` band's class, up to
        ``max_number_plans_in_current_class`` (teb's ``addEquivalenceClassIfNew``)."""
        cfg = self.config
        if limit and len(candidates) >= int(cfg["max_number_classes"]):
            return
        same = [c for c in candidates if same_class(c.angles, candidate.angles)]
        if same and (best is None or not same_class(best.angles, candidate.angles)
                     or len(same) >= int(cfg["max_number_plans_in_current_class"])):
            return
        candidates.append(candidate)

    def _add_roadmap_bands(self, candidates: list[Candidate], start: Pose2D, goal: Pose2D, markers: FloatArray,
                           clearances: FloatArray, best: Candidate | None) -> None:
        """Bands along the roadmap's paths in new classes, while there is room (:mod:`lpbench_teb.homotopy`;
        its edges keep ``clearances`` (N,) m from the (N, 2) obstacle ``markers``); none with the local goal
        within ``xy_goal_tolerance`` (or at the robot)."""
        cfg = self.config
        ends = np.array([[start.x, start.y], [goal.x, goal.y]])
        apart = start.distance_to(goal)
        if len(candidates) >= int(cfg["max_number_classes"]) or apart < float(cfg["xy_goal_tolerance"]) or apart == 0:
            return
        nodes = roadmap_nodes(ends[0], ends[1], cfg.roadmap_samples,
                              float(cfg["roadmap_graph_area_width"]), float(cfg["roadmap_graph_area_length_scale"]),
                              self._rng)
        paths = roadmap_paths(nodes, markers, clearances, float(cfg["obstacle_heading_threshold"]))
        for path, angles in paths:
            heading = np.arctan2(np.diff(path[:, 1]), np.diff(path[:, 0]))
            waypoints = np.vstack([np.column_stack([path[1:-1], heading[1:]]), [goal.x, goal.y, goal.yaw]])
            band = Band.along(start, waypoints, self.limits.max_vel_x, self.limits.max_vel_theta)
            self._add_if_new(candidates, Candidate(band, angles, fresh=True, optimised=False), best)

    def _chosen(self, usable: list[Candidate], best: Candidate | None, initial: Candidate, t: float) -> Candidate:
        """The band to command from: the cheapest by teb's selection rule, but last cycle's ``best`` while
        ``switching_blocking_period`` s have not passed since the last switch."""
        costs = [self._selection.cost(c.outcome.solution) for c in usable]
        last = usable.index(best) if best in usable else None
        in_plan_class = [i for i, c in enumerate(usable) if same_class(c.angles, initial.angles)]
        pick = self._selection.choose(costs, last, in_plan_class[0] if in_plan_class else None)
        if last is not None and pick != last:
            if t - self._switched_at > float(self.config["switching_blocking_period"]):
                self._switched_at = t
            else:
                pick = last
        return usable[pick]

    def _adapted(self, spec: ProblemSpec, round_: int) -> ProblemSpec:
        """``spec`` with its obstacle weights adapted for round ``round_`` of teb's outer loop (cached)."""
        key = (spec, round_)
        if key not in self._adapted_specs:
            multiplier = float(self.config["weight_adapt_factor"]) ** round_
            self._adapted_specs[key] = spec.with_obstacle_weights_times(multiplier)
        return self._adapted_specs[key]

    def _dynamic_obstacles(self, tracked: TrackedPeople | None, band: Band) -> FloatArray | None:
        """The tracked people this cycle's problem holds, (P, 5) rows x, y, vx, vy, radius in ``map``: at
        most ``max_dynamic_obstacles``, those predicted to come nearest ``band`` (the distance from each
        band pose to the person where they will be at that pose's time, less their radius); ``None``
        when there are none to use (no people tracked, or ``include_dynamic_obstacles`` off). People
        with a non-finite position, velocity or radius are left out."""
        if self.dynamic_spec is None or tracked is None or len(tracked) == 0:
            return None
        rows = np.column_stack([
            np.asarray(tracked.xy, dtype=float).reshape(-1, 2),
            np.asarray(tracked.velocity, dtype=float).reshape(-1, 2),
            np.asarray(tracked.radius, dtype=float).reshape(-1),
        ])
        rows = rows[np.isfinite(rows).all(axis=1)]
        if len(rows) == 0:
            return None
        if len(rows) > self.dynamic_spec.dynamic_obstacles:
            ahead = predicted_positions(rows, band.times) - band.poses[:, None, :2]
            nearest = np.hypot(ahead[..., 0], ahead[..., 1]).min(axis=0) - rows[:, 4]
            rows = rows[np.sort(np.argsort(nearest, kind="stable")[: self.dynamic_spec.dynamic_obstacles])]
        return rows

    def _on_people(self, points: FloatArray, people: FloatArray) -> np.ndarray:
        """Which of the (N, 2) ``map`` scan points are returns from ``people``: within a person's radius
        plus ``dynamic_obstacle_clearing_margin`` of their tracked position."""
        reach = people[:, 4] + float(self.config["dynamic_obstacle_clearing_margin"])
        gaps = np.linalg.norm(points[:, None, :] - people[None, :, :2], axis=-1)
        return (gaps <= reach).any(axis=1)

    def _resized(self, band: Band) -> Band:
        cfg = self.config
        if not cfg["teb_autosize"]:
            return band
        return band.resized(
            float(cfg["dt_ref"]), float(cfg["dt_hysteresis"]), int(cfg["min_samples"]), int(cfg["max_samples"])
        )

    def _attach_via(self, band: Band, via: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Via-points per inner pose: each via-point goes to its nearest inner pose (in order along the band
        when ``via_points_ordered``); a pose with several gets their mean."""
        inner = band.poses[1:-1, :2]
        target, weight = np.zeros_like(inner), np.zeros(len(inner))
        if len(via) == 0:
            return target, weight
        dist = np.linalg.norm(via[:, None, :] - inner[None, :, :], axis=-1)
        if self.config["via_points_ordered"]:
            owner = np.empty(len(via), dtype=int)
            lowest = 0
            for i, row in enumerate(dist):
                lowest = owner[i] = lowest + int(np.argmin(row[lowest:]))
        else:
            owner = np.argmin(dist, axis=1)
        np.add.at(target, owner, via)
        np.add.at(weight, owner, 1.0)
        target[weight > 0] /= weight[weight > 0, None]
        return target, np.minimum(weight, 1.0)

    def _problem_with(self, outcome: Outcome, sensed: ObstacleField, people: FloatArray | None = None) -> str:
        """Why the optimised band cannot be used, or "" when it can: the solve failed, or the footprint at
        the first poses (densified) hits a sensed point or a used person where they will be then."""
        solution = outcome.solution
        if solution.status == FAILED:
            return f"the band optimisation failed (IPOPT: {solution.message})"
        footprint = self.robot.footprint
        band = solution.band
        checked = np.column_stack([band.poses, band.times])[: 1 + self._last_checked(band)]
        angular = float(self.config["min_resolution_collision_check_angular"])
        checked = densified(checked, footprint.inscribed_radius, angular)[1:]
        nearby = sensed.near(checked[:, :2], footprint.circumscribed_radius)
        if footprint_collides(footprint, checked[:, :3], nearby).any():
            return "the band's first poses collide with a sensed obstacle"
        if people is not None:
            centres = predicted_positions(people, checked[:, 3])
            if footprint_touches_discs(footprint, checked[:, :3], centres, people[:, 4]).any():
                return "the band's first poses collide with a tracked person"
        return ""

    def _last_checked(self, band: Band) -> int:
        """The index of the last band pose the feasibility check tests (teb's look-ahead index)."""
        last = int(self.config["feasibility_check_no_poses"])
        if not 0 <= last < len(band):
            last = len(band) - 1
        distance = float(self.config["feasibility_check_lookahead_distance"])
        if distance > 0.0:
            beyond = np.flatnonzero(np.hypot(*(band.poses[1:, :2] - band.poses[0, :2]).T) > distance)
            if len(beyond):
                last = int(beyond[0])
        return last

    def _record(self, outcome: Outcome, reinitialised: bool, turn: int,
                extra: Mapping[str, float] | None = None) -> None:
        solution = outcome.solution
        self._diagnostics = {
            "status": float(solution.status),
            "iterations": float(outcome.iterations),
            "cost": solution.cost,
            "band_size": float(len(solution.band)),
            "band_duration": solution.band.duration,
            "obstacles": float(outcome.obstacles),
            "solve_time": outcome.solve_time,
            "reinitialised": float(reinitialised),
            "goal_reached": 0.0,
            "dynamic_obstacles": float(outcome.dynamic_obstacles),
            "preferred_turn": float(turn),
        }
        self._diagnostics.update(extra or {})

