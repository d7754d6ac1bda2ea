"""The global plan as DWB keeps it: pruned of passed poses and cut to the part near the robot
(nav2's DWBLocalPlanner::transformGlobalPlan). Everything is in ``map`` (m, rad)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Pose2D


@dataclass(frozen=True)
class PruneSettings:
    """``prune_plan``/``prune_distance`` drop passed poses; ``shorten_transformed_plan``/
    ``forward_prune_distance`` (negative: no limit) bound how far ahead the critics see (m)."""

    prune_plan: bool
    prune_distance: float
    shorten_transformed_plan: bool
    forward_prune_distance: float

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> PruneSettings:
        forward = float(params["forward_prune_distance"])
        return cls(
            prune_plan=bool(params["prune_plan"]),
            prune_distance=float(params["prune_distance"]),
            shorten_transformed_plan=bool(params["shorten_transformed_plan"]),
            forward_prune_distance=np.inf if forward < 0 else forward,
        )


class GlobalPlan:
    """The path being followed; :meth:`local_part` prunes it as the robot advances."""

    def __init__(self, poses: FloatArray, settings: PruneSettings) -> None:
        if len(poses) == 0:
            raise PlanningFailed("received a plan with zero poses")
        self.poses = np.array(poses, dtype=float)
        self.settings = settings
        # (len(poses) - 1,) segment lengths (m), found once: each depends on its two poses only
        self._segments = np.linalg.norm(np.diff(self.poses[:, :2], axis=0), axis=1)

    def local_part(self, robot: Pose2D, window_radius: float) -> FloatArray:
        """The (K, 3) poses the critics see: from the first pose within reach of the robot (searched up to
        ``prune_distance`` of path length) to the first beyond the forward limit; with ``prune_plan`` the
        poses before it are dropped for good. ``window_radius`` is half the costmap's larger side (m)."""
        s = self.settings
        start_radius = min(window_radius, s.prune_distance) if s.prune_plan else window_radius
        end_radius = min(window_radius, s.forward_prune_distance) if s.shorten_transformed_plan else window_radius
        travelled = np.concatenate([[0.0], np.cumsum(self._segments)])
        beyond = np.flatnonzero(travelled > s.prune_distance)
        prune_point = int(beyond[0]) if len(beyond) else len(self.poses)
        distance = np.hypot(self.poses[:, 0] - robot.x, self.poses[:, 1] - robot.y)
        near = np.flatnonzero(distance[:prune_point] < start_radius)
        begin = int(near[0]) if len(near) else prune_point
        far = np.flatnonzero(distance[begin:] > end_radius)
        end = begin + int(far[0]) if len(far) else len(self.poses)
        local = self.poses[begin:end]
        if s.prune_plan:
            self.poses, self._segments = self.poses[begin:], self._segments[begin:]
        if len(local) == 0:
            raise PlanningFailed("the global plan has no pose near the robot (resulting plan has 0 poses)")
        return local


def densify(xy: FloatArray, spacing: float) -> FloatArray:
    """The (P, 2) polyline with points inserted so that neighbours are at most ``spacing`` apart
    (nav2's adjustPlanResolution); the original points are kept."""
    if len(xy) < 2:
        return xy
    segment = np.diff(xy, axis=0)
    pieces = np.maximum(np.ceil(np.linalg.norm(segment, axis=1) / spacing), 1).astype(int)
    owner = np.repeat(np.arange(len(segment)), pieces)
    first = np.cumsum(pieces) - pieces
    fraction = (np.arange(len(owner)) - first[owner]) / pieces[owner]
    return np.vstack([xy[owner] + fraction[:, None] * segment[owner], xy[-1:]])
