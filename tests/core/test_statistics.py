"""Cell statistics, paired tests, and the Table I summary of a stored campaign."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core import results
from lpbench_core.campaign import parse_campaign
from lpbench_core.executor import InProcessExecutor, run_campaign
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore
from lpbench_core.statistics import cell_stats, paired_test
from lpbench_core.summary import format_cell, summarise

from .fakes import FAKE


def test_cell_stats_of_known_values():
    s = cell_stats(np.array([1.0, 2.0, 3.0, 4.0, 5.0, math.nan]))
    assert (s.n, s.mean, s.median) == (5, 3.0, 3.0)
    assert s.std == pytest.approx(math.sqrt(2.5))
    assert 1.0 < s.ci_low < 3.0 < s.ci_high < 5.0
    assert cell_stats(np.array([1.0, 2.0, 3.0, 4.0, 5.0])) == s  # seeded: the same data, the same interval
    assert math.isnan(cell_stats(np.array([])).mean)
    one = cell_stats(np.array([2.0]))
    assert one.mean == 2.0 and math.isnan(one.ci_low) and math.isnan(one.std)


def test_paired_test_sees_a_consistent_difference_and_ignores_failures():
    rng = np.random.default_rng(0)
    b = rng.normal(10.0, 2.0, 12)
    a = b + 1.0 + rng.normal(0.0, 0.1, 12)
    a[3] = math.nan  # a failed trial: its pair is left out
    t = paired_test(a, b)
    assert t.n_pairs == 11
    assert t.p_value < 0.01 and t.effect == pytest.approx(1.0)
    assert t.median_difference == pytest.approx(1.0, abs=0.1)
    same = paired_test(b, b.copy())
    assert math.isnan(same.p_value) and same.effect == 0.0


def test_summary_counts_failures_and_never_averages_them(tmp_path):
    registry = Registry.load([FAKE], autoload=False)
    spec = {"name": "s", "trials": 5, "scenarios": [{"label": "A", "world": "line"}],
            "planners": {"go": {"plugin": "gotogoal"}, "stand": {"plugin": "gotogoal", "params": {"mode": "stand"}}},
            "simulator": "kinematic", "global_planner": "straight", "settings": {"stuck_window": 0.5}}
    campaign = parse_campaign(spec, registry)
    with ResultsStore(tmp_path) as store:
        run_campaign(campaign, registry, store, InProcessExecutor(registry))
    with results.open(tmp_path) as stored:
        summary = summarise(stored, ("travelled_x",))
    go, stand = summary.cell("A", "go", "travelled_x"), summary.cell("A", "stand", "travelled_x")
    assert (go.trials, go.succeeded, stand.trials, stand.succeeded) == (5, 5, 5, 0)
    assert go["mean"] == pytest.approx(5.76, abs=0.1)
    assert math.isnan(stand["mean"])
    assert format_cell(stand) == "— (0/5)"
    assert format_cell(go).endswith("(5/5)")
    outcomes = summary.outcomes.set_index("planner")
    assert outcomes.loc["stand", "stuck"] == 5 and outcomes.loc["go", "succeeded"] == 5
    pair = summary.pair("A", "travelled_x")
    assert pair.n_pairs == 0  # no trial where both succeeded
