"""BARN's difficulty measures on hand-made configuration spaces whose answers are worked out by hand.

Each map is a boolean array of free cells (rows along y, columns along x) at a resolution chosen so the
answers are round numbers; beyond the array counts as occupied. Lengths come out in metres.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Footprint
from lpbench_core.generate.cspace import CSpace, OccupancyGrid, Route
from lpbench_core.generate.difficulty import (
    DISPERSION_RAYS,
    average_visibility,
    barn_cell,
    characteristic_dimension,
    default_dispersion_radius,
    dispersion,
    distance_to_closest_obstacle,
    measures,
    tortuosity,
    world_difficulty,
)
from lpbench_core.world_measures import NAMES, combined_difficulty, z_scores
from lpbench_core.worlds import parse_world

MIR100 = Footprint.rectangle(0.90, 0.586)
SQRT2 = math.sqrt(2.0)


def space(free: np.ndarray, resolution: float) -> CSpace:
    """The configuration space whose free cells are ``free`` (no inflation: the map is the C-space)."""
    return CSpace(OccupancyGrid(~free, resolution, (0.0, 0.0)), 0.0, free)


def route(cells: list[tuple[int, int]], resolution: float) -> Route:
    """A route through ``cells`` (row, column) with its length summed step by step."""
    c = np.array(cells, dtype=np.intp)
    points = np.column_stack([(c[:, 1] + 0.5) * resolution, (c[:, 0] + 0.5) * resolution])
    return Route(c, points, float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()))


def corridor() -> np.ndarray:
    """A closed corridor: 7 x 22 cells, the free ones rows 1-5 and columns 1-20 (5 x 20 cells)."""
    free = np.zeros((7, 22), dtype=bool)
    free[1:6, 1:21] = True
    return free


def plus(arm: int = 6) -> np.ndarray:
    """Two one-cell corridors crossing at the centre of a (2 arm + 3)-square grid."""
    n = 2 * arm + 3
    free = np.zeros((n, n), dtype=bool)
    free[n // 2, 1:-1] = True
    free[1:-1, n // 2] = True
    return free


def test_distance_to_closest_obstacle_along_a_corridor():
    # Down the middle row (3) of the corridor the nearest occupied cells are the walls three rows away,
    # except within three cells of the closed ends: columns 1 and 20 are one cell from an end, 2 and 19
    # two. Mean over the 20 cells: (1 + 2 + 16 * 3 + 2 + 1) / 20 = 2.7 cells; at 0.1 m a cell, 0.27 m.
    cells = np.array([(3, j) for j in range(1, 21)])
    assert distance_to_closest_obstacle(corridor(), cells, 0.1) == pytest.approx(0.27)
    # next to a wall the distance is one cell
    assert distance_to_closest_obstacle(corridor(), np.array([(1, 10)]), 0.1) == pytest.approx(0.1)


def test_average_visibility_in_a_square_room():
    # The centre of a free 5 x 5 room (in a 7 x 7 grid) sees three free cells (itself and two more)
    # along each compass direction, 1 cell each along x and y and sqrt(2) cells each along a diagonal:
    # (4 * 3 + 4 * 3 * sqrt 2) / 8 = 1.5 (1 + sqrt 2) cells.
    free = np.zeros((7, 7), dtype=bool)
    free[1:6, 1:6] = True
    expected = 1.5 * (1.0 + SQRT2) * 0.2
    assert average_visibility(free, np.array([(3, 3)]), 0.2) == pytest.approx(expected)
    # a corridor cell: along x to both closed ends, three rows up and down, diagonals cut by the walls
    j = 10
    along = (21 - j) + j + 3 + 3 + SQRT2 * (2 * min(3, 21 - j) + 2 * min(3, j))
    assert average_visibility(corridor(), np.array([(3, j)]), 0.1) == pytest.approx(along / 8 * 0.1)


@pytest.mark.parametrize("where, expected", [
    ("room", 0),  # every ray free: no change
    ("dead_end", 2),  # one free ray among blocked ones: two changes
    ("corridor", 4),  # two free rays opposite each other: four changes
    ("crossing", 8),  # four free rays: eight changes
])
def test_dispersion_counts_the_openings_around_a_cell(where, expected):
    free, cell = {
        "room": (np.ones((11, 11), dtype=bool), (5, 5)),
        "dead_end": (plus(), (7, 13)),  # the east end of an arm: only west is open
        "corridor": (plus(), (7, 3)),  # on the west arm, four cells from the centre: west and east open
        "crossing": (plus(), (7, 7)),
    }[where]
    # radius 2 cells: compass rays look 2 cells out, the rays between them one knight step
    assert dispersion(free, np.array([cell]), 1.0, 2.0) == expected


def test_dispersion_rays_go_round_in_order():
    angles = [math.atan2(r, c) % (2 * math.pi) for r, c in DISPERSION_RAYS]
    assert angles == sorted(angles) and len(set(DISPERSION_RAYS)) == 16
    # Two neighbouring blocked rays, west (180 degrees) and the knight step at 207 degrees: one blocked
    # sector, two changes. BARN's list visits 243, 225, then 207 degrees after west, and would count four.
    free = np.ones((9, 9), dtype=bool)
    free[4, 2] = False  # two cells west of the centre
    free[3, 2] = False  # one knight step (-1, -2) from the centre
    assert dispersion(free, np.array([(4, 4)]), 1.0, 2.0) == 2


def test_characteristic_dimension_is_the_narrowest_axis():
    # Centre of the 5 x 5 room: 2 free cells either side along x and y (4 cells), 2 either side along the
    # diagonals (4 sqrt 2 cells): the smallest is 4 cells.
    free = np.zeros((7, 7), dtype=bool)
    free[1:6, 1:6] = True
    assert characteristic_dimension(free, np.array([(3, 3)]), 0.25) == pytest.approx(1.0)
    # Middle of the corridor: across it 2 + 2 cells (the cell itself left out), the diagonals 2 + 2
    # cells of sqrt 2: 4 cells = 0.4 m.
    assert characteristic_dimension(corridor(), np.array([(3, 10)]), 0.1) == pytest.approx(0.4)
    # In a one-cell corridor nothing is free across it
    assert characteristic_dimension(plus(), np.array([(7, 2)]), 0.1) == 0.0


def test_tortuosity_straight_and_l_shaped():
    straight = route([(3, j) for j in range(1, 21)], 0.1)
    assert tortuosity(straight) == pytest.approx(1.0)
    # An L: 9 steps east, then 9 steps north: 18 steps over a chord of 9 sqrt 2 steps.
    ell = route([(1, j) for j in range(1, 11)] + [(i, 10) for i in range(2, 11)], 0.1)
    assert ell.length == pytest.approx(1.8) and tortuosity(ell) == pytest.approx(SQRT2)
    assert math.isnan(tortuosity(route([(1, 1)], 0.1)))


def test_the_route_search_cuts_the_corner_of_an_l_corridor():
    free = np.zeros((12, 12), dtype=bool)
    free[1, 1:11] = True
    free[1:11, 10] = True
    s = space(free, 0.1)
    found = s.route((0.15, 0.15), (1.05, 1.05))
    # 8 straight steps, one diagonal across the elbow, 8 straight steps; chord 9 cells diagonally
    assert found is not None and found.length == pytest.approx((16 + SQRT2) * 0.1)
    assert tortuosity(found) == pytest.approx((16 + SQRT2) / (9 * SQRT2))


def test_measures_scale_with_the_resolution_and_keep_the_counts():
    cells = [(3, j) for j in range(1, 21)]
    fine = measures(space(corridor(), 0.1), route(cells, 0.1), dispersion_radius=0.3)
    coarse = measures(space(corridor(), 0.2), route(cells, 0.2), dispersion_radius=0.6)
    for name in ("distance_to_closest_obstacle", "average_visibility", "characteristic_dimension", "route_length"):
        assert getattr(coarse, name) == pytest.approx(2 * getattr(fine, name))
    assert coarse.dispersion == fine.dispersion and coarse.tortuosity == pytest.approx(fine.tortuosity)
    assert list(fine.as_dict()) == list(NAMES)
    with pytest.raises(ValueError):
        measures(space(corridor(), 0.1), route([(0, 0), (0, 1)], 0.1), 0.3)


def test_a_region_measures_part_of_the_route():
    cells = [(3, j) for j in range(1, 21)]
    whole = route(cells, 0.1)
    part = measures(space(corridor(), 0.1), whole, 0.3, region=(0.5, 0.0, 1.5, 0.7))  # columns 5-14
    # in the middle part every cell is three cells from the walls
    assert part.distance_to_closest_obstacle == pytest.approx(0.3)
    assert part.route_length == pytest.approx(whole.length)


def test_world_difficulty_of_an_empty_hall():
    # A 10 x 4 m hall with 0.2 m walls, a straight task along y = 2 m. On the 0.05 m grid the walls
    # occupy rows 0-3 and 76-79 and columns 0-3 and 196-199; the inscribed disc grown by 0.05 m (0.343
    # m) keeps rows 10-69 and columns 10-189 free. The route runs along row 40 from column 20 to 180,
    # 160 steps of 0.05 m: 8 m, straight.
    hall = parse_world({
        "name": "hall", "bounds": [0, 0, 10, 4],
        "obstacles": [{"id": "s", "center": [5, 0.1], "size": [10, 0.2]},
                      {"id": "n", "center": [5, 3.9], "size": [10, 0.2]},
                      {"id": "w", "center": [0.1, 2], "size": [0.2, 3.6]},
                      {"id": "e", "center": [9.9, 2], "size": [0.2, 3.6]}],
        "tasks": [{"name": "main", "start": [1.0, 2.0, 0.0], "goal": [9.0, 2.0, 0.0]}],
    })
    d = world_difficulty(hall, MIR100)
    assert d.route_length == pytest.approx(8.0) and d.tortuosity == pytest.approx(1.0)
    # Distance from row 40 to the nearest cell that is not free: rows 9 and 70 are, min(40 - 9, 70 -
    # 40) = 30 rows = 1.5 m; near the ends, columns 9 and 190 are nearer.
    j = np.arange(20, 181)
    expected = np.minimum(np.minimum(30, j - 9), 190 - j).mean() * 0.05
    assert d.distance_to_closest_obstacle == pytest.approx(expected)
    # the C-space is an open rectangle: away from its ends no ray within the default radius (0.705 m)
    # meets an obstacle, near them one blocked sector (two changes)
    assert 0.0 < d.dispersion < 0.5
    blocked = parse_world({**{"name": "b", "bounds": [0, 0, 10, 4]},
                           "obstacles": [{"id": "wall", "center": [5, 2], "size": [0.2, 4]}],
                           "tasks": [{"name": "main", "start": [1.0, 2.0, 0.0], "goal": [9.0, 2.0, 0.0]}]})
    with pytest.raises(UserError, match="no route"):
        world_difficulty(blocked, MIR100)


def test_barn_scale_for_the_mir100():
    # BARN's Jackal C-space: five 0.15 m cells (0.75 m) hold the Jackal at any heading; five cells of
    # the MiR100's scale hold its circumscribed circle (0.537 m) grown by 0.05 m.
    assert barn_cell(MIR100) == 0.235 == pytest.approx(2 * (math.hypot(0.45, 0.293) + 0.05) / 5, abs=5e-4)
    assert default_dispersion_radius(MIR100) == pytest.approx(3 * barn_cell(MIR100))


def test_z_scores_as_barn_normalises():
    rows = [{"a": 1.0, "b": 5.0}, {"a": 3.0, "b": 5.0}]
    assert z_scores(rows, ["a", "b"]) == [{"a": -1.0, "b": 0.0}, {"a": 1.0, "b": 0.0}]


def test_combined_difficulty_signs_each_measure_so_that_larger_is_harder():
    easy = {"distance_to_closest_obstacle": 0.5, "average_visibility": 4.0, "dispersion": 2.0,
            "characteristic_dimension": 2.0, "tortuosity": 1.0, "route_length": 10.0}
    hard = {"distance_to_closest_obstacle": 0.1, "average_visibility": 1.0, "dispersion": 6.0,
            "characteristic_dimension": 0.8, "tortuosity": 1.4, "route_length": 10.0}
    assert combined_difficulty([easy, hard]) == [-1.0, 1.0]
    # only the distance differs: one of five measures at z = +-1, the route length is not BARN's
    narrow = easy | {"distance_to_closest_obstacle": 0.1, "route_length": 30.0}
    assert combined_difficulty([easy, narrow]) == pytest.approx([-0.2, 0.2])


def test_route_is_none_without_a_way():
    free = np.zeros((5, 9), dtype=bool)
    free[2, 1:4] = True
    free[2, 5:8] = True
    assert space(free, 0.1).route((0.15, 0.25), (0.75, 0.25)) is None
    assert space(free, 0.1).route((0.15, 0.25), (0.35, 0.25)) is not None
