"""Path quality and planning time of the ``ompl`` global planner, at its defaults, on every shipped task.

For every task of every shipped world, on its static known map, for seeds 0-9 (``--seeds N``), prints
``name: value unit`` lines of the spread (``.min``, ``.median``, ``.max`` over the seeds) of:

- ``length_ratio``: the path's length over the reference route's. The reference is the shortest route
  on the known map for a disc whose radius is bisected between the footprint's inscribed and
  circumscribed radii down to the smallest one whose route passes the footprint check as a diff drive
  drives it (turning on the spot at its vertices); the route is Dijkstra's search over the cells the
  disc fits in, pulled taut under length alone (``lpbench_ompl.grid``, ``lpbench_ompl.straightening``;
  tests/ompl check it against the taut string's geometry). ``reference_length`` and ``reference_radius``
  (m) say what it came to; ``reference_length_inscribed`` is the route of the inscribed disc itself, a
  lower bound on any path of the footprint.
- ``clearance``: the smallest distance (m, exact, fcl) from the footprint to the map's obstacles along
  the path, read as a diff drive drives it: turning on the spot to each waypoint's heading, then
  driving straight to the next waypoint.
- ``door.<wall>+<wall>.offset``: at each door the path passes (gaps in straight walls, found from the
  world's geometry), the distance (m) from the door's centre to where the path crosses the wall's
  centre line; ``.angle``: the angle (rad) between the path and the door's normal there.
- ``planning_time`` (s, wall clock), ``planning_cpu_time`` (s, this process's CPU time: less disturbed
  by other processes on a busy machine), and ``replan_time`` (s, wall clock) with the unmapped variant's
  extra obstacles marked on the map as sensed points (their outlines every 5 cm), as a replan during a
  trial sees them; ``replan_failed`` counts the seeds whose replan found no path.

A ``#`` line names each plan that failed, or that OMPL had to drive part of (its status).

Run: ``python benchmarks/global_planning.py [--seeds N]``
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import FloatArray, Footprint, Path, wrap_angle
from lpbench_core.maps import KnownMap
from lpbench_core.registry import Registry
from lpbench_core.robot import load_robot
from lpbench_core.worlds import Obstacle, Task, World
from lpbench_ompl.collision import Body, CollisionWorld, PoseChecker
from lpbench_ompl.grid import ClearanceGrid, cheapest_route
from lpbench_ompl.motion import drive_heading, turn_drive_turn
from lpbench_ompl.plugin import DEFAULTS, make_ompl
from lpbench_ompl.straightening import PathCost, relaxed, straightened

WORLDS = ("playground", "office", "warehouse")
WALL_THICKNESS = 0.3
"""Thickest box (m) taken for a wall when looking for doors."""
DOOR_WIDTHS = (0.5, 3.0)
"""Narrowest and widest gap (m) between two walls on one line taken for a door."""
STEP = 0.02
"""Largest move (m) of the footprint's farthest point between poses whose clearance is measured."""
RADIUS_TOLERANCE = 0.01
"""Width (m) of the radius interval the reference's bisection stops at."""


@dataclass(frozen=True)
class Door:
    """A gap in a straight wall: its centre (m, map), unit vector along the wall, and width (m)."""

    name: str
    centre: FloatArray
    along: FloatArray
    width: float


def _walls(obstacles: Iterable[Obstacle]) -> list[tuple[Obstacle, FloatArray, float]]:
    """Thin boxes, each with the unit vector along it and its length (m)."""
    out = []
    for o in obstacles:
        if o.shape != "box" or min(o.size[:2]) > WALL_THICKNESS:
            continue
        yaw = o.yaw + (0.0 if o.size[0] >= o.size[1] else math.pi / 2.0)
        out.append((o, np.array([math.cos(yaw), math.sin(yaw)]), max(o.size[:2])))
    return out


def doors(world: World) -> list[Door]:
    """The gaps between consecutive walls lying on one line, :data:`DOOR_WIDTHS` wide."""
    walls = _walls(world.instance("static").mapped_obstacles)
    found = []
    for wall, along, _ in walls:
        normal = np.array([-along[1], along[0]])
        on_line = [(o, float(np.dot((o.x, o.y), along)), length) for o, a, length in walls
                   if abs(abs(np.dot(a, along)) - 1.0) < 1e-6
                   and abs(np.dot(np.subtract((o.x, o.y), (wall.x, wall.y)), normal)) < 1e-6]
        if min(o.id for o, _, _ in on_line) != wall.id:
            continue  # each line once, from its first wall by id
        on_line.sort(key=lambda item: item[1])
        offset = float(np.dot((wall.x, wall.y), normal))
        for (a, ca, la), (b, cb, lb) in zip(on_line[:-1], on_line[1:]):
            gap = (cb - lb / 2.0) - (ca + la / 2.0)
            if DOOR_WIDTHS[0] <= gap <= DOOR_WIDTHS[1]:
                middle = (ca + la / 2.0 + cb - lb / 2.0) / 2.0
                found.append(Door(f"{a.id}+{b.id}", middle * along + offset * normal, along, gap))
    return found


