"""``lpbench tune``: the space file's checks, the failure rule, a tune of 8 candidates x 2 trials with the
fake components, resuming after an interruption (between candidates and within one), mismatched reruns,
candidates the planner refuses, best_params.yaml read back by the parameter reader, and (slow) a tune of
the real DWB whose best_params.yaml ``lpbench trial --params`` runs."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import sqlite3
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import optuna
import pandas as pd
import pytest
import yaml

import lpbench_metrics.plugin
from lpbench_core import results
from lpbench_core.campaign import PlannedTrial, load_campaign
from lpbench_core.components import LocalPlannerComponent
from lpbench_core.errors import UserError
from lpbench_core.executor import InProcessExecutor, run_campaign
from lpbench_core.hookspecs import hookimpl
from lpbench_core.params import read_param_file
from lpbench_core.plugins import PluginInfo
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore
from lpbench_core.runner import TrialResult
from lpbench_core.store_owner import Claim
from lpbench_core.params import nested
from lpbench_core.tune import TuneSummary, Tuning, controller_yaml, penalty, prepare, score
from lpbench_core.worker import TrialJob

from .fakes import FAKE, GoToGoal
from .test_cli_errors import error_lines, lpbench
from .test_stores import POLL_S, start, stored_keys, wait_for

ROOT = Path(__file__).resolve().parents[2]
PLUGINS = ("--plugin", "tests.core.fakes", "--plugin", "lpbench_metrics.plugin")
"""The fakes and the bundled metrics, for CLI runs with plugin autoloading off."""

CAMPAIGN: dict[str, Any] = {
    "name": "fake-tune", "base_seed": 3, "trials": 2, "scenarios": [{"label": "A", "world": "line"}],
    "planners": {"go": {"plugin": "gotogoal", "params": {"speed": 0.8}}, "other": "gotogoal"},
    "simulator": "kinematic", "global_planner": "straight", "metrics": ["time_taken", "outcome", "travelled_x"],
    "settings": {"recoveries": [], "timeout": 60},
}
"""One scenario of 2 trials; ``go`` drives at 0.8 m/s, ``other`` is not tuned."""

SPACE: dict[str, Any] = {"speed": {"low": 0.3, "high": 1.5}, "mode": {"choices": ["ok", "raise"]}}
"""Faster is better; ``raise`` makes every trial an error (the failure rule at work)."""


def speed_under_top(params: dict[str, Any]) -> None:
    if params["speed"] > params["top"]:
        raise UserError(f"speed {params['speed']:g} m/s exceeds top {params['top']:g} m/s")


class Checked:
    """A plugin of ``checked``: gotogoal with a check across two parameters, as DWB's limits are checked."""

    @hookimpl
    def lpbench_local_planners(self) -> list[LocalPlannerComponent]:
        return [LocalPlannerComponent("checked", GoToGoal, "gotogoal below a top speed",
                                      {"mode": "ok", "speed": 0.4, "top": 1.5}, check=speed_under_top)]


@pytest.fixture
def fake_env(monkeypatch):
    """CLI runs and their trial processes import the fakes by module name, with no installed plugin."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    monkeypatch.setenv("LPBENCH_DISABLE_PLUGIN_AUTOLOAD", "1")


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE, (lpbench_metrics.plugin, PluginInfo("metrics", "lpbench", "0")),
                          (Checked(), PluginInfo("checked", "tests", "0"))], autoload=False)


def files(folder: Path, campaign: dict[str, Any] = CAMPAIGN, space: dict[str, Any] = SPACE) -> tuple[Path, Path]:
    """The campaign and space files, written into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "campaign.yaml").write_text(yaml.safe_dump(campaign))
    (folder / "space.yaml").write_text(yaml.safe_dump(space, sort_keys=False))
    return folder / "campaign.yaml", folder / "space.yaml"


