"""Polyline geometry the path metrics are built on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_metrics.polyline import menger_curvature, spaced_points, turning_angles


def test_spaced_points_are_at_least_min_step_apart():
    rng = np.random.default_rng(1)
    walk = np.cumsum(rng.normal(0.0, 0.01, (5000, 2)), axis=0)
    kept = spaced_points(walk, 0.05)
    steps = np.linalg.norm(np.diff(kept, axis=0), axis=1)
    assert kept[0] == pytest.approx(walk[0])
    assert steps.min() >= 0.05
    assert len(kept) > 10


def test_turning_angles_are_unsigned():
    vectors = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]])
    assert turning_angles(vectors) == pytest.approx([math.pi / 2, math.pi / 2, math.pi])


def test_menger_curvature_of_a_reversal_is_infinite():
    assert menger_curvature(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])) == [math.inf]
