"""The runner's termination rules and fault handling, with in-test kinematic components."""

from __future__ import annotations

import dataclasses

import pytest

from lpbench_core.components import LocalPlannerComponent
from lpbench_core.errors import UserError
from lpbench_core.hookspecs import hookimpl
from lpbench_core.plugins import PluginInfo
from lpbench_core.outcome import Outcome
from lpbench_core.registry import Registry
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario

from .fakes import FAKE, GoToGoal


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE], autoload=False)


def scenario(mode: str = "ok", variant: str = "static", task: str = "main", **settings) -> Scenario:
    return Scenario(
        world="line", variant=variant, task=task,
        local_planner=ComponentConfig("gotogoal", {"mode": mode}),
        global_planner=ComponentConfig("straight"), simulator=ComponentConfig("kinematic"),
        seed=3, settings=RunSettings(**settings), robot=None, metrics=("travelled_x",),
    )


def test_reaching_the_goal_succeeds_and_records_everything(registry):
    result = run_trial(scenario(), registry)
    trace = result.trace
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    assert trace.xy[-1] == pytest.approx([6.0, 0.0], abs=0.25)
    # 80 Hz samples, 20 Hz cycles: four samples per cycle plus the initial one
    assert len(trace) == 4 * len(trace.cycles["t"]) + 1
    assert trace.cycles["planner.calls"][-1] == len(trace.cycles["t"])
    assert trace.cycles["compute_s"].min() >= 0.0
    assert len(trace.plans) == 1 and trace.plans[0].reason == "initial"
    assert result.metrics["travelled_x"] == pytest.approx(6.0, abs=0.25)
    assert trace.sim_time_s == pytest.approx(6.0, abs=0.3)


def test_the_goal_is_judged_on_the_localised_pose(registry):
    lost = dataclasses.replace(scenario(), simulator=ComponentConfig("kinematic", {"localisation_offset": 0.3}))
    trace = run_trial(lost, registry).trace
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    # it believes itself 0.3 m further on: it stops where that belief is within 0.25 m of x = 6
    assert trace.xy[-1][0] == pytest.approx(6.0 - 0.25 - 0.3, abs=0.06)


def test_driving_into_an_obstacle_is_a_collision(registry):
    trace = run_trial(scenario(variant="wall"), registry).trace
    assert trace.outcome.outcome is Outcome.COLLISION
    assert "wall" in trace.outcome.message
    assert trace.xy[-1][0] == pytest.approx(2.9, abs=0.05)


def test_timeout(registry):
    trace = run_trial(scenario(task="far", timeout=2.0), registry).trace
    assert trace.outcome.outcome is Outcome.TIMEOUT
    assert trace.sim_time_s == pytest.approx(2.0, abs=0.06)


def test_standing_still_is_stuck(registry):
    trace = run_trial(scenario("stand", stuck_window=1.0), registry).trace
    assert trace.outcome.outcome is Outcome.STUCK
    assert trace.sim_time_s == pytest.approx(1.0, abs=0.06)


@pytest.mark.parametrize(
    ("mode", "outcome", "words"),
    [
        ("raise", Outcome.ERROR, "local planner 'gotogoal' raised RuntimeError: boom (at tests/core/fakes.py:"),
        ("nan", Outcome.ERROR, "non-finite command"),
        ("busy", Outcome.ERROR, "of CPU time, over its budget of 0.1 s"),
    ],
)
def test_planner_faults_end_the_trial_not_the_process(registry, mode, outcome, words):
    trace = run_trial(scenario(mode, planner_budget=0.1), registry).trace
    assert trace.outcome.outcome is outcome
    assert words in trace.outcome.message


def test_local_failure_runs_the_first_recovery_then_replans(registry):
    trace = run_trial(scenario("fail_once"), registry).trace
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    assert [p.reason for p in trace.plans] == ["initial", "replan after clear_costmap: local planner: blocked"]
    (record,) = trace.meta["recoveries"]
    assert (record["name"], record["reason"], record["result"]) == (
        "clear_costmap", "local planner: blocked", "local planner restarted on the current path")


