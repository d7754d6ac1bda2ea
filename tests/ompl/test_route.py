"""The default path follows the route on the map's distance transform: through the middle of doors, the
short way round, clear of the footprint, with OMPL where the footprint cannot drive the route. Expected
values come from the constructed geometry; the checks are the real planner's on real maps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import PlanningFailed
from lpbench_core.geometry import Footprint, Path, Pose2D
from lpbench_ompl.corners import arc
from lpbench_ompl.grid import ClearanceGrid, cheapest_route
from lpbench_ompl.planner import OmplPlanner, Settings
from lpbench_ompl.plugin import DEFAULTS
from lpbench_ompl.route import axis
from lpbench_ompl.straightening import PathCost, relaxed, straightened

from .conftest import TWO_WAYS_BLOCK, door_world, known_map
from .footprint_check import colliding_poses, turn_then_drive
from .test_planner import plan

FOOTPRINT = Footprint.rectangle(0.9, 0.59)
"""A MiR100-sized footprint (m)."""
WALL_Y = 4.0
"""Centre line (m) of the wall in :func:`door_world`."""
RESOLUTION = 0.05
"""The known map's cell size (m)."""


def crossings(path: Path, y: float) -> list[tuple[float, float]]:
    """Where the path crosses the line at ``y`` (m): (x (m), angle between the path and the line's normal (rad))."""
    xy = path.xy
    side = xy[:, 1] >= y
    out = []
    for k in np.flatnonzero(side[:-1] != side[1:]):
        f = (y - xy[k, 1]) / (xy[k + 1, 1] - xy[k, 1])
        step = xy[k + 1] - xy[k]
        out.append((float(xy[k, 0] + f * step[0]), math.atan2(abs(step[0]), abs(step[1]))))
    return out


@pytest.mark.parametrize("centre", [3.0, 5.37, 6.81])
@pytest.mark.parametrize(
    ("start", "goal"),
    [((1.5, 1.5, 0.0), (8.5, 6.5, 0.0)), ((8.5, 1.0, 3.0), (1.0, 7.0, 1.0))],
    ids=["sw-ne", "se-nw"],
)
def test_the_path_crosses_a_door_on_its_centre_line_square_to_it(centre, start, goal):
    world = door_world(centre)
    known = known_map(world)
    for seed in range(3):
        planner = OmplPlanner(Settings.from_params(DEFAULTS), FOOTPRINT)
        path = planner.plan(Pose2D(*start), Pose2D(*goal), known, seed)
        (x, angle), = crossings(path, WALL_Y)
        # the map's cells stand for the door's jambs to within half a cell
        assert abs(x - centre) <= RESOLUTION / 2.0 + 0.01
        assert angle <= 0.1
        # centred and square, the footprint keeps (1.4 - 0.59) / 2 = 0.405 m either side, less the offset
        # and the tilt: 0.3 m is what is left at most tilt and offset
        hits = colliding_poses(FOOTPRINT, turn_then_drive(path.poses, 5), world.obstacles, 0.3)
        assert len(hits) == 0, f"seed {seed}: within 0.3 m of the wall at {hits[0]}"


def test_the_path_takes_the_short_way_round_for_every_seed(make_planner, robot, two_ways_world):
    """The short way passes a narrower gap (1.6 m) than the long way (2 m): clearance costs must not send
    the path the long way. Above the box the footprint's centre stays at least its inscribed radius over
    the box's top, so any path that way is at least as long as the taut string over its two top corners."""
    x0, x1, y0, y1 = TWO_WAYS_BLOCK
    task = two_ways_world.tasks[0]
    r = robot.footprint.inscribed_radius
    over = (math.hypot(x0 - task.start.x, y1 + r - task.start.y) + (x1 - x0)
            + math.hypot(task.goal.x - x1, y1 + r - task.goal.y))
    planner = make_planner()
    for seed in range(10):
        path = plan(planner, two_ways_world, seed)
        below = [y for x, y in path.xy if x0 <= x <= x1]
        assert below and max(below) < y0, f"seed {seed} does not pass under the box"
        assert path.length() < over
        hits = colliding_poses(robot.footprint, turn_then_drive(path.poses, 5), two_ways_world.obstacles, 0.1)
        assert len(hits) == 0


