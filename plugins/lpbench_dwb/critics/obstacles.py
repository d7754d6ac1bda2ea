"""Obstacle critics: the costmap under the robot's centre (BaseObstacle) or outline (ObstacleFootprint)."""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import distance_transform_edt

from lpbench_core.geometry import FloatArray, Footprint
from lpbench_core.maps import KnownMap

from ..collision import FootprintChecker, ObstacleSet
from lpbench_core.costmap import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION, LocalCostmap
from ..plan import densify
from ..trajectories import Rollouts
from .base import Critic, Frame, Verdict, first_failures

OFF_GRID = "Trajectory Goes Off Grid."
HITS_OBSTACLE = "Trajectory Hits Obstacle."
POINT_RADIUS = 0.001  # m, the sphere standing for one sensed point in the contact test


def _aggregate(pose_scores: FloatArray, counts: NDArray[np.int64], sum_scores: bool) -> FloatArray:
    """Per-rollout score from (S, N) pose scores, of which rollout ``s`` has ``counts[s]``: the last pose's,
    or with ``sum_scores`` the sum over its poses (nav2's BaseObstacleCritic::scoreTrajectory)."""
    if sum_scores:
        return np.where(np.arange(pose_scores.shape[1]) < counts[:, None], pose_scores, 0.0).sum(axis=1)
    return pose_scores[np.arange(len(counts)), counts - 1]


class BaseObstacleCritic(Critic):
    """Cost of the cell under the robot's centre at the rollout's last pose (or summed over its poses with
    ``sum_scores``); a rollout with any pose over a lethal, inscribed or unknown cell, or off the costmap,
    is illegal."""

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.sum_scores = bool(params[f"{name}.sum_scores"])
        self._costmap: LocalCostmap | None = None

    def prepare(self, frame: Frame) -> None:
        self._costmap = frame.costmap

    def score(self, rollouts: Rollouts) -> Verdict:
        costs, inside = self._costmap.lookup(self._costmap.costs, rollouts.poses[..., :2])
        valid = rollouts.valid
        blocked = (costs >= INSCRIBED_INFLATED_OBSTACLE) & inside
        rejected = first_failures({OFF_GRID: ~inside & valid, HITS_OBSTACLE: blocked & valid})
        return Verdict(_aggregate(costs.astype(float), rollouts.counts, self.sum_scores), rejected)


