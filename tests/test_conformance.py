"""Every registered component, bundled or installed, passes its kind's conformance checks."""

from __future__ import annotations

import pytest

from lpbench_core.checks import check
from lpbench_core.components import KINDS
from lpbench_core.registry import Registry

REGISTRY = Registry.load()
COMPONENTS = [(kind, name) for kind in KINDS for name in REGISTRY.names(kind)]


def test_every_bundled_plugin_loads():
    assert REGISTRY.failures == []
    for kind, names in {"simulator": ["pybullet"], "global_planner": ["ompl"], "local_planner": ["dwb", "teb"],
                        "world": ["office", "playground", "warehouse"]}.items():
        assert set(names) <= set(REGISTRY.names(kind))
    assert {"path_smoothness", "ee_error", "distance_travelled", "area_between_paths", "final_position_accuracy",
            "time_taken"} <= set(REGISTRY.names("metric"))


@pytest.mark.parametrize(("kind", "name"), COMPONENTS, ids=[f"{k}:{n}" for k, n in COMPONENTS])
def test_component_conforms(kind, name):
    # Every check but the wall-clock budget per planner call, which `lpbench check` applies: a slow machine
    # must not fail the suite (tests/plugin_api tests the budget with a planner that sleeps past it).
    assert check(REGISTRY, kind, name, budget_s=None) == []
