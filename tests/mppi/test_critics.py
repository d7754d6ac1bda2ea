"""Each critic on a constructed case: hand-made rollouts scored the way nav2's critics score them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.costmap import CostmapSettings
from lpbench_core.errors import UserError
from lpbench_core.geometry import Pose2D
from lpbench_core.robot import load_robot
from lpbench_mppi.critics import CRITICS, make_critics
from lpbench_mppi.critics.cost import circumscribed_cost
from lpbench_mppi.motion import Constraints
from lpbench_mppi.plugin import NAV2_DEFAULTS as DEFAULTS

from .conftest import costmap, rollouts

ROBOT = load_robot()
CONSTRAINTS = Constraints.from_params(DEFAULTS, ROBOT.limits)


def build(name: str, **overrides):
    params = {**DEFAULTS, **overrides}
    settings = CostmapSettings.from_params(params, "mppi")
    return CRITICS[name](params, CONSTRAINTS, settings.padded(ROBOT.footprint), settings)


COLLISION = 1e6 * 3.81 / 254 / 28
"""collision_cost weighted by cost_weight / 254 and divided by the 28 poses looked at (every 2nd of 56)."""
BLOCK = [{"id": "block", "center": [1.5, 0.0], "size": [0.3, 0.3]}]


def test_cost_critic_charges_the_rollout_through_an_obstacle_the_collision_cost():
    critic = build("CostCritic")
    data = rollouts([(0.5, 0.0), (0.5, 0.8)], cmap=costmap(BLOCK))
    cost = critic.score(data)
    assert cost[0] == pytest.approx(COLLISION, rel=1e-5)
    assert cost[1] < 1.0
    assert data.collisions == 1 and not data.fail


def test_cost_critic_prefers_passing_further_from_an_obstacle():
    critic = build("CostCritic")
    data = rollouts([(0.4, 0.0), (0.4, 0.0)], cmap=costmap([{"id": "b", "center": [1.0, 0.75], "size": [0.3, 0.3]}]))
    data.y[1] -= 0.3  # the same rollout, shifted 0.3 m away from the box
    cost = critic.score(data)
    assert cost[1] < cost[0] < COLLISION / 10


def test_cost_critic_fails_when_every_rollout_collides_and_checks_the_footprint_corners():
    critic = build("CostCritic")
    data = rollouts([(0.5, 0.0), (0.3, 0.2)], cmap=costmap(BLOCK))
    data.x[:], data.y[:] = 1.5, 0.0  # both parked on the block, which lies wholly under the footprint
    critic.score(data)
    assert data.fail
    beside = [{"id": "b", "center": [0.0, 0.48], "size": [2.0, 0.2]}]  # 0.085 m from the footprint's side
    data = rollouts([(0.0, 1.0)], cmap=costmap(beside))  # turning on the spot swings the corners into it
    assert critic.score(data)[0] == pytest.approx(COLLISION, rel=1e-5)
    centre_only = build("CostCritic", **{"CostCritic.consider_footprint": False})
    data = rollouts([(0.0, 1.0)], cmap=costmap(beside))
    assert centre_only.score(data)[0] < COLLISION / 10


def test_circumscribed_cost_is_the_inflation_at_the_circumscribed_radius():
    settings = CostmapSettings.from_params(DEFAULTS, "mppi")
    fp = settings.padded(ROBOT.footprint)
    expected = 252 * math.exp(-3.0 * (fp.circumscribed_radius - fp.inscribed_radius))
    assert circumscribed_cost(settings, fp) == int(expected)
    small = CostmapSettings.from_params({**DEFAULTS, "local_costmap.inflation_layer.inflation_radius": 0.3}, "mppi")
    assert circumscribed_cost(small, fp) == 0.0


OBSTACLES_COLLISION = 20.0 * 1e5
"""ObstaclesCritic's collision_cost times its critical_weight."""


