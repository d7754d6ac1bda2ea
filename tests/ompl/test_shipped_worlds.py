"""Every task of every shipped world plans collision-free on its static known map, near its route length;
so does every generated world the BARN campaign ships."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lpbench_campaigns
from lpbench_core.registry import Registry
from lpbench_core.worlds import load_world
from lpbench_ompl.planner import OmplPlanner, Settings
from lpbench_ompl.plugin import DEFAULTS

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


@pytest.mark.slow
def test_every_generated_world_of_the_barn_campaign_plans_collision_free(robot):
    """The generator's route guarantee holds for the planner the campaign runs with: every one of the 50
    BARN worlds gets a path (through passages narrower than the safety margin allows, at
    ``min_safety_margin``) that keeps clear of the obstacles, with the defaults the campaign plans with."""
    folder = Path(lpbench_campaigns.__file__).parent / "barn_worlds"
    planner = OmplPlanner(Settings.from_params(DEFAULTS), robot.footprint)
    worlds = sorted(folder.glob("barn_*.yaml"))
    assert len(worlds) == 50
    reach = robot.footprint.circumscribed_radius + 0.1
    for file in worlds:
        world = load_world(file)
        known, task = known_map(world), world.tasks[0]
        path = planner.plan(task.start, task.goal, known, 0)
        near = [o for o in known.obstacles  # the path's neighbours only: the fields have hundreds of boxes
                if np.hypot(*(path.xy - [o.x, o.y]).T).min() <= reach + 0.5 * float(np.hypot(*o.size[:2]))]
        hits = colliding_poses(robot.footprint, turn_then_drive(path.poses, 3), near, 0.02)
        assert len(hits) == 0, f"{world.name}: {len(hits)} poses too close to an obstacle"
