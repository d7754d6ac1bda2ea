"""Footprint geometry: arcs, rotations, clearance and the collision sweep, on the MiR100 rectangle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from lpbench_purepursuit.sweep import FootprintSweep, arc_poses, rotation_poses

from lpbench_core.geometry import Footprint

RECT = Footprint.rectangle(0.9, 0.586)


def test_a_straight_arc_steps_along_x():
    poses = arc_poses(0.0, 1.0)
    assert len(poses) == 20
    np.testing.assert_allclose(poses[:, 0], np.linspace(0.05, 1.0, 20))
    assert not poses[:, 1:].any()


def test_a_curved_arc_stays_on_its_circle():
    curvature = 0.5
    poses = arc_poses(curvature, math.pi)
    centre = np.array([0.0, 1.0 / curvature])
    np.testing.assert_allclose(np.linalg.norm(poses[:, :2] - centre, axis=1), 1.0 / curvature)
    np.testing.assert_allclose(poses[-1], [math.sin(math.pi / 2) * 2, 2 * (1 - math.cos(math.pi / 2)), math.pi / 2])


def test_a_rotation_moves_the_outer_points_by_at_most_a_step():
    poses = rotation_poses(-1.0, radius=0.5)
    assert np.all(np.abs(np.diff(np.concatenate([[0.0], poses[:, 2]]))) * 0.5 <= 0.05 + 1e-12)
    assert poses[-1, 2] == pytest.approx(-1.0)
    assert not poses[:, :2].any()


def test_clearance_is_the_distance_to_the_outline():
    sweep = FootprintSweep(RECT, padding=0.0)
    assert sweep.clearance(np.array([[1.45, 0.0]])) == pytest.approx(1.0)
    assert sweep.clearance(np.array([[0.45 + 0.3, 0.293 + 0.4]])) == pytest.approx(0.5)
    assert sweep.clearance(np.array([[0.1, 0.1], [3.0, 0.0]])) == 0.0
    assert sweep.clearance(np.empty((0, 2))) == math.inf


def test_the_sweep_finds_the_first_pose_touching_a_point_ahead():
    sweep = FootprintSweep(RECT, padding=0.05)
    poses = arc_poses(0.0, 1.0)
    # the padded front (0.45 + 0.05 m) reaches x = 1.0 after 0.5 m, the 10th pose
    assert sweep.first_hit(poses, np.array([[1.0, 0.0]])) == 9
    assert sweep.first_hit(poses, np.array([[1.0, 0.4], [-1.0, 0.0], [5.0, 0.0]])) is None


def test_turning_in_place_sweeps_the_corners():
    sweep = FootprintSweep(RECT, padding=0.0)
    corner_reach = float(np.linalg.norm([0.45, 0.293]))
    beside = np.array([[0.0, corner_reach - 0.01]])  # inside the circle the corners sweep, outside the box
    assert sweep.clearance(beside) > 0.2
    assert sweep.first_hit(rotation_poses(math.pi / 2, corner_reach), beside) is not None
    assert sweep.first_hit(rotation_poses(math.pi / 2, corner_reach), np.array([[0.0, corner_reach + 0.05]])) is None
