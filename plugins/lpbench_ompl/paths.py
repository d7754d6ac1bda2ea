"""Turning OMPL solutions into lpbench paths: (N, 3) x (m), y (m), yaw (rad) in ``map``."""

from __future__ import annotations

import math

import numpy as np
from ompl import geometric as og

from lpbench_core.geometry import FloatArray, wrap_angle


def poses_of(path: og.PathGeometric) -> FloatArray:
    """The path's states as an (N, 3) array of x, y, yaw."""
    return np.array([(s.getX(), s.getY(), s.getYaw()) for s in path.getStates()], dtype=float)


def resample(poses: FloatArray, spacing: float) -> FloatArray:
    """Poses every ``spacing`` metres of travelled distance in the plane, ends kept.

    Between the given poses, position and (unwrapped) yaw are interpolated linearly in travelled
    distance, which is how OMPL interpolates SE(2) motions, so the planned headings are kept. Given
    poses dense along a curve (Reeds-Shepp, Dubins), the result follows the curve to within their spacing.
    """
    poses = np.asarray(poses, dtype=float)
    xy = poses[:, :2]
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    if s[-1] == 0.0:
        return poses[[0, -1]]
    samples = np.linspace(0.0, s[-1], max(math.ceil(s[-1] / spacing), 1) + 1)
    yaw = np.unwrap(poses[:, 2])
    out = np.column_stack([np.interp(samples, s, xy[:, 0]), np.interp(samples, s, xy[:, 1]), np.interp(samples, s, yaw)])
    out[:, 2] = wrap_angle(out[:, 2])
    out[[0, -1]] = poses[[0, -1]]
    return out

