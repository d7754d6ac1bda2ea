"""Critics of the approach to the path's end: GoalCritic and GoalAngleCritic (nav2 MPPI). Both act only
once the path left is at most ``threshold_to_consider`` (m) long, i.e. the path's end is the goal."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from lpbench_core.geometry import FloatArray

from .base import CriticData, CriticParams, angle_difference


class GoalCritic:
    """Mean distance (m) of a rollout's poses to the path's last pose, times ``cost_weight``."""

    name = "GoalCritic"

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = CriticParams.from_params(params, self.name)
        self.threshold = float(params[f"{self.name}.threshold_to_consider"])

    def score(self, data: CriticData) -> FloatArray | None:
        if data.path_length > self.threshold:
            return None
        gx, gy = data.path[-1, 0], data.path[-1, 1]
        return self.params.apply(np.hypot(data.x - gx, data.y - gy).mean(axis=1))


class GoalAngleCritic:
    """Mean heading error (rad) of a rollout's poses to the path's last heading (the goal's), times
    ``cost_weight``; with ``symmetric_yaw_tolerance`` the goal heading reversed counts as well."""

    name = "GoalAngleCritic"

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = CriticParams.from_params(params, self.name)
        self.threshold = float(params[f"{self.name}.threshold_to_consider"])
        self.symmetric = bool(params[f"{self.name}.symmetric_yaw_tolerance"])

    def score(self, data: CriticData) -> FloatArray | None:
        if data.path_length > self.threshold:
            return None
        goal_yaw = float(data.path[-1, 2])
        error = np.abs(angle_difference(data.yaw, goal_yaw))
        if self.symmetric:
            error = np.minimum(error, np.abs(angle_difference(data.yaw, goal_yaw + np.pi)))
        return self.params.apply(error.mean(axis=1))
