"""Planner compute time and real-time factor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lpbench_metrics.timing import PlannerComputeTime, RealTimeFactor

from .metric_traces import build_trace


def test_compute_time_percentiles_in_milliseconds():
    # 1, 2, ..., 100 ms: median 50.5, 95th percentile 95.05 (linear between cycles 95 and 96).
    trace = build_trace(np.arange(100.0), compute_s=np.arange(1, 101) / 1e3)
    assert PlannerComputeTime().compute(trace) == pytest.approx({
        "compute_time_p50_ms": 50.5,
        "compute_time_p95_ms": 95.05,
        "compute_time_max_ms": 100.0,
        "compute_time_mean_ms": 50.5,
    })


def test_no_cycles_is_undefined():
    assert all(math.isnan(v) for v in PlannerComputeTime().compute(build_trace([0.0])).values())


def test_real_time_factor():
    trace = build_trace(np.linspace(2.0, 22.0, 11), wall_time_s=5.0)
    assert RealTimeFactor().compute(trace) == {"real_time_factor": pytest.approx(4.0)}


def test_real_time_factor_without_wall_time_is_undefined():
    assert math.isnan(RealTimeFactor().compute(build_trace([0.0, 1.0]))["real_time_factor"])
