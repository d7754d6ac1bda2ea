"""Homotopy classes of paths and the roadmap that finds paths in them (lpbench_teb.homotopy)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_teb.homotopy import (
    clear_segments, roadmap_nodes, roadmap_paths, same_class, winding,
)
from tests.teb.conftest import box, wall

START, GOAL = np.array([0.0, 0.0]), np.array([4.0, 0.0])
CLEARANCE = 0.5
HEADING = 0.45


def segment_gaps(path: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The distance (m) from each of ``points`` to the polyline ``path``."""
    gaps = []
    for a, b in zip(path[:-1], path[1:]):
        d = b - a
        t = np.clip((points - a) @ d / (d @ d), 0.0, 1.0)
        gaps.append(np.linalg.norm(points - (a + t[:, None] * d), axis=1))
    return np.min(gaps, axis=0)


def all_classes(nodes: np.ndarray, points: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """Every path through the roadmap, found depth first as teb does, reduced to the shortest of each class."""
    along = (nodes[-1] - nodes[0]) / np.linalg.norm(nodes[-1] - nodes[0])
    edges = {a: [b for b in range(len(nodes)) if b != a
                 and (nodes[b] - nodes[a]) @ along > HEADING * np.linalg.norm(nodes[b] - nodes[a])
                 and clear_segments(nodes[a:a + 1], nodes[b:b + 1], points, CLEARANCE)[0]]
             for a in range(len(nodes) - 1)}
    found: list[tuple[float, np.ndarray]] = []

    def walk(route: list[int]) -> None:
        if route[-1] == len(nodes) - 1:
            path = nodes[route]
            length, angles = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()), winding(path, points)
            same = [i for i, (_, other) in enumerate(found) if same_class(other, angles)]
            if not same:
                found.append((length, angles))
            elif length < found[same[0]][0]:
                found[same[0]] = (length, angles)
            return
        for b in edges[route[-1]]:
            if b not in route:
                walk([*route, b])

    walk([0])
    return sorted(found, key=lambda entry: entry[0])


def test_winding_angles_tell_the_two_sides_of_an_obstacle_apart():
    marker = np.array([[2.0, 0.0]])
    left, right = np.array([START, [2.0, 1.0], GOAL]), np.array([START, [2.0, -1.0], GOAL])
    assert winding(left, marker)[0] == pytest.approx(-math.pi)  # clockwise seen from the marker
    assert winding(right, marker)[0] == pytest.approx(math.pi)
    assert not same_class(winding(left, marker), winding(right, marker))
    wide_left = np.array([START, [1.0, 2.5], [3.0, 2.0], GOAL])
    assert same_class(winding(left, marker), winding(wide_left, marker))
    loop = np.array([START, [3.0, -1.0], [3.0, 1.0], [1.0, 1.0], START])  # round the marker once
    assert winding(loop, marker)[0] == pytest.approx(2 * math.pi)


def test_a_path_laid_across_an_obstacle_is_in_a_class_of_its_own():
    points = box(2.0, 0.0, 0.3, 0.3)
    across, left, right = (winding(np.array([START, [2.0, y], GOAL]), points) for y in (0.0, 1.0, -1.0))
    assert not same_class(across, left) and not same_class(across, right) and not same_class(left, right)
    assert same_class(left, winding(np.array([START, [1.0, 1.5], [3.0, 0.8], GOAL]), points))


def test_a_segment_passes_when_no_point_is_nearer_than_its_clearance():
    points = np.array([[1.0, 0.6], [3.0, -0.4]])
    a, b = np.array([[0.0, 0.0], [2.5, 0.0]]), np.array([[2.0, 0.0], [4.0, 0.0]])
    assert clear_segments(a, b, points, CLEARANCE).tolist() == [True, False]
    assert clear_segments(a, b, points, np.array([0.7, 0.3])).tolist() == [False, True]  # one clearance a point


def test_roadmap_nodes_are_drawn_in_the_rectangle_along_start_to_goal():
    goal = np.array([3.0, 4.0])  # 5 m away, heading 53°
    nodes = roadmap_nodes(START, goal, 200, 6.0, 1.5, np.random.default_rng(7))
    assert len(nodes) == 202 and (nodes[0] == START).all() and (nodes[-1] == goal).all()
    along, across = goal / 5.0, np.array([-goal[1], goal[0]]) / 5.0
    u, v = nodes[1:-1] @ along, nodes[1:-1] @ across
    assert u.min() >= -1.25 and u.max() <= 6.25 and np.abs(v).max() <= 3.0
    assert u.min() < -1.0 and u.max() > 6.0 and np.abs(v).max() > 2.8  # the whole rectangle, not a part of it
    again = roadmap_nodes(START, goal, 200, 6.0, 1.5, np.random.default_rng(7))
    assert (again == nodes).all()


def test_the_roadmap_finds_a_path_on_each_side_of_a_box_keeping_clear_of_it():
    points = box(2.0, 0.0, 0.3, 0.3)
    nodes = roadmap_nodes(START, GOAL, 15, 6.0, 1.0, np.random.default_rng(1))
    paths = roadmap_paths(nodes, points, CLEARANCE, HEADING)
    assert len(paths) == 2
    sides = {int(np.sign(np.interp(2.0, path[:, 0], path[:, 1]))) for path, _ in paths}
    assert sides == {1, -1}
    for path, angles in paths:
        assert (path[0] == START).all() and (path[-1] == GOAL).all()
        assert segment_gaps(path, points).min() >= CLEARANCE
        assert (np.diff(path, axis=0) @ np.array([1.0, 0.0]) > 0).all()  # every edge heads forward
        assert np.allclose(angles, winding(path, points))
    lengths = [np.linalg.norm(np.diff(path, axis=0), axis=1).sum() for path, _ in paths]
    assert lengths == sorted(lengths)


@pytest.mark.parametrize("seed", range(6))
def test_the_roadmap_gives_the_shortest_path_of_every_class_a_depth_first_search_finds(seed):
    rng = np.random.default_rng(seed)  # two boxes, one behind the other, each somewhere across the way
    points = np.vstack([box(x, rng.uniform(-1.2, 1.2), 0.15, 0.15) for x in (1.3, 2.7)])
    nodes = roadmap_nodes(START, GOAL, 30, 6.0, 1.0, rng)
    paths = roadmap_paths(nodes, points, CLEARANCE, HEADING)
    expected = all_classes(nodes, points)
    assert len(paths) == len(expected)
    for (path, angles), (length, other) in zip(paths, expected):
        assert np.linalg.norm(np.diff(path, axis=0), axis=1).sum() == pytest.approx(length)
        assert same_class(angles, other)


def test_a_wall_across_the_way_leaves_the_roadmap_no_path():
    points = wall((2.0, -4.0), (2.0, 4.0))
    nodes = roadmap_nodes(START, GOAL, 15, 6.0, 1.0, np.random.default_rng(3))
    assert roadmap_paths(nodes, points, CLEARANCE, HEADING) == []
