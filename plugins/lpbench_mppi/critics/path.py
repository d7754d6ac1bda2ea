"""Critics of following the path: PathAlignCritic, PathFollowCritic, PathAngleCritic (nav2 MPPI).

"Furthest reached" is the furthest path index a rollout ends nearest to
(:attr:`CriticData.furthest_reached_path_point`); "valid" path points are those not in lethal,
inscribed or unknown space (:attr:`CriticData.path_pts_valid`).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray

from .base import CriticData, CriticParams, angle_difference

FORWARD_PREFERENCE, NO_DIRECTIONAL_PREFERENCE, CONSIDER_FEASIBLE_PATH_ORIENTATIONS = 0, 1, 2


def closest_by_arclength(distances: FloatArray, travelled: FloatArray) -> np.ndarray:
    """Index of the path point (cumulative ``distances``, m, increasing) whose distance along the path is
    nearest each ``travelled`` distance (m), the lower one on a tie (nav2's findClosestPathPt)."""
    above = np.searchsorted(distances, travelled, side="right")
    upper = np.minimum(above, len(distances) - 1)
    lower = np.maximum(above - 1, 0)
    nearer_lower = (travelled - distances[lower]) < (distances[upper] - travelled)
    return np.where((above < len(distances)) & ~nearer_lower, upper, lower)


class PathAlignCritic:
    """Mean distance (m; with ``use_path_orientations`` also the heading error, rad) of every
    ``trajectory_point_step``-th rollout pose to the path point as far along the path as the rollout has
    travelled, over valid path points, times ``cost_weight``. Off while the path left is shorter than
    ``threshold_to_consider``, while fewer than ``offset_from_furthest`` path points are reached, and where
    more than ``max_path_occupancy_ratio`` of the reached path points (and more than 2) are invalid."""

    name = "PathAlignCritic"

    def __init__(self, params: Mapping[str, Any]) -> None:
        p = self.name
        self.params = CriticParams.from_params(params, p)
        self.threshold = float(params[f"{p}.threshold_to_consider"])
        self.offset = int(params[f"{p}.offset_from_furthest"])
        self.step = int(params[f"{p}.trajectory_point_step"])
        self.max_occupancy = float(params[f"{p}.max_path_occupancy_ratio"])
        self.use_orientations = bool(params[f"{p}.use_path_orientations"])
        if self.step < 1:
            raise UserError(f"mppi: {p}.trajectory_point_step must be >= 1, got {self.step}")

    def score(self, data: CriticData) -> FloatArray | None:
        if data.path_length < self.threshold:
            return None
        count = data.furthest_reached_path_point
        if count < self.offset or count < 1:
            return None
        valid = data.path_pts_valid[:count]
        invalid = count - int(valid.sum())
        if invalid / count > self.max_occupancy and invalid > 2:
            return None
        x, y, yaw = data.x[:, :: self.step], data.y[:, :: self.step], data.yaw[:, :: self.step]
        travelled = np.cumsum(np.hypot(np.diff(x, axis=1), np.diff(y, axis=1)), axis=1)
        index = closest_by_arclength(data.path_distances[:count], travelled)
        path = data.path[:count]
        squared = (path[index, 0] - x[:, 1:]) ** 2 + (path[index, 1] - y[:, 1:]) ** 2
        if self.use_orientations:
            squared = squared + angle_difference(path[index, 2], yaw[:, 1:]) ** 2
        counted = valid[index]
        samples = counted.sum(axis=1)
        summed = np.where(counted, np.sqrt(squared), 0.0).sum(axis=1)
        cost = np.where(samples > 0, summed / np.maximum(samples, 1), 0.0).astype(np.float32)
        return self.params.apply(cost)


class PathFollowCritic:
    """Distance (m) of a rollout's end to the first valid path point ``offset_from_furthest`` points past the
    furthest reached one, times ``cost_weight``; off once the path left is shorter than ``threshold_to_consider``."""

    name = "PathFollowCritic"

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = CriticParams.from_params(params, self.name)
        self.threshold = float(params[f"{self.name}.threshold_to_consider"])
        self.offset = int(params[f"{self.name}.offset_from_furthest"])

    def score(self, data: CriticData) -> FloatArray | None:
        if len(data.path) < 2 or data.path_length < self.threshold:
            return None
        last = len(data.path) - 1
        index = min(data.furthest_reached_path_point + self.offset, last)
        ahead = np.flatnonzero(data.path_pts_valid[index: last - 1])
        if index < last - 1:
            index = index + int(ahead[0]) if len(ahead) else last - 1
        px, py = data.path[index, 0], data.path[index, 1]
        return self.params.apply(np.hypot(data.x[:, -1] - px, data.y[:, -1] - py))


class PathAngleCritic:
    """Heading error (rad) at a rollout's end towards the path point ``offset_from_furthest`` past the furthest
    reached one, times ``cost_weight``, while the robot's heading is more than ``max_angle_to_furthest`` (rad)
    off that point. ``mode`` 0 wants to face it, 1 to face it or drive away from it (reversing), 2 as the
    path's own heading there says."""

    name = "PathAngleCritic"

    def __init__(self, params: Mapping[str, Any], vx_min: float) -> None:
        p = self.name
        self.params = CriticParams.from_params(params, p)
        self.threshold = float(params[f"{p}.threshold_to_consider"])
        self.offset = int(params[f"{p}.offset_from_furthest"])
        self.max_angle = float(params[f"{p}.max_angle_to_furthest"])
        self.mode = int(params[f"{p}.mode"])
        if self.mode not in (FORWARD_PREFERENCE, NO_DIRECTIONAL_PREFERENCE, CONSIDER_FEASIBLE_PATH_ORIENTATIONS):
            raise UserError(f"mppi: {p}.mode must be 0, 1 or 2, got {self.mode}")
        if abs(vx_min) < 1e-6 and self.mode == NO_DIRECTIONAL_PREFERENCE:
            self.mode = FORWARD_PREFERENCE  # nav2: no reversing, so no reversed preference either

    def score(self, data: CriticData) -> FloatArray | None:
        if data.path_length < self.threshold:
            return None
        index = min(data.furthest_reached_path_point + self.offset, len(data.path) - 1)
        gx, gy, gyaw = (float(v) for v in data.path[index])
        if self._robot_angle(data, gx, gy, gyaw) < self.max_angle:
            return None
        end_yaw = data.yaw[:, -1]
        towards = np.arctan2(gy - data.y[:, -1], gx - data.x[:, -1])
        if self.mode == NO_DIRECTIONAL_PREFERENCE:
            towards = _facing_either_way(end_yaw, towards)
        elif self.mode == CONSIDER_FEASIBLE_PATH_ORIENTATIONS:
            towards = _facing_either_way(np.float32(gyaw), towards)
        return self.params.apply(np.abs(angle_difference(end_yaw, towards)).astype(np.float32))

    def _robot_angle(self, data: CriticData, gx: float, gy: float, gyaw: float) -> float:
        """The robot's heading error (rad) to the point, as the mode reads it (nav2's posePointAngle)."""
        pose = data.pose
        towards = float(np.arctan2(gy - pose.y, gx - pose.x))
        if self.mode == CONSIDER_FEASIBLE_PATH_ORIENTATIONS and abs(float(angle_difference(towards, gyaw))) > np.pi / 2:
            towards += np.pi
        error = abs(float(angle_difference(towards, pose.yaw)))
        if self.mode == NO_DIRECTIONAL_PREFERENCE:
            error = min(error, abs(float(angle_difference(towards, pose.yaw + np.pi))))
        return error


def _facing_either_way(reference: FloatArray, towards: FloatArray) -> FloatArray:
    """``towards`` (rad), reversed where it is more than pi/2 from ``reference``
    (nav2's normalize_yaws_between_points)."""
    return np.where(np.abs(angle_difference(reference, towards)) < np.pi / 2, towards, towards + np.pi)
