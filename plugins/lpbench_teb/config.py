"""Parameters of the TEB planner: the flat defaults the core validates against, and their typed view.

Names and defaults are those of teb_local_planner's ``teb_config.h`` (what its ROS 2 port starts with; the
dynamic_reconfigure file a ROS 1 user gets differs in ``obstacle_poses_affected`` 30,
``force_reinit_new_goal_angular`` 0.78, ``yaw_goal_tolerance`` 0.1 and ``include_dynamic_obstacles``
false), so a teb YAML file carries over, with these exceptions:

- ``penalty_epsilon`` is 0.1, as teb's ROS wiki gives it; both of teb's sources have 0.05;
- ``max_global_plan_lookahead_dist`` is 3.0 m, as teb's dynamic_reconfigure file and ROS wiki give it
  (``teb_config.h``: 1 m);

- the robot limits default to the MiR100 of the benchmarked paper (``max_vel_x`` 1.0 m/s,
  ``max_vel_x_backwards`` 0.2 m/s, ``max_vel_theta`` 1.5 rad/s, ``acc_lim_x`` 2.0 m/s²,
  ``acc_lim_theta`` 2.5 rad/s²) instead of teb's 0.4 / 0.2 / 0.3 / 0.5 / 0.5;
- ``footprint_model.line_start`` / ``line_end`` and ``footprint_model.vertices`` default to ``None``: the
  line is then derived from the robot's footprint, and the polygon is the robot's footprint (see
  :mod:`lpbench_teb.footprint`);
- ``max_samples`` is 33 (teb: 500): every band size is an NLP of its own, compiled once per process, so
  the sizes a band may take are all built when the planner is made (33 poses are three lookahead-long
  bands at full speed, see ``TebPlanner.expected_sizes``); building a larger one mid-trial would stall
  that cycle for a quarter of a second;
- ``obstacles_per_pose`` and the ``ipopt.*`` keys are lpbench's own: the number of nearest scan points
  each band pose is kept away from, and the IPOPT settings of one solve;
- ``weight_adapt_factor`` defaults to 1 (teb: 2): teb multiplies the obstacle weights by it in each of its
  ``no_outer_iterations`` rounds, and runs them all; at 1 the weights stay and lpbench's rounds stop once
  a solve converges, which is usually after the first. At 2 every round is solved: in the office (seed
  1) a cycle took 9.3 ms on average instead of 6.3 (:mod:`lpbench_teb.planner`);
- ``include_dynamic_obstacles`` defaults to ``True``: teb's dynamic_reconfigure file
  (``TebLocalPlannerReconfigure.cfg``, the default a ROS user gets) has ``False``, its ``teb_config.h``
  constructor ``True``. lpbench's TEB uses the people a run tracks (``Observation.people``, run setting
  ``track_people``) whenever the run provides them; without them nothing changes. Set it ``False`` to
  treat tracked people as the scan shows them, as static points;
- ``max_dynamic_obstacles`` and ``dynamic_obstacle_clearing_margin`` are lpbench's own: how many tracked
  people (those predicted to come nearest the band) the problem holds (5: a fixed number of slots, so
  that one compiled problem per band size serves every cycle), and how far (m) beyond a used person's
  radius scan returns around their tracked position are taken for that person and dropped from the
  static points (0.15 m: three standard deviations of the runner's default tracking error,
  ``track_noise_xy`` 0.05 m); see :mod:`lpbench_teb.planner`. ``weight_dynamic_obstacle``,
  ``weight_dynamic_obstacle_inflation`` and ``dynamic_obstacle_inflation_dist`` are teb's, with its
  defaults (50, 0.1, 0.6 m);
- ``enable_homotopy_class_planning`` defaults to ``False`` (teb: ``True``): with it on, teb optimises bands
  in up to ``max_number_classes`` homotopy classes every cycle and follows the cheapest, which multiplies
  a cycle's solves by up to that number. lpbench's TEB models it with teb's keys and defaults
  (:mod:`lpbench_teb.homotopy`, :mod:`lpbench_teb.selection`) and runs, by default, the one band along the
  global path, as teb does with it off.

teb's oscillation recovery is modelled, with teb's keys and defaults (``oscillation_recovery`` and the
``oscillation_*`` keys, ``weight_prefer_rotdir``; see :mod:`lpbench_teb.oscillation`). These parts of
teb_local_planner are not (:data:`FIXED`): a teb file may set their keys to the value lpbench's TEB
behaves as with, and any other value is refused as not modelled, so that no one benchmarks a feature they
believe is on:

- homotopy-class planning's simple exploration (``simple_exploration``, off in teb), which places keypoints
  beside each obstacle's centroid; the probabilistic roadmap is modelled (above);
- ``obstacle_association_force_inclusion_factor``: teb ties every obstacle within this factor (1.5) times
  ``min_obstacle_dist`` of a pose to that pose, and farther ones (up to the cutoff) to their nearest poses
  only; lpbench's TEB ties each pose to its ``obstacles_per_pose`` nearest scan points within the cutoff
  (a fixed number of slots, so that one compiled problem serves every cycle), its stand-in for teb's
  association at the default factor;
- the speed limit near static obstacles (``weight_velocity_obstacle_ratio``, 0 in teb: off);
- divergence detection (``divergence_detection``, as teb's parameter server names it, or
  ``divergence_detection_enable``), a costmap converter, backwards initial bands, the exact arc length,
  and the holonomic (``max_vel_y``) and car-like (``cmd_angle_instead_rotvel``) command interfaces.

teb's ``shrink_horizon_backup`` (on by default) is meant to halve the horizon for a while after an
infeasible band, but its condition compares the local goal's index in the global plan with the length of
the part of the plan ahead of the robot, which that index is never below, so teb never shortens its
horizon. lpbench's TEB, which has no such mode, runs as teb does with either value, and accepts the key.

The keys that only configure a part that is off (simple exploration's ``obstacle_keypoint_offset``,
``shrink_horizon_min_duration``, the converter's rate, the holonomic weights, ``wheelbase``,
``obstacle_proximity_*``), those of teb's H-signature (``h_signature_*``: lpbench's TEB tells classes
apart by winding angles, which need no tuning), ``enable_multithreading`` (the bands are optimised one
after the other, with the same result) and those that only publish or print are accepted and ignored
(:data:`IGNORED`); a file's ROS topics, frames and transforms are dropped as any component's are.
``roadmap_graph_samples`` (the name teb's ROS 2 port and its ROS 1 parameter server read) and
``roadmap_graph_no_samples`` (ROS 1's dynamic_reconfigure name) both set the roadmap's sample count.

How teb turns a band into a command, checks it and stops at the goal is modelled with teb's keys and
defaults (:mod:`lpbench_teb.command`, :mod:`lpbench_teb.planner`): ``control_look_ahead_poses``,
``prevent_look_ahead_poses_near_goal``, ``use_proportional_saturation``, ``max_vel_trans`` (0: as
``max_vel_x``); ``feasibility_check_no_poses`` (-1: every pose), ``feasibility_check_lookahead_distance``
(-1: off), ``min_resolution_collision_check_angular``; ``trans_stopped_vel`` and ``theta_stopped_vel``.

This module imports nothing heavy: ``plugin.py`` reads :data:`DEFAULTS` at registration time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from lpbench_core.errors import UserError

FOOTPRINT_TYPES = ("point", "circular", "line", "two_circles", "polygon")
HESSIAN_APPROXIMATIONS = ("exact", "limited-memory")

DEFAULTS: dict[str, Any] = {
    # Trajectory
    "teb_autosize": True,
    "dt_ref": 0.3,
    "dt_hysteresis": 0.1,
    "min_samples": 3,
    "max_samples": 33,
    "global_plan_overwrite_orientation": True,
    "global_plan_viapoint_sep": -1.0,
    "via_points_ordered": False,
    "max_global_plan_lookahead_dist": 3.0,
    "force_reinit_new_goal_dist": 1.0,
    "force_reinit_new_goal_angular": 0.5 * math.pi,
    "feasibility_check_no_poses": 5,
    "feasibility_check_lookahead_distance": -1.0,
    "min_resolution_collision_check_angular": math.pi,
    "control_look_ahead_poses": 1,
    "prevent_look_ahead_poses_near_goal": 0,
    # Robot (MiR100 limits, see the module docstring)
    "max_vel_x": 1.0,
    "max_vel_x_backwards": 0.2,
    "max_vel_theta": 1.5,
    "acc_lim_x": 2.0,
    "acc_lim_theta": 2.5,
    "min_turning_radius": 0.0,
    "max_vel_trans": 0.0,
    "use_proportional_saturation": False,
    "footprint_model.type": "line",
    "footprint_model.radius": 0.2,
    "footprint_model.line_start": None,
    "footprint_model.line_end": None,
    "footprint_model.front_offset": 0.2,
    "footprint_model.front_radius": 0.2,
    "footprint_model.rear_offset": 0.2,
    "footprint_model.rear_radius": 0.2,
    "footprint_model.vertices": None,
    # Goal tolerance
    "xy_goal_tolerance": 0.2,
    "yaw_goal_tolerance": 0.2,
    "free_goal_vel": False,
    "trans_stopped_vel": 0.1,
    "theta_stopped_vel": 0.1,
    # Obstacles
    "min_obstacle_dist": 0.5,
    "inflation_dist": 0.6,
    "include_costmap_obstacles": True,
    "costmap_obstacles_behind_robot_dist": 1.5,
    "obstacle_poses_affected": 25,
    "obstacle_association_cutoff_factor": 5.0,
    "obstacles_per_pose": 4,
    "include_dynamic_obstacles": True,
    "dynamic_obstacle_inflation_dist": 0.6,
    "max_dynamic_obstacles": 5,
    "dynamic_obstacle_clearing_margin": 0.15,
    # Optimization
    "no_inner_iterations": 5,
    "no_outer_iterations": 4,
    "penalty_epsilon": 0.1,
    "weight_max_vel_x": 2.0,
    "weight_max_vel_theta": 1.0,
    "weight_acc_lim_x": 1.0,
    "weight_acc_lim_theta": 1.0,
    "weight_kinematics_nh": 1000.0,
    "weight_kinematics_forward_drive": 1.0,
    "weight_kinematics_turning_radius": 1.0,
    "weight_optimaltime": 1.0,
    "weight_shortest_path": 0.0,
    "weight_obstacle": 50.0,
    "weight_inflation": 0.1,
    "weight_dynamic_obstacle": 50.0,
    "weight_dynamic_obstacle_inflation": 0.1,
    "weight_viapoint": 1.0,
    "weight_prefer_rotdir": 50.0,
    "obstacle_cost_exponent": 1.0,
    "weight_adapt_factor": 1.0,
    # Recovery
    "oscillation_recovery": True,
    "oscillation_v_eps": 0.1,
    "oscillation_omega_eps": 0.1,
    "oscillation_recovery_min_duration": 10.0,
    "oscillation_filter_duration": 10.0,
    # Homotopy-class planning (off, see the module docstring)
    "enable_homotopy_class_planning": False,
    "max_number_classes": 5,
    "max_number_plans_in_current_class": 1,
    "selection_cost_hysteresis": 1.0,
    "selection_prefer_initial_plan": 0.95,
    "selection_obst_cost_scale": 100.0,
    "selection_viapoint_cost_scale": 1.0,
    "selection_alternative_time_cost": False,
    "selection_dropping_probability": 0.0,
    "switching_blocking_period": 0.0,
    "roadmap_graph_no_samples": 15,
    "roadmap_graph_samples": None,
    "roadmap_graph_area_width": 6.0,
    "roadmap_graph_area_length_scale": 1.0,
    "obstacle_heading_threshold": 0.45,
    "viapoints_all_candidates": True,
    "delete_detours_backwards": True,
    "detours_orientation_tolerance": 0.5 * math.pi,
    "length_start_orientation_vector": 0.4,
    "max_ratio_detours_duration_best_duration": 3.0,
    # IPOPT (lpbench)
    "ipopt.max_cpu_time": 0.5,
    "ipopt.hessian_approximation": "exact",
}

FIXED: dict[str, Any] = {
    "simple_exploration": False,
    "divergence_detection_enable": False,
    "divergence_detection": False,
    "costmap_converter_plugin": "",
    "allow_init_with_backwards_motion": False,
    "exact_arc_length": False,
    "complete_global_plan": True,
    "legacy_obstacle_association": False,
    "obstacle_association_force_inclusion_factor": 1.5,
    "weight_velocity_obstacle_ratio": 0.0,
    "optimization_activate": True,
    "max_vel_y": 0.0,
    "cmd_angle_instead_rotvel": False,
    "is_footprint_dynamic": False,
}
"""teb keys lpbench's TEB models at one value only: the value it behaves as with (see the module docstring)."""

