"""How a trial ended, as decided by the runner (never by the planner)."""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Outcome(str, enum.Enum):
    SUCCEEDED = "succeeded"
    COLLISION = "collision"
    TIMEOUT = "timeout"
    STUCK = "stuck"
    PLANNER_FAILED = "planner_failed"
    ERROR = "error"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class TrialOutcome:
    outcome: Outcome
    message: str = ""

    @property
    def succeeded(self) -> bool:
        return self.outcome is Outcome.SUCCEEDED
