"""What every MPPI critic sees in one iteration, and the parameters every critic has.

Batch arrays are (B, T) float32: B rollouts of T steps. Poses are in ``map`` (m, rad), velocities in
``base_link`` (m/s, rad/s). The path is the (P, 3) part of the global plan the controller follows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Mapping

import numpy as np

from lpbench_core.costmap import INSCRIBED_INFLATED_OBSTACLE, LocalCostmap
from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Pose2D


@dataclass
class CriticData:
    """One iteration's rollouts (``x``, ``y``, ``yaw``) and the velocities behind them (``vx``, ``wz``), the
    robot's ``pose``, the ``path`` and its length (m), the ``costmap``, ``model_dt`` (s) and the goal
    checker's ``xy_goal_tolerance`` (m). A collision-checking critic counts the rollouts in ``collisions`` and
    sets ``fail`` when that is all of them."""

    x: FloatArray
    y: FloatArray
    yaw: FloatArray
    vx: FloatArray
    wz: FloatArray
    pose: Pose2D
    path: FloatArray
    path_length: float
    costmap: LocalCostmap
    model_dt: float
    xy_goal_tolerance: float
    fail: bool = field(default=False)
    collisions: int = field(default=0)

    @property
    def batch(self) -> int:
        return self.x.shape[0]

    @cached_property
    def path_distances(self) -> FloatArray:
        """(P,) path length (m) from the first path pose to each."""
        steps = np.linalg.norm(np.diff(self.path[:, :2], axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(steps)])

    @cached_property
    def furthest_reached_path_point(self) -> int:
        """The furthest path index any rollout's end is nearest to, among the path points no further along
        the path than the rollout is long (nav2's findPathFurthestReachedPoint)."""
        travelled = np.hypot(np.diff(self.x, axis=1), np.diff(self.y, axis=1)).sum(axis=1)
        reachable = np.minimum(np.searchsorted(self.path_distances, travelled, side="left"), len(self.path) - 1)
        dx = self.path[None, :, 0] - self.x[:, -1:]
        dy = self.path[None, :, 1] - self.y[:, -1:]
        squared = dx * dx + dy * dy
        squared[np.arange(len(self.path))[None, :] > reachable[:, None]] = np.inf
        return int(np.argmin(squared, axis=1).max())

    @cached_property
    def path_pts_valid(self) -> np.ndarray:
        """(P - 1,) whether each path pose but the last lies on the costmap in free or inflated space (not
        lethal, inscribed or unknown: nav2's findPathCosts for a costmap that does not track unknown space)."""
        costs, inside = self.costmap.lookup(self.costmap.costs, self.path[:-1, :2])
        return inside & (costs < INSCRIBED_INFLATED_OBSTACLE)


@dataclass(frozen=True)
class CriticParams:
    """Every critic's ``enabled``, ``cost_power`` and ``cost_weight``."""

    enabled: bool
    power: int
    weight: float

    @classmethod
    def from_params(cls, params: Mapping[str, Any], name: str, weighted: bool = True) -> CriticParams:
        """The critic ``name``'s settings; one that is not ``weighted`` (ObstaclesCritic, which weighs its
        parts itself) has no ``cost_weight`` and takes 1."""
        power = int(params[f"{name}.cost_power"])
        if power < 1:
            raise UserError(f"mppi: {name}.cost_power must be >= 1, got {power}")
        weight = float(params[f"{name}.cost_weight"]) if weighted else 1.0
        return cls(bool(params[f"{name}.enabled"]), power, weight)

    def apply(self, cost: FloatArray) -> FloatArray:
        """``(cost * weight) ** power``, as nav2 weighs every critic."""
        weighted = cost * np.float32(self.weight)
        return weighted if self.power == 1 else weighted**self.power


def angle_difference(a: FloatArray | float, b: FloatArray | float) -> FloatArray:
    """``b - a`` wrapped to [-pi, pi] (rad)."""
    return np.arctan2(np.sin(np.subtract(b, a)), np.cos(np.subtract(b, a)))
