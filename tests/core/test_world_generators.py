"""The world generators: byte-for-byte reproducible files that load, tasks with a route for the
footprint, ``unmapped`` variants that leave a way, BARN's automaton and its published grids imported."""

from __future__ import annotations

import dataclasses
import filecmp
import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.geometry import Footprint, Pose2D
from lpbench_core.generate import (
    INDEX,
    KINDS,
    generate,
    import_barn,
    read_difficulty,
    read_index,
    world_components,
    write_worlds,
)
from lpbench_core.generate.barn import BARN_SHAPE, FIELD_START, may_cross
from lpbench_core.generate.cellular import cellular_field, filled_neighbours, rectangles, smooth
from lpbench_core.generate.cspace import (
    ROOM,
    CSpace,
    OccupancyGrid,
    footprint_free,
    footprint_reachable,
    grown,
    heading_index,
)
from lpbench_core.generate.office import narrowest_door
from lpbench_core.maps import KnownMap
from lpbench_core.robot import load_robot
from lpbench_core.world_measures import NAMES
from lpbench_core.worlds import World, check_task_room, load_world

ROBOT = load_robot()
FOOTPRINT = ROBOT.footprint
PER_KIND = 5


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> dict[str, list[World]]:
    """Five worlds of each kind (seed 11), written and loaded back."""
    out = {}
    for kind in KINDS:
        folder = tmp_path_factory.mktemp(kind)
        paths = write_worlds(generate(kind, PER_KIND, 11, ROBOT), folder)
        out[kind] = [load_world(p) for p in paths]
    return out


def static_grid(world: World, variant: str = "static", everything: bool = False) -> OccupancyGrid:
    instance = world.instance(variant)
    obstacles = instance.obstacles if everything else instance.mapped_obstacles
    known = KnownMap.from_obstacles(tuple(dataclasses.replace(o, mapped=True) for o in obstacles), world.bounds, 0.05)
    return OccupancyGrid.of_known_map(known)


def test_barn_count_5_seed_1_writes_five_loadable_worlds_with_their_measures(tmp_path):
    paths = write_worlds(generate("barn", 5, 1), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"barn_{k:04d}.yaml" for k in range(5)] + [INDEX]
    index = {row["file"]: row for row in read_index(tmp_path)}
    for path in paths:
        world = load_world(path)
        assert world.name == path.stem and [t.name for t in world.tasks] == ["main"]
        assert set(world.variants) == {"static", "unmapped"}
        measures = read_difficulty(path)
        assert list(measures) == list(NAMES) and all(math.isfinite(v) for v in measures.values())
        assert measures == pytest.approx(index[path.name]["difficulty"], abs=1e-3)
        assert 10.0 < world.tasks[0].route_length == pytest.approx(index[path.name]["route_length"])
        text = path.read_text()
        for name in NAMES[:5]:
            assert f"#   {name}: " in text


def test_the_same_seed_gives_the_same_files_byte_for_byte(tmp_path):
    for kind in KINDS:
        a, b, c = tmp_path / f"{kind}_a", tmp_path / f"{kind}_b", tmp_path / f"{kind}_c"
        write_worlds(generate(kind, 2, 7), a)
        write_worlds(generate(kind, 2, 7), b)
        write_worlds(generate(kind, 2, 8), c)
        names = sorted(p.name for p in a.iterdir())
        match, mismatch, errors = filecmp.cmpfiles(a, b, names, shallow=False)
        assert match == names and not mismatch and not errors
        assert all((a / n).read_bytes() != (c / n).read_bytes() for n in names)


