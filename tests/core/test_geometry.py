"""Planar geometry of the core: distances to polylines and the part of a path ahead of the robot."""

from __future__ import annotations

import numpy as np
import pytest

from lpbench_core.geometry import Path, distances_to_polyline, segment_distances


class TestDistancesToPolyline:
    L_SHAPE = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]])

    def test_matches_hand_computed_distances(self):
        points = np.array([
            [2.0, 1.0],   # above the first segment: 1
            [5.0, 1.5],   # right of the second segment: 1
            [-3.0, 4.0],  # beyond the start: |(-3, 4)| = 5
            [4.0, 7.0],   # beyond the end: 4
            [3.0, 1.0],   # inside the corner: 1 to either segment
        ])
        assert distances_to_polyline(points, self.L_SHAPE) == pytest.approx([1.0, 1.0, 5.0, 4.0, 1.0])

    def test_agrees_with_measuring_every_segment(self):
        # A zig-zag with one long segment, so the nearest midpoint is often not on the nearest segment.
        rng = np.random.default_rng(0)
        polyline = np.vstack([np.cumsum(rng.uniform(-0.3, 0.5, (60, 2)), axis=0), [[20.0, -5.0]]])
        points = rng.uniform(-3.0, 20.0, (400, 2))
        starts, edges = polyline[:-1], np.diff(polyline, axis=0)
        every = segment_distances(
            np.repeat(points, len(starts), axis=0), np.tile(starts, (len(points), 1)), np.tile(edges, (len(points), 1))
        ).reshape(len(points), len(starts))
        assert distances_to_polyline(points, polyline) == pytest.approx(every.min(axis=1), abs=1e-12)

    def test_repeated_waypoints_and_a_single_point(self):
        points = np.array([[1.0, 1.0]])
        assert distances_to_polyline(points, np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 0.0]])) == pytest.approx([1.0])
        assert distances_to_polyline(points, np.array([[4.0, 5.0]])) == pytest.approx([5.0])
        assert distances_to_polyline(points, np.array([[4.0, 5.0]] * 3)) == pytest.approx([5.0])

    def test_no_points(self):
        assert distances_to_polyline(np.empty((0, 2)), self.L_SHAPE).shape == (0,)


class TestPathAheadOf:
    PATH = Path.from_xy(np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]]))

    def test_starts_at_the_projection_onto_the_nearest_segment(self):
        ahead = self.PATH.ahead_of(2.0, 0.5)
        assert ahead.xy == pytest.approx(np.array([[2.0, 0.0], [4.0, 0.0], [4.0, 3.0]]))
        assert ahead.length() == pytest.approx(5.0)

    def test_past_the_corner_only_the_last_segment_is_left(self):
        ahead = self.PATH.ahead_of(5.0, 2.0)
        assert ahead.xy == pytest.approx(np.array([[4.0, 2.0], [4.0, 3.0]]))

    def test_before_the_start_and_beyond_the_end(self):
        assert self.PATH.ahead_of(-1.0, 0.0).length() == pytest.approx(7.0)
        assert self.PATH.ahead_of(4.0, 9.0).length() == pytest.approx(0.0)
