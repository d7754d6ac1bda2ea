"""The OMPL planner on small worlds: collision-free, reproducible, and failing with readable reasons."""

from __future__ import annotations

import hashlib
import math
import pathlib
import re
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from lpbench_core.errors import PlanningFailed, UserError
from lpbench_core.geometry import Path, Pose2D
from lpbench_core.interfaces import GlobalPlanner
from lpbench_core.worlds import Obstacle, parse_world
from lpbench_ompl.collision import PoseChecker
from lpbench_ompl.plugin import DEFAULTS, lpbench_global_planners

from . import conftest
from .conftest import known_map
from .footprint_check import turn_then_drive, colliding_poses, inside_footprint

CHECK_MARGIN = 0.05
"""Clearance (m) every checked pose must keep: half the default safety margin, so what OMPL's discrete
motion checks could miss between two states is allowed for."""


def assert_collision_free(path: Path, footprint, obstacles, margin: float = CHECK_MARGIN) -> None:
    poses = turn_then_drive(path.poses, 5)
    hits = colliding_poses(footprint, poses, obstacles, margin)
    assert len(hits) == 0, f"{len(hits)} of {len(poses)} poses within {margin} m of an obstacle, first {hits[0]}"


def plan(planner, world, seed: int = 7, known=None) -> Path:
    task = world.tasks[0]
    return planner.plan(task.start, task.goal, known if known is not None else known_map(world), seed)


def test_the_component_lists_every_parameter_and_builds_a_global_planner(robot):
    (component,) = lpbench_global_planners()
    assert component.name == "ompl"
    assert dict(component.defaults) == DEFAULTS
    assert isinstance(component.factory(dict(component.defaults), robot), GlobalPlanner)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("planner", "RRTconect", "unknown OMPL planner 'RRTconect'; did you mean 'RRTConnect'"),
        ("state_space", "reeds-shepp", "did you mean 'reeds_shepp'?"),
        ("objective", "length", "choose one of: path_length, path_length_clearance"),
        ("time_limit", 0.0, "time_limit must be positive"),
        ("safety_margin", -0.1, "safety_margin must not be negative"),
        ("route", "gird", "unknown route 'gird'; did you mean 'grid'"),
        ("inflation_radius", -1.0, "inflation_radius must not be negative"),
    ],
)
def test_bad_parameters_are_user_errors(make_planner, key, value, message):
    with pytest.raises(UserError, match=re.escape(message)):
        make_planner(**{key: value})


@pytest.mark.parametrize(("route", "status", "spent"), [("grid", "route", "route_time_s"),
                                                       ("none", "Exact solution", "solve_time_s")])
def test_the_path_runs_from_start_to_goal_clear_of_every_obstacle(make_planner, robot, gap_world, route, status,
                                                                 spent):
    planner = make_planner(route=route)
    path = plan(planner, gap_world)
    task = gap_world.tasks[0]
    np.testing.assert_allclose(path.poses[0], task.start.as_array(), atol=1e-9)
    np.testing.assert_allclose(path.poses[-1], task.goal.as_array(), atol=1e-9)
    steps = np.linalg.norm(np.diff(path.xy, axis=0), axis=1)
    assert steps.max() <= DEFAULTS["waypoint_spacing"] + 1e-9
    assert path.length() > task.start.distance_to(task.goal)  # it has to go round the wall
    assert_collision_free(path, robot.footprint, gap_world.obstacles)
    d = planner.diagnostics()
    assert d["status"] == status
    assert d["path_length"] == pytest.approx(path.length())
    assert 0.0 < d[spent] <= d["planning_time_s"]
    assert d["safety_margin"] == DEFAULTS["safety_margin"]


@pytest.mark.parametrize(
    "params",
    [
        {"planner": "RRTstar", "refine_iterations": 300},
        {"planner": "BITstar", "objective": "path_length_clearance"},
        {"state_space": "reeds_shepp"},
        {"state_space": "dubins", "simplify": False},
    ],
    ids=["RRTstar", "BITstar-clearance", "reeds_shepp", "dubins"],
)
def test_other_planners_and_spaces_give_collision_free_paths(make_planner, robot, gap_world, params):
    path = plan(make_planner(**params), gap_world)
    assert_collision_free(path, robot.footprint, gap_world.obstacles)


def test_car_like_spaces_keep_the_heading_along_the_motion(make_planner, gap_world):
    path = plan(make_planner(state_space="dubins", simplify=False), gap_world)
    heading = np.arctan2(np.diff(path.xy[:, 1]), np.diff(path.xy[:, 0]))
    off = np.abs(np.angle(np.exp(1j * (heading - path.poses[:-1, 2]))))
    assert np.median(off) < 0.1


