"""The planner as the runner drives it: closed loops to the goal on constructed scenes, stopping when
boxed in, determinism, registration, nav2's own parameter file."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path as FilePath

import numpy as np
import pytest

from lpbench_core.errors import PlanningFailed, UserError
from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.checks import check
from lpbench_core.interfaces import LocalPlanner
from lpbench_core.params import read_param_file
from lpbench_core.registry import Registry
from lpbench_mppi.plugin import CRITICS, DEFAULTS, IGNORED, NAV2_DEFAULTS
from tests.dwb.conftest import base_step, drive, known_map, l_corner, observe, outline_points, straight_path, world
from tests.parameter_names import nested_file, parameter_names

NAV2_FILE = FilePath(__file__).resolve().parents[1] / "data" / "nav2_mppi_params.yaml"


@pytest.mark.parametrize("params, top_speed, within", [({}, 1.0, 7.5), (NAV2_DEFAULTS, 0.5, 15.0)],
                         ids=["defaults", "nav2"])
def test_straight_path_reaches_the_goal_at_top_speed_and_keeps_to_the_path(make_planner, params, top_speed, within):
    planner = make_planner(**params)
    assert isinstance(planner, LocalPlanner)
    goal = Pose2D(6.0, 0.0, 0.0)
    planner.set_plan(straight_path((0, 0), (6, 0)), goal, known_map(world([])))
    _, t, trace, commands = drive(planner, Pose2D(0, 0, 0), goal)
    assert t < within  # 6 m at the top speed (m/s), with the start and the stop
    assert max(abs(p.y) for p in trace) < 0.1
    assert 0.85 * top_speed < max(c.vx for c in commands) <= top_speed
    d = planner.diagnostics()
    assert set(d) >= {"cost", "iterations", "fallbacks", "collisions", "failed", *(f"critic.{c}" for c in CRITICS)}
    assert d["cost"] == pytest.approx(sum(d[f"critic.{c}"] for c in CRITICS))
    plan = planner.local_plan()
    assert plan.shape == (56, 3) and np.isfinite(plan).all()


def test_l_shaped_path_reaches_the_goal_between_the_walls(make_planner):
    w, corner, goal = l_corner()
    planner = make_planner()
    planner.set_plan(corner, goal, known_map(w))
    _, t, trace, _ = drive(planner, Pose2D(0, 0, 0), goal, w.obstacles)
    assert t < 30.0
    xy = np.array([[p.x, p.y] for p in trace])
    assert np.all((xy[:, 0] < 4.4 - 0.29) & ((xy[:, 0] > 2.5 + 0.29) | (xy[:, 1] < 1.0 - 0.29)))


def test_a_boxed_in_robot_fails_or_stops_short_of_the_wall(make_planner, robot):
    walls = [
        {"id": "left", "center": [0.5, 0.5], "size": [3.0, 0.1]},
        {"id": "right", "center": [0.5, -0.5], "size": [3.0, 0.1]},
        {"id": "end", "center": [1.2, 0.0], "size": [0.1, 1.1]},  # its face at x = 1.15 m
    ]
    w = world(walls)
    planner = make_planner()
    planner.set_plan(straight_path((0, 0), (3, 0)), Pose2D(3, 0), known_map(w))
    points = outline_points(w.obstacles)
    pose, velocity = Pose2D(0.0, 0.0), Twist()
    try:
        for k in range(60):
            cmd = planner.compute(observe(pose, points, k * 0.05, velocity))
            pose, velocity = base_step(pose, velocity, cmd)
            assert not robot.footprint.contains(pose.inverse().transform_points(points)).any()
    except PlanningFailed:
        assert planner.diagnostics()["failed"] == 1.0
        assert len(planner.local_plan()) == 0
    assert pose.x + robot.footprint.vertices[:, 0].max() < 1.15


def test_the_same_seed_gives_the_same_commands_and_another_seed_others(make_planner):
    goal = Pose2D(3.0, 1.0, 0.0)

    def commands(seed: int) -> list[tuple[float, float]]:
        planner = make_planner(seed=seed)
        planner.set_plan(straight_path((0, 0), (3, 1)), goal, known_map(world([])))
        pose, velocity, out = Pose2D(0, 0, 0), Twist(), []
        for k in range(10):
            cmd = planner.compute(observe(pose, np.empty((0, 2)), k * 0.05, velocity))
            pose, velocity = base_step(pose, velocity, cmd)
            out.append((cmd.vx, cmd.wz))
        return out

    assert commands(4) == commands(4)
    assert commands(4) != commands(5)


def test_bad_parameters_are_one_line_errors(make_planner):
    with pytest.raises(UserError, match="mppi: temperature must be > 0"):
        make_planner(temperature=0.0)
    with pytest.raises(UserError, match="unknown critic 'ObstacleCritic'"):
        make_planner(critics=["ObstacleCritic"])
    with pytest.raises(UserError, match="motion_model must be DiffDrive"):
        make_planner(motion_model="Omni")
    with pytest.raises(UserError, match="mppi: local_costmap"):
        make_planner(**{"local_costmap.resolution": 0.0})


def test_registered_with_its_defaults_and_conforms():
    component = Registry.load().get("local_planner", "mppi")
    assert component.defaults == DEFAULTS and component.ignored == IGNORED
    assert component.check is not None
    assert check(Registry.load(), "local_planner", "mppi", budget_s=None) == []


def test_nav2s_shipped_mppi_section_loads_unchanged():
    component = Registry.load().get("local_planner", "mppi")
    params = component.parameters(read_param_file(NAV2_FILE, component.defaults), "local planner 'mppi'")
    assert (params["batch_size"], params["time_steps"], params["vx_min"], params["wz_max"]) == (2000, 56, -0.35, 1.9)
    assert params["critics"] == CRITICS
    assert params["PathAlignCritic.cost_weight"] == 14.0 and params["CostCritic.consider_footprint"] is True
    unset = {key: DEFAULTS[key] for key in ("prune_distance", "local_costmap.width", "local_costmap.height")}
    assert params == {**NAV2_DEFAULTS, **unset, "motion_model": "diff_drive"}  # nav2's values, lpbench's for the rest
    component.check(params)


JAZZY_FILE = FilePath(__file__).resolve().parents[1] / "data" / "nav2_jazzy_params.yaml"


def test_nav2_jazzy_s_whole_parameter_file_configures_the_planner_from_its_controller_section():
    component = Registry.load().get("local_planner", "mppi")
    params = component.parameters(read_param_file(JAZZY_FILE, component.defaults), "local planner 'mppi'")
    assert params["critics"] == CRITICS and params["regenerate_noises"] is True
    assert (params["vx_max"], params["prune_distance"], params["CostCritic.consider_footprint"]) == (0.5, 1.7, False)
    component.check(params)


NOT_MODELLED = ("model_delay_vx", "model_delay_vy", "model_delay_wz", "TrajectoryValidator.plugin",
                "TrajectoryValidator.collision_lookahead_time", "TrajectoryValidator.consider_footprint",
                "max_robot_pose_search_dist", "enforce_path_inversion", "inversion_xy_tolerance",
                "inversion_yaw_tolerance", "reset_period")
"""nav2 MPPI parameters of what lpbench's MPPI does not do (docs/mppi.md), refused by name."""