def test_a_world_does_not_depend_on_how_many_are_generated():
    three = generate("barn", 3, 4)
    assert [w.text() for w in generate("barn", 2, 4, first=1)] == [w.text() for w in three[1:]]
    assert [w.name for w in three] == ["barn_0000", "barn_0001", "barn_0002"]


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_task_has_a_route_for_the_footprint(generated, kind):
    for world in generated[kind]:
        task = world.tasks[0]
        grid = static_grid(world)
        route = CSpace.of(grid, FOOTPRINT).route((task.start.x, task.start.y), (task.goal.x, task.goal.y))
        assert route is not None and route.length == pytest.approx(task.route_length, abs=0.05)
        assert footprint_reachable(grid, FOOTPRINT, task.start, task.goal, margin=0.05 + ROOM), world.name
        for variant in world.variants:  # room at both ends for the footprint, as a scenario checks
            check_task_room(world, variant, None, FOOTPRINT, world.name)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_the_unmapped_variant_never_blocks_every_route(generated, kind):
    for world in generated[kind]:
        unmapped = world.instance("unmapped")
        added = unmapped.variant.add
        assert 1 <= len(added) <= 3 and not any(o.mapped for o in added)
        task = world.tasks[0]
        grid = static_grid(world, "unmapped", everything=True)
        assert footprint_reachable(grid, FOOTPRINT, task.start, task.goal, margin=0.05 + ROOM), world.name
        # they stand on (or right beside) the static route
        route = CSpace.of(static_grid(world), FOOTPRINT).route((task.start.x, task.start.y), (task.goal.x, task.goal.y))
        for o in added:
            assert np.hypot(*(route.points - [o.x, o.y]).T).min() <= 1.0 + 0.3 + 1e-9


def test_office_doors_and_warehouse_aisles_reach_down_to_the_footprints_limit(generated):
    limit = narrowest_door(FOOTPRINT, 0.05 + ROOM)
    assert limit == pytest.approx(0.79)  # 0.586 m wide plus 2 x (0.05 m margin + 0.05 m room), to the centimetre
    offices = generated["office"]
    doors = [b.size[0] for w in offices for b in gaps(w)]
    assert min(doors) < 0.9 and all(limit - 1e-9 <= d <= 1.2 + 1e-9 for d in doors)
    for w in generated["warehouse"]:
        racks = sorted({(o.y - o.size[1] / 2, o.y + o.size[1] / 2) for o in w.obstacles if o.id.startswith("rack_")})
        aisles = [b[0] - a[1] for a, b in zip(racks, racks[1:])]
        assert all(limit - 1e-9 <= a <= 2.6 + 1e-9 for a in aisles)
        assert any(o.id.startswith("pallet_") for o in w.obstacles)


def test_barn_worlds_span_barns_fills_and_smoothing():
    worlds = generate("barn", 12, 3)
    assert {(w.parameters["fill"], w.parameters["smoothing_steps"]) for w in worlds} == {
        (f, s) for f in (0.15, 0.2, 0.25, 0.3) for s in (2, 3, 4)}
    # fuller fields are harder: more attempts to find one with a route, narrower passages
    by_fill = {}
    for w in worlds:
        by_fill.setdefault(w.parameters["fill"], []).append(w.difficulty.characteristic_dimension)
    assert np.mean(by_fill[0.15]) > np.mean(by_fill[0.3])
    assert all(len(w.obstacles) < 120 for w in worlds)  # tens of boxes, not hundreds


def test_import_barn_lays_a_grid_out_as_barn_does(tmp_path):
    grid = np.zeros(BARN_SHAPE, dtype=np.uint8)
    grid[0, :] = grid[-1, :] = 1  # BARN's side walls
    grid[:, 12:15] = 1  # a barrier across the way ...
    grid[20:26, 12:15] = 0  # ... with a six-cell gap near one side
    path = tmp_path / "grid_7.npy"
    np.save(path, grid)
    (world,) = import_barn([path], ROBOT)
    assert world.name == "barn_import_grid_7" and world.kind == "barn_import"
    cell = world.parameters["cell"]
    assert cell == pytest.approx(0.235)
    loaded = load_world(write_worlds([world], tmp_path / "out")[0])
    # the boxes cover exactly the filled cells: cell (r, c) at x = r * cell, y = (34 + c) * cell
    r, c = np.meshgrid(np.arange(30), np.arange(30), indexing="ij")
    centres = np.column_stack([(r.ravel() + 0.5) * cell, (FIELD_START + c.ravel() + 0.5) * cell])
    field = [o for o in loaded.obstacles if o.id.startswith("field_")]
    covered = np.zeros(len(centres), dtype=bool)
    for o in field:
        covered |= o.contains(centres)
    assert (covered == grid.ravel().astype(bool)).all()
    # start below the field, goal above it, 10 BARN metres apart; the route goes through the gap
    task = loaded.tasks[0]
    assert task.start.y < FIELD_START * cell and task.goal.y > (FIELD_START + 30) * cell
    assert task.goal.y - task.start.y == pytest.approx(10.0 / 0.15 * cell, abs=1e-3)
    assert task.start.x == task.goal.x == pytest.approx(15 * cell)
    g = static_grid(loaded)
    route = CSpace.of(g, FOOTPRINT).route((task.start.x, task.start.y), (task.goal.x, task.goal.y))
    in_barrier = (route.points[:, 1] > (FIELD_START + 12) * cell) & (route.points[:, 1] < (FIELD_START + 15) * cell)
    assert (route.points[in_barrier, 0] > 20 * cell).all() and (route.points[in_barrier, 0] < 26 * cell).all()
    assert footprint_reachable(g, FOOTPRINT, task.start, task.goal)
    # the same grid twice gives the same world; an array works as well as a file
    (again,) = import_barn([grid], ROBOT, names=["barn_import_grid_7"])
    assert (again.obstacles, again.unmapped, again.start, again.goal) == (world.obstacles, world.unmapped,
                                                                          world.start, world.goal)


