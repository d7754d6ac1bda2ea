"""CostCritic (nav2 MPPI): obstacle costs from the local costmap, and collisions.

Every ``trajectory_point_step``-th pose of a rollout is looked up on the costmap (off the costmap: unknown,
255). Free cells add nothing; a pose in collision makes the rollout cost ``collision_cost`` outright; other
poses add ``critical_cost`` at or above ``near_collision_cost`` and their cell's cost below it (except near
the goal, within ``near_goal_distance`` m of path left). The sum times ``cost_weight / 254``, divided by the
number of poses looked at, is the rollout's cost. A pose is in collision when its cell is lethal or unknown
(nav2's local costmap does not track unknown space) or, without ``consider_footprint``, inscribed; with
``consider_footprint``, a pose whose cell costs at least what the inflation gives at the footprint's
circumscribed radius is checked with the whole footprint: in collision when any cell along its outline is
lethal or unknown (nav2's footprintCostAtPose; the outline's cells are looked up from a stencil per 2.5
degrees of heading, :class:`FootprintStencil`), or (lpbench's addition) its own cell is lethal: nav2 checks
the outline only, so a small obstacle wholly under the footprint goes unnoticed there. If every rollout
collides the critic sets ``fail``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from lpbench_core.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    CostmapSettings,
    LocalCostmap,
)
from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Footprint

from .base import CriticData, CriticParams


def circumscribed_cost(settings: CostmapSettings, footprint: Footprint) -> float:
    """The inflation cost at the footprint's circumscribed radius (nav2's findCircumscribedCost), or 0 when
    the inflation does not reach that far (then every non-free pose is checked with the footprint)."""
    radius, inscribed = footprint.circumscribed_radius, footprint.inscribed_radius
    if settings.inflation_radius < radius:
        return 0.0
    if radius <= inscribed:
        return float(INSCRIBED_INFLATED_OBSTACLE)
    decay = math.exp(-settings.cost_scaling_factor * (radius - inscribed))
    return float(int((INSCRIBED_INFLATED_OBSTACLE - 1) * decay))


def outline(footprint: Footprint, spacing: float) -> FloatArray:
    """(K, 2) points along the footprint's edges (``base_link``, m), at most ``spacing`` apart."""
    v = footprint.vertices
    parts = []
    for a, b in zip(v, np.roll(v, -1, axis=0)):
        n = max(int(math.ceil(np.linalg.norm(b - a) / spacing)), 1)
        parts.append(a + np.arange(n)[:, None] / n * (b - a))
    return np.vstack(parts)


class CostCritic:
    """See the module's docstring. ``footprint`` is the padded one; ``settings`` the costmap's."""

    name = "CostCritic"

    def __init__(self, params: Mapping[str, Any], footprint: Footprint, settings: CostmapSettings) -> None:
        p = self.name
        self.params = CriticParams.from_params(params, p)
        self.critical_cost = float(params[f"{p}.critical_cost"])
        self.near_collision_cost = int(params[f"{p}.near_collision_cost"])
        self.consider_footprint = bool(params[f"{p}.consider_footprint"])
        self.collision_cost = float(params[f"{p}.collision_cost"])
        self.near_goal_distance = float(params[f"{p}.near_goal_distance"])
        self.step = int(params[f"{p}.trajectory_point_step"])
        if self.step < 1:
            raise UserError(f"mppi: {p}.trajectory_point_step must be >= 1, got {self.step}")
        self.possible_collision_cost = circumscribed_cost(settings, footprint)
        self.stencil = FootprintStencil(footprint, settings.resolution)

    def score(self, data: CriticData) -> FloatArray | None:
        costmap = data.costmap
        x, y, yaw = data.x[:, :: self.step], data.y[:, :: self.step], data.yaw[:, :: self.step]
        i, j, inside = costmap.cells(np.stack([x, y], axis=-1))
        cost = np.where(inside, costmap.costs[i, j], NO_INFORMATION).astype(np.float32)
        collision = self._collisions(costmap, cost, x, y, yaw)
        near_goal = data.path_length < self.near_goal_distance
        critical = cost >= self.near_collision_cost
        added = np.where(critical, np.float32(self.critical_cost), np.float32(0.0) if near_goal else cost)
        repulsive = added.sum(axis=1, dtype=np.float32)
        collided = collision.any(axis=1)
        repulsive[collided] = self.collision_cost
        data.collisions = int(collided.sum())
        data.fail = data.collisions == len(collided)
        return self.params.apply(repulsive / np.float32(254.0 * x.shape[1]))

    def _collisions(self, costmap: LocalCostmap, cost: FloatArray, x: FloatArray, y: FloatArray,
                    yaw: FloatArray) -> np.ndarray:
        """(B, S) whether each looked-at pose is in collision."""
        if not self.consider_footprint:
            return cost >= INSCRIBED_INFLATED_OBSTACLE
        checked = cost >= max(self.possible_collision_cost, 1.0)
        collision = cost == LETHAL_OBSTACLE
        rows, cols = np.nonzero(checked)
        if len(rows):
            collision[rows, cols] |= self._footprint_hits(costmap, x[rows, cols], y[rows, cols], yaw[rows, cols])
        return collision

    def _footprint_hits(self, costmap: LocalCostmap, x: FloatArray, y: FloatArray, yaw: FloatArray) -> np.ndarray:
        """(M,) whether any outline cell of the footprint at each pose is lethal or unknown, or the pose is off
        the costmap (then a vertex is, which nav2 counts lethal)."""
        i, j, inside = costmap.cells(np.stack([x, y], axis=-1))
        hits = ~inside
        if inside.any():
            hits[inside] = self.stencil.hits(costmap, i[inside], j[inside], yaw[inside])
        return hits


