"""The BARN Challenge navigation score: success weighted by how close to an optimal time the goal was reached."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lpbench_core.components import MetricValue
from lpbench_core.errors import UserError
from lpbench_core.trace import Trace

from .base import TraceMetric


@dataclass(frozen=True)
class BarnScore(TraceMetric):
    """``s = 1_success * t_opt / clip(t, time_clip_min * t_opt, time_clip_max * t_opt)`` (dimensionless).

    As scored in the BARN Challenge (ICRA 2023 on; 2022 clipped at 4 instead of 2): ``t_opt`` is the
    global path's length over ``max_speed`` (the BARN Challenge uses 2 m/s, the Jackal's top speed; the
    default here is the base's 1.0 m/s) and ``t`` the time taken (s). A success scores between
    1/``time_clip_max`` (0.125) and 1/``time_clip_min`` (0.5); a failure scores 0. The global path is the
    first plan. ``barn_optimal_time`` is ``t_opt`` (s). NaN when a successful trial has no global path or
    one of zero length. Higher is better.
    """

    NAME = "barn_score"
    VALUES = (
        MetricValue("barn_score", "1", "higher",
                    "BARN Challenge score: success * t_opt / clip(t, time_clip_min t_opt, time_clip_max t_opt)"),
        MetricValue("barn_optimal_time", "s", "none", "global path length over max_speed"),
    )

    max_speed: float = 1.0
    time_clip_min: float = 2.0
    time_clip_max: float = 8.0

    def __post_init__(self) -> None:
        self.require_positive("max_speed", "time_clip_min", "time_clip_max")
        if self.time_clip_max < self.time_clip_min:
            raise UserError(
                f"metric {self.NAME!r}: parameter time_clip_max ({self.time_clip_max}) "
                f"is below time_clip_min ({self.time_clip_min})"
            )

    def compute(self, trace: Trace) -> dict[str, float]:
        plan = trace.global_path
        optimal = plan.length() / self.max_speed if plan is not None else math.nan
        if not trace.succeeded:
            return {"barn_score": 0.0, "barn_optimal_time": optimal}
        clipped = np.clip(trace.sim_time_s, self.time_clip_min * optimal, self.time_clip_max * optimal)
        score = optimal / clipped if optimal > 0.0 else math.nan
        return {"barn_score": float(score), "barn_optimal_time": optimal}
