"""The TEB local planner with real IPOPT solves on constructed scenes (map frame = robot start frame)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.errors import PlanningFailed, UserError
from lpbench_core.geometry import Path, Pose2D, Twist
from lpbench_core.interfaces import LocalPlanner
from lpbench_teb.config import DEFAULTS
from lpbench_teb.footprint import Capsule, densified, footprint_collides, footprint_model
from lpbench_teb.plugin import lpbench_local_planners, make_teb
from tests.teb.conftest import model_clearance

LIMIT_TOLERANCE = 1.05
"""Penalised limits may be exceeded by this factor at most on a converged band."""

UNREACHED_CPU_TIME_S = 600.0
"""An IPOPT CPU-time cap (s) only a hanging solve reaches, for a test that needs the solve to converge
however slow the machine (a solve here takes some 10 ms)."""


def straight_path(length: float) -> Path:
    xs = np.linspace(0.0, length, int(length / 0.1) + 1)
    return Path.from_xy(np.column_stack([xs, np.zeros_like(xs)]))


def band_motion(band: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Signed velocity (m/s), yaw rate (rad/s) and accelerations of a ``last_band`` (x, y, theta, t)."""
    d = np.diff(band[:, :2], axis=0)
    dt = np.diff(band[:, 3])
    heading = band[:-1, 2]
    sign = np.sign(d[:, 0] * np.cos(heading) + d[:, 1] * np.sin(heading))
    v = sign * np.hypot(d[:, 0], d[:, 1]) / dt
    omega = np.diff(np.unwrap(band[:, 2])) / dt
    mean_dt = (dt[:-1] + dt[1:]) / 2
    return v, omega, np.diff(v) / mean_dt, np.diff(omega) / mean_dt


def settle(planner, make_obs, scene, pose: Pose2D, cycles: int) -> None:
    """Re-plan ``cycles`` times from a robot standing at ``pose`` (each cycle warm-starts the band)."""
    for _ in range(cycles):
        planner.compute(make_obs(scene, pose))


def band_by_box(planner, make_obs, make_box, box_y: float) -> tuple[np.ndarray, np.ndarray]:
    """The band of ``planner`` after ten cycles from the origin towards (3.5, 0) in a 10 m x 5 m room with a
    0.4 m box centred at (1.6, ``box_y``), and the scan points on the box seen from the start (more than 10)."""
    scene = np.vstack([make_box(3.0, 0.0, 5.0, 2.5), make_box(1.6, box_y, 0.2, 0.2)])
    planner.set_plan(straight_path(3.5), Pose2D(3.5, 0.0), None)
    settle(planner, make_obs, scene, Pose2D(0.0, 0.0), 10)
    seen = make_obs(scene, Pose2D(0.0, 0.0)).scan_points_in_map()
    seen = seen[np.abs(seen - [1.6, box_y]).max(axis=1) < 0.25]
    assert len(seen) > 10
    return planner.last_band, seen


def test_registers_teb_with_every_parameter_flat():
    (component,) = lpbench_local_planners()
    assert isinstance(component, LocalPlannerComponent) and component.name == "teb"
    assert component.defaults["dt_ref"] == 0.3 and component.defaults["weight_kinematics_nh"] == 1000.0
    assert component.defaults["max_vel_x"] == 1.0 and component.defaults["acc_lim_theta"] == 2.5
    assert all(not isinstance(v, dict) for v in component.defaults.values())


def test_rejects_an_unsupported_footprint_model(robot):
    with pytest.raises(UserError, match="footprint_model.type"):
        make_teb({**DEFAULTS, "footprint_model.type": "rectangle"}, robot)
    for vertices in ([[0.5, 0.3], [-0.5, 0.3]], [[0.5, 0.3], [-0.5, 0.3], [0.0, True]], "square"):
        with pytest.raises(UserError, match="footprint_model.vertices must be three or more"):
            make_teb({**DEFAULTS, "footprint_model.type": "polygon", "footprint_model.vertices": vertices}, robot)


def test_a_polygon_footprint_model_is_its_edges_closed_and_by_default_the_robot_s_outline(robot):
    triangle = footprint_model({**DEFAULTS, "footprint_model.type": "polygon",
                                "footprint_model.vertices": [[0.4, 0.0], [-0.2, 0.3], [-0.2, -0.3]]}, robot.footprint)
    assert [(c.a, c.b, c.r) for c in triangle] == [((0.4, 0.0), (-0.2, 0.3), 0.0), ((-0.2, 0.3), (-0.2, -0.3), 0.0),
                                                   ((-0.2, -0.3), (0.4, 0.0), 0.0)]
    outline = footprint_model({**DEFAULTS, "footprint_model.type": "polygon"}, robot.footprint)
    assert [c.a for c in outline] == [tuple(v) for v in robot.footprint.vertices.tolist()]