class Counting(InProcessExecutor):
    """Trials in this process, each key recorded; after ``interrupt_after`` stored trials the next one is cut
    short by a KeyboardInterrupt, as Ctrl-C cuts a running trial."""

    def __init__(self, registry: Registry, interrupt_after: int | None = None) -> None:
        super().__init__(registry)
        self.ran: list[str] = []
        self.interrupt_after = interrupt_after

    def results(self, jobs: list[tuple[PlannedTrial, TrialJob]], limit_s: float
                ) -> Iterator[tuple[PlannedTrial, TrialResult]]:
        for planned, result in super().results(jobs, limit_s):
            if len(self.ran) == self.interrupt_after:
                raise KeyboardInterrupt
            self.ran.append(planned.key)
            yield planned, result


def tune(registry: Registry, paths: tuple[Path, Path], out: Path, n: int, executor: Counting | None = None, *,
         planner: str = "go", objective: str = "time_taken", seed: int = 0) -> TuneSummary:
    """A tune in this process (trials too)."""
    setup = prepare(paths[0], registry, planner, paths[1], objective, seed, n)
    with Tuning(setup, registry, out) as tuning:
        tuning.run(n, executor or Counting(registry), limit_s=60.0)
        return tuning.summary()


def stored_trials(out: Path) -> pd.DataFrame:
    with results.open(out) as stored:
        return stored.trials


@pytest.mark.parametrize(("space", "expected"), [
    ({"sped": {"low": 0.3, "high": 1.5}},
     "unknown parameter of local planner 'gotogoal' 'sped'; did you mean 'speed'?"),
    ({"speed": {"low": 1.5, "high": 0.3}}, "speed: low (1.5) must be below high (0.3)"),
    ({"speed": {"low": 0.0, "high": 1.5, "log": True}}, "speed: a log range needs low > 0, got 0"),
    ({"speed": {"low": 0.3, "high": 1.5, "lg": True}}, "speed: unknown key 'lg'; did you mean 'log'?"),
    ({"speed": {"low": 0.3}}, "speed: needs 'low' and 'high' (or 'choices')"),
    ({"speed": {"low": "slow", "high": 1.5}}, "speed.low: must be a number, got 'slow'"),
    ({"speed": {"low": 0.3, "high": 1.0, "step": 0.3}}, "must be a whole number of steps (0.3)"),
    ({"speed": {"low": 0.3, "high": 1.0, "choices": [0.5]}}, "give either low and high, or choices, not both"),
    ({"mode": {"low": 0, "high": 1}}, "mode: is not a number (its default is 'ok'): give it choices, not a range"),
    ({"mode": {"choices": ["ok", "ok"]}}, "mode.choices[1]: 'ok' is listed twice"),
    ({"mode": {"choices": [1]}}, "parameter 'mode' must be str, got 1"),
    ({"mode": {"choices": [["ok"]]}}, "mode.choices[0]: must be a number, text, true/false or null"),
    ({}, "names no parameter to tune"),
])
def test_space_mistakes_are_one_line_errors(tmp_path, registry, space, expected):
    paths = files(tmp_path, space=space)
    with pytest.raises(UserError) as caught:
        prepare(paths[0], registry, "go", paths[1], "time_taken", 0, 8)
    assert expected in str(caught.value) and "\n" not in str(caught.value)


@pytest.mark.parametrize(("planner", "objective", "expected"), [
    ("og", "time_taken", "--planner: unknown planner label or local-planner plugin 'og'; did you mean 'go'?"),
    ("go", "time_takn", "--objective: unknown metric value 'time_takn'; did you mean 'time_taken'"),
    ("go", "travelled_x", "--objective travelled_x: its better-direction is 'none'"),
    ("go", "distance_travelled", "metrics leave out 'distance_travelled', which computes it"),
])
def test_planner_and_objective_mistakes_are_one_line_errors(tmp_path, registry, planner, objective, expected):
    paths = files(tmp_path)
    with pytest.raises(UserError, match=re.escape(expected)):
        prepare(paths[0], registry, planner, paths[1], objective, 0, 8)


def test_a_range_end_the_planner_refuses_is_an_error_before_anything_runs(tmp_path, registry):
    campaign = {**CAMPAIGN, "planners": {"c": {"plugin": "checked"}}}
    paths = files(tmp_path, campaign, {"top": {"low": 0.3, "high": 1.5}})  # the base speed is 0.4
    with pytest.raises(UserError, match="top: speed 0.4 m/s exceeds top 0.3 m/s"):
        prepare(paths[0], registry, "c", paths[1], "time_taken", 0, 8)


