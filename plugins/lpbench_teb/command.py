"""The velocity command teb takes from an optimised band: which pose it drives to, and how it is saturated.

teb drives towards band pose ``control_look_ahead_poses`` (1: the second pose), but no nearer than
``prevent_look_ahead_poses_near_goal`` poses to the band's end, and no further than the first pose at
which the intervals on the way add up to ``dt_ref`` times that count. The command is the velocity that
reaches that pose in that time. It is then saturated to the drive limits: forward speed to ``max_vel_x``,
backward to ``max_vel_x_backwards`` (none when that is 0: teb then leaves backward driving to the
optimisation's penalty) and turn rate to ``max_vel_theta``, each on its own or, with
``use_proportional_saturation``, both by the smallest ratio; and last, speed to ``max_vel_trans`` (0 means
``max_vel_x``, as in teb). The command is in ``base_link``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.geometry import Twist

from .band import Band
from .config import TebConfig


@dataclass(frozen=True)
class CommandRule:
    """How a band becomes a command (see the module docstring); speeds in m/s, rad/s, times in s."""

    look_ahead_poses: int
    near_goal_poses: int
    dt_ref: float
    max_vel_x: float
    max_vel_x_backwards: float
    max_vel_theta: float
    max_vel_trans: float
    proportional: bool

    @classmethod
    def from_config(cls, config: TebConfig) -> CommandRule:
        lim = config.limits
        return cls(
            look_ahead_poses=int(config["control_look_ahead_poses"]),
            near_goal_poses=int(config["prevent_look_ahead_poses_near_goal"]),
            dt_ref=float(config["dt_ref"]),
            max_vel_x=lim.max_vel_x,
            max_vel_x_backwards=lim.max_vel_x_backwards,
            max_vel_theta=lim.max_vel_theta,
            max_vel_trans=float(config["max_vel_trans"]) or lim.max_vel_x,
            proportional=bool(config["use_proportional_saturation"]),
        )

    def target(self, band: Band) -> tuple[int, float]:
        """The band pose the command drives to, and the time (s) the band takes to get there."""
        poses = max(1, min(self.look_ahead_poses, len(band) - 1 - self.near_goal_poses))
        dt = 0.0
        for counter in range(poses):
            dt += float(band.dts[counter])
            if dt >= self.dt_ref * poses:
                return counter + 1, dt
        return poses, dt

    def command(self, band: Band) -> Twist:
        """The saturated command that follows ``band``."""
        v, omega = band.twist_to(*self.target(band))
        return self.saturated(v, omega)

    def saturated(self, v: float, omega: float) -> Twist:
        """``v`` (m/s), ``omega`` (rad/s) within the limits."""
        backwards = self.max_vel_x_backwards if self.max_vel_x_backwards > 0.0 else math.inf
        capped_v = float(np.clip(v, -backwards, self.max_vel_x))
        capped_omega = float(np.clip(omega, -self.max_vel_theta, self.max_vel_theta))
        if self.proportional:
            ratio = min(capped_v / v if v else 1.0, capped_omega / omega if omega else 1.0)
            capped_v, capped_omega = v * ratio, omega * ratio
        return Twist(vx=float(np.clip(capped_v, -self.max_vel_trans, self.max_vel_trans)), wz=capped_omega)
