"""Collision tests of the robot's footprint against the known map, with python-fcl.

The planar scene is extruded into a slab of height :data:`SLAB_HEIGHT` centred on z = 0: every mapped
obstacle (box or upright cylinder), every sensed point (a box one map cell wide at the centre of its cell)
and four walls just outside the map bounds. Obstacle heights do not matter: the known map is a floor plan.
:class:`PoseChecker` answers most pose queries from the map's distance transform and asks fcl only about
poses near obstacles. All coordinates are in ``map`` (m, rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import fcl
import numpy as np

from lpbench_core.geometry import FloatArray, Footprint
from lpbench_core.maps import KnownMap
from lpbench_core.worlds import Obstacle

from .grid import ClearanceGrid

SLAB_HEIGHT = 1.0
"""Height (m) of the slab every floor outline is extruded into."""

BOUNDARY = "the map boundary"
SENSED = "a sensed obstacle point"
MAX_CORNER_STEP = math.pi / 8.0
"""Largest angle (rad) a rounded corner of an inflated footprint turns per polygon edge."""


def inflate(vertices: FloatArray, margin: float) -> FloatArray:
    """A convex counter-clockwise polygon (K, 2) grown outwards by ``margin`` (m).

    The exact result (the Minkowski sum with a disc) has rounded corners; each is replaced by the
    polyline tangent to it at steps of at most :data:`MAX_CORNER_STEP`, so the returned polygon contains
    the exact one and exceeds it by under 2 % of ``margin`` at the corners.
    """
    v = np.asarray(vertices, dtype=float)
    if margin <= 0.0:
        return v
    edges = np.roll(v, -1, axis=0) - v
    normals = np.column_stack([edges[:, 1], -edges[:, 0]]) / np.linalg.norm(edges, axis=1)[:, None]
    start = np.arctan2(normals[:, 1], normals[:, 0])[np.arange(len(v)) - 1]  # normal of the edge ending here
    sweep = np.mod(np.arctan2(normals[:, 1], normals[:, 0]) - start, 2.0 * math.pi)
    corners = []
    for vertex, a0, turn in zip(v, start, sweep):
        steps = max(math.ceil(turn / MAX_CORNER_STEP), 1)
        half = turn / (2.0 * steps)
        angles = a0 + half * (2.0 * np.arange(steps) + 1.0)
        radius = margin / math.cos(half)
        corners.append(vertex + radius * np.column_stack([np.cos(angles), np.sin(angles)]))
    return np.vstack(corners)


def prism(vertices: FloatArray) -> fcl.Convex:
    """The convex polygon (K, 2) extruded over the slab, as an fcl convex body."""
    k = len(vertices)
    low = np.column_stack([vertices, np.full(k, -SLAB_HEIGHT / 2.0)])
    high = np.column_stack([vertices, np.full(k, SLAB_HEIGHT / 2.0)])
    faces = [k, *range(k - 1, -1, -1), k, *range(k, 2 * k)]
    for i in range(k):
        j = (i + 1) % k
        faces += [4, i, j, k + j, k + i]
    return fcl.Convex(np.vstack([low, high]), k + 2, faces)


def planar_transform(x: float, y: float, yaw: float) -> fcl.Transform:
    """The fcl transform of a planar pose (m, rad)."""
    return fcl.Transform([math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)], [x, y, 0.0])


class Body:
    """A convex outline in ``base_link`` (the robot's footprint, maybe inflated) that can be posed in ``map``."""

    def __init__(self, vertices: FloatArray) -> None:
        self.vertices = np.asarray(vertices, dtype=float)
        self.object = fcl.CollisionObject(prism(self.vertices))

    def at(self, x: float, y: float, yaw: float) -> fcl.CollisionObject:
        """The body's collision object moved to the pose (m, rad) in ``map``."""
        self.object.setTransform(planar_transform(x, y, yaw))
        return self.object


@dataclass(frozen=True)
class Proximity:
    """The nearest thing to a body: its name and the distance (m), negative when they overlap."""

    distance: float
    name: str


def _obstacle_geometry(obstacle: Obstacle) -> fcl.CollisionGeometry:
    if obstacle.shape == "cylinder":
        return fcl.Cylinder(obstacle.radius, SLAB_HEIGHT)
    return fcl.Box(obstacle.size[0], obstacle.size[1], SLAB_HEIGHT)


def _boundary(bounds: tuple[float, float, float, float], thickness: float) -> list[tuple[float, float, float, float]]:
    """Centres and sizes (x, y, length, width; m) of four walls of ``thickness`` just outside ``bounds``."""
    x0, y0, x1, y1 = bounds
    cx, cy, w, h = (x0 + x1) / 2.0, (y0 + y1) / 2.0, x1 - x0 + 2.0 * thickness, y1 - y0 + 2.0 * thickness
    return [
        (cx, y0 - thickness / 2.0, w, thickness),
        (cx, y1 + thickness / 2.0, w, thickness),
        (x0 - thickness / 2.0, cy, thickness, h),
        (x1 + thickness / 2.0, cy, thickness, h),
    ]


class CollisionWorld:
    """Everything on a known map in one fcl dynamic AABB tree, each object with a readable name."""

    def __init__(self, known_map: KnownMap, boundary_thickness: float = 1.0) -> None:
        self.known_map = known_map
        self._names: dict[int, str] = {}
        self._objects: list[fcl.CollisionObject] = []
        for obstacle in known_map.obstacles:
            self._add(_obstacle_geometry(obstacle), obstacle.x, obstacle.y, obstacle.yaw, f"obstacle {obstacle.id!r}")
        if len(known_map.extra_points):
            cell = fcl.Box(known_map.resolution, known_map.resolution, SLAB_HEIGHT)
            for x, y in self._sensed_cells():
                self._add(cell, x, y, 0.0, SENSED)
        for x, y, length, width in _boundary(known_map.bounds, boundary_thickness):
            self._add(fcl.Box(length, width, SLAB_HEIGHT), x, y, 0.0, BOUNDARY)
        self.manager = fcl.DynamicAABBTreeCollisionManager()
        self.manager.registerObjects(self._objects)
        self.manager.setup()

    def _add(self, geometry: fcl.CollisionGeometry, x: float, y: float, yaw: float, name: str) -> None:
        self._names[id(geometry)] = name
        self._objects.append(fcl.CollisionObject(geometry, planar_transform(x, y, yaw)))

    def _sensed_cells(self) -> FloatArray:
        """Centres (M, 2) of the distinct map cells holding a sensed point."""
        m = self.known_map
        i, j = m.cell_of(m.extra_points)
        cells = np.unique(np.column_stack([i, j])[i >= 0], axis=0)
        return np.column_stack(
            [m.origin[0] + (cells[:, 1] + 0.5) * m.resolution, m.origin[1] + (cells[:, 0] + 0.5) * m.resolution]
        )

    @cached_property
    def clearance(self) -> ClearanceGrid:
        """The distance transform of the map's grid, computed once."""
        return ClearanceGrid.of(self.known_map)

    def collides(self, body: fcl.CollisionObject) -> bool:
        """Whether the posed body overlaps anything on the map."""
        data = fcl.CollisionData(fcl.CollisionRequest())
        self.manager.collide(body, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def overlapping(self, body: fcl.CollisionObject) -> list[str]:
        """Names of everything the posed body overlaps, sorted, each once."""
        data = fcl.CollisionData(fcl.CollisionRequest(num_max_contacts=len(self._objects), enable_contact=True))
        self.manager.collide(body, data, fcl.defaultCollisionCallback)
        found = {self._names.get(id(g)) for c in data.result.contacts for g in (c.o1, c.o2)}
        return sorted(found - {None})

    def nearest(self, body: fcl.CollisionObject) -> Proximity:
        """The nearest object to the posed body and its distance (m, negative on overlap)."""
        data = fcl.DistanceData(fcl.DistanceRequest())
        self.manager.distance(body, data, fcl.defaultDistanceCallback)
        result = data.result
        name = next(self._names[id(g)] for g in (result.o1, result.o2) if id(g) in self._names)
        return Proximity(float(result.min_distance), name)


class PoseChecker:
    """Whether a body is free at poses of ``world``, deciding from the distance transform of the map grid
    where it can and with fcl where it cannot.

    The world's ``clearance`` holds, per cell, the distance (m) from its centre to the nearest occupied
    cell centre (the map's edge counts as occupied). Every obstacle point lies within a cell diagonal of an occupied centre
    (the grid marks cells whose centres are within half a cell of an obstacle, and obstacles are at least
    a cell wide), and a pose lies within half a diagonal of its cell's centre. So a pose whose cell is
    farther than the body's outer radius plus 1.5 diagonals from occupied centres is free, and one whose
    cell is nearer than its inscribed radius less a diagonal is not.
    """

    def __init__(self, world: CollisionWorld, body: Body) -> None:
        self.world, self.body = world, body
        diagonal = math.sqrt(2.0) * world.known_map.resolution
        outline = Footprint(body.vertices)
        self.free_beyond = outline.circumscribed_radius + 1.5 * diagonal
        self.hit_within = outline.inscribed_radius - diagonal

    def __call__(self, x: float, y: float, yaw: float) -> bool:
        """Whether the body is free at one pose."""
        d = float(self.world.clearance.at(np.array([x, y])))
        if d > self.free_beyond:
            return True
        return d >= self.hit_within and not self.world.collides(self.body.at(x, y, yaw))

    def all_free(self, poses: FloatArray) -> bool:
        """Whether the body is free at every one of the (K, 3) poses."""
        d = self.world.clearance.at(poses[:, :2])
        if (d < self.hit_within).any():
            return False
        return all(not self.world.collides(self.body.at(x, y, yaw)) for x, y, yaw in poses[d <= self.free_beyond])