def crossings(path: Path, door: Door) -> list[tuple[float, float]]:
    """Where the path crosses the door's gap: (offset from its centre along the wall (m), angle between
    the path and the door's normal (rad)) per crossing."""
    normal = np.array([-door.along[1], door.along[0]])
    rel = path.xy - door.centre
    across, along = rel @ normal, rel @ door.along
    out = []
    side = across >= 0.0
    for k in np.flatnonzero(side[:-1] != side[1:]):
        f = across[k] / (across[k] - across[k + 1])
        at = along[k] + f * (along[k + 1] - along[k])
        if abs(at) <= door.width / 2.0:
            step = path.xy[k + 1] - path.xy[k]
            angle = math.acos(min(abs(float(step @ normal)) / float(np.linalg.norm(step)), 1.0))
            out.append((abs(float(at)), angle))
    return out


def driven_poses(path: Path, radius: float) -> FloatArray:
    """The path's poses as a diff drive drives it: at each waypoint, turning on the spot to the next one's
    heading, then driving straight to it, every :data:`STEP` m of travel of a point ``radius`` m out."""
    poses = [path.poses[:1]]
    for a, b in zip(path.poses[:-1], path.poses[1:]):
        turn = float(wrap_angle(b[2] - a[2]))
        turns = max(math.ceil(abs(turn) * radius / STEP), 1)
        f = np.arange(1, turns + 1)[:, None] / turns
        poses.append(np.column_stack([np.broadcast_to(a[:2], (turns, 2)), a[2] + f[:, 0] * turn]))
        drives = max(math.ceil(math.hypot(*(b[:2] - a[:2])) / STEP), 1)
        f = np.arange(1, drives + 1)[:, None] / drives
        poses.append(np.column_stack([a[:2] + f * (b[:2] - a[:2]), np.full(drives, b[2])]))
    return np.vstack(poses)


def clearance(world: CollisionWorld, footprint: Footprint, path: Path) -> float:
    """Smallest distance (m) from the footprint to the map's obstacles along the driven path."""
    body = Body(footprint.vertices)
    return min(world.nearest(body.at(*pose)).distance for pose in driven_poses(path, footprint.circumscribed_radius))


def disc_route(grid: ClearanceGrid, radius: float, task: Task) -> FloatArray | None:
    """The vertices of the taut shortest route (m) of a disc of ``radius`` m, or ``None``."""
    cost = PathCost(lambda xy, heading: np.where(grid.distance_at(xy) >= radius, 1.0, np.inf), grid.resolution)
    route = cheapest_route(grid, np.where(grid.distance >= radius, 1.0, np.inf), task.start.as_array()[:2],
                           task.goal.as_array()[:2])
    return None if route is None else relaxed(cost, straightened(cost, route), 0.4, 0.005)


def fits(check: PoseChecker, footprint: Footprint, vertices: FloatArray, task: Task) -> bool:
    """Whether the footprint is free along the route's vertices as a diff drive drives them, from the
    start's heading to the goal's."""
    states = np.column_stack([vertices, np.zeros(len(vertices))])
    states[0, 2], states[-1, 2] = task.start.yaw, task.goal.yaw
    for k in range(1, len(states) - 1):
        states[k, 2] = drive_heading(states[k], states[k + 1])
    angle_step = STEP / footprint.circumscribed_radius
    return all(check.all_free(turn_drive_turn(a, b, STEP, angle_step)) for a, b in zip(states[:-1], states[1:]))


