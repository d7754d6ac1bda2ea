"""Small worlds and a planner factory for the OMPL planner's tests."""

from __future__ import annotations

from typing import Any, Callable

import pytest

from lpbench_core.maps import KnownMap
from lpbench_core.robot import RobotModel, load_robot
from lpbench_core.worlds import World, parse_world
from lpbench_ompl.planner import OmplPlanner
from lpbench_ompl.plugin import DEFAULTS, make_ompl

TEST_PARAMS = {**DEFAULTS, "time_limit": 600.0}
"""The defaults, but for OMPL's wall-clock fuse per search: one that no search reaches before its iteration
count ends it, however slow the machine under the tests. A test of the fuse sets its own."""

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

# A 12 m x 8 m yard with a box across the way from start to goal: the way below it, through a 1.6 m gap,
# is some 3 m shorter than the way above it, through a 2 m gap.
TWO_WAYS_WORLD = {
    "name": "two_ways",
    "bounds": [0.0, 0.0, 12.0, 8.0],
    "obstacles": [{"id": "block", "size": [1.0, 4.4], "center": [6.0, 3.8]}],
    "tasks": [{"name": "across", "start": [1.0, 2.0, 0.0], "goal": [11.0, 2.0, 0.0]}],
}
TWO_WAYS_BLOCK = (5.5, 6.5, 1.6, 6.0)
"""x_min, x_max, y_min, y_max (m) of the box in :data:`TWO_WAYS_WORLD`."""

# An 8 m x 8 m yard with a thin pillar ahead and to the left of the start: turning left on the spot
# towards the goal would sweep the footprint's front corner through it.
PILLAR_WORLD = {
    "name": "pillar",
    "bounds": [0.0, 0.0, 8.0, 8.0],
    "obstacles": [{"id": "pillar", "shape": "cylinder", "radius": 0.15, "center": [2.55, 2.75]}],
    "tasks": [{"name": "up", "start": [2.0, 2.0, 0.0], "goal": [2.0, 6.0, 1.5708]}],
}

# A 1.5 m wide dead end, the start inside it facing its end: the footprint can turn a little in it but
# not round (its corners reach 0.534 m from its centre, 0.784 m grown by the 0.25 m safety margin).
POCKET_WORLD = {
    "name": "pocket",
    "bounds": [0.0, 0.0, 10.0, 6.0],
    "obstacles": [
        {"id": "side_s", "size": [3.0, 0.2], "center": [8.5, 2.15]},
        {"id": "side_n", "size": [3.0, 0.2], "center": [8.5, 3.85]},
        {"id": "end", "size": [0.2, 1.9], "center": [9.9, 3.0]},
    ],
    "tasks": [{"name": "out", "start": [8.8, 3.0, 0.0], "goal": [2.0, 3.0, 3.14159]}],
}


def door_world(centre: float, width: float = 1.4) -> World:
    """A 10 m x 8 m yard split along y = 4 m by a 0.2 m wall with a door ``width`` m wide centred at x =
    ``centre`` m."""
    west, east = centre - width / 2.0, centre + width / 2.0
    return parse_world({
        "name": "door",
        "bounds": [0.0, 0.0, 10.0, 8.0],
        "obstacles": [
            {"id": "wall_w", "size": [west, 0.2], "center": [west / 2.0, 4.0]},
            {"id": "wall_e", "size": [10.0 - east, 0.2], "center": [(10.0 + east) / 2.0, 4.0]},
        ],
        "tasks": [{"name": "through", "start": [1.5, 1.5, 0.0], "goal": [8.5, 6.5, 0.0]}],
    })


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


@pytest.fixture(scope="session")
def two_ways_world() -> World:
    return parse_world(TWO_WAYS_WORLD)


@pytest.fixture(scope="session")
def pillar_world() -> World:
    return parse_world(PILLAR_WORLD)


@pytest.fixture(scope="session")
def pocket_world() -> World:
    return parse_world(POCKET_WORLD)


@pytest.fixture
def make_planner(robot: RobotModel) -> Callable[..., OmplPlanner]:
    """``make_planner(planner="RRTstar", ...)``: the ompl component's factory with :data:`TEST_PARAMS`
    updated with those parameters."""

    def make(**overrides: Any) -> OmplPlanner:
        return make_ompl({**TEST_PARAMS, **overrides}, robot)

    return make
