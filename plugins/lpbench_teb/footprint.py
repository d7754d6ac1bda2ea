"""How the band sees the robot's body, and the exact footprint test of the feasibility check.

The optimiser keeps each band pose's *footprint model* ``min_obstacle_dist`` away from every associated
obstacle point, as teb's ``footprint_model`` does. Every teb model is a set of capsules in ``base_link`` —
a segment from ``a`` to ``b`` grown by radius ``r`` — whose distance to a point is ``|point - segment| - r``
(the least over the set):

- ``point``: one capsule of zero length and radius (the ``base_link`` origin);
- ``circular``: one zero-length capsule of ``footprint_model.radius``;
- ``line``: the segment ``line_start`` → ``line_end`` with radius 0 (clearance is measured from the line);
- ``two_circles``: zero-length capsules at ``front_offset`` and ``-rear_offset`` on x with their radii;
- ``polygon``: one capsule of radius 0 per edge of ``footprint_model.vertices`` (the last vertex joined to
  the first), or of the robot's footprint when no vertices are given. As in teb, the distance is to the
  nearest edge, also for a point inside the polygon: a band laid across an obstacle is not pushed off
  it, and the feasibility check is what then refuses the band. Each obstacle term costs one distance per
  edge, so a cycle takes longer than with the one-segment ``line`` (in the office, p95 18 ms against 11).

Default for lpbench's robot (0.90 m x 0.586 m MiR100 base): ``line`` along the base's long axis, from
``x_min + w/2`` to ``x_max - w/2`` (±0.157 m), so with teb's ``min_obstacle_dist`` 0.5 m the long sides and
the ends keep 0.5 - 0.293 = 0.207 m and the corners about 0.09 m of clearance. The collision test of
the first poses (:func:`footprint_collides`, at the poses :func:`densified` gives) always uses the robot's
true polygon.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from lpbench_core.geometry import FloatArray, Footprint, wrap_angle

from .band import split_intervals


@dataclass(frozen=True)
class Capsule:
    """A segment ``a`` → ``b`` (m, ``base_link``) grown by radius ``r`` (m)."""

    a: tuple[float, float]
    b: tuple[float, float]
    r: float = 0.0


def footprint_model(params: Mapping[str, Any], footprint: Footprint) -> tuple[Capsule, ...]:
    """The capsules of ``footprint_model.*`` in ``params``; a line without endpoints and a polygon without
    vertices follow ``footprint``."""
    kind = params["footprint_model.type"]
    if kind == "point":
        return (Capsule((0.0, 0.0), (0.0, 0.0)),)
    if kind == "circular":
        return (Capsule((0.0, 0.0), (0.0, 0.0), float(params["footprint_model.radius"])),)
    if kind == "two_circles":
        front, rear = float(params["footprint_model.front_offset"]), -float(params["footprint_model.rear_offset"])
        return (
            Capsule((front, 0.0), (front, 0.0), float(params["footprint_model.front_radius"])),
            Capsule((rear, 0.0), (rear, 0.0), float(params["footprint_model.rear_radius"])),
        )
    if kind == "polygon":
        given = params["footprint_model.vertices"]
        vertices = footprint.vertices if given is None else np.asarray(given, dtype=float)
        return tuple(Capsule((float(a[0]), float(a[1])), (float(b[0]), float(b[1])))
                     for a, b in zip(vertices, np.roll(vertices, -1, axis=0)))
    start, end = params["footprint_model.line_start"], params["footprint_model.line_end"]
    if start is None or end is None:
        start, end = _long_axis(footprint)
    return (Capsule((float(start[0]), float(start[1])), (float(end[0]), float(end[1]))),)


def _long_axis(footprint: Footprint) -> tuple[tuple[float, float], tuple[float, float]]:
    """The centre line of the footprint's bounding box, shortened by half its width at both ends."""
    lo, hi = footprint.vertices.min(axis=0), footprint.vertices.max(axis=0)
    half_width = (hi[1] - lo[1]) / 2.0
    y = float(lo[1] + half_width)
    x0, x1 = lo[0] + half_width, hi[0] - half_width
    if x0 > x1:
        x0 = x1 = (lo[0] + hi[0]) / 2.0
    return (float(x0), y), (float(x1), y)


def densified(poses: FloatArray, step: float, angular: float) -> FloatArray:
    """``poses`` (K, C >= 3: x, y, theta, then any further columns such as time) with rows interpolated in
    between so consecutive ones are at most ``step`` (m) and ``angular`` (rad) apart, as teb checks the
    footprint between band poses further apart than its inscribed radius or
    ``min_resolution_collision_check_angular``."""
    gaps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    turns = np.abs(wrap_angle(np.diff(poses[:, 2])))
    pieces = np.maximum(np.maximum(np.ceil(gaps / step), np.ceil(turns / angular)), 1)
    seg, frac = split_intervals(pieces.astype(int))
    inner = poses[seg] + frac[:, None] * (poses[seg + 1] - poses[seg])
    return np.vstack([inner, poses[-1:]])


def footprint_collides(footprint: Footprint, poses: FloatArray, points: FloatArray) -> np.ndarray:
    """For each pose (K, 3: x, y, theta in ``map``), whether any of the (M, 2) map points lies inside the
    footprint polygon placed there (boundary counts as inside)."""
    poses = np.atleast_2d(poses)
    if len(points) == 0:
        return np.zeros(len(poses), dtype=bool)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    rel = points[None, :, :] - poses[:, None, :2]
    local_x = c[:, None] * rel[..., 0] + s[:, None] * rel[..., 1]
    local_y = -s[:, None] * rel[..., 0] + c[:, None] * rel[..., 1]
    v = footprint.vertices
    edge = _edges(v)
    cross = edge[:, 0] * (local_y[..., None] - v[:, 1]) - edge[:, 1] * (local_x[..., None] - v[:, 0])
    return (cross >= 0.0).all(axis=-1).any(axis=-1)


def footprint_touches_discs(
    footprint: Footprint, poses: FloatArray, centres: FloatArray, radii: FloatArray
) -> np.ndarray:
    """For each pose (K, 3: x, y, theta in ``map``), whether the footprint polygon placed there overlaps any
    of the discs of its row of ``centres`` (K, P, 2, ``map``) with ``radii`` (P,) m (touching counts)."""
    poses = np.atleast_2d(poses)
    if centres.shape[1] == 0:
        return np.zeros(len(poses), dtype=bool)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    rel = centres - poses[:, None, :2]
    local = np.stack([c[:, None] * rel[..., 0] + s[:, None] * rel[..., 1],
                      -s[:, None] * rel[..., 0] + c[:, None] * rel[..., 1]], axis=-1)
    v = footprint.vertices
    edge = _edges(v)
    offset = local[..., None, :] - v  # (K, P, E, 2)
    cross = edge[:, 0] * offset[..., 1] - edge[:, 1] * offset[..., 0]
    inside = (cross >= 0.0).all(axis=-1)
    along = np.clip(np.einsum("kped,ed->kpe", offset, edge) / np.einsum("ed,ed->e", edge, edge), 0.0, 1.0)
    gap = np.linalg.norm(offset - along[..., None] * edge, axis=-1).min(axis=-1)
    return (inside | (gap <= np.asarray(radii, dtype=float))).any(axis=-1)


def _edges(vertices: FloatArray) -> FloatArray:
    """The (K, 2) edge vectors of a polygon: from each vertex to the next (the last to the first)."""
    return np.concatenate([vertices[1:], vertices[:1]]) - vertices