def test_the_route_does_not_depend_on_the_seed(make_planner, two_ways_world):
    planner = make_planner()
    first = plan(planner, two_ways_world, 0)
    assert planner.diagnostics()["status"] == "route"
    for seed in (1, 7):
        np.testing.assert_array_equal(plan(planner, two_ways_world, seed).poses, first.poses)


def test_where_the_footprint_cannot_turn_on_the_route_ompl_drives_that_stretch(make_planner, robot, pillar_world):
    """Turning left on the spot at the start towards the goal would hit the pillar: OMPL finds another
    way for that stretch, the rest follows the route, and the whole path keeps the footprint clear."""
    planner = make_planner()
    paths = [plan(planner, pillar_world, seed) for seed in (0, 1, 0)]
    assert planner.diagnostics()["status"] == "route with 1 stretch by RRTConnect"
    np.testing.assert_array_equal(paths[0].poses, paths[2].poses)  # the stretch is seeded
    task = pillar_world.tasks[0]
    for path in paths[:2]:
        np.testing.assert_allclose(path.poses[[0, -1]], [task.start.as_array(), task.goal.as_array()], atol=1e-9)
        hits = colliding_poses(robot.footprint, turn_then_drive(path.poses, 10), pillar_world.obstacles, 0.05)
        assert len(hits) == 0


def test_a_start_facing_the_end_of_a_dead_end_backs_out_of_it(make_planner, robot, pocket_world):
    planner = make_planner()
    path = plan(planner, pocket_world, 0)
    assert planner.diagnostics()["status"].endswith("(reversing)")
    step = path.xy[1] - path.xy[0]
    assert math.cos(math.atan2(step[1], step[0]) - path.poses[1, 2]) < 0.0  # it sets off backwards
    hits = colliding_poses(robot.footprint, turn_then_drive(path.poses, 10), pocket_world.obstacles, 0.05)
    assert len(hits) == 0
    with pytest.raises(PlanningFailed, match="no path found"):
        # at the safety margin alone: closer to the pocket's walls the footprint could turn in it
        plan(make_planner(allow_reversing=False, search_iterations=2000, min_safety_margin=DEFAULTS["safety_margin"]),
             pocket_world, 0)


def test_a_door_too_narrow_for_the_safety_margin_is_crossed_at_the_smaller_margin():
    """A 0.9 m door leaves the 0.59 m wide footprint 0.155 m a side: no route at the 0.25 m safety margin,
    one at the 0.05 m ``min_safety_margin``, through the door's middle."""
    world = door_world(5.0, width=0.9)
    start, goal = world.tasks[0].start, world.tasks[0].goal
    planner = OmplPlanner(Settings.from_params(DEFAULTS), FOOTPRINT)
    path = planner.plan(start, goal, known_map(world), 0)
    assert planner.diagnostics()["status"].endswith("(no path at margin 0.25 m)")
    assert planner.diagnostics()["safety_margin"] == DEFAULTS["min_safety_margin"] == 0.05
    (x, angle), = crossings(path, WALL_Y)
    assert abs(x - 5.0) <= RESOLUTION / 2.0 + 0.01 and angle <= 0.1
    assert len(colliding_poses(FOOTPRINT, turn_then_drive(path.poses, 5), world.obstacles, 0.05)) == 0

    strict = OmplPlanner(Settings.from_params({**DEFAULTS, "min_safety_margin": 0.25}), FOOTPRINT)
    with pytest.raises(PlanningFailed, match="no way from start"):
        strict.plan(start, goal, known_map(world), 0)
    assert strict.diagnostics()["status"] == "no route"


