"""The world in pybullet: the floor and the obstacles, standing on it (z = 0) as mass-0 bodies.

A static obstacle's collision shape is its solid as a concave triangle mesh: Bullet ray-tests triangle
meshes several times faster than its convex primitives, which keeps the laser scans cheap. A moving
obstacle is a convex box or cylinder carried along its waypoints each physics step.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import FloatArray
from lpbench_core.worlds import Obstacle

from .engine import pb

RAY_GROUP = 1
FLOOR_GROUP = 2
STATIC_GROUP = 4
MOVING_GROUP = 8
ROBOT_GROUP = 16
SCAN_MASK = STATIC_GROUP | MOVING_GROUP
"""Collision groups. Bullet casts rays as group ``RAY_GROUP`` (its default filter group): a ray hits a body
whose mask has that bit and whose group is in the ray's mask, ``SCAN_MASK`` for the lasers. The robot
touches the floor and every obstacle; rays see the obstacles only."""

CYLINDER_SEGMENTS = 48
MAPPED_RGBA = (0.55, 0.55, 0.6, 1.0)
UNMAPPED_RGBA = (0.85, 0.3, 0.25, 1.0)
FLOOR_FRICTION = 1.0


def _quaternion(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def prism(obstacle: Obstacle) -> tuple[FloatArray, FloatArray]:
    """Vertices (V, 3) and triangles (T, 3) of the obstacle's solid at its start position, in ``map``."""
    base = obstacle.outline(CYLINDER_SEGMENTS)
    k = len(base)
    vertices = np.vstack([np.column_stack([base, np.zeros(k)]), np.column_stack([base, np.full(k, obstacle.height)])])
    i = np.arange(k)
    j = (i + 1) % k
    sides = np.concatenate([np.column_stack([i, j, j + k]), np.column_stack([i, j + k, i + k])])
    fan = np.arange(1, k - 1)
    caps = np.concatenate(
        [
            np.column_stack([np.zeros_like(fan), fan + 1, fan]),
            np.column_stack([np.full_like(fan, k), fan + k, fan + 1 + k]),
        ]
    )
    return vertices, np.concatenate([sides, caps])


