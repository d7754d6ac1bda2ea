"""Progress along the path and the carrot."""

from __future__ import annotations

import numpy as np
import pytest
from lpbench_purepursuit.tracking import PathTracker

from lpbench_core.geometry import Path


def test_the_carrot_lies_one_lookahead_away_on_the_path():
    tracker = PathTracker(Path.from_xy(np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]])), search_dist=10.0)
    position = np.array([4.0, 0.3])
    tracker.locate(position)
    carrot = tracker.carrot(position, 1.5)
    assert np.linalg.norm(carrot - position) == pytest.approx(1.5)
    assert carrot[0] == pytest.approx(5.0) and carrot[1] > 0.0  # past the corner, on the second leg


def test_without_interpolation_the_carrot_is_the_first_point_outside_the_circle():
    tracker = PathTracker(Path.from_xy(np.array([[0.0, 0.0], [4.0, 0.0]])), search_dist=10.0)
    tracker.locate(np.array([0.0, 0.0]))
    np.testing.assert_allclose(tracker.carrot(np.array([0.0, 0.0]), 1.01, interpolate=False), [1.05, 0.0])
    np.testing.assert_allclose(tracker.carrot(np.array([0.0, 0.0]), 1.01), [1.01, 0.0])


def test_the_carrot_is_the_end_when_the_path_ends_inside_the_lookahead():
    tracker = PathTracker(Path.from_xy(np.array([[0.0, 0.0], [1.0, 0.0]])), search_dist=10.0)
    tracker.locate(np.array([0.5, 0.0]))
    np.testing.assert_allclose(tracker.carrot(np.array([0.5, 0.0]), 2.0), [1.0, 0.0])
    assert tracker.remaining(np.array([0.5, 0.0])) == pytest.approx(0.5)


def test_progress_does_not_jump_to_a_later_part_that_passes_close_by():
    # out along y = 0, round a 1 m-wide U, back along y = 1: the return leg passes 1 m from the start
    u_turn = Path.from_xy(np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 1.0], [0.0, 1.0]]))
    tracker = PathTracker(u_turn, search_dist=2.0)
    position = np.array([0.5, 0.6])  # nearer the return leg than the outgoing one
    index = tracker.locate(position)
    assert tracker.xy[index, 1] == pytest.approx(0.0)
    assert tracker.remaining(position) > 12.0


def test_progress_only_moves_forward():
    tracker = PathTracker(Path.from_xy(np.array([[0.0, 0.0], [4.0, 0.0]])), search_dist=10.0)
    ahead = tracker.locate(np.array([3.0, 0.0]))
    assert tracker.locate(np.array([1.0, 0.0])) == ahead
