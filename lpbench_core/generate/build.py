"""One generated world from a drawn layout: the route checks, the ``unmapped`` variant, the measures, the
validated world file; and the retries, each from its own seed, that make every world come out."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from lpbench_core.geometry import Footprint, Pose2D

from .cspace import MARGIN, RESOLUTION, CSpace, OccupancyGrid, drivable
from .difficulty import default_dispersion_radius, measures
from .layout import Layout
from .placement import heading_along, unmapped_obstacles, written_yaw
from .world import GeneratedWorld, validated

Maker = Callable[[np.random.Generator, Footprint, int, float], Layout | None]
"""A generator: (generator of draws, footprint, world index, margin) -> a layout, or ``None`` to draw
again."""

KIND_CODES = {"barn": 1, "office": 2, "warehouse": 3}
"""Each kind's fixed number in the seeds, so that adding a kind changes no other kind's worlds."""
MAX_ATTEMPTS = 200
"""Draws a world may take before the generator gives up (BARN's fullest fields need about a dozen)."""


def rng_for(seed: int, kind: str, index: int, attempt: int) -> np.random.Generator:
    """The draws of one attempt at world ``index`` of ``kind`` under ``seed``: numpy's PCG64 seeded with
    ``SeedSequence([seed, kind code, index, attempt])``, the same on every machine, independent of how
    many worlds are generated."""
    return np.random.default_rng(np.random.SeedSequence([seed, KIND_CODES[kind], index, attempt]))


def world_from_layout(layout: Layout, rng: np.random.Generator, name: str, kind: str, seed: int, index: int,
                      attempt: int, footprint: Footprint, margin: float = MARGIN,
                      resolution: float = RESOLUTION) -> GeneratedWorld | None:
    """The world of ``layout`` if its task has a route for the footprint and at least one unmapped obstacle
    fits on it, else ``None``: the disc route (:meth:`~.cspace.CSpace.route`) gives ``route_length`` and
    the measures, the footprint check (:func:`~.cspace.footprint_reachable`) the guarantee; the
    ``unmapped`` variant's obstacles are then drawn with ``rng``."""
    grid = OccupancyGrid.of_obstacles(layout.obstacles, layout.bounds, resolution)
    space = CSpace.of(grid, footprint, margin)
    route = space.route(layout.start, layout.goal)
    if route is None:
        return None
    start_yaw = heading_along(route, True) if layout.start_yaw is None else written_yaw(layout.start_yaw)
    goal_yaw = heading_along(route, False) if layout.goal_yaw is None else written_yaw(layout.goal_yaw)
    start, goal = Pose2D(*layout.start, start_yaw), Pose2D(*layout.goal, goal_yaw)
    if not drivable(grid, footprint, start, goal, margin):
        return None
    unmapped = unmapped_obstacles(rng, route, layout.obstacles, space, footprint, start, goal, layout.unmapped,
                                  margin=margin, region=layout.region)
    if not unmapped:
        return None
    around = CSpace.of(grid.with_obstacles(unmapped), footprint, margin).route(layout.start, layout.goal)
    difficulty = measures(space, route, default_dispersion_radius(footprint, margin), layout.region)
    count = len(unmapped)
    world = GeneratedWorld(
        name=name, kind=kind, description=layout.description, bounds=layout.bounds, obstacles=layout.obstacles,
        start=start, goal=goal, route_length=route.length, unmapped=unmapped,
        unmapped_description=(f"{layout.unmapped_description}: {count} obstacle{'s' if count != 1 else ''} on the "
                              f"route, a way round for the footprint kept (route {around.length:.1f} m)"
                              if around is not None else layout.unmapped_description),
        difficulty=difficulty, unmapped_route_length=around.length if around is not None else math.nan,
        seed=seed, index=index, attempt=attempt, parameters=dict(layout.parameters))
    validated(world, footprint)
    return world


def generate_one(kind: str, make: Maker, seed: int, index: int, footprint: Footprint, margin: float = MARGIN,
                 name: str | None = None) -> GeneratedWorld:
    """World ``index`` of ``kind``: the first attempt (0, 1, ...) whose draws give a world with a route."""
    for attempt in range(MAX_ATTEMPTS):
        rng = rng_for(seed, kind, index, attempt)
        layout = make(rng, footprint, index, margin)
        if layout is None:
            continue
        world = world_from_layout(layout, rng, name or f"{kind}_{index:04d}", kind, seed, index, attempt, footprint,
                                  margin)
        if world is not None:
            return world
    raise RuntimeError(f"{kind} world {index} (seed {seed}): no world with a route in {MAX_ATTEMPTS} draws")

