"""Constructed scenes for the MPPI tests: the DWB tests' worlds, scans and closed loop, and critic inputs
built from hand-made rollouts."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import pytest

from lpbench_core.costmap import CostmapSettings, LocalCostmap
from lpbench_core.geometry import FloatArray, Pose2D
from lpbench_core.robot import RobotModel, load_robot
from lpbench_mppi.critics import CriticData
from lpbench_mppi.motion import integrate
from lpbench_mppi.plugin import DEFAULTS, make_mppi
from tests.dwb.conftest import known_map, outline_points, world

STEPS, DT = 56, 0.05


def costmap(obstacles: list[dict[str, Any]], centre: Pose2D = Pose2D(0.0, 0.0), robot: RobotModel | None = None,
            mapped: bool = True) -> LocalCostmap:
    """The MPPI default local costmap around ``centre`` of a constructed world; unmapped obstacles are scanned."""
    robot = robot or load_robot()
    settings = CostmapSettings.from_params(DEFAULTS, "mppi")
    w = world(obstacles)
    scan = np.empty((0, 2)) if mapped else outline_points(w.obstacles)
    return LocalCostmap.build(settings, settings.padded(robot.footprint).inscribed_radius, centre,
                              known_map(w, mapped), scan)


def rollouts(twists: Sequence[tuple[float, float]], pose: Pose2D = Pose2D(0.0, 0.0), path: FloatArray | None = None,
             cmap: LocalCostmap | None = None, path_length: float | None = None) -> CriticData:
    """Critic input: one rollout per constant (vx m/s, wz rad/s) twist held for 56 steps of 0.05 s from
    ``pose``, following ``path`` (default: straight along +x for 3 m) on ``cmap`` (default: empty)."""
    vx = np.repeat(np.array([t[0] for t in twists], dtype=np.float32)[:, None], STEPS, axis=1)
    wz = np.repeat(np.array([t[1] for t in twists], dtype=np.float32)[:, None], STEPS, axis=1)
    x, y, yaw = integrate(pose, vx, wz, DT)
    if path is None:
        xs = np.arange(0.0, 3.0 + 1e-9, 0.05)
        path = np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)])
    length = float(np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1).sum()) if path_length is None else path_length
    return CriticData(x, y, yaw, vx, wz, pose, path, length, cmap or costmap([]), DT, 0.25)


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot()


@pytest.fixture
def make_planner(robot: RobotModel):
    """``make_planner(**overrides)``: an MPPI planner with the defaults and the given parameters."""

    def build(seed: int = 0, **overrides: Any):
        return make_mppi({**DEFAULTS, **overrides}, robot, seed=seed)

    return build