def test_obstacles_critic_charges_the_rollout_through_an_obstacle_its_collision_cost():
    critic = build("ObstaclesCritic")
    data = rollouts([(0.5, 0.0), (0.5, 0.8)], cmap=costmap(BLOCK))
    cost = critic.score(data)
    assert cost[0] >= OBSTACLES_COLLISION and cost[1] < 10.0
    assert data.collisions == 1 and not data.fail
    data = rollouts([(0.5, 0.0), (0.3, 0.2)], cmap=costmap(BLOCK))
    data.x[:], data.y[:] = 1.5, 0.0
    critic.score(data)
    assert data.fail


def test_obstacles_critic_turns_each_pose_s_cost_into_the_distance_the_inflation_gives_it():
    cmap = costmap([{"id": "wall", "center": [0.0, 1.0], "size": [4.0, 0.2]}])  # its face at y = 0.9 m
    settings = CostmapSettings.from_params(DEFAULTS, "mppi")
    r, s = settings.padded(ROBOT.footprint).inscribed_radius, settings.cost_scaling_factor
    data = rollouts([(0.0, 0.0), (0.0, 0.0)], cmap=cmap)  # two robots standing still, 56 poses each
    data.y[0] = 0.5  # in the wall's inflation
    data.y[1] = -2.0  # in free space: the batch's least repulsion
    (cell,), _ = cmap.lookup(cmap.costs, np.array([[0.0, 0.5]]))
    assert 1 <= cell < 253
    distance = (s * r - math.log(cell) + math.log(253.0)) / s - r
    assert distance < 0.1  # within collision_margin_distance of the wall
    critical = 56 * (0.1 - distance)
    cost = build("ObstaclesCritic").score(data)
    assert cost[0] == pytest.approx(20.0 * critical + 1.5 * (0.7 - distance), rel=1e-4)
    assert cost[1] == 0.0
    data = rollouts([(0.0, 0.0)], cmap=cmap, path_length=0.3)
    data.y[0] = 0.5
    near_goal = build("ObstaclesCritic").score(data)
    assert near_goal[0] == pytest.approx(20.0 * critical, rel=1e-4)  # no repulsion near the goal


def test_obstacles_critic_with_consider_footprint_checks_the_corners():
    beside = [{"id": "b", "center": [0.0, 0.48], "size": [2.0, 0.2]}]  # 0.085 m from the footprint's side
    footprint = build("ObstaclesCritic", **{"ObstaclesCritic.consider_footprint": True})
    assert footprint.score(rollouts([(0.0, 1.0)], cmap=costmap(beside)))[0] >= OBSTACLES_COLLISION
    centre_only = build("ObstaclesCritic")
    assert centre_only.score(rollouts([(0.0, 1.0)], cmap=costmap(beside)))[0] < OBSTACLES_COLLISION / 10


def test_velocity_deadband_critic_penalises_speeds_the_drive_cannot_follow():
    critic = build("VelocityDeadbandCritic", **{"VelocityDeadbandCritic.deadband_velocities": [0.1, 0.1, 0.2]})
    cost = critic.score(rollouts([(0.05, 0.0), (-0.5, 0.5), (0.3, -0.1)]))
    assert cost[0] == pytest.approx(35.0 * (0.05 + 0.2) * 56 * 0.05, rel=1e-5)
    assert cost[1] == 0.0 and cost[2] == pytest.approx(35.0 * 0.1 * 56 * 0.05, rel=1e-5)
    assert not build("VelocityDeadbandCritic").score(rollouts([(0.0, 0.0)])).any()  # nav2's deadband: none
    with pytest.raises(UserError, match="deadband_velocities must be three numbers"):
        build("VelocityDeadbandCritic", **{"VelocityDeadbandCritic.deadband_velocities": [0.1, 0.2]})


def test_goal_critic_prefers_ending_nearer_the_goal_within_its_threshold():
    critic = build("GoalCritic")
    path = np.column_stack([np.linspace(0, 1, 21), np.zeros(21), np.zeros(21)])
    data = rollouts([(0.35, 0.0), (0.1, 0.0), (-0.2, 0.0)], path=path)
    cost = critic.score(data)
    assert cost[0] < cost[1] < cost[2]
    assert critic.score(rollouts([(0.3, 0.0)], path_length=1.5)) is None  # beyond threshold_to_consider (1.4 m)


