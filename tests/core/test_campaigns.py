"""Campaign expansion, seeds, worker processes with wall-clock limits, kill -9 and resume, Dask."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from lpbench_core import results
from lpbench_core.campaign import derive_seed, load_campaign, parse_campaign
from lpbench_core.executor import DaskExecutor, LocalExecutor, run_campaign
from lpbench_core.results import ResultsStore
from lpbench_core.worker import registry_for

ROOT = Path(__file__).resolve().parents[2]
FAKES = "tests.core.fakes"
GATED = "tests.core.gated"
PLUGINS = ("--plugin", FAKES, "--plugin", GATED)

GENEROUS_LIMIT_S = 600.0
"""A wall-clock limit (and a wait) no trial here reaches unless it hangs."""

HANG_LIMIT_S = 2.0
"""The limit of runs of hanging trials alone: a hanging trial reaches any limit, and no trial that ends runs
under this one, so a slow machine cannot make one of those overrun it."""


def spec(trials: int = 2, modes: tuple[str, ...] = ("ok",), **extra) -> dict:
    return {
        "name": "fake",
        "base_seed": 11,
        "trials": trials,
        "scenarios": [{"label": "A", "world": "line"}, {"label": "A2", "world": "line", "task": "far"}],
        "planners": {m: {"plugin": "gotogoal", "params": {"mode": m}} for m in modes},
        "simulator": "kinematic",
        "global_planner": "straight",
        "metrics": ["travelled_x"],
        **extra,
    }


@pytest.fixture(autouse=True)
def importable_fakes(monkeypatch):
    """Worker processes import the fakes by module name, so the repository root goes on their path."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    monkeypatch.setenv("LPBENCH_DISABLE_PLUGIN_AUTOLOAD", "1")


@pytest.fixture(scope="module")
def registry():
    return registry_for((FAKES,))


def test_seeds_are_stable_and_shared_across_planners(registry):
    campaign = parse_campaign(spec(trials=3, modes=("ok", "stand")), registry)
    assert len(campaign.trials) == 2 * 2 * 3
    by_slot: dict[tuple[str, int], set[int]] = {}
    for t in campaign.trials:
        by_slot.setdefault((t.scenario_label, t.trial_index), set()).add(t.scenario.seed)
    assert all(len(seeds) == 1 for seeds in by_slot.values())
    assert len({next(iter(s)) for s in by_slot.values()}) == len(by_slot)
    assert derive_seed(11, "A", 0) == derive_seed(11, "A", 0) == 1055100507  # pinned: seeds must never change between versions
    assert derive_seed(12, "A", 0) != derive_seed(11, "A", 0)


def test_a_grid_sweeps_every_combination(registry):
    campaign = parse_campaign(spec(trials=1, grid={"ok": {"speed": [0.5, 1.0]}}), registry)
    assert campaign.planner_labels == ["ok[speed=0.5]", "ok[speed=1.0]"]
    speeds = {t.scenario.local_planner.params["speed"] for t in campaign.trials}
    assert speeds == {0.5, 1.0}


def test_a_hanging_planner_costs_one_trial(tmp_path, registry):
    # The campaign's hanging trials first, on their own under a short limit; then, resumed on the same
    # executor (whose killed trial processes it replaces), the rest under a limit only a hang reaches.
    hanging = parse_campaign(spec(trials=1, modes=("hang",)), registry)
    campaign = parse_campaign(spec(trials=1, modes=("ok", "hang")), registry)
    executor = LocalExecutor(2)
    with ResultsStore(tmp_path) as store:
        try:
            cut = run_campaign(hanging, registry, store, executor, limit_s=HANG_LIMIT_S, plugin_modules=(FAKES,))
            rest = run_campaign(campaign, registry, store, executor, resume=True, limit_s=GENEROUS_LIMIT_S,
                                plugin_modules=(FAKES,))
        finally:
            executor.close()
    assert (cut.ran, cut.failed) == (2, 2) and (rest.ran, rest.skipped, rest.failed) == (2, 2, 0)
    with results.open(tmp_path) as stored:
        trials = stored.trials.set_index("key")
    hung = trials[trials.planner == "hang"]
    assert set(hung.outcome) == {"error"}
    assert all(f"exceeded the wall-clock limit of {HANG_LIMIT_S:g} s" in m for m in hung.message)
    assert set(trials[trials.planner == "ok"].outcome) == {"succeeded"}


