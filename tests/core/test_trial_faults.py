"""Faults the runner must contain, beyond a factory or a local planner that raises (``test_faults.py``): a
simulator that raises in the middle of a trial or on close, a simulator whose answers break the runner, a
global planner that raises something other than ``PlanningFailed`` (first plan or replan), and a metric
whose ``compute`` raises. Each ends the trial (outcome ``error``; a metric: NaN and a note), never the
process, with what was recorded kept."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest

from lpbench_core import results
from lpbench_core.components import GlobalPlannerComponent, MetricComponent, MetricValue, SimulatorComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.outcome import Outcome
from lpbench_core.plugins import PluginInfo
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.runner import TrialResult, run_trial
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario

from .fakes import FAKE, KinematicSim, StraightLine

HERE = "tests/core/test_trial_faults.py"
FAIL_AT = 1.0
"""Sim time (s) at which the breaking simulator's chosen method starts to raise."""


def line_of(text: str) -> int:
    """The first line of this file that holds ``text`` (the components' come before the tests')."""
    lines = Path(__file__).read_text().splitlines()
    return next(n for n, line in enumerate(lines, start=1) if text in line)


class BreaksMidway(KinematicSim):
    """The fakes' kinematic simulator whose ``fails_in`` method (``step``, ``observe``, ``ground_truth``)
    raises from sim time :data:`FAIL_AT` on, or (``garbage``) whose ``ground_truth`` then returns a string;
    ``close_raises`` makes ``close`` raise. With ``fails_in`` ``clearances`` (which raises) or
    ``measures_after``, its ground truth leaves the clearance NaN for :meth:`clearances`: x + 10 t."""

    def __init__(self, params: dict) -> None:
        super().__init__(params)
        self.fails_in, self.close_raises = params["fails_in"], params["close_raises"]
        self.closed = False

    def _due(self, method: str) -> bool:
        return self.fails_in == method and self.time >= FAIL_AT - 1e-9

    def _check(self, method: str) -> None:
        if self._due(method):
            raise RuntimeError(f"{method} lost the wheel encoders")

    def step(self, duration):
        self._check("step")
        super().step(duration)

    def observe(self):
        self._check("observe")
        return super().observe()

    def ground_truth(self):
        self._check("ground_truth")
        if self._due("garbage"):
            return "no ground truth"
        truth = super().ground_truth()
        after = self.fails_in in ("clearances", "measures_after")
        return dataclasses.replace(truth, clearance=math.nan) if after else truth

    def clearances(self, t, poses):
        if self.fails_in == "clearances":
            raise RuntimeError("clearances lost the map")
        assert not self.closed, "clearances() after close()"
        return poses[:, 0] + 10.0 * t

    def close(self):
        self.closed = True
        if self.close_raises:
            raise OSError("engine already disconnected")


class RaisesOnPlan(StraightLine):
    """The fakes' straight-line planner, raising ``ValueError`` on every plan after its first ``plans_ok``."""

    def __init__(self, params: dict, robot: object) -> None:
        super().__init__({"fail": False, "fail_replans_near": 0.0}, robot)
        self.plans_ok, self.made = params["plans_ok"], 0

    def plan(self, start, goal, known_map, seed):
        if self.made >= self.plans_ok:
            raise ValueError("no costmap layer named static")
        self.made += 1
        return super().plan(start, goal, known_map, seed)


class RaisesOnCompute:
    """A metric whose ``compute`` raises, whatever the trace."""

    def __init__(self, params: dict) -> None:
        pass

    def compute(self, trace):
        raise ValueError("the trace has no arm samples")


class Faulty:
    @staticmethod
    @hookimpl
    def lpbench_simulators():
        return [SimulatorComponent("breaks", BreaksMidway, "raises mid-trial",
                                   {"physics_rate": 400.0, "localisation_offset": 0.0, "fails_in": "none",
                                    "close_raises": False})]

    @staticmethod
    @hookimpl
    def lpbench_global_planners():
        return [GlobalPlannerComponent("raises", RaisesOnPlan, "raises after some plans", {"plans_ok": 0})]

    @staticmethod
    @hookimpl
    def lpbench_metrics():
        values = (MetricValue("arm_sway", "m", "lower"), MetricValue("arm_sway_max", "m", "lower"))
        return [MetricComponent("arm_sway", RaisesOnCompute, "its compute raises", values=values)]


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE, (Faulty, PluginInfo("faulty-trials", "lpbench-test-faulty-trials", "0"))],
                         autoload=False)


def trial(registry: Registry, simulator: dict | None = None, global_planner: ComponentConfig | None = None,
          local_mode: str = "ok", metrics: tuple[str, ...] = ("travelled_x",), **settings) -> TrialResult:
    """A trial of the fakes' ``line`` world (6 m at 1 m/s) with the breaking simulator (``simulator``: its
    parameters) and the given global planner."""
    sc = Scenario(world="line", variant="static", task="main",
                  local_planner=ComponentConfig("gotogoal", {"mode": local_mode}),
                  global_planner=global_planner or ComponentConfig("straight"),
                  simulator=ComponentConfig("breaks", simulator or {}), seed=4, settings=RunSettings(**settings),
                  metrics=metrics)
    return run_trial(sc, registry)


