"""RotateToGoal: near the goal, first slow down, then only turn in place towards the goal's heading."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from lpbench_core.geometry import Footprint, wrap_angle

from ..trajectories import Rollouts
from .base import Critic, Frame, Verdict


class RotateToGoalCritic(Critic):
    """Once the robot is within ``xy_goal_tolerance`` (m) of the goal with at most
    ``path_length_tolerance`` (m) of plan left, rollouts must slow down (score ``slowing_factor *
    speed² + heading error``) until the speed drops to ``trans_stopped_velocity`` (m/s); from then on
    only rotations in place are legal, scored by the heading error (rad) at the rollout's end, or
    ``lookahead_time`` seconds into it when that is >= 0. Both phases last until the next plan."""

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.xy_goal_tolerance = float(params["xy_goal_tolerance"])
        self.path_length_tolerance = float(params["path_length_tolerance"])
        self.trans_stopped_velocity = float(params["trans_stopped_velocity"])
        self.slowing_factor = float(params[f"{name}.slowing_factor"])
        self.lookahead_time = float(params[f"{name}.lookahead_time"])
        self.in_window = False
        self.rotating = False
        self._speed_sq = 0.0
        self._goal_yaw = 0.0

    def reset(self) -> None:
        self.in_window = False
        self.rotating = False

    def prepare(self, frame: Frame) -> None:
        plan = frame.plan[:, :2]
        closest = int(np.argmin(np.hypot(plan[:, 0] - frame.pose.x, plan[:, 1] - frame.pose.y)))
        remaining = float(np.linalg.norm(np.diff(plan[closest:], axis=0), axis=1).sum())
        near = frame.pose.distance_to(frame.goal) <= self.xy_goal_tolerance and remaining <= self.path_length_tolerance
        self.in_window = self.in_window or near
        self._speed_sq = frame.velocity.vx**2 + frame.velocity.vy**2
        self.rotating = self.rotating or (self.in_window and self._speed_sq <= self.trans_stopped_velocity**2)
        self._goal_yaw = frame.goal.yaw

    def score(self, rollouts: Rollouts) -> Verdict:
        if not self.in_window:
            return Verdict(np.zeros(len(rollouts)))
        end = rollouts.pose_at(self.lookahead_time) if self.lookahead_time >= 0 else rollouts.last
        heading_error = np.abs(wrap_angle(self._goal_yaw - end[:, 2]))
        speed_sq = rollouts.commands[:, 0] ** 2 + rollouts.commands[:, 1] ** 2
        if self.rotating:
            translating = (rollouts.commands[:, 0] != 0) | (rollouts.commands[:, 1] != 0)
            return Verdict(heading_error, {"Nonrotation command near goal.": translating})
        not_slowing = speed_sq >= self._speed_sq
        return Verdict(speed_sq * self.slowing_factor + heading_error, {"Not slowing down near goal.": not_slowing})