def test_a_file_setting_every_other_parameter_nav2_s_mppi_reads_loads(tmp_path):
    component = Registry.load().get("local_planner", "mppi")
    names = parameter_names("nav2_mppi_parameter_names.txt")
    assert len(names) == 110 and set(NOT_MODELLED) <= set(names)
    values = {name: component.defaults.get(name, 1.0) for name in names if name not in NOT_MODELLED}
    path = nested_file(tmp_path / "nav2_params.yaml", "FollowPath", values)
    assert component.parameters(read_param_file(path, component.defaults), "mppi") == component.defaults
    for name in NOT_MODELLED:
        with pytest.raises(UserError, match=f"unknown parameter '{name}'"):
            component.parameters({name: 0.0}, "mppi")


HUMBLE_OBSTACLES_CRITIC = """
      ObstaclesCritic:
        enabled: true
        cost_power: 1
        repulsion_weight: 1.5
        critical_weight: 20.0
        consider_footprint: false
        collision_cost: 10000.0
        collision_margin_distance: 0.1
        near_goal_distance: 0.5
"""
"""The obstacle critic of nav2 Humble's first MPPI configuration, as its README gave it."""


def test_a_humble_era_section_scoring_obstacles_with_obstacles_critic_loads_and_drives_the_l_shaped_path(
        make_planner, tmp_path):
    text = NAV2_FILE.read_text().replace('"CostCritic"', '"ObstaclesCritic"')
    path = tmp_path / "nav2_params.yaml"
    path.write_text(text.replace("      CostCritic:\n", HUMBLE_OBSTACLES_CRITIC.lstrip("\n") + "      CostCritic:\n", 1))
    component = Registry.load().get("local_planner", "mppi")
    params = component.parameters(read_param_file(path, component.defaults), "local planner 'mppi'")
    assert "ObstaclesCritic" in params["critics"] and "CostCritic" not in params["critics"]
    assert params["ObstaclesCritic.collision_cost"] == 10000.0
    w, corner, goal = l_corner()
    planner = make_planner(**params)
    planner.set_plan(corner, goal, known_map(w))
    _, t, trace, _ = drive(planner, Pose2D(0, 0, 0), goal, w.obstacles)
    assert t < 30.0  # some 19 s at nav2's 0.5 m/s
    assert planner.diagnostics()["critic.ObstaclesCritic"] >= 0.0
    xy = np.array([[p.x, p.y] for p in trace])
    assert np.all((xy[:, 0] < 4.4 - 0.29) & ((xy[:, 0] > 2.5 + 0.29) | (xy[:, 1] < 1.0 - 0.29)))


def test_the_cli_conformance_check_passes():
    lpbench = FilePath(sys.executable).with_name("lpbench")
    done = subprocess.run([str(lpbench), "check", "mppi"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "conforms" in done.stdout
