"""Small synthetic scenes without a simulator: a corridor, a scan of it, a path along it.

Used by the conformance checks and by planner benchmarks, so a component can be exercised on known
geometry. All positions in ``map`` (m).
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import FloatArray, Path, Pose2D, Twist
from .maps import KnownMap
from .observation import LaserScan, Observation
from .robot import RobotModel
from .worlds import World, parse_world


def corridor_world(length: float = 12.0, width: float = 3.0) -> World:
    """A straight corridor along +x from (0, 0); its ``unmapped`` variant has a box across the middle."""
    half = width / 2.0
    data = {
        "name": "corridor",
        "bounds": [-2.0, -half - 1.0, length + 2.0, half + 1.0],
        "obstacles": [
            {"id": "wall_left", "center": [length / 2, half + 0.1], "size": [length + 4, 0.2, 1.0]},
            {"id": "wall_right", "center": [length / 2, -half - 0.1], "size": [length + 4, 0.2, 1.0]},
            {"id": "wall_start", "center": [-1.6, 0.0], "size": [0.2, width, 1.0]},
            {"id": "wall_end", "center": [length + 1.6, 0.0], "size": [0.2, width, 1.0]},
        ],
        "tasks": [{"name": "main", "start": [0.0, 0.0, 0.0], "goal": [length, 0.0, 0.0]}],
        "variants": {
            "unmapped": {"add": [{"id": "block", "center": [length / 2, 0.0], "size": [0.4, width, 1.0]}]}
        },
    }
    return parse_world(data)


def scan_of_points(points: FloatArray, pose: Pose2D, robot: RobotModel) -> tuple[LaserScan, ...]:
    """The robot's laser scans of obstacle ``points`` (map frame) seen from ``pose``: each beam returns
    the nearest point within half a beam width of its direction (no occlusion beyond that)."""
    scans = []
    for laser in robot.lasers:
        sensor = pose.compose(laser.mount)
        local = sensor.inverse().transform_points(points)
        r = np.hypot(local[:, 0], local[:, 1])
        a = np.arctan2(local[:, 1], local[:, 0])
        count = int(round(laser.fov / laser.resolution)) + 1
        angle_min = -laser.fov / 2.0
        beam = np.round((a - angle_min) / laser.resolution).astype(int)
        keep = (beam >= 0) & (beam < count) & (r >= laser.range_min) & (r <= laser.range_max)
        ranges = np.full(count, np.inf)
        np.minimum.at(ranges, beam[keep], r[keep])
        scans.append(LaserScan(laser.mount, angle_min, laser.resolution, ranges, laser.range_min, laser.range_max))
    return tuple(scans)


def outline_points(world: World, variant: str = "static", spacing: float = 0.05) -> FloatArray:
    """Points every ``spacing`` metres along the outlines of a variant's obstacles."""
    parts = []
    for obstacle in world.instance(variant).obstacles:
        ring = obstacle.outline()
        closed = np.vstack([ring, ring[:1]])
        for a, b in zip(closed[:-1], closed[1:]):
            n = max(int(math.ceil(np.linalg.norm(b - a) / spacing)), 1)
            parts.append(a + (b - a) * np.linspace(0.0, 1.0, n, endpoint=False)[:, None])
    return np.vstack(parts)


def observation(world: World, robot: RobotModel, pose: Pose2D, variant: str = "static", t: float = 0.0,
                velocity: Twist = Twist()) -> Observation:
    """A noise-free observation at ``pose`` in a variant of ``world``."""
    scans = scan_of_points(outline_points(world, variant), pose, robot)
    return Observation(t, pose, velocity, pose, scans, np.asarray(robot.transport_pose, dtype=float))


def known_map(world: World) -> KnownMap:
    instance = world.instance("static")
    return KnownMap.from_obstacles(instance.mapped_obstacles, world.bounds, 0.05)


def straight_path(start: Pose2D, goal: Pose2D, spacing: float = 0.05) -> Path:
    return Path.from_xy(np.array([[start.x, start.y], [goal.x, goal.y]])).resampled(spacing)
