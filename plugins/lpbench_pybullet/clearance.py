"""Distance on the floor plane from the robot's footprint to the obstacles, vectorised over obstacles.

Obstacles are convex counter-clockwise polygons (N, M, 2) or circles, in ``map`` (m); the work happens in
``base_link``, where the footprint's edges and projections are computed once.

:class:`NearestObstacle` gives the distance to the nearest of a world's obstacles, measuring exactly only
the static polygons that can be the nearest from where the robot is.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray, Pose2D

CELL = 0.25
"""Side (m) of the squares of the floor :class:`NearestObstacle` keeps a list of candidate polygons for."""
SLACK = 1e-9
"""Margin (m) added to the bounds that select candidates: it covers their rounding (about 1e-14 m at the
shipped worlds' coordinates)."""


def _point_segment_distances(points: FloatArray, starts: FloatArray, ends: FloatArray) -> FloatArray:
    """Distances between points and segments that broadcast against each other (last axis: x, y)."""
    edge = ends - starts
    length2 = np.maximum(np.add.reduce(edge * edge, axis=-1), 1e-300)
    t = (np.add.reduce((points - starts) * edge, axis=-1) / length2).clip(0.0, 1.0)
    gap = points - (starts + t[..., None] * edge)
    return np.sqrt(np.add.reduce(gap * gap, axis=-1))


def _following(vertices: FloatArray) -> FloatArray:
    """Each polygon vertex's successor (polygons along the second-last axis, x, y along the last)."""
    return np.concatenate((vertices[..., 1:, :], vertices[..., :1, :]), axis=-2)


def _normals(vertices: FloatArray, following: FloatArray) -> FloatArray:
    """The outward normals (edge length) of a counter-clockwise polygon's edges from each vertex."""
    return (following - vertices)[..., ::-1] * (1.0, -1.0)


def _point_to_polygons(point: FloatArray, polygons: FloatArray) -> FloatArray:
    """Distance from ``point`` (2,) to each convex counter-clockwise polygon (N, M, 2); 0 inside."""
    following = _following(polygons)
    inside = (np.sum((point - polygons) * _normals(polygons, following), axis=-1) <= 0.0).all(axis=1)
    return np.where(inside, 0.0, _point_segment_distances(point, polygons, following).min(axis=1))


class FootprintClearance:
    """Distances (m) from a convex footprint (K, 2, counter-clockwise, ``base_link``) to obstacles; 0 where
    they overlap. Overlap is decided by the separating-axis test, distance by vertex-to-edge distances.

    ``centre`` (``base_link``, m) is the mean of the vertices, ``reach`` (m) the radius around it that holds
    the whole footprint."""

    def __init__(self, vertices: FloatArray) -> None:
        self.vertices = np.asarray(vertices, dtype=float)
        self.following = _following(self.vertices)
        self.normals = _normals(self.vertices, self.following)
        projection = self.vertices @ self.normals.T
        self.low, self.high = projection.min(axis=0), projection.max(axis=0)
        self.centre = self.vertices.mean(axis=0)
        self.reach = float(np.linalg.norm(self.vertices - self.centre, axis=1).max())

    @staticmethod
    def _local(pose: Pose2D, points: FloatArray) -> FloatArray:
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return (points - np.array([pose.x, pose.y])) @ np.array([[c, -s], [s, c]])

    def to_polygons(self, pose: Pose2D, polygons: FloatArray, may_overlap: bool = True) -> FloatArray:
        """Distance from the footprint at ``pose`` (map) to each polygon (N, M, 2; map). ``may_overlap=False``
        promises that none overlaps the footprint: the separating-axis test is skipped, the distances are
        the same."""
        if len(polygons) == 0:
            return np.empty(0)
        poly = self._local(pose, polygons)
        following = _following(poly)
        ours_to_edges = _point_segment_distances(self.vertices[None, :, None], poly[:, None], following[:, None])
        theirs_to_edges = _point_segment_distances(
            poly[:, :, None], self.vertices[None, None], self.following[None, None]
        )
        distance = np.minimum(ours_to_edges.min(axis=(1, 2)), theirs_to_edges.min(axis=(1, 2)))
        return np.where(self._apart(poly, following), distance, 0.0) if may_overlap else distance

    def _apart(self, poly: FloatArray, following: FloatArray) -> np.ndarray:
        """Which polygons (N, M, 2; ``base_link``, vertices and their successors) an edge normal of either
        polygon separates from the footprint."""
        on_footprint_axes = poly @ self.normals.T
        apart = ((on_footprint_axes.min(axis=1) > self.high) | (on_footprint_axes.max(axis=1) < self.low)).any(axis=1)
        axes = _normals(poly, following)
        own = np.einsum("nmd,nad->nam", poly, axes)
        ours = np.einsum("kd,nad->nak", self.vertices, axes)
        return apart | ((own.min(axis=2) > ours.max(axis=2)) | (own.max(axis=2) < ours.min(axis=2))).any(axis=1)

    def to_circles(self, pose: Pose2D, centres: FloatArray, radii: FloatArray) -> FloatArray:
        """Distance from the footprint at ``pose`` (map) to each circle (centres (N, 2), radii (N,); map)."""
        if len(centres) == 0:
            return np.empty(0)
        local = self._local(pose, centres)
        to_edges = _point_segment_distances(local[:, None], self.vertices[None], self.following[None]).min(axis=1)
        inside = np.all(local @ self.normals.T <= self.high, axis=1)
        return np.where(inside, 0.0, np.maximum(to_edges - radii, 0.0))


class NearestObstacle:
    """Distance (m) from the footprint to the nearest obstacle of a world: polygons that stand still (N, M,
    2; ``map``), given once, and moving polygons and circles, given per call.

    Only the static polygons that can be the nearest are measured with :meth:`FootprintClearance.to_polygons`.
    They are found per :data:`CELL` square the footprint's ``centre`` is in, the first time it is there:
    with the whole footprint within ``reach`` of its centre and the centre within ``h`` (half the square's
    diagonal) of the square's middle ``q``, polygon ``i`` is at least ``gap_i(q) - h - reach`` from the
    footprint and the nearest one at most ``min_j gap_j(q) + h``, where ``gap`` is the distance from a
    point to a polygon; so only polygons with ``gap_i(q) <= min_j gap_j(q) + 2 h + reach`` can be nearest.
    Where ``min_j gap_j(q) > h + reach``, every static polygon is more than :data:`SLACK` clear of the
    footprint, far beyond what rounding could make the separating-axis test miss, so the test is skipped.
    Moving polygons and circles are all measured. The result is the minimum of ``to_polygons`` and
    ``to_circles`` over every obstacle, to the last bit.
    """

    def __init__(self, footprint: FootprintClearance, static_polygons: FloatArray) -> None:
        self.footprint = footprint
        self.static_polygons = np.asarray(static_polygons, dtype=float)
        self._half_diagonal = CELL / math.sqrt(2.0)
        self._cells: dict[tuple[int, int], tuple[FloatArray, bool]] = {}

    def distance(self, pose: Pose2D, moving_polygons: FloatArray, centres: FloatArray, radii: FloatArray) -> float:
        """Distance (m) from the footprint at ``pose`` to the nearest obstacle, with the moving polygons (N, M,
        2) and the circles (centres (N, 2), radii (N,)) where they are now, all in ``map``; inf if none."""
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        cx, cy = self.footprint.centre
        cell = (math.floor((pose.x + c * cx - s * cy) / CELL), math.floor((pose.y + s * cx + c * cy) / CELL))
        near = self._cells.get(cell)
        if near is None:
            near = self._cells[cell] = self._near(cell)
        polygons, apart = near
        if len(moving_polygons):
            polygons, apart = np.concatenate([polygons, moving_polygons]), False
        to_polygons = self.footprint.to_polygons(pose, polygons, may_overlap=not apart).min(initial=math.inf)
        return float(min(to_polygons, self.footprint.to_circles(pose, centres, radii).min(initial=math.inf)))

    def _near(self, cell: tuple[int, int]) -> tuple[FloatArray, bool]:
        """The static polygons that can be the nearest from anywhere in ``cell``, and whether none of them can
        overlap the footprint there."""
        gaps = _point_to_polygons((np.array(cell) + 0.5) * CELL, self.static_polygons)
        nearest = float(gaps.min(initial=math.inf))
        reach = self._half_diagonal + self.footprint.reach  # of the footprint, from the middle of the cell
        return self.static_polygons[gaps <= nearest + reach + self._half_diagonal + SLACK], nearest > reach + SLACK
