"""What the robot saw and planned locally, recorded at the run's trace_rate: scans, local plans and the
pose each cycle was given; stored compressed in the real SQLite store and read back."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from lpbench_core import results
from lpbench_core.faults import optional_method
from lpbench_core.outcome import Outcome
from lpbench_core.registry import Registry
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.runner import run_trial
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario
from lpbench_core.store_owner import Claim, Owner, admit, stored_form

from .fakes import FAKE


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE], autoload=False)


def scenario(mode: str = "ok", **settings) -> Scenario:
    return Scenario(
        world="line", variant="static", task="main", local_planner=ComponentConfig("gotogoal", {"mode": mode}),
        global_planner=ComponentConfig("straight"), simulator=ComponentConfig("kinematic"),
        seed=3, settings=RunSettings(**settings), robot=None, metrics=("travelled_x",),
    )


@pytest.fixture(scope="module")
def traced(registry):
    return run_trial(scenario(), registry)


def test_views_are_taken_every_fourth_cycle_at_5_hz_of_a_20_hz_loop(traced):
    trace = traced.trace
    cycle_t = trace.cycles["t"]
    expected = cycle_t[::4]  # 20 Hz / 5 Hz
    assert len(trace.scans) == 2  # the bundled robot's front and back lasers
    for scan in trace.scans:
        np.testing.assert_array_equal(scan.t, expected)
        assert scan.ranges.shape == (len(expected), 541) and scan.ranges.dtype == np.float32
    assert [s.name for s in trace.scans] == ["front_laser", "back_laser"]
    np.testing.assert_array_equal(trace.local_plans.t, expected)


def test_each_local_plan_starts_at_the_pose_its_cycle_was_given(traced):
    trace = traced.trace
    at = {t: k for k, t in enumerate(trace.cycles["t"])}
    for i, t in enumerate(trace.local_plans.t):
        k = at[t]
        plan = trace.local_plans[i]
        assert plan.shape == (5, 3)
        assert plan[0].tolist() == [trace.cycles[f"pose_{a}"][k] for a in ("x", "y", "yaw")]
        assert plan[-1, :2].tolist() == [6.0, 0.0]  # the fake's plan ends at the goal


def test_every_cycle_records_the_localised_pose_and_odometry_it_was_given(traced):
    cycles = traced.trace.cycles
    for column in ("pose_x", "pose_y", "pose_yaw", "odom_x", "odom_y", "odom_yaw", "odom_vx", "odom_wz"):
        assert np.isfinite(cycles[column]).all()
    # the fake simulator's odometry velocity is the command of the cycle before
    np.testing.assert_array_equal(cycles["odom_vx"][1:], cycles["cmd_vx"][:-1])


def test_recording_views_changes_nothing_else(registry, traced):
    bare = run_trial(scenario(trace_rate=0.0), registry)
    assert bare.trace.scans == () and len(bare.trace.local_plans) == 0
    assert bare.metrics == traced.metrics
    for part in ("samples", "cycles"):
        ours, theirs = getattr(traced.trace, part), getattr(bare.trace, part)
        assert ours.keys() == theirs.keys()
        for name in ours.keys() - {"compute_s"}:  # wall time, different on every run
            np.testing.assert_array_equal(ours[name], theirs[name])


def test_a_planner_without_a_plan_this_cycle_records_an_empty_one(registry):
    trace = run_trial(scenario("no_plan"), registry).trace
    assert trace.outcome.outcome is Outcome.SUCCEEDED
    assert len(trace.local_plans) == len(trace.scans[0].t) > 0
    assert len(trace.local_plans.poses) == 0


def test_a_local_plan_that_is_not_poses_ends_the_trial_as_an_error(registry):
    trace = run_trial(scenario("bad_plan"), registry).trace
    assert trace.outcome.outcome is Outcome.ERROR
    assert "local_plan() returned (4, 2) values" in trace.outcome.message


def test_local_plan_is_optional():
    class Bare:
        def compute(self, obs):
            return None

    assert optional_method(Bare(), "local_plan") is None
    assert optional_method(Bare(), "compute") is not None


def test_the_store_keeps_scans_to_the_millimetre_and_plans_in_float32(tmp_path, traced):
    sc = traced.scenario
    with ResultsStore(tmp_path) as store:
        store.add(TrialRecord("k", "c", "cell", 0, sc, traced.trace, traced.metrics))
    with results.open(tmp_path) as stored:
        trial_id = int(stored.trials.index[0])
        back = stored.trace(trial_id)
        bare = stored.trace(trial_id, views=False)
    for ours, theirs in zip(traced.trace.scans, back.scans, strict=True):
        assert dataclasses.replace(ours, t=None, ranges=None) == dataclasses.replace(theirs, t=None, ranges=None)
        np.testing.assert_array_equal(ours.t, theirs.t)
        finite = np.isfinite(ours.ranges)
        np.testing.assert_array_equal(finite, np.isfinite(theirs.ranges))
        assert np.abs(ours.ranges[finite] - theirs.ranges[finite]).max() <= 0.0005 + 1e-6
    np.testing.assert_array_equal(back.local_plans.t, traced.trace.local_plans.t)
    np.testing.assert_array_equal(back.local_plans.offsets, traced.trace.local_plans.offsets)
    np.testing.assert_allclose(back.local_plans.poses, traced.trace.local_plans.poses, atol=1e-5)
    assert bare.scans == () and len(bare.local_plans) == 0
    np.testing.assert_array_equal(bare.samples["x"], back.samples["x"])


def test_a_trial_recorded_without_views_reads_back_without_them(tmp_path, registry):
    bare = run_trial(scenario(trace_rate=0.0), registry)
    with ResultsStore(tmp_path) as store:
        store.add(TrialRecord("k", "c", "cell", 0, bare.scenario, bare.trace, bare.metrics))
    with results.open(tmp_path) as stored:
        back = stored.trace(int(stored.trials.index[0]))
    assert back.scans == () and len(back.local_plans) == 0


def test_a_stored_trial_from_before_trace_rate_existed_still_belongs_to_its_campaign():
    sc = scenario()
    before = stored_form(sc)
    del before["settings"]["trace_rate"]  # as lpbench stored it before the setting existed
    owner = Owner("campaign", "c", "old")
    claim = Claim(Owner("campaign", "c", "new"), {"k": stored_form(sc)})
    admit("store", owner, {"k": before}, claim, extend=True)  # nothing raised
    reseeded = json.loads(json.dumps(before)) | {"seed": 4}
    with pytest.raises(Exception, match="now plans it otherwise"):
        admit("store", owner, {"k": reseeded}, claim, extend=True)