def test_persistent_local_failure_runs_the_recoveries_in_turn_then_gives_up(registry):
    trace = run_trial(scenario("fail", max_recoveries=7, wait_time=1.0), registry).trace
    assert trace.outcome.outcome is Outcome.PLANNER_FAILED
    assert trace.outcome.message == "local planner: blocked; gave up after 7 recoveries"
    names = [r["name"] for r in trace.meta["recoveries"]]
    assert names == ["clear_costmap", "escape", "spin", "wait", "back_up", "clear_costmap", "escape"]
    assert len(trace.plans) == 8
    waited = next(r for r in trace.meta["recoveries"] if r["name"] == "wait")
    assert waited["t_end"] - waited["t"] == pytest.approx(1.05, abs=1e-6)  # 1 s, then a stop command


def test_a_recovery_the_trial_ends_during_is_recorded(registry):
    # backing up 0.3 m drives the centre onto the stone 0.2 m behind it, which nothing could see
    trace = run_trial(scenario("fail", variant="underfoot", recoveries=["back_up"]), registry).trace
    assert trace.outcome.outcome is Outcome.COLLISION
    (record,) = trace.meta["recoveries"]
    assert record["name"] == "back_up" and record["reason"] == "local planner: blocked"
    assert record["result"] == f"ended the trial: {trace.outcome.message}"
    assert record["t_end"] > record["t"]


def test_without_recoveries_a_failure_only_replans(registry):
    trace = run_trial(scenario("fail", recoveries=[], max_recoveries=3), registry).trace
    assert trace.outcome.outcome is Outcome.PLANNER_FAILED
    assert [p.reason for p in trace.plans[1:]] == ["replan: local planner: blocked"] * 3
    assert trace.meta["recoveries"] == []


def test_local_failure_without_replanning_fails_at_once(registry):
    trace = run_trial(scenario("fail", replan="never"), registry).trace
    assert trace.outcome.outcome is Outcome.PLANNER_FAILED
    assert trace.outcome.message == "local planner: blocked"


def test_global_planner_failure(registry):
    sc = scenario()
    sc = Scenario(**{**sc.__dict__, "global_planner": ComponentConfig("straight", {"fail": True})})
    trace = run_trial(sc, registry).trace
    assert trace.outcome.outcome is Outcome.PLANNER_FAILED
    assert trace.outcome.message == "global planner: no path (asked to fail)"
    assert trace.global_path is None


def test_fixed_latency_delays_the_command(registry):
    lockstep = run_trial(scenario(), registry).trace
    delayed = run_trial(scenario(latency=0.1), registry).trace
    assert delayed.outcome.outcome is Outcome.SUCCEEDED
    first_move = lambda tr: tr.t[(tr.samples["vx"] > 0).argmax()]  # noqa: E731
    assert first_move(delayed) - first_move(lockstep) == pytest.approx(0.1, abs=0.013)


def test_same_seed_same_trace(registry):
    a, b = run_trial(scenario(), registry).trace, run_trial(scenario(), registry).trace
    assert (a.samples["x"] == b.samples["x"]).all()


def test_unknown_parameter_is_a_user_error(registry):
    sc = Scenario(**{**scenario().__dict__, "local_planner": ComponentConfig("gotogoal", {"sped": 1})})
    with pytest.raises(UserError, match=r"unknown parameter 'sped'; did you mean 'speed'\?"):
        run_trial(sc, registry)


@pytest.mark.parametrize(
    ("settings", "words"),
    [({"record_rate": 30.0}, "whole multiple"), ({"replan": "sometimes"}, r"replan: unknown value 'sometimes'"),
     ({"latency": "soon"}, r"latency: unknown value 'soon'"), ({"timeout": -1}, r"timeout: must be a number > 0")],
)
def test_bad_run_settings(settings, words):
    with pytest.raises(UserError, match=words):
        RunSettings(**settings)


def test_no_progress_triggers_a_recovery(registry):
    trace = run_trial(scenario("stall", progress_window=2.0), registry).trace
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    assert [p.reason for p in trace.plans] == [
        "initial", "replan after clear_costmap: no progress: moved less than 0.3 m in 2 s"]
    assert trace.plans[1].t == pytest.approx(2.0, abs=0.06)


