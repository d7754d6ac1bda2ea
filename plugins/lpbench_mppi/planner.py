"""The MPPI local planner: each :meth:`MPPIPlanner.compute` builds the local costmap around the robot,
takes the part of the plan near it, shifts the warm start by the time since the previous call and runs
the optimizer (nav2's MPPIController::computeVelocityCommands)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from lpbench_core.costmap import CostmapSettings, LocalCostmap
from lpbench_core.errors import PlanningFailed, UserError
from lpbench_core.geometry import FloatArray, Footprint, Path, Pose2D, Twist
from lpbench_core.maps import KnownMap
from lpbench_core.observation import Observation
from lpbench_core.robot import RobotModel
from lpbench_core.scenario import RunSettings

from .critics import Critic, make_critics
from .motion import Constraints
from .optimizer import Optimizer, OptimizerSettings, Problem
from .plan import PathHandler, densify, path_length

NOISE_STREAM = 0x4D505049
"""Mixed with the trial's seed into the noise generator's seed ("MPPI"), so that the planner's noise is a
stream of its own, apart from the simulator's, which the same seed starts."""


@dataclass(frozen=True)
class Config:
    """Everything a planner is built from: checked settings, the padded footprint, the critics."""

    optimizer: OptimizerSettings
    costmap: CostmapSettings
    footprint: Footprint
    critics: list[Critic]
    prune_distance: float


def configure(params: Mapping[str, Any], robot: RobotModel, settings: RunSettings) -> Config:
    """The planner's configuration from nav2-named ``params``; a :class:`UserError` names the first broken one."""
    constraints = Constraints.from_params(params, robot.limits)
    optimizer = OptimizerSettings.from_params(params, constraints, settings.control_period)
    costmap = CostmapSettings.from_params(params, "mppi")
    footprint = costmap.padded(robot.footprint)
    critics = make_critics(list(params["critics"]), params, constraints, footprint, costmap)
    prune_distance = float(params["prune_distance"])
    if prune_distance <= 0:
        raise UserError(f"mppi: prune_distance must be > 0, got {prune_distance}")
    return Config(optimizer, costmap, footprint, critics, prune_distance)


def check_params(params: Mapping[str, Any], robot: RobotModel) -> None:
    """Raise a :class:`UserError` for parameters no planner can be built with."""
    configure(params, robot, RunSettings())


class MPPIPlanner:
    """A :class:`~lpbench_core.interfaces.LocalPlanner` following nav2's MPPI controller, with its parameter names.

    ``last_trajectory`` is the (T, 3) optimal trajectory (map) of the last cycle, empty after a failed one.
    """

    def __init__(self, params: Mapping[str, Any], robot: RobotModel, settings: RunSettings, seed: int = 0) -> None:
        self.config = configure(params, robot, settings)
        self.xy_goal_tolerance = settings.xy_goal_tolerance
        self.optimizer = Optimizer(self.config.optimizer, self.config.critics,
                                   np.random.default_rng([seed, NOISE_STREAM]))
        self.last_trajectory: FloatArray = np.empty((0, 3))
        self._handler: PathHandler | None = None
        self._goal: Pose2D | None = None
        self._known_map: KnownMap | None = None
        self._last_time: float | None = None
        self._diagnostics: dict[str, float] = {}

    def set_plan(self, path: Path, goal: Pose2D, known_map: KnownMap) -> None:
        """Follow ``path`` (map frame, densified to the costmap's resolution) to ``goal``; a new goal starts
        the optimizer afresh, a replan towards the same one keeps its warm start."""
        poses = densify(path.poses, self.config.costmap.resolution)
        self._handler = PathHandler(poses, goal, self.config.prune_distance)
        if goal != self._goal:
            self.optimizer.reset()
        self._goal = goal
        self._known_map = known_map

    def compute(self, obs: Observation) -> Twist:
        if self._handler is None or self._known_map is None:
            raise RuntimeError("MPPIPlanner.compute() called before set_plan()")
        elapsed = self._elapsed(obs.t)
        self.optimizer.shift(elapsed)
        settings = self.config.costmap
        costmap = LocalCostmap.build(settings, self.config.footprint.inscribed_radius, obs.pose, self._known_map,
                                     obs.scan_points_in_map())
        self.last_trajectory = np.empty((0, 3))
        self._diagnostics = {"elapsed": elapsed}
        path = self._handler.transformed(obs.pose, max(settings.width, settings.height) / 2)
        length = path_length(path)
        problem = Problem(obs.pose, obs.velocity.vx, obs.velocity.wz, path, length, costmap, self.xy_goal_tolerance)
        self._diagnostics["path_length"] = length
        try:
            result = self.optimizer.evaluate(problem)
        except PlanningFailed:
            self._diagnostics.update({"failed": 1.0, "fallbacks": float(self.config.optimizer.retry_attempt_limit + 1)})
            raise
        self.last_trajectory = result.trajectory
        self._diagnostics.update({
            "cost": sum(result.critic_costs.values()),
            **{f"critic.{name}": cost for name, cost in result.critic_costs.items()},
            "iterations": float(result.iterations),
            "fallbacks": float(result.fallbacks),
            "collisions": float(result.collisions),
            "failed": 0.0,
        })
        return Twist(vx=result.vx, wz=result.wz)

    def local_plan(self) -> FloatArray:
        """The optimal trajectory of the last cycle, (T, 3) poses in ``map``; empty after a failed cycle."""
        return self.last_trajectory

    def diagnostics(self) -> Mapping[str, float]:
        """Last cycle: the optimal trajectory's total and per-critic cost (``critic.<Name>``), iterations run,
        fallbacks (resets), rollouts in collision, whether it failed, the path length seen (m) and the time
        the warm start was shifted by (s)."""
        return dict(self._diagnostics)

    def _elapsed(self, t: float) -> float:
        """Sim time (s) since the previous call; 0 on the first."""
        previous, self._last_time = self._last_time, t
        return 0.0 if previous is None or t <= previous else t - previous
