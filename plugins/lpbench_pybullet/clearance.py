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
CHUNK = 1024
"""Poses :meth:`NearestObstacle.distances` measures at once (it holds a few MB per polygon near them)."""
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

    def to_polygons(self, pose: Pose2D, polygons: FloatArray, may_overlap: bool = True) -> FloatArray:
        """Distance from the footprint at ``pose`` (map) to each polygon (N, M, 2; map): :meth:`to_polygons_at`
        for one pose."""
        return self.to_polygons_at(_poses(pose), polygons, may_overlap)[0]

    def to_polygons_at(self, poses: FloatArray, polygons: FloatArray, may_overlap: bool = True) -> FloatArray:
        """Distance (S, N) from the footprint at each of ``poses`` (S, 3: x, y, yaw in ``map``) to each polygon
        (N, M, 2, or (S, N, M, 2) where they are at each pose's time; ``map``). ``may_overlap=False`` promises
        that none overlaps the footprint: the separating-axis test is skipped, the distances are the same."""
        polygons = polygons if polygons.ndim == 4 else polygons[None]
        if polygons.shape[1] == 0:
            return np.empty((len(poses), 0))
        poly = _in_base(poses, polygons)
        following = _following(poly)
        ours_to_edges = _point_segment_distances(self.vertices[:, None], poly[:, :, None], following[:, :, None])
        theirs_to_edges = _point_segment_distances(poly[..., None, :], self.vertices, self.following)
        distance = np.minimum(ours_to_edges.min(axis=(2, 3)), theirs_to_edges.min(axis=(2, 3)))
        return np.where(self._apart(poly, following), distance, 0.0) if may_overlap else distance

    def _apart(self, poly: FloatArray, following: FloatArray) -> np.ndarray:
        """Which polygons (S, N, M, 2; ``base_link``, vertices and their successors) an edge normal of either
        polygon separates from the footprint: (S, N)."""
        on_footprint_axes = poly @ self.normals.T
        low, high = on_footprint_axes.min(axis=-2), on_footprint_axes.max(axis=-2)
        apart = ((low > self.high) | (high < self.low)).any(axis=-1)
        axes = _normals(poly, following)
        own = np.einsum("...md,...ad->...am", poly, axes)
        ours = np.einsum("kd,...ad->...ak", self.vertices, axes)
        return apart | ((own.min(axis=-1) > ours.max(axis=-1)) | (own.max(axis=-1) < ours.min(axis=-1))).any(axis=-1)

    def to_circles(self, pose: Pose2D, centres: FloatArray, radii: FloatArray) -> FloatArray:
        """Distance from the footprint at ``pose`` (map) to each circle (centres (N, 2), radii (N,); map):
        :meth:`to_circles_at` for one pose."""
        return self.to_circles_at(_poses(pose), centres, radii)[0]

    def to_circles_at(self, poses: FloatArray, centres: FloatArray, radii: FloatArray) -> FloatArray:
        """Distance (S, N) from the footprint at each of ``poses`` (S, 3: x, y, yaw in ``map``) to each circle
        (centres (N, 2), or (S, N, 2) where they are at each pose's time, and radii (N,); ``map``)."""
        centres = centres if centres.ndim == 3 else centres[None]
        if centres.shape[1] == 0:
            return np.empty((len(poses), 0))
        local = _in_base(poses, centres)
        to_edges = _point_segment_distances(local[:, :, None], self.vertices, self.following).min(axis=-1)
        inside = np.all(local @ self.normals.T <= self.high, axis=-1)
        return np.where(inside, 0.0, np.maximum(to_edges - radii, 0.0))


def _poses(pose: Pose2D) -> FloatArray:
    """``pose`` as the (1, 3) array of poses the ``*_at`` methods take."""
    return np.array([[pose.x, pose.y, pose.yaw]])