def test_straightening_goes_on_past_a_segment_of_infinite_cost():
    """A route along the footprint's limit may graze a lethal spot between two of its cells. That segment
    stays (no shortcut over the spot is finite), and the straight run beyond it is still shortcut."""
    route = np.column_stack([np.arange(13) * 0.5, np.zeros(13)])  # x = 0, 0.5, ..., 6 m along y = 0
    spot = np.array([1.25, 0.0])  # on the segment from x = 1 to 1.5 m

    def rate(xy: np.ndarray, heading: np.ndarray) -> np.ndarray:
        return np.where(np.hypot(*(xy - spot).T) < 0.01, np.inf, 1.0)

    kept = straightened(PathCost(rate, 0.01), route)
    np.testing.assert_array_equal(kept, route[[0, 2, 3, 12]])


def test_the_straightened_route_of_a_disc_is_the_taut_string_round_the_corners(two_ways_world):
    """With length alone as the cost, the route of a disc of radius r under the box is the taut string:
    tangent to the circles of radius r round the box's two lower corners, along their arcs, and straight
    between them. The map measures distances from its occupied cells' centres, which lie half a cell
    inside the box's edges (on cell boundaries here): those are the corners."""
    x0, x1, y0, _ = np.array(TWO_WAYS_BLOCK) + np.array([1, -1, 1, -1]) * RESOLUTION / 2.0
    task = two_ways_world.tasks[0]
    r = 0.3
    grid = ClearanceGrid.of(known_map(two_ways_world))
    cost = PathCost(lambda xy, heading: np.where(grid.distance_at(xy) >= r, 1.0, np.inf), grid.resolution)
    rate = np.where(grid.distance >= r, 1.0, np.inf)
    route = cheapest_route(grid, rate, task.start.as_array()[:2], task.goal.as_array()[:2])
    taut = Path.from_xy(relaxed(cost, straightened(cost, route), 0.4, 0.005)).length()

    def side(point: tuple[float, float], corner: tuple[float, float]) -> float:
        """Tangent from ``point`` to the circle round ``corner``, then its arc down to the circle's bottom."""
        d = math.hypot(point[0] - corner[0], point[1] - corner[1])
        towards = math.atan2(point[1] - corner[1], abs(point[0] - corner[0]))  # above the corner: positive
        return math.sqrt(d * d - r * r) + r * (math.pi / 2.0 - math.acos(r / d) + towards)

    expected = side((task.start.x, task.start.y), (x0, y0)) + (x1 - x0) + side((task.goal.x, task.goal.y), (x1, y0))
    assert expected - 0.01 <= taut <= expected + 0.02  # a polyline is a little longer than the arcs


def test_a_corner_arc_is_tangent_to_both_segments_at_its_radius():
    before, corner, after = np.array([0.0, 0.0]), np.array([2.0, 0.0]), np.array([2.0, 2.0])
    states = arc(before, corner, after, 0.5)
    np.testing.assert_allclose(states[0], [1.5, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(states[-1], [2.0, 0.5, math.pi / 2.0], atol=1e-12)
    np.testing.assert_allclose(np.hypot(*(states[:, :2] - [1.5, 0.5]).T), 0.5, atol=1e-12)
    heading = np.arctan2(*(states[:, :2] - [1.5, 0.5]).T[::-1]) + math.pi / 2.0  # along the circle, anticlockwise
    np.testing.assert_allclose(np.cos(states[:, 2] - heading), 1.0, atol=1e-12)
    assert arc(before, corner, after, 1.5) is None  # its tangent points would lie past the segments' halves


def test_the_axis_discs_of_a_rectangle_touch_its_ends():
    np.testing.assert_allclose(axis(FOOTPRINT), [-0.155, 0.0, 0.155], atol=1e-12)
    np.testing.assert_allclose(axis(Footprint.rectangle(0.5, 0.5)), [0.0], atol=1e-12)


def test_a_goal_in_the_start_s_cell_is_reached_from_the_start(make_planner, gap_world):
    start, goal = Pose2D(1.0, 1.0, 0.0), Pose2D(1.02, 1.0, 0.0)  # one 5 cm cell holds both
    path = make_planner().plan(start, goal, known_map(gap_world), 0)
    np.testing.assert_allclose(path.poses[[0, -1]], [start.as_array(), goal.as_array()], atol=1e-12)
