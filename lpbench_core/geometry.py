"""Planar geometry: poses, twists, paths and footprints.

Frames follow REP-103/105: x forward, y left, z up, yaw counter-clockwise from x. Units are metres,
seconds and radians throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

FloatArray = NDArray[np.float64]

_ROUNDING_SLACK_M = 1e-9
"""Widens the search for candidate segments so that rounding can never leave the nearest one out."""


def wrap_angle(angle: float | FloatArray) -> float | FloatArray:
    """Wrap an angle (rad) or array of angles into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position (m) and heading (rad) of a frame in its parent frame."""

    x: float
    y: float
    yaw: float = 0.0

    def compose(self, other: Pose2D) -> Pose2D:
        """This pose followed by ``other`` expressed in this pose's frame (self ⊕ other)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            float(wrap_angle(self.yaw + other.yaw)),
        )

    def inverse(self) -> Pose2D:
        """The parent frame expressed in this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, float(wrap_angle(-self.yaw)))

    def transform_points(self, points: FloatArray) -> FloatArray:
        """Map (N, 2) points from this pose's frame into the parent frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        rot = np.array([[c, -s], [s, c]])
        return np.asarray(points, dtype=float) @ rot.T + np.array([self.x, self.y])

    def distance_to(self, other: Pose2D) -> float:
        """Euclidean distance (m) between the two positions."""
        return math.hypot(self.x - other.x, self.y - other.y)

    def as_array(self) -> FloatArray:
        return np.array([self.x, self.y, self.yaw])


@dataclass(frozen=True)
class Twist:
    """A planar velocity command or measurement in ``base_link``: forward (m/s), lateral (m/s), yaw rate (rad/s).

    A differential-drive base ignores ``vy``.
    """

    vx: float = 0.0
    wz: float = 0.0
    vy: float = 0.0

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.vx, self.vy, self.wz))


@dataclass(frozen=True)
class Path:
    """A planned path in the ``map`` frame: (N, 3) array of x (m), y (m), yaw (rad) waypoints."""

    poses: FloatArray

    def __post_init__(self) -> None:
        poses = np.asarray(self.poses, dtype=float)
        if poses.ndim != 2 or poses.shape[1] != 3:
            raise ValueError(f"a path is an (N, 3) array of x, y, yaw; got shape {poses.shape}")
        object.__setattr__(self, "poses", poses)

    @classmethod
    def from_xy(cls, xy: FloatArray) -> Path:
        """A path through (N, 2) points, each heading towards the next (the last keeps the previous one)."""
        xy = np.asarray(xy, dtype=float)
        if len(xy) < 2:
            return cls(np.column_stack([xy, np.zeros(len(xy))]))
        d = np.diff(xy, axis=0)
        yaw = np.arctan2(d[:, 1], d[:, 0])
        return cls(np.column_stack([xy, np.append(yaw, yaw[-1])]))

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def xy(self) -> FloatArray:
        return self.poses[:, :2]

    def length(self) -> float:
        """Sum of segment lengths (m)."""
        return float(np.linalg.norm(np.diff(self.xy, axis=0), axis=1).sum()) if len(self) > 1 else 0.0

    def resampled(self, spacing: float) -> Path:
        """The same path with waypoints every ``spacing`` metres of arc length (ends kept)."""
        if len(self) < 2 or spacing <= 0:
            return self
        seg = np.linalg.norm(np.diff(self.xy, axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        total = s[-1]
        if total == 0.0:
            return Path(self.poses[:1])
        count = max(int(math.ceil(total / spacing)), 1)
        samples = np.linspace(0.0, total, count + 1)
        x = np.interp(samples, s, self.xy[:, 0])
        y = np.interp(samples, s, self.xy[:, 1])
        return Path.from_xy(np.column_stack([x, y]))

    def pose(self, index: int) -> Pose2D:
        x, y, yaw = self.poses[index]
        return Pose2D(float(x), float(y), float(yaw))

    def ahead_of(self, x: float, y: float) -> Path:
        """The rest of the path from its point nearest to (x, y) (m, ``map``), which starts it."""
        if len(self) < 2:
            return self
        starts, edges = self.xy[:-1], np.diff(self.xy, axis=0)
        point = np.repeat(np.array([[x, y]]), len(starts), axis=0)
        feet = starts + segment_fractions(point, starts, edges)[:, None] * edges
        k = int(np.argmin(np.linalg.norm(point - feet, axis=1)))
        return Path(np.vstack([np.append(feet[k], self.poses[k, 2]), self.poses[k + 1:]]))


@dataclass(frozen=True)
class Footprint:
    """The robot's outline as a convex polygon in ``base_link``: (K, 2) vertices (m), counter-clockwise.
    Its radii are computed once: planners read them every cycle."""

    vertices: FloatArray

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise ValueError("a footprint needs at least three (x, y) vertices")
        object.__setattr__(self, "vertices", v)

    @classmethod
    def rectangle(cls, length: float, width: float) -> Footprint:
        hx, hy = length / 2.0, width / 2.0
        return cls(np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]))

    @cached_property
    def circumscribed_radius(self) -> float:
        """Largest distance (m) from the ``base_link`` origin to a vertex."""
        return float(np.linalg.norm(self.vertices, axis=1).max())

    @cached_property
    def inscribed_radius(self) -> float:
        """Smallest distance (m) from the ``base_link`` origin to an edge."""
        v, w = self.vertices, np.roll(self.vertices, -1, axis=0)
        edge = w - v
        cross = np.abs(edge[:, 0] * v[:, 1] - edge[:, 1] * v[:, 0])
        return float((cross / np.linalg.norm(edge, axis=1)).min())

    def contains(self, points: FloatArray, margin: float = 0.0) -> np.ndarray:
        """Which of the (N, 2) ``base_link`` points lie inside the footprint grown by ``margin`` (m) along
        its edge normals."""
        v, w = self.vertices, np.roll(self.vertices, -1, axis=0)
        edge = w - v
        outward = np.column_stack([edge[:, 1], -edge[:, 0]]) / np.linalg.norm(edge, axis=1)[:, None]
        signed = np.einsum("nkd,kd->nk", np.asarray(points, dtype=float)[:, None, :] - v[None, :, :], outward)
        return (signed <= margin).all(axis=1)

    def at(self, pose: Pose2D) -> FloatArray:
        """Vertices (K, 2) in the parent frame of ``pose``."""
        return pose.transform_points(self.vertices)


