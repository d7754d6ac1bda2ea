"""ObstaclesCritic (nav2 MPPI): collisions, a penalty for passing closer than a margin, and a pull away
from obstacles, all from the local costmap's inflation.

Every pose of a rollout is looked up on the costmap (off the costmap: unknown, 255). With
``consider_footprint``, a pose whose cell costs at least what the inflation gives at the footprint's
circumscribed radius takes the highest cost along the footprint's outline instead (nav2's
footprintCostAtPose; lethal when the outline leaves the costmap), or stays lethal when its own cell is
(lpbench's addition, as in :mod:`~lpbench_mppi.critics.cost`). A pose is in collision when that cost is
lethal or unknown or, without ``consider_footprint``, inscribed; the rollout's first such pose ends it.
Each free-of-collision pose with a cost (>= 1) before it is at the distance the inflation gives that cost,
``(s * r - ln(cost) + ln(253)) / s`` (m; ``s`` the ``cost_scaling_factor``, ``r`` the footprint's inscribed
radius), less ``r`` when the cost is the centre cell's. A rollout in collision costs ``collision_cost``,
any other the sum of ``collision_margin_distance - d`` over its poses nearer than that margin; this, times
``critical_weight``, is added to ``repulsion_weight`` times the rollout's sum of ``inflation_radius - d``
(left out within ``near_goal_distance`` m of path left) less the batch's least such sum, over the
rollout's pose count; the total is raised to ``cost_power``. The critic has no ``cost_weight``. If every
rollout collides it sets ``fail``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from lpbench_core.costmap import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION, CostmapSettings
from lpbench_core.geometry import FloatArray, Footprint

from .base import CriticData, CriticParams
from .cost import FootprintStencil, circumscribed_cost


class ObstaclesCritic:
    """See the module's docstring. ``footprint`` is the padded one; ``settings`` the costmap's."""

    name = "ObstaclesCritic"

    def __init__(self, params: Mapping[str, Any], footprint: Footprint, settings: CostmapSettings) -> None:
        p = self.name
        self.params = CriticParams.from_params(params, p, weighted=False)
        self.consider_footprint = bool(params[f"{p}.consider_footprint"])
        self.repulsion_weight = np.float32(params[f"{p}.repulsion_weight"])
        self.critical_weight = np.float32(params[f"{p}.critical_weight"])
        self.collision_cost = np.float32(params[f"{p}.collision_cost"])
        self.margin = np.float32(params[f"{p}.collision_margin_distance"])
        self.near_goal_distance = float(params[f"{p}.near_goal_distance"])
        self.possible_collision_cost = circumscribed_cost(settings, footprint)
        self.stencil = FootprintStencil(footprint, settings.resolution)
        self.inscribed_radius = np.float32(footprint.inscribed_radius)
        self.inflation_radius = np.float32(settings.inflation_radius)
        self.scale = np.float32(settings.cost_scaling_factor)

    def score(self, data: CriticData) -> FloatArray | None:
        costmap = data.costmap
        i, j, inside = costmap.cells(np.stack([data.x, data.y], axis=-1))
        cost = np.where(inside, costmap.costs[i, j], NO_INFORMATION).astype(np.float32)
        by_footprint = np.zeros(cost.shape, dtype=bool)
        if self.consider_footprint:  # every pose on the costmap when the inflation is too short to tell
            threshold = self.possible_collision_cost if self.possible_collision_cost >= 1.0 else 0.0
            by_footprint = inside & (cost >= threshold)
            rows, cols = np.nonzero(by_footprint)
            if len(rows):
                outline = self.stencil.max_cost(costmap, i[rows, cols], j[rows, cols], data.yaw[rows, cols])
                centre = cost[rows, cols]
                cost[rows, cols] = np.where(centre == LETHAL_OBSTACLE, centre, outline)
        collision = (cost == LETHAL_OBSTACLE) | (cost == NO_INFORMATION)
        if not self.consider_footprint:
            collision |= cost == INSCRIBED_INFLATED_OBSTACLE
        collided = collision.any(axis=1)
        first = np.where(collided, collision.argmax(axis=1), cost.shape[1])
        counted = (np.arange(cost.shape[1])[None, :] < first[:, None]) & (cost >= 1.0)
        raw = np.zeros(len(cost), dtype=np.float32)
        repulsive = np.zeros(len(cost), dtype=np.float32)
        if self.inflation_radius != 0.0 and self.scale != 0.0:
            distance = self._distance(cost, by_footprint)
            near = counted & (distance < self.margin)
            raw = np.where(near, self.margin - distance, np.float32(0.0)).sum(axis=1, dtype=np.float32)
            if data.path_length >= self.near_goal_distance:
                repulsive = np.where(counted, self.inflation_radius - distance, np.float32(0.0)).sum(
                    axis=1, dtype=np.float32)
        raw[collided] = self.collision_cost
        data.collisions = int(collided.sum())
        data.fail = data.collisions == len(collided)
        normalised = (repulsive - repulsive.min()) / np.float32(cost.shape[1])
        return self.params.apply(self.critical_weight * raw + self.repulsion_weight * normalised)

    def _distance(self, cost: FloatArray, by_footprint: np.ndarray) -> FloatArray:
        """(B, T) the distance (m) to the nearest obstacle that each pose's cost stands for."""
        with np.errstate(divide="ignore"):
            logs = np.log(cost, dtype=np.float32)
        distance = (self.scale * self.inscribed_radius - logs + np.float32(math.log(253.0))) / self.scale
        return np.where(by_footprint, distance, distance - self.inscribed_radius)
