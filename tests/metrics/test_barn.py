"""BARN score: success times optimal time over the clipped actual time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_core.errors import UserError
from lpbench_core.outcome import Outcome
from lpbench_metrics.barn import BarnScore

from .metric_traces import build_trace

PLAN = [[0.0, 0.0], [6.0, 0.0], [6.0, 4.0]]  # 10 m: t_opt = 10 s at 1 m/s


@pytest.mark.parametrize(
    ("taken", "score"),
    [(30.0, 10.0 / 30.0), (12.0, 0.5), (100.0, 0.125)],
    ids=["within the clip", "faster than 2 t_opt", "slower than 8 t_opt"],
)
def test_score_of_a_success(taken, score):
    trace = build_trace(np.linspace(0.0, taken, 5), plan=PLAN)
    assert BarnScore().compute(trace) == pytest.approx({"barn_score": score, "barn_optimal_time": 10.0})


def test_max_speed_scales_the_optimal_time():
    trace = build_trace(np.linspace(0.0, 30.0, 5), plan=PLAN)
    values = BarnScore(max_speed=2.0).compute(trace)
    assert values == pytest.approx({"barn_score": 5.0 / 30.0, "barn_optimal_time": 5.0})


def test_failure_scores_zero():
    trace = build_trace(np.linspace(0.0, 30.0, 5), plan=PLAN, outcome=Outcome.STUCK)
    assert BarnScore().compute(trace) == {"barn_score": 0.0, "barn_optimal_time": pytest.approx(10.0)}


def test_failure_without_a_plan():
    values = BarnScore().compute(build_trace([0.0], outcome=Outcome.PLANNER_FAILED))
    assert values["barn_score"] == 0.0
    assert math.isnan(values["barn_optimal_time"])


def test_rejects_crossed_clip_bounds():
    with pytest.raises(UserError, match="time_clip_max"):
        BarnScore(time_clip_min=8.0, time_clip_max=2.0)