IGNORED = (
    # homotopy-class planning: the bands are optimised one after the other, with the same result; classes
    # are told apart by winding angles, which need no tuning; keypoints are simple exploration's (FIXED)
    "enable_multithreading", "h_signature_*", "obstacle_keypoint_offset",
    # a mode teb never enters (see the module docstring)
    "shrink_horizon_backup",
    # parts that are off (FIXED), and a diff drive's unused holonomic and car-like settings
    "shrink_horizon_min_duration", "divergence_detection_max_chi_squared", "costmap_converter_spin_thread",
    "costmap_converter_rate", "acc_lim_y", "weight_max_vel_y", "weight_acc_lim_y", "wheelbase",
    "obstacle_proximity_*",
    # output only
    "publish_feedback", "optimization_verbose", "visualize_hc_graph", "visualize_with_time_as_z_axis_scale",
    # ROS-side pruning of the global plan behind the robot; lpbench's route follows the robot's progress
    "global_plan_prune_distance",
)
"""teb keys accepted and ignored: they configure parts that are off, publish, or prune ROS messages."""


@dataclass(frozen=True)
class Limits:
    """Drive limits the band is penalised against: m/s, rad/s, m/s², rad/s², m."""

    max_vel_x: float
    max_vel_x_backwards: float
    max_vel_theta: float
    acc_lim_x: float
    acc_lim_theta: float
    min_turning_radius: float


