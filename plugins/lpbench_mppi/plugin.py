"""Registers the ``mppi`` local planner (nav2_mppi_controller's MPPIController). Nothing heavy is imported here.

Parameters carry nav2's names (``FollowPath.*`` keys without the prefix; critic parameters as
``<Critic>.<name>``; the local costmap's as ``local_costmap.*``, shared with DWB through
:mod:`lpbench_core.costmap`). Optimizer parameters take nav2's code defaults; the critics, their order and
their parameters are those of the configuration nav2_mppi_controller's README ships (the nav2_bringup
one), so CostCritic checks the full footprint (``consider_footprint: true``) as it must for a 0.90 m x
0.586 m base. Where lpbench departs from nav2, and why, is in ``docs/mppi.md``; in short:

- the defaults drive at the robot's top speed, 1.0 m/s, as DWB's and TEB's do, with the parameters nav2's
  tuning guide ties to the top speed scaled to it (:data:`TOP_SPEED`); nav2's own values are
  :data:`NAV2_DEFAULTS`;
- the velocity and acceleration limits a planner is built with are nav2's values intersected with the
  robot's (the MiR100's wz 1.5 rad/s and reverse 0.3 m/s are below nav2's 1.9 and 0.35), since the drive
  enforces the robot's anyway and rollouts the base cannot follow mislead the critics;
- the control period is the trial's (``1 / run.control_rate``, nav2's ``1 / controller_frequency``), and
  the warm start is shifted by the sim time elapsed since the previous call (one place at 20 Hz, as nav2);
- the path nav2's controller server prunes and hands over is pruned here (``prune_distance``, m);
- noise comes from a numpy Generator seeded with the trial's seed, so a trial is reproducible.

Accepted and ignored (a nav2 file holds them; they configure what lpbench has no use for):
``visualize``, ``TrajectoryVisualizer.*``, ``publish_optimal_trajectory``, ``publish_critics_stats``,
``critic_index_to_visualize`` (publishers), ``vy_std``/``vy_max``/``ay_max``/``ay_min`` (holonomic models
only), the Ackermann model's ``min_turning_r`` (``AckermannConstraints.*`` or its own name's),
``PathAngleCritic.forward_preference`` (Humble's name for ``mode`` 0 / 1; set ``mode``),
``xy_goal_tolerance`` (the runner's goal tolerance governs, as for DWB), and the critics'
``inflation_layer_name`` (which of a costmap's inflation layers to read; lpbench's has one).
"""

from __future__ import annotations

from typing import Any, Mapping

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.robot import RobotModel, load_robot
from lpbench_core.scenario import RunSettings

CRITICS = ["ConstraintCritic", "CostCritic", "GoalCritic", "GoalAngleCritic", "PathAlignCritic", "PathFollowCritic",
           "PathAngleCritic", "PreferForwardCritic"]
"""nav2's shipped critic list, in its order. TwirlingCritic, ObstaclesCritic (the obstacle critic of nav2
Humble's shipped list, CostCritic's predecessor) and VelocityDeadbandCritic are available, off by default
as there; their parameters take nav2's code defaults."""