@pytest.mark.parametrize("args", [
    ("--space", "{dir}/bad_space.yaml", "--objective", "time_taken"),
    ("--space", "{dir}/space.yaml", "--objective", "travelled_x"),
    ("--space", "{dir}/space.yaml", "--objective", "time_taken", "--scheduler", "tcp://x:1", "--dask-local", "2"),
])
def test_cli_mistakes_exit_2_with_one_line_and_write_nothing(tmp_path, fake_env, args):
    paths = files(tmp_path)
    (tmp_path / "bad_space.yaml").write_text("speed: {low: 2, high: 1}\n")
    out = tmp_path / "out"
    proc = lpbench("tune", str(paths[0]), "--planner", "go", *[a.format(dir=tmp_path) for a in args],
                   "--n-trials", "8", "--out", str(out), *PLUGINS)
    assert proc.returncode == 2, proc.stderr
    assert len(error_lines(proc)) == 1 and error_lines(proc)[0].startswith("lpbench: error: "), proc.stderr
    assert not out.exists()


def test_tune_has_help():
    proc = lpbench("tune", "--help")
    assert proc.returncode == 0 and "--n-trials N" in proc.stdout and "--dask-local N" in proc.stdout


def test_a_failed_trial_scores_the_worst_success_of_its_scenario_made_worse():
    assert penalty(np.array([30.0, 42.0, 35.0]), "lower") == 84.0  # worst 42, moved by max(spread 12, |42|)
    assert penalty(np.array([-1.0, 5.0]), "lower") == 11.0  # the spread (6) is the larger
    assert penalty(np.array([0.2, 0.35]), "higher") == 0.0  # worst 0.2, moved down by max(0.15, 0.2)
    assert penalty(np.array([1.0, 1.0]), "higher") == 0.0  # a success flag: failing scores 0
    assert penalty(np.array([0.0, 0.0]), "lower") == 1.0  # a collision count: failing scores 1
    assert penalty(np.array([]), "lower") is None
    trials = pd.DataFrame([
        ("A", "p@0", True, 10.0), ("A", "p@0", True, 20.0), ("B", "p@0", True, 100.0), ("B", "p@0", True, 100.0),
        ("A", "p@1", True, 12.0), ("A", "p@1", False, 5.0), ("B", "p@1", True, np.nan), ("B", "p@1", True, 90.0),
        ("C", "p@1", False, np.nan),
    ], columns=["scenario", "planner", "ok", "value"])
    # A: a failure scores 20 + max(10, 20) (its value 5 ignored); B: NaN scores 100 + max(10, 100); C, where
    # nothing succeeded: the successes of every scenario stand in, worst 100 + max(90, 100)
    assert score(trials, "p@1", "lower") == pytest.approx((12 + 40 + 200 + 90 + 200) / 5)
    assert score(trials, "p@0", "lower") == pytest.approx(57.5)  # no failure: the plain mean
    assert score(trials.assign(ok=False), "p@0", "lower") is None  # nothing succeeded anywhere yet
    assert score(trials, "p@9", "lower") is None