class FootprintStencil:
    """The cells the footprint's outline covers, relative to the cell of its centre, for ``bins`` headings
    (nav2 rasterises the outline of the footprint at the exact pose; here the pose is taken at its cell's
    centre and its heading to the nearest bin, 2.5 degrees by default: at most one cell's difference)."""

    def __init__(self, footprint: Footprint, resolution: float, bins: int = 144) -> None:
        self.bins = bins
        self.pad = int(math.ceil(footprint.circumscribed_radius / resolution)) + 2
        points = outline(footprint, resolution / 2)
        offsets = []
        for yaw in np.arange(bins) * (2 * math.pi / bins):
            c, s = math.cos(yaw), math.sin(yaw)
            di = np.floor(0.5 + (s * points[:, 0] + c * points[:, 1]) / resolution).astype(np.int64)
            dj = np.floor(0.5 + (c * points[:, 0] - s * points[:, 1]) / resolution).astype(np.int64)
            offsets.append(np.unique(np.column_stack([di, dj]), axis=0))
        width = max(len(o) for o in offsets)
        self.offsets = np.stack([np.vstack([o, np.repeat(o[:1], width - len(o), axis=0)]) for o in offsets])
        self._flat: tuple[int, np.ndarray] | None = None

    def hits(self, costmap: LocalCostmap, i: np.ndarray, j: np.ndarray, yaw: FloatArray) -> np.ndarray:
        """(M,) whether the outline at poses in cells (``i``, ``j``) heading ``yaw`` (rad) touches a lethal or
        unknown cell, or leaves the costmap."""
        return self.max_cost(costmap, i, j, yaw) >= LETHAL_OBSTACLE

    def max_cost(self, costmap: LocalCostmap, i: np.ndarray, j: np.ndarray, yaw: FloatArray) -> np.ndarray:
        """(M,) the highest cost along the outline at poses in cells (``i``, ``j``) heading ``yaw`` (rad):
        lethal where it leaves the costmap (nav2's footprintCost)."""
        costs = np.pad(costmap.costs, self.pad, constant_values=LETHAL_OBSTACLE).ravel()
        cols = costmap.shape[1] + 2 * self.pad
        offsets = self._flat_offsets(cols)
        heading = np.rint(np.asarray(yaw, dtype=np.float64) * (self.bins / (2 * math.pi))).astype(np.int64) % self.bins
        centre = (i + self.pad) * cols + (j + self.pad)
        return costs[centre[:, None] + offsets[heading]].max(axis=1)

    def _flat_offsets(self, cols: int) -> np.ndarray:
        """(bins, K) offsets of the outline cells in a row-major grid ``cols`` wide (cached)."""
        if self._flat is None or self._flat[0] != cols:
            self._flat = (cols, (self.offsets[..., 0] * cols + self.offsets[..., 1]).astype(np.intp))
        return self._flat[1]