def test_trial_processes_run_numeric_libraries_on_one_thread_unless_told(tmp_path, registry, monkeypatch):
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")  # the user's own setting stays
    campaign = parse_campaign(spec(trials=1), registry)
    executor = LocalExecutor(1)
    with ResultsStore(tmp_path) as store:
        try:
            run_campaign(campaign, registry, store, executor, plugin_modules=(FAKES,))
        finally:
            executor.close()
    with results.open(tmp_path) as stored:
        cycles = [stored.trace(int(i)).cycles for i in stored.trials.index]
    assert all(set(c["planner.blas_threads"]) == {1.0} and set(c["planner.omp_threads"]) == {3.0} for c in cycles)


def stored_keys(db: Path) -> list[str]:
    """Keys stored so far; none while the run is still creating the file's tables."""
    try:
        with sqlite3.connect(db) as conn:
            return [row[0] for row in conn.execute("SELECT key FROM trials")]
    except sqlite3.OperationalError:
        return []


def test_killed_and_resumed_ends_with_exactly_every_trial(tmp_path):
    # One worker runs the trials in the campaign's order: A|ok#0 and #1 end at once, A|waits#0 then waits
    # for its gate file, so the kill finds exactly two stored, however fast the machine.
    gate = tmp_path / "gate"
    planners = {"ok": {"plugin": "gotogoal"}, "waits": {"plugin": "gated", "params": {"gate": str(gate)}}}
    path = tmp_path / "fake.yaml"
    path.write_text(yaml.safe_dump(spec(trials=2, planners=planners)))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "lpbench_core", "run", str(path), "--out", str(out), "--workers", "1", *PLUGINS]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + GENEROUS_LIMIT_S
        while not ((out / "results.db").exists() and len(stored_keys(out / "results.db")) >= 2):
            assert proc.poll() is None, f"lpbench run ended ({proc.returncode}) before storing two trials"
            assert time.monotonic() < deadline, f"lpbench run stored no two trials in {GENEROUS_LIMIT_S:g} s"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    before = stored_keys(out / "results.db")
    assert sorted(before) == ["A|ok#0", "A|ok#1"]
    gate.touch()
    again = subprocess.run(command, capture_output=True, text=True)
    assert again.returncode == 2 and "--resume" in again.stderr
    resumed = subprocess.run(command + ["--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    after = stored_keys(out / "results.db")
    expected = {t.key for t in load_campaign(path, registry_for((FAKES, GATED))).trials}
    assert len(after) == len(set(after)) == len(expected) and set(after) == expected
    assert set(before) <= set(after)


@pytest.mark.slow
def test_dask_stores_what_the_local_pool_stores(tmp_path, registry):
    campaign = parse_campaign(spec(trials=2), registry)
    outcomes = {}
    for name, executor in (("local", LocalExecutor(2)), ("dask", DaskExecutor(local_workers=2))):
        with ResultsStore(tmp_path / name) as store:
            try:
                run_campaign(campaign, registry, store, executor, plugin_modules=(FAKES,))
            finally:
                executor.close()
        with results.open(tmp_path / name) as stored:
            wide = stored.metrics_wide().set_index("key").sort_index()
        outcomes[name] = wide[["seed", "outcome", "sim_time_s", "travelled_x"]]
    assert len(outcomes["dask"]) == len(campaign.trials)
    assert outcomes["dask"].equals(outcomes["local"])