def test_a_polygon_band_keeps_min_obstacle_dist_between_the_robot_s_outline_and_an_obstacle_beside_the_path(
        robot, make_obs, make_box):
    planner = make_teb({**DEFAULTS, "footprint_model.type": "polygon", "min_obstacle_dist": 0.35, "max_samples": 20,
                        "include_dynamic_obstacles": False}, robot)  # fewer problems to build
    band, seen = band_by_box(planner, make_obs, make_box, 0.75)  # 0.257 m from the robot's side along y = 0
    gaps = model_clearance(band[1:-1, :3], seen, planner.spec.footprint)
    assert gaps.min() >= 0.35 - 0.02
    assert band[:, 1].min() < -0.05  # it moved away from the box to keep that
    assert planner.diagnostics()["status"] in (0.0, 1.0)


def test_free_corridor_band_is_time_optimal_within_limits(robot, make_obs, corridor):
    planner = make_teb(dict(DEFAULTS), robot)
    assert isinstance(planner, LocalPlanner)
    planner.set_plan(straight_path(3.0), Pose2D(3.0, 0.0), None)
    settle(planner, make_obs, corridor, Pose2D(0.0, 0.0), 8)
    band = planner.last_band
    # bang-bang from rest to rest over 3 m at 1 m/s, 2 m/s²: 0.5 s up, 2.5 s cruise, 0.5 s down
    minimum = 3.0 / 1.0 + 1.0 / 2.0
    assert band[-1, 3] == pytest.approx(minimum, rel=0.15)
    assert np.abs(band[:, 1]).max() < 0.05
    v, omega, acc, _ = band_motion(band)
    assert v.max() <= 1.0 * LIMIT_TOLERANCE and v.min() >= -0.2 * LIMIT_TOLERANCE
    assert np.abs(acc).max() <= 2.0 * LIMIT_TOLERANCE
    assert np.abs(omega).max() <= 1.5 * LIMIT_TOLERANCE
    assert planner.diagnostics()["status"] in (0.0, 1.0)


def test_band_keeps_min_obstacle_dist_from_an_obstacle_on_the_path(robot, make_obs, make_box):
    planner = make_teb(dict(DEFAULTS), robot)
    band, seen = band_by_box(planner, make_obs, make_box, 0.1)  # of the box the robot sees its front face
    obstacle = make_box(1.6, 0.1, 0.2, 0.2)
    # distance from the default line footprint model (x in [-0.157, 0.157] of base_link) to what is seen
    line = (Capsule((-0.157, 0.0), (0.157, 0.0)),)
    assert model_clearance(band[1:-1, :3], seen, line).min() >= DEFAULTS["min_obstacle_dist"] - 0.02
    assert not footprint_collides(robot.footprint, band, obstacle).any()
    v, omega, acc, acc_theta = band_motion(band)
    assert v.max() <= 1.0 * LIMIT_TOLERANCE and np.abs(omega).max() <= 1.5 * LIMIT_TOLERANCE
    assert np.abs(acc).max() <= 2.0 * LIMIT_TOLERANCE and np.abs(acc_theta).max() <= 2.5 * LIMIT_TOLERANCE
    assert planner.diagnostics()["obstacles"] > 0


def test_with_weight_adaptation_every_outer_round_runs_as_in_teb(robot, make_obs, make_box):
    scene = np.vstack([make_box(3.0, 0.0, 5.0, 2.5), make_box(1.6, 0.1, 0.2, 0.2)])
    warm = {}
    for factor in (1.0, 2.0):
        planner = make_teb({**DEFAULTS, "weight_adapt_factor": factor, "include_dynamic_obstacles": False}, robot)
        planner.set_plan(straight_path(3.5), Pose2D(3.5, 0.0), None)
        settle(planner, make_obs, scene, Pose2D(0.0, 0.0), 3)
        warm[factor] = planner.diagnostics()["iterations"]
    rounds = DEFAULTS["no_outer_iterations"]
    assert warm[1.0] < rounds <= warm[2.0]  # a converged warm band stops after one round, unless adapting


def test_warm_started_solve_takes_fewer_iterations_than_a_cold_one(robot, make_obs, corridor):
    params = {**DEFAULTS, "no_inner_iterations": 200, "no_outer_iterations": 1,
              "ipopt.max_cpu_time": UNREACHED_CPU_TIME_S}
    planner = make_teb(params, robot)
    planner.set_plan(straight_path(3.0), Pose2D(3.0, 0.0), None)
    planner.compute(make_obs(corridor, Pose2D(0.0, 0.0)))
    cold = planner.diagnostics()
    planner.compute(make_obs(corridor, Pose2D(0.02, 0.0), Twist(0.4, 0.0)))
    warm = planner.diagnostics()
    assert cold["reinitialised"] == 1.0 and warm["reinitialised"] == 0.0
    assert cold["status"] == 0.0 and warm["status"] == 0.0
    assert warm["iterations"] < cold["iterations"]


