"""Footprint-to-obstacle distances against a brute-force nearest-neighbour search on sampled outlines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from lpbench_pybullet.clearance import FootprintClearance
from scipy.spatial import cKDTree

from lpbench_core.geometry import Footprint, Pose2D

FOOTPRINT = Footprint.rectangle(0.9, 0.586)


def boundary(polygon: np.ndarray, per_edge: int = 400) -> np.ndarray:
    s = np.linspace(0.0, 1.0, per_edge, endpoint=False)[:, None, None]
    start, end = polygon, np.roll(polygon, -1, axis=0)
    return (start + s * (end - start)).reshape(-1, 2)


def box(x: float, y: float, yaw: float, length: float, width: float) -> np.ndarray:
    return Pose2D(x, y, yaw).transform_points(Footprint.rectangle(length, width).vertices)


def test_distances_to_boxes_and_circles_match_brute_force():
    rng = np.random.default_rng(3)
    pose = Pose2D(1.0, -0.5, 0.7)
    outline = FOOTPRINT.at(pose)
    ours = cKDTree(boundary(outline))
    boxes = np.array(
        [box(*rng.uniform(-2, 4, 2), rng.uniform(-math.pi, math.pi), *rng.uniform(0.2, 1.5, 2)) for _ in range(40)]
    )
    centres = rng.uniform(-2, 4, (40, 2))
    radii = rng.uniform(0.1, 0.6, 40)
    clearance = FootprintClearance(FOOTPRINT.vertices)

    got = clearance.to_polygons(pose, boxes)
    for polygon, distance in zip(boxes, got):
        if distance > 0.0:
            brute = ours.query(boundary(polygon))[0].min()
            assert distance == pytest.approx(brute, abs=5e-3)
    got = clearance.to_circles(pose, centres, radii)
    for centre, radius, distance in zip(centres, radii, got):
        if distance > 0.0:
            assert distance == pytest.approx(max(ours.query(centre)[0] - radius, 0.0), abs=5e-3)
    assert (got == 0.0).any()


def test_overlap_is_zero_even_when_no_vertex_is_inside():
    clearance = FootprintClearance(FOOTPRINT.vertices)
    crossing = box(0.0, 0.0, 0.0, 0.2, 3.0)  # a thin bar straight across the base
    assert clearance.to_polygons(Pose2D(0.0, 0.0, 0.0), crossing[None])[0] == 0.0
    inside = clearance.to_circles(Pose2D(0.0, 0.0, 0.0), np.array([[0.1, 0.0]]), np.array([0.05]))
    assert inside[0] == 0.0


def test_separate_box_has_its_gap_as_distance():
    clearance = FootprintClearance(FOOTPRINT.vertices)
    wall = box(2.0, 0.0, 0.0, 0.2, 4.0)
    assert clearance.to_polygons(Pose2D(0.0, 0.0, 0.0), wall[None])[0] == pytest.approx(2.0 - 0.1 - 0.45)