def _cos_sin(yaws: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The cosines and sines of headings (rad), from :mod:`math` (numpy's may differ in the last bit)."""
    listed = yaws.tolist()
    return np.array([math.cos(yaw) for yaw in listed]), np.array([math.sin(yaw) for yaw in listed])


def _rotations(yaws: FloatArray) -> FloatArray:
    """(S, 2, 2): the matrices that take points relative to a pose of each heading (rad) into its frame,
    as ``points @ matrix``."""
    c, s = _cos_sin(yaws)
    return np.stack([np.stack([c, -s], axis=-1), np.stack([s, c], axis=-1)], axis=-2)


def _in_base(poses: FloatArray, points: FloatArray) -> FloatArray:
    """``map`` points (1 or S, ..., 2) in ``base_link`` at each of ``poses`` (S, 3): (S, ..., 2)."""
    inner = (1,) * (points.ndim - 2)
    rotations = _rotations(poses[:, 2]).reshape(len(poses), *inner[1:], 2, 2)
    return (points - poses[:, :2].reshape(len(poses), *inner, 2)) @ rotations


class NearestObstacle:
    """Distance (m) from the footprint to the nearest obstacle of a world: polygons that stand still (N, M,
    2; ``map``), given once, and moving polygons and circles, given per call where they are at each pose's
    time.

    Only the static polygons that can be the nearest are measured with :meth:`FootprintClearance.to_polygons_at`.
    They are found per :data:`CELL` square the footprint's ``centre`` is in, the first time it is there:
    with the whole footprint within ``reach`` of its centre and the centre within ``h`` (half the square's
    diagonal) of the square's middle ``q``, polygon ``i`` is at least ``gap_i(q) - h - reach`` from the
    footprint and the nearest one at most ``min_j gap_j(q) + h``, where ``gap`` is the distance from a
    point to a polygon; so only polygons with ``gap_i(q) <= min_j gap_j(q) + 2 h + reach`` can be nearest.
    Where ``min_j gap_j(q) > h + reach``, every static polygon is more than :data:`SLACK` clear of the
    footprint, far beyond what rounding could make the separating-axis test miss, so the test is skipped.
    Moving polygons and circles are all measured. The result is the minimum of ``to_polygons_at`` and
    ``to_circles_at`` over every obstacle, to the last bit.
    """

    def __init__(self, footprint: FootprintClearance, static_polygons: FloatArray) -> None:
        self.footprint = footprint
        self.static_polygons = np.asarray(static_polygons, dtype=float)
        self._half_diagonal = CELL / math.sqrt(2.0)
        self._cells: dict[tuple[int, int], tuple[FloatArray, bool]] = {}

    def distances(self, poses: FloatArray, moving_polygons: FloatArray, centres: FloatArray,
                  radii: FloatArray) -> FloatArray:
        """Distance (S,) m from the footprint at each of ``poses`` (S, 3: x, y, yaw) to the nearest obstacle,
        with the moving polygons (S, N, M, 2) and the circles (centres (N, 2) or (S, N, 2), radii (N,)) where
        they are at each pose's time, all in ``map``; inf where there is none. The poses are measured
        :data:`CHUNK` at a time, those of a chunk in one cell together."""
        nearest = np.full(len(poses), math.inf)
        for first in range(0, len(poses), CHUNK):
            part = slice(first, first + CHUNK)
            circles = centres if centres.ndim == 2 else centres[part]
            nearest[part] = self._chunk(poses[part], moving_polygons[part], circles, radii)
        return nearest

    def _chunk(self, poses: FloatArray, moving_polygons: FloatArray, centres: FloatArray,
               radii: FloatArray) -> FloatArray:
        """:meth:`distances` of a few poses: the static polygons near each cell, for the poses in it at once."""
        c, s = _cos_sin(poses[:, 2])
        cx, cy = self.footprint.centre
        cells = np.floor(np.column_stack([poses[:, 0] + c * cx - s * cy, poses[:, 1] + s * cx + c * cy]) / CELL)
        keys, which = np.unique(cells.astype(np.int64), axis=0, return_inverse=True)
        nearest = np.empty(len(poses))
        for k, cell in enumerate(map(tuple, keys.tolist())):
            near = self._cells.get(cell)
            if near is None:
                near = self._cells[cell] = self._near(cell)
            polygons, apart = near
            at = np.flatnonzero(which.reshape(-1) == k)
            nearest[at] = self.footprint.to_polygons_at(poses[at], polygons, may_overlap=not apart).min(
                axis=1, initial=math.inf)
        moving = self.footprint.to_polygons_at(poses, moving_polygons).min(axis=1, initial=math.inf)
        circles = self.footprint.to_circles_at(poses, centres, radii).min(axis=1, initial=math.inf)
        return np.minimum(np.minimum(nearest, moving), circles)

    def _near(self, cell: tuple[int, int]) -> tuple[FloatArray, bool]:
        """The static polygons that can be the nearest from anywhere in ``cell``, and whether none of them can
        overlap the footprint there."""
        gaps = _point_to_polygons((np.array(cell) + 0.5) * CELL, self.static_polygons)
        nearest = float(gaps.min(initial=math.inf))
        reach = self._half_diagonal + self.footprint.reach  # of the footprint, from the middle of the cell
        return self.static_polygons[gaps <= nearest + reach + self._half_diagonal + SLACK], nearest > reach + SLACK
