"""The SQLite results store: one transaction per trial, read back as DataFrames and Traces."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest

from lpbench_core import results
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.runner import run_trial

from .fakes import FAKE
from .test_runner import scenario


@pytest.fixture(scope="module")
def trial():
    return run_trial(scenario(), Registry.load([FAKE], autoload=False))


def record(trial, key="line|gotogoal#0"):
    return TrialRecord(key, "test", "line|gotogoal", 0, trial.scenario, trial.trace, trial.metrics)


def test_a_stored_trial_reads_back_whole(tmp_path, trial):
    with ResultsStore(tmp_path) as store:
        trial_id = store.add(record(trial))
    with results.open(tmp_path) as stored:
        row = stored.trials.loc[trial_id]
        assert (row.world, row.variant, row.planner, row.outcome) == ("line", "static", "gotogoal", "succeeded")
        assert row.seed == 3
        wide = stored.metrics_wide()
        assert wide.loc[trial_id, "travelled_x"] == pytest.approx(trial.metrics["travelled_x"])
        trace = stored.trace(trial_id)
        samples = stored.samples(trial_id)
    for name, column in trial.trace.samples.items():
        np.testing.assert_array_equal(trace.samples[name], column)
        np.testing.assert_array_equal(samples[name].to_numpy(), column)
    np.testing.assert_array_equal(trace.cycles["planner.calls"], trial.trace.cycles["planner.calls"])
    np.testing.assert_array_equal(trace.plans[0].path.poses, trial.trace.plans[0].path.poses)
    assert trace.goal == trial.trace.goal and trace.sim_time_s == pytest.approx(trial.trace.sim_time_s)


def test_a_failed_write_leaves_no_half_trial(tmp_path, trial):
    with ResultsStore(tmp_path) as store:
        store.add(record(trial))
        broken = TrialRecord("line|gotogoal#1", "test", "line|gotogoal", 1, trial.scenario, trial.trace,
                             {"travelled_x": 1.0, "bad": object()})  # type: ignore[dict-item]
        with pytest.raises(TypeError):
            store.add(broken)
        with pytest.raises(sqlite3.IntegrityError):
            store.add(record(trial))  # a key is stored once, never overwritten
    with sqlite3.connect(tmp_path / "results.db") as conn:
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone() == (1,)
        counts = conn.execute("SELECT COUNT(DISTINCT trial_id) FROM trace_columns").fetchone()
        assert counts == (1,)
        assert conn.execute("SELECT COUNT(*) FROM metrics").fetchone() == (1,)


def test_opening_something_else_is_a_user_error(tmp_path):
    from lpbench_core.errors import UserError

    with pytest.raises(UserError, match="no results at"):
        results.open(tmp_path)
    (tmp_path / "results.db").write_text("not a database")
    with pytest.raises(UserError, match="not an lpbench results file"):
        results.open(tmp_path)
