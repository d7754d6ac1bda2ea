"""Differential-drive kinematics: the base controller that limits commands, and wheel odometry.

Wheel speeds are in rad/s (positive drives the base forward), twists in ``base_link`` (m/s, rad/s).
"""

from __future__ import annotations

import math

from lpbench_core.geometry import Pose2D, Twist, wrap_angle
from lpbench_core.robot import VelocityLimits


def _clamp(value: float, low: float, high: float) -> float:
    return min(max(value, low), high)


class DiffDriveController:
    """Turns a commanded twist into wheel speeds, once per physics step.

    As ros_control's diff_drive_controller does, the command is first clamped to the velocity limits and
    then rate-limited: the forward speed changes by at most ``acc_lim_x`` (m/s²) while its magnitude grows
    and ``|decel_lim_x|`` while it shrinks, the yaw rate by at most ``acc_lim_theta`` (rad/s²).
    """

    def __init__(self, limits: VelocityLimits, wheel_radius: float, wheel_separation: float) -> None:
        self.limits = limits
        self.wheel_radius = wheel_radius
        self.wheel_separation = wheel_separation
        self.vx = 0.0
        self.wz = 0.0

    def update(self, cmd: Twist, dt: float) -> tuple[float, float]:
        """Advance the limited twist by ``dt`` (s) towards ``cmd``; returns (left, right) wheel speeds (rad/s)."""
        lim = self.limits
        vx = _clamp(cmd.vx, lim.min_vel_x, lim.max_vel_x)
        wz = _clamp(cmd.wz, -lim.max_vel_theta, lim.max_vel_theta)
        dv = vx - self.vx
        speeding_up = dv * self.vx > 0.0 or self.vx == 0.0
        max_dv = (lim.acc_lim_x if speeding_up else abs(lim.decel_lim_x)) * dt
        self.vx += _clamp(dv, -max_dv, max_dv)
        max_dw = lim.acc_lim_theta * dt
        self.wz += _clamp(wz - self.wz, -max_dw, max_dw)
        half = 0.5 * self.wheel_separation * self.wz
        return (self.vx - half) / self.wheel_radius, (self.vx + half) / self.wheel_radius


class WheelOdometry:
    """Dead reckoning from the wheel speeds, in the ``odom`` frame (which starts at the robot's start pose).

    ``left_scale``/``right_scale`` are the ratios between each wheel's assumed and true radius: anything but
    1 makes the integrated pose drift.
    """

    def __init__(
        self, wheel_radius: float, wheel_separation: float, left_scale: float = 1.0, right_scale: float = 1.0
    ) -> None:
        self.left_radius = float(wheel_radius * left_scale)
        self.right_radius = float(wheel_radius * right_scale)
        self.wheel_separation = wheel_separation
        self._x = self._y = self._yaw = 0.0
        self._vx = self._wz = 0.0

    @property
    def pose(self) -> Pose2D:
        """The integrated pose in ``odom`` (m, rad)."""
        return Pose2D(self._x, self._y, self._yaw)

    @property
    def twist(self) -> Twist:
        """The last update's twist in ``base_link`` (m/s, rad/s)."""
        return Twist(vx=self._vx, wz=self._wz)

    def update(self, left: float, right: float, dt: float) -> None:
        """Integrate wheel speeds (rad/s) over ``dt`` (s), midpoint rule on the heading."""
        vl, vr = left * self.left_radius, right * self.right_radius
        self._vx = vx = 0.5 * (vl + vr)
        self._wz = wz = (vr - vl) / self.wheel_separation
        heading = self._yaw + 0.5 * wz * dt
        self._x += vx * dt * math.cos(heading)
        self._y += vx * dt * math.sin(heading)
        self._yaw = float(wrap_angle(self._yaw + wz * dt))
