"""A user's nav2 parameter file configures DWB as it is; an unknown parameter in it is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from lpbench_core.errors import UserError
from lpbench_core.params import merge_params, read_param_file
from lpbench_core.registry import Registry
from lpbench_core.scenario import RunSettings
from lpbench_dwb.plugin import DEFAULTS, make_dwb
from tests.parameter_names import nested_file, parameter_names

NAV2_SHIPPED = Path(__file__).resolve().parents[1] / "data" / "nav2_dwb_params.yaml"

NAV2_FILE = """
controller_server:
  ros__parameters:
    use_sim_time: True
    controller_frequency: 20.0
    controller_plugins: ["FollowPath"]
    general_goal_checker:
      stateful: True
      plugin: "nav2_controller::SimpleGoalChecker"
      xy_goal_tolerance: 0.25
    FollowPath:
      plugin: "dwb_core::DWBLocalPlanner"
      debug_trajectory_details: True
      min_vel_x: 0.0
      max_vel_x: 0.6
      max_vel_theta: 1.0
      max_speed_xy: 0.6
      acc_lim_x: 1.5
      acc_lim_theta: 3.2
      decel_lim_x: -1.5
      vx_samples: 12
      vtheta_samples: 16
      sim_time: 1.5
      transform_tolerance: 0.2
      short_circuit_trajectory_evaluation: True
      stateful: True
      critics: ["RotateToGoal", "Oscillation", "BaseObstacle", "GoalAlign", "PathAlign", "PathDist", "GoalDist"]
      BaseObstacle.scale: 0.02
      PathAlign:
        scale: 30.0
        forward_point_distance: 0.1
      GoalAlign.scale: 24.0
      RotateToGoal.slowing_factor: 5.0
{extra}
local_costmap:
  local_costmap:
    ros__parameters:
      global_frame: odom
      rolling_window: true
      width: 4
      height: 4
      resolution: 0.05
      plugins: ["obstacle_layer", "inflation_layer"]
      inflation_layer:
        plugin: "nav2_costmap_2d::InflationLayer"
        cost_scaling_factor: 3.0
        inflation_radius: 0.7
"""


def test_a_nav2_file_sets_dwb_and_its_local_costmap(tmp_path, robot):
    path = tmp_path / "nav2_params.yaml"
    path.write_text(NAV2_FILE.format(extra=""))
    params = merge_params(DEFAULTS, read_param_file(path, DEFAULTS), "local planner 'dwb'")
    assert (params["max_vel_x"], params["vx_samples"], params["sim_time"]) == (0.6, 12, 1.5)
    assert params["PathAlign.scale"] == 30.0 and params["critics"][0] == "RotateToGoal"
    assert params["local_costmap.width"] == 4.0 and isinstance(params["local_costmap.width"], float)
    assert params["local_costmap.inflation_layer.inflation_radius"] == 0.7
    assert make_dwb(params, robot) is not None


def test_nav2s_shipped_dwb_controller_loads_unchanged(robot):
    """nav2_bringup's own params file: its FollowPath xy_goal_tolerance is accepted and ignored (the runner's
    goal tolerance governs), everything else sets DWB and its local costmap."""
    component = Registry.load().get("local_planner", "dwb")
    params = component.parameters(read_param_file(NAV2_SHIPPED, component.defaults), "local planner 'dwb'")
    assert (params["max_vel_x"], params["acc_lim_theta"], params["trans_stopped_velocity"]) == (0.26, 3.2, 0.25)
    assert params["critics"] == ["RotateToGoal", "Oscillation", "BaseObstacle", "GoalAlign", "PathAlign", "PathDist",
                                 "GoalDist"]
    assert params["local_costmap.width"] == 3.0 and params["local_costmap.inflation_layer.cost_scaling_factor"] == 3.0
    assert "xy_goal_tolerance" not in params
    planner = make_dwb(params, robot, RunSettings(xy_goal_tolerance=0.1, control_rate=10.0))
    rotate = next(c for c in planner.critics if c.name == "RotateToGoal")
    assert (rotate.xy_goal_tolerance, planner.default_period) == (0.1, 0.1)


def test_an_unknown_parameter_in_the_file_is_refused(tmp_path):
    path = tmp_path / "nav2_params.yaml"
    path.write_text(NAV2_FILE.format(extra="      vx_sample: 20"))
    with pytest.raises(UserError, match=r"unknown parameter 'vx_sample'; did you mean 'vx_samples'"):
        merge_params(DEFAULTS, read_param_file(path, DEFAULTS), "local planner 'dwb'")


def test_a_file_setting_every_parameter_nav2_s_dwb_reads_loads_but_sim_period_which_the_run_sets(tmp_path):
    component = Registry.load().get("local_planner", "dwb")
    names = parameter_names("nav2_dwb_parameter_names.txt")
    assert len(names) == 83
    values = {name: component.defaults.get(name, "x") for name in names if name != "sim_period"}
    path = nested_file(tmp_path / "nav2_params.yaml", "FollowPath", values)
    assert component.parameters(read_param_file(path, component.defaults), "dwb") == component.defaults
    with pytest.raises(UserError, match="unknown parameter 'sim_period'"):
        component.parameters({"sim_period": 0.05}, "dwb")
