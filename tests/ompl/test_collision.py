"""The fcl collision world of a known map and the grown footprint, against independent geometry."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from lpbench_core.geometry import Footprint, Pose2D
from lpbench_core.worlds import load_world
from lpbench_ompl.collision import BOUNDARY, SENSED, Body, CollisionWorld, PoseChecker, inflate

from .conftest import known_map
from .footprint_check import colliding_poses


def _distance_to_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance (m) from each point outside a convex polygon to its boundary."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("pkd,kd->pk", points[:, None, :] - a, ab) / (ab**2).sum(axis=1), 0.0, 1.0)
    nearest = a + t[..., None] * ab
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


def test_the_grown_footprint_contains_the_exact_offset_and_barely_exceeds_it(robot):
    margin = 0.1
    grown = inflate(robot.footprint.vertices, margin)
    d = _distance_to_polygon(grown, robot.footprint.vertices)
    assert d.min() >= margin - 1e-12
    assert d.max() <= 1.02 * margin
    assert Footprint(grown).inscribed_radius == pytest.approx(robot.footprint.inscribed_radius + margin)
    np.testing.assert_array_equal(inflate(robot.footprint.vertices, 0.0), robot.footprint.vertices)


def test_collisions_and_distances_agree_with_the_obstacle_geometry(robot, gap_world):
    world = CollisionWorld(known_map(gap_world))
    body = Body(robot.footprint.vertices)
    rng = np.random.default_rng(0)
    poses = rng.uniform([0.6, 0.6, -np.pi], [11.4, 5.4, np.pi], (300, 3))
    expected = {tuple(p) for p in colliding_poses(robot.footprint, poses, gap_world.obstacles)}
    found = {tuple(p) for p in poses if world.collides(body.at(*p))}
    assert found == expected and 0 < len(found) < len(poses)
    # the desk's west side is 0.2 m east of a footprint facing +x at x = 0.75
    near = world.nearest(body.at(*Pose2D(2.5 - 0.8 * np.cos(0.3) - 0.2 - 0.45, 5.0, 0.3).as_array()))
    assert near.name == "obstacle 'desk_3'"


def test_each_object_is_named_in_overlaps(robot, gap_world):
    known = known_map(gap_world).with_points(np.array([[8.0, 3.0], [8.01, 3.01], [8.2, 3.0]]))
    world = CollisionWorld(known)
    body = Body(robot.footprint.vertices)
    assert world.overlapping(body.at(6.0, 1.0, 0.0)) == ["obstacle 'wall'"]
    assert world.overlapping(body.at(8.0, 3.0, 0.0)) == [SENSED]
    assert world.overlapping(body.at(0.2, 3.0, 0.0)) == [BOUNDARY]
    # the points fill the 5 cm cells spanning y = 3.00-3.05 m
    assert world.nearest(body.at(8.0, 4.0, 0.0)).distance == pytest.approx(4.0 - 0.293 - 3.05, abs=1e-6)
    assert world.overlapping(body.at(9.5, 4.5, 0.0)) == []


@pytest.mark.parametrize("name", ["playground", "office", "warehouse"])
def test_the_distance_transform_shortcut_agrees_with_fcl(robot, name):
    world = load_world(Path(str(resources.files("lpbench_worlds") / f"{name}.yaml")))
    rng = np.random.default_rng(1)
    x0, y0, x1, y1 = world.bounds
    known = known_map(world).with_points(rng.uniform([x0, y0], [x1, y1], (40, 2)))
    collisions = CollisionWorld(known)
    body = Body(inflate(robot.footprint.vertices, 0.25))
    check = PoseChecker(collisions, body)
    poses = rng.uniform([x0, y0, -np.pi], [x1, y1, np.pi], (3000, 3))
    expected = np.array([not collisions.collides(body.at(*p)) for p in poses])
    assert [check(*p) for p in poses] == expected.tolist()
    assert 0.2 < expected.mean() < 0.9
    for chunk in np.array_split(np.arange(len(poses)), 300):
        assert check.all_free(poses[chunk]) == expected[chunk].all()
