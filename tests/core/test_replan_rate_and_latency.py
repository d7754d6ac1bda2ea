"""Two run settings the runner acts on: ``replan: rate`` replans every ``1/replan_rate`` s (at most
``max_replans`` times), and ``latency: measured`` delays each command by the time its planner took."""

from __future__ import annotations

import math
import time

import pytest

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.hookspecs import hookimpl
from lpbench_core.outcome import Outcome
from lpbench_core.plugins import PluginInfo
from lpbench_core.registry import Registry
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario
from lpbench_core.trace import Trace

from .fakes import FAKE, GoToGoal

FIRST_CALL_S = 0.1
"""Wall s the slow starter sleeps in its first call: at least that long, however fast the machine."""
RECORD_PERIOD = 1.0 / RunSettings().record_rate
ARRIVAL_S = 5.75
"""When the fakes' trial arrives: within 0.25 m (the goal tolerance) of x = 6 at 1 m/s from rest, give or take
a cycle of its 1 mm localisation noise."""


class SlowStarter(GoToGoal):
    """Drives at the goal as ``gotogoal`` does, sleeping :data:`FIRST_CALL_S` in its first call."""

    def compute(self, obs):
        if self.calls == 0:
            time.sleep(FIRST_CALL_S)
        return super().compute(obs)


class Slow:
    @staticmethod
    @hookimpl
    def lpbench_local_planners():
        return [LocalPlannerComponent("slow_starter", SlowStarter, "sleeps in its first call",
                                      {"mode": "ok", "speed": 1.0})]


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE, (Slow, PluginInfo("slow", "lpbench-test-slow", "0"))], autoload=False)


def run(registry: Registry, planner: str = "gotogoal", **settings) -> Trace:
    """A trial along the fakes' ``line`` world: 6 m straight ahead at 1 m/s, nothing in the way."""
    sc = Scenario(world="line", variant="static", task="main", local_planner=ComponentConfig(planner),
                  global_planner=ComponentConfig("straight"), simulator=ComponentConfig("kinematic"), seed=5,
                  settings=RunSettings(**settings), metrics=())
    return run_trial(sc, registry).trace


def periodic(trace: Trace) -> list[float]:
    return [p.t for p in trace.plans if p.reason == "replan: periodic"]


@pytest.mark.parametrize("rate", [2.0, 1.0])
def test_replan_rate_replans_every_period_until_the_goal(registry, rate):
    trace = run(registry, replan="rate", replan_rate=rate)
    assert trace.succeeded and trace.sim_time_s == pytest.approx(ARRIVAL_S, abs=0.06)
    # The initial plan is made at t = 0; from then on one every 1/rate s until the trial arrives.
    expected = [k / rate for k in range(1, math.ceil(ARRIVAL_S * rate)) if k / rate < ARRIVAL_S]
    assert periodic(trace) == pytest.approx(expected, abs=1e-9)
    assert trace.meta["replans"] == len(expected)
    assert [p.reason for p in trace.plans[:1]] == ["initial"]


def test_replan_rate_stops_at_max_replans(registry):
    trace = run(registry, replan="rate", replan_rate=2.0, max_replans=3)
    assert periodic(trace) == pytest.approx([0.5, 1.0, 1.5], abs=1e-9)


def test_other_policies_make_no_periodic_replans(registry):
    assert periodic(run(registry, replan="on_blocked", replan_rate=2.0)) == []


def first_move(trace: Trace) -> float:
    """Time (s) of the first sample in which the base moves."""
    return float(trace.t[(trace.samples["vx"] > 0).argmax()])


def test_measured_latency_delays_a_command_by_its_planners_compute_time(registry):
    trace = run(registry, "slow_starter", latency="measured")
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    took = trace.cycles["compute_s"][0]
    assert took >= FIRST_CALL_S
    # The first command, sent at t = 0, is applied at the first record period that starts at or after its
    # compute time (later commands queue behind it), and the base moves in the sample that period ends with.
    applied = math.ceil((took - 1e-9) / RECORD_PERIOD) * RECORD_PERIOD
    assert first_move(trace) == pytest.approx(applied + RECORD_PERIOD, abs=1e-9)


def test_lockstep_ignores_the_compute_time(registry):
    trace = run(registry, "slow_starter", latency="lockstep")
    assert trace.cycles["compute_s"][0] >= FIRST_CALL_S
    assert first_move(trace) == pytest.approx(RECORD_PERIOD, abs=1e-9)  # moving by the end of the first sample