@dataclass(frozen=True)
class Weights:
    """Penalty weights of the objective (teb's ``weight_*``)."""

    max_vel_x: float
    max_vel_theta: float
    acc_lim_x: float
    acc_lim_theta: float
    kinematics_nh: float
    kinematics_forward_drive: float
    kinematics_turning_radius: float
    optimaltime: float
    shortest_path: float
    obstacle: float
    inflation: float
    viapoint: float
    dynamic_obstacle: float
    dynamic_obstacle_inflation: float
    prefer_rotdir: float


@dataclass(frozen=True)
class TebConfig:
    """The typed, checked view of a parameter dict (see :data:`DEFAULTS` for names and units)."""

    params: Mapping[str, Any]
    limits: Limits
    weights: Weights

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> TebConfig:
        merged = {**DEFAULTS, **params}
        _check(merged)
        limits = Limits(*(float(merged[f]) for f in Limits.__dataclass_fields__))
        weights = Weights(*(float(merged[f"weight_{f}"]) for f in Weights.__dataclass_fields__))
        return cls(merged, limits, weights)

    def __getitem__(self, key: str) -> Any:
        return self.params[key]

    @property
    def roadmap_samples(self) -> int:
        """The roadmap's sample count: ``roadmap_graph_samples`` (the name teb's ROS 2 port and ROS 1's
        parameter server read) when given, else ``roadmap_graph_no_samples`` (ROS 1's dynamic_reconfigure
        name, which replaces the other as its server starts)."""
        given = self.params["roadmap_graph_samples"]
        return int(self.params["roadmap_graph_no_samples"] if given is None else given)


