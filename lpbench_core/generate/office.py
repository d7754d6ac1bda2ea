"""Offices: rooms on both sides of a corridor, one door each into it, of sampled widths down to what the
footprint can pass, and a little furniture; the task goes from a room on one side, along the corridor,
into a room on the other side.

All walls are 0.2 m thick and 2.0 m high. Drawn per world: the corridor's length (14 to 24 m) and width
(1.3 to 2.4 m), three to five rooms a side (widths about equal, at least 2.8 m) of depth 3.5 to 5.5 m, a
door per room of width uniform in [the footprint's width plus twice the margin, 1.2 m] (0.69 m for the
MiR100 with 0.05 m) at a random place along the room's corridor wall, and zero to three pieces of
furniture per room (desks, a table, cabinets against the walls), kept off the door's approach.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.geometry import Footprint
from lpbench_core.worlds import Obstacle

from .cspace import ROOM
from .layout import Layout, Rect
from .placement import box, clear_spot, clearance, pose_clearance
from .text import mm

WALL = 0.2
"""Wall thickness (m)."""
WALL_HEIGHT = 2.0
DOOR_MAX = 1.2
"""Widest door (m)."""
FURNITURE = ((1.6, 0.8, 0.75), (1.2, 0.6, 0.75), (2.0, 1.0, 0.75), (0.5, 1.2, 1.8), (1.2, 0.5, 1.8))
"""Desks, a table and cabinets: length, width, height (m)."""


def narrowest_door(footprint: Footprint, margin: float) -> float:
    """The narrowest door (m) drawn: the footprint's width (twice its inscribed radius) plus twice the
    margin, rounded up to the centimetre."""
    return math.ceil((2.0 * footprint.inscribed_radius + 2.0 * margin) * 100.0 - 1e-9) / 100.0


def _widths(rng: np.random.Generator, length: float, count: int) -> list[float] | None:
    share = rng.uniform(0.8, 1.2, count)
    widths = [mm(w) for w in share / share.sum() * length]
    widths[-1] = mm(length - sum(widths[:-1]))
    return widths if min(widths) >= 2.8 else None


def _wall_with_doors(prefix: str, x0: float, x1: float, y0: float, doors: list[tuple[float, float]]) -> list[Obstacle]:
    """Boxes of a wall along x from ``x0`` to ``x1`` (bottom edge at ``y0``) with gaps ``(a, b)``."""
    out, at = [], x0
    for k, (a, b) in enumerate(sorted(doors) + [(x1, x1)]):
        if a - at > 1e-6:
            out.append(box(f"{prefix}_{k}", at, y0, a, y0 + WALL, WALL_HEIGHT))
        at = b
    return out


def make_office(rng: np.random.Generator, footprint: Footprint, index: int, margin: float) -> Layout | None:
    """An office (see the module docstring), or ``None`` when the draws do not fit."""
    length = mm(rng.uniform(14.0, 24.0))
    corridor = mm(rng.uniform(1.3, 2.4))
    depth = {side: mm(rng.uniform(3.5, 5.5)) for side in ("south", "north")}
    rooms = {side: _widths(rng, length, int(rng.integers(3, 6))) for side in ("south", "north")}
    if rooms["south"] is None or rooms["north"] is None:
        return None
    door_min = narrowest_door(footprint, margin + ROOM)
    x_west = WALL
    y_corridor = WALL + depth["south"] + WALL  # the corridor's south edge
    y_north_wall = y_corridor + corridor  # bottom edge of the corridor's north wall
    height = y_north_wall + WALL + depth["north"] + WALL
    width = length + 2 * WALL
    bounds = (0.0, 0.0, mm(width), mm(height))
    obstacles = [box("wall_south", 0.0, 0.0, width, WALL, WALL_HEIGHT),
                 box("wall_north", 0.0, height - WALL, width, height, WALL_HEIGHT),
                 box("wall_west", 0.0, WALL, WALL, height - WALL, WALL_HEIGHT),
                 box("wall_east", width - WALL, WALL, width, height - WALL, WALL_HEIGHT)]
    spans: dict[str, list[Rect]] = {}
    doors: dict[str, list[tuple[float, float]]] = {}
    for side in ("south", "north"):
        y0, y1 = (WALL, y_corridor - WALL) if side == "south" else (y_north_wall + WALL, height - WALL)
        at, spans[side], doors[side] = x_west, [], []
        for k, w in enumerate(rooms[side]):  # type: ignore[arg-type]
            left = at + (WALL / 2 if k else 0.0)
            right = at + w - (WALL / 2 if k < len(rooms[side]) - 1 else 0.0)  # type: ignore[arg-type]
            spans[side].append((mm(left), y0, mm(right), y1))
            door = mm(rng.uniform(door_min, DOOR_MAX))
            centre = rng.uniform(left + 0.3 + door / 2, right - 0.3 - door / 2)
            a = mm(centre - door / 2)
            doors[side].append((a, mm(a + door)))
            if k:
                obstacles.append(box(f"partition_{side}_{k}", at - WALL / 2, y0, at + WALL / 2, y1, WALL_HEIGHT))
            at += w
    obstacles += _wall_with_doors("corridor_south", x_west, x_west + length, y_corridor - WALL, doors["south"])
    obstacles += _wall_with_doors("corridor_north", x_west, x_west + length, y_north_wall, doors["north"])
    for side in ("south", "north"):
        for k, (span, door) in enumerate(zip(spans[side], doors[side])):
            obstacles += _furniture(rng, f"{side}_{k}", span, door, side)
    sides = ("south", "north") if rng.random() < 0.5 else ("north", "south")
    first = int(rng.integers(2)) * (len(spans[sides[0]]) - 1)  # a room at one end ...
    far = [k for k, s in enumerate(spans[sides[1]])  # ... to a room on the other side, at least 6 m along
           if abs((s[0] + s[2]) / 2 - (spans[sides[0]][first][0] + spans[sides[0]][first][2]) / 2) >= 6.0]
    if not far:
        return None
    second = far[int(rng.integers(len(far)))]
    room = pose_clearance(footprint)
    start = clear_spot(rng, _inner(spans[sides[0]][first], room), obstacles, room)
    goal = clear_spot(rng, _inner(spans[sides[1]][second], room), obstacles, room)
    if start is None or goal is None:
        return None
    start_door = doors[sides[0]][first]
    goal_door = doors[sides[1]][second]
    all_doors = [b - a for side in doors.values() for a, b in side]
    start_width, goal_width = start_door[1] - start_door[0], goal_door[1] - goal_door[0]
    description = (f"Office, {length:.1f} m corridor {corridor:.2f} m wide, {len(spans['south'])} + "
                   f"{len(spans['north'])} rooms, doors {min(all_doors):.2f} to {max(all_doors):.2f} m "
                   f"(start room's {start_width:.2f} m, goal room's {goal_width:.2f} m)")
    parameters = {"corridor_length": length, "corridor_width": corridor, "rooms_south": len(spans["south"]),
                  "rooms_north": len(spans["north"]), "door_min": mm(min(all_doors)),
                  "door_max": mm(max(all_doors)), "start_door": mm(start_width),
                  "goal_door": mm(goal_width), "start_room": f"{sides[0]}_{first}",
                  "goal_room": f"{sides[1]}_{second}"}
    return Layout(tuple(obstacles), bounds, start, goal, description, parameters, unmapped=3,
                  unmapped_description="Things left where the map does not show them")


def _inner(span: Rect, room: float) -> Rect:
    x0, y0, x1, y1 = span
    return (x0 + room, y0 + room, x1 - room, y1 - room)


def _furniture(rng: np.random.Generator, room: str, span: Rect, door: tuple[float, float],
               side: str) -> list[Obstacle]:
    """Zero to three pieces in the room ``span``: a cabinet against a wall or a desk or table anywhere,
    none within 1.5 m of the door's middle nor touching another piece."""
    x0, y0, x1, y1 = span
    door_xy = np.array([[(door[0] + door[1]) / 2, y1 if side == "south" else y0]])
    out: list[Obstacle] = []
    for n in range(int(rng.integers(0, 4))):
        sx, sy, h = FURNITURE[int(rng.integers(len(FURNITURE)))]
        if sx > x1 - x0 - 0.2 or sy > y1 - y0 - 0.2:
            continue
        cx = rng.uniform(x0 + sx / 2, x1 - sx / 2)
        cy = rng.uniform(y0 + sy / 2, y1 - sy / 2)
        if h > 1.0:  # a cabinet: pushed against the nearer side wall
            cx = x0 + sx / 2 if cx - x0 < x1 - cx else x1 - sx / 2
        piece = box(f"furniture_{room}_{n}", cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2, h)
        corners = piece.outline()
        if clearance([piece], door_xy).min() < 1.5 or (out and clearance(out, corners).min() < 0.1):
            continue
        out.append(piece)
    return out
