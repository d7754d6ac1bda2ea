"""An fcl-free check of paths: footprint outlines against obstacle outlines, with numpy only."""

from __future__ import annotations

import numpy as np

from lpbench_core.geometry import FloatArray, Footprint, wrap_angle
from lpbench_core.worlds import Obstacle


def turn_then_drive(poses: FloatArray, steps: int) -> FloatArray:
    """A diff drive's reading of a path: from each pose, turn on the spot to the next one's heading
    (``steps`` poses, shortest way round), then drive straight to it (``steps`` poses)."""
    t = np.linspace(0.0, 1.0, steps, endpoint=False)[None, :, None]
    a, b = poses[:-1, None, :], poses[1:, None, :]
    turn = np.concatenate([np.broadcast_to(a[..., :2], (len(a), steps, 2)),
                           a[..., 2:] + t * wrap_angle(b[..., 2:] - a[..., 2:])], axis=2)
    drive = np.concatenate([a[..., :2] + t * (b[..., :2] - a[..., :2]),
                            np.broadcast_to(b[..., 2:], (len(a), steps, 1))], axis=2)
    return np.vstack([np.concatenate([turn, drive], axis=1).reshape(-1, 3), poses[-1:]])


def outline_points(footprint: Footprint, spacing: float = 0.02) -> FloatArray:
    """Points every ``spacing`` metres along the footprint's edges, in ``base_link``."""
    v = footprint.vertices
    w = np.roll(v, -1, axis=0)
    parts = [a + np.linspace(0.0, 1.0, int(np.ceil(np.linalg.norm(b - a) / spacing)), endpoint=False)[:, None] * (b - a)
             for a, b in zip(v, w)]
    return np.vstack(parts)


def in_map(poses: FloatArray, local: FloatArray) -> FloatArray:
    """(P, K, 2) map points of (K, 2) ``base_link`` points at each of the (P, 3) poses."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * local[None, :, 0] - s * local[None, :, 1]
    y = poses[:, 1:2] + s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([x, y], axis=-1)


def inside_footprint(footprint: Footprint, poses: FloatArray, points: FloatArray) -> np.ndarray:
    """(P,) whether any of the (M, 2) map points lies inside the footprint at each pose."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    dx, dy = points[None, :, 0] - poses[:, 0:1], points[None, :, 1] - poses[:, 1:2]
    local = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)  # (P, M, 2)
    v = footprint.vertices
    edges = np.roll(v, -1, axis=0) - v
    rel = local[:, :, None, :] - v[None, None, :, :]
    cross = edges[None, None, :, 0] * rel[..., 1] - edges[None, None, :, 1] * rel[..., 0]
    return (cross >= 0.0).all(axis=2).any(axis=1)


def colliding_poses(
    footprint: Footprint, poses: FloatArray, obstacles: tuple[Obstacle, ...], margin: float = 0.0
) -> FloatArray:
    """The poses (of ``poses``, (P, 3)) at which the footprint comes within ``margin`` (m) of an obstacle."""
    boundary = in_map(poses, outline_points(footprint))  # (P, K, 2)
    hit = np.zeros(len(poses), dtype=bool)
    for obstacle in obstacles:
        outline = obstacle.outline()
        reach = footprint.circumscribed_radius + np.linalg.norm(outline - (obstacle.x, obstacle.y), axis=1).max() + margin
        near = np.flatnonzero(np.hypot(poses[:, 0] - obstacle.x, poses[:, 1] - obstacle.y) <= reach)
        if len(near) == 0:
            continue
        points = boundary[near]
        hit[near] |= obstacle.contains(points.reshape(-1, 2), margin).reshape(points.shape[:2]).any(axis=1)
        hit[near] |= inside_footprint(footprint, poses[near], outline)
    return poses[hit]