def test_with_ompl_all_the_way_the_same_seed_gives_the_same_path_and_another_seed_another(make_planner, gap_world):
    planner = make_planner(route="none")
    first = plan(planner, gap_world, seed=3)
    np.testing.assert_array_equal(plan(planner, gap_world, seed=3).poses, first.poses)
    np.testing.assert_array_equal(plan(make_planner(route="none"), gap_world, seed=3).poses, first.poses)
    assert not np.array_equal(plan(planner, gap_world, seed=4).poses, first.poses)


def test_an_optimising_planner_is_reproducible_through_its_iteration_budget(make_planner, gap_world):
    planner = make_planner(planner="RRTstar", refine_iterations=300)
    first = plan(planner, gap_world, seed=0)
    np.testing.assert_array_equal(plan(planner, gap_world, seed=0).poses, first.poses)


@pytest.mark.parametrize(
    ("world", "overrides"),
    [("GAP_WORLD", {}), ("PILLAR_WORLD", {}), ("GAP_WORLD", {"route": "none"})],
    ids=["route", "route-with-an-ompl-stretch", "ompl-all-the-way"],
)
def test_the_same_seed_gives_the_same_path_in_a_fresh_process(make_planner, world, overrides):
    script = textwrap.dedent(
        f"""
        import hashlib
        from lpbench_core.robot import load_robot
        from lpbench_core.worlds import parse_world
        from lpbench_ompl.plugin import make_ompl
        from tests.ompl.conftest import {world}, TEST_PARAMS, known_map
        world = parse_world({world})
        task = world.tasks[0]
        planner = make_ompl({{**TEST_PARAMS, **{overrides!r}}}, load_robot())
        path = planner.plan(task.start, task.goal, known_map(world), 3)
        print(hashlib.sha256(path.poses.tobytes()).hexdigest())
        """
    )
    root = pathlib.Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd=root)
    here = plan(make_planner(**overrides), parse_world(getattr(conftest, world)), seed=3)
    assert out.stdout.strip() == hashlib.sha256(here.poses.tobytes()).hexdigest()
    assert out.stderr == ""  # OMPL's console output is silenced


def test_a_walled_off_goal_fails_at_once_for_want_of_a_route(make_planner, walled_world):
    planner = make_planner()
    with pytest.raises(PlanningFailed, match=r"no way from start \(2\.00, 2\.50\) to goal \(10\.00, 2\.50\) on the map"):
        plan(planner, walled_world)
    assert planner.diagnostics()["status"] == "no route"
    assert planner.diagnostics()["solve_time_s"] == 0.0  # OMPL is not asked
    assert math.isnan(planner.diagnostics()["path_length"])


def test_with_ompl_all_the_way_a_walled_off_goal_fails_after_the_same_work_on_a_slower_machine(
        make_planner, walled_world, monkeypatch):
    checks = []
    for delay in (0.0, 20e-6):  # s of extra work per collision check: a machine several times slower
        spent = slowed_checks(monkeypatch, delay)
        planner = make_planner(route="none", search_iterations=1500)
        with pytest.raises(PlanningFailed, match=r"no path found in 1500 iterations by RRTConnect"):
            plan(planner, walled_world)
        checks.append(spent[0])
        assert planner.diagnostics()["status"] in ("Timeout", "Approximate solution")
        assert math.isnan(planner.diagnostics()["path_length"])
    assert checks[0] == checks[1] > 1500


def test_a_search_the_time_limit_ends_says_so(make_planner, walled_world):
    planner = make_planner(route="none", time_limit=0.3, search_iterations=0)
    with pytest.raises(PlanningFailed, match=r"no path found within the time limit of 0\.3 s by RRTConnect"):
        plan(planner, walled_world)


def slowed_checks(monkeypatch: pytest.MonkeyPatch, delay: float) -> list[int]:
    """Make every pose check of the OMPL planner take ``delay`` s more; returns a list whose one item counts
    the checks."""
    spent = [0]
    check = PoseChecker.__call__

    def slowed(self: PoseChecker, x: float, y: float, yaw: float) -> bool:
        spent[0] += 1
        until = time.perf_counter() + delay
        while time.perf_counter() < until:
            pass
        return check(self, x, y, yaw)

    monkeypatch.setattr(PoseChecker, "__call__", slowed)
    return spent


@pytest.mark.parametrize(
    ("goal", "message"),
    [
        (Pose2D(2.5, 5.0, 0.0), r"goal \(2\.50, 5\.00\) is in collision with obstacle 'desk_3'"),
        (Pose2D(6.2, 2.0, 0.0), r"goal \(6\.20, 2\.00\) is in collision with obstacle 'wall'"),
        (Pose2D(12.5, 3.0, 0.0), r"goal \(12\.50, 3\.00\) is outside the map \[0, 12\] x \[0, 6\]"),
        (Pose2D(11.8, 3.0, 0.0), r"goal \(11\.80, 3\.00\) is in collision with the map boundary"),
    ],
)
def test_an_impossible_goal_fails_naming_what_is_in_the_way(make_planner, gap_world, goal, message):
    planner = make_planner()
    with pytest.raises(PlanningFailed, match=message):
        planner.plan(gap_world.tasks[0].start, goal, known_map(gap_world), 0)
    assert planner.diagnostics()["status"] == "invalid goal"