def test_a_tune_of_8_candidates_writes_best_params_that_lpbench_trial_runs(tmp_path, fake_env, registry):
    paths = files(tmp_path)
    out = tmp_path / "out"
    proc = lpbench("tune", str(paths[0]), "--planner", "go", "--space", str(paths[1]), "--objective", "time_taken",
                   "--n-trials", "8", "--out", str(out), "--workers", "2", *PLUGINS)
    assert proc.returncode == 0, proc.stderr
    assert "8 candidates (8 run now)" in proc.stdout and "best: go@" in proc.stdout
    assert "best time_taken" in proc.stderr  # the progress bar
    counts = stored_trials(out).planner.value_counts()
    assert counts.to_dict() == {f"go@{k}": 2 for k in range(8)}
    study = optuna.load_study(study_name="fake-tune/go", storage=f"sqlite:///{out / 'study.db'}")
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 8
    assert study.trials[0].params == {"speed": 0.8, "mode": "ok"}  # the base is candidate 0
    failed = [t for t in study.trials if t.params["mode"] == "raise"]
    scored = [t.value for t in study.trials if t.params["mode"] == "ok"]
    assert failed and all(t.value > min(scored) for t in failed)
    best = study.best_trial
    component = registry.get("local_planner", "gotogoal")
    read = component.parameters(read_param_file(out / "best_params.yaml", component.defaults), "read back")
    assert read == component.parameters(best.params, "best")
    assert (out / "best_vs_base.html").exists() == (best.number != 0)
    page = (out / "tune.html").read_text()
    assert 'data-figure="history-figure"' in page and 'data-figure="importances-figure"' in page and "go@7" in page
    ran = lpbench("trial", "--world", "line", "--simulator", "kinematic", "--global-planner", "straight",
                  "--planner", "gotogoal", "--params", str(out / "best_params.yaml"), "--json", *PLUGINS)
    assert ran.returncode == 0, ran.stderr
    assert json.loads(ran.stdout)["params"]["local_planner"]["speed"] == best.params["speed"]


def test_a_rerun_with_more_candidates_runs_only_the_new_ones(tmp_path, fake_env):
    paths = files(tmp_path)
    out = tmp_path / "out"
    command = ("tune", str(paths[0]), "--planner", "go", "--space", str(paths[1]), "--objective", "time_taken",
               "--out", str(out), "--workers", "2", *PLUGINS)
    assert lpbench(*command, "--n-trials", "3").returncode == 0
    before = stored_trials(out)
    second = lpbench(*command, "--n-trials", "8")
    assert second.returncode == 0, second.stderr
    assert "8 candidates (5 run now)" in second.stdout
    after = stored_trials(out)
    assert after.planner.value_counts().to_dict() == {f"go@{k}": 2 for k in range(8)}
    pd.testing.assert_frame_equal(after.loc[before.index, ["key", "created"]], before[["key", "created"]])
    refused = lpbench(*command, "--n-trials", "8", "--seed", "1")
    assert refused.returncode == 2 and error_lines(refused) == [
        f"lpbench: error: {out} holds a tune of 'fake-tune/go' with another seed; rerun it as it was to resume it, "
        "or choose another --out"]
    assert len(stored_trials(out)) == 16


def test_a_candidate_interrupted_midway_is_finished_from_its_stored_trials(tmp_path, registry):
    paths = files(tmp_path)
    interrupted = Counting(registry, interrupt_after=5)  # candidates 0 and 1, and one trial of candidate 2
    with pytest.raises(KeyboardInterrupt):
        tune(registry, paths, tmp_path / "out", 4, interrupted)
    assert stored_trials(tmp_path / "out").planner.value_counts().to_dict() == {"go@0": 2, "go@1": 2, "go@2": 1}
    resumed = Counting(registry)
    summary = tune(registry, paths, tmp_path / "out", 4, resumed)
    assert sorted(resumed.ran) == ["A|go@2#1", "A|go@3#0", "A|go@3#1"]
    whole = tune(registry, paths, tmp_path / "whole", 4)
    assert [(c.number, dict(c.drawn), c.value) for c in summary.candidates] == [
        (c.number, dict(c.drawn), c.value) for c in whole.candidates]  # as if never interrupted
    assert all(c.finished and c.trials == 2 for c in summary.candidates)


def test_a_tune_whose_study_holds_the_fingerprint_with_defaults_in_it_resumes(tmp_path, registry):
    paths = files(tmp_path)
    out = tmp_path / "out"
    tune(registry, paths, out, 2)
    setup = prepare(paths[0], registry, "go", paths[1], "time_taken", 0, 3)
    claim = setup.claim(registry)
    study = optuna.load_study(study_name=setup.study_name, storage=f"sqlite:///{out / 'study.db'}")
    assert study.user_attrs["setup"]["campaign"] == claim.owner.fingerprint
    study.set_user_attr("setup", {**study.user_attrs["setup"], "campaign": claim.full_fingerprint})
    resumed = Counting(registry)
    summary = tune(registry, paths, out, 3, resumed)
    assert sorted(resumed.ran) == ["A|go@2#0", "A|go@2#1"] and len(summary.candidates) == 3
    study = optuna.load_study(study_name=setup.study_name, storage=f"sqlite:///{out / 'study.db'}")
    assert study.user_attrs["setup"]["campaign"] == claim.owner.fingerprint


