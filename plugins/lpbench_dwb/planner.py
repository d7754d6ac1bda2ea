"""The DWB local planner: sample the dynamic window, roll the samples out, let the critics pick one.

Each :meth:`DWBPlanner.compute` builds the local costmap around the robot, prunes the global plan, prepares
the critics, samples the velocities the acceleration limits reach within ``sim_time`` (one control period
with the LimitedAccelGenerator), simulates them for ``sim_time`` and drives the cheapest legal rollout
(nav2's DWBLocalPlanner::computeVelocityCommands).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from lpbench_core.costmap import CostmapSettings, LocalCostmap
from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Path, Pose2D, Twist
from lpbench_core.maps import KnownMap
from lpbench_core.observation import Observation
from lpbench_core.robot import RobotModel

from .critics import Frame, make_critics
from .kinematics import KinematicParameters, VelocitySampler
from .plan import GlobalPlan, PruneSettings
from .scoring import choose
from .trajectories import TrajectoryGenerator


class DWBPlanner:
    """A :class:`~lpbench_core.interfaces.LocalPlanner` following nav2's DWB, with its parameter names.

    ``last_trajectory`` is the (K, 3) rollout (map frame) behind the last command.
    """

    def __init__(self, params: Mapping[str, Any], robot: RobotModel) -> None:
        kinematics = KinematicParameters.from_params(params)
        self.sampler = VelocitySampler.from_params(params, kinematics)
        self.generator = TrajectoryGenerator.from_params(params, kinematics)
        self.costmap_settings = CostmapSettings.from_params(params, "dwb")
        self.prune_settings = PruneSettings.from_params(params)
        self.footprint = self.costmap_settings.padded(robot.footprint)
        self.critics = make_critics(list(params["critics"]), params, self.footprint)
        self.short_circuit = bool(params["short_circuit_trajectory_evaluation"])
        self.default_period = float(params["sim_period"])
        self.last_trajectory: FloatArray = np.empty((0, 3))
        self._plan: GlobalPlan | None = None
        self._goal = Pose2D(0.0, 0.0)
        self._known_map: KnownMap | None = None
        self._last_time: float | None = None
        self._diagnostics: dict[str, float] = {}

    def set_plan(self, path: Path, goal: Pose2D, known_map: KnownMap) -> None:
        """Follow ``path`` (map frame) to ``goal``; stateful critics start afresh."""
        self._plan = GlobalPlan(path.poses, self.prune_settings)
        self._goal = goal
        self._known_map = known_map
        for critic in self.critics:
            critic.reset()

    def compute(self, obs: Observation) -> Twist:
        if self._plan is None or self._known_map is None:
            raise RuntimeError("DWBPlanner.compute() called before set_plan()")
        period = self._period(obs.t)
        settings = self.costmap_settings
        scan = obs.scan_points_in_map()
        costmap = LocalCostmap.build(settings, self.footprint.inscribed_radius, obs.pose, self._known_map, scan)
        plan = self._plan.local_part(obs.pose, max(settings.width, settings.height) / 2)
        frame = Frame(obs.t, obs.pose, obs.velocity, self._goal, plan, costmap, self._known_map, scan)
        for critic in self.critics:
            critic.prepare(frame)
        twists = self.sampler.samples(obs.velocity, self.generator.window_time(period))
        rollouts = self.generator.roll_out(obs.pose, obs.velocity, twists)
        try:
            choice = choose(self.critics, rollouts, self.short_circuit)
        except PlanningFailed:
            self._debrief(frame, Twist())
            self.last_trajectory = np.empty((0, 3))
            self._diagnostics = {"samples": float(len(rollouts)), "legal": 0.0, "sim_period": period}
            raise
        vx, vy, wz = rollouts.commands[choice.index]
        command = Twist(vx=float(vx), wz=float(wz), vy=float(vy))
        self._debrief(frame, command)
        self.last_trajectory = rollouts.poses[choice.index, : rollouts.counts[choice.index]].copy()
        self._diagnostics = {
            "cost": choice.total,
            **{f"critic.{name}": score for name, score in choice.weighted.items()},
            "samples": float(choice.samples),
            "legal": float(choice.legal),
            "sim_period": period,
        }
        return command

    def local_plan(self) -> FloatArray:
        """The rollout behind the last command, (K, 3) poses in ``map``; empty after a failed cycle."""
        return self.last_trajectory

    def diagnostics(self) -> Mapping[str, float]:
        """Last cycle: total cost of the chosen rollout, each critic's weighted share, samples, legal ones,
        and ``sim_period`` (s, the LimitedAccelGenerator's window, see :meth:`_period`)."""
        return dict(self._diagnostics)

    def _period(self, t: float) -> float:
        """The time (s) the LimitedAccelGenerator's window spans: since the previous cycle, at most
        ``sim_period`` (nav2's fixed window, which a cycle after a recovery behaviour also gets), and
        ``sim_period`` before there is a previous cycle."""
        previous, self._last_time = self._last_time, t
        if previous is None or t <= previous:
            return self.default_period
        return min(t - previous, self.default_period)

    def _debrief(self, frame: Frame, command: Twist) -> None:
        for critic in self.critics:
            critic.debrief(frame, command)
