"""Constructed scenes for the DWB tests: worlds from world-file mappings, scans from the obstacles' outlines."""

from __future__ import annotations

import math
from typing import Any, Iterable

import numpy as np
import pytest

from lpbench_core.geometry import FloatArray, Path, Pose2D, Twist, wrap_angle
from lpbench_core.maps import KnownMap
from lpbench_core.observation import LaserScan, Observation
from lpbench_core.robot import RobotModel, load_robot
from lpbench_core.worlds import Obstacle, World, parse_world
from lpbench_dwb.plugin import DEFAULTS, make_dwb

RAYS = 1000  # one 360-degree scanner at the base centre


def world(obstacles: list[dict[str, Any]], bounds: tuple[float, float, float, float] = (-10, -10, 10, 10)) -> World:
    return parse_world(
        {
            "name": "constructed",
            "bounds": list(bounds),
            "obstacles": obstacles,
            "tasks": [{"name": "t", "start": [0, 0, 0], "goal": [1, 0, 0]}],
        }
    )


def known_map(w: World, mapped: bool = True) -> KnownMap:
    return KnownMap.from_obstacles(w.obstacles if mapped else (), w.bounds)


def outline_points(obstacles: Iterable[Obstacle], spacing: float = 0.01) -> FloatArray:
    """Points every ``spacing`` metres along the floor outline of each obstacle (map frame)."""
    parts = []
    for o in obstacles:
        ring = o.outline(segments=max(24, int(2 * math.pi * o.radius / spacing)))
        ring = np.vstack([ring, ring[:1]])
        for a, b in zip(ring[:-1], ring[1:]):
            n = max(int(np.linalg.norm(b - a) / spacing), 1)
            parts.append(a + np.linspace(0.0, 1.0, n, endpoint=False)[:, None] * (b - a))
    return np.vstack(parts) if parts else np.empty((0, 2))


def scan_of(points: FloatArray, pose: Pose2D, range_max: float = 10.0) -> LaserScan:
    """A 360-degree scan at the robot's centre seeing the nearest of ``points`` (map) along each ray."""
    local = pose.inverse().transform_points(points) if len(points) else np.empty((0, 2))
    increment = 2 * math.pi / RAYS
    ranges = np.full(RAYS, np.inf)
    r = np.hypot(local[:, 0], local[:, 1])
    keep = (r > 0.05) & (r <= range_max)
    ray = np.round((np.arctan2(local[keep, 1], local[keep, 0]) + math.pi) / increment).astype(int) % RAYS
    np.minimum.at(ranges, ray, r[keep])
    return LaserScan(Pose2D(0.0, 0.0), -math.pi, increment, ranges, 0.05, range_max)


def observe(pose: Pose2D, points: FloatArray, t: float = 0.0, velocity: Twist = Twist()) -> Observation:
    return Observation(t, pose, velocity, pose, (scan_of(points, pose),), np.zeros(6))


def straight_path(start: tuple[float, float], end: tuple[float, float], spacing: float = 0.05) -> Path:
    return Path.from_xy(np.array([start, end])).resampled(spacing)


def l_corner() -> tuple[World, Path, Pose2D]:
    """An L-shaped route round a corner: east 3.5 m, then north 3 m between an inner block (x < 2.5 m,
    1 m <= y <= 2 m) and an outer wall at x = 4.4 m; the world, the path and the goal (facing west)."""
    walls = [
        {"id": "inner", "center": [1.25, 1.5], "size": [2.5, 1.0]},
        {"id": "outer", "center": [4.5, 2.0], "size": [0.2, 5.0]},
    ]
    corner = Path.from_xy(np.array([[0.0, 0.0], [3.5, 0.0], [3.5, 3.0]])).resampled(0.05)
    return world(walls), corner, Pose2D(3.5, 3.0, math.pi)


def base_step(pose: Pose2D, velocity: Twist, cmd: Twist, dt: float = 0.05) -> tuple[Pose2D, Twist]:
    """One period of a unicycle base that, as a diff-drive controller does, moves its twist towards the
    command by at most the default acceleration limits before integrating it."""
    dv = DEFAULTS["acc_lim_x"] * dt
    dw = DEFAULTS["acc_lim_theta"] * dt
    v = Twist(vx=velocity.vx + float(np.clip(cmd.vx - velocity.vx, -dv, dv)),
              wz=velocity.wz + float(np.clip(cmd.wz - velocity.wz, -dw, dw)))
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return Pose2D(pose.x + v.vx * c * dt, pose.y + v.vx * s * dt, pose.yaw + v.wz * dt), v


def drive(planner, start: Pose2D, goal: Pose2D, obstacles=(), dt: float = 0.05, limit: float = 40.0):
    """Drive the base with the planner until the goal tolerances (0.25 m, 0.25 rad) are met; returns the
    final pose, the time taken (s), the poses and the commands."""
    points = outline_points(obstacles)
    pose, velocity, t, trace, commands = start, Twist(), 0.0, [start], []
    while t < limit:
        cmd = planner.compute(observe(pose, points, t, velocity))
        pose, velocity = base_step(pose, velocity, cmd, dt)
        t += dt
        trace.append(pose)
        commands.append(cmd)
        if pose.distance_to(goal) < 0.25 and abs(float(wrap_angle(pose.yaw - goal.yaw))) < 0.25:
            return pose, t, trace, commands
    raise AssertionError(f"did not reach {goal} in {limit} s; ended at {pose}")


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot()


@pytest.fixture
def make_planner(robot: RobotModel):
    """``make_planner(**overrides)``: a DWB planner with the defaults and the given parameters."""

    def build(**overrides: Any):
        return make_dwb({**DEFAULTS, **overrides}, robot)

    return build