def test_a_failed_replan_runs_the_next_recovery(registry):
    sc = scenario("fail_once", recoveries=["clear_costmap", "back_up"])
    sc = Scenario(**{**sc.__dict__, "global_planner": ComponentConfig("straight", {"fail_replans_near": 0.05})})
    trace = run_trial(sc, registry).trace
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    assert [p.reason for p in trace.plans] == ["initial", "replan after back_up: global planner: boxed in"]
    assert [r["result"] for r in trace.meta["recoveries"]] == ["local planner restarted on the current path",
                                                               "backed up 0.3 m"]
    backing = trace.cycles["cmd_vx"] < 0
    assert backing.sum() == 60  # 0.3 m at 0.1 m/s is 3 s: 60 cycles of 0.05 s
    assert trace.samples["x"].min() == pytest.approx(-0.3, abs=0.01)


def test_replans_that_keep_failing_end_the_trial_after_max_recoveries(registry):
    sc = scenario("fail_once", recoveries=["clear_costmap", "back_up"], max_recoveries=4)
    sc = Scenario(**{**sc.__dict__, "global_planner": ComponentConfig("straight", {"fail_replans_near": 5.0})})
    trace = run_trial(sc, registry).trace
    assert trace.outcome.outcome is Outcome.PLANNER_FAILED
    assert trace.outcome.message == "global planner: boxed in; gave up after 4 recoveries"
    assert [r["name"] for r in trace.meta["recoveries"]] == ["clear_costmap", "back_up"] * 2


def test_a_path_blocked_by_what_the_lasers_see_is_replanned(registry):
    # The wall is not on the map; the straight planner plans through it again, so every check replans.
    trace = run_trial(scenario(variant="wall"), registry).trace
    blocked = [p for p in trace.plans if p.reason == "replan: path blocked by sensed obstacles"]
    assert [p.t for p in blocked] == pytest.approx([0.0, 1.0, 2.0], abs=1e-9)
    assert trace.meta["replans"] == 3


def test_blocked_path_checks_are_off_with_replanning_on_failure_only(registry):
    trace = run_trial(scenario(variant="wall", replan="on_failure"), registry).trace
    assert [p.reason for p in trace.plans] == ["initial"]


def test_a_blocked_path_with_no_other_path_is_kept(registry):
    sc = scenario(variant="wall")
    sc = Scenario(**{**sc.__dict__, "global_planner": ComponentConfig("straight", {"fail_replans_near": 5.0})})
    trace = run_trial(sc, registry).trace
    assert [p.reason for p in trace.plans] == ["initial"]
    assert trace.outcome.outcome is Outcome.COLLISION  # the local planner drove on along the old path
    failed = trace.meta["failed_replans"]
    assert [r["t"] for r in failed] == pytest.approx([0.0, 1.0, 2.0], abs=1e-9)
    assert {(r["reason"], r["message"]) for r in failed} == {("replan: path blocked by sensed obstacles", "boxed in")}


def test_a_factory_that_declares_settings_is_given_the_trials(registry):
    built = []

    def make(params, robot, settings):
        built.append(settings)
        return GoToGoal({"mode": "ok", "speed": 1.0}, robot)

    class Probe:
        @staticmethod
        @hookimpl
        def lpbench_local_planners():
            return [LocalPlannerComponent("probe", make, "records its settings")]

    probed = Registry.load([FAKE, (Probe, PluginInfo("probe", "x", "1"))], autoload=False)
    chosen = dataclasses.replace(scenario(xy_goal_tolerance=0.1, control_rate=10.0),
                                 local_planner=ComponentConfig("probe"))
    assert run_trial(chosen, probed).trace.succeeded
    assert built == [chosen.settings]


def test_a_factory_gets_the_settings_and_the_seed_it_declares():
    def both(params, robot, settings=None, seed=0):
        return settings, seed

    def neither(params, robot):
        return "built"

    settings = RunSettings(control_rate=10.0, record_rate=40.0)
    assert LocalPlannerComponent("both", both, "").build({}, None, settings=settings, seed=7) == (settings, 7)
    assert LocalPlannerComponent("neither", neither, "").build({}, None, settings=settings, seed=7) == "built"
