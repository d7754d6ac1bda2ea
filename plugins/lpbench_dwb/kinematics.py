"""Velocity limits and the dynamic window of velocity samples (nav2's KinematicParameters and XYThetaIterator).

Velocities are in ``base_link``: ``vx`` forward and ``vy`` left (m/s), ``wz`` yaw rate (rad/s).
Accelerations are m/s² and rad/s²; deceleration limits are negative, as in nav2 parameter files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Twist

from .memo import LastValue

EPSILON = 1e-5  # slack (m/s, rad/s) on the window's upper end, as nav2's iterator allows
SPEED_SLACK = float(np.finfo(np.float32).eps)  # slack (m²/s², rad/s) of nav2's isValidSpeed comparisons


@dataclass(frozen=True)
class KinematicParameters:
    """The drive limits DWB samples within (nav2 names). ``max_speed_xy`` bounds the planar speed."""

    min_vel_x: float
    max_vel_x: float
    min_vel_y: float
    max_vel_y: float
    max_vel_theta: float
    min_speed_xy: float
    max_speed_xy: float
    min_speed_theta: float
    acc_lim_x: float
    acc_lim_y: float
    acc_lim_theta: float
    decel_lim_x: float
    decel_lim_y: float
    decel_lim_theta: float

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> KinematicParameters:
        kin = cls(**{name: float(params[name]) for name in cls.__dataclass_fields__})
        for axis in ("x", "y", "theta"):
            if getattr(kin, f"acc_lim_{axis}") < 0 or getattr(kin, f"decel_lim_{axis}") > 0:
                raise UserError(f"dwb: acc_lim_{axis} must be >= 0 and decel_lim_{axis} <= 0 (nav2 sign convention)")
        if kin.min_vel_x > kin.max_vel_x or kin.min_vel_y > kin.max_vel_y or kin.max_vel_theta < 0:
            raise UserError(
                "dwb: velocity limits need min_vel_x <= max_vel_x, min_vel_y <= max_vel_y, max_vel_theta >= 0"
            )
        return kin

    def valid_speeds(self, twists: FloatArray) -> np.ndarray:
        """Which (S, 3) twists [vx, vy, wz] are admissible (nav2's isValidSpeed, with its single-precision
        slack): not faster than ``max_speed_xy``, not both slower than ``min_speed_xy`` and
        ``min_speed_theta``, not standing still."""
        vmag_sq = twists[:, 0] ** 2 + twists[:, 1] ** 2
        theta = np.abs(twists[:, 2])
        too_fast = (self.max_speed_xy >= 0) & (vmag_sq > self.max_speed_xy**2 + SPEED_SLACK)
        too_slow = (
            (self.min_speed_xy >= 0)
            & (vmag_sq + SPEED_SLACK < self.min_speed_xy**2)
            & (self.min_speed_theta >= 0)
            & (theta + SPEED_SLACK < self.min_speed_theta)
        )
        still = (vmag_sq == 0.0) & (twists[:, 2] == 0.0)
        return ~(too_fast | too_slow | still)


def project_velocity(
    v0: FloatArray | float, accel: float, decel: float, dt: FloatArray | float, target: FloatArray | float
):
    """Velocity after ``dt`` seconds of accelerating from ``v0`` towards ``target`` at the limits, never past
    it (nav2's projectVelocity): ``accel`` below the target, ``decel`` (<= 0) above it. Broadcasts; an array
    of the broadcast shape (0-d for scalars)."""
    gap = np.subtract(target, v0)
    rate = np.where(gap > 0.0, accel, -decel)
    left = np.asarray(rate * dt)  # then worked on in place: one array of the broadcast shape
    np.subtract(np.abs(gap), left, out=left)
    np.maximum(left, 0.0, out=left)
    np.multiply(np.sign(gap), left, out=left)
    return np.subtract(target, left, out=left)


def axis_samples(
    current: float, lowest: float, highest: float, accel: float, decel: float, dt: float, count: int
) -> FloatArray:
    """Evenly spaced velocities reachable on one axis within ``dt`` seconds, ascending (nav2's
    OneDVelocityIterator): ``count`` values spanning the window, plus exactly 0 where the window crosses it.
    Each value is the previous one plus the increment, as the iterator steps, to the last bit."""
    (v_min, v_max), = windows([current], [lowest], [highest], [accel], [decel], dt).tolist()
    return spaced(v_min, v_max, count)


def windows(
    current: Sequence[float], lowest: Sequence[float], highest: Sequence[float], accel: Sequence[float],
    decel: Sequence[float], dt: float,
) -> FloatArray:
    """(A, 2) [v_min, v_max] per axis: the velocities within [lowest, highest] reachable from ``current``
    (clamped into them) within ``dt`` seconds under the axis's limits."""
    start = [min(max(c, low), high) for c, low, high in zip(current, lowest, highest)]
    limits = np.array([start, accel, decel], dtype=float)[:, :, None]  # (3, A, 1)
    return project_velocity(limits[0], limits[1], limits[2], dt, np.column_stack([lowest, highest]).astype(float))


def spaced(v_min: float, v_max: float, count: int) -> FloatArray:
    """The samples of the window [v_min, v_max] (see :func:`axis_samples`)."""
    if abs(v_max - v_min) < EPSILON:
        return np.array([v_min])
    increment = (v_max - v_min) / (max(2, count) - 1)
    steps = np.full(math.floor((v_max + EPSILON - v_min) / increment) + 2, increment)
    steps[0] = v_min
    values = np.add.accumulate(steps)
    values = values[values <= v_max + EPSILON]
    crossing = np.flatnonzero((values[:-1] < 0.0) & (values[1:] > 0.0))
    return np.insert(values, crossing[:1] + 1, 0.0)


@dataclass(frozen=True)
class VelocitySampler:
    """The dynamic window: every admissible (vx, vy, wz) combination reachable from the current twist
    within ``dt`` under the acceleration limits, in nav2's iteration order (vx outer, wz inner). The last
    window's combinations are kept: a window spanning the whole velocity range repeats every cycle."""

    kinematics: KinematicParameters
    vx_samples: int
    vy_samples: int
    vtheta_samples: int
    _grids: LastValue[FloatArray] = field(default_factory=LastValue, init=False, repr=False, compare=False)

    @classmethod
    def from_params(cls, params: Mapping[str, Any], kinematics: KinematicParameters) -> VelocitySampler:
        counts = {name: int(params[name]) for name in ("vx_samples", "vy_samples", "vtheta_samples")}
        if min(counts.values()) < 1:
            raise UserError("dwb: vx_samples, vy_samples and vtheta_samples must be at least 1")
        return cls(kinematics, **counts)

    def samples(self, current: Twist, dt: float) -> FloatArray:
        """(S, 3) twists [vx, vy, wz] (base_link) reachable from ``current`` within ``dt`` seconds."""
        k = self.kinematics
        window = windows(
            [current.vx, current.vy, current.wz],
            [k.min_vel_x, k.min_vel_y, -k.max_vel_theta],
            [k.max_vel_x, k.max_vel_y, k.max_vel_theta],
            [k.acc_lim_x, k.acc_lim_y, k.acc_lim_theta],
            [k.decel_lim_x, k.decel_lim_y, k.decel_lim_theta],
            dt,
        )
        return self._grids.get(window.tobytes(), lambda: self._grid(window.tolist()))

    def _grid(self, window: list[list[float]]) -> FloatArray:
        """The admissible (S, 3) combinations of the axes' samples in their [v_min, v_max] ``window``
        (vx, vy, wz), read-only (the memo shares them)."""
        counts = (self.vx_samples, self.vy_samples, self.vtheta_samples)
        axes = [spaced(v_min, v_max, count) for (v_min, v_max), count in zip(window, counts)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        grid = grid[self.kinematics.valid_speeds(grid)]
        grid.flags.writeable = False
        return grid
