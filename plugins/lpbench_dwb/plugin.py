"""Registers the ``dwb`` local planner. FCL and SciPy are imported only when a planner is built.

Parameters carry nav2's names (``FollowPath.*`` keys without the prefix; critic parameters as
``<Critic>.<name>``; the local costmap's as ``local_costmap.*``) and nav2's defaults, with these
exceptions:

- velocity and acceleration limits are the paper's MiR100 (max_vel_x 1.0 m/s, max_vel_theta 1.5 rad/s,
  acc_lim_x 2.0 m/s², acc_lim_theta 2.5 rad/s², decel -2.0 / -2.5) where nav2 defaults to 0;
- critics and their scales, the granularities and the align critics' forward_point_distance are those of
  nav2's tutorial configuration (nav2_bringup's nav2_params.yaml), except that ObstacleFootprint takes
  BaseObstacle's place: BaseObstacle checks the cell under the base's centre against the inscribed radius
  (0.303 m with the 0.01 m footprint padding), so the corners of a 0.90 x 0.586 m base reach 0.24 m
  further and it drives its front into obstacles straight ahead. nav2 weights ObstacleFootprint
  ``resolution * scale`` (BaseObstacle: ``scale``), so its scale 0.4 gives BaseObstacle's weight of 0.02
  per unit of cost;
- ObstacleFootprint also rejects a rollout whose footprint touches an obstacle between costmap cells
  (an exact FCL test, lpbench_dwb.critics.obstacles);
- the local costmap is 5 m square (nav2's tutorial: 3 m), so rollouts at 1 m/s over 1.7 s stay on it;
- the LimitedAccelGenerator's window spans the time since the previous cycle up to ``sim_period``
  (nav2: always ``sim_period``); at the runner's fixed control rate the two are the same, also in the
  first cycle after a recovery behaviour.

As in nav2, the StandardTrajectoryGenerator is the default: the window spans what the limits reach in
``sim_time`` and each rollout accelerates to its sample, so different speeds end apart. With the
LimitedAccelGenerator the window is one control period wide (here ±0.1 m/s and ±0.125 rad/s about the
current twist) and its samples, held for ``sim_time``, end within a few costmap cells of each other: many
score alike, and nav2 drives the earliest of equal totals, the slowest. Set ``trans_stopped_velocity`` to
at most ``|decel_lim_x| * sim_period`` with it, or RotateToGoal demands a stop the window cannot reach.

ROS-only settings (transform_tolerance, debug_trajectory_details, publishers, goal checkers) do not exist
here: lpbench's runner judges goal arrival. What nav2 derives from the controller server, DWB takes from
the trial's run settings: ``sim_period`` is the control period (``1 / control_rate``, nav2's
``1 / controller_frequency``) and RotateToGoal's ``xy_goal_tolerance`` is the runner's. A nav2 file's
``FollowPath.xy_goal_tolerance`` is accepted and ignored: set ``run.xy_goal_tolerance`` instead. So are
``default_critic_namespaces`` (the names in ``critics`` are dwb_critics' critics, which lpbench
implements; a critic of another package is refused by its name) and ``marker_lifetime`` (a publisher's).
"""

from __future__ import annotations

from typing import Any, Mapping

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.robot import RobotModel, load_robot
from lpbench_core.scenario import RunSettings