def _check(p: Mapping[str, Any]) -> None:
    positive = ("dt_ref", "max_vel_x", "max_vel_theta", "acc_lim_x", "acc_lim_theta", "max_global_plan_lookahead_dist",
                "min_resolution_collision_check_angular", "obstacle_cost_exponent", "weight_adapt_factor")
    for key in positive:
        if not float(p[key]) > 0.0:
            raise UserError(f"teb: {key} must be positive, got {p[key]}")
    if not 0.0 <= float(p["dt_hysteresis"]) < float(p["dt_ref"]):
        raise UserError(f"teb: dt_hysteresis must be in [0, dt_ref), got {p['dt_hysteresis']}")
    if not 3 <= int(p["min_samples"]) <= int(p["max_samples"]):
        raise UserError("teb: need 3 <= min_samples <= max_samples")
    for key in ("dynamic_obstacle_inflation_dist", "dynamic_obstacle_clearing_margin", "weight_dynamic_obstacle",
                "weight_dynamic_obstacle_inflation", "weight_prefer_rotdir", "oscillation_v_eps",
                "oscillation_omega_eps", "oscillation_recovery_min_duration", "oscillation_filter_duration",
                "max_vel_trans", "trans_stopped_vel", "theta_stopped_vel", "prevent_look_ahead_poses_near_goal"):
        if not float(p[key]) >= 0.0:
            raise UserError(f"teb: {key} must not be negative, got {p[key]}")
    for key in ("no_inner_iterations", "no_outer_iterations", "obstacles_per_pose", "max_dynamic_obstacles",
                "control_look_ahead_poses"):
        if int(p[key]) < 1:
            raise UserError(f"teb: {key} must be at least 1, got {p[key]}")
    if p["footprint_model.type"] not in FOOTPRINT_TYPES:
        raise UserError(
            f"teb: footprint_model.type {p['footprint_model.type']!r} is not supported; "
            f"choose one of: {', '.join(FOOTPRINT_TYPES)}"
        )
    vertices = p["footprint_model.vertices"]
    if p["footprint_model.type"] == "polygon" and vertices is not None and not _is_polygon(vertices):
        raise UserError(f"teb: footprint_model.vertices must be three or more [x, y] points (m), got {vertices}")
    _check_homotopy(p)
    if p["ipopt.hessian_approximation"] not in HESSIAN_APPROXIMATIONS:
        raise UserError(f"teb: ipopt.hessian_approximation must be one of {', '.join(HESSIAN_APPROXIMATIONS)}")
    if float(p["ipopt.max_cpu_time"]) <= 0.0:
        raise UserError("teb: ipopt.max_cpu_time must be positive")


