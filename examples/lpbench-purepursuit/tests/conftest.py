"""Shared fixtures: the bundled robot and the planner built with its defaults."""

from __future__ import annotations

import pytest
from lpbench_purepursuit.params import DEFAULTS
from lpbench_purepursuit.plugin import make_purepursuit

from lpbench_core.robot import load_robot


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture
def make_planner(robot):
    """Build a planner from the defaults updated with keyword overrides."""
    return lambda **overrides: make_purepursuit({**DEFAULTS, **overrides}, robot)