def distances_to_polyline(points: FloatArray, polyline: FloatArray) -> FloatArray:
    """Exact distance (m) from each of the (M, 2) points to the nearest point of the polyline's segments.

    A one-point polyline is a point. Only segments that can be nearest are measured: the segment whose
    midpoint is nearest (a k-d tree query) bounds the distance from above, and a segment lies no closer
    than its midpoint's distance less half its length.
    """
    if len(points) == 0:
        return np.empty(0)
    if len(polyline) == 1:
        return np.linalg.norm(points - polyline[0], axis=1)
    starts, edges = polyline[:-1], np.diff(polyline, axis=0)
    tree = cKDTree(starts + 0.5 * edges)
    bound, _ = tree.query(points)
    reach = 0.5 * np.linalg.norm(edges, axis=1).max() + _ROUNDING_SLACK_M
    candidates = tree.query_ball_point(points, bound + reach)
    counts = np.fromiter(map(len, candidates), dtype=np.intp, count=len(points))
    segment = np.concatenate(candidates).astype(np.intp)
    point = np.repeat(np.arange(len(points)), counts)
    distances = segment_distances(points[point], starts[segment], edges[segment])
    return np.minimum.reduceat(distances, np.cumsum(counts) - counts)


def segment_fractions(points: FloatArray, starts: FloatArray, edges: FloatArray) -> FloatArray:
    """Where along its segment ``starts + [0, 1] * edges`` each point's nearest point lies (row by row,
    (K, 2) each): the fraction in [0, 1], 0 for a segment of no length."""
    squared = np.einsum("ij,ij->i", edges, edges)
    along = np.divide(np.einsum("ij,ij->i", points - starts, edges), squared, out=np.zeros(len(points)),
                      where=squared > 0.0)
    return np.clip(along, 0.0, 1.0)


def segment_distances(points: FloatArray, starts: FloatArray, edges: FloatArray) -> FloatArray:
    """Distance (m) of each point to its segment ``starts + [0, 1] * edges`` (row by row, (K, 2) each)."""
    return np.linalg.norm(points - starts - segment_fractions(points, starts, edges)[:, None] * edges, axis=1)
