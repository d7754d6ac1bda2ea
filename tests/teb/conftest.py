"""Fixtures for the TEB tests: the MiR100 base as a RobotModel, scenes of wall and obstacle points, and
observations whose laser scan sees them."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import pytest

from lpbench_core.geometry import FloatArray, Pose2D, Twist
from lpbench_core.observation import LaserScan, Observation
from lpbench_core.robot import RobotModel, load_robot
from lpbench_teb.band import Band

SCAN_RESOLUTION = math.radians(0.5)
RANGE_MAX = 20.0


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    """The bundled MiR100 + UR10 + RG6 (a 0.90 m x 0.586 m base)."""
    return load_robot()


def wall(a: tuple[float, float], b: tuple[float, float], spacing: float = 0.01) -> FloatArray:
    """Points (m, map) every ``spacing`` along the segment a-b."""
    count = max(int(math.hypot(b[0] - a[0], b[1] - a[1]) / spacing), 1) + 1
    return np.column_stack([np.linspace(a[0], b[0], count), np.linspace(a[1], b[1], count)])


def band_through(*xy: tuple[float, float], dt: float = 0.4) -> Band:
    """A band through the positions ``xy`` (m, ``map``), heading 0, ``dt`` s between poses."""
    return Band(np.array([[x, y, 0.0] for x, y in xy]), np.full(len(xy) - 1, dt))


def box(cx: float, cy: float, half_x: float, half_y: float) -> FloatArray:
    """Points on the outline of an axis-aligned box centred at (cx, cy)."""
    xs, ys = (cx - half_x, cx + half_x, cx + half_x, cx - half_x), (cy - half_y, cy - half_y, cy + half_y, cy + half_y)
    corners = list(zip(xs, ys))
    return np.vstack([wall(corners[i], corners[(i + 1) % 4]) for i in range(4)])


def model_clearance(poses: FloatArray, points: FloatArray, capsules) -> FloatArray:
    """(K, P): the distance (m) from the footprint model ``capsules`` (``lpbench_teb.footprint.Capsule``) at
    each of the (K, 3) ``poses`` to each of the (P, 2) ``points``, both in ``map``: the least over the
    capsules of the distance to the segment, less its radius."""
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    rel = points[None, :, :] - poses[:, None, :2]
    local = np.stack([c[:, None] * rel[..., 0] + s[:, None] * rel[..., 1],
                      -s[:, None] * rel[..., 0] + c[:, None] * rel[..., 1]], axis=-1)  # (K, P, 2)
    gaps = []
    for capsule in capsules:
        a, d = np.asarray(capsule.a), np.subtract(capsule.b, capsule.a)
        length2 = float(d @ d)
        t = np.clip((local - a) @ d / length2, 0.0, 1.0) if length2 > 0 else np.zeros(local.shape[:2])
        gaps.append(np.linalg.norm(local - (a + t[..., None] * d), axis=-1) - capsule.r)
    return np.min(gaps, axis=0)


def scan_of(points: FloatArray, pose: Pose2D) -> LaserScan:
    """A 360° scan from ``base_link`` at ``pose`` that returns, per beam, the nearest of ``points``."""
    local = pose.inverse().transform_points(points) if len(points) else np.empty((0, 2))
    beams = int(round(2 * math.pi / SCAN_RESOLUTION))
    ranges = np.full(beams, np.inf)
    if len(local):
        angle = np.arctan2(local[:, 1], local[:, 0])
        beam = np.round((angle + math.pi) / SCAN_RESOLUTION).astype(int) % beams
        np.minimum.at(ranges, beam, np.hypot(local[:, 0], local[:, 1]))
    ranges[ranges > RANGE_MAX] = np.inf
    return LaserScan(Pose2D(0.0, 0.0), -math.pi, SCAN_RESOLUTION, ranges, 0.05, RANGE_MAX)


def observe(points: FloatArray, pose: Pose2D, velocity: Twist = Twist(), t: float = 0.0) -> Observation:
    return Observation(t, pose, velocity, pose, (scan_of(points, pose),), np.zeros(0))


@pytest.fixture
def make_obs() -> Callable[..., Observation]:
    return observe


@pytest.fixture
def corridor() -> FloatArray:
    """Walls 2.4 m apart along y = 0 from x = -2 to x = 8."""
    return np.vstack([wall((-2.0, 1.2), (8.0, 1.2)), wall((-2.0, -1.2), (8.0, -1.2))])


@pytest.fixture
def make_box() -> Callable[[float, float, float, float], FloatArray]:
    return box
