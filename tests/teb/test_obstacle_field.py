"""The scan points a TEB cycle plans against: which are dropped behind the robot, and which a band's
feasibility check takes near its poses."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from lpbench_core.geometry import Pose2D
from lpbench_teb.obstacles import ObstacleField


def test_points_far_behind_the_robot_are_dropped_only_with_a_finite_distance():
    points = np.array([[-3.0, 0.0], [-1.0, 0.5], [2.0, -1.0]])
    facing_east = Pose2D(0.0, 0.0, 0.0)
    assert np.array_equal(ObstacleField(points, facing_east, 1.5, 1.0).points, points[1:])
    assert np.array_equal(ObstacleField(points, facing_east, np.inf, 1.0).points, points)


def test_near_takes_the_points_a_ball_query_takes_in_their_order():
    """Against scipy's k-d tree ball query on a scan-like cloud: points on and about the radius of the
    centres, and centres that see nothing."""
    rng = np.random.default_rng(7)
    angles = rng.uniform(-np.pi, np.pi, 1500)
    points = np.column_stack([np.cos(angles), np.sin(angles)]) * rng.uniform(0.2, 6.0, (1500, 1)) + [3.0, -2.0]
    centres = np.array([[3.0, -2.0], [3.4, -1.9], [3.8, -1.7], [4.1, -1.4]])
    radius = 0.55
    on_the_circle = centres[1] + radius * np.array([[1.0, 0.0], [0.0, -1.0], [0.6, 0.8]])
    points = np.vstack([points, on_the_circle])
    field = ObstacleField(points, Pose2D(3.0, -2.0, 0.0), np.inf, 1.0)
    for chosen in (centres, centres[2:], np.array([[50.0, 50.0]])):
        hits = cKDTree(points).query_ball_point(chosen, radius)
        expected = points[sorted(set().union(*hits))]
        assert np.array_equal(field.near(chosen, radius), expected)
    assert len(field.near(centres, radius)) > 100
    assert len(field.near(np.empty((0, 2)), radius)) == 0
