"""Obstacle points from the laser scan, and which of them each band pose is kept away from.

teb takes its obstacles from the local costmap; lpbench's TEB takes the scan returns themselves (``map``
frame). The optimisation problem has a fixed number ``k`` of obstacle slots per inner band pose so that
its symbolic form never changes; each slot holds one of the pose's nearest points, and unused slots a
point far away (which costs nothing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from lpbench_core.geometry import FloatArray, Pose2D

FAR = 1.0e3
"""Offset (m) of the filler point of an unused obstacle slot from its pose."""
_FILLER_OFFSET = np.array([FAR, 0.0])
"""A filler point from its pose (m, ``map``): :data:`FAR` along x."""
BOX_SLACK = 1e-6
"""Margin (m) of the box :meth:`ObstacleField.near` first selects points in, beyond the radius."""


@dataclass(frozen=True)
class Association:
    """Obstacle points per inner pose: (N-2, k, 2) in ``map``, and how many distinct real points are used."""

    points: FloatArray
    count: int


class ObstacleField:
    """The scan points one cycle plans against, indexed for nearest-neighbour queries.

    Points more than ``behind_dist`` (m) behind the robot are dropped (teb's
    ``costmap_obstacles_behind_robot_dist``); only points within ``cutoff`` (m) of a pose are associated
    with it (teb's ``obstacle_association_cutoff_factor`` x ``min_obstacle_dist``).
    """

    def __init__(self, points: FloatArray, robot: Pose2D, behind_dist: float, cutoff: float) -> None:
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if math.isfinite(behind_dist):
            ahead = (points - [robot.x, robot.y]) @ np.array([np.cos(robot.yaw), np.sin(robot.yaw)])
            points = points[ahead >= -behind_dist]
        self.points = points
        self.cutoff = cutoff

    def __len__(self) -> int:
        return len(self.points)

    @cached_property
    def _tree(self) -> cKDTree | None:
        """The k-d tree of the points, built on the first association (a field only checked with
        :meth:`near` never needs one)."""
        return cKDTree(self.points) if len(self.points) else None

    def near(self, centre: FloatArray, radius: float) -> FloatArray:
        """Points within ``radius`` (m) of any of the (K, 2) ``centre`` positions, in their order.

        For the few poses a band's check takes this is quicker than building a tree: the points in the
        box around the centres (:data:`BOX_SLACK` wider, so rounding cannot leave one out) are measured
        against every centre, comparing the squared distance with ``radius²`` as a k-d tree does."""
        centre = np.atleast_2d(centre)
        points = self.points
        if len(centre) == 0:
            return points[:0]
        reach = radius + BOX_SLACK
        points = points[((points >= centre.min(axis=0) - reach) & (points <= centre.max(axis=0) + reach)).all(axis=1)]
        gap = points[:, None, :] - centre[None, :, :]
        return points[(gap[..., 0] * gap[..., 0] + gap[..., 1] * gap[..., 1] <= radius * radius).any(axis=1)]

    def associate(self, poses: FloatArray, k: int, poses_affected: int) -> Association:
        """The ``k`` nearest points of each inner pose of a band (N, 3).

        As in teb's association by ``obstacle_poses_affected``, a point only counts for the poses within
        ``poses_affected // 2`` indices of the band pose nearest to it, so a pose is not pulled by an
        obstacle that another part of the band is already passing.
        """
        inner = poses[1:-1, :2]
        slots = np.repeat((inner + _FILLER_OFFSET)[:, None, :], k, axis=1)  # every slot a filler to begin with
        if self._tree is None or len(inner) == 0:  # no points, or a band of start and goal alone
            return Association(slots, 0)
        candidates = min(len(self.points), 3 * k)
        dist, idx = self._tree.query(inner, k=candidates, distance_upper_bound=self.cutoff)
        found = np.isfinite(dist).reshape(len(inner), -1)
        safe = np.where(found, idx.reshape(len(inner), -1), 0)
        gap = self.points[safe][:, :, None, :] - inner[None, None, :, :]  # each candidate to every inner pose
        owner = np.argmin(np.sqrt(gap[..., 0] * gap[..., 0] + gap[..., 1] * gap[..., 1]), axis=-1)
        valid = found & (np.abs(owner - np.arange(len(inner))[:, None]) <= poses_affected // 2)
        slot = np.cumsum(valid, axis=1) - 1  # a valid candidate's slot: the valid ones before it in its row
        rows, cols = np.nonzero(valid & (slot < k))  # the first k valid candidates of each row, nearest first
        used = safe[rows, cols]
        slots[rows, slot[rows, cols]] = self.points[used]
        return Association(slots, len(set(used.tolist())))
