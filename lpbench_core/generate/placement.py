"""Where things may go in a world being generated: distances to obstacles, rectangles as boxes, clear
spots for start and goal poses, and the unmapped obstacles of the ``unmapped`` variant."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from scipy import ndimage

from lpbench_core.geometry import FloatArray, Footprint, Pose2D, wrap_angle
from lpbench_core.worlds import Obstacle

from .cspace import MARGIN, CSpace, Route, drivable
from .text import rounded

POSE_CLEARANCE_EXTRA = 0.3
"""Starts, goals and unmapped obstacles keep the circumscribed radius plus this (m) between a pose's
centre and every obstacle (0.837 m for the MiR100), so the robot can turn there even with its footprint
grown by the OMPL global planner's default ``safety_margin`` (0.25 m), which the planner checks at the
start. (The shipped worlds keep 0.1 m: ``docs/worlds.md``.)"""


def box(id: str, x0: float, y0: float, x1: float, y1: float, height: float = 1.0) -> Obstacle:
    """An axis-aligned box over ``[x0, x1] x [y0, y1]`` (m), its edges on the millimetre (so boxes that
    share an edge leave no gap between them), its numbers as the world file holds them."""
    x0, y0, x1, y1 = (round(v, 3) for v in (x0, y0, x1, y1))
    return Obstacle(id=id, shape="box", x=rounded((x0 + x1) / 2), y=rounded((y0 + y1) / 2),
                    size=(rounded(x1 - x0), rounded(y1 - y0), rounded(height)))


def distances(obstacle: Obstacle, points: FloatArray) -> FloatArray:
    """Distance (m) from each (N, 2) point to the obstacle's floor outline (0 inside)."""
    local = Pose2D(obstacle.x, obstacle.y, obstacle.yaw).inverse().transform_points(np.asarray(points, dtype=float))
    if obstacle.shape == "cylinder":
        return np.maximum(np.hypot(local[:, 0], local[:, 1]) - obstacle.radius, 0.0)
    dx = np.maximum(np.abs(local[:, 0]) - obstacle.size[0] / 2.0, 0.0)
    dy = np.maximum(np.abs(local[:, 1]) - obstacle.size[1] / 2.0, 0.0)
    return np.hypot(dx, dy)


def clearance(obstacles: Sequence[Obstacle], points: FloatArray) -> FloatArray:
    """Distance (m) from each (N, 2) point to the nearest of ``obstacles`` (inf without any)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.full(len(points), math.inf)
    for o in obstacles:
        out = np.minimum(out, distances(o, points))
    return out


def edge_points(obstacle: Obstacle, spacing: float = 0.02) -> FloatArray:
    """Points (N, 2) at most ``spacing`` (m) apart along the obstacle's floor outline, corners included."""
    corners = obstacle.outline()
    pieces = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
        pieces.append(a + np.linspace(0.0, 1.0, n, endpoint=False)[:, None] * (b - a))
    return np.vstack(pieces)


def overlaps(these: Sequence[Obstacle], those: Sequence[Obstacle]) -> bool:
    """Whether any of ``these`` touches or overlaps any of ``those`` (outlines sampled every 0.02 m)."""
    def reach(o: Obstacle) -> float:
        return o.radius if o.shape == "cylinder" else 0.5 * math.hypot(o.size[0], o.size[1])

    those = [b for b in those if any(math.hypot(a.x - b.x, a.y - b.y) <= reach(a) + reach(b) for a in these)]
    if not these or not those:
        return False
    mine = np.vstack([edge_points(o) for o in these])
    theirs = np.vstack([edge_points(o) for o in those])
    return bool(clearance(those, mine).min() <= 0.0 or clearance(these, theirs).min() <= 0.0)


def pose_clearance(footprint: Footprint) -> float:
    """Room (m) kept around a start or goal: circumscribed radius plus :data:`POSE_CLEARANCE_EXTRA`."""
    return footprint.circumscribed_radius + POSE_CLEARANCE_EXTRA


def clear_spot(rng: np.random.Generator, area: tuple[float, float, float, float], obstacles: Sequence[Obstacle],
               room: float, tries: int = 200) -> tuple[float, float] | None:
    """A point (rounded as written) drawn uniformly in ``area`` (x0, y0, x1, y1; m) at least ``room`` (m)
    from every obstacle, or ``None`` after ``tries`` draws."""
    x0, y0, x1, y1 = area
    if x1 <= x0 or y1 <= y0:
        return None
    draws = rng.random((tries, 2))
    xy = np.column_stack([x0 + draws[:, 0] * (x1 - x0), y0 + draws[:, 1] * (y1 - y0)])
    xy = np.vectorize(rounded)(xy)
    ok = clearance(obstacles, xy) >= room
    if not ok.any():
        return None
    k = int(np.argmax(ok))
    return float(xy[k, 0]), float(xy[k, 1])


