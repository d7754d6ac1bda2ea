"""The known map's distance transform, and the cheapest route over its cells.

:class:`ClearanceGrid` holds, per cell of the known map's grid padded by a ring of occupied cells (the
map's edge), the distance (m) from the cell's centre to the nearest occupied cell centre. Routes run
over 8-connected cells under a cost rate per cell (cost per metre driven, ``inf`` where a cell may not be
entered); each step costs its length times the mean rate of its two cells. Coordinates are in ``map`` (m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from lpbench_core.geometry import FloatArray
from lpbench_core.maps import OCCUPIED, KnownMap

STEPS = np.array([(0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)])
"""(row, column) offsets to a cell's eight neighbours."""


@dataclass(frozen=True)
class ClearanceGrid:
    """Distance (m) from each cell centre to the nearest occupied one, and where that one is, on the known
    map's grid padded by a ring of occupied cells: index (i + 1, j + 1) is the map's cell (i, j)."""

    distance: FloatArray
    nearest: FloatArray
    """(2, rows * columns): map x and y (m) of the centre of each cell's nearest occupied cell, row by row."""
    corner: tuple[float, float]
    """Map position (m) of the padded grid's lower-left corner."""
    resolution: float

    @classmethod
    def of(cls, known_map: KnownMap) -> ClearanceGrid:
        occupied = np.pad(known_map.grid >= OCCUPIED, 1, constant_values=True)
        distance, (rows, cols) = distance_transform_edt(~occupied, return_indices=True)
        r = known_map.resolution
        corner = (known_map.origin[0] - r, known_map.origin[1] - r)
        nearest = np.stack([corner[0] + (cols.ravel() + 0.5) * r, corner[1] + (rows.ravel() + 0.5) * r])
        return cls(distance * r, nearest, corner, r)

    def cells(self, xy: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) of the cells holding the (..., 2) points, clipped to the grid."""
        xy = np.asarray(xy, dtype=float)
        rows, cols = self.distance.shape
        i = np.clip(np.floor((xy[..., 1] - self.corner[1]) / self.resolution).astype(np.intp), 0, rows - 1)
        j = np.clip(np.floor((xy[..., 0] - self.corner[0]) / self.resolution).astype(np.intp), 0, cols - 1)
        return i, j

    def centres(self, i: np.ndarray, j: np.ndarray) -> FloatArray:
        """Map positions (K, 2) of the centres of cells (row ``i``, column ``j``)."""
        return np.column_stack([self.corner[0] + (np.asarray(j) + 0.5) * self.resolution,
                                self.corner[1] + (np.asarray(i) + 0.5) * self.resolution])

    def at(self, xy: FloatArray) -> FloatArray:
        """Distance (m) of the cell holding each (..., 2) point."""
        return self.distance[self.cells(xy)]

    def distance_at(self, xy: FloatArray) -> FloatArray:
        """Distance (m) from each of the (N, 2) points itself to the nearest of the occupied cell centres
        nearest to the four cell centres around it: continuous across cells, and peaked midway between
        obstacles where cell distances are level over a cell."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        rows, cols = self.distance.shape
        i = np.clip(((xy[:, 1] - self.corner[1]) / self.resolution - 0.5).astype(np.intp), 0, rows - 2)
        j = np.clip(((xy[:, 0] - self.corner[0]) / self.resolution - 0.5).astype(np.intp), 0, cols - 2)
        around = (i * cols + j)[:, None] + np.array([0, 1, cols, cols + 1])
        dx = self.nearest[0][around] - xy[:, 0:1]
        dy = self.nearest[1][around] - xy[:, 1:2]
        squared = dx * dx + dy * dy
        return np.sqrt(np.minimum(np.minimum(squared[:, 0], squared[:, 1]), np.minimum(squared[:, 2], squared[:, 3])))


def cheapest_route(grid: ClearanceGrid, rate: FloatArray, start: FloatArray, goal: FloatArray) -> FloatArray | None:
    """Centres (K, 2) of the cheapest chain of cells from the one holding ``start`` to the one holding
    ``goal`` (x, y each; m), with ``start`` and ``goal`` themselves as its ends, under the cost ``rate``
    per metre in each cell (shaped as ``grid.distance``); ``None`` when no chain joins them, or either end's
    cell may not be entered. Dijkstra's search, so one map gives one route, in any process."""
    rows, cols = rate.shape
    flat_rate = rate.ravel()
    ends = np.ravel_multi_index(grid.cells(np.array([start, goal])), rate.shape)
    open_ = np.isfinite(flat_rate)
    if not open_[ends].all():
        return None
    nodes = np.flatnonzero(open_).astype(np.int32)
    node_of = np.full(rows * cols, -1, dtype=np.int32)
    node_of[nodes] = np.arange(len(nodes), dtype=np.int32)
    # The padded ring is closed, so the neighbours of an open cell are all on the grid. A diagonal step
    # also needs both cells beside it open: no straight line between a route's cell centres then
    # touches a closed cell.
    neighbour = nodes[:, None] + (STEPS[:, 0] * cols + STEPS[:, 1]).astype(np.int32)
    linked = (open_[neighbour] & open_[nodes[:, None] + (STEPS[:, 0] * cols).astype(np.int32)]
              & open_[nodes[:, None] + STEPS[:, 1].astype(np.int32)])
    weight = (0.5 * grid.resolution * np.hypot(*STEPS.T)) * (flat_rate[nodes][:, None] + flat_rate[neighbour])
    edges = np.zeros(len(nodes) + 1, dtype=np.int32)
    np.cumsum(linked.sum(axis=1), out=edges[1:])
    graph = csr_matrix((weight[linked], node_of[neighbour[linked]], edges), shape=(len(nodes), len(nodes)))
    first, last = node_of[ends]
    _, previous = dijkstra(graph, indices=first, return_predecessors=True)
    if previous[last] < 0 and first != last:
        return None
    chain = [last]
    while chain[-1] != first:
        chain.append(previous[chain[-1]])
    i, j = np.unravel_index(nodes[np.array(chain[::-1])], rate.shape)
    route = grid.centres(i, j) if len(chain) > 1 else np.empty((2, 2))  # both ends in one cell
    route[0], route[-1] = start, goal
    return route

