"""Small worlds and a planner factory for the OMPL planner's tests."""

from __future__ import annotations

from typing import Any, Callable

import pytest

from lpbench_core.maps import KnownMap
from lpbench_core.robot import RobotModel, load_robot
from lpbench_core.worlds import World, parse_world
from lpbench_ompl.planner import OmplPlanner
from lpbench_ompl.plugin import DEFAULTS, make_ompl

# A 12 m x 6 m yard split by a wall with a 1.5 m gap at its north end, a pillar and a desk west of it.
GAP_WORLD = {
    "name": "gap",
    "bounds": [0.0, 0.0, 12.0, 6.0],
    "obstacles": [
        {"id": "wall", "size": [0.2, 4.5], "center": [6.0, 2.25]},
        {"id": "pillar", "shape": "cylinder", "radius": 0.3, "center": [3.0, 3.0]},
        {"id": "desk_3", "size": [1.6, 0.8], "center": [2.5, 5.0], "yaw": 0.3},
    ],
    "tasks": [{"name": "across", "start": [1.0, 1.0, 0.0], "goal": [11.0, 1.0, 0.0]}],
}

# The same yard with the gap closed by a ring of boxes around the goal.
WALLED_WORLD = {
    "name": "walled",
    "bounds": [0.0, 0.0, 12.0, 6.0],
    "obstacles": [
        {"id": "ring_w", "size": [0.2, 3.0], "center": [8.5, 2.5]},
        {"id": "ring_e", "size": [0.2, 3.0], "center": [11.5, 2.5]},
        {"id": "ring_s", "size": [3.2, 0.2], "center": [10.0, 1.0]},
        {"id": "ring_n", "size": [3.2, 0.2], "center": [10.0, 4.0]},
    ],
    "tasks": [{"name": "inside", "start": [2.0, 2.5, 0.0], "goal": [10.0, 2.5, 0.0]}],
}


def known_map(world: World) -> KnownMap:
    return KnownMap.from_obstacles(world.instance("static").mapped_obstacles, world.bounds)


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot()


@pytest.fixture(scope="session")
def gap_world() -> World:
    return parse_world(GAP_WORLD)


@pytest.fixture(scope="session")
def walled_world() -> World:
    return parse_world(WALLED_WORLD)


@pytest.fixture
def make_planner(robot: RobotModel) -> Callable[..., OmplPlanner]:
    """``make_planner(planner="RRTstar", ...)``: the ompl component's factory with those parameters."""

    def make(**overrides: Any) -> OmplPlanner:
        return make_ompl({**DEFAULTS, **overrides}, robot)

    return make
