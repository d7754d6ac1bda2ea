"""Cost in time: how long the local planner computed per cycle, and how fast the trial ran."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.components import MetricValue
from lpbench_core.trace import Trace

from .base import TraceMetric


@dataclass(frozen=True)
class PlannerComputeTime(TraceMetric):
    """Wall time (ms) of the local planner's ``compute`` per control cycle (``perf_counter``).

    Median, 95th percentile (linear interpolation between cycles), largest and mean over the trial's
    cycles; NaN when there were none. Lower is cheaper; compare the 95th percentile and the largest
    against the control period (50 ms at 20 Hz) to judge whether the planner could run in real time.
    """

    NAME = "planner_compute_time"
    VALUES = (
        MetricValue("compute_time_p50_ms", "ms", "lower", "median planner compute time per cycle"),
        MetricValue("compute_time_p95_ms", "ms", "lower", "95th percentile of planner compute time per cycle"),
        MetricValue("compute_time_max_ms", "ms", "lower", "largest planner compute time of a cycle"),
        MetricValue("compute_time_mean_ms", "ms", "lower", "mean planner compute time per cycle"),
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        milliseconds = 1e3 * np.asarray(trace.cycles.get("compute_s", ()), dtype=float)
        if milliseconds.size == 0:
            return self.undefined()
        p50, p95 = np.percentile(milliseconds, [50.0, 95.0])
        return {
            "compute_time_p50_ms": float(p50),
            "compute_time_p95_ms": float(p95),
            "compute_time_max_ms": float(np.max(milliseconds)),
            "compute_time_mean_ms": float(np.mean(milliseconds)),
        }


@dataclass(frozen=True)
class RealTimeFactor(TraceMetric):
    """Sim time over wall time of the trial (dimensionless): ``(t_end - t_goal_received) / wall_time_s``.

    Above 1 the trial ran faster than real time. With physics paused while the planner computes, a
    costlier planner lowers it. NaN when no wall time was recorded. Higher is faster.
    """

    NAME = "real_time_factor"
    VALUES = (MetricValue("real_time_factor", "1", "higher", "sim time elapsed per second of wall time"),)

    def compute(self, trace: Trace) -> dict[str, float]:
        wall = trace.wall_time_s
        return {"real_time_factor": float(trace.sim_time_s / wall) if wall > 0.0 else math.nan}
