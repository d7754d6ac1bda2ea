"""Where this robot can be on a known map: the cells its inscribed disc may take, the shortest route over
them, and whether its whole footprint can get from a start pose to a goal pose.

Grids are row-major, row ``i`` along y and column ``j`` along x, cell ``(i, j)`` the square whose
lower-left corner is ``origin + (j, i) * resolution`` (m, ``map``), as :class:`~lpbench_core.maps.KnownMap`
holds them; ``occupied`` is True for the cells of mapped obstacles. Everything beyond the grid counts as
occupied.

- **Disc space** (:class:`CSpace`): a cell is free when its centre is farther than ``inflation`` =
  the footprint's inscribed radius plus ``margin`` (0.05 m) from every occupied cell centre, as
  ``docs/worlds.md`` defines ``route_length``. :meth:`CSpace.route` is the shortest chain of 8-connected
  free cells (steps of one cell or one cell diagonal) between the cells of two points: ``route_length``.
- **Footprint space** (:func:`footprint_reachable`): configurations ``(x, y, yaw)`` at every cell centre
  and at ``headings`` evenly spaced headings (48: 7.5 degrees apart). One is free when no occupied cell
  centre lies inside the footprint grown by ``margin`` along its edge normals. A start and a goal are
  joined when a chain of free configurations, each one cell or one heading step from the next, links
  theirs. Between such neighbours no point of the MiR100's footprint moves more than 0.05 m (a cell) or
  0.07 m (a heading step, at its corners 0.537 m from the centre), so halfway each point is within
  0.035 m of where it is at one of them: the margin stands for the motion between them. A differential
  drive that turns on the spot and reverses is small-time locally controllable, so it can follow any
  such chain (Laumond et al., 1994): a joined start and goal have a collision-free route *for the
  footprint*, turns included, not only for its inscribed disc.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np
from numpy.typing import NDArray
from scipy import fft, ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from lpbench_core.geometry import FloatArray, Footprint, Pose2D
from lpbench_core.maps import OCCUPIED, KnownMap
from lpbench_core.worlds import Obstacle

BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]

RESOLUTION = 0.05
"""Cell size (m) of the grids routes are searched on (``docs/worlds.md``'s ``route_length``)."""
MARGIN = 0.05
"""Clearance (m) added to the footprint, and to its inscribed radius, when routes are searched."""
HEADINGS = 48
"""Headings the footprint space samples (7.5 degrees apart)."""
ROOM = 0.05
"""Room (m) to manoeuvre that a generated task's footprint check adds to the margin: a passage the
footprint only just fits at the sampled headings is one a sampling planner rarely finds its way through."""

_STEPS = ((0, 1), (1, 0), (1, 1), (1, -1))
"""Half of the eight neighbour offsets (row, column); the graph is undirected."""


@dataclass(frozen=True)
class OccupancyGrid:
    """Occupied cells (True) over a rectangle of the ``map`` frame, cell size ``resolution`` (m)."""

    occupied: BoolArray
    resolution: float
    origin: tuple[float, float]

    @classmethod
    def of_known_map(cls, known: KnownMap) -> OccupancyGrid:
        return cls(known.grid >= OCCUPIED, known.resolution, known.origin)

    @classmethod
    def of_obstacles(cls, obstacles: Iterable[Obstacle], bounds: tuple[float, float, float, float],
                     resolution: float = RESOLUTION) -> OccupancyGrid:
        """The known map :class:`~lpbench_core.maps.KnownMap` rasterises from ``obstacles`` (all of them,
        mapped or not: pass the ones that should count)."""
        return cls.of_known_map(KnownMap.from_obstacles(tuple(obstacles), bounds, resolution))

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape  # type: ignore[return-value]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        rows, cols = self.shape
        x0, y0 = self.origin
        return (x0, y0, x0 + cols * self.resolution, y0 + rows * self.resolution)

    def with_obstacles(self, obstacles: Iterable[Obstacle]) -> OccupancyGrid:
        """This grid with ``obstacles`` rasterised onto it as well (mapped or not)."""
        extra = KnownMap.from_obstacles(tuple(obstacles), self.bounds, self.resolution).grid >= OCCUPIED
        return OccupancyGrid(self.occupied | extra[:self.shape[0], :self.shape[1]], self.resolution, self.origin)

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """(row, column) of the cell holding the point (m), or ``None`` off the grid."""
        i = math.floor((y - self.origin[1]) / self.resolution)
        j = math.floor((x - self.origin[0]) / self.resolution)
        rows, cols = self.shape
        return (i, j) if 0 <= i < rows and 0 <= j < cols else None

    def centres(self, cells: IntArray) -> FloatArray:
        """Map positions (K, 2) of the centres of (K, 2) cells (row, column)."""
        cells = np.asarray(cells).reshape(-1, 2)
        return np.column_stack([self.origin[0] + (cells[:, 1] + 0.5) * self.resolution,
                                self.origin[1] + (cells[:, 0] + 0.5) * self.resolution])

    def padded(self) -> BoolArray:
        """``occupied`` with a ring of occupied cells around it (beyond the grid is occupied)."""
        return np.pad(self.occupied, 1, constant_values=True)


@dataclass(frozen=True)
class Route:
    """A chain of 8-connected free cells: ``cells`` (K, 2) row and column, ``points`` (K, 2) their centres
    (m, ``map``) and ``length`` (m), the sum of its steps."""

    cells: IntArray
    points: FloatArray
    length: float

    def within(self, region: tuple[float, float, float, float]) -> Route:
        """The part of the route from its first to its last point inside ``region`` (x_min, y_min, x_max,
        y_max; m), or the whole route when no point is."""
        x0, y0, x1, y1 = region
        inside = np.flatnonzero((self.points[:, 0] >= x0) & (self.points[:, 0] <= x1)
                                & (self.points[:, 1] >= y0) & (self.points[:, 1] <= y1))
        if len(inside) == 0:
            return self
        a, b = int(inside[0]), int(inside[-1]) + 1
        steps = np.linalg.norm(np.diff(self.points[a:b], axis=0), axis=1)
        return Route(self.cells[a:b], self.points[a:b], float(steps.sum()))


@dataclass(frozen=True)
class CSpace:
    """The cells the footprint's inscribed disc, grown by a margin, may take: ``free`` (True) where the
    cell centre is farther than ``inflation`` (m) from every occupied cell centre and from the grid's edge
    beyond its last cells."""

    grid: OccupancyGrid
    inflation: float
    free: BoolArray

    @classmethod
    def of(cls, grid: OccupancyGrid, footprint: Footprint, margin: float = MARGIN) -> CSpace:
        inflation = footprint.inscribed_radius + margin
        distance = ndimage.distance_transform_edt(~grid.padded())[1:-1, 1:-1] * grid.resolution
        return cls(grid, inflation, distance > inflation)

    def joined(self, start: tuple[float, float], goal: tuple[float, float]) -> bool:
        """Whether the cells of ``start`` and ``goal`` (x, y in m) are free and 8-connected through free
        cells (so :meth:`route` finds a route)."""
        ends = [self.grid.cell_of(*start), self.grid.cell_of(*goal)]
        if any(e is None or not self.free[e] for e in ends):
            return False
        labels, _ = ndimage.label(self.free, structure=np.ones((3, 3), dtype=bool))
        return bool(labels[ends[0]] == labels[ends[1]])  # type: ignore[index]

    def route(self, start: tuple[float, float], goal: tuple[float, float]) -> Route | None:
        """The shortest chain of free cells from the cell of ``start`` to that of ``goal`` (x, y in m), or
        ``None`` when either cell is not free or none joins them. Dijkstra's search: one map, one route."""
        ends = [self.grid.cell_of(*start), self.grid.cell_of(*goal)]
        if any(e is None or not self.free[e] for e in ends):
            return None
        if not self.joined(start, goal):
            return None
        rows, cols = self.free.shape
        index = np.full(self.free.shape, -1, dtype=np.int64)
        nodes = np.flatnonzero(self.free.ravel())
        index.ravel()[nodes] = np.arange(len(nodes))
        sources, targets, weights = [], [], []
        for di, dj in _STEPS:
            a = (slice(0, rows - di), slice(max(0, -dj), cols - max(0, dj)))
            b = (slice(di, rows), slice(max(0, dj), cols - max(0, -dj)))
            both = self.free[a] & self.free[b]
            sources.append(index[a][both])
            targets.append(index[b][both])
            weights.append(np.full(int(both.sum()), math.hypot(di, dj)))
        graph = sparse.coo_matrix((np.concatenate(weights), (np.concatenate(sources), np.concatenate(targets))),
                                  shape=(len(nodes), len(nodes))).tocsr()
        first, last = (int(index[e]) for e in ends)  # type: ignore[index]
        distance, previous = dijkstra(graph, directed=False, indices=first, return_predecessors=True)
        if not np.isfinite(distance[last]):
            return None
        chain = [last]
        while chain[-1] != first:
            chain.append(int(previous[chain[-1]]))
        flat = nodes[np.array(chain[::-1])]
        cells = np.column_stack(np.divmod(flat, cols)).astype(np.intp)
        return Route(cells, self.grid.centres(cells), float(distance[last]) * self.grid.resolution)


def grown(footprint: Footprint, margin: float) -> Footprint:
    """The convex footprint with every edge moved outwards by ``margin`` (m): sharp corners, so it holds
    the footprint's Minkowski sum with a disc of radius ``margin``."""
    v = footprint.vertices
    edges = np.roll(v, -1, axis=0) - v
    normals = np.column_stack([edges[:, 1], -edges[:, 0]]) / np.linalg.norm(edges, axis=1)[:, None]
    offsets = np.einsum("kd,kd->k", v, normals) + margin  # each edge's line: normal . p = offset
    before = np.arange(len(v)) - 1  # the edge ending at vertex k
    a = np.stack([normals[before], normals], axis=1)
    b = np.stack([offsets[before], offsets], axis=1)
    return Footprint(np.linalg.solve(a, b[..., None])[..., 0])


def footprint_masks(footprint: Footprint, resolution: float, headings: int = HEADINGS,
                    margin: float = MARGIN) -> tuple[BoolArray, int]:
    """Per heading ``k`` (yaw ``2 pi k / headings``), the cell offsets whose centres lie inside the footprint
    grown by ``margin`` at that heading: (headings, 2R + 1, 2R + 1) with offset (di, dj) at [k, R + di,
    R + dj]; and R."""
    body = grown(footprint, margin)
    reach = math.ceil(float(np.linalg.norm(body.vertices, axis=1).max()) / resolution) + 1
    steps = np.arange(-reach, reach + 1)
    dj, di = np.meshgrid(steps, steps)
    offsets = np.column_stack([dj.ravel(), di.ravel()]) * resolution
    masks = np.empty((headings, 2 * reach + 1, 2 * reach + 1), dtype=bool)
    for k in range(headings):
        yaw = 2.0 * math.pi * k / headings
        c, s = math.cos(yaw), math.sin(yaw)
        local = offsets @ np.array([[c, -s], [s, c]])  # rotated by -yaw into base_link
        masks[k] = body.contains(local).reshape(dj.shape)
    return masks, reach


@functools.lru_cache(maxsize=4)
def _kernels(vertices: tuple[float, ...], resolution: float, headings: int, margin: float,
             shape: tuple[int, int]) -> tuple[NDArray[np.complex64], int, tuple[int, int]]:
    """The spectra of the flipped :func:`footprint_masks` for grids of ``shape`` (padded), the masks'
    reach, and the transform's shape: the same for every world of one size, so computed once."""
    masks, reach = footprint_masks(Footprint(np.array(vertices).reshape(-1, 2)), resolution, headings, margin)
    size = tuple(fft.next_fast_len(n + 2 * reach, real=True) for n in shape)
    spectra = fft.rfft2(masks[:, ::-1, ::-1].astype(np.float32), size, axes=(1, 2))
    return spectra, reach, size  # type: ignore[return-value]


def footprint_free(grid: OccupancyGrid, footprint: Footprint, headings: int = HEADINGS,
                   margin: float = MARGIN) -> BoolArray:
    """(headings, rows, columns): whether the footprint grown by ``margin`` at heading ``k`` centred on
    cell ``(i, j)`` holds no occupied cell centre (nor any beyond the grid's edge)."""
    occupied = grid.padded().astype(np.float32)
    spectra, reach, size = _kernels(tuple(footprint.vertices.ravel().tolist()), grid.resolution, headings, margin,
                                    occupied.shape)
    spectrum = fft.rfft2(occupied, size)
    rows, cols = grid.shape
    free = np.empty((headings, rows, cols), dtype=bool)
    half = headings // 2 if headings % 2 == 0 and symmetric(footprint) else headings
    for k in range(half):  # a footprint the same turned half round is free at k and k + half alike
        # hits[c] = sum over offsets o of occupied[c + o] * mask[o]: a convolution with the flipped mask
        hits = fft.irfft2(spectrum * spectra[k], size)
        free[k] = hits[reach + 1:reach + 1 + rows, reach + 1:reach + 1 + cols] < 0.5
    if half < headings:
        free[half:] = free[:half]
    return free


def symmetric(footprint: Footprint) -> bool:
    """Whether the footprint is the same turned half round (a rectangle centred on ``base_link``)."""
    v = np.round(footprint.vertices, 9)
    return {tuple(p) for p in v.tolist()} == {tuple(p) for p in (-v + 0.0).tolist()}


def heading_index(yaw: float, headings: int = HEADINGS) -> int:
    """The sampled heading nearest ``yaw`` (rad)."""
    return int(round(yaw / (2.0 * math.pi / headings))) % headings


def footprint_joined(free: BoolArray, first: tuple[int, int, int], second: tuple[int, int, int]) -> bool:
    """Whether configurations ``first`` and ``second`` (heading, row, column) are free and joined by a chain
    of free configurations, each one cell or one heading step from the next, headings wrapping round."""
    if not (free[first] and free[second]):
        return False
    headings = free.shape[0]
    labels, _ = ndimage.label(np.concatenate([free, free[:1]]), structure=ndimage.generate_binary_structure(3, 1))
    a, b = int(labels[first]), int(labels[second])
    if a == b:
        return True
    # heading 0 and heading `headings` are the same configurations: join the labels they carry
    bottom, top = labels[0], labels[headings]
    both = bottom > 0
    span = np.int64(labels.max()) + 1
    pairs = np.unique(bottom[both].astype(np.int64) * span + top[both])
    parent: dict[int, int] = {}

    def root(x: int) -> int:
        while parent.get(x, x) != x:
            x = parent[x]
        return x

    for p, q in zip((pairs // span).tolist(), (pairs % span).tolist()):
        rp, rq = root(p), root(q)
        if rp != rq:
            parent[max(rp, rq)] = min(rp, rq)
    return root(a) == root(b)


def footprint_reachable(grid: OccupancyGrid, footprint: Footprint, start: Pose2D, goal: Pose2D,
                        headings: int = HEADINGS, margin: float = MARGIN) -> bool:
    """Whether the footprint can get from ``start`` to ``goal`` (poses in ``map``) among the occupied
    cells: both configurations free and joined (see the module docstring)."""
    ends = [grid.cell_of(start.x, start.y), grid.cell_of(goal.x, goal.y)]
    if any(e is None for e in ends):
        return False
    free = footprint_free(grid, footprint, headings, margin)
    first = (heading_index(start.yaw, headings), *ends[0])
    second = (heading_index(goal.yaw, headings), *ends[1])
    half = headings // 2
    if (headings % 2 == 0 and symmetric(footprint) and free[(slice(None), *ends[0])].all()
            and free[(slice(None), *ends[1])].all()):
        # Headings k and k + half are alike, and the robot can turn on the spot at both ends: joined in
        # the half turn of headings (wrapping round) is joined in the whole turn.
        return footprint_joined(free[:half], (first[0] % half, *first[1:]), (second[0] % half, *second[1:]))
    return footprint_joined(free, first, second)  # type: ignore[arg-type]


def drivable(grid: OccupancyGrid, footprint: Footprint, start: Pose2D, goal: Pose2D, margin: float = MARGIN) -> bool:
    """Whether a generated task's footprint check passes: :func:`footprint_reachable` with the footprint
    grown by ``margin`` plus :data:`ROOM`."""
    return footprint_reachable(grid, footprint, start, goal, margin=margin + ROOM)
