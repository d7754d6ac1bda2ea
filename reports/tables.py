"""The report's tables: the paper's Table I layout with better values and test verdicts marked, the
paired tests in full, and one row per trial for the drill-down.

Only successful trials enter the statistics (``lpbench_core.statistics``); every cell says how many
succeeded out of how many ran.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import pandas as pd

from lpbench_core.summary import SIGNIFICANCE, Summary, format_cell

PAPER_SYMBOLS = {
    "path_smoothness": "p_s",
    "ee_error_x": "p_e,x",
    "ee_error_y": "p_e,y",
    "ee_error_z": "p_e,z",
    "distance_travelled": "d_travelled",
    "area_between_paths": "A_between",
    "final_position_accuracy": "p_acc",
    "time_taken": "T_taken",
}
"""The paper's symbol for each Table I column."""

BETTER_ARROWS = {"lower": "↓ lower is better", "higher": "↑ higher is better", "none": ""}


@dataclass(frozen=True)
class MetricColumn:
    """A metric value as a column: its name, unit, better-direction (lower/higher/none), meaning."""

    name: str
    unit: str = ""
    better: str = "none"
    description: str = ""

    @property
    def symbol(self) -> str:
        return PAPER_SYMBOLS.get(self.name, "")

    @property
    def direction(self) -> str:
        return BETTER_ARROWS.get(self.better, "")

    @property
    def axis_title(self) -> str:
        return f"{self.name} ({self.unit})" if self.unit else self.name


def metric_columns(names: list[str], values: Mapping[str, Any]) -> list[MetricColumn]:
    """Columns for ``names`` described by the registry's metric values (unknown ones get no direction)."""
    out = []
    for name in names:
        v = values.get(name)
        out.append(MetricColumn(name, v.unit, v.better, v.description) if v else MetricColumn(name))
    return out


@dataclass(frozen=True)
class PairVerdict:
    """A paired test between two planners seen from one of them: ``effect`` > 0 when its values are larger."""

    other: str
    n_pairs: int
    p_value: float
    effect: float
    median_difference: float

    def describe(self) -> str:
        if not math.isfinite(self.p_value):
            return f"vs {self.other}: no test ({self.n_pairs} pairs, no differences)"
        return (f"vs {self.other}: p = {self.p_value:.3g}, effect r = {self.effect:+.2f}, "
                f"median difference {self.median_difference:+.3g} ({self.n_pairs} pairs)")


@dataclass(frozen=True)
class SummaryCell:
    """One scenario x planner x metric cell: ``mean ±CI half-width (succeeded/trials)``.

    ``best`` marks the better mean of the row's planners; ``significant`` that it differs from every
    other planner's with p < 0.05 in the paired tests; ``verdict`` the weakest of those tests."""

    text: str
    best: bool
    significant: bool
    verdicts: tuple[PairVerdict, ...]

    @property
    def verdict(self) -> PairVerdict | None:
        tested = [v for v in self.verdicts if math.isfinite(v.p_value)]
        return max(tested, key=lambda v: v.p_value) if tested else None

    @property
    def tooltip(self) -> str:
        return "\n".join(v.describe() for v in self.verdicts)


@dataclass(frozen=True)
class SummaryRow:
    scenario: str
    where: str
    cells: tuple[SummaryCell, ...]
    """Metric-major, planner-minor, as the columns."""


@dataclass(frozen=True)
class SummaryTable:
    metrics: tuple[MetricColumn, ...]
    planners: tuple[str, ...]
    rows: tuple[SummaryRow, ...]


def _verdicts(summary: Summary, scenario: str, metric: str, planner: str) -> tuple[PairVerdict, ...]:
    out = []
    for row in summary.tests_of(scenario, metric, planner).itertuples():
        sign = 1.0 if row.a == planner else -1.0
        out.append(PairVerdict(row.b if row.a == planner else row.a, int(row.n_pairs), float(row.p_value),
                               sign * float(row.effect), sign * float(row.median_difference)))
    return tuple(out)