def reference(world: CollisionWorld, footprint: Footprint, task: Task) -> tuple[float, float, float]:
    """The inscribed disc's route length, and the radius and length of the reference route (m)."""
    grid = ClearanceGrid.of(world.known_map)
    check = PoseChecker(world, Body(footprint.vertices))
    # cell distances are between cell centres: a diagonal more makes room for any heading
    low, high = footprint.inscribed_radius, footprint.circumscribed_radius + math.sqrt(2.0) * grid.resolution
    inscribed = disc_route(grid, low, task)
    if inscribed is None:
        return math.nan, math.nan, math.nan
    best = disc_route(grid, high, task)
    if fits(check, footprint, inscribed, task):
        best, high = inscribed, low
    while high - low > RADIUS_TOLERANCE:
        middle = (low + high) / 2.0
        route = disc_route(grid, middle, task)
        if route is not None and fits(check, footprint, route, task):
            best, high = route, middle
        else:
            low = middle
    length = math.nan if best is None else Path.from_xy(best).length()
    return Path.from_xy(inscribed).length(), high, length


def sensed_outlines(world: World, spacing: float = 0.05) -> FloatArray:
    """Points (N, 2) every ``spacing`` m along the outlines of the unmapped variant's unmapped obstacles."""
    points = [np.empty((0, 2))]
    for o in world.instance("unmapped").obstacles if "unmapped" in world.variants else ():
        if o.mapped:
            continue
        outline = o.outline()
        for a, b in zip(outline, np.roll(outline, -1, axis=0)):
            count = max(math.ceil(float(np.linalg.norm(b - a)) / spacing), 1)
            points.append(a + np.arange(count)[:, None] / count * (b - a))
    return np.vstack(points)


def spread(key: str, values: list[float], unit: str, digits: int) -> None:
    """Print the min, median and max of ``values`` (NaNs left out)."""
    finite = [v for v in values if not math.isnan(v)]
    if not finite:
        return
    for name, value in (("min", min(finite)), ("median", float(np.median(finite))), ("max", max(finite))):
        print(f"{key}.{name}: {value:.{digits}f} {unit}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default 10)")
    seeds = range(parser.parse_args().seeds)
    registry = Registry.load()
    robot = load_robot()
    footprint = robot.footprint
    print(f"seeds: {len(seeds)} count")
    for name in WORLDS:
        world = registry.world(name)
        known = KnownMap.from_obstacles(world.instance("static").mapped_obstacles, world.bounds)
        collisions = CollisionWorld(known)
        sensed = known.with_points(sensed_outlines(world))
        world_doors = doors(world)
        for task in world.tasks:
            key = f"{name}.{task.name}"
            inscribed, radius, length = reference(collisions, footprint, task)
            print(f"{key}.reference_length_inscribed: {inscribed:.2f} m")
            print(f"{key}.reference_radius: {radius:.3f} m")
            print(f"{key}.reference_length: {length:.2f} m")
            ratios, clearances, times, cpu, replans, failures, replan_failures = [], [], [], [], [], 0, 0
            passed: dict[str, list[tuple[float, float]]] = {door.name: [] for door in world_doors}
            for seed in seeds:
                planner = make_ompl(dict(DEFAULTS), robot)
                started = time.process_time()
                try:
                    path = planner.plan(task.start, task.goal, known, seed)
                except PlanningFailed as exc:
                    print(f"# {key} seed {seed}: {exc.reason}")
                    failures += 1
                    continue
                cpu.append(time.process_time() - started)
                times.append(planner.diagnostics()["planning_time_s"])
                if planner.diagnostics()["status"] != "route":
                    print(f"# {key} seed {seed}: {planner.diagnostics()['status']}")
                ratios.append(path.length() / length)
                clearances.append(clearance(collisions, footprint, path))
                for door in world_doors:
                    passed[door.name] += crossings(path, door)
                started = time.perf_counter()
                try:
                    planner.plan(task.start, task.goal, sensed, seed)
                    replans.append(time.perf_counter() - started)
                except PlanningFailed as exc:
                    print(f"# {key} seed {seed} with sensed points: {exc.reason}")
                    replan_failures += 1
            print(f"{key}.failed: {failures} count")
            spread(f"{key}.length_ratio", ratios, "ratio", 3)
            spread(f"{key}.clearance", clearances, "m", 3)
            spread(f"{key}.planning_time", times, "s", 3)
            spread(f"{key}.planning_cpu_time", cpu, "s", 3)
            spread(f"{key}.replan_time", replans, "s", 3)
            print(f"{key}.replan_failed: {replan_failures} count")
            for door, crossed in passed.items():
                if crossed:
                    print(f"{key}.door.{door}.crossings: {len(crossed)} count")
                    spread(f"{key}.door.{door}.offset", [c[0] for c in crossed], "m", 3)
                    spread(f"{key}.door.{door}.angle", [c[1] for c in crossed], "rad", 3)


if __name__ == "__main__":
    main()
