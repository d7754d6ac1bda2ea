"""The world file loader: shorthands, moving obstacles, the known map, and the mistakes it refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.maps import KnownMap
from lpbench_core.worlds import parse_world


def world(**changes):
    data = {
        "name": "w",
        "bounds": [0, 0, 10, 6],
        "obstacles": [{"id": "wall", "center": [5, 3], "size": [0.2, 2, 1]},
                      {"id": "post", "shape": "cylinder", "center": [2, 2], "radius": 0.3, "repeat": {"count": 3, "step": [2, 0]}}],
        "tasks": [{"name": "main", "start": [1, 1, 4.0], "goal": [9, 5, 0]}],
        "variants": {
            "unmapped": {"add": [{"id": "box", "center": [5, 5], "size": [1, 1]}], "remove": ["wall"]},
            "moving": {"add": [{"id": "walker", "shape": "cylinder", "radius": 0.25, "waypoints": [[1, 4], [5, 4]],
                                "speed": 1.0, "loop": False}]},
        },
    }
    data.update(changes)
    return parse_world(data)


def test_shorthands_variants_and_the_known_map():
    w = world()
    assert [o.id for o in w.obstacles] == ["wall", "post_0", "post_1", "post_2"]
    assert w.tasks[0].start.yaw == pytest.approx(4.0 - 2 * math.pi)  # headings are wrapped into [-pi, pi)
    unmapped = w.instance("unmapped")
    assert {o.id for o in unmapped.obstacles} == {"post_0", "post_1", "post_2", "box"}
    assert [o.id for o in unmapped.mapped_obstacles] == ["post_0", "post_1", "post_2"]
    known = KnownMap.from_obstacles(unmapped.mapped_obstacles, w.bounds, 0.05)
    assert known.occupied(np.array([[2.0, 2.0], [6.0, 2.0]])).all()
    assert not known.occupied(np.array([[5.0, 5.0], [5.0, 3.0]])).any()  # unmapped box, removed wall
    assert known.occupied(np.array([[-1.0, 0.0]])).all()  # outside the map counts as occupied
    assert w.variants["static"].add == ()


def test_the_known_map_outlines_its_obstacles_as_points():
    w = world()
    known = KnownMap.from_obstacles(w.instance("static").mapped_obstacles[:1], w.bounds, 0.05)  # the wall
    points = known.outline_points(0.03)
    # 0.2 m sides in ceil(0.2 / 0.03) = 7 steps, 2 m sides in 67: every corner and no point twice
    assert len(points) == 2 * 7 + 2 * 67 == len(np.unique(points.round(9), axis=0))
    for corner in ([4.9, 2.0], [5.1, 2.0], [5.1, 4.0], [4.9, 4.0]):
        assert np.isclose(points, corner).all(axis=1).any()
    on_x_side = np.isclose(np.abs(points[:, 0] - 5.0), 0.1)
    on_y_side = np.isclose(np.abs(points[:, 1] - 3.0), 1.0)
    assert (on_x_side | on_y_side).all()
    ordered = np.vstack([points, points[:1]])
    assert np.linalg.norm(np.diff(ordered, axis=0), axis=1).max() <= 0.03


def test_a_moving_obstacle_walks_its_waypoints_back_and_forth():
    walker = world().instance("moving").obstacles[-1]
    assert walker.moves and (walker.x, walker.y) == (1.0, 4.0)  # centre defaults to the first waypoint
    assert walker.position_at(0.0) == (1.0, 4.0)
    assert walker.position_at(2.5) == pytest.approx((3.5, 4.0))
    assert walker.position_at(6.0) == pytest.approx((3.0, 4.0))  # on the way back
    assert walker.position_at(8.0) == pytest.approx((1.0, 4.0))


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"variants": {"v": {"remove": ["nothing"]}}}, "removes obstacles that do not exist: nothing"),
        ({"variants": {"v": {"add": [{"id": "wall", "center": [1, 1], "size": [1, 1]}]}}}, "already has: wall"),
        ({"variants": {"v": {"arm_trajectory": {"times": [0, 2, 1], "joints": [[0] * 6] * 3}}}}, "must increase"),
        ({"variants": {"v": {"arm_trajectory": {"times": [0, 1], "joints": [[0] * 6]}}}}, "as many joint rows"),
        ({"obstacles": [{"id": "a", "center": [1, 1], "size": [1, 1]}, {"id": "a", "center": [2, 2], "size": [1, 1]}]},
         "duplicate obstacle ids a"),
        ({"obstacles": [{"id": "a", "shape": "cone", "center": [1, 1]}]}, r"obstacles\[0\].shape: unknown value 'cone'; did you mean 'cylinder'"),
        ({"obstacles": [{"id": "a", "center": [1, 1], "size": [1, -1]}]}, r"obstacles\[0\].size\[1\]: must be a number > 0, got -1"),
        ({"tasks": []}, r"tasks: must be a list of 1\+ \(a task mapping\), got 0 items"),
        ({"bounds": None}, r"bounds: must be a list of 4 \(a number\), got None"),
    ],
)
def test_mistakes_are_refused_with_a_reason(changes, words):
    with pytest.raises(UserError, match=words):
        world(**changes)