DEFAULTS: dict[str, Any] = {
    # KinematicParameters (m/s, rad/s, m/s², rad/s²)
    "min_vel_x": 0.0,
    "min_vel_y": 0.0,
    "max_vel_x": 1.0,
    "max_vel_y": 0.0,
    "max_vel_theta": 1.5,
    "min_speed_xy": 0.0,
    "max_speed_xy": 1.0,
    "min_speed_theta": 0.0,
    "acc_lim_x": 2.0,
    "acc_lim_y": 0.0,
    "acc_lim_theta": 2.5,
    "decel_lim_x": -2.0,
    "decel_lim_y": 0.0,
    "decel_lim_theta": -2.5,
    # XYThetaIterator
    "vx_samples": 20,
    "vy_samples": 5,
    "vtheta_samples": 20,
    # trajectory generator
    "trajectory_generator_name": "dwb_plugins::StandardTrajectoryGenerator",
    "sim_time": 1.7,
    "discretize_by_time": False,
    "time_granularity": 0.5,
    "linear_granularity": 0.05,
    "angular_granularity": 0.025,
    "include_last_point": True,
    "limit_vel_cmd_in_traj": False,
    # DWBLocalPlanner
    "critics": ["RotateToGoal", "Oscillation", "ObstacleFootprint", "GoalAlign", "PathAlign", "PathDist", "GoalDist"],
    "prune_plan": True,
    "prune_distance": 2.0,
    "shorten_transformed_plan": True,
    "forward_prune_distance": 2.0,
    "short_circuit_trajectory_evaluation": True,
    "trans_stopped_velocity": 0.25,
    "path_length_tolerance": 1.0,
    # critics
    "RotateToGoal.scale": 32.0,
    "RotateToGoal.slowing_factor": 5.0,
    "RotateToGoal.lookahead_time": -1.0,
    "Oscillation.scale": 1.0,
    "Oscillation.oscillation_reset_dist": 0.05,
    "Oscillation.oscillation_reset_angle": 0.2,
    "Oscillation.oscillation_reset_time": -1.0,
    "Oscillation.x_only_threshold": 0.05,
    "BaseObstacle.scale": 0.02,
    "BaseObstacle.sum_scores": False,
    "ObstacleFootprint.scale": 0.4,
    "ObstacleFootprint.sum_scores": False,
    "GoalAlign.scale": 24.0,
    "GoalAlign.forward_point_distance": 0.1,
    "GoalAlign.aggregation_type": "last",
    "PathAlign.scale": 32.0,
    "PathAlign.forward_point_distance": 0.1,
    "PathAlign.aggregation_type": "last",
    "PathDist.scale": 32.0,
    "PathDist.aggregation_type": "last",
    "GoalDist.scale": 24.0,
    "GoalDist.aggregation_type": "last",
    "PreferForward.scale": 1.0,
    "PreferForward.penalty": 1.0,
    "PreferForward.strafe_x": 0.1,
    "PreferForward.strafe_theta": 0.2,
    "PreferForward.theta_scale": 10.0,
    "Twirling.scale": 1.0,
    # local costmap (nav2_costmap_2d; m)
    "local_costmap.width": 5.0,
    "local_costmap.height": 5.0,
    "local_costmap.resolution": 0.05,
    "local_costmap.footprint_padding": 0.01,
    "local_costmap.inflation_layer.inflation_radius": 0.55,
    "local_costmap.inflation_layer.cost_scaling_factor": 10.0,
}


IGNORED = ("xy_goal_tolerance", "default_critic_namespaces", "marker_lifetime")
"""nav2 parameters accepted and ignored (see the module's docstring)."""


def make_dwb(params: Mapping[str, Any], robot: RobotModel, settings: RunSettings | None = None) -> Any:
    """A :class:`~lpbench_dwb.planner.DWBPlanner` for ``robot`` with nav2-named ``params``, its control
    period and goal tolerance from the trial's ``settings`` (the defaults' when ``None``)."""
    from .planner import DWBPlanner

    settings = settings or RunSettings()
    return DWBPlanner({**params, "sim_period": settings.control_period,
                       "xy_goal_tolerance": settings.xy_goal_tolerance}, robot)


def check_dwb(params: Mapping[str, Any]) -> None:
    """nav2's rules for DWB's parameters (a :class:`UserError` naming the first broken one): a planner
    built for the bundled robot, which is cheap."""
    make_dwb(params, load_robot())


@hookimpl
def lpbench_local_planners() -> list[LocalPlannerComponent]:
    return [
        LocalPlannerComponent(
            name="dwb",
            factory=make_dwb,
            description="Dynamic window (nav2 DWB): sampled velocities rolled out and scored by critics on a local costmap",
            defaults=DEFAULTS,
            ignored=IGNORED,
            module="lpbench_dwb.planner",
            check=check_dwb,
        )
    ]