def test_import_barn_refuses_what_is_not_a_passable_barn_grid(tmp_path):
    closed = np.zeros(BARN_SHAPE, dtype=int)
    closed[0, :] = closed[-1, :] = 1
    closed[:, 10] = 1
    with pytest.raises(UserError, match="no route"):
        import_barn([closed], ROBOT)
    with pytest.raises(UserError, match="0 .free. and 1 .obstacle."):
        import_barn([np.full(BARN_SHAPE, 2)], ROBOT)
    with pytest.raises(UserError, match="2-D array"):
        import_barn([np.zeros(30)], ROBOT)
    bad = tmp_path / "bad.npy"
    bad.write_text("not numpy")
    with pytest.raises(UserError, match="not a readable .npy"):
        import_barn([bad], ROBOT)


def test_barns_automaton_rules():
    # one filled cell alone has no filled neighbours: a smoothing step empties it
    field = np.zeros((7, 7), dtype=bool)
    field[0, :] = field[-1, :] = True
    field[3, 3] = True
    assert not smooth(field)[3, 3]
    # an empty cell with five filled neighbours fills; the rows beyond the first and last count as filled
    field[2, 2:5] = True
    field[3, 2] = field[3, 4] = True
    field[3, 3] = False
    assert filled_neighbours(field)[3, 3] == 5 and smooth(field)[3, 3]
    assert filled_neighbours(np.zeros((3, 3), dtype=bool))[0, 1] == 3  # three above the first row
    assert filled_neighbours(np.zeros((3, 3), dtype=bool))[1, 0] == 0  # none beyond the first column
    rng = np.random.default_rng(5)
    f = cellular_field(rng, 30, 30, 0.25, 3)
    assert f[0].all() and f[-1].all()
    # the rectangles cover every filled cell exactly once
    count = np.zeros(f.shape, dtype=int)
    for r0, c0, r1, c1 in rectangles(f):
        count[r0:r1, c0:c1] += 1
    assert (count == f).all()


def test_the_quick_barn_test_never_refuses_a_field_with_a_route():
    from lpbench_core.generate.barn import layout

    for s in range(24):
        field = cellular_field(np.random.default_rng(s), 30, 30, (0.2, 0.25, 0.3)[s % 3], 2 + s % 3)
        obstacles, bounds, start, goal = layout(field, 0.235)
        full = CSpace.of(OccupancyGrid.of_obstacles(obstacles, bounds), FOOTPRINT).joined((start.x, start.y),
                                                                                           (goal.x, goal.y))
        assert may_cross(field, 0.235, FOOTPRINT, 0.05) or not full


def test_footprint_space_matches_the_footprint_geometry():
    # a few obstacles; every checked configuration agrees with testing the grown footprint directly
    grid = OccupancyGrid.of_obstacles(tuple(load_world_obstacles()), (0.0, 0.0, 4.0, 3.0))
    free = footprint_free(grid, FOOTPRINT)
    body = grown(FOOTPRINT, 0.05)
    occupied = grid.centres(np.argwhere(grid.occupied))
    rng = np.random.default_rng(0)
    for _ in range(300):
        k, i, j = rng.integers(48), rng.integers(grid.shape[0]), rng.integers(grid.shape[1])
        x, y = grid.centres(np.array([[i, j]]))[0]
        pose = Pose2D(x, y, 2 * math.pi * k / 48)
        local = pose.inverse().transform_points(occupied)
        expected = not body.contains(local).any() and _ring_clear(body, pose, grid)
        assert free[k, i, j] == expected, (k, i, j)
    assert heading_index(math.pi / 2) == 12 and heading_index(-math.pi / 2) == 36


