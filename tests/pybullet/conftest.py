"""Small worlds and simulators for the pybullet tests."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import pytest
from lpbench_pybullet.params import SimulatorParams
from lpbench_pybullet.sim import PybulletSimulator

from lpbench_core.geometry import Pose2D
from lpbench_core.robot import RobotModel, load_robot
from lpbench_core.worlds import World, parse_world

QUIET = {"noise": False}


def make_world(*obstacles: dict[str, Any], variants: dict[str, Any] | None = None) -> World:
    """A 20 m x 10 m world with the given obstacle entries (world-file syntax) and one task."""
    return parse_world(
        {
            "name": "test",
            "bounds": [-5.0, -5.0, 15.0, 5.0],
            "obstacles": list(obstacles),
            "tasks": [{"name": "main", "start": [0.0, 0.0, 0.0], "goal": [10.0, 0.0, 0.0]}],
            "variants": variants or {},
        }
    )


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot()


@pytest.fixture
def simulate(robot: RobotModel) -> Iterator[Callable[..., PybulletSimulator]]:
    """``simulate(world, variant="static", seed=0, start=None (the origin), **params)``: a loaded simulator,
    closed after the test."""
    made: list[PybulletSimulator] = []

    def build(
        world: World, variant: str = "static", seed: int = 0, start: Pose2D | None = None, **params: Any
    ) -> PybulletSimulator:
        sim = PybulletSimulator(SimulatorParams(**params))
        made.append(sim)
        sim.load(world.instance(variant), robot, start or Pose2D(0.0, 0.0, 0.0), seed)
        return sim

    yield build
    for sim in made:
        sim.close()
