"""A trial gives the same stored values, bit for bit, in a fresh trial process and in one that ran other
trials before (other worlds, planners and seeds), with the real components: nothing leaks between the
trials of a worker. Wall-clock values are left out of the comparison."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from lpbench_core.campaign import PlannedTrial, parse_campaign
from lpbench_core.executor import LocalExecutor
from lpbench_core.runner import TrialResult
from lpbench_core.trace import Trace
from lpbench_core.worker import TrialJob, registry_for

from .test_campaigns import FAKES, spec

LIMIT_S = 900.0

WALL_CLOCK_METRICS = {"compute_time_p50_ms", "compute_time_p95_ms", "compute_time_max_ms", "compute_time_mean_ms",
                      "real_time_factor"}
"""Metric values measured on the wall clock (planner_compute_time and real_time_factor)."""

WALL_CLOCK_CYCLES = {"compute_s", "planner.solve_time"}
"""Cycle columns measured on the wall clock: the planner's compute time and TEB's IPOPT time."""

CAMPAIGN = {
    "name": "warm-workers",
    "base_seed": 5,
    "trials": 2,
    "scenarios": [{"label": "C", "world": "warehouse"}, {"label": "A", "world": "playground", "variant": "unmapped"},
                  {"label": "B", "world": "office"}],
    "planners": {"dwb": "dwb", "teb": "teb"},
    "settings": {"timeout": 5.0},
}


@pytest.fixture(autouse=True)
def importable_fakes(monkeypatch):
    """The fakes' ``pid`` planner tells which process ran the trials; the real plugins load as installed."""
    root = str(Path(__file__).resolve().parents[2])
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])))
    monkeypatch.delenv("LPBENCH_DISABLE_PLUGIN_AUTOLOAD", raising=False)


def run_in_turn(trials: list[PlannedTrial]) -> list[TrialResult]:
    """``trials``' results, run one after another by a single new worker."""
    executor = LocalExecutor(1)
    try:
        done = {planned.key: result for planned, result in
                executor.results([(t, TrialJob(t.scenario, (FAKES,))) for t in trials], LIMIT_S)}
    finally:
        executor.close()
    results = [done[t.key] for t in trials]
    assert all(isinstance(r, TrialResult) for r in results), results
    return results  # type: ignore[return-value]


def assert_same_trial(fresh: TrialResult, warm: TrialResult) -> None:
    assert fresh.trace.outcome == warm.trace.outcome
    assert_same_columns({k: np.array(v) for k, v in fresh.metrics.items()},
                        {k: np.array(v) for k, v in warm.metrics.items()}, WALL_CLOCK_METRICS)
    a, b = fresh.trace, warm.trace
    assert (a.t_goal_received, a.t_end, a.start, a.goal) == (b.t_goal_received, b.t_end, b.start, b.goal)
    assert a.meta == b.meta
    assert_same_columns(a.samples, b.samples, set())
    assert_same_columns(a.cycles, b.cycles, WALL_CLOCK_CYCLES)
    assert [(p.t, p.reason) for p in a.plans] == [(p.t, p.reason) for p in b.plans]
    assert all(np.array_equal(p.path.poses, q.path.poses) for p, q in zip(a.plans, b.plans))


def assert_same_columns(a: dict[str, np.ndarray], b: dict[str, np.ndarray], skipped: set[str]) -> None:
    assert a.keys() == b.keys()
    differing = [name for name in a if name not in skipped and not np.array_equal(a[name], b[name], equal_nan=True)]
    assert not differing, f"differ: {differing}"


def moved(trace: Trace) -> float:
    """Distance (m) from the first sampled position to the last."""
    return float(np.linalg.norm(trace.xy[-1] - trace.xy[0]))


@pytest.mark.slow
def test_a_trial_is_bit_identical_in_a_fresh_and_in_a_warm_worker():
    registry = registry_for((FAKES,))
    t = {(p.scenario_label, p.scenario.local_planner.name, p.trial_index): p
         for p in parse_campaign(CAMPAIGN, registry).trials}
    first, last = parse_campaign(spec(trials=1, modes=("pid",)), registry).trials  # tell which process ran them
    chosen = [t["C", "dwb", 0], t["C", "teb", 0]]
    fresh = [run_in_turn([planned])[0] for planned in chosen]
    others = [t["A", "teb", 0], t["B", "dwb", 0], t["C", "dwb", 1]]  # other worlds, planners and seeds
    before, *_, warm_teb, warm_dwb, after = run_in_turn([first, *others, chosen[1], chosen[0], last])
    assert len(set(before.trace.cycles["planner.pid"]) | set(after.trace.cycles["planner.pid"])) == 1
    assert all(moved(r.trace) > 0.5 for r in fresh), "the trials must drive, or the comparison proves little"
    assert_same_trial(fresh[0], warm_dwb)
    assert_same_trial(fresh[1], warm_teb)