class ObstacleFootprintCritic(Critic):
    """Highest cost of the costmap cells under the robot's outline at the rollout's last pose (or summed
    over its poses with ``sum_scores``), weighted ``resolution * scale`` as in nav2. A rollout is illegal
    when at any pose its centre or outline leaves the costmap or crosses a lethal or unknown cell, as in
    nav2, and also when the footprint touches an obstacle the outline cannot see, such as one inside it:
    that contact test (against the known map's shapes and the scan points) runs in FCL, only for the
    poses the costmap's clearance cannot clear, and only for rollouts that can still win (the critic is
    deferred)."""

    deferred = True

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.sum_scores = bool(params[f"{name}.sum_scores"])
        self._footprint = footprint
        self._checker = FootprintChecker(footprint)
        self._frame: Frame | None = None
        resolution = self.resolution = float(params["local_costmap.resolution"])
        vertices = footprint.vertices
        outline = densify(np.vstack([vertices, vertices[:1]]), resolution)[:-1] / resolution
        self._outline = (outline[:, 0] + 1j * outline[:, 1]).astype(np.complex64)  # in cells, x + 1j * y
        radius = footprint.circumscribed_radius
        # farther (m) than this from the centre, nothing lies in a cell under the outline
        self._reach = radius + math.sqrt(2) * resolution
        self._margin = np.array([-radius, -radius, radius, radius])  # grows a box of positions to hold the robot
        self._concern: FloatArray = np.empty((0, 0))
        self._danger: FloatArray = np.empty((0, 0))
        self._known: tuple[KnownMap, ObstacleSet] | None = None
        self._scan: FloatArray = np.empty((0, 2))

    @property
    def weight(self) -> float:
        return self.resolution * self.scale

    def prepare(self, frame: Frame) -> None:
        costmap = frame.costmap
        self._frame = frame
        unknown = distance_transform_edt(~costmap.unknown) * costmap.resolution if costmap.unknown.any() else np.inf
        # Per cell (m): no lethal or unknown cell is nearer than danger; no costly cell nearer than concern
        # (the lethal cell that inflates it less the inflation reach, or an unknown one).
        self._danger = np.minimum(costmap.clearance, unknown)
        self._concern = np.minimum(np.maximum(costmap.clearance - costmap.reach, 0.0), unknown)
        if self._known is None or self._known[0] is not frame.known_map:
            known = frame.known_map
            self._known = (known, ObstacleSet(known.obstacles, known.extra_points, POINT_RADIUS))
        self._scan = frame.scan

    def score(self, rollouts: Rollouts) -> Verdict:
        costmap = self._frame.costmap
        poses, valid = rollouts.poses, rollouts.valid
        centre_on = np.ones(valid.shape, dtype=bool)
        footprint_on = np.ones(valid.shape, dtype=bool)
        unsure = ~self._on_grid(rollouts)
        if unsure.any():
            edge = poses[unsure]
            centre_on[unsure] = costmap.cells(edge[..., :2])[2]
            c, s = np.cos(edge[..., 2:]), np.sin(edge[..., 2:])
            v = self._footprint.vertices
            corners = np.stack(
                [edge[..., :1] + c * v[:, 0] - s * v[:, 1], edge[..., 1:2] + s * v[:, 0] + c * v[:, 1]], axis=-1
            )
            footprint_on[unsure] = costmap.cells(corners)[2].all(axis=-1)
        i, j, _ = costmap.cells(poses[..., :2])
        scored = valid if self.sum_scores else np.arange(valid.shape[1]) == rollouts.counts[:, None] - 1
        # the outline is looked up where it may cross a lethal or unknown cell, and where it is scored
        near = valid & centre_on & footprint_on & (self._concern[i, j] <= self._reach)
        near &= scored | (self._danger[i, j] <= self._reach)
        pose_cost = np.zeros(valid.shape)
        lethal = np.zeros(valid.shape, dtype=bool)
        unknown = np.zeros(valid.shape, dtype=bool)
        if near.any():
            costs = self._outline_costs(poses[near])
            lethal[near] = (costs == LETHAL_OBSTACLE).any(axis=-1)
            unknown[near] = (costs == NO_INFORMATION).any(axis=-1)
            pose_cost[near] = np.where(costs == NO_INFORMATION, 0, costs).max(axis=-1)
        rejected = first_failures(
            {
                OFF_GRID: ~centre_on & valid,
                "Footprint Goes Off Grid.": centre_on & ~footprint_on & valid,
                HITS_OBSTACLE: lethal,
                "Trajectory Hits Unknown Region.": unknown,
            }
        )
        return Verdict(_aggregate(pose_cost, rollouts.counts, self.sum_scores), rejected)

    def lower_bound(self, rollouts: Rollouts) -> FloatArray:
        """The outline cost at the last pose: the score itself of a legal rollout, a floor under the sum
        (which adds the first pose's, every rollout's, too)."""
        rows = np.flatnonzero(self._on_grid(rollouts))
        bound = np.zeros(len(rollouts))
        if len(rows):
            bound[rows] = self._highest_costs(rollouts.poses[rows, rollouts.counts[rows] - 1])
            if self.sum_scores:
                bound[rows] += self._highest_costs(rollouts.poses[rows[0], :1])[0]
        return bound

    def _on_grid(self, rollouts: Rollouts) -> NDArray[np.bool_]:
        """(S,) whether the footprint stays on the grid at every pose, by each rollout's bounding box."""
        return self._frame.costmap.contains(rollouts.extent + self._margin)

    def _highest_costs(self, poses: FloatArray) -> FloatArray:
        """(P,) highest known cost under the outline at (P, 3) poses whose footprint lies on the grid."""
        near = self._frame.costmap.lookup(self._concern, poses[:, :2])[0] <= self._reach
        highest = np.zeros(len(poses))
        if near.any():
            costs = self._outline_costs(poses[near])
            highest[near] = np.where(costs == NO_INFORMATION, 0, costs).max(axis=-1)
        return highest

    def _outline_costs(self, poses: FloatArray) -> np.ndarray:
        """(P, M) costs of the cells under the outline at (P, 3) poses whose footprint lies on the grid."""
        costmap = self._frame.costmap
        # outline points in cells as complex numbers (column + 1j * row): one rotation, one shift; single
        # precision is exact to 1e-5 cells over a costmap's width and halves the memory traffic
        centre = ((poses[:, 0] - costmap.origin[0]) + 1j * (poses[:, 1] - costmap.origin[1])) / costmap.resolution
        rotation = np.exp(1j * poses[:, 2]).astype(np.complex64)
        cells = centre.astype(np.complex64)[:, None] + rotation[:, None] * self._outline
        index = cells.imag.astype(np.intp)
        index *= costmap.shape[1]
        index += cells.real.astype(np.intp)
        return costmap.costs.ravel().take(index)

    def confirm(self, rollouts: Rollouts, index: int) -> str | None:
        costmap = self._frame.costmap
        poses = rollouts.poses[index, : rollouts.counts[index]]
        clearance = costmap.lookup(costmap.clearance, poses[:, :2])[0]
        reach = self._reach
        close = np.flatnonzero(clearance <= reach)
        if not len(close):
            return None
        ordered = poses[close[np.argsort(clearance[close], kind="stable")]]
        low, high = ordered[:, :2].min(axis=0) - reach, ordered[:, :2].max(axis=0) + reach
        nearby = self._scan[((self._scan >= low) & (self._scan <= high)).all(axis=1)]
        # only points within the footprint's reach of some pose can touch it there
        gaps = np.linalg.norm(nearby[:, None, :] - ordered[None, :, :2], axis=2)
        touchable = nearby[(gaps <= self._footprint.circumscribed_radius + POINT_RADIUS).any(axis=1)]
        sensed = ObstacleSet(points=touchable, point_radius=POINT_RADIUS)
        return HITS_OBSTACLE if self._checker.first_contact(ordered, (self._known[1], sensed)) >= 0 else None