def test_boxed_in_robot_raises_planning_failed(robot, make_obs, make_box):
    cage = make_box(0.0, 0.0, 0.55, 0.40)
    planner = make_teb(dict(DEFAULTS), robot)
    planner.set_plan(straight_path(3.0), Pose2D(3.0, 0.0), None)
    with pytest.raises(PlanningFailed, match="collide"):
        planner.compute(make_obs(cage, Pose2D(0.0, 0.0)))


def test_closed_loop_unicycle_reaches_the_goal(robot, make_obs, corridor):
    planner = make_teb(dict(DEFAULTS), robot)
    goal = Pose2D(4.0, 0.0)
    planner.set_plan(straight_path(4.0), goal, None)
    pose, velocity, dt = Pose2D(0.0, 0.2, 0.1), Twist(), 0.05
    for step in range(300):
        cmd = planner.compute(make_obs(corridor, pose, velocity, step * dt))
        assert cmd.is_finite() and abs(cmd.vx) <= 1.0 and abs(cmd.wz) <= 1.5
        if planner.diagnostics()["goal_reached"]:
            break
        heading, step_length = pose.yaw + cmd.wz * dt / 2, cmd.vx * dt
        pose = Pose2D(
            pose.x + step_length * math.cos(heading), pose.y + step_length * math.sin(heading), pose.yaw + cmd.wz * dt
        )
        velocity = cmd
        assert not footprint_collides(robot.footprint, pose.as_array(), corridor).any()
    assert pose.distance_to(goal) <= DEFAULTS["xy_goal_tolerance"]
    assert step * dt < 8.0


def test_local_plan_is_the_band_from_the_observed_pose_and_none_before_a_band(robot, make_obs, corridor):
    planner = make_teb(dict(DEFAULTS), robot)
    assert planner.local_plan() is None
    planner.set_plan(straight_path(3.0), Pose2D(3.0, 0.0), None)
    start = Pose2D(0.0, 0.1, 0.05)
    planner.compute(make_obs(corridor, start))
    plan = planner.local_plan()
    assert plan.shape == (len(planner.last_band), 3)
    assert plan[0].tolist() == pytest.approx([start.x, start.y, start.yaw], abs=1e-9)
    assert plan[-1, 0] == pytest.approx(3.0, abs=0.3)  # the band ends at the local goal


@pytest.mark.parametrize("checked, feasible", [
    ({}, True),  # the first 5 poses, all before the wall
    ({"feasibility_check_no_poses": -1}, False),  # every pose: the band runs through the wall
    ({"feasibility_check_no_poses": 30}, False),
    ({"feasibility_check_no_poses": -1, "feasibility_check_lookahead_distance": 1.0}, True),
    ({"feasibility_check_no_poses": 2, "feasibility_check_lookahead_distance": 3.0}, False),  # distance decides
])
def test_the_feasibility_check_covers_the_poses_and_the_distance_teb_s_settings_give(
        robot, make_obs, make_box, corridor, checked, feasible):
    blocked = np.vstack([corridor, make_box(2.5, 0.0, 0.01, 1.2)])
    planner = make_teb({**DEFAULTS, **checked}, robot)
    planner.set_plan(straight_path(4.0), Pose2D(4.0, 0.0), None)
    if feasible:
        assert planner.compute(make_obs(blocked, Pose2D(0.0, 0.0))).vx > 0.3
        assert (planner.last_band[:, 0] > 2.5).any()  # the band does cross the wall
    else:
        with pytest.raises(PlanningFailed, match="collide with a sensed obstacle"):
            planner.compute(make_obs(blocked, Pose2D(0.0, 0.0)))


def test_the_check_interpolates_turns_wider_than_min_resolution_collision_check_angular():
    turn = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.0, 1.0, 0.5]])  # x, y, theta, t
    assert len(densified(turn, 0.3, math.pi)) == 2
    fine = densified(turn, 0.3, 0.3)
    assert len(fine) == 5 and np.diff(fine[:, 2]).max() <= 0.3
    assert fine[:, 3].tolist() == pytest.approx([0.0, 0.125, 0.25, 0.375, 0.5])


@pytest.mark.parametrize("params, velocity, reached", [
    ({}, Twist(vx=0.3), False),
    ({}, Twist(vx=0.05, wz=0.3), False),
    ({}, Twist(vx=0.05, wz=-0.05), True),
    ({"trans_stopped_vel": 0.5, "theta_stopped_vel": 0.5}, Twist(vx=0.3, wz=0.3), True),
    ({"free_goal_vel": True}, Twist(vx=0.3, wz=0.3), True),
])
def test_the_goal_is_reached_within_the_tolerances_once_the_robot_has_stopped(
        robot, make_obs, corridor, params, velocity, reached):
    planner = make_teb({**DEFAULTS, **params}, robot)
    planner.set_plan(straight_path(3.0), Pose2D(3.0, 0.0), None)
    command = planner.compute(make_obs(corridor, Pose2D(2.9, 0.0), velocity))
    assert planner.diagnostics()["goal_reached"] == float(reached)
    assert (command == Twist()) == reached
