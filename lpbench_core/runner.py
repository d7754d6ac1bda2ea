"""The closed-loop trial runner: plan, then observe -> compute -> apply -> step, judged by the runner.

The runner, not the planner, decides how a trial ends, so every planner meets the same goal checker,
collision test, timeout and stuck rule. Planners see only :class:`~lpbench_core.observation.Observation`,
the known map and the global path.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import deque
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping

import numpy as np

from .components import Component, MetricComponent
from .errors import PlanningFailed, UserError
from .faults import ComponentFault, Guarded, call, optional_method
from .geometry import FloatArray, Path, Pose2D, Twist, distances_to_polyline, wrap_angle
from .interfaces import GlobalPlanner, LocalPlanner, Metric, Simulator
from .maps import KnownMap
from .observation import GroundTruth, Observation
from .outcome import Outcome, TrialOutcome
from .people import PeopleTracker, robot_caused, robot_velocity
from .provenance import component_origins, package_versions, trial_versions
from .recoveries import MOTION_STEP, RecoveryRecord, run_recovery
from .registry import Registry, kind_label
from .robot import RobotModel, load_robot
from .scenario import ComponentConfig, RunSettings, Scenario
from .trace import PlanRecord, Trace, TraceRecorder
from .world_measures import carried_difficulty


@dataclass(frozen=True)
class TrialResult:
    """A finished trial: its scenario, trace, metric values and the package versions it ran with (those of
    the process that ran it)."""

    scenario: Scenario
    trace: Trace
    metrics: Mapping[str, float]
    versions: Mapping[str, str] = field(default_factory=package_versions)


FOOTPRINT_CLEARING = 0.05
"""Margin (m) around the footprint within which scan returns are not taken as obstacles for replanning:
about the half-diagonal of a map cell, which a sensed point grows into on the map."""


def due(t: float, last: float, rate: float) -> bool:
    """Whether something done at ``rate`` (Hz), last at ``last`` (s), is due at ``t`` (s); sums of control
    periods fall short of whole periods by rounding, which the tolerance absorbs."""
    return t - last >= 1.0 / rate - 1e-9


REST_SPEED = 0.01
"""Odometry speeds (m/s, rad/s) under which the base counts as at rest before a recovery."""


class TrialEnded(Exception):
    """Raised inside the loop to end the trial with an outcome."""

    def __init__(self, outcome: Outcome, message: str) -> None:
        super().__init__(message)
        self.outcome = TrialOutcome(outcome, message)


def resolve(registry: Registry, kind: Any, config: ComponentConfig) -> tuple[Component, dict[str, Any]]:
    """The component of a config and its parameters (defaults merged with the user's, checked)."""
    component: Component = registry.get(kind, config.plugin)
    return component, component.parameters(config.params, f"{kind_label(kind)} {config.plugin!r}")


def component_configs(scenario: Scenario) -> dict[str, ComponentConfig]:
    """A scenario's components by kind, the keys under which a trace's ``meta["params"]`` records the
    parameters each ran with."""
    return {"local_planner": scenario.local_planner, "global_planner": scenario.global_planner,
            "simulator": scenario.simulator}


class TrialLoop:
    """One trial's state while it runs; also the :class:`~lpbench_core.recoveries.Body` the recovery
    behaviours drive."""

    def __init__(self, sim: Simulator, global_planner: GlobalPlanner, local_planner: LocalPlanner,
                 start: Pose2D, goal: Pose2D, settings: RunSettings, seed: int, plan_seed: int,
                 robot: RobotModel) -> None:
        self.sim, self.gp, self.lp, self.robot = sim, global_planner, local_planner, robot
        self.start, self.goal, self.settings, self.seed, self.plan_seed = start, goal, settings, seed, plan_seed
        self.footprint = robot.footprint
        self.control_period = settings.control_period
        self.recorder = TraceRecorder([laser.name for laser in robot.lasers])
        self.known: KnownMap = sim.known_map()
        self.replans = 0
        self.failures = 0
        self.recoveries: list[RecoveryRecord] = []
        self.failed_replans: list[dict[str, object]] = []
        """The runner's own replans that found no path: ``t`` (sim s), why it replanned, why the plan failed."""
        self.t_goal_received = sim.time
        self.last_plan_t = -math.inf
        self.last_check_t = -math.inf
        self.last_view_t = -math.inf
        self._local_plan = optional_method(local_planner, "local_plan")
        self.path: Path | None = None
        self.pending: deque[tuple[float, Twist]] = deque()
        self._map_outlines: np.ndarray | None = None
        self._touching: np.ndarray | None = None  # which people the robot touched at the last sample
        self.last: GroundTruth | None = None  # the last sample
        self.tracker = PeopleTracker(seed, settings.track_noise_xy, settings.track_noise_v) if settings.track_people \
            else None

    def returns_outside(self, obs: Observation) -> np.ndarray:
        """Scan returns (N, 2) in ``base_link``, less those within :data:`FOOTPRINT_CLEARING` of the
        footprint: the robot stands there, so they are noise or the robot itself (as a costmap clears the
        robot's footprint)."""
        local = obs.scan_points()
        return local[~self.robot.footprint.contains(local, FOOTPRINT_CLEARING)]

    def sensed_points(self, obs: Observation) -> np.ndarray:
        """:meth:`returns_outside` in ``map``."""
        return obs.pose.transform_points(self.returns_outside(obs))

    def plan_initial(self, obs: Observation) -> None:
        """The path the trial sets out on: with ``initial_path: scenario`` planned from the task's start
        with the scenario's plan seed, the same for every trial of the scenario; else from the localised
        pose with the trial's seed."""
        if self.settings.initial_path == "scenario":
            self._plan(self.start, obs.t, self.known, self.plan_seed, "initial")
        else:
            self._plan(obs.pose, obs.t, self.known, self.seed, "initial")

    def plan(self, obs: Observation, reason: str) -> None:
        """Plan from the localised pose on the map with what the lasers see marked as occupied, seeded by
        the trial; a failure raises :class:`PlanningFailed`."""
        known = self.known.with_points(self.sensed_points(obs))
        self._plan(obs.pose, obs.t, known, self.seed + len(self.recorder.plans), reason)

    def _plan(self, start: Pose2D, t: float, known: KnownMap, seed: int, reason: str) -> None:
        started = time.perf_counter()
        path = self.gp.plan(start, self.goal, known, seed)
        self.recorder.plan(PlanRecord(t, path, time.perf_counter() - started, reason))
        self.last_plan_t = t
        self.path = path
        self.lp.set_plan(path, self.goal, known)

    def recover(self, reason: str) -> None:
        """Answer a failure as nav2's behaviour tree does: run the next recovery behaviour (round robin
        over ``recoveries``), then plan anew from where the robot is; when that plan fails, answer that
        failure the same way. Ends the trial when ``max_recoveries`` failures have been answered."""
        s = self.settings
        while True:
            if self.failures >= s.max_recoveries:
                raise TrialEnded(Outcome.PLANNER_FAILED, f"{reason}; gave up after {self.failures} recoveries")
            step = f"replan: {reason}"
            if s.recoveries:
                name = s.recoveries[self.failures % len(s.recoveries)]
                self.come_to_rest()
                t = self.sim.time
                try:
                    result = run_recovery(name, self, s)
                except TrialEnded as ended:
                    self.recoveries.append(RecoveryRecord(t, self.sim.time, name, reason, f"ended the trial: {ended}"))
                    raise
                self.recoveries.append(RecoveryRecord(t, self.sim.time, name, reason, result))
                step = f"replan after {name}: {reason}"
            self.failures += 1
            try:
                self.plan(self.sim.observe(), step)
                return
            except PlanningFailed as exc:
                reason = f"global planner: {exc.reason}"

    def come_to_rest(self) -> None:
        """Command a stop until odometry shows the base at rest (as nav2's controller server zeroes the
        velocity when its controller fails), so that a recovery plans its motion from where the robot
        stands; for at most as long as braking from top speed takes, and one period more."""
        limits = self.robot.limits
        braking = max(limits.max_vel_x / -limits.decel_lim_x, limits.max_vel_theta / limits.acc_lim_theta)
        for _ in range(math.ceil(braking / self.control_period) + 1):
            velocity = self.sim.observe().velocity
            if abs(velocity.vx) < REST_SPEED and abs(velocity.wz) < REST_SPEED:
                return
            self.drive(Twist())

    def obstacle_points(self, within: float) -> np.ndarray:
        """The current scan's :meth:`returns_outside` and the map's obstacle outlines (every
        :data:`~lpbench_core.recoveries.MOTION_STEP`), those within ``within`` (m) of the localised pose,
        in ``base_link`` (for recoveries)."""
        obs = self.sim.observe()
        if self._map_outlines is None:
            self._map_outlines = self.known.outline_points(MOTION_STEP)
        points = np.vstack([self.returns_outside(obs), obs.pose.inverse().transform_points(self._map_outlines)])
        return points[np.hypot(points[:, 0], points[:, 1]) <= within]

    def drive(self, cmd: Twist) -> None:
        """Command ``cmd`` for one control period, recorded as a cycle that took no planner time."""
        self.recorder.cycle(self.sim.time, 0.0, cmd, {})
        self.pending.append((self.sim.time, cmd))
        self.step_cycle()

    def reset_local_planner(self) -> None:
        """Give the local planner the current path again: it starts afresh on it."""
        if self.path is not None:
            self.lp.set_plan(self.path, self.goal, self.known.with_points(self.sensed_points(self.sim.observe())))

    def path_blocked(self, obs: Observation) -> bool:
        """Whether a scan return lies closer to the path ahead of the robot than the footprint's inscribed
        radius: the robot cannot follow the path past it."""
        if self.path is None:
            return False
        points = self.sensed_points(obs)
        if not len(points):
            return False
        ahead = self.path.ahead_of(obs.pose.x, obs.pose.y)
        return bool(distances_to_polyline(points, ahead.xy).min() < self.robot.footprint.inscribed_radius)

    def replan_own(self, obs: Observation, reason: str) -> None:
        """A replan of the runner's own (blocked path, periodic), at most ``max_replans`` of them; when no
        other path is found, the old one stays (the local planner may still find a way past)."""
        if self.replans >= self.settings.max_replans:
            return
        self.replans += 1
        try:
            self.plan(obs, reason)
        except PlanningFailed as failed:
            self.failed_replans.append({"t": obs.t, "reason": reason, "message": str(failed)})

    def step_cycle(self) -> GroundTruth:
        """One control period of physics, applying due commands and recording every sample; a contact
        with an obstacle ends the trial, and so does running into a person."""
        for _ in range(self.settings.samples_per_cycle):
            while self.pending and self.pending[0][0] <= self.sim.time + 1e-9:
                self.sim.apply(self.pending.popleft()[1])
            self.sim.step(1.0 / self.settings.record_rate)
            gt = self.sim.ground_truth()
            self.recorder.sample(gt)
            self.last = gt
            if gt.contact:
                raise TrialEnded(Outcome.COLLISION, f"collided with {gt.contact} at t={gt.t:.2f} s")
            if gt.people is not None:
                self.check_people(gt)
        return gt

    def observe(self) -> Observation:
        """What the robot observes now, with the tracked people when the run tracks them (the tracker sees
        the people of the last sample, taken at this instant, that the scan returns fall on, placed in
        ``map`` by that sample's true pose)."""
        obs = self.sim.observe()
        last = self.last
        if self.tracker is not None and last is not None and last.people is not None:
            returns = last.pose.transform_points(obs.scan_points())
            obs = dataclasses.replace(obs, people=self.tracker.track(last.people, obs.t, returns))
        return obs

    def check_people(self, gt: GroundTruth) -> None:
        """End the trial when a contact with a person began with the robot running into them
        (:func:`~lpbench_core.people.robot_caused`); a person who walks into the robot is recorded, not an
        end (the metrics count both)."""
        people = gt.people
        assert people is not None
        began = people.contact if self._touching is None else people.contact & ~self._touching
        self._touching = people.contact
        if not began.any():
            return
        caused = robot_caused(np.array([gt.pose.x, gt.pose.y]), robot_velocity(gt.pose.yaw, gt.twist.vx),
                              people.xy[began], people.velocity[began])
        if caused.any():
            name = np.asarray(people.names)[began][caused][0]
            raise TrialEnded(Outcome.COLLISION, f"ran into person {name} at t={gt.t:.2f} s")

    def command(self, obs: Observation) -> tuple[Twist, float]:
        """The local planner's command and its compute time (wall s); faults end the trial, and so does a call
        that takes more than ``planner_budget`` s of CPU time (a runaway planner: CPU time, unlike wall time,
        does not grow when other jobs share the machine, so a busy machine ends no trial)."""
        started, cpu_started = time.perf_counter(), time.process_time()
        try:
            cmd = self.lp.compute(obs)
        except PlanningFailed as exc:
            elapsed = time.perf_counter() - started
            if self.settings.replan == "never":
                raise TrialEnded(Outcome.PLANNER_FAILED, f"local planner: {exc.reason}") from None
            self.recover(f"local planner: {exc.reason}")
            return Twist(), elapsed
        elapsed = time.perf_counter() - started
        if not isinstance(cmd, Twist):
            raise TrialEnded(Outcome.ERROR, f"local planner returned {type(cmd).__name__}, not a Twist")
        if not cmd.is_finite():
            raise TrialEnded(Outcome.ERROR, f"local planner returned a non-finite command {cmd}")
        cpu = time.process_time() - cpu_started
        if cpu > self.settings.planner_budget:
            raise TrialEnded(
                Outcome.ERROR,
                f"local planner took {cpu:.3f} s of CPU time, over its budget of {self.settings.planner_budget} s",
            )
        return cmd, elapsed

    def local_plan(self) -> FloatArray | None:
        """The local planner's current plan, (K, 3) poses in ``map``, when it offers one (``local_plan()``)."""
        if self._local_plan is None:
            return None
        plan = self._local_plan()
        if plan is None:
            return None
        poses = np.asarray(plan, dtype=float)
        if poses.ndim != 2 or poses.shape[1] < 3 or not np.isfinite(poses[:, :3]).all():
            raise TrialEnded(Outcome.ERROR, f"local planner's local_plan() returned {poses.shape} values, "
                                            "not finite (K, 3) poses")
        return poses[:, :3]

    def delay(self, compute_s: float) -> float:
        latency = self.settings.latency
        if latency == "lockstep":
            return 0.0
        return compute_s if latency == "measured" else float(latency)

    def finish(self) -> None:
        """After the last sample: the clearances the simulator's ground truth left to be measured now, all at
        once (``Simulator.clearances``)."""
        if clearances := optional_method(self.sim, "clearances"):
            self.recorder.fill_clearances(clearances)

    def run(self) -> TrialOutcome:
        s = self.settings
        first = self.sim.ground_truth()
        self.recorder.sample(first)
        self.last = first
        obs = self.observe()
        try:
            self.plan_initial(obs)
        except PlanningFailed as exc:
            raise TrialEnded(Outcome.PLANNER_FAILED, f"global planner: {exc.reason}") from None
        ref_pose, ref_t = self.sim.ground_truth().pose, self.sim.time
        progress_pose, progress_t = ref_pose, ref_t
        recovered = 0
        while True:
            t = self.sim.time
            if t - self.t_goal_received >= s.timeout:
                raise TrialEnded(Outcome.TIMEOUT, f"goal not reached within {s.timeout:g} s")
            obs = self.observe()
            if (obs.pose.distance_to(self.goal) <= s.xy_goal_tolerance
                    and abs(wrap_angle(obs.pose.yaw - self.goal.yaw)) <= s.yaw_goal_tolerance):
                return TrialOutcome(Outcome.SUCCEEDED, f"goal reached at t={t:.2f} s")
            if s.replan == "rate" and due(t, self.last_plan_t, s.replan_rate):
                self.replan_own(obs, "replan: periodic")
            elif s.replan == "on_blocked" and due(t, self.last_check_t, s.path_check_rate):
                self.last_check_t = obs.t
                if self.path_blocked(obs):
                    self.replan_own(obs, "replan: path blocked by sensed obstacles")
            cmd, compute_s = self.command(obs)
            self.recorder.cycle(t, compute_s, cmd, self.lp.diagnostics(), obs)
            if s.trace_rate > 0 and due(t, self.last_view_t, s.trace_rate):
                self.last_view_t = t
                self.recorder.view(obs, self.local_plan())
            self.pending.append((t + self.delay(compute_s), cmd))
            gt = self.step_cycle()
            if self.failures > recovered:  # a recovery is deliberate: judge progress from where it ended
                recovered = self.failures
                ref_pose = progress_pose = gt.pose
                ref_t = progress_t = gt.t
            if gt.pose.distance_to(ref_pose) >= s.stuck_distance:
                ref_pose, ref_t = gt.pose, gt.t
            elif gt.t - ref_t >= s.stuck_window:
                raise TrialEnded(Outcome.STUCK, f"moved less than {s.stuck_distance} m in {s.stuck_window:g} s")
            if gt.pose.distance_to(progress_pose) >= s.progress_distance:
                progress_pose, progress_t = gt.pose, gt.t
            elif gt.t - progress_t >= s.progress_window and s.replan != "never":
                self.recover(f"no progress: moved less than {s.progress_distance} m in {s.progress_window:g} s")


def run_trial(scenario: Scenario, registry: Registry, robot: RobotModel | None = None) -> TrialResult:
    """Run one trial and compute its metrics. Faults of components end the trial with outcome ``error``
    (the traceback in ``trace.meta["traceback"]``), never the process; user mistakes (unknown names, bad
    parameters) raise :class:`~lpbench_core.errors.UserError` first."""
    wall_start = time.perf_counter()
    world = registry.world(scenario.world)
    instance = world.instance(scenario.variant)
    task = world.task(scenario.task)
    configs = component_configs(scenario)
    resolved = {kind: resolve(registry, kind, config) for kind, config in configs.items()}
    metrics = metric_components(registry, scenario.metrics)
    robot = robot or load_robot(scenario.robot, scenario.payload_mass)
    components = component_origins(registry, scenario, [m.name for m in metrics])
    meta: dict[str, object] = {
        "components": components,
        "params": {kind: params for kind, (_, params) in resolved.items()} | {"settings": asdict(scenario.settings)},
    }
    if difficulty := carried_difficulty(world):  # a generated world's measures, kept with the trial
        meta["difficulty"] = difficulty
    labels = {kind: f"{kind_label(kind)} {config.plugin!r}" for kind, config in configs.items()}

    def build(kind: str, *args: Any) -> Any:
        component, params = resolved[kind]
        made = call(f"{labels[kind]} (its factory)", component.build, params, *args, settings=scenario.settings,
                    seed=scenario.seed)
        return Guarded(made, labels[kind])

    sim: Simulator | None = None
    loop: TrialLoop | None = None
    outcome: TrialOutcome | None = None
    t_end = 0.0
    try:
        local_planner: LocalPlanner = build("local_planner", robot)
        global_planner: GlobalPlanner = build("global_planner", robot)
        sim = build("simulator")
        sim.load(instance, robot, task.start, scenario.seed)
        loop = TrialLoop(sim, global_planner, local_planner, task.start, task.goal, scenario.settings, scenario.seed,
                         scenario.plan_seed, robot)
        try:
            outcome = loop.run()
        except TrialEnded as ended:
            outcome = ended.outcome
        loop.finish()
    except UserError:  # a component refused the user's parameters: the user's mistake, not a fault
        raise
    except Exception as exc:  # a component's fault, or lpbench's own: the trial is lost, the process goes on
        outcome = _fault_outcome(exc, meta)
    finally:
        if sim is not None:
            try:
                t_end = sim.time if loop else 0.0
                sim.close()
            except Exception as exc:
                if outcome is None or outcome.outcome is not Outcome.ERROR:
                    outcome = _fault_outcome(exc, meta)
    assert outcome is not None
    recorder = loop.recorder if loop else TraceRecorder()
    meta["replans"] = len(recorder.plans[1:])
    meta["recoveries"] = [r.to_dict() for r in loop.recoveries] if loop else []
    meta["failed_replans"] = loop.failed_replans if loop else []
    trace = recorder.freeze(
        start=task.start,
        goal=task.goal,
        outcome=outcome,
        t_goal_received=loop.t_goal_received if loop else 0.0,
        t_end=t_end,
        wall_time_s=time.perf_counter() - wall_start,
        meta=meta,
    )
    return TrialResult(scenario, trace, compute_metrics(trace, metrics), trial_versions(components))


def _fault_outcome(exc: Exception, meta: dict[str, object]) -> TrialOutcome:
    """Outcome ``error`` with the fault's one-line message; its traceback goes into ``meta``."""
    fault = exc if isinstance(exc, ComponentFault) else ComponentFault("lpbench's trial runner", exc)
    meta["traceback"] = fault.traceback
    return TrialOutcome(Outcome.ERROR, str(fault))


def metric_components(registry: Registry, names: tuple[str, ...] | None) -> list[MetricComponent]:
    """The metrics of ``names`` (every registered one when ``None``)."""
    return [registry.metric(name) for name in (names if names is not None else registry.names("metric"))]


def compute_metrics(trace: Trace, metrics: list[MetricComponent]) -> dict[str, float]:
    """Every metric's values on ``trace``, each built with its defaults; a metric whose factory or
    ``compute`` raises gives NaN and a one-line note (with file:line) in ``trace.meta["metric_errors"]``."""
    values: dict[str, float] = {}
    for component in metrics:
        label = f"metric {component.name!r}"
        try:
            metric: Metric = call(f"{label} (its factory)", component.build, dict(component.defaults))
            values.update({k: float(v) for k, v in call(label, metric.compute, trace).items()})
        except ComponentFault as fault:
            values.update({v.name: math.nan for v in component.values})
            errors = trace.meta.setdefault("metric_errors", [])
            assert isinstance(errors, list)
            errors.append(str(fault))
    return values


def lost_trial(scenario: Scenario, registry: Registry, message: str, wall_time_s: float) -> TrialResult:
    """The result of a trial whose process was cut off or died: an empty trace with outcome ``error``."""
    task = registry.world(scenario.world).task(scenario.task)
    metrics = metric_components(registry, scenario.metrics)
    components = component_origins(registry, scenario, [m.name for m in metrics])
    trace = TraceRecorder().freeze(start=task.start, goal=task.goal, outcome=TrialOutcome(Outcome.ERROR, message),
                                   t_goal_received=0.0, t_end=0.0, wall_time_s=wall_time_s,
                                   meta={"components": components})
    return TrialResult(scenario, trace, compute_metrics(trace, metrics), trial_versions(components))
