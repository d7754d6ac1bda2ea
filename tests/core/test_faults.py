"""A fault in a component's code ends the trial with outcome ``error`` and a one-line message naming the
component, the exception and where it was raised; the process goes on, and the traceback is kept."""

from __future__ import annotations

import json
import os
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lpbench_core import results
from lpbench_core.outcome import Outcome
from lpbench_core.plugins import PluginInfo
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, Scenario

from ..plugin_api import faulty_components
from .fakes import FAKE

ROOT = Path(__file__).resolve().parents[2]
FAULTY = (faulty_components, PluginInfo("faulty", "lpbench-faulty", "0.0.7"))
HERE = "tests/plugin_api/faulty_components.py"


def line_of(text: str) -> int:
    """The line of ``faulty_components.py`` that holds ``text``."""
    lines = (ROOT / HERE).read_text().splitlines()
    return next(n for n, line in enumerate(lines, start=1) if text in line)


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE, FAULTY], autoload=False)


def scenario(planner: str = "gotogoal", simulator: str = "kinematic", metrics=("travelled_x",)) -> Scenario:
    return Scenario(world="line", variant="static", task="main", local_planner=ComponentConfig(planner),
                    global_planner=ComponentConfig("straight"), simulator=ComponentConfig(simulator), seed=1,
                    metrics=metrics)


def test_a_factory_that_raises_ends_the_trial_with_where(registry):
    trace = run_trial(scenario("factory_raises"), registry).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message == (f"local planner 'factory_raises' (its factory) raised RuntimeError: cannot build "
                                     f"(at {HERE}:{line_of('cannot build')})")
    assert "Traceback (most recent call last)" in trace.meta["traceback"]
    assert 'raise RuntimeError("cannot build")' in trace.meta["traceback"]


def test_a_compute_that_raises_ends_the_trial_with_where(registry):
    trace = run_trial(scenario("compute_raises"), registry).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message == (f"local planner 'compute_raises' raised ZeroDivisionError: float division by "
                                     f"zero (at {HERE}:{line_of('/ 0.0')})")
    assert len(trace.plans) == 1  # the global plan was made; the first cycle raised


def test_a_simulator_that_raises_is_named(registry):
    trace = run_trial(scenario(simulator="load_raises"), registry).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message == (f"simulator 'load_raises' raised OSError: no display "
                                     f"(at {HERE}:{line_of('no display')})")


def test_a_metric_whose_factory_raises_gives_nan_and_a_note(registry):
    result = run_trial(scenario(metrics=("travelled_x", "unbuildable")), registry)
    assert result.trace.succeeded
    assert math.isnan(result.metrics["unbuildable_value"]) and result.metrics["travelled_x"] > 5.0
    assert result.trace.meta["metric_errors"] == [
        f"metric 'unbuildable' (its factory) raised ValueError: no such table (at {HERE}:{line_of('no such table')})"]


def test_the_stored_trial_names_each_component_with_its_distribution_and_version(registry, tmp_path):
    result = run_trial(scenario("compute_raises"), registry)
    record = TrialRecord("k", "c", "line/static|compute_raises", 0, result.scenario, result.trace, result.metrics,
                         result.versions)
    with ResultsStore(tmp_path) as store:
        store.add(record)
    with results.open(tmp_path) as stored:
        meta = json.loads(stored.trials["meta"].iloc[0])
        versions = json.loads(stored.trials["versions"].iloc[0])
    assert meta["components"]["local_planner"] == {"name": "compute_raises", "plugin": "faulty",
                                                   "distribution": "lpbench-faulty", "version": "0.0.7"}
    assert meta["components"]["simulator"]["distribution"] == "lpbench-test-fakes"
    assert meta["components"]["metrics"] == [{"name": "travelled_x", "plugin": "fakes",
                                              "distribution": "lpbench-test-fakes", "version": "0"}]
    assert meta["params"]["local_planner"] == {"speed": 0.3}
    assert "ZeroDivisionError" in meta["traceback"]
    assert versions["lpbench"]  # installed distributions; the in-test ones are not installed


def test_a_hook_that_raises_is_reported_and_the_others_still_run(registry):
    seen = []

    class Logger:
        @staticmethod
        @faulty_components.hookimpl
        def lpbench_trial_finished(record):
            seen.append(record.key)

    class Broken:
        @staticmethod
        @faulty_components.hookimpl
        def lpbench_trial_finished(record):
            raise KeyError("exporter")

    hooked = Registry.load([FAKE, (Broken, PluginInfo("broken", "x", "1")), (Logger, PluginInfo("logger", "y", "1"))],
                           autoload=False)
    result = run_trial(scenario(), hooked)
    record = TrialRecord("k", "c", "cell", 0, result.scenario, result.trace, result.metrics)
    faults = hooked.trial_finished(record)
    assert seen == ["k"]
    assert len(faults) == 1
    assert re.fullmatch(r"plugin 'broken' \(lpbench_trial_finished\) raised KeyError: 'exporter' \(at tests/core/"
                        r"test_faults\.py:\d+\)", faults[0])


def lpbench_trial(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "lpbench_core", "trial", "--world", "warehouse", "--plugin",
                           "tests.plugin_api.faulty_components", *args], capture_output=True, text=True, cwd=ROOT)


@pytest.mark.parametrize(("planner", "words"), [("factory_raises", "RuntimeError: cannot build"),
                                                 ("compute_raises", "ZeroDivisionError: float division by zero")])
def test_lpbench_trial_exits_1_with_the_message_and_no_traceback(planner, words):
    proc = lpbench_trial("--planner", planner, "--json")
    assert proc.returncode == 1, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["outcome"] == "error"
    assert words in summary["message"] and f"(at {HERE}:" in summary["message"]
    assert "Traceback" not in proc.stderr


def test_lpbench_trial_prints_the_traceback_when_asked():
    proc = lpbench_trial("--planner", "compute_raises", "--traceback")
    assert proc.returncode == 1
    assert proc.stdout.startswith("error: local planner 'compute_raises' raised ZeroDivisionError")
    assert "Traceback (most recent call last)" in proc.stderr
    assert "return Twist(self.speed / 0.0, 0.0)" in proc.stderr


def test_lpbench_plugins_lists_a_component_whose_code_cannot_be_imported_as_broken():
    proc = subprocess.run([sys.executable, "-m", "lpbench_core", "plugins", "--json", "--plugin",
                           "tests.plugin_api.faulty_components"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    listed = {e["name"]: e for e in json.loads(proc.stdout)["local_planner"]}
    assert (listed["code_missing"]["status"], listed["code_missing"]["error"]) == (
        "broken", "ModuleNotFoundError: No module named 'lpbench_faulty'")
    assert {listed[n]["status"] for n in ("dwb", "teb", "factory_raises", "compute_raises")} == {"ok"}
    table = subprocess.run([sys.executable, "-m", "lpbench_core", "plugins", "--plugin",
                            "tests.plugin_api.faulty_components"], capture_output=True, text=True, cwd=ROOT,
                           env={**os.environ, "COLUMNS": "200"})
    row = next(line for line in table.stdout.splitlines() if "code_missing" in line)
    assert "broken" in row and "ModuleNotFoundError" in row
