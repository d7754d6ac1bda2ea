"""How the trial ended, as numbers: one 1.0/0.0 flag per outcome, so a mean over trials is a rate."""

from __future__ import annotations

from dataclasses import dataclass

from lpbench_core.components import MetricValue
from lpbench_core.outcome import Outcome
from lpbench_core.trace import Trace

from .base import TraceMetric

FLAG_NAMES: dict[Outcome, str] = {
    Outcome.SUCCEEDED: "succeeded",
    Outcome.COLLISION: "collided",
    Outcome.TIMEOUT: "timed_out",
    Outcome.STUCK: "stuck",
    Outcome.PLANNER_FAILED: "planner_failed",
    Outcome.ERROR: "errored",
}
"""The value name of each outcome's flag."""


@dataclass(frozen=True)
class OutcomeFlags(TraceMetric):
    """1.0 for the outcome the runner decided, 0.0 for every other (dimensionless).

    Averaged over trials each flag is that outcome's rate: ``succeeded`` is the success rate (higher is
    better), the failure flags are failure rates (lower is better).
    """

    NAME = "outcome"
    VALUES = tuple(
        MetricValue(name, "1", "higher" if outcome is Outcome.SUCCEEDED else "lower",
                    f"1 if the trial's outcome was '{outcome}', else 0")
        for outcome, name in FLAG_NAMES.items()
    )

    def compute(self, trace: Trace) -> dict[str, float]:
        return {name: float(trace.outcome.outcome is outcome) for outcome, name in FLAG_NAMES.items()}
