"""Geometry of planar polylines: spacing, turning angles and curvature (distances to a path are in
:mod:`lpbench_core.geometry`).

Points are (N, 2) arrays of x, y in ``map`` (m); angles are radians.
"""

from __future__ import annotations

import numpy as np

from lpbench_core.geometry import FloatArray

_SEARCH_BLOCK = 64
"""Samples examined at once when looking for the next point ``min_step`` away (doubles while none is)."""


def path_length(points: FloatArray) -> float:
    """Sum of the segment lengths (m); 0 for fewer than two points."""
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def spaced_points(points: FloatArray, min_step: float) -> FloatArray:
    """The points kept when walking the polyline and keeping a point only once it lies at least
    ``min_step`` (m, Euclidean) from the last kept one. The first point is always kept.

    Jitter that stays within ``min_step`` of where the robot stands adds no point, and a densely
    sampled path becomes points about ``min_step`` apart, so angles between the displacements describe
    the path's shape rather than the sampling rate or the noise. The last stretch of the path, shorter
    than ``min_step``, ends in no kept point.
    """
    if len(points) == 0:
        return points
    kept = [0]
    while (following := _next_point_away(points, kept[-1], min_step)) is not None:
        kept.append(following)
    return points[kept]


def _next_point_away(points: FloatArray, index: int, distance: float) -> int | None:
    """Index of the first point after ``index`` at least ``distance`` from it, or ``None``."""
    start, block = index + 1, _SEARCH_BLOCK
    while start < len(points):
        stop = min(start + block, len(points))
        away = np.flatnonzero(np.linalg.norm(points[start:stop] - points[index], axis=1) >= distance)
        if away.size:
            return start + int(away[0])
        start, block = stop, block * 2
    return None


def displacements(points: FloatArray) -> FloatArray:
    """The (N-1, 2) vectors from each point to the next, zero-length ones dropped (they have no direction)."""
    steps = np.diff(points, axis=0)
    return steps[np.linalg.norm(steps, axis=1) > 0.0]


def turning_angles(vectors: FloatArray) -> FloatArray:
    """Unsigned angle (rad, in [0, pi]) between each vector and the next, (M-1,) for M vectors."""
    a, b = vectors[:-1], vectors[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    return np.abs(np.arctan2(cross, dot))


def menger_curvature(points: FloatArray) -> FloatArray:
    """Curvature (1/m) of the circle through each three consecutive points, (N-2,) for N points.

    Exactly 1/R for points on a circle of radius R, 0 on a straight line, ``inf`` where the path
    doubles back onto the point two steps before.
    """
    a, b, c = points[:-2], points[1:-1], points[2:]
    ab, bc, ac = b - a, c - b, c - a
    twice_area = np.abs(ab[:, 0] * bc[:, 1] - ab[:, 1] * bc[:, 0])
    sides = np.linalg.norm(ab, axis=1) * np.linalg.norm(bc, axis=1) * np.linalg.norm(ac, axis=1)
    return np.divide(2.0 * twice_area, sides, out=np.full(len(sides), np.inf), where=sides > 0.0)
