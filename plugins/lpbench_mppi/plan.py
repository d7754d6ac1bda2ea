"""The part of the global plan MPPI's critics see, as nav2's path handler hands it to the controller:
passed poses are pruned, and the plan is cut where it leaves ``prune_distance`` of the robot. All in
``map`` (m, rad)."""

from __future__ import annotations

import numpy as np

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Pose2D


def path_length(poses: FloatArray) -> float:
    """Length (m) of the polyline through the (K, 3) poses."""
    return float(np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1).sum()) if len(poses) > 1 else 0.0


class PathHandler:
    """The plan being followed; its last pose carries the goal's heading, as nav2's planners give it."""

    def __init__(self, poses: FloatArray, goal: Pose2D, prune_distance: float) -> None:
        if len(poses) == 0:
            raise PlanningFailed("received a plan with zero poses")
        self.poses = np.array(poses, dtype=float)
        self.poses[-1, 2] = goal.yaw
        self.prune_distance = prune_distance

    def transformed(self, robot: Pose2D, search_distance: float) -> FloatArray:
        """The (K, 3) poses from the one nearest the robot (looked for within ``search_distance`` m of path
        length ahead of the last one) to the last within ``prune_distance`` of the robot; the poses before
        the nearest are dropped for good."""
        poses = self.poses
        travelled = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1))])
        searched = max(int(np.searchsorted(travelled, search_distance, side="right")), 1)
        distance = np.hypot(poses[:, 0] - robot.x, poses[:, 1] - robot.y)
        begin = int(np.argmin(distance[:searched]))
        far = np.flatnonzero(distance[begin:] > self.prune_distance)
        end = begin + int(far[0]) if len(far) else len(poses)
        self.poses = poses[begin:]
        local = poses[begin:end]
        if len(local) == 0:
            raise PlanningFailed("the global plan has no pose within prune_distance of the robot")
        return local


def densify(poses: FloatArray, spacing: float) -> FloatArray:
    """The (P, 3) poses with poses inserted so that neighbours are at most ``spacing`` m apart, each inserted
    one with the heading of its segment (global planners hand nav2 plans at the costmap's resolution)."""
    if len(poses) < 2:
        return np.array(poses, dtype=float)
    segment = np.diff(poses[:, :2], axis=0)
    pieces = np.maximum(np.ceil(np.linalg.norm(segment, axis=1) / spacing), 1).astype(int)
    owner = np.repeat(np.arange(len(segment)), pieces)
    fraction = (np.arange(len(owner)) - (np.cumsum(pieces) - pieces)[owner]) / pieces[owner]
    xy = poses[owner, :2] + fraction[:, None] * segment[owner]
    yaw = np.where(fraction == 0, poses[owner, 2], np.arctan2(segment[owner, 1], segment[owner, 0]))
    return np.vstack([np.column_stack([xy, yaw]), poses[-1:]])