def test_a_door_narrower_than_the_base_is_closed_and_a_wider_one_open():
    def through(door: float) -> bool:
        from lpbench_core.generate.placement import box

        wall = [box("a", 0.0, 2.0, 2.0 - door / 2, 2.2), box("b", 2.0 + door / 2, 2.0, 4.0, 2.2)]
        grid = OccupancyGrid.of_obstacles(wall, (0.0, 0.0, 4.0, 4.2))
        # the robot starts and ends heading along the wall: it must turn to pass the door
        return footprint_reachable(grid, FOOTPRINT, Pose2D(2.0, 0.8, 0.0), Pose2D(2.0, 3.4, 0.0))

    assert not through(0.58)  # narrower than the base (0.586 m)
    assert not through(0.64)  # wide enough for the base, not for the 0.05 m margin on both sides
    assert through(narrowest_door(FOOTPRINT, 0.05) + 0.05)
    assert through(1.0)


def test_write_worlds_keeps_what_is_there_and_lists_it(tmp_path):
    first = generate("warehouse", 2, 1)
    write_worlds(first, tmp_path)
    other = dataclasses.replace(first[0], description="something else")
    with pytest.raises(UserError, match="exists with other contents"):
        write_worlds([other], tmp_path)
    assert (tmp_path / "warehouse_0000.yaml").read_text() == first[0].text()
    write_worlds(generate("office", 1, 1), tmp_path)  # a second kind joins the index
    assert [row["name"] for row in read_index(tmp_path)] == ["office_0000", "warehouse_0000", "warehouse_0001"]
    components = world_components(tmp_path)
    assert [c.name for c in components] == ["office_0000", "warehouse_0000", "warehouse_0001"]
    assert components[0].factory().name == "office_0000" and "route" in components[0].description


def test_the_measures_can_travel_as_a_key(tmp_path):
    world = generate("barn", 1, 1)[0]
    path = tmp_path / "w.yaml"
    path.write_text(world.text(difficulty_key=True))
    assert "\ndifficulty:\n" in path.read_text() and "# difficulty:" not in path.read_text()
    assert read_difficulty(path) == pytest.approx(world.difficulty.as_dict(), abs=1e-3)
    path.write_text("name: x\n")
    with pytest.raises(UserError, match="no difficulty"):
        read_difficulty(path)


@pytest.mark.parametrize("call, message", [
    (lambda: generate("maze", 1, 1), "did you mean|choose one of"),
    (lambda: generate("barn", 0, 1), "--count"),
    (lambda: generate("barn", 1, -1), "--seed"),
])
def test_mistakes_are_one_clear_error(call, message):
    with pytest.raises(UserError, match=message):
        call()


def gaps(world: World) -> list:
    """The doors of an office as boxes: the gaps between consecutive corridor wall pieces on each side."""
    out = []
    for side in ("corridor_south", "corridor_north"):
        pieces = sorted((o.x - o.size[0] / 2, o.x + o.size[0] / 2, o) for o in world.obstacles if o.id.startswith(side))
        for (_, a, o), (b, _, _) in zip(pieces, pieces[1:]):
            out.append(dataclasses.replace(o, size=(round(b - a, 4), o.size[1], o.size[2])))
    return out


def load_world_obstacles():
    from lpbench_core.generate.placement import box

    return [box("a", 1.0, 1.0, 1.3, 2.2), box("b", 2.5, 0.4, 2.7, 0.9)]


def _ring_clear(body: Footprint, pose: Pose2D, grid: OccupancyGrid) -> bool:
    """No centre of the ring of cells just beyond the grid inside the footprint at ``pose``."""
    rows, cols = grid.shape
    ring = [(-1, j) for j in range(-1, cols + 1)] + [(rows, j) for j in range(-1, cols + 1)]
    ring += [(i, -1) for i in range(rows)] + [(i, cols) for i in range(rows)]
    centres = grid.centres(np.array(ring))
    return not body.contains(pose.inverse().transform_points(centres)).any()