def _check_homotopy(p: Mapping[str, Any]) -> None:
    """The ranges of the homotopy-class planning keys (teb's dynamic_reconfigure ranges where it has them)."""
    samples = p["roadmap_graph_samples"]
    if samples is not None and (not isinstance(samples, int) or isinstance(samples, bool)):
        raise UserError(f"teb: roadmap_graph_samples must be a whole number, got {samples!r}")
    for key in ("max_number_classes", "roadmap_graph_no_samples", "roadmap_graph_samples"):
        if p[key] is not None and int(p[key]) < 1:
            raise UserError(f"teb: {key} must be at least 1, got {p[key]}")
    both = (p["roadmap_graph_samples"], p["roadmap_graph_no_samples"])
    if both[0] is not None and both[1] != DEFAULTS["roadmap_graph_no_samples"] and int(both[0]) != int(both[1]):
        raise UserError(f"teb: roadmap_graph_samples {both[0]} and roadmap_graph_no_samples {both[1]} are two names "
                        "of the roadmap's sample count; give one")
    if not 1 <= int(p["max_number_plans_in_current_class"]) <= int(p["max_number_classes"]):
        raise UserError("teb: need 1 <= max_number_plans_in_current_class <= max_number_classes, got "
                        f"{p['max_number_plans_in_current_class']} and {p['max_number_classes']}")
    for key in ("roadmap_graph_area_width", "roadmap_graph_area_length_scale",
                "max_ratio_detours_duration_best_duration"):
        if not float(p[key]) > 0.0:
            raise UserError(f"teb: {key} must be positive, got {p[key]}")
    for key in ("selection_cost_hysteresis", "selection_prefer_initial_plan", "selection_obst_cost_scale",
                "selection_viapoint_cost_scale", "switching_blocking_period", "detours_orientation_tolerance",
                "length_start_orientation_vector"):
        if not float(p[key]) >= 0.0:
            raise UserError(f"teb: {key} must not be negative, got {p[key]}")
    for key in ("selection_dropping_probability", "obstacle_heading_threshold"):
        if not 0.0 <= float(p[key]) <= 1.0:
            raise UserError(f"teb: {key} must be in [0, 1], got {p[key]}")


def _is_polygon(vertices: Any) -> bool:
    """Whether ``vertices`` is a list of three or more finite ``[x, y]`` pairs."""
    try:
        points = [(x, y) for x, y in vertices]
    except (TypeError, ValueError):
        return False
    numbers = [c for point in points for c in point]
    return len(points) >= 3 and all(
        isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in numbers)
