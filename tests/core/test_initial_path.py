"""One initial path per scenario: by default every trial of a scenario, with every planner, sets out on
the path planned from the task's start with the scenario's plan seed; ``initial_path: trial`` gives each
trial its own. Real components: the pybullet warehouse, OMPL, DWB and TEB."""

from __future__ import annotations

import numpy as np
import pytest

from lpbench_core.campaign import derive_plan_seed, parse_campaign
from lpbench_core.registry import Registry
from lpbench_core.runner import run_trial


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load()


def first_paths(registry: Registry, **settings) -> dict[str, np.ndarray]:
    """The initial path of each trial of a 2-planner x 3-trial campaign, each trial cut off after 0.1 s."""
    spec = {"name": "paths", "base_seed": 5, "trials": 3, "planners": {"dwb": "dwb", "teb": "teb"},
            "scenarios": [{"label": "C", "world": "warehouse", "variant": "static"}],
            "settings": {"timeout": 0.1, **settings}}
    campaign = parse_campaign(spec, registry)
    return {t.key: run_trial(t.scenario, registry).trace.plans[0].path.poses for t in campaign.trials}


def test_every_trial_of_a_scenario_sets_out_on_the_same_path(registry):
    paths = first_paths(registry)
    assert len(paths) == 6
    reference = next(iter(paths.values()))
    assert all(p.shape == reference.shape and (p == reference).all() for p in paths.values())
    # planned from the task's start, not from the noisy localised pose each trial begins at
    start = registry.world("warehouse").task(None).start
    assert reference[0] == pytest.approx([start.x, start.y, start.yaw])


def test_per_trial_initial_paths_differ_between_trials(registry):
    paths = first_paths(registry, initial_path="trial")
    by_trial = {}
    for key, poses in paths.items():
        by_trial.setdefault(key.rsplit("#", 1)[1], []).append(poses)
    firsts = [group[0] for group in by_trial.values()]
    assert not any(np.array_equal(firsts[0], other) for other in firsts[1:])
    for group in by_trial.values():  # a trial's seed is shared by its planners, and so is its path
        assert all(np.array_equal(group[0], other) for other in group[1:])


def test_the_plan_seed_comes_from_the_scenario_alone(registry):
    spec = {"name": "seeds", "base_seed": 5, "trials": 2, "planners": {"dwb": "dwb"},
            "scenarios": [{"label": "C", "world": "warehouse"}, {"label": "D", "world": "office"}]}
    trials = parse_campaign(spec, registry).trials
    assert {t.scenario_label: t.scenario.plan_seed for t in trials} == {
        "C": derive_plan_seed(5, "C"), "D": derive_plan_seed(5, "D")}
    assert len({t.scenario.seed for t in trials}) == 4
