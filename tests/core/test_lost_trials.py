"""Trials whose process never delivers a result: a trial process that dies is lost with its exit code and
the last line it wrote (not one an earlier trial wrote), and the next trial runs in a new process; a Dask
worker that dies costs its trial, stored as an error, and the run goes on. Real processes throughout."""

from __future__ import annotations

import os
from typing import Any

import dask
import distributed  # noqa: F401 - loads distributed's config, which dask.config.set below overrides in part
import pytest

from lpbench_core import results
from lpbench_core.campaign import Campaign, parse_campaign
from lpbench_core.executor import DaskExecutor, run_campaign
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore
from lpbench_core.runner import TrialResult
from lpbench_core.worker import TrialJob, registry_for
from lpbench_core.workers import Lost, TrialProcess

from .test_campaigns import importable_fakes  # noqa: F401 - an autouse fixture: trial processes import the in-test plugins

MODULES = ("tests.core.fakes", "tests.core.dying")
GENEROUS_LIMIT_S = 600.0
"""A limit no trial here reaches unless it hangs."""


@pytest.fixture(scope="module")
def registry() -> Registry:
    return registry_for(MODULES)


def campaign_of(registry: Registry, planners: dict[str, dict[str, Any]]) -> Campaign:
    """One trial of the fakes' ``line`` world per planner configuration."""
    return parse_campaign({"name": "lost", "base_seed": 3, "trials": 1, "scenarios": [{"label": "A", "world": "line"}],
                           "planners": planners, "simulator": "kinematic", "global_planner": "straight",
                           "metrics": ["travelled_x"]}, registry)


def chatty(*lines: str, exit_code: int = -1) -> dict[str, Any]:
    return {"plugin": "chatty", "params": {"lines": list(lines), "exit_code": exit_code}}


def succeeded(outcome: TrialResult | Lost) -> bool:
    return isinstance(outcome, TrialResult) and outcome.trace.succeeded


def test_a_dead_trial_process_is_lost_with_its_exit_code_and_its_own_last_line(registry):
    planners = {"talks": chatty("warming up"), "killed": {"plugin": "gotogoal", "params": {"mode": "sigkill"}},
                "exits": chatty("loading the map", "giving up: no map", "", exit_code=7),
                "after": {"plugin": "gotogoal"}}
    trials = campaign_of(registry, planners).trials
    jobs = {t.scenario.local_planner.name: TrialJob(t.scenario, MODULES) for t in trials}
    process = TrialProcess()
    try:
        talks, killed, exits, after = (process.run(jobs[label], GENEROUS_LIMIT_S) for label in planners)
    finally:
        process.close()
    assert succeeded(talks)
    # "warming up" was written during the trial before, by the same process: it is not the killed one's
    assert killed == Lost("trial process died (exit code -9): no output", killed.wall_time_s)
    assert exits == Lost("trial process died (exit code 7): giving up: no map", exits.wall_time_s)
    assert killed.wall_time_s > 0.0 and exits.wall_time_s > 0.0
    assert succeeded(after)  # in a new process


@pytest.mark.slow  # a LocalCluster and a worker restart: 4 to 9 s on the shared box
def test_a_lost_dask_worker_costs_its_trial_and_the_run_goes_on(registry, tmp_path):
    # No retry of a task whose worker died, and one task at a time on the one worker, so that only the
    # trial that kills it is lost.
    config = {"distributed.scheduler.allowed-failures": 0, "distributed.scheduler.worker-saturation": 1.0}
    with dask.config.set(config):
        executor = DaskExecutor(local_workers=1)
        try:
            (worker,) = executor.client.run(os.getpid).values()
            campaign = campaign_of(registry, {"ok": {"plugin": "gotogoal"},
                                              "killer": {"plugin": "kills_its_parent", "params": {"victim": worker}}})
            with ResultsStore(tmp_path) as store:
                run = run_campaign(campaign, registry, store, executor, limit_s=GENEROUS_LIMIT_S,
                                   plugin_modules=MODULES)
        finally:
            executor.close()
    assert (run.ran, run.failed) == (2, 1)
    with results.open(tmp_path) as stored:
        by_planner = stored.trials.set_index("planner")
    assert by_planner.loc["ok", "outcome"] == "succeeded"
    assert by_planner.loc["killer", "outcome"] == "error"
    assert by_planner.loc["killer", "message"].startswith("dask task failed: KilledWorker: ")
