"""Outcome flags: exactly one set, named for the runner's decision."""

from __future__ import annotations

import pytest

from lpbench_core.outcome import Outcome
from lpbench_metrics.outcome import FLAG_NAMES, OutcomeFlags

from .metric_traces import build_trace


def test_every_outcome_has_a_flag():
    assert set(FLAG_NAMES) == set(Outcome)


@pytest.mark.parametrize("outcome", list(Outcome))
def test_exactly_the_trials_outcome_is_flagged(outcome):
    values = OutcomeFlags().compute(build_trace([0.0, 1.0], outcome=outcome))
    assert values == {name: float(o is outcome) for o, name in FLAG_NAMES.items()}


def test_failed_trial():
    values = OutcomeFlags().compute(build_trace([0.0, 1.0], outcome=Outcome.COLLISION))
    assert values["succeeded"] == 0.0
    assert values["collided"] == 1.0
