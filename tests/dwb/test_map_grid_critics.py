"""The map-grid critics' ``aggregation_type`` (``last``, ``sum``, ``product`` of the grid under a rollout's
poses) and their rejection of every rollout when no target cell is on the known costmap (nav2's
"Trajectory Hits Unreachable Area."), on constructed cycles and in the planner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Pose2D
from lpbench_dwb.critics.map_grid import UNREACHABLE

from .conftest import known_map, observe, straight_path, world
from .test_critics import Cycle

RESOLUTION = 0.05
"""m per costmap cell (the default): cell k spans [0.05 k, 0.05 (k + 1)) on each axis."""
PLAN = straight_path((-1.025, 0.025), (2.525, 0.025))
"""A plan along the middle of the cells of row 0, under every column the rollouts below reach."""
SLOW_STRAIGHT, FAST_LEFT = [0.2, 0.0, 0.0], [0.5, 0.0, 0.6]
"""Twists [vx, vy, wz] whose rollouts differ in length (one pose per 0.05 m) and in the rows they cross."""


def rows_off_the_plan(poses: FloatArray) -> FloatArray:
    """The Manhattan distance (cells) from each pose's cell to the plan's: the plan fills row 0 under every
    column in reach, so the nearest plan cell is straight below, ``|row|`` away."""
    return np.abs(np.floor(poses[:, 1] / RESOLUTION))


@pytest.fixture
def cycle(robot) -> Cycle:
    """The robot two cells above the plan (row 2), heading along it."""
    return Cycle(robot, Pose2D(0.025, 0.125), PLAN, Pose2D(2.525, 0.025))


@pytest.mark.parametrize(("aggregation", "combine"), [("last", lambda v: v[-1]), ("sum", np.sum), ("product", np.prod)])
def test_path_dist_aggregates_the_grid_under_the_real_poses(cycle, aggregation, combine):
    rollouts = cycle.rollouts(SLOW_STRAIGHT, FAST_LEFT)
    assert rollouts.counts[0] != rollouts.counts[1]  # the shorter one is padded with its last pose
    critic = cycle.critic("PathDist", **{"PathDist.aggregation_type": aggregation})
    expected = [combine(rows_off_the_plan(rollouts.poses[s, : rollouts.counts[s]])) for s in range(len(rollouts))]
    assert list(critic.score(rollouts).scores) == expected
    assert expected[1] != expected[0]


def test_sum_and_product_of_a_rollout_along_its_row(cycle):
    rollouts = cycle.rollouts(SLOW_STRAIGHT)
    poses = int(rollouts.counts[0])
    assert poses > 5
    for aggregation, expected in (("last", 2.0), ("sum", 2.0 * poses), ("product", 2.0**poses)):
        critic = cycle.critic("PathDist", **{"PathDist.aggregation_type": aggregation})
        assert critic.score(rollouts).scores[0] == expected, aggregation


def off_the_map(robot) -> Cycle:
    """The robot 1 m inside the known map's edge (x = 10), facing away from it, its plan beyond the edge:
    every rollout stays on known cells, no plan cell is one."""
    return Cycle(robot, Pose2D(9.0, 0.0, math.pi), straight_path((10.2, 0.0), (11.0, 0.0)), Pose2D(11.0, 0.0))


@pytest.mark.parametrize("name", ["PathDist", "GoalDist"])
def test_no_target_on_the_map_rejects_every_rollout_as_unreachable(robot, name):
    c = off_the_map(robot)
    rollouts = c.rollouts(SLOW_STRAIGHT, FAST_LEFT, [0.0, 0.0, 0.5])
    verdict = c.critic(name).score(rollouts)
    assert list(verdict.rejected) == [UNREACHABLE] and verdict.rejected[UNREACHABLE].all()


def test_a_target_on_the_map_is_not_unreachable(cycle):
    verdict = cycle.critic("PathDist").score(cycle.rollouts(SLOW_STRAIGHT, FAST_LEFT))
    assert not any(mask.any() for mask in verdict.rejected.values())


def test_the_planner_fails_naming_the_unreachable_plan(make_planner):
    pose, plan, goal = Pose2D(9.0, 0.0, math.pi), straight_path((10.2, 0.0), (11.0, 0.0)), Pose2D(11.0, 0.0)
    planner = make_planner()
    planner.set_plan(plan, goal, known_map(world([])))
    with pytest.raises(PlanningFailed) as failed:
        planner.compute(observe(pose, np.empty((0, 2))))
    samples = int(planner.diagnostics()["samples"])
    # PathDist comes before GoalDist in the critics list: every rollout is charged to it
    assert failed.value.reason == (f"no legal trajectory: 0 of {samples} samples legal; "
                                   f"PathDist rejected {samples} ({UNREACHABLE} {samples})")
    planner.set_plan(plan, goal, known_map(world([], bounds=(-10, -10, 12, 10))))  # the plan on the map
    assert planner.compute(observe(pose, np.empty((0, 2)))).is_finite()