def test_a_candidate_interrupted_while_drawing_draws_what_it_would_have_drawn(tmp_path, registry):
    paths = files(tmp_path)
    tune(registry, paths, tmp_path / "out", 2)
    with Tuning(prepare(paths[0], registry, "go", paths[1], "time_taken", 0, 3), registry, tmp_path / "out") as tuning:
        tuning.study.ask()  # as a run killed once Optuna had opened candidate 2, before it drew anything
    summary = tune(registry, paths, tmp_path / "out", 3)
    whole = tune(registry, paths, tmp_path / "whole", 3)
    drawn = [(dict(c.drawn), c.value) for c in summary.candidates]
    assert drawn == [(dict(c.drawn), c.value) for c in whole.candidates]


def running_candidates(out: Path) -> list[int]:
    """The numbers of the study's running candidates, read beside the tune that writes it."""
    db = out / "study.db"
    if not db.exists():
        return []
    try:
        with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True)) as conn:
            return [n for (n,) in conn.execute("SELECT number FROM trials WHERE state = 'RUNNING'")]
    except sqlite3.OperationalError:  # its tables are still being created
        return []


def test_ctrl_c_stops_a_tune_and_the_same_command_finishes_it(tmp_path, fake_env):
    opened, closed = tmp_path / "open", tmp_path / "closed"
    opened.touch()
    campaign = {**CAMPAIGN, "planners": {"g": {"plugin": "gated", "params": {"gate": str(opened)}}}}
    paths = files(tmp_path, campaign, {"gate": {"choices": [str(closed)]}})  # every drawn candidate waits
    out = tmp_path / "out"
    command = ("tune", paths[0], "--planner", "g", "--space", paths[1], "--objective", "time_taken",
               "--n-trials", "3", "--out", out, "--workers", "2", *PLUGINS, "--plugin", "tests.core.gated")
    proc = start(*command)
    try:
        wait_for(lambda: len(stored_keys(out)) == 2 and running_candidates(out) == [1], "candidate 1 running", proc)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(POLL_S) == 130
    finally:
        proc.kill()
    stderr = proc.stderr.read()
    assert "lpbench: tune: 1 of 3 candidates finished; the same command resumes it" in stderr, stderr
    assert "Traceback" not in stderr and not (out / "results.lock").exists()
    closed.touch()
    resumed = lpbench(*map(str, command))
    assert resumed.returncode == 0, resumed.stderr
    assert "3 candidates (2 run now)" in resumed.stdout
    assert stored_trials(out).planner.value_counts().to_dict() == {"g@0": 2, "g@1": 2, "g@2": 2}
    assert running_candidates(out) == []


@pytest.mark.parametrize(("change", "expected"), [
    ({"space": {"speed": {"low": 0.3, "high": 1.4}}}, "with another space"),
    ({"objective": "succeeded"}, "with another objective"),
    ({"campaign": {**CAMPAIGN, "base_seed": 4}}, "with another campaign"),
    ({"campaign": {**CAMPAIGN, "name": "renamed"}}, "holds the tune 'fake-tune/go', not 'renamed/go'"),
    ({"planner": "other"}, "holds the tune 'fake-tune/go', not 'fake-tune/other'"),
])
def test_a_rerun_of_another_tune_into_the_folder_is_refused(tmp_path, registry, change, expected):
    out = tmp_path / "out"
    tune(registry, files(tmp_path / "first"), out, 2)
    paths = files(tmp_path / "second", change.get("campaign", CAMPAIGN), change.get("space", SPACE))
    setup = prepare(paths[0], registry, change.get("planner", "go"), paths[1], change.get("objective", "time_taken"),
                    0, 4)
    with pytest.raises(UserError, match=expected):
        Tuning(setup, registry, out)
    assert len(stored_trials(out)) == 4