def test_goal_angle_critic_prefers_turning_to_the_goal_heading():
    critic = build("GoalAngleCritic")
    path = np.array([[0.0, 0.0, 0.0], [0.2, 0.0, math.pi / 2]])
    cost = critic.score(rollouts([(0.0, 0.8), (0.0, 0.0), (0.0, -0.8)], path=path))
    assert cost[0] < cost[1] < cost[2]
    assert critic.score(rollouts([(0.0, 0.8)], path_length=1.0)) is None


def test_path_align_critic_prefers_the_rollout_along_the_path():
    critic = build("PathAlignCritic")
    cost = critic.score(rollouts([(0.5, 0.0), (0.5, 0.3), (0.5, -0.6)]))
    assert cost[0] < 0.5 and cost[0] < cost[1] < cost[2]  # 0.025 m: the first pose looked at is one step on
    far_offset = build("PathAlignCritic", **{"PathAlignCritic.offset_from_furthest": 60})
    assert far_offset.score(rollouts([(0.5, 0.0)])) is None


def test_path_align_critic_is_off_when_an_obstacle_sits_on_the_path():
    critic = build("PathAlignCritic")
    on_path = [{"id": "b", "center": [0.8, 0.0], "size": [0.6, 0.6]}]
    assert critic.score(rollouts([(0.5, 0.0), (0.5, 0.3)], cmap=costmap(on_path))) is None


def test_path_follow_critic_pulls_the_rollout_end_to_the_path_ahead():
    critic = build("PathFollowCritic")
    cost = critic.score(rollouts([(0.5, 0.0), (0.2, 0.0), (0.5, 0.4)]))
    assert cost[0] < cost[1] and cost[0] < cost[2]


def test_path_angle_critic_turns_towards_a_path_behind_the_robot():
    critic = build("PathAngleCritic")
    facing_away = Pose2D(0.0, 0.0, math.pi)  # the path runs along +x, the robot faces -x
    cost = critic.score(rollouts([(0.0, 1.0), (0.0, 0.0)], pose=facing_away))
    assert cost[0] < cost[1]
    assert critic.score(rollouts([(0.5, 0.0)])) is None  # already facing the path: within max_angle_to_furthest


def test_prefer_forward_critic_penalises_reversing():
    critic = build("PreferForwardCritic")
    cost = critic.score(rollouts([(0.3, 0.0), (-0.3, 0.0)]))
    assert cost[0] == 0.0 and cost[1] == pytest.approx(5.0 * 0.3 * 56 * 0.05, rel=1e-5)
    assert critic.score(rollouts([(-0.3, 0.0)], path_length=0.3)) is None  # near the goal reversing is free


def test_constraint_critic_penalises_velocities_beyond_the_limits():
    critic = build("ConstraintCritic")
    data = rollouts([(0.4, 0.0), (0.7, 0.0), (-0.5, 0.0)])
    cost = critic.score(data)
    assert cost[0] == 0.0
    assert cost[1] == pytest.approx(4.0 * 0.2 * 56 * 0.05, rel=1e-4)  # 0.2 m/s over vx_max 0.5
    assert cost[2] == pytest.approx(4.0 * 0.2 * 56 * 0.05, rel=1e-4)  # 0.2 m/s under the robot's -0.3


def test_twirling_critic_penalises_spinning():
    critic = build("TwirlingCritic")
    cost = critic.score(rollouts([(0.5, 0.0), (0.5, 0.5), (0.0, -1.5)]))
    assert cost[0] == 0.0 and cost[1] == pytest.approx(5.0) and cost[2] == pytest.approx(15.0)
    assert critic.score(rollouts([(0.0, 1.0)], path_length=0.1)) is None  # within the goal tolerance


def test_a_critic_that_is_not_enabled_is_not_built():
    params = {**DEFAULTS, "GoalCritic.enabled": False}
    settings = CostmapSettings.from_params(params, "mppi")
    names = [c.name for c in make_critics(params["critics"], params, CONSTRAINTS, ROBOT.footprint, settings)]
    assert "GoalCritic" not in names and names[0] == "ConstraintCritic"
