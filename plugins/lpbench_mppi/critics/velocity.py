"""Critics of the rollouts' velocities: ConstraintCritic, PreferForwardCritic, TwirlingCritic,
VelocityDeadbandCritic (nav2 MPPI)."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray

from ..motion import Constraints
from .base import CriticData, CriticParams


class ConstraintCritic:
    """Time (s) spent beyond ``vx_max`` or below ``vx_min``, weighted by the excess (m/s): a rollout whose
    velocities break the limits costs ``weight * sum(excess * model_dt)``."""

    name = "ConstraintCritic"

    def __init__(self, params: Mapping[str, Any], constraints: Constraints) -> None:
        self.params = CriticParams.from_params(params, self.name)
        self.vx_max, self.vx_min = constraints.vx_max, constraints.vx_min

    def score(self, data: CriticData) -> FloatArray | None:
        excess = np.maximum(data.vx - self.vx_max, 0.0) + np.maximum(self.vx_min - data.vx, 0.0)
        return self.params.apply((excess * data.model_dt).sum(axis=1))


class PreferForwardCritic:
    """Reverse driving: ``weight * sum(max(-vx, 0) * model_dt)`` (m), unless the path left is shorter than
    ``threshold_to_consider`` (m), where reversing onto the goal is allowed."""

    name = "PreferForwardCritic"

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = CriticParams.from_params(params, self.name)
        self.threshold = float(params[f"{self.name}.threshold_to_consider"])

    def score(self, data: CriticData) -> FloatArray | None:
        if data.path_length < self.threshold:
            return None
        return self.params.apply((np.maximum(-data.vx, 0.0) * data.model_dt).sum(axis=1))


class TwirlingCritic:
    """Spinning: ``weight * mean(|wz|)`` (rad/s), except within the goal checker's xy tolerance of the path's end."""

    name = "TwirlingCritic"

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = CriticParams.from_params(params, self.name)

    def score(self, data: CriticData) -> FloatArray | None:
        if data.path_length < data.xy_goal_tolerance:
            return None
        return self.params.apply(np.abs(data.wz).mean(axis=1))


class VelocityDeadbandCritic:
    """Speeds inside a deadband the drive cannot follow: ``weight * sum((max(|d_vx| - |vx|, 0) +
    max(|d_wz| - |wz|, 0)) * model_dt)`` over the rollout, with ``deadband_velocities`` [d_vx, d_vy, d_wz]
    (m/s, m/s, rad/s; d_vy counts for holonomic models only, which lpbench does not have)."""

    name = "VelocityDeadbandCritic"

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = CriticParams.from_params(params, self.name)
        deadband = params[f"{self.name}.deadband_velocities"]
        if len(deadband) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in deadband):
            raise UserError(f"mppi: {self.name}.deadband_velocities must be three numbers [vx, vy, wz], got {deadband}")
        self.vx, self.wz = np.float32(abs(deadband[0])), np.float32(abs(deadband[2]))

    def score(self, data: CriticData) -> FloatArray | None:
        inside = np.maximum(self.vx - np.abs(data.vx), 0.0) + np.maximum(self.wz - np.abs(data.wz), 0.0)
        return self.params.apply((inside * data.model_dt).sum(axis=1))
