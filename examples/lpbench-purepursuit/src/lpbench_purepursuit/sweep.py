"""The robot's footprint against scan returns: clearance now, and how far a motion stays free.

Everything is in ``base_link`` (m, rad): the footprint as the robot description gives it, the scan
returns as :meth:`~lpbench_core.observation.Observation.scan_points` gives them, and motions as poses of
``base_link`` after the motion, expressed in ``base_link`` now.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray, Footprint

SWEEP_STEP = 0.05
"""Largest distance (m) any footprint vertex moves between two checked poses of a sweep."""


def arc_poses(curvature: float, length: float, step: float = SWEEP_STEP) -> FloatArray:
    """Poses (K, 3: x, y, yaw) every ``step`` metres along an arc of ``curvature`` (1/m) from the origin,
    up to arc length ``length``; the origin itself is not included."""
    count = math.ceil(length / step) if length > 0 else 0
    s = length * np.arange(1, count + 1) / max(count, 1)
    yaw = curvature * s
    if abs(curvature) < 1e-9:
        return np.column_stack([s, np.zeros_like(s), yaw])
    return np.column_stack([np.sin(yaw) / curvature, (1.0 - np.cos(yaw)) / curvature, yaw])


def rotation_poses(angle: float, radius: float, step: float = SWEEP_STEP) -> FloatArray:
    """Poses (K, 3) of an in-place rotation by ``angle`` (rad, signed), so that a point at ``radius`` (m)
    moves at most ``step`` between two of them; the origin itself is not included."""
    count = math.ceil(abs(angle) * radius / step)
    yaw = angle * np.arange(1, count + 1) / max(count, 1)
    return np.column_stack([np.zeros(count), np.zeros(count), yaw])


class FootprintSweep:
    """Collision and clearance queries of a convex footprint against points (``base_link``)."""

    def __init__(self, footprint: Footprint, padding: float) -> None:
        self.vertices = footprint.vertices
        edges = np.roll(self.vertices, -1, axis=0) - self.vertices
        lengths = np.linalg.norm(edges, axis=1)
        self._edges = edges
        self._normals = np.column_stack([edges[:, 1], -edges[:, 0]]) / lengths[:, None]
        self._offsets = np.einsum("ij,ij->i", self.vertices, self._normals)
        self.padding = padding
        self.reach = footprint.circumscribed_radius + padding

    def clearance(self, points: FloatArray) -> float:
        """Distance (m) from the footprint to the nearest point (0 for a point inside; inf without points)."""
        if len(points) == 0:
            return math.inf
        rel = points[:, None, :] - self.vertices[None, :, :]
        t = np.clip(np.einsum("nej,ej->ne", rel, self._edges) / np.einsum("ej,ej->e", self._edges, self._edges), 0, 1)
        nearest = self.vertices[None] + t[..., None] * self._edges[None]
        distance = np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)
        inside = (points @ self._normals.T - self._offsets).max(axis=1) <= 0.0
        return float(np.where(inside, 0.0, distance).min())

    def first_hit(self, poses: FloatArray, points: FloatArray) -> int | None:
        """Index of the first of ``poses`` (K, 3) at which a point lies inside the padded footprint, or None."""
        if len(poses) == 0 or len(points) == 0:
            return None
        extent = np.hypot(poses[:, 0], poses[:, 1]).max() + self.reach
        points = points[np.hypot(points[:, 0], points[:, 1]) <= extent]
        if len(points) == 0:
            return None
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        dx = points[None, :, 0] - poses[:, 0, None]
        dy = points[None, :, 1] - poses[:, 1, None]
        local = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)
        outside_by = (local @ self._normals.T - self._offsets).max(axis=2)
        hits = np.flatnonzero((outside_by <= self.padding).any(axis=1))
        return int(hits[0]) if len(hits) else None
