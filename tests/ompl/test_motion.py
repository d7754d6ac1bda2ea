"""Diff-drive motions between SE(2) states: the corner cuts of a path's simplification."""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob

from lpbench_core.geometry import Path
from lpbench_ompl.motion import TurnDriveTurn

PILLAR = np.array([2.5, 0.3])
"""A point obstacle beside the straight lines from the spike's start to its later vertices."""


def clear_of_pillar(margin: float):
    """A poses check: every (x, y) at least ``margin`` m from :data:`PILLAR` (a round body)."""
    return lambda poses: bool((np.hypot(*(poses[:, :2] - PILLAR).T) >= margin).all())


@pytest.fixture
def motions() -> TurnDriveTurn:
    space = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-10.0)
    bounds.setHigh(10.0)
    space.setBounds(bounds)
    return TurnDriveTurn(ob.SpaceInformation(space), clear_of_pillar(0.5), 0.05, 0.5, reversing=False)


SPIKE = np.array([[0.0, 0.0, 0.0], [5.0, 4.0, 0.0], [4.0, 1.0, 0.0], [8.0, 0.0, 0.0]])
"""A path out to (5, 4) and back before going on east: a detour whose vertices no shortcut skips."""


def test_corner_cuts_take_a_detour_out_of_a_path(motions):
    assert motions.shortcut(SPIKE)[:, 1].max() == 4.0  # the pillar keeps vertex shortcuts off the spike's top
    cut = motions.cut_corners(SPIKE, clear_of_pillar(0.8), np.random.default_rng(0), 200)
    before, after = Path(SPIKE).length(), Path(cut).length()
    assert after < 0.8 * before
    assert cut[:, 1].max() < 3.0  # the spike's top is gone
    np.testing.assert_array_equal(cut[[0, -1]], SPIKE[[0, -1]])


def test_corner_cuts_keep_the_wide_margin_where_they_cut(motions):
    cut = motions.cut_corners(SPIKE, clear_of_pillar(0.8), np.random.default_rng(0), 200)
    assert len(cut) > 2  # it goes round the pillar
    assert np.hypot(*(motions.path(cut, 0.05).xy - PILLAR).T).min() >= 0.8


def test_corner_cuts_are_reproducible_from_the_generator_seed(motions):
    first = motions.cut_corners(SPIKE, clear_of_pillar(0.8), np.random.default_rng(5), 50)
    again = motions.cut_corners(SPIKE, clear_of_pillar(0.8), np.random.default_rng(5), 50)
    np.testing.assert_array_equal(first, again)
