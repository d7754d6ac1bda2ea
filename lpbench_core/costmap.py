"""The rolling local costmap the DWB and MPPI planners score against (as nav2_costmap_2d builds it, rebuilt
every cycle), with its ``local_costmap.*`` parameters.

The window is axis-aligned in ``map``, centred on the robot and snapped to the resolution. Row ``i``,
column ``j`` covers the square with lower-left corner ``origin + (j, i) * resolution`` (m). Layers:
the known map (static), the current laser scan (obstacle marking) and nav2-style inflation: lethal
254 at obstacles, 253 within the footprint's inscribed radius, then ``252 * exp(-cost_scaling_factor *
(d - inscribed_radius))`` out to ``inflation_radius``; cells off the known map are unknown (255).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import distance_transform_edt

from lpbench_core.errors import UserError
from lpbench_core.geometry import FloatArray, Footprint, Pose2D
from lpbench_core.maps import OCCUPIED, KnownMap

FREE_SPACE = 0
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255


@dataclass(frozen=True)
class CostmapSettings:
    """``local_costmap.*`` parameters: window size and resolution (m), footprint padding (m), inflation."""

    width: float
    height: float
    resolution: float
    footprint_padding: float
    inflation_radius: float
    cost_scaling_factor: float

    @classmethod
    def from_params(cls, params: Mapping[str, Any], planner: str = "local planner") -> CostmapSettings:
        """The ``local_costmap.*`` keys of a planner's merged ``params``; a :class:`UserError` names ``planner``."""
        settings = cls(
            width=float(params["local_costmap.width"]),
            height=float(params["local_costmap.height"]),
            resolution=float(params["local_costmap.resolution"]),
            footprint_padding=float(params["local_costmap.footprint_padding"]),
            inflation_radius=float(params["local_costmap.inflation_layer.inflation_radius"]),
            cost_scaling_factor=float(params["local_costmap.inflation_layer.cost_scaling_factor"]),
        )
        if min(settings.width, settings.height, settings.resolution) <= 0 or settings.inflation_radius < 0:
            raise UserError(f"{planner}: local_costmap width, height and resolution must be > 0, inflation_radius >= 0")
        return settings

    def padded(self, footprint: Footprint) -> Footprint:
        """The footprint grown by ``footprint_padding`` along x and y, as nav2 pads it."""
        v = footprint.vertices
        return Footprint(v + np.sign(v) * self.footprint_padding)


@dataclass(frozen=True)
class LocalCostmap:
    """One cycle's costmap: ``costs`` (uint8), ``clearance`` (m, from each cell centre to the nearest
    lethal cell centre, inf without any), ``reach`` (m, the clearance within which a cell costs anything)
    and ``unknown`` (cells off the known map)."""

    costs: NDArray[np.uint8]
    origin: tuple[float, float]
    resolution: float
    clearance: FloatArray
    reach: float
    unknown: NDArray[np.bool_]

    @classmethod
    def build(
        cls, settings: CostmapSettings, inscribed_radius: float, centre: Pose2D, known_map: KnownMap, scan: FloatArray
    ) -> LocalCostmap:
        """The window around ``centre`` from ``known_map`` and the scan points (N, 2, map frame)."""
        res = settings.resolution
        cols, rows = round(settings.width / res), round(settings.height / res)
        origin = (
            math.floor((centre.x - settings.width / 2) / res) * res,
            math.floor((centre.y - settings.height / 2) / res) * res,
        )
        xs = origin[0] + (np.arange(cols) + 0.5) * res
        ys = origin[1] + (np.arange(rows) + 0.5) * res
        static, unknown = _known_window(known_map, xs, ys)
        sensed = np.zeros((rows, cols), dtype=bool)
        j = np.floor((scan[:, 0] - origin[0]) / res).astype(int)
        i = np.floor((scan[:, 1] - origin[1]) / res).astype(int)
        inside = (i >= 0) & (j >= 0) & (i < rows) & (j < cols)
        sensed[i[inside], j[inside]] = True
        lethal = sensed | ((static >= OCCUPIED) & ~unknown)
        costs, clearance = _inflate(lethal, res, inscribed_radius, settings)
        costs[unknown & (costs < INSCRIBED_INFLATED_OBSTACLE)] = NO_INFORMATION
        return cls(costs, origin, res, clearance, _reach(settings), unknown)

    @property
    def shape(self) -> tuple[int, int]:
        return self.costs.shape  # type: ignore[return-value]

    def cells(self, xy: FloatArray) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.bool_]]:
        """Row and column (clipped into the grid) of points (..., 2) in ``map``, and whether each is on the grid."""
        j = np.floor((xy[..., 0] - self.origin[0]) / self.resolution).astype(np.intp)
        i = np.floor((xy[..., 1] - self.origin[1]) / self.resolution).astype(np.intp)
        rows, cols = self.shape
        # a negative index is a huge unsigned one: one comparison per axis checks both ends
        inside = (i.view(np.uintp) < rows) & (j.view(np.uintp) < cols)
        if inside.all():  # nothing to clip
            return i, j, inside
        return _clamp(i, rows), _clamp(j, cols), inside

    def contains(self, extent: FloatArray) -> NDArray[np.bool_]:
        """Whether each (S, 4) box [x_min, y_min, x_max, y_max] (m) lies on the grid."""
        rows, cols = self.shape
        x1, y1 = self.origin[0] + cols * self.resolution, self.origin[1] + rows * self.resolution
        return (
            (extent[:, 0] >= self.origin[0])
            & (extent[:, 1] >= self.origin[1])
            & (extent[:, 2] < x1)
            & (extent[:, 3] < y1)
        )

    def lookup(self, grid: NDArray[Any], xy: FloatArray) -> tuple[NDArray[Any], NDArray[np.bool_]]:
        """Values of a grid shaped like this costmap at points (..., 2), and which points are on the grid."""
        i, j, inside = self.cells(xy)
        return grid[i, j], inside


