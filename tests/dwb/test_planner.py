"""The planner as the runner drives it: closed loops to the goal, failure when boxed in, registration."""

from __future__ import annotations

import functools
import operator

import numpy as np
import pytest

from lpbench_core.errors import PlanningFailed, UserError
from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.interfaces import LocalPlanner
from lpbench_dwb.plugin import DEFAULTS, lpbench_local_planners

from .conftest import base_step, drive, known_map, l_corner, observe, outline_points, straight_path, world

FOOTPRINT_CRITICS = [
    "RotateToGoal",
    "Oscillation",
    "ObstacleFootprint",
    "GoalAlign",
    "PathAlign",
    "PathDist",
    "GoalDist",
]


def test_straight_path_reaches_the_goal_and_keeps_to_the_path(make_planner):
    planner = make_planner()
    assert isinstance(planner, LocalPlanner)
    goal = Pose2D(4.0, 0.0, 0.0)
    planner.set_plan(straight_path((0, 0), (4, 0)), goal, known_map(world([])))
    pose, t, trace, _ = drive(planner, Pose2D(0, 0, 0), goal)
    assert t < 8.0
    assert max(abs(p.y) for p in trace) < 0.1
    d = planner.diagnostics()
    assert d["samples"] > 300 and 0 < d["legal"] <= d["samples"]
    assert set(d) >= {"cost", "critic.PathAlign", "critic.GoalDist", "critic.ObstacleFootprint", "sim_period"}
    assert d["cost"] == functools.reduce(operator.add, (d[f"critic.{name}"] for name in DEFAULTS["critics"]), 0.0)
    assert planner.last_trajectory.shape[1] == 3


def test_l_shaped_path_reaches_the_goal_turning_in_place_at_the_end(make_planner):
    w, corner, goal = l_corner()
    planner = make_planner()
    planner.set_plan(corner, goal, known_map(w))
    pose, t, trace, _ = drive(planner, Pose2D(0, 0, 0), goal, w.obstacles)
    assert t < 20.0
    assert planner.critics[0].rotating  # RotateToGoal took over for the final turn
    on_path = np.array([[p.x, p.y] for p in trace])
    assert np.all((on_path[:, 0] < 4.4 - 0.3) & ((on_path[:, 0] > 2.5 + 0.25) | (on_path[:, 1] < 1.0 - 0.25)))


def test_a_boxed_in_robot_fails_and_says_which_critic_rejected_what(make_planner):
    walls = [
        {"id": "left", "center": [0.0, 0.4], "size": [2.0, 0.1]},
        {"id": "right", "center": [0.0, -0.4], "size": [2.0, 0.1]},
    ]
    w = world(walls)
    planner = make_planner()
    planner.set_plan(straight_path((0, 0), (3, 0)), Pose2D(3, 0), known_map(w))
    with pytest.raises(
        PlanningFailed,
        match=r"no legal trajectory: 0 of \d+ samples legal; ObstacleFootprint rejected \d+ \(Trajectory Hits Obstacle",
    ):
        planner.compute(observe(Pose2D(0, 0), outline_points(w.obstacles)))
    assert planner.diagnostics()["legal"] == 0.0


def test_short_circuit_evaluation_picks_what_full_evaluation_picks(make_planner):
    walls = [
        {"id": "box", "center": [1.5, 0.45], "size": [0.5, 0.5]},
        {"id": "post", "shape": "cylinder", "center": [1.0, -0.7], "radius": 0.15},
    ]
    w = world(walls)
    commands, legal = [], []
    for short_circuit in (True, False):
        planner = make_planner(
            critics=FOOTPRINT_CRITICS,
            short_circuit_trajectory_evaluation=short_circuit,
        )
        planner.set_plan(straight_path((0, 0), (3, 0)), Pose2D(3, 0), known_map(w))
        commands.append(planner.compute(observe(Pose2D(0, 0), outline_points(w.obstacles), velocity=Twist(vx=0.5))))
        legal.append(planner.diagnostics()["legal"])
    assert commands[0] == commands[1]
    # rollouts short-circuited before the footprint critic saw them count as legal, as in nav2
    assert 0 < legal[1] < legal[0] < planner.diagnostics()["samples"]


def test_footprint_critic_stops_short_of_an_unmapped_crate_on_the_path(make_planner):
    # DWB keeps to a path the crate blocks (replanning is the global planner's job): it must slow down and
    # stop in front of the crate, its outline never touching it; nav2's sampler has no standing-still
    # sample, so it then turns on the spot at the slowest yaw rate, or finds no legal trajectory
    box = world([{"id": "crate", "center": [2.0, 0.1], "size": [0.4, 0.4], "mapped": False}])
    crate = box.obstacles[0]
    planner = make_planner(critics=FOOTPRINT_CRITICS)
    planner.set_plan(straight_path((0, 0), (4, 0)), Pose2D(4.0, 0.0), known_map(box, mapped=False))
    corners = planner.footprint.vertices
    outline = np.vstack(
        [a + np.linspace(0, 1, 50)[:, None] * (b - a) for a, b in zip(corners, np.roll(corners, -1, axis=0))]
    )
    points = outline_points(box.obstacles)
    pose, velocity, commands = Pose2D(0, 0, 0), Twist(), []
    for step in range(300):
        try:
            commands.append(planner.compute(observe(pose, points, step * 0.05, velocity)))
        except PlanningFailed as failure:
            assert "ObstacleFootprint rejected" in str(failure)
            break
        pose, velocity = base_step(pose, velocity, commands[-1])
        assert not crate.contains(pose.transform_points(outline)).any()
    assert pose.x > 1.0
    assert all(cmd.vx == 0.0 for cmd in commands[-40:])


def test_registration_exposes_every_nav2_parameter_with_defaults():
    (component,) = lpbench_local_planners()
    assert component.name == "dwb"
    for key in (
        "max_vel_x",
        "acc_lim_theta",
        "decel_lim_theta",
        "vx_samples",
        "vtheta_samples",
        "sim_time",
        "linear_granularity",
        "angular_granularity",
        "short_circuit_trajectory_evaluation",
        "prune_distance",
        "forward_prune_distance",
        "PathAlign.forward_point_distance",
        "RotateToGoal.slowing_factor",
        "Oscillation.oscillation_reset_dist",
        "PreferForward.penalty",
    ):
        assert key in component.defaults
    for critic in (
        "BaseObstacle",
        "ObstacleFootprint",
        "GoalAlign",
        "PathAlign",
        "PathDist",
        "GoalDist",
        "RotateToGoal",
        "Oscillation",
        "PreferForward",
        "Twirling",
    ):
        assert f"{critic}.scale" in component.defaults
    assert component.defaults["critics"] == DEFAULTS["critics"]


def test_unknown_critic_is_a_user_error_with_a_suggestion(make_planner):
    with pytest.raises(UserError, match="did you mean 'PathAlign'"):
        make_planner(critics=["PathAlighn"])


def test_local_plan_is_the_chosen_rollout_from_the_observed_pose(make_planner):
    planner = make_planner()
    goal = Pose2D(4.0, 0.0, 0.0)
    planner.set_plan(straight_path((0, 0), (4, 0)), goal, known_map(world([])))
    start = Pose2D(0.0, 0.05, 0.1)
    cmd = planner.compute(observe(start, outline_points([])))
    plan = planner.local_plan()
    assert plan.shape[1] == 3 and len(plan) > 2
    assert plan[0].tolist() == [start.x, start.y, start.yaw]
    # the rollout drives forward, as the command does
    assert cmd.vx > 0 and plan[-1, 0] > plan[0, 0]
