"""Distance on the floor plane from the robot's footprint to the obstacles, vectorised over obstacles.

Obstacles are convex counter-clockwise polygons (N, M, 2) or circles, in ``map`` (m); the work happens in
``base_link``, where the footprint's edges and projections are computed once.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray, Pose2D


def _point_segment_distances(points: FloatArray, starts: FloatArray, ends: FloatArray) -> FloatArray:
    """Distances between points and segments that broadcast against each other (last axis: x, y)."""
    edge = ends - starts
    length2 = np.maximum(np.sum(edge * edge, axis=-1), 1e-300)
    t = np.clip(np.sum((points - starts) * edge, axis=-1) / length2, 0.0, 1.0)
    return np.linalg.norm(points - (starts + t[..., None] * edge), axis=-1)


def _normals(vertices: FloatArray, following: FloatArray) -> FloatArray:
    edge = following - vertices
    return np.stack([edge[..., 1], -edge[..., 0]], axis=-1)


class FootprintClearance:
    """Distances (m) from a convex footprint (K, 2, counter-clockwise, ``base_link``) to obstacles; 0 where
    they overlap. Overlap is decided by the separating-axis test, distance by vertex-to-edge distances."""

    def __init__(self, vertices: FloatArray) -> None:
        self.vertices = np.asarray(vertices, dtype=float)
        self.following = np.roll(self.vertices, -1, axis=0)
        self.normals = _normals(self.vertices, self.following)
        projection = self.vertices @ self.normals.T
        self.low, self.high = projection.min(axis=0), projection.max(axis=0)

    @staticmethod
    def _local(pose: Pose2D, points: FloatArray) -> FloatArray:
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return (points - np.array([pose.x, pose.y])) @ np.array([[c, -s], [s, c]])

    def to_polygons(self, pose: Pose2D, polygons: FloatArray) -> FloatArray:
        """Distance from the footprint at ``pose`` (map) to each polygon (N, M, 2; map)."""
        if len(polygons) == 0:
            return np.empty(0)
        poly = self._local(pose, polygons)
        following = np.roll(poly, -1, axis=1)
        on_footprint_axes = poly @ self.normals.T
        apart = ((on_footprint_axes.min(axis=1) > self.high) | (on_footprint_axes.max(axis=1) < self.low)).any(axis=1)
        axes = _normals(poly, following)
        own = np.einsum("nmd,nad->nam", poly, axes)
        ours = np.einsum("kd,nad->nak", self.vertices, axes)
        apart |= ((own.min(axis=2) > ours.max(axis=2)) | (own.max(axis=2) < ours.min(axis=2))).any(axis=1)
        ours_to_edges = _point_segment_distances(self.vertices[None, :, None], poly[:, None], following[:, None])
        theirs_to_edges = _point_segment_distances(
            poly[:, :, None], self.vertices[None, None], self.following[None, None]
        )
        distance = np.minimum(ours_to_edges.min(axis=(1, 2)), theirs_to_edges.min(axis=(1, 2)))
        return np.where(apart, distance, 0.0)

    def to_circles(self, pose: Pose2D, centres: FloatArray, radii: FloatArray) -> FloatArray:
        """Distance from the footprint at ``pose`` (map) to each circle (centres (N, 2), radii (N,); map)."""
        if len(centres) == 0:
            return np.empty(0)
        local = self._local(pose, centres)
        to_edges = _point_segment_distances(local[:, None], self.vertices[None], self.following[None]).min(axis=1)
        inside = np.all(local @ self.normals.T <= self.high, axis=1)
        return np.where(inside, 0.0, np.maximum(to_edges - radii, 0.0))
