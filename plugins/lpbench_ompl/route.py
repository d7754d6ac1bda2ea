"""The route a diff-drive path follows: the cheapest way over the known map's distance transform under a
cost that grows near obstacles, pulled straight where that does not cost more.

Each metre driven at distance ``d`` (m) from the nearest obstacle costs ``1 + cost_travel_multiplier *
exp(-cost_scaling_factor * (d - r))`` within ``inflation_radius`` of it and 1 beyond, ``r`` being the
grown footprint's inscribed radius: nav2's inflation layer and Smac 2D's travel cost, with the robot's own
radius. Nearer than ``r`` less a cell diagonal no pose of the footprint is free
(:class:`~lpbench_ompl.collision.PoseChecker`'s sure-collision bound), so driving there costs ``inf`` and
no route means no path. The cheapest route through a door or a passage runs along its middle, as far
from the walls as it can, and round obstacles on the side that is shorter in that cost.

Dijkstra's search (:func:`~lpbench_ompl.grid.cheapest_route`) finds it on the grid's cells, costing the
footprint's centre; straight shortcuts and a pattern search over its vertices
(:mod:`~lpbench_ompl.straightening`) then take the grid's zigzags out under the same cost taken at the
footprint's :func:`axis` discs, measured from the points themselves
(:meth:`~lpbench_ompl.grid.ClearanceGrid.distance_at`). Frames: ``map``; lengths in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.geometry import FloatArray, Footprint, Pose2D

from .grid import ClearanceGrid, cheapest_route
from .straightening import PathCost, relaxed, straightened

LARGEST_MOVE = 0.4
"""First step (m) of the pattern search over the route's vertices."""
SMALLEST_MOVE = 0.005
"""Step (m) below which the pattern search stops moving a vertex."""


@dataclass(frozen=True)
class Inflation:
    """How driving near obstacles costs: nav2's ``inflation_radius`` (m) and ``cost_scaling_factor`` (1/m),
    and Smac 2D's ``cost_travel_multiplier``."""

    inflation_radius: float
    cost_scaling_factor: float
    cost_travel_multiplier: float

    def rate(self, distance: FloatArray, inscribed: float, diagonal: float) -> FloatArray:
        """Cost per metre driven at ``distance`` (m) from the nearest obstacle by a body of ``inscribed``
        radius (m): ``inf`` nearer than ``inscribed - diagonal`` (m)."""
        d = np.asarray(distance, dtype=float)
        added = self.cost_travel_multiplier * np.exp(-self.cost_scaling_factor * (d - inscribed))
        rate = 1.0 + np.where(d <= self.inflation_radius, added, 0.0)
        return np.where(d >= inscribed - diagonal, rate, np.inf)


def axis(body: Footprint) -> FloatArray:
    """Offsets (m, along ``base_link`` x) of the centres of the discs of the inscribed radius inside the
    body along its x axis: the rearmost, the origin and the foremost (one, the origin, for a round body)."""
    v, w = body.vertices, np.roll(body.vertices, -1, axis=0)
    edge = w - v
    normal = np.column_stack([edge[:, 1], -edge[:, 0]]) / np.hypot(*edge.T)[:, None]  # outwards (CCW outline)
    room = np.einsum("kd,kd->k", v, normal) - body.inscribed_radius  # normal . (x, 0) may not exceed this
    ahead, behind = normal[:, 0] > 1e-9, normal[:, 0] < -1e-9
    front = float((room[ahead] / normal[ahead, 0]).min()) if ahead.any() else 0.0
    rear = float((room[behind] / normal[behind, 0]).max()) if behind.any() else 0.0
    return np.unique(np.round([rear, 0.0, front], 9))


def route_costs(grid: ClearanceGrid, inflation: Inflation, body: Footprint) -> tuple[FloatArray, PathCost]:
    """What driving costs ``body`` (the grown footprint): per metre in each cell of ``grid`` for its centre,
    for Dijkstra's search, and along polylines, where each sample costs at the nearest of the body's
    :func:`axis` discs, headed along its segment, so that a long body crosses a door square to it and
    turns clear of its jambs."""
    diagonal = math.sqrt(2.0) * grid.resolution
    inscribed = body.inscribed_radius
    offsets = axis(body)

    def rate(xy: FloatArray, heading: FloatArray) -> FloatArray:
        discs = xy[None, :, :] + offsets[:, None, None] * heading[None, :, :]
        nearest = grid.distance_at(discs.reshape(-1, 2)).reshape(len(offsets), -1).min(axis=0)
        return inflation.rate(nearest, inscribed, diagonal)

    return inflation.rate(grid.distance, inscribed, diagonal), PathCost(rate, grid.resolution)


def route(grid: ClearanceGrid, cells: FloatArray, cost: PathCost, start: Pose2D, goal: Pose2D) -> FloatArray | None:
    """Vertices (K, 2) of the route from ``start`` to ``goal`` under the costs of :func:`route_costs`, the
    ends included; ``None`` when the map leaves no way."""
    chain = cheapest_route(grid, cells, np.array([start.x, start.y]), np.array([goal.x, goal.y]))
    return None if chain is None else relaxed(cost, straightened(cost, chain), LARGEST_MOVE, SMALLEST_MOVE)