def _clamp(index: NDArray[np.intp], size: int) -> NDArray[np.intp]:
    """``index`` clipped into [0, size - 1], in place (np.clip's result, without its overhead on small arrays)."""
    if not np.ndim(index):
        return np.intp(min(max(index, 0), size - 1))
    np.maximum(index, 0, out=index)
    return np.minimum(index, size - 1, out=index)


def _known_window(known_map: KnownMap, xs: FloatArray, ys: FloatArray) -> tuple[NDArray[Any], NDArray[np.bool_]]:
    """The known map's cells under the window's cell centres ``xs`` (columns) and ``ys`` (rows) (m, map),
    and which centres are off it. A window wholly on the map is a slice of it (the centres ascend, so
    their cells are consecutive when the first and last are ``len - 1`` apart)."""
    kj = np.floor((xs - known_map.origin[0]) / known_map.resolution).astype(int)
    ki = np.floor((ys - known_map.origin[1]) / known_map.resolution).astype(int)
    height, width = known_map.grid.shape
    if len(ki) and len(kj):
        i0, i1, j0, j1 = int(ki[0]), int(ki[-1]), int(kj[0]), int(kj[-1])
        if i1 - i0 == len(ki) - 1 and j1 - j0 == len(kj) - 1 and min(i0, j0) >= 0 and i1 < height and j1 < width:
            return known_map.grid[i0 : i1 + 1, j0 : j1 + 1], np.zeros((len(ki), len(kj)), dtype=bool)
    off = ~(((ki >= 0) & (ki < height))[:, None] & ((kj >= 0) & (kj < width))[None, :])
    return known_map.grid[np.ix_(_clamp(ki, height), _clamp(kj, width))], off


def _reach(settings: CostmapSettings) -> float:
    """The inflation radius (m) rounded up to whole cells, as nav2 inflates."""
    return math.ceil(settings.inflation_radius / settings.resolution) * settings.resolution + 1e-9


def _inflate(
    lethal: NDArray[np.bool_], res: float, inscribed_radius: float, settings: CostmapSettings
) -> tuple[NDArray[np.uint8], FloatArray]:
    """Inflation costs and the clearance field (m) of a lethal-cell mask."""
    if not lethal.any():
        return np.zeros(lethal.shape, dtype=np.uint8), np.full(lethal.shape, np.inf)
    distance = distance_transform_edt(~lethal) * res
    beyond = np.maximum(distance - inscribed_radius, 0.0)
    decay = (INSCRIBED_INFLATED_OBSTACLE - 1) * np.exp(-settings.cost_scaling_factor * beyond)
    costs = np.where(distance <= _reach(settings), decay, FREE_SPACE).astype(np.uint8)
    costs[distance <= inscribed_radius] = INSCRIBED_INFLATED_OBSTACLE
    costs[lethal] = LETHAL_OBSTACLE
    return costs, distance
