"""The summary of stored trials in the paper's Table I layout: rows scenarios, columns metric x planner."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import pandas as pd

from .outcome import Outcome
from .results import Results
from .statistics import cell_table, paired_table

HEADLINE = (
    "path_smoothness",
    "ee_error_x",
    "ee_error_y",
    "ee_error_z",
    "distance_travelled",
    "area_between_paths",
    "final_position_accuracy",
    "time_taken",
)
"""The paper's Table I columns, in its order (``final_position_accuracy`` unsquared; see docs/metrics.md)."""

SIGNIFICANCE = 0.05


@dataclass(frozen=True)
class Summary:
    """Everything ``lpbench show`` and the report print: cells, outcomes and paired tests."""

    cells: pd.DataFrame
    outcomes: pd.DataFrame
    pairs: pd.DataFrame
    scenarios: list[str]
    planners: list[str]
    metrics: list[str]

    @property
    def empty(self) -> bool:
        return self.outcomes.empty

    def cell(self, scenario: str, planner: str, metric: str) -> pd.Series | None:
        rows = self.cells[(self.cells.scenario == scenario) & (self.cells.planner == planner)
                          & (self.cells.metric == metric)]
        return rows.iloc[0] if len(rows) else None

    def best(self, scenario: str, metric: str, better: str) -> str | None:
        """The planner with the better mean of ``metric`` in ``scenario`` (``better``: lower, higher or none)."""
        rows = {p: self.cell(scenario, p, metric) for p in self.planners}
        return _best({p: math.nan if row is None else float(row["mean"]) for p, row in rows.items()}, better)

    def tests_of(self, scenario: str, metric: str, planner: str) -> pd.DataFrame:
        """The paired tests of ``planner`` against the other planners on ``metric`` in ``scenario``."""
        if self.pairs.empty:
            return self.pairs
        p = self.pairs
        return p[(p.scenario == scenario) & (p.metric == metric) & ((p.a == planner) | (p.b == planner))]

    def differs_from_all(self, scenario: str, metric: str, planner: str) -> bool:
        """Whether ``planner``'s values differ from every other planner's with p < :data:`SIGNIFICANCE`."""
        tests = self.tests_of(scenario, metric, planner)
        return len(tests) > 0 and bool((tests.p_value < SIGNIFICANCE).all())

    def pair(self, scenario: str, metric: str) -> pd.Series | None:
        rows = self.pairs[(self.pairs.scenario == scenario) & (self.pairs.metric == metric)] if len(self.pairs) else []
        return rows.iloc[0] if len(rows) else None

    def to_json_dict(self) -> dict[str, object]:
        def records(frame: pd.DataFrame) -> list[dict[str, object]]:
            return [{k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in row.items()}
                    for row in frame.to_dict(orient="records")]

        return {"scenarios": self.scenarios, "planners": self.planners, "metrics": self.metrics,
                "cells": records(self.cells), "outcomes": records(self.outcomes), "pairs": records(self.pairs)}


def summarise(results: Results, metrics: tuple[str, ...] = HEADLINE) -> Summary:
    return summarise_wide(results.metrics_wide(), metrics)


def summarise_wide(wide: pd.DataFrame, metrics: tuple[str, ...] = HEADLINE) -> Summary:
    """The summary of a :meth:`~lpbench_core.results.Results.metrics_wide` frame: rows are the scenarios its
    ``cell`` column names, and planners are paired by its ``trial_index`` within a scenario."""
    if wide.empty:
        empty = pd.DataFrame()
        return Summary(empty, empty, empty, [], [], [])
    present = [m for m in metrics if m in wide.columns]
    wide = wide.assign(scenario=wide["cell"].str.split("|").str[0])
    counts = (wide.groupby(["scenario", "planner", "outcome"], sort=False).size().unstack(fill_value=0)
              .reindex(columns=[o.value for o in Outcome], fill_value=0).reset_index())
    counts.insert(2, "trials", counts[[o.value for o in Outcome]].sum(axis=1))
    return Summary(
        cells=cell_table(wide, present),
        outcomes=counts,
        pairs=paired_table(wide, present),
        scenarios=list(dict.fromkeys(wide["scenario"])),
        planners=list(dict.fromkeys(wide["planner"])),
        metrics=present,
    )


def _best(means: Mapping[str, float], better: str) -> str | None:
    """The planner with the better mean; ``None`` without a direction, with fewer than two means, or a tie."""
    finite = {p: m for p, m in means.items() if math.isfinite(m)}
    if better not in ("lower", "higher") or len(finite) < 2:
        return None
    ordered = sorted(finite.values(), reverse=better == "higher")
    if math.isclose(ordered[0], ordered[1], rel_tol=1e-12, abs_tol=0.0):
        return None
    return next(p for p, m in finite.items() if m == ordered[0])


def format_number(value: float, digits: int = 3) -> str:
    """``value`` to ``digits`` significant digits, never fewer than its integer digits (``25.9``, ``0.0168``,
    ``1234``); in scientific notation below 10^-4 and from 10^6 (``1.23e-05``); ``—`` when not finite."""
    if not math.isfinite(value):
        return "—"
    if value == 0:
        return "0"
    exponent = math.floor(math.log10(abs(float(f"{value:.{digits - 1}e}"))))
    if not -4 <= exponent < 6:
        return f"{value:.{digits - 1}e}"
    return f"{value:.{max(0, digits - 1 - exponent)}f}"


def format_mean(row: pd.Series) -> str:
    """``12.3 ±0.83``: the mean to 3 significant digits, the half-width of its 95 % CI to 2 (none with one
    value); ``—`` without values."""
    if not np.isfinite(row["mean"]):
        return "—"
    half = (row.ci_high - row.ci_low) / 2
    return format_number(row["mean"]) + (f" ±{format_number(half, 2)}" if np.isfinite(half) else "")


def format_cell(row: pd.Series | None) -> str:
    """``12.3 ±0.83 (9/10)``: :func:`format_mean` and the successful trials out of all."""
    if row is None:
        return ""
    return f"{format_mean(row)} ({row.succeeded}/{row.trials})"
