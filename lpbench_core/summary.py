"""The summary of stored trials in the paper's Table I layout: rows scenarios, columns metric x planner."""

from __future__ import annotations

from dataclasses import dataclass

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
    wide = results.metrics_wide()
    if wide.empty:
        empty = pd.DataFrame()
        return Summary(empty, empty, empty, [], [], [])
    present = [m for m in metrics if m in wide.columns]
    wide["scenario"] = wide["cell"].str.split("|").str[0]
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


def format_cell(row: pd.Series | None) -> str:
    """``12.3 ±0.8 (9/10)``: mean, half-width of the 95 % CI, successful trials out of all."""
    if row is None:
        return ""
    counts = f"({row.succeeded}/{row.trials})"
    if not np.isfinite(row["mean"]):
        return f"— {counts}"
    half = (row.ci_high - row.ci_low) / 2 if np.isfinite(row.ci_low) else float("nan")
    spread = f" ±{half:.3g}" if np.isfinite(half) else ""
    return f"{row['mean']:.4g}{spread} {counts}"
