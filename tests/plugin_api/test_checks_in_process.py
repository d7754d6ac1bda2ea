"""The conformance checks on the example plugin and on broken planners, registered in-process. Calls are
timed (``budget_s``) only where the budget is what a test is about: a slow machine must not fail the others."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from lpbench_core.checks import check
from lpbench_core.plugins import PluginInfo
from lpbench_core.registry import Registry

from . import broken_planners

EXAMPLE_SRC = Path(__file__).resolve().parents[2] / "examples" / "lpbench-purepursuit" / "src"


@pytest.fixture
def example_plugin(monkeypatch):
    """The example's plugin module, imported from its source folder (it is not installed here)."""
    monkeypatch.syspath_prepend(str(EXAMPLE_SRC))
    from lpbench_purepursuit import plugin

    return plugin


def test_the_example_planner_conforms(example_plugin):
    registry = Registry.load([(example_plugin, PluginInfo("purepursuit", "lpbench-purepursuit", "0.1.0"))],
                             autoload=False)
    assert registry.names("local_planner") == ["purepursuit"]
    assert check(registry, "local_planner", "purepursuit", budget_s=None) == []


@pytest.fixture(scope="module")
def broken() -> Registry:
    return Registry.load([(broken_planners, PluginInfo("broken", "lpbench-broken", "0.0.1"))], autoload=False)


def test_a_reckless_planner_gets_every_problem_listed(broken):
    problems = check(broken, "local_planner", "reckless", budget_s=None)
    assert problems == [
        "the descriptor has no description",
        "compute() exceeds the robot's velocity limits: Twist(vx=3.0, wz=4.0, vy=0.0)",
        "diagnostics() must map names to numbers",
    ]


@pytest.mark.parametrize("name, problem", [
    ("tuple_command", "compute() returned tuple, not a Twist"),
    ("nan_command", "compute() returned a non-finite command Twist(vx=nan, wz=0.0, vy=0.0)"),
])
def test_a_malformed_command_is_named(broken, name, problem):
    assert check(broken, "local_planner", name, budget_s=None) == [problem]


def test_a_call_over_the_budget_is_a_problem(broken):
    budget = broken_planners.SLEEP_S / 2  # every call sleeps twice as long
    (problem,) = check(broken, "local_planner", "sleepy", budget_s=budget)
    assert re.fullmatch(rf"compute\(\) took \d+\.\d{{3}} s, over the {budget} s budget", problem), problem