def summary_table(summary: Summary, columns: list[MetricColumn], where: Mapping[str, str]) -> SummaryTable:
    """Table I: one row per scenario (``where`` says which world and variant), metric x planner columns."""
    rows = []
    for scenario in summary.scenarios:
        cells: list[SummaryCell] = []
        for column in columns:
            best = summary.best(scenario, column.name, column.better)
            for planner in summary.planners:
                cells.append(SummaryCell(
                    text=format_cell(summary.cell(scenario, planner, column.name)),
                    best=planner == best,
                    significant=planner == best and summary.differs_from_all(scenario, column.name, planner),
                    verdicts=_verdicts(summary, scenario, column.name, planner),
                ))
        rows.append(SummaryRow(scenario, where.get(scenario, ""), tuple(cells)))
    return SummaryTable(tuple(columns), tuple(summary.planners), tuple(rows))


@dataclass(frozen=True)
class PairRow:
    scenario: str
    metric: str
    a: str
    b: str
    n_pairs: int
    median_difference: str
    p_value: str
    effect: str
    significant: bool


def pair_rows(summary: Summary) -> list[PairRow]:
    """Every paired Wilcoxon test, formatted; effect is the rank-biserial r (> 0 when ``a`` is larger)."""
    if summary.pairs.empty:
        return []
    return [
        PairRow(r.scenario, r.metric, r.a, r.b, int(r.n_pairs), _number(r.median_difference), _number(r.p_value),
                _number(r.effect), bool(np.isfinite(r.p_value) and r.p_value < SIGNIFICANCE))
        for r in summary.pairs.itertuples()
    ]


def _number(value: float) -> str:
    return f"{value:.3g}" if np.isfinite(value) else "—"


@dataclass(frozen=True)
class TrialCell:
    """A drill-down cell: the text shown, the value it sorts by (numbers sort numerically) and where it
    links to (the trial's page, for the key; else empty)."""

    text: str
    sort: str
    href: str = ""


@dataclass(frozen=True)
class TrialTable:
    columns: tuple[str, ...]
    numeric: tuple[bool, ...]
    rows: tuple[tuple[TrialCell, ...], ...]
    outcomes: tuple[str, ...]
    """The outcome of each row, for styling."""


TRIAL_FIELDS = ("key", "scenario", "planner", "trial_index", "seed", "outcome", "message", "sim_time_s",
                "wall_time_s", "replans", "recoveries")
TEXT_FIELDS = ("key", "scenario", "planner", "outcome", "message", "recoveries")


def recovery_text(meta: str) -> str:
    """A trial's recoveries, from its stored ``meta`` JSON: ``t=12.3 s escape (no progress: …): drove …``
    each, ``; ``-separated (times in sim s since the goal was received)."""
    data = json.loads(meta)
    t0 = float(data.get("t_goal_received", 0.0))
    return "; ".join(f"t={r['t'] - t0:.1f} s {r['name']} ({r['reason']}): {r['result']}"
                     for r in data.get("recoveries", []))


def trial_table(wide: pd.DataFrame, metrics: list[str], pages: Mapping[str, str] | None = None) -> TrialTable:
    """One row per trial: identity, outcome and message, times, replans and recoveries, and the
    ``metrics`` values; each key links to its page in ``pages`` (key -> URL relative to the report)."""
    columns = TRIAL_FIELDS + tuple(metrics)
    numeric = tuple(c not in TEXT_FIELDS for c in columns)
    meta = wide["meta"] if "meta" in wide else pd.Series("{}", index=wide.index)
    frame = wide.assign(scenario=wide["cell"].str.split("|").str[0],
                        replans=[float(json.loads(m).get("replans", 0)) for m in meta],
                        recoveries=[recovery_text(m) for m in meta]).reindex(columns=list(columns))
    links = pages or {}
    rows = tuple(
        (dataclasses.replace(_trial_cell(record[0], False), href=links.get(str(record[0]), "")),
         *(_trial_cell(value, is_number) for value, is_number in zip(record[1:], numeric[1:])))
        for record in frame.itertuples(index=False, name=None)
    )
    return TrialTable(columns, numeric, rows, tuple(frame["outcome"]))


def _trial_cell(value: Any, numeric: bool) -> TrialCell:
    if not numeric:
        return TrialCell(str(value), str(value))
    if value is None or not np.isfinite(value):
        return TrialCell("—", "")
    if float(value).is_integer():
        return TrialCell(str(int(value)), repr(float(value)))
    return TrialCell(f"{value:.4g}", repr(float(value)))
