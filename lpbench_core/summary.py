"""Summaries of stored trials: per scenario and planner, outcome counts and metric means."""

from __future__ import annotations

import pandas as pd

from .outcome import Outcome
from .results import Results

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
"""The paper's Table I columns, in its order."""


def summary_table(results: Results, metrics: tuple[str, ...] = HEADLINE) -> pd.DataFrame:
    """One row per (scenario, planner): trials, successes, outcome counts, mean of each metric over the
    successful trials (failed trials are counted, never averaged in)."""
    wide = results.metrics_wide()
    if wide.empty:
        return pd.DataFrame()
    wide["scenario"] = wide["cell"].str.split("|").str[0]
    rows = []
    for (scenario, planner), group in wide.groupby(["scenario", "planner"], sort=False):
        ok = group[group["outcome"] == Outcome.SUCCEEDED.value]
        row: dict[str, object] = {"scenario": scenario, "planner": planner, "trials": len(group),
                                  "succeeded": len(ok)}
        for outcome in Outcome:
            if outcome is not Outcome.SUCCEEDED:
                row[outcome.value] = int((group["outcome"] == outcome.value).sum())
        for name in metrics:
            if name in ok:
                row[name] = float(ok[name].mean()) if len(ok) else float("nan")
        rows.append(row)
    return pd.DataFrame(rows)