@pytest.mark.parametrize(("method", "last_sample"), [
    ("step", FAIL_AT),  # the step from FAIL_AT on raises: the sample at FAIL_AT is the last
    ("observe", FAIL_AT),  # the cycle at FAIL_AT observes first, after its sample was taken
    ("ground_truth", FAIL_AT - 0.0125),  # the sample at FAIL_AT is the one that raises: one record period less
])
def test_a_simulator_that_raises_mid_trial_ends_it_as_an_error_with_what_was_recorded(registry, method, last_sample):
    result = trial(registry, {"fails_in": method})
    trace = result.trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message == (f"simulator 'breaks' raised RuntimeError: {method} lost the wheel encoders "
                                     f"(at {HERE}:{line_of('lost the wheel encoders')})")
    assert "Traceback (most recent call last)" in trace.meta["traceback"]
    assert trace.t[-1] == pytest.approx(last_sample, abs=1e-9)
    assert result.metrics["travelled_x"] == pytest.approx(last_sample, abs=0.02)  # 1 m/s from rest, no ramp


def test_a_simulator_whose_answers_break_the_runner_is_an_error_of_the_runner(registry):
    trace = trial(registry, {"fails_in": "garbage"}).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message.startswith("lpbench's trial runner raised AttributeError: 'str' object has no "
                                            "attribute 'pose' (at lpbench_core/trace.py:")
    assert trace.t[-1] == pytest.approx(FAIL_AT - 0.0125, abs=1e-9)


def test_clearances_left_for_after_the_trial_are_measured_then_all_at_once_before_close(registry):
    trace = trial(registry, {"fails_in": "measures_after"}).trace
    assert trace.succeeded
    samples = trace.samples
    assert samples["clearance"].tolist() == (samples["x"] + 10.0 * samples["t"]).tolist()


def test_a_simulator_whose_clearances_raise_fails_a_trial_that_had_succeeded(registry):
    trace = trial(registry, {"fails_in": "clearances"}).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message == (f"simulator 'breaks' raised RuntimeError: clearances lost the map "
                                     f"(at {HERE}:{line_of('clearances lost the map')})")
    assert trace.xy[-1] == pytest.approx([5.75, 0.0], abs=0.06)  # the drive to the goal is all there
    assert all(math.isnan(value) for value in trace.samples["clearance"].tolist())


def test_a_simulator_whose_close_raises_fails_a_trial_that_had_succeeded(registry):
    trace = trial(registry, {"close_raises": True}).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message == (f"simulator 'breaks' raised OSError: engine already disconnected "
                                     f"(at {HERE}:{line_of('engine already disconnected')})")
    assert trace.xy[-1] == pytest.approx([5.75, 0.0], abs=0.06)  # the drive to the goal is all there
    assert trace.sim_time_s == pytest.approx(5.75, abs=0.06)


def test_a_failing_close_after_a_fault_keeps_the_first_fault(registry):
    trace = trial(registry, {"fails_in": "step", "close_raises": True}).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message.startswith("simulator 'breaks' raised RuntimeError: step lost the wheel encoders")


@pytest.mark.parametrize(("plans_ok", "local_mode", "settings", "raised_at"), [
    (0, "ok", {}, 0.0),  # the initial plan
    (1, "ok", {"replan": "rate", "replan_rate": 2.0}, 0.5),  # the first periodic replan, 1 / 2 Hz in
    (1, "fail_once", {"recoveries": []}, 0.0),  # the replan that answers the local planner's first failure
])
def test_a_global_planner_fault_is_an_error_not_a_planning_failure(registry, plans_ok, local_mode, settings,
                                                                   raised_at):
    trace = trial(registry, global_planner=ComponentConfig("raises", {"plans_ok": plans_ok}), local_mode=local_mode,
                  **settings).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert trace.outcome.message == (f"global planner 'raises' raised ValueError: no costmap layer named static "
                                     f"(at {HERE}:{line_of('no costmap layer named static')})")
    assert "ValueError" in trace.meta["traceback"]
    assert len(trace.plans) == plans_ok
    assert trace.t[-1] == pytest.approx(raised_at, abs=1e-9)


def test_a_metric_whose_compute_raises_gives_nan_and_a_note_and_is_stored_so(registry, tmp_path):
    result = trial(registry, metrics=("travelled_x", "arm_sway"))
    assert result.trace.succeeded
    assert math.isnan(result.metrics["arm_sway"]) and math.isnan(result.metrics["arm_sway_max"])
    assert result.metrics["travelled_x"] == pytest.approx(5.75, abs=0.06)
    note = (f"metric 'arm_sway' raised ValueError: the trace has no arm samples "
            f"(at {HERE}:{line_of('the trace has no arm samples')})")
    assert result.trace.meta["metric_errors"] == [note]
    record = TrialRecord("k", "c", "line/static|gotogoal", 0, result.scenario, result.trace, result.metrics,
                         result.versions)
    with ResultsStore(tmp_path) as store:
        store.add(record)
    with results.open(tmp_path) as stored:
        row = stored.metrics_wide().iloc[0]
        meta = json.loads(stored.trials["meta"].iloc[0])
    assert row.outcome == "succeeded"
    assert math.isnan(row.arm_sway) and math.isnan(row.arm_sway_max)
    assert row.travelled_x == pytest.approx(5.75, abs=0.06)
    assert meta["metric_errors"] == [note]