class Scene:
    """The obstacles of one world instance, built in pybullet client ``client``, standing on a floor
    unless ``floor`` is false (the lasers' world has no use for one)."""

    def __init__(self, client: int, obstacles: tuple[Obstacle, ...], floor: bool = True) -> None:
        self.client = client
        self.floor = self._add_floor() if floor else None
        bodies = [self._add(o) for o in obstacles]
        self.names = {body: o.id for body, o in zip(bodies, obstacles)}
        self.moving = [(body, o) for body, o in zip(bodies, obstacles) if o.moves]
        self._at: tuple[float, dict[str, tuple[float, float]]] = (math.nan, {})
        boxes = [o for o in obstacles if o.shape == "box"]
        cylinders = [o for o in obstacles if o.shape == "cylinder"]
        self.static_box_outlines = np.array([o.outline() for o in boxes if not o.moves]).reshape(-1, 4, 2)
        """Floor outlines (N, 4, 2) of the box obstacles that stand still, in ``map``."""
        self._moving_boxes = [(o, o.outline()) for o in boxes if o.moves]
        self._centres = np.array([(o.x, o.y) for o in cylinders]).reshape(-1, 2)
        self._radii = np.array([o.radius for o in cylinders])
        self._moving_cylinders = [(k, o.id) for k, o in enumerate(cylinders) if o.moves]

    def _add_floor(self) -> int:
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=self.client)
        floor = pb.createMultiBody(0.0, plane, physicsClientId=self.client)
        pb.changeDynamics(floor, -1, lateralFriction=FLOOR_FRICTION, physicsClientId=self.client)
        pb.setCollisionFilterGroupMask(floor, -1, FLOOR_GROUP, ROBOT_GROUP, physicsClientId=self.client)
        return floor

    def _add(self, obstacle: Obstacle) -> int:
        if obstacle.moves:
            return self._add_moving(obstacle)
        vertices, triangles = prism(obstacle)
        collision = pb.createCollisionShape(
            pb.GEOM_MESH,
            vertices=vertices.tolist(),
            indices=triangles.ravel().tolist(),
            flags=pb.GEOM_FORCE_CONCAVE_TRIMESH,
            physicsClientId=self.client,
        )
        centre = [obstacle.x, obstacle.y, 0.5 * obstacle.height]
        visual = self._visual(obstacle, centre)
        body = pb.createMultiBody(0.0, collision, visual, physicsClientId=self.client)
        pb.setCollisionFilterGroupMask(body, -1, STATIC_GROUP, ROBOT_GROUP | RAY_GROUP, physicsClientId=self.client)
        return body

    def _add_moving(self, obstacle: Obstacle) -> int:
        h = obstacle.height
        if obstacle.shape == "cylinder":
            collision = pb.createCollisionShape(
                pb.GEOM_CYLINDER, radius=obstacle.radius, height=h, physicsClientId=self.client
            )
        else:
            half = [0.5 * obstacle.size[0], 0.5 * obstacle.size[1], 0.5 * h]
            collision = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        body = pb.createMultiBody(
            0.0,
            collision,
            self._visual(obstacle, [0.0, 0.0, 0.0]),
            basePosition=[obstacle.x, obstacle.y, 0.5 * h],
            baseOrientation=_quaternion(obstacle.yaw),
            physicsClientId=self.client,
        )
        pb.setCollisionFilterGroupMask(body, -1, MOVING_GROUP, ROBOT_GROUP | RAY_GROUP, physicsClientId=self.client)
        return body

    def _visual(self, obstacle: Obstacle, offset: list[float]) -> int:
        """A visual shape of the obstacle centred at ``offset`` in its body's frame (for rendering only)."""
        rgba = MAPPED_RGBA if obstacle.mapped else UNMAPPED_RGBA
        orientation = _quaternion(obstacle.yaw) if any(offset) else (0.0, 0.0, 0.0, 1.0)
        if obstacle.shape == "cylinder":
            return pb.createVisualShape(
                pb.GEOM_CYLINDER,
                radius=obstacle.radius,
                length=obstacle.height,
                rgbaColor=rgba,
                visualFramePosition=offset,
                physicsClientId=self.client,
            )
        half = [0.5 * obstacle.size[0], 0.5 * obstacle.size[1], 0.5 * obstacle.height]
        return pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=half,
            rgbaColor=rgba,
            visualFramePosition=offset,
            visualFrameOrientation=orientation,
            physicsClientId=self.client,
        )

    def positions(self, t: float) -> dict[str, tuple[float, float]]:
        """Centres (m, ``map``) of the moving obstacles by id at time ``t`` (s). The last time's are kept: the
        simulator asks for them again after the physics step that moved the obstacles there."""
        if t != self._at[0]:
            self._at = (t, {o.id: o.position_at(t) for _, o in self.moving})
        return self._at[1]

    def move_obstacles(self, t: float) -> None:
        """Carry the moving obstacles to where they are at time ``t`` (s)."""
        positions = self.positions(t)
        for body, obstacle in self.moving:
            x, y = positions[obstacle.id]
            pb.resetBasePositionAndOrientation(
                body, [x, y, 0.5 * obstacle.height], _quaternion(obstacle.yaw), physicsClientId=self.client
            )

    def name_of(self, body: int) -> str:
        """The obstacle id of a body ("" for anything that is not an obstacle)."""
        return self.names.get(body, "")

    def moving_box_outlines(self, t: float) -> FloatArray:
        """Floor outlines (N, 4, 2) of the moving box obstacles at time ``t`` (s), in ``map``."""
        positions = self.positions(t)
        return np.array(
            [outline + np.subtract(positions[o.id], (o.x, o.y)) for o, outline in self._moving_boxes]
        ).reshape(-1, 4, 2)

    def moving_box_outlines_at(self, times: FloatArray) -> FloatArray:
        """:meth:`moving_box_outlines` at each of ``times`` (S,) s: (S, N, 4, 2)."""
        if not self._moving_boxes:
            return np.empty((len(times), 0, 4, 2))
        return np.stack([self.moving_box_outlines(t) for t in times.tolist()])

    def cylinder_circles_at(self, times: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:meth:`cylinder_circles` at each of ``times`` (S,) s: centres (S, N, 2), or (N, 2) when none
        moves, and radii (N,)."""
        if not self._moving_cylinders:
            return self._centres, self._radii
        return np.stack([self.cylinder_circles(t)[0] for t in times.tolist()]), self._radii

    def cylinder_circles(self, t: float) -> tuple[FloatArray, FloatArray]:
        """Centres (N, 2) and radii (N,) of the cylinder obstacles at time ``t`` (s), in ``map``."""
        centres = self._centres
        if self._moving_cylinders:
            positions = self.positions(t)
            centres = centres.copy()
            for k, name in self._moving_cylinders:
                centres[k] = positions[name]
        return centres, self._radii
