"""Warehouses: parallel rows of racks with aisles of sampled widths between them, a cross aisle at the
west end, a staging area at the east end, and pallets left standing in the aisles; the task goes from
the staging area to a pick location down an aisle (or, when that aisle is too narrow to turn in, to the
aisle's mouth on the cross aisle).

Drawn per world: four to six rack rows of 4 to 6 bays of 2.7 m, depth 0.9, 1.1 or 1.2 m, 2.5 m high;
each aisle (the ones along the outer walls included) uniform in [the footprint's width plus twice the
margin, 2.6 m]; half the worlds split every row with a 1.4 to 2.0 m cross gap; a west cross aisle of 1.8
to 2.8 m (room to turn at a goal there) and a staging area of 3.0 to 4.5 m; one to four pallets (1.2 x 0.8 x 1.0 m) in aisles against a
rack face. Walls are 0.2 m thick.
"""

from __future__ import annotations

import numpy as np

from lpbench_core.geometry import Footprint
from lpbench_core.worlds import Obstacle

from .cspace import ROOM
from .layout import Layout
from .office import narrowest_door
from .placement import box, clear_spot, clearance, pose_clearance
from .text import mm

WALL = 0.2
BAY = 2.7
"""Length (m) of a rack bay."""
RACK_HEIGHT = 2.5
AISLE_MAX = 2.6
PALLET = (1.2, 0.8, 1.0)
"""A loaded EUR pallet: length, width, height (m)."""


def make_warehouse(rng: np.random.Generator, footprint: Footprint, index: int, margin: float) -> Layout | None:
    """A warehouse (see the module docstring), or ``None`` when the draws do not fit."""
    rows = int(rng.integers(4, 7))
    bays = int(rng.integers(4, 7))
    depth = float(rng.choice([0.9, 1.1, 1.2]))
    aisle_min = narrowest_door(footprint, margin + ROOM)
    aisles = [mm(a) for a in rng.uniform(aisle_min, AISLE_MAX, rows + 1)]
    split = rng.random() < 0.5
    gap = mm(rng.uniform(1.4, 2.0)) if split else 0.0
    cross = mm(rng.uniform(1.8, 2.8))
    staging = mm(rng.uniform(3.0, 4.5))
    rack = bays * BAY + gap
    width = WALL + cross + rack + staging + WALL
    height = WALL + sum(aisles) + rows * depth + WALL
    bounds = (0.0, 0.0, mm(width), mm(height))
    obstacles: list[Obstacle] = [box("wall_south", 0.0, 0.0, width, WALL, 2.0),
                                 box("wall_north", 0.0, height - WALL, width, height, 2.0),
                                 box("wall_west", 0.0, WALL, WALL, height - WALL, 2.0),
                                 box("wall_east", width - WALL, WALL, width, height - WALL, 2.0)]
    x0 = WALL + cross
    pieces = [(x0, x0 + rack)] if not split else [(x0, x0 + (bays // 2) * BAY),
                                                  (x0 + (bays // 2) * BAY + gap, x0 + rack)]
    y = WALL + aisles[0]
    aisle_spans = [(WALL, y)]
    for r in range(rows):
        for p, (a, b) in enumerate(pieces):
            obstacles.append(box(f"rack_{r}_{p}", a, y, b, y + depth, RACK_HEIGHT))
        y += depth
        aisle_spans.append((y, y + aisles[r + 1]))
        y += aisles[r + 1]
    for n in range(int(rng.integers(1, 5))):
        k = int(rng.integers(len(aisle_spans)))
        y0, y1 = aisle_spans[k]
        against_south = rng.random() < 0.5
        sx, sy, h = PALLET
        if y1 - y0 < sy:
            continue
        cx = rng.uniform(x0 + sx / 2, x0 + rack - sx / 2)
        cy = y0 + sy / 2 if against_south else y1 - sy / 2
        pallet = box(f"pallet_{n}", cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2, h)
        others = [o for o in obstacles if o.id.startswith("pallet_")]
        if not others or clearance(others, pallet.outline()).min() > 0.0:
            obstacles.append(pallet)
    for n in range(int(rng.integers(0, 3))):  # staged pallets along the east wall
        cx = width - WALL - PALLET[1] / 2 - 0.1
        cy = rng.uniform(WALL + PALLET[0] / 2, height - WALL - PALLET[0] / 2)
        staged = box(f"staged_{n}", cx - PALLET[1] / 2, cy - PALLET[0] / 2, cx + PALLET[1] / 2, cy + PALLET[0] / 2,
                     PALLET[2])
        if clearance(obstacles[4:], staged.outline()).min() >= 0.2:
            obstacles.append(staged)
    room = pose_clearance(footprint)
    start = clear_spot(rng, (x0 + rack + room, WALL + room, width - WALL - room, height - WALL - room), obstacles, room)
    k = int(rng.integers(len(aisle_spans)))
    y0, y1 = aisle_spans[k]
    if y1 - y0 >= 2 * room:
        goal_area = (x0 + room, y0 + room, x0 + 0.4 * rack, y1 - room)
        goal_at = "a pick location in aisle"
    else:
        goal_area = (WALL + room, y0, x0 - room, y1)
        goal_at = "the west mouth of aisle"
    goal = clear_spot(rng, goal_area, obstacles, room)
    if start is None or goal is None:
        return None
    pallets = sum(o.id.startswith("pallet_") for o in obstacles)
    description = (f"Warehouse, {rows} rack rows of {bays} bays{' split by a cross gap' if split else ''}, aisles "
                   f"{min(aisles):.2f} to {max(aisles):.2f} m, {pallets} pallet{'s' if pallets != 1 else ''} "
                   f"in the aisles; staging area to {goal_at} {k}")
    parameters = {"rack_rows": rows, "bays": bays, "rack_depth": depth, "aisle_min": min(aisles),
                  "aisle_max": max(aisles), "goal_aisle": k, "goal_aisle_width": mm(y1 - y0),
                  "cross_aisle": cross, "cross_gap": gap, "staging": staging, "pallets": pallets}
    return Layout(tuple(obstacles), bounds, start, goal, description, parameters, unmapped=3,
                  unmapped_description="Pallets and boxes left where the map does not show them")
