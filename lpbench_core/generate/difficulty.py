"""BARN's difficulty measures of a world for a robot (Perille, Truong, Xiao, Stone: "Benchmarking Metric
Ground Navigation", IEEE SSRR 2020), computed along a route on the robot's configuration space.

The measures follow BARN's published implementation (``dperille/jackal-map-creation``,
``difficulty_quant.py``): each is taken at every cell of the route and averaged over the route's cells
(tortuosity is of the route as a whole). BARN counts in cells of its 0.15 m grid; here lengths are in
metres (cells times the resolution). The grid is a configuration space (:class:`~.cspace.CSpace`:
``free`` cells are where the footprint's inscribed disc, grown by the margin, fits), rows along y and
columns along x; beyond the grid counts as occupied. ``docs/generated_worlds.md`` has the formulas.

- ``distance_to_closest_obstacle`` (m): the Euclidean distance from the cell's centre to the nearest
  occupied cell's centre.
- ``average_visibility`` (m): the mean, over the eight compass and diagonal directions, of the length of
  the run of free cells that starts at the cell and goes on until an occupied cell, each cell counting
  its step (one cell, or a cell diagonal).
- ``dispersion`` (count): of 16 rays (the eight above and the eight between them, slope 1/2 and 2) cast
  from the cell out to ``dispersion_radius``, how often one ray meets an occupied cell and the next,
  going round, does not, or the other way round.
- ``characteristic_dimension`` (m): the smallest, over four axes (x, y and the two diagonals), of the
  length of free cells on both sides of the cell along the axis, the cell itself left out.
- ``tortuosity`` (1): the route's length over the straight distance between its ends.
- ``route_length`` (m): the route's length.

Where this differs from BARN's code, and why: BARN lists its 16 dispersion rays out of angular order in
the third quadrant (slopes 2 and 1/2 swapped), which can count changes that are not there; here they go round in order.
BARN's rays stop at its grid's edge as if they saw free space beyond it (its side rows are walls, so
only the open ends are affected); here beyond the grid is occupied, as the world's walls are.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Mapping

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from lpbench_core.errors import UserError
from lpbench_core.geometry import Footprint
from lpbench_core.worlds import World

from .cspace import MARGIN, RESOLUTION, CSpace, OccupancyGrid, Route

BoolArray = NDArray[np.bool_]

COMPASS = ((0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1))
"""(row, column) steps of the eight visibility rays: along x, then counter-clockwise every 45 degrees."""
AXES = ((0, 1), (1, 1), (1, 0), (1, -1))
"""The four axes of the characteristic dimension (row, column): x, the diagonal, y, the other diagonal."""
DISPERSION_RAYS = tuple(sorted(
    [(0, 1), (1, 2), (1, 1), (2, 1), (1, 0), (2, -1), (1, -1), (1, -2),
     (0, -1), (-1, -2), (-1, -1), (-2, -1), (-1, 0), (-2, 1), (-1, 1), (-1, 2)],
    key=lambda s: math.atan2(s[0], s[1]) % (2.0 * math.pi)))
"""(row, column) steps of the 16 dispersion rays in counter-clockwise order from +x (BARN's set)."""
BARN_DISPERSION_CELLS = 3
"""BARN's dispersion radius: three of its cells."""



@dataclass(frozen=True)
class Difficulty:
    """BARN's five measures and the route's length (units in :data:`~lpbench_core.world_measures.UNITS`);
    larger is harder for dispersion and tortuosity, smaller is harder for the distance, visibility and
    characteristic dimension."""

    distance_to_closest_obstacle: float
    average_visibility: float
    dispersion: float
    characteristic_dimension: float
    tortuosity: float
    route_length: float

    def as_dict(self) -> dict[str, float]:
        """The measures by name, in :data:`~lpbench_core.world_measures.NAMES` order."""
        return {name: float(value) for name, value in asdict(self).items()}


def run_lengths(free: BoolArray, cells: NDArray[np.intp], step: tuple[int, int]) -> NDArray[np.int_]:
    """For each (K, 2) cell (row, column), how many cells of the run of free cells that starts with it and
    goes on by ``step`` (row, column) it has: 0 for an occupied cell; the run ends at the grid's edge."""
    rows, cols = free.shape
    at = np.asarray(cells, dtype=np.intp).reshape(-1, 2).copy()
    count = np.zeros(len(at), dtype=np.int_)
    going = np.ones(len(at), dtype=bool)
    while going.any():
        inside = (at[:, 0] >= 0) & (at[:, 0] < rows) & (at[:, 1] >= 0) & (at[:, 1] < cols)
        going &= inside
        going[going] = free[at[going, 0], at[going, 1]]
        count += going
        at += np.array(step)
    return count


def blocked_within(free: BoolArray, cells: NDArray[np.intp], step: tuple[int, int], steps: int) -> BoolArray:
    """Whether the ray from each cell by ``step`` meets an occupied cell (or leaves the grid) within
    ``steps`` steps, the cell itself left out."""
    rows, cols = free.shape
    hit = np.zeros(len(cells), dtype=bool)
    for n in range(1, steps + 1):
        i, j = cells[:, 0] + n * step[0], cells[:, 1] + n * step[1]
        inside = (i >= 0) & (i < rows) & (j >= 0) & (j < cols)
        hit |= ~inside
        hit[inside] |= ~free[i[inside], j[inside]]
    return hit


def distance_to_closest_obstacle(free: BoolArray, cells: NDArray[np.intp], resolution: float) -> float:
    """Mean over ``cells`` of the distance (m) from the cell centre to the nearest occupied cell centre."""
    distance = ndimage.distance_transform_edt(np.pad(free, 1, constant_values=False))[1:-1, 1:-1]
    return float(distance[cells[:, 0], cells[:, 1]].mean() * resolution)


def compass_runs(free: BoolArray, cells: NDArray[np.intp]) -> dict[tuple[int, int], NDArray[np.int_]]:
    """:func:`run_lengths` (cells) of ``cells`` along each of the eight :data:`COMPASS` steps."""
    return {s: run_lengths(free, cells, s) for s in COMPASS}


def average_visibility(free: BoolArray, cells: NDArray[np.intp], resolution: float,
                       runs: Mapping[tuple[int, int], NDArray[np.int_]] | None = None) -> float:
    """Mean over ``cells`` of the mean over the eight :data:`COMPASS` directions of the free run (m)."""
    runs = compass_runs(free, cells) if runs is None else runs
    lengths = np.stack([runs[s] * math.hypot(*s) for s in COMPASS])
    return float(lengths.mean(axis=0).mean() * resolution)


def dispersion(free: BoolArray, cells: NDArray[np.intp], resolution: float, radius: float) -> float:
    """Mean over ``cells`` of the number of changes between rays that meet an occupied cell within
    ``radius`` (m) and rays that do not, going round the 16 :data:`DISPERSION_RAYS`. A ray walks
    ``radius / resolution`` steps (rounded), or half as many (rounded up) for the rays between the
    diagonals, which BARN counts as two cells a step."""
    reach = max(1, round(radius / resolution))
    hits = np.stack([blocked_within(free, cells, s, math.ceil(reach / 2) if max(map(abs, s)) == 2 else reach)
                     for s in DISPERSION_RAYS])
    return float((hits != np.roll(hits, -1, axis=0)).sum(axis=0).mean())


def characteristic_dimension(free: BoolArray, cells: NDArray[np.intp], resolution: float,
                             runs: Mapping[tuple[int, int], NDArray[np.int_]] | None = None) -> float:
    """Mean over ``cells`` of the smallest, over the four :data:`AXES`, of the free length (m) on both
    sides of the cell along the axis, the cell itself left out."""
    runs = compass_runs(free, cells) if runs is None else runs
    widths = [np.maximum(runs[s] + runs[(-s[0], -s[1])] - 2, 0) * math.hypot(*s) for s in AXES]
    return float(np.min(np.stack(widths), axis=0).mean() * resolution)


def tortuosity(route: Route) -> float:
    """The route's length over the straight distance between its first and last cell centres (1); NaN
    when they are the same cell."""
    chord = float(np.linalg.norm(route.points[-1] - route.points[0]))
    return route.length / chord if chord > 0.0 else math.nan


def measures(space: CSpace, route: Route, dispersion_radius: float,
             region: tuple[float, float, float, float] | None = None) -> Difficulty:
    """The measures along ``route`` (cells of ``space``, which must be free) with dispersion rays of
    ``dispersion_radius`` (m); with ``region`` (x_min, y_min, x_max, y_max; m) along the part of the route
    from where it enters the region to where it last leaves it (:meth:`~.cspace.Route.within`).
    ``route_length`` is the whole route's."""
    part = route if region is None else route.within(region)
    free, cells, r = space.free, np.asarray(part.cells, dtype=np.intp), space.grid.resolution
    if not free[cells[:, 0], cells[:, 1]].all():
        raise ValueError("every cell of the route must be free")
    runs = compass_runs(free, cells)
    return Difficulty(
        distance_to_closest_obstacle=distance_to_closest_obstacle(free, cells, r),
        average_visibility=average_visibility(free, cells, r, runs),
        dispersion=dispersion(free, cells, r, dispersion_radius),
        characteristic_dimension=characteristic_dimension(free, cells, r, runs),
        tortuosity=tortuosity(part),
        route_length=route.length,
    )


def barn_cell(footprint: Footprint, margin: float = MARGIN) -> float:
    """The cell size (m) that scales BARN to ``footprint``: BARN's Jackal C-space is a square of five of
    its cells (0.75 m) that holds the Jackal at any heading; five of these cells span the footprint's
    circumscribed circle grown by ``margin``. On the millimetre: 0.235 m for the MiR100."""
    return round(2.0 * (footprint.circumscribed_radius + margin) / 5.0, 3)


def default_dispersion_radius(footprint: Footprint, margin: float = MARGIN) -> float:
    """BARN's dispersion radius, three of its cells, scaled to ``footprint`` (m): ``3 * barn_cell``."""
    return BARN_DISPERSION_CELLS * barn_cell(footprint, margin)


def world_difficulty(world: World, footprint: Footprint, task: str | None = None, variant: str = "static",
                     resolution: float = RESOLUTION, margin: float = MARGIN,
                     dispersion_radius: float | None = None) -> Difficulty:
    """The measures of a world's task on the known map of ``variant`` (its mapped obstacles), along the
    shortest route of the footprint's inscribed disc grown by ``margin``; a :class:`UserError` when the
    map leaves that disc no route."""
    chosen = world.task(task)
    grid = OccupancyGrid.of_obstacles(world.instance(variant).mapped_obstacles, world.bounds, resolution)
    space = CSpace.of(grid, footprint, margin)
    route = space.route((chosen.start.x, chosen.start.y), (chosen.goal.x, chosen.goal.y))
    if route is None:
        raise UserError(f"world {world.name!r}, task {chosen.name!r} ({variant}): the known map leaves the robot "
                        f"no route from start to goal")
    radius = default_dispersion_radius(footprint, margin) if dispersion_radius is None else dispersion_radius
    return measures(space, route, radius)