def heading_along(route: Route, at_start: bool, reach: float = 1.0) -> float:
    """Heading (rad) from the route's start to its point ``reach`` (m) along (``at_start``), or from the
    point ``reach`` before its goal to the goal: the way the robot leaves or arrives."""
    points = route.points if at_start else route.points[::-1]
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    k = int(np.searchsorted(along, min(reach, along[-1])))
    d = points[min(k, len(points) - 1)] - points[0]
    return written_yaw(math.atan2(d[1], d[0]) if at_start else math.atan2(-d[1], -d[0]))


def written_yaw(yaw: float) -> float:
    """A heading (rad) as a world file holds it: wrapped into [-pi, pi), rounded to 1e-4 rad, kept within
    +-3.1415 so the rounding cannot take it out of the interval, and wrapped as the loader wraps it."""
    value = min(max(rounded(float(wrap_angle(yaw)), 4), -3.1415), 3.1415)
    return float(wrap_angle(value))


def unmapped_obstacles(rng: np.random.Generator, route: Route, obstacles: Sequence[Obstacle], space: CSpace,
                       footprint: Footprint, start: Pose2D, goal: Pose2D, count: int, prefix: str = "unmapped",
                       margin: float = MARGIN, region: tuple[float, float, float, float] | None = None,
                       tries: int = 8) -> tuple[Obstacle, ...]:
    """``count`` obstacles of the ``unmapped`` variant, or as many as fit, at least one: standing on
    ``route`` (centres within 0.3 m of route points between its first and last 1.5 m, points with more
    room around them drawn more often), at least the pose clearance from the start and the goal, off the
    mapped ``obstacles``, and never closing every way: with them on the map the footprint still gets from
    ``start`` to ``goal`` (:func:`~.cspace.footprint_reachable`), and so does its inscribed disc
    (:meth:`~.cspace.CSpace.joined`). ``space`` is the disc space of ``obstacles``' known map. With
    ``region`` (x_min, y_min, x_max, y_max; m) only route points inside it are used at first.

    Each try draws a whole set; after ``tries`` failures the count drops by one; when not even one fits,
    one small cylinder (0.1 m) is tried on the whole route, then beside it (0.5 to 1.0 m off it)."""
    room = pose_clearance(footprint)
    steps = np.linalg.norm(np.diff(route.points, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    usable = (along > 1.5) & (along < along[-1] - 1.5)
    inside = usable.copy()
    if region is not None:
        x0, y0, x1, y1 = region
        p = route.points
        inside &= (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)
    width = ndimage.distance_transform_edt(np.pad(space.free, 1))[1:-1, 1:-1] * space.grid.resolution
    roomy = width[route.cells[:, 0], route.cells[:, 1]]  # how far the robot's centre could move off the route
    ends = np.array([[start.x, start.y], [goal.x, goal.y]])

    def fits(chosen: list[Obstacle]) -> bool:
        if clearance(chosen, ends).min() < room or overlaps(chosen, obstacles):
            return False
        around = space.grid.with_obstacles(chosen)
        return (CSpace.of(around, footprint, margin).joined((start.x, start.y), (goal.x, goal.y))
                and drivable(around, footprint, start, goal, margin))

    def draw(n: int, k: int, small: bool, beside: float = 0.0) -> Obstacle:
        at = route.points[k] + rng.normal(0.0, 0.15, 2).clip(-0.3, 0.3)
        if beside:
            j = min(k + 1, len(route.points) - 1)
            d = route.points[j] - route.points[max(k - 1, 0)]
            normal = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9)
            at = route.points[k] + beside * normal
        x, y = (rounded(v) for v in at)
        if small or rng.random() < 0.4:
            radius = 0.1 if small else rounded(rng.uniform(0.15, 0.3))
            return Obstacle(id=f"{prefix}_{n}", shape="cylinder", x=x, y=y, size=(2 * radius, 2 * radius, 1.0),
                            radius=radius, mapped=False)
        sx, sy = (rounded(v) for v in rng.uniform(0.3, 0.7, 2))
        yaw = written_yaw(rng.uniform(-math.pi / 2, math.pi / 2))
        return Obstacle(id=f"{prefix}_{n}", shape="box", x=x, y=y, yaw=yaw, size=(sx, sy, 1.0), mapped=False)

    candidates = np.flatnonzero(inside)
    if len(candidates):
        weight = np.maximum(roomy[candidates], 0.05) ** 2
        for wanted in range(min(count, len(candidates)), 0, -1):
            for _ in range(tries):
                picks = np.sort(rng.choice(candidates, size=wanted, replace=False, p=weight / weight.sum()))
                chosen = [draw(n, int(k), small=False) for n, k in enumerate(picks)]
                if fits(chosen):
                    return tuple(chosen)
    fallback = np.flatnonzero(usable)
    if len(fallback) == 0:
        fallback = np.arange(len(route.points))
    order = fallback[np.argsort(-roomy[fallback], kind="stable")]
    for beside in (0.0, 0.5, -0.5, 1.0, -1.0):
        for k in order[:tries]:
            chosen = [draw(0, int(k), small=True, beside=beside)]
            if fits(chosen):
                return tuple(chosen)
    return ()