NAV2_DEFAULTS: dict[str, Any] = {
    # Optimizer (s, m/s, rad/s, m/s², rad/s²)
    "batch_size": 2000,
    "time_steps": 56,
    "model_dt": 0.05,
    "iteration_count": 1,
    "temperature": 0.3,
    "gamma": 0.015,
    "vx_std": 0.2,
    "wz_std": 0.4,
    "vx_max": 0.5,
    "vx_min": -0.35,
    "wz_max": 1.9,
    "ax_max": 3.0,
    "ax_min": -3.0,
    "az_max": 3.5,
    "motion_model": "DiffDrive",
    "retry_attempt_limit": 1,
    "regenerate_noises": False,
    "open_loop": False,
    "sgf_order": 2,
    "clamp_raw_controls": False,
    "prune_distance": 1.5,
    "critics": list(CRITICS),
    # critics
    "ConstraintCritic.enabled": True,
    "ConstraintCritic.cost_power": 1,
    "ConstraintCritic.cost_weight": 4.0,
    "CostCritic.enabled": True,
    "CostCritic.cost_power": 1,
    "CostCritic.cost_weight": 3.81,
    "CostCritic.critical_cost": 300.0,
    "CostCritic.near_collision_cost": 253,
    "CostCritic.consider_footprint": True,
    "CostCritic.collision_cost": 1000000.0,
    "CostCritic.near_goal_distance": 1.0,
    "CostCritic.trajectory_point_step": 2,
    "GoalCritic.enabled": True,
    "GoalCritic.cost_power": 1,
    "GoalCritic.cost_weight": 5.0,
    "GoalCritic.threshold_to_consider": 1.4,
    "GoalAngleCritic.enabled": True,
    "GoalAngleCritic.cost_power": 1,
    "GoalAngleCritic.cost_weight": 3.0,
    "GoalAngleCritic.threshold_to_consider": 0.5,
    "GoalAngleCritic.symmetric_yaw_tolerance": False,
    "PathAlignCritic.enabled": True,
    "PathAlignCritic.cost_power": 1,
    "PathAlignCritic.cost_weight": 14.0,
    "PathAlignCritic.max_path_occupancy_ratio": 0.05,
    "PathAlignCritic.trajectory_point_step": 4,
    "PathAlignCritic.threshold_to_consider": 0.5,
    "PathAlignCritic.offset_from_furthest": 20,
    "PathAlignCritic.use_path_orientations": False,
    "PathFollowCritic.enabled": True,
    "PathFollowCritic.cost_power": 1,
    "PathFollowCritic.cost_weight": 5.0,
    "PathFollowCritic.offset_from_furthest": 5,
    "PathFollowCritic.threshold_to_consider": 1.4,
    "PathAngleCritic.enabled": True,
    "PathAngleCritic.cost_power": 1,
    "PathAngleCritic.cost_weight": 2.0,
    "PathAngleCritic.offset_from_furthest": 4,
    "PathAngleCritic.threshold_to_consider": 0.5,
    "PathAngleCritic.max_angle_to_furthest": 1.0,
    "PathAngleCritic.mode": 0,
    "PreferForwardCritic.enabled": True,
    "PreferForwardCritic.cost_power": 1,
    "PreferForwardCritic.cost_weight": 5.0,
    "PreferForwardCritic.threshold_to_consider": 0.5,
    "TwirlingCritic.enabled": True,
    "TwirlingCritic.cost_power": 1,
    "TwirlingCritic.cost_weight": 10.0,
    "ObstaclesCritic.enabled": True,
    "ObstaclesCritic.cost_power": 1,
    "ObstaclesCritic.repulsion_weight": 1.5,
    "ObstaclesCritic.critical_weight": 20.0,
    "ObstaclesCritic.consider_footprint": False,
    "ObstaclesCritic.collision_cost": 100000.0,
    "ObstaclesCritic.collision_margin_distance": 0.1,
    "ObstaclesCritic.near_goal_distance": 0.5,
    "VelocityDeadbandCritic.enabled": True,
    "VelocityDeadbandCritic.cost_power": 1,
    "VelocityDeadbandCritic.cost_weight": 35.0,
    "VelocityDeadbandCritic.deadband_velocities": [0.0, 0.0, 0.0],
    # local costmap (nav2_costmap_2d; m): nav2_bringup's inflation, DWB's 5 m window
    "local_costmap.width": 5.0,
    "local_costmap.height": 5.0,
    "local_costmap.resolution": 0.05,
    "local_costmap.footprint_padding": 0.01,
    "local_costmap.inflation_layer.inflation_radius": 0.7,
    "local_costmap.inflation_layer.cost_scaling_factor": 3.0,
}
"""nav2's values: its code defaults for the optimizer and nav2_bringup's shipped critics (the costmap window
is DWB's 5 m)."""

TOP_SPEED: dict[str, Any] = {
    "vx_max": 1.0,
    "vx_std": 0.4,
    "prune_distance": 3.0,
    "GoalCritic.threshold_to_consider": 2.8,
    "PathFollowCritic.threshold_to_consider": 2.8,
    "local_costmap.width": 6.0,
    "local_costmap.height": 6.0,
}
"""The MiR100's top speed (m/s) and what nav2's tuning guide ties to it, scaled from nav2's values at 0.5 m/s.
A rollout at top speed reaches ``vx_max * time_steps * model_dt`` ahead: 1.4 m at nav2's values, 2.8 m here.
nav2 sets the Goal and PathFollow critics' thresholds to that distance and ``prune_distance`` just beyond
it; its guide asks for a costmap reaching it on every side (6 m across) and a velocity noise growing with
the top speed (``vx_std``, doubled with it). At nav2's ``vx_std`` the planner settles near 0.55 m/s."""

DEFAULTS: dict[str, Any] = {**NAV2_DEFAULTS, **TOP_SPEED}

IGNORED = ("visualize", "TrajectoryVisualizer.*", "publish_optimal_trajectory", "critic_index_to_visualize",
           "vy_std", "vy_max", "ay_max", "ay_min", "PathAngleCritic.forward_preference", "xy_goal_tolerance",
           "*.inflation_layer_name", "*.min_turning_r",
           "publish_critics_stats")
"""nav2 keys accepted and ignored (see the module's docstring)."""


def make_mppi(params: Mapping[str, Any], robot: RobotModel, settings: RunSettings | None = None,
              seed: int = 0) -> Any:
    """An :class:`~lpbench_mppi.planner.MPPIPlanner` for ``robot`` with nav2-named ``params``, its control
    period and goal tolerance from the trial's ``settings`` (the defaults' when ``None``), its noise seeded
    by the trial's ``seed``."""
    from .planner import MPPIPlanner

    return MPPIPlanner(params, robot, settings or RunSettings(), seed)


def check_mppi(params: Mapping[str, Any]) -> None:
    """nav2's rules for MPPI's parameters (a :class:`UserError` naming the first broken one), checked
    without drawing any noise."""
    from .planner import check_params

    check_params(params, load_robot())


@hookimpl
def lpbench_local_planners() -> list[LocalPlannerComponent]:
    return [
        LocalPlannerComponent(
            name="mppi",
            factory=make_mppi,
            description="Model predictive path integral control (nav2 MPPI): sampled control sequences "
                        "scored by critics on a local costmap",
            defaults=DEFAULTS,
            ignored=IGNORED,
            module="lpbench_mppi.planner",
            check=check_mppi,
        )
    ]