def test_a_folder_of_campaign_trials_is_not_taken_for_a_tune(tmp_path, registry):
    paths = files(tmp_path)
    out = tmp_path / "out"
    with ResultsStore(out) as store:
        campaign = load_campaign(paths[0], registry)
        claim = Claim.of_campaign(campaign)
        store.admit(claim)
        store.set_owner(claim.owner)
        run_campaign(campaign, registry, store, InProcessExecutor(registry))
    with pytest.raises(UserError, match=f"{out} holds campaign 'fake-tune' .*, not a tune; choose another --out"):
        Tuning(prepare(paths[0], registry, "go", paths[1], "time_taken", 0, 4), registry, out)
    assert sorted(os.listdir(out)) == ["results.db"] and len(stored_trials(out)) == 4


def test_a_candidate_the_planner_refuses_runs_nothing_and_scores_as_failed(tmp_path, registry):
    campaign = {**CAMPAIGN, "planners": {"c": {"plugin": "checked"}}}
    space = {"speed": {"low": 0.4, "high": 1.5}, "top": {"low": 0.4, "high": 1.5}}  # each end fits the base
    summary = tune(registry, files(tmp_path, campaign, space), tmp_path / "out", 8, planner="c")
    refused = [c for c in summary.candidates if c.refused]
    assert refused, [c.drawn for c in summary.candidates]
    counts = stored_trials(tmp_path / "out").planner.value_counts()
    for candidate in refused:
        assert candidate.drawn["speed"] > candidate.drawn["top"] and "exceeds top" in candidate.refused
        assert candidate.label not in counts and candidate.trials == 0
        earlier = [c.value for c in summary.candidates[:candidate.number] if not c.refused]
        assert candidate.value is not None and candidate.value > max(earlier)
    assert summary.best is not None and not summary.best.refused


def test_one_parameter_has_no_importances_and_the_base_out_of_the_space_still_runs(tmp_path, registry):
    summary = tune(registry, files(tmp_path, space={"speed": {"low": 1.0, "high": 1.5}}), tmp_path / "out", 3)
    assert summary.importances == {} and "one parameter" in summary.importance_note
    base = summary.candidates[0]
    assert base.drawn == {} and base.params == {"speed": 0.8} and base.trials == 2  # 0.8 lies outside [1, 1.5]
    assert summary.best is not None and summary.best.number != 0


def test_best_params_read_back_for_every_bundled_planner(tmp_path):
    installed = Registry.load(autoload=True)
    for name in ("dwb", "mppi", "teb"):
        component = installed.get("local_planner", name)
        params = component.parameters({}, name)
        path = tmp_path / f"{name}.yaml"
        path.write_text(controller_yaml(name, params, ["a comment"]))
        assert component.parameters(read_param_file(path, component.defaults), name) == params, name
    assert nested({"a": 1, "a.b": 2, "c.d": 3, "c.e.f": 4}) == {"a": 1, "a.b": 2, "c": {"d": 3, "e": {"f": 4}}}


@pytest.mark.slow
def test_tuning_the_real_dwb_writes_parameters_lpbench_trial_runs(tmp_path):
    out = tmp_path / "out"
    started = time.perf_counter()
    proc = lpbench("tune", str(ROOT / "campaigns" / "tune_quick.yaml"), "--planner", "dwb", "--space",
                   str(ROOT / "campaigns" / "dwb_space.yaml"), "--objective", "time_taken", "--n-trials", "4",
                   "--out", str(out), "--workers", "2")
    tuned = time.perf_counter() - started
    assert proc.returncode == 0, proc.stderr
    with sqlite3.connect(out / "results.db") as conn:
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == 8
    ran = lpbench("trial", "--world", "warehouse", "--task", "restock", "--planner", "dwb",
                  "--params", str(out / "best_params.yaml"), "--json")
    assert ran.returncode == 0, ran.stderr
    result = json.loads(ran.stdout)
    assert result["outcome"] == "succeeded", result["message"]
    print(f"tune of 4 candidates x 2 trials: {tuned:.1f} s; the trial: {time.perf_counter() - started - tuned:.1f} s")
