"""The diff-drive controller's limits and the odometry's integration, without physics."""

from __future__ import annotations

import math

import pytest
from lpbench_pybullet.drive import DiffDriveController, WheelOdometry

from lpbench_core.geometry import Twist
from lpbench_core.robot import VelocityLimits

DT = 1.0 / 240.0


def test_commands_are_clamped_then_rate_limited():
    limits = VelocityLimits(
        max_vel_x=1.0, min_vel_x=-0.3, max_vel_theta=1.5, acc_lim_x=2.0, acc_lim_theta=2.5, decel_lim_x=-4.0
    )
    drive = DiffDriveController(limits, wheel_radius=0.1, wheel_separation=0.5)
    drive.update(Twist(vx=5.0, wz=-9.0), DT)
    assert drive.vx == pytest.approx(2.0 * DT) and drive.wz == pytest.approx(-2.5 * DT)
    for _ in range(240):
        drive.update(Twist(vx=5.0, wz=-9.0), DT)
    assert drive.vx == 1.0 and drive.wz == -1.5
    drive.update(Twist(vx=0.0), DT)
    assert drive.vx == pytest.approx(1.0 - 4.0 * DT)
    for _ in range(480):
        left, right = drive.update(Twist(vx=-1.0), DT)
    assert drive.vx == -0.3 and left == right == pytest.approx(-3.0)


def test_wheel_speeds_follow_the_twist():
    drive = DiffDriveController(
        VelocityLimits(acc_lim_x=1e9, acc_lim_theta=1e9), wheel_radius=0.1, wheel_separation=0.5
    )
    left, right = drive.update(Twist(vx=0.5, wz=1.0), DT)
    assert (left, right) == pytest.approx((2.5, 7.5))


def test_odometry_integrates_a_circle_and_drifts_with_wrong_radii():
    exact = WheelOdometry(0.1, 0.5)
    drifting = WheelOdometry(0.1, 0.5, left_scale=1.01, right_scale=0.99)
    for _ in range(round(2 * math.pi / DT)):
        exact.update(2.5, 7.5, DT)
        drifting.update(2.5, 7.5, DT)
    assert exact.twist.vx == pytest.approx(0.5) and exact.twist.wz == pytest.approx(1.0)
    assert math.hypot(exact.pose.x, exact.pose.y) < 1e-3
    assert math.hypot(drifting.pose.x, drifting.pose.y) > 0.05
