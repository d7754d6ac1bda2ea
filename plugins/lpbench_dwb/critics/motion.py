"""Critics of the commanded twist itself: Oscillation, PreferForward, Twirling."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from lpbench_core.geometry import FloatArray, Footprint, Pose2D, Twist, wrap_angle

from ..trajectories import Rollouts
from .base import Critic, Frame, Verdict


@dataclass
class _Trend:
    """The sign history of one velocity component: after a flip, only the new sign is allowed."""

    sign: int = 0
    positive_only: bool = False
    negative_only: bool = False

    def update(self, velocity: float) -> bool:
        """Record a command; True when it flipped the sign."""
        flipped = False
        if velocity < 0.0:
            if self.sign > 0:
                self.negative_only = flipped = True
            self.sign = -1
        elif velocity > 0.0:
            if self.sign < 0:
                self.positive_only = flipped = True
            self.sign = 1
        return flipped

    def oscillating(self, velocity: FloatArray) -> np.ndarray:
        return (self.positive_only & (velocity < 0.0)) | (self.negative_only & (velocity > 0.0))

    @property
    def flipped(self) -> bool:
        return self.positive_only or self.negative_only


class OscillationCritic(Critic):
    """After a command flips the sign of vx (or, while |vx| <= ``x_only_threshold``, of vy or wz), rollouts
    flipping it back are illegal until the robot has moved ``oscillation_reset_dist`` (m), turned
    ``oscillation_reset_angle`` (rad) or waited ``oscillation_reset_time`` (s) since; a negative value
    disables that way out. Legal rollouts score 0."""

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.reset_dist = float(params[f"{name}.oscillation_reset_dist"])
        self.reset_angle = float(params[f"{name}.oscillation_reset_angle"])
        self.reset_time = float(params[f"{name}.oscillation_reset_time"])
        self.x_only_threshold = float(params[f"{name}.x_only_threshold"])
        self._trends = (_Trend(), _Trend(), _Trend())
        self._flip_pose: Pose2D | None = None
        self._flip_time = 0.0

    def reset(self) -> None:
        self._trends = (_Trend(), _Trend(), _Trend())

    def score(self, rollouts: Rollouts) -> Verdict:
        cmd = rollouts.commands
        bad = np.zeros(len(rollouts), dtype=bool)
        for axis, trend in enumerate(self._trends):
            bad |= trend.oscillating(cmd[:, axis])
        return Verdict(np.zeros(len(rollouts)), {"Trajectory is oscillating.": bad})

    def debrief(self, frame: Frame, command: Twist) -> None:
        x_trend, y_trend, theta_trend = self._trends
        flipped = x_trend.update(command.vx)
        if self.x_only_threshold < 0.0 or abs(command.vx) <= self.x_only_threshold:
            flipped |= y_trend.update(command.vy)
            flipped |= theta_trend.update(command.wz)
        if flipped:
            self._flip_pose, self._flip_time = frame.pose, frame.t
        if any(t.flipped for t in self._trends) and self._may_reset(frame):
            self.reset()

    def _may_reset(self, frame: Frame) -> bool:
        since = self._flip_pose
        if since is None:
            return True
        return (
            (self.reset_dist >= 0.0 and frame.pose.distance_to(since) > self.reset_dist)
            or (self.reset_angle >= 0.0 and abs(float(wrap_angle(frame.pose.yaw - since.yaw))) > self.reset_angle)
            or (self.reset_time >= 0.0 and frame.t - self._flip_time > self.reset_time)
        )


class PreferForwardCritic(Critic):
    """``penalty`` for driving backwards, or for nearly standing (vx < ``strafe_x`` m/s while
    |wz| < ``strafe_theta`` rad/s); otherwise ``theta_scale * |wz|``, since turning costs progress."""

    def __init__(self, name: str, params: Mapping[str, Any], footprint: Footprint) -> None:
        super().__init__(name, params, footprint)
        self.penalty = float(params[f"{name}.penalty"])
        self.strafe_x = float(params[f"{name}.strafe_x"])
        self.strafe_theta = float(params[f"{name}.strafe_theta"])
        self.theta_scale = float(params[f"{name}.theta_scale"])

    def score(self, rollouts: Rollouts) -> Verdict:
        vx, wz = rollouts.commands[:, 0], np.abs(rollouts.commands[:, 2])
        penalised = (vx < 0.0) | ((vx < self.strafe_x) & (wz < self.strafe_theta))
        return Verdict(np.where(penalised, self.penalty, wz * self.theta_scale))


class TwirlingCritic(Critic):
    """|wz| (rad/s): discourages spinning, meant for holonomic bases."""

    def score(self, rollouts: Rollouts) -> Verdict:
        return Verdict(np.abs(rollouts.commands[:, 2]))
