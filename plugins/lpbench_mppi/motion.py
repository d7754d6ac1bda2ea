"""The diff-drive motion model of nav2's MPPI: velocity and acceleration constraints, the velocities a
base follows given sampled controls, and their integration into poses.

Arrays of a batch are (B, T): B sampled control sequences of T steps of ``model_dt`` seconds. Velocities
are in ``base_link`` (m/s, rad/s), poses in ``map`` (m, rad).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Pose2D
from lpbench_core.robot import VelocityLimits

MOTION_MODELS = ("DiffDrive", "diff_drive")


@dataclass(frozen=True)
class Constraints:
    """Speed limits (m/s, rad/s) and acceleration limits (m/s², rad/s²; ``ax_min`` <= 0 brakes)."""

    vx_max: float
    vx_min: float
    wz_max: float
    ax_max: float
    ax_min: float
    az_max: float

    @classmethod
    def from_params(cls, params: Mapping[str, Any], limits: VelocityLimits) -> Constraints:
        """nav2's ``vx_max``, ``vx_min``, ``wz_max``, ``ax_max``, ``ax_min``, ``az_max`` within the robot's
        ``limits`` (the drive enforces those). nav2 flips a positive ``ax_min``; so does this."""
        if params["motion_model"] not in MOTION_MODELS:
            raise UserError(f"mppi: motion_model must be DiffDrive, got {params['motion_model']!r}")
        ax_min = -abs(float(params["ax_min"]))
        c = cls(
            vx_max=min(float(params["vx_max"]), limits.max_vel_x),
            vx_min=max(float(params["vx_min"]), limits.min_vel_x),
            wz_max=min(float(params["wz_max"]), limits.max_vel_theta),
            ax_max=min(abs(float(params["ax_max"])), limits.acc_lim_x),
            ax_min=max(ax_min, limits.decel_lim_x),
            az_max=min(abs(float(params["az_max"])), limits.acc_lim_theta),
        )
        if c.vx_max <= 0 or c.vx_min > 0 or c.wz_max <= 0:
            raise UserError("mppi: needs vx_max > 0, vx_min <= 0 and wz_max > 0")
        if c.ax_max <= 0 or c.ax_min >= 0 or c.az_max <= 0:
            raise UserError("mppi: needs ax_max > 0, ax_min < 0 and az_max > 0")
        return c


def predict(cvx: FloatArray, cwz: FloatArray, vx0: float, wz0: float, c: Constraints,
            dt: float) -> tuple[FloatArray, FloatArray]:
    """The (B, T) velocities the base follows: column 0 is the current twist (``vx0``, ``wz0``), column ``i``
    the control of step ``i - 1`` limited to what the accelerations reach in ``dt`` seconds from column
    ``i - 1`` (nav2's MotionModel::predict). A clamp chain has no cumulative form: one vector step per column."""
    batch, steps = cvx.shape
    vx = np.empty((steps, batch), dtype=cvx.dtype)
    wz = np.empty((steps, batch), dtype=cwz.dtype)
    vx[0], wz[0] = vx0, wz0
    cvx_t, cwz_t = cvx.T, cwz.T
    up, down, turn = c.ax_max * dt, c.ax_min * dt, c.az_max * dt
    for i in range(1, steps):
        last = vx[i - 1]
        forward = last > 0
        low = last + np.where(forward, down, -up)
        high = last + np.where(forward, up, -down)
        np.minimum(np.maximum(cvx_t[i - 1], low), high, out=vx[i])
        np.clip(cwz_t[i - 1], wz[i - 1] - turn, wz[i - 1] + turn, out=wz[i])
    return vx.T, wz.T


def integrate(pose: Pose2D, vx: FloatArray, wz: FloatArray, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Poses (x, y, yaw), each (B, T) or (T,), reached after each step from ``pose`` (map): step ``i`` turns by
    ``wz[i] * dt`` and moves ``vx[i] * dt`` along the heading before that turn."""
    yaw = pose.yaw + np.cumsum(wz * dt, axis=-1)
    previous = np.concatenate([np.full(yaw.shape[:-1] + (1,), pose.yaw, dtype=yaw.dtype), yaw[..., :-1]], axis=-1)
    step = vx * dt
    x = pose.x + np.cumsum(step * np.cos(previous), axis=-1)
    y = pose.y + np.cumsum(step * np.sin(previous), axis=-1)
    return x, y, yaw


def clamp_by_accel(last: float, value: float, low: float, high: float) -> float:
    """``value`` within the change (``low`` <= 0 <= ``high``) from ``last``, mirrored when reversing
    (nav2's clampVelocityByAccel)."""
    if last >= 0:
        return min(max(value, last + low), last + high)
    return min(max(value, last - high), last - low)


def constrain_sequence(vx: FloatArray, wz: FloatArray, vx0: float, wz0: float, c: Constraints,
                       first_dt: float, dt: float) -> None:
    """Make the (T,) control sequence feasible in place (nav2's applyControlSequenceConstraints): each step
    within the speed limits and reachable from the previous one (from the current twist ``vx0``, ``wz0`` in
    ``first_dt`` s for step 0, then in ``dt`` s). A sequential chain over T scalars."""
    last_vx, last_wz, span = vx0, wz0, first_dt
    for i in range(len(vx)):
        if i == 1:
            span = dt
        value = min(max(float(vx[i]), c.vx_min), c.vx_max)
        last_vx = vx[i] = clamp_by_accel(last_vx, value, c.ax_min * span, c.ax_max * span)
        value = min(max(float(wz[i]), -c.wz_max), c.wz_max)
        last_wz = wz[i] = clamp_by_accel(last_wz, value, -c.az_max * span, c.az_max * span)
