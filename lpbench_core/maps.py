"""The robot's map: an occupancy grid plus the geometry of the objects on it.

The grid is row-major with row ``i``, column ``j`` covering the square whose lower-left corner is
``origin + (j, i) * resolution`` in the ``map`` frame (as a ROS ``nav_msgs/OccupancyGrid``). Cells hold
0 (free) or 100 (occupied).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .geometry import FloatArray
from .worlds import Obstacle

OCCUPIED = 100
FREE = 0


@dataclass(frozen=True)
class KnownMap:
    """What the robot knows of the world: mapped obstacles only, never the unmapped or moving ones."""

    grid: NDArray[np.uint8]
    resolution: float
    origin: tuple[float, float]
    obstacles: tuple[Obstacle, ...]
    extra_points: FloatArray = field(default_factory=lambda: np.empty((0, 2)))

    @classmethod
    def from_obstacles(
        cls, obstacles: tuple[Obstacle, ...], bounds: tuple[float, float, float, float], resolution: float = 0.05
    ) -> KnownMap:
        """Rasterise the floor footprints of ``obstacles`` over ``bounds`` (x_min, y_min, x_max, y_max): a cell
        is occupied when its centre lies less than half a cell from a footprint. Each obstacle only visits the
        cells of its bounding box."""
        x0, y0, x1, y1 = bounds
        width = int(np.ceil((x1 - x0) / resolution))
        height = int(np.ceil((y1 - y0) / resolution))
        grid = np.zeros((height, width), dtype=np.uint8)
        half_cell = resolution / 2.0 - 1e-9  # a footprint edge on a cell boundary does not spill over
        for obstacle in obstacles:
            outline = obstacle.outline()
            lo = np.floor((outline.min(axis=0) - (x0, y0)) / resolution).astype(int) - 1
            hi = np.ceil((outline.max(axis=0) - (x0, y0)) / resolution).astype(int) + 1
            j0, i0 = np.maximum(lo, 0)
            j1, i1 = np.minimum(hi, (width, height))
            if j0 >= j1 or i0 >= i1:
                continue
            origin = (x0 + j0 * resolution, y0 + i0 * resolution)
            inside = obstacle.contains(_cell_centres(j1 - j0, i1 - i0, resolution, origin), margin=half_cell)
            window = grid[i0:i1, j0:j1]
            window[inside.reshape(window.shape)] = OCCUPIED
        return cls(grid, resolution, (x0, y0), tuple(obstacles))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        h, w = self.grid.shape
        return (self.origin[0], self.origin[1], self.origin[0] + w * self.resolution, self.origin[1] + h * self.resolution)

    def cell_of(self, points: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) indices of (N, 2) map points; points outside the grid get -1."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        j = np.floor((pts[:, 0] - self.origin[0]) / self.resolution).astype(int)
        i = np.floor((pts[:, 1] - self.origin[1]) / self.resolution).astype(int)
        outside = (i < 0) | (j < 0) | (i >= self.grid.shape[0]) | (j >= self.grid.shape[1])
        i[outside] = -1
        j[outside] = -1
        return i, j

    def occupied(self, points: FloatArray) -> np.ndarray:
        """True where a map point falls in an occupied cell or outside the map."""
        i, j = self.cell_of(points)
        inside = i >= 0
        out = np.ones(len(i), dtype=bool)
        out[inside] = self.grid[i[inside], j[inside]] >= OCCUPIED
        return out

    def outline_points(self, spacing: float) -> FloatArray:
        """Points (N, 2) in ``map`` at most ``spacing`` (m) apart along the floor outline of every obstacle
        on the map, corners included."""
        pieces = [np.empty((0, 2))]
        for obstacle in self.obstacles:
            corners = obstacle.outline()
            ends = np.roll(corners, -1, axis=0)
            for a, b in zip(corners, ends):
                count = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
                pieces.append(a + np.linspace(0.0, 1.0, count, endpoint=False)[:, None] * (b - a))
        return np.vstack(pieces)

    def with_points(self, points: FloatArray) -> KnownMap:
        """This map with sensed obstacle points (N, 2, map frame) marked occupied, for replanning."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        grid = self.grid.copy()
        i, j = self.cell_of(pts)
        inside = i >= 0
        grid[i[inside], j[inside]] = OCCUPIED
        return KnownMap(grid, self.resolution, self.origin, self.obstacles, np.vstack([self.extra_points, pts[inside]]))


def _cell_centres(width: int, height: int, resolution: float, origin: tuple[float, float]) -> FloatArray:
    jj, ii = np.meshgrid(np.arange(width), np.arange(height))
    return np.column_stack(
        [origin[0] + (jj.ravel() + 0.5) * resolution, origin[1] + (ii.ravel() + 0.5) * resolution]
    )
