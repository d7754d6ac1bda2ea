"""The dynamic window on a constructed scene: which samples tie, which of them nav2 drives, and how
nav2's default trajectory generator keeps the samples apart."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.geometry import Path, Pose2D, Twist
from lpbench_dwb.trajectories import LIMITED_ACCEL

from .conftest import drive, known_map, observe, straight_path, world

START = Pose2D(0.01, 0.01, 0.0)
GOAL = Pose2D(1.51, 0.01, 0.0)
GOAL_DIST_WEIGHT = 0.05 * 0.5 * 24.0  # resolution * 0.5 * scale
# The 5 m costmap around START has its origin at (-2.5, -2.5), so x lies in column floor((x + 2.5) / 0.05):
# the goal in column 80, and GoalDist scores 80 minus the column a rollout ends in.


def straight_ahead(make_planner, **overrides):
    """A planner at rest at START with only GoalDist, a straight plan to GOAL and no turning (wz = 0)."""
    planner = make_planner(critics=["GoalDist"], max_vel_theta=0.0, **overrides)
    planner.set_plan(straight_path((START.x, START.y), (GOAL.x, GOAL.y)), GOAL, known_map(world([])))
    return planner


def test_equal_totals_go_to_the_earliest_sample_the_slowest(make_planner):
    # one control period from rest reaches vx = k * 0.1 / 19 (k = 1..19); held for 1.7 s they end at
    # x = 0.01 + 1.7 * vx, column floor(50.2 + 3.4 k / 19): 53 for k = 16..19, 52 for k = 15. The four
    # samples ending in column 53 score 27 each; nav2 keeps the first of equal totals, k = 16.
    planner = straight_ahead(make_planner, trajectory_generator_name=LIMITED_ACCEL)
    cmd = planner.compute(observe(START, np.empty((0, 2))))
    assert cmd.vx == pytest.approx(16 * 0.1 / 19) and cmd.wz == 0.0
    assert planner.diagnostics()["cost"] == pytest.approx(GOAL_DIST_WEIGHT * 27)
    twists = planner.sampler.samples(Twist(), 0.05)
    scores = planner.critics[0].score(planner.generator.roll_out(START, Twist(), twists)).scores
    assert list(scores[-5:]) == [28, 27, 27, 27, 27]


def test_the_default_window_spans_sim_time_so_the_fastest_sample_wins_outright(make_planner):
    # nav2's StandardTrajectoryGenerator: from rest the window is [0, 1] m/s (2 m/s² x 1.7 s > 1), and
    # each rollout accelerates at 2 m/s² to its sample. vx = 1 (34 steps of 0.05 s at 0.1, 0.2, ..., 1.0,
    # then 1.0) ends at x = 0.01 + 1.475, column 79; vx = 18/19 (33 steps) at x = 1.42, column 78.
    planner = straight_ahead(make_planner)
    cmd = planner.compute(observe(START, np.empty((0, 2))))
    assert cmd.vx == pytest.approx(1.0)
    assert planner.diagnostics()["cost"] == pytest.approx(GOAL_DIST_WEIGHT * 1)


def test_a_robot_facing_away_from_its_path_turns_round_one_way_and_leaves(make_planner):
    # the path starts behind the robot: it must turn about pi on the spot. With nav2's default window the
    # align critics see the turn, so it keeps turning the same way (Oscillation never has to step in)
    planner = make_planner()
    path = Path.from_xy(np.array([[0.0, 0.0], [-3.0, 0.0]])).resampled(0.05)
    goal = Pose2D(-3.0, 0.0, math.pi)
    planner.set_plan(path, goal, known_map(world([])))
    _, t, trace, commands = drive(planner, Pose2D(0.0, 0.0, 0.0), goal, limit=20.0)
    assert t < 12.0
    turning = [cmd.wz for cmd, pose in zip(commands, trace) if pose.x > -1.0 and cmd.wz != 0.0]
    assert len(turning) > 10 and (all(w > 0 for w in turning) or all(w < 0 for w in turning))
