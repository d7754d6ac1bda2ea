"""Exact footprint collision checks with FCL: the robot's outline, extruded to a prism, against obstacles.

Everything is planar: every shape spans the same z range, so a contact means the outlines overlap on the
floor. Poses are (x, y, yaw) in ``map`` (m, rad).
"""

from __future__ import annotations

import math
from typing import Iterable

import fcl
import numpy as np

from lpbench_core.geometry import FloatArray, Footprint
from lpbench_core.worlds import Obstacle

HEIGHT = 1.0  # m, the common extent along z of every prism


def _prism(outline: FloatArray) -> fcl.Convex:
    """The convex polygon (K, 2, counter-clockwise) extruded over [-HEIGHT/2, HEIGHT/2]."""
    k = len(outline)
    vertices = np.vstack(
        [np.column_stack([outline, np.full(k, -HEIGHT / 2)]), np.column_stack([outline, np.full(k, HEIGHT / 2)])]
    )
    faces = [k, *range(k - 1, -1, -1), k, *range(k, 2 * k)]
    for a in range(k):
        b = (a + 1) % k
        faces += [4, a, b, b + k, a + k]
    return fcl.Convex(vertices, k + 2, np.array(faces))


def _planar(x: float, y: float, yaw: float) -> fcl.Transform:
    return fcl.Transform(np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]), np.array([x, y, 0.0]))


def _obstacle_object(obstacle: Obstacle) -> fcl.CollisionObject:
    if obstacle.shape == "cylinder":
        shape = fcl.Cylinder(obstacle.radius, HEIGHT)
    else:
        shape = fcl.Box(obstacle.size[0], obstacle.size[1], HEIGHT)
    return fcl.CollisionObject(shape, _planar(obstacle.x, obstacle.y, obstacle.yaw))


def _manager(objects: list[fcl.CollisionObject]) -> fcl.DynamicAABBTreeCollisionManager:
    manager = fcl.DynamicAABBTreeCollisionManager()
    manager.registerObjects(objects)
    manager.setup()
    return manager


class ObstacleSet:
    """Obstacles in one broad-phase manager: solid known-map shapes and sensed points as small spheres."""

    def __init__(self, shapes: Iterable[Obstacle] = (), points: FloatArray | None = None, point_radius: float = 0.0):
        self._objects = [_obstacle_object(o) for o in shapes]
        sphere = fcl.Sphere(point_radius)
        for x, y in np.asarray(points if points is not None else (), dtype=float).reshape(-1, 2).tolist():
            self._objects.append(fcl.CollisionObject(sphere, fcl.Transform(np.array([x, y, 0.0]))))
        self._manager = _manager(self._objects) if self._objects else None

    def __len__(self) -> int:
        return len(self._objects)

    def touches(self, body: fcl.CollisionObject) -> bool:
        if self._manager is None:
            return False
        data = fcl.CollisionData(request=fcl.CollisionRequest())
        self._manager.collide(body, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)


class FootprintChecker:
    """The robot's footprint at given poses against obstacle sets."""

    def __init__(self, footprint: Footprint) -> None:
        self._body = fcl.CollisionObject(_prism(footprint.vertices))

    def first_contact(self, poses: FloatArray, obstacles: Iterable[ObstacleSet]) -> int:
        """Index of the first of the (K, 3) poses at which the footprint touches an obstacle, or -1."""
        sets = [o for o in obstacles if len(o)]
        for index, (x, y, yaw) in enumerate(np.asarray(poses, dtype=float).tolist()):
            self._body.setTransform(_planar(x, y, yaw))
            if any(o.touches(self._body) for o in sets):
                return index
        return -1
