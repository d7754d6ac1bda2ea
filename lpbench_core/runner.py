"""The closed-loop trial runner: plan, then observe -> compute -> apply -> step, judged by the runner.

The runner, not the planner, decides how a trial ends, so every planner meets the same goal checker,
collision test, timeout and stuck rule. Planners see only :class:`~lpbench_core.observation.Observation`,
the known map and the global path.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from .components import Component, MetricComponent
from .errors import PlanningFailed
from .geometry import Path, Pose2D, Twist, distances_to_polyline, wrap_angle
from .interfaces import GlobalPlanner, LocalPlanner, Metric, Simulator
from .maps import KnownMap
from .observation import GroundTruth, Observation
from .outcome import Outcome, TrialOutcome
from .params import merge_params
from .registry import Registry, kind_label
from .robot import RobotModel, load_robot
from .scenario import ComponentConfig, RunSettings, Scenario
from .trace import PlanRecord, Trace, TraceRecorder


@dataclass(frozen=True)
class TrialResult:
    """A finished trial: its scenario, trace and metric values."""

    scenario: Scenario
    trace: Trace
    metrics: Mapping[str, float]


FOOTPRINT_CLEARING = 0.05
"""Margin (m) around the footprint within which scan returns are not taken as obstacles for replanning:
about the half-diagonal of a map cell, which a sensed point grows into on the map."""


def due(t: float, last: float, rate: float) -> bool:
    """Whether something done at ``rate`` (Hz), last at ``last`` (s), is due at ``t`` (s); sums of control
    periods fall short of whole periods by rounding, which the tolerance absorbs."""
    return t - last >= 1.0 / rate - 1e-9


class TrialEnded(Exception):
    """Raised inside the loop to end the trial with an outcome."""

    def __init__(self, outcome: Outcome, message: str) -> None:
        super().__init__(message)
        self.outcome = TrialOutcome(outcome, message)


def resolve(registry: Registry, kind: Any, config: ComponentConfig) -> tuple[Component, dict[str, Any]]:
    """The component of a config and its parameters (defaults merged with the user's, checked)."""
    component: Component = registry.get(kind, config.plugin)
    return component, merge_params(component.defaults, config.params, f"{kind_label(kind)} {config.plugin!r}")


class TrialLoop:
    """One trial's state while it runs."""

    def __init__(self, sim: Simulator, global_planner: GlobalPlanner, local_planner: LocalPlanner,
                 goal: Pose2D, settings: RunSettings, seed: int, robot: RobotModel) -> None:
        self.sim, self.gp, self.lp, self.robot = sim, global_planner, local_planner, robot
        self.goal, self.settings, self.seed = goal, settings, seed
        self.recorder = TraceRecorder()
        self.known: KnownMap = sim.known_map()
        self.replans = 0
        self.t_goal_received = sim.time
        self.last_plan_t = -math.inf
        self.last_check_t = -math.inf
        self.path: Path | None = None
        self.pending: deque[tuple[float, Twist]] = deque()

    def sensed_points(self, obs: Observation) -> np.ndarray:
        """Scan returns in ``map``, less those within :data:`FOOTPRINT_CLEARING` of the footprint: the robot
        stands there, so they are noise or the robot itself (as a costmap clears the robot's footprint)."""
        local = obs.scan_points()
        outside = ~self.robot.footprint.contains(local, FOOTPRINT_CLEARING)
        return obs.pose.transform_points(local[outside])

    def plan(self, obs: Observation, reason: str) -> None:
        """Plan from the localised pose; replans also mark what the lasers see as occupied. A failure
        raises :class:`PlanningFailed`."""
        known = self.known if reason == "initial" else self.known.with_points(self.sensed_points(obs))
        started = time.perf_counter()
        try:
            path = self.gp.plan(obs.pose, self.goal, known, self.seed + len(self.recorder.plans))
        except PlanningFailed:
            raise
        except Exception as exc:
            raise TrialEnded(Outcome.ERROR, f"global planner raised {type(exc).__name__}: {exc}") from None
        self.recorder.plan(PlanRecord(obs.t, path, time.perf_counter() - started, reason))
        self.last_plan_t = obs.t
        self.path = path
        self.lp.set_plan(path, self.goal, known)

    def replan(self, obs: Observation, reason: str) -> None:
        """Plan anew; when that fails, back up (as nav2's BackUp recovery does) and try once more."""
        if self.replans >= self.settings.max_replans:
            raise TrialEnded(Outcome.PLANNER_FAILED, f"{reason}; gave up after {self.replans} replans")
        self.replans += 1
        try:
            self.plan(obs, f"replan: {reason}")
            return
        except PlanningFailed as exc:
            if self.settings.backup_distance <= 0.0:
                raise TrialEnded(Outcome.PLANNER_FAILED, f"global planner: {exc.reason}") from None
        self.back_up()
        try:
            self.plan(self.sim.observe(), f"replan after backing up: {reason}")
        except PlanningFailed as exc:
            raise TrialEnded(Outcome.PLANNER_FAILED, f"global planner, after backing up: {exc.reason}") from None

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

    def check_path(self, obs: Observation) -> None:
        """Replan when sensed obstacles block the path; when no other path is found, keep this one (the
        local planner may still find a way past)."""
        self.last_check_t = obs.t
        if self.replans >= self.settings.max_replans or not self.path_blocked(obs):
            return
        self.replans += 1
        try:
            self.plan(obs, "replan: path blocked by sensed obstacles")
        except PlanningFailed:
            pass

    def back_up(self) -> None:
        """Drive straight back ``backup_distance`` at ``backup_speed``, then stop (recorded as cycles)."""
        s = self.settings
        cycles = math.ceil(s.backup_distance / s.backup_speed / s.control_period)
        for command in [Twist(-s.backup_speed, 0.0)] * cycles + [Twist()]:
            self.recorder.cycle(self.sim.time, 0.0, command, {})
            self.pending.append((self.sim.time, command))
            self.step_cycle()

    def step_cycle(self) -> GroundTruth:
        """One control period of physics, applying due commands and recording every sample; a contact
        ends the trial."""
        for _ in range(self.settings.samples_per_cycle):
            while self.pending and self.pending[0][0] <= self.sim.time + 1e-9:
                self.sim.apply(self.pending.popleft()[1])
            self.sim.step(1.0 / self.settings.record_rate)
            gt = self.sim.ground_truth()
            self.recorder.sample(gt)
            if gt.contact:
                raise TrialEnded(Outcome.COLLISION, f"collided with {gt.contact} at t={gt.t:.2f} s")
        return gt

    def command(self, obs: Observation) -> tuple[Twist, float]:
        """The local planner's command and its compute time (s); faults end the trial."""
        started = time.perf_counter()
        try:
            cmd = self.lp.compute(obs)
        except PlanningFailed as exc:
            elapsed = time.perf_counter() - started
            if self.settings.replan == "never":
                raise TrialEnded(Outcome.PLANNER_FAILED, f"local planner: {exc.reason}") from None
            self.replan(obs, f"local planner: {exc.reason}")
            return Twist(), elapsed
        except Exception as exc:
            raise TrialEnded(Outcome.ERROR, f"local planner raised {type(exc).__name__}: {exc}") from None
        elapsed = time.perf_counter() - started
        if not isinstance(cmd, Twist):
            raise TrialEnded(Outcome.ERROR, f"local planner returned {type(cmd).__name__}, not a Twist")
        if not cmd.is_finite():
            raise TrialEnded(Outcome.ERROR, f"local planner returned a non-finite command {cmd}")
        if elapsed > self.settings.planner_budget:
            raise TrialEnded(
                Outcome.ERROR,
                f"local planner took {elapsed:.3f} s, over its budget of {self.settings.planner_budget} s",
            )
        return cmd, elapsed

    def delay(self, compute_s: float) -> float:
        latency = self.settings.latency
        if latency == "lockstep":
            return 0.0
        return compute_s if latency == "measured" else float(latency)

    def run(self) -> TrialOutcome:
        s = self.settings
        self.recorder.sample(self.sim.ground_truth())
        obs = self.sim.observe()
        try:
            self.plan(obs, "initial")
        except PlanningFailed as exc:
            raise TrialEnded(Outcome.PLANNER_FAILED, f"global planner: {exc.reason}") from None
        ref_pose, ref_t = self.sim.ground_truth().pose, self.sim.time
        progress_pose, progress_t = ref_pose, ref_t
        while True:
            t = self.sim.time
            if t - self.t_goal_received >= s.timeout:
                raise TrialEnded(Outcome.TIMEOUT, f"goal not reached within {s.timeout:g} s")
            obs = self.sim.observe()
            if (obs.pose.distance_to(self.goal) <= s.xy_goal_tolerance
                    and abs(wrap_angle(obs.pose.yaw - self.goal.yaw)) <= s.yaw_goal_tolerance):
                return TrialOutcome(Outcome.SUCCEEDED, f"goal reached at t={t:.2f} s")
            if s.replan == "rate" and due(t, self.last_plan_t, s.replan_rate):
                self.replan(obs, "periodic")
            elif s.replan == "on_blocked" and due(t, self.last_check_t, s.path_check_rate):
                self.check_path(obs)
            cmd, compute_s = self.command(obs)
            self.recorder.cycle(t, compute_s, cmd, self.lp.diagnostics())
            self.pending.append((t + self.delay(compute_s), cmd))
            gt = self.step_cycle()
            if gt.pose.distance_to(ref_pose) >= s.stuck_distance:
                ref_pose, ref_t = gt.pose, gt.t
            elif gt.t - ref_t >= s.stuck_window:
                raise TrialEnded(Outcome.STUCK, f"moved less than {s.stuck_distance} m in {s.stuck_window:g} s")
            if gt.pose.distance_to(progress_pose) >= s.progress_distance:
                progress_pose, progress_t = gt.pose, gt.t
            elif gt.t - progress_t >= s.progress_window and s.replan != "never":
                self.replan(self.sim.observe(), f"no progress: moved less than {s.progress_distance} m in "
                                                f"{s.progress_window:g} s")
                progress_pose, progress_t = gt.pose, gt.t


def run_trial(scenario: Scenario, registry: Registry, robot: RobotModel | None = None) -> TrialResult:
    """Run one trial and compute its metrics. Faults of components end the trial, never the process;
    user mistakes (unknown names, bad parameters) raise :class:`~lpbench_core.errors.UserError` first."""
    wall_start = time.perf_counter()
    world = registry.world(scenario.world)
    instance = world.instance(scenario.variant)
    task = world.task(scenario.task)
    local_c, local_p = resolve(registry, "local_planner", scenario.local_planner)
    global_c, global_p = resolve(registry, "global_planner", scenario.global_planner)
    sim_c, sim_p = resolve(registry, "simulator", scenario.simulator)
    metrics = build_metrics(registry, scenario.metrics)
    robot = robot or load_robot(scenario.robot, scenario.payload_mass)
    local_planner: LocalPlanner = local_c.factory(local_p, robot)
    global_planner: GlobalPlanner = global_c.factory(global_p, robot)
    sim: Simulator = sim_c.factory(sim_p)
    loop: TrialLoop | None = None
    try:
        sim.load(instance, robot, task.start, scenario.seed)
        loop = TrialLoop(sim, global_planner, local_planner, task.goal, scenario.settings, scenario.seed, robot)
        outcome = loop.run()
    except TrialEnded as ended:
        outcome = ended.outcome
    except Exception as exc:  # the simulator itself failed: the trial is lost, the process goes on
        outcome = TrialOutcome(Outcome.ERROR, f"simulator raised {type(exc).__name__}: {exc}")
    finally:
        t_end = sim.time if loop else 0.0
        sim.close()
    recorder = loop.recorder if loop else TraceRecorder()
    trace = recorder.freeze(
        start=task.start,
        goal=task.goal,
        outcome=outcome,
        t_goal_received=loop.t_goal_received if loop else 0.0,
        t_end=t_end,
        wall_time_s=time.perf_counter() - wall_start,
        meta={"replans": loop.replans if loop else 0},
    )
    return TrialResult(scenario, trace, compute_metrics(trace, metrics))


def build_metrics(registry: Registry, names: tuple[str, ...] | None) -> list[tuple[MetricComponent, Metric]]:
    """The metrics of ``names`` (every registered one when ``None``), built with their defaults."""
    chosen = names if names is not None else tuple(registry.names("metric"))
    return [(c, c.factory(dict(c.defaults))) for c in map(registry.metric, chosen)]


def compute_metrics(trace: Trace, metrics: list[tuple[MetricComponent, Metric]]) -> dict[str, float]:
    """Every metric's values on ``trace``; a metric that raises gives NaN and a note in ``trace.meta``."""
    values: dict[str, float] = {}
    for component, metric in metrics:
        try:
            values.update({k: float(v) for k, v in metric.compute(trace).items()})
        except Exception as exc:
            values.update({v.name: math.nan for v in component.values})
            errors = trace.meta.setdefault("metric_errors", [])
            assert isinstance(errors, list)
            errors.append(f"{component.name}: {type(exc).__name__}: {exc}")
    return values


def lost_trial(scenario: Scenario, registry: Registry, message: str, wall_time_s: float) -> TrialResult:
    """The result of a trial whose process was cut off or died: an empty trace with outcome ``error``."""
    task = registry.world(scenario.world).task(scenario.task)
    trace = TraceRecorder().freeze(start=task.start, goal=task.goal, outcome=TrialOutcome(Outcome.ERROR, message),
                                   t_goal_received=0.0, t_end=0.0, wall_time_s=wall_time_s)
    return TrialResult(scenario, trace, compute_metrics(trace, build_metrics(registry, scenario.metrics)))
