"""lpbench's conformance checks on the installed plugin, found through its entry point."""

from __future__ import annotations

from lpbench_core.checks import assert_conforms
from lpbench_core.registry import Registry


def test_registered_through_the_entry_point():
    entry = next(e for e in Registry.load().entries("local_planner") if e.component.name == "purepursuit")
    assert entry.plugin.name == "purepursuit"
    assert entry.plugin.distribution.replace("_", "-").lower() == "lpbench-purepursuit"


def test_conforms():
    # Every check but the wall-clock budget per call, which `lpbench check purepursuit` applies: a shared CI
    # machine is slow at times, and a slow machine must not fail the tests.
    assert_conforms("local_planner", "purepursuit", budget_s=None)