def test_a_start_in_collision_fails(make_planner, gap_world):
    with pytest.raises(PlanningFailed, match=r"start \(3\.00, 3\.20\) is in collision with obstacle 'pillar'"):
        make_planner().plan(Pose2D(3.0, 3.2), gap_world.tasks[0].goal, known_map(gap_world), 0)


def test_a_start_inside_the_safety_margin_lowers_the_margin_for_that_plan(make_planner, robot, gap_world):
    start = Pose2D(1.0, 0.293 + 0.04, 0.0)  # 4 cm from the map boundary, alongside it
    planner = make_planner(motion_model="holonomic")
    path = planner.plan(start, gap_world.tasks[0].goal, known_map(gap_world), 0)
    assert planner.diagnostics()["safety_margin"] == pytest.approx(0.9 * 0.04, abs=1e-6)
    assert_collision_free(path, robot.footprint, gap_world.obstacles, margin=0.0)


def test_replanning_avoids_sensed_points_missing_from_the_map(make_planner, robot, gap_world):
    """A crate not on the map closes the gap; its sensed outline blocks the planner, which goes round it."""
    crate = Obstacle(id="crate", shape="box", x=4.5, y=1.2, size=(0.6, 2.4, 1.0))
    sensed = crate.outline()
    edges = np.linspace(0.0, 1.0, 30, endpoint=False)[:, None]
    points = np.vstack([a + edges * (b - a) for a, b in zip(sensed, np.roll(sensed, -1, axis=0))])
    known = known_map(gap_world)
    planner = make_planner()
    before = plan(planner, gap_world, known=known)
    assert inside_footprint(robot.footprint, turn_then_drive(before.poses, 5), points).any()  # the old path hits it
    after = plan(planner, gap_world, known=known.with_points(points))
    assert not inside_footprint(robot.footprint, turn_then_drive(after.poses, 5), points).any()
    assert_collision_free(after, robot.footprint, gap_world.obstacles + (crate,), margin=0.0)


def test_the_collision_world_is_built_once_per_map(make_planner, gap_world):
    planner = make_planner()
    known = known_map(gap_world)
    assert planner.world(known) is planner.world(known)
    assert planner.world(known.with_points(np.array([[4.0, 4.0]]))) is not planner.world(known)


def test_a_diff_drive_path_heads_along_its_segments(make_planner, gap_world):
    path = plan(make_planner(), gap_world)
    step = np.diff(path.xy, axis=0)
    moving = np.linalg.norm(step, axis=1) > 1e-9
    travel = np.arctan2(step[:, 1], step[:, 0])[moving]
    heading = path.poses[1:, 2][moving][:-1]  # the goal keeps its own heading
    assert np.allclose(np.abs(np.cos(heading - travel[:-1])), 1.0, atol=1e-9)  # forwards, or reversing
    assert np.linalg.norm(step, axis=1).max() <= DEFAULTS["waypoint_spacing"] + 1e-9


def test_a_start_with_room_to_turn_only_inside_the_safety_margin_is_planned_with_the_narrow_margin(make_planner,
                                                                                                   robot):
    # The base's side 0.30 m from a long wall: a 0.5 rad turn either way swings a corner 0.18 m towards it,
    # which the footprint grown by the 0.25 m safety margin has no room for, and the one grown by 0.05 m has.
    world = parse_world({
        "name": "beside_a_wall", "bounds": [0.0, 0.0, 10.0, 5.0],
        "obstacles": [{"id": "wall", "size": [8.0, 0.2], "center": [5.0, 3.0]}],
        "tasks": [{"name": "away", "start": [3.0, 2.9 - 0.30 - 0.293, 0.0], "goal": [8.0, 1.0, -1.57]}],
    })
    planner = make_planner()
    path = plan(planner, world)
    np.testing.assert_allclose(path.poses[0], world.tasks[0].start.as_array(), atol=1e-9)
    np.testing.assert_allclose(path.poses[-1], world.tasks[0].goal.as_array(), atol=1e-9)
    assert_collision_free(path, robot.footprint, world.obstacles, margin=0.0)
    assert planner.diagnostics()["status"].endswith("(no room to turn at the start at margin 0.25 m)")


def test_a_diff_drive_with_no_room_to_turn_fails_at_once(make_planner, gap_world):
    start = Pose2D(1.0, 0.293 + 0.04, 0.0)  # alongside the boundary: its corners hit it when it turns
    with pytest.raises(PlanningFailed, match=r"start \(1\.00, 0\.33\) has no room to turn on the spot"):
        make_planner().plan(start, gap_world.tasks[0].goal, known_map(gap_world), 0)
