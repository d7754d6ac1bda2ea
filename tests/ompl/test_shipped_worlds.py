"""Every task of every shipped world plans collision-free on its static known map, near its route length."""

from __future__ import annotations

import pytest

from lpbench_core.registry import Registry

from .conftest import known_map
from .footprint_check import turn_then_drive, colliding_poses

WORLDS = ("playground", "office", "warehouse")
DETOUR = 1.25
"""Longest path allowed, as a multiple of the task's documented route length."""


@pytest.mark.parametrize("name", WORLDS)
def test_every_task_of_a_shipped_world_plans_collision_free(make_planner, robot, name):
    world = Registry.load().world(name)
    known = known_map(world)
    planner = make_planner()
    for task in world.tasks:
        path = planner.plan(task.start, task.goal, known, 0)
        hits = colliding_poses(robot.footprint, turn_then_drive(path.poses, 3), known.obstacles, 0.05)
        assert len(hits) == 0, f"{name}/{task.name}: {len(hits)} poses too close to an obstacle"
        assert path.length() <= DETOUR * task.route_length, f"{name}/{task.name}: {path.length():.1f} m"
