"""The report of a campaign over many generated worlds (grouped by :mod:`lpbench_core.grading`): success
rate and BARN score against each difficulty measure, and the worlds where the planners disagree most.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
import plotly.graph_objects as go

from lpbench_core.grading import COMBINED, Graded, equal_count_bins
from lpbench_core.outcome import Outcome
from lpbench_core.world_measures import HARDER_WHEN, UNITS

from .figures import facet_grid
from .style import base_layout, plot_text

SCORE = "barn_score"
DISAGREEMENTS_SHOWN = 10


def _ticks(values: pd.Series, bins: pd.Series, count: int, harder: str) -> list[str]:
    """Each bin's range of ``values``, easiest bin first, from its easier end (``harder``: which way)."""
    out = []
    for k in range(count):
        inside = values[bins == k]
        low, high = (inside.min(), inside.max()) if harder == "larger" else (inside.max(), inside.min())
        out.append(f"{low:.4g} to {high:.4g}" if low != high else f"{low:.4g}")
    return out


def _harder_of(name: str) -> str:
    return "larger" if name == COMBINED else HARDER_WHEN[name]


def _scored(trials: pd.DataFrame) -> bool:
    """Whether the trials' BARN score is stored."""
    return SCORE in trials and bool(trials[SCORE].notna().any())


def _unit(name: str) -> str:
    return "1" if name == COMBINED else UNITS[name]


def by_measure(wide: pd.DataFrame, grading: Graded, planners: Sequence[str], colours: Mapping[str, str],
               scored: bool = False) -> go.Figure | None:
    """A panel per difficulty measure (the combined one first): each planner's success rate (%), or, when
    ``scored``, its mean BARN score over all trials (a failure scores 0), against equal-count bins of the
    measure over the worlds, easiest bin on the left. ``None`` for a score not stored."""
    if scored and not _scored(wide):
        return None
    count = grading.count
    figure, places = facet_grid([f"{name} ({_unit(name)})" for name in grading.names], shared_yaxes=True)
    for (row, col), name in zip(places, grading.names):
        values = grading.measures[name]
        harder = _harder_of(name)
        bins = equal_count_bins(values, harder, count)
        ticks = _ticks(values, bins, count, harder)
        trials = wide[wide["world"].isin(bins.index)]
        for planner in planners:
            mine = trials[trials["planner"] == planner].groupby(trials["world"].map(bins))
            runs = mine.size().reindex(range(count), fill_value=0)
            if scored:
                y = mine[SCORE].mean().reindex(range(count)).to_numpy(dtype=float)
                text = [f"mean of {n} trials" for n in runs]
            else:
                succeeded = mine["outcome"].apply(lambda o: int((o == Outcome.SUCCEEDED.value).sum())).reindex(
                    range(count), fill_value=0)
                y = np.where(runs > 0, 100.0 * succeeded / runs.where(runs > 0, 1), np.nan)
                text = [f"{s}/{n} succeeded" for s, n in zip(succeeded, runs)]
            figure.add_trace(go.Scatter(
                x=ticks, y=y, mode="lines+markers", name=plot_text(planner), legendgroup=planner,
                showlegend=(row, col) == (1, 1), line=dict(color=colours[planner]), text=text,
                hovertemplate=plot_text(name) + " %{x}: %{y:.3g} (%{text})<extra>" + plot_text(planner) + "</extra>",
            ), row=row, col=col)
        figure.update_xaxes(type="category", categoryorder="array", categoryarray=ticks, row=row, col=col)
    if scored:
        figure.update_yaxes(rangemode="tozero")
    else:
        figure.update_yaxes(range=[0, 105])
    figure.update_yaxes(title_text="BARN score (mean)" if scored else "success rate (%)", col=1)
    what = "Mean BARN score (a failure scores 0)" if scored else "Success rate"
    return base_layout(figure, title=f"{what} against each difficulty measure, in {count} equal-count bins of "
                                     f"its worlds, easier to the left", height=300 * len({r for r, _ in places}) + 90)


@dataclass(frozen=True)
class PlannerInWorld:
    """One planner's trials in one world: ``succeeded/trials``, the mean BARN score (when stored), the
    page of its first trial there."""

    text: str
    href: str
    best: bool


@dataclass(frozen=True)
class Disagreement:
    """A row of the table of worlds where the planners disagree: the world, its combined difficulty and
    bin, a cell per planner, and the spreads (largest less smallest) of success rate and mean BARN score."""

    world: str
    difficulty: str
    bin: str
    cells: tuple[PlannerInWorld, ...]
    success_spread: str
    score_spread: str


def disagreements(wide: pd.DataFrame, grading: Graded, planners: Sequence[str], pages: Mapping[str, str],
                  limit: int = DISAGREEMENTS_SHOWN) -> list[Disagreement]:
    """The worlds where the planners' success rates differ most, ties broken by the spread of their mean
    BARN scores (over all trials, a failure scoring 0); worlds where they agree on both are left out."""
    trials = wide[wide["world"].isin(grading.bins.index)].sort_values("trial_index", kind="stable")
    scored = _scored(trials)
    rows = []
    for world, group in trials.groupby("world", sort=True):
        rate, score, cells = {}, {}, {}
        for planner in planners:
            mine = group[group["planner"] == planner]
            if mine.empty:
                continue
            succeeded = int((mine["outcome"] == Outcome.SUCCEEDED.value).sum())
            rate[planner] = succeeded / len(mine)
            score[planner] = float(mine[SCORE].mean()) if scored else math.nan
            shown = f"{succeeded}/{len(mine)}" + (f" · {score[planner]:.3f}" if scored else "")
            cells[planner] = (shown, pages.get(str(mine["key"].iloc[0]), ""))
        if len(rate) < 2:
            continue
        success_spread = max(rate.values()) - min(rate.values())
        score_spread = (max(score.values()) - min(score.values())) if scored else 0.0
        if success_spread == 0.0 and not score_spread > 0.0:
            continue
        top = max(rate, key=lambda p: (rate[p], score[p] if scored else 0.0))
        rows.append((success_spread, score_spread if math.isfinite(score_spread) else 0.0, world, Disagreement(
            world=world, difficulty=f"{grading.measures.loc[world, COMBINED]:+.2f}", bin=grading.label_of(world) or "",
            cells=tuple(PlannerInWorld(*cells[p], best=p == top) if p in cells else PlannerInWorld("—", "", False)
                        for p in planners),
            success_spread=f"{100.0 * success_spread:.0f} %",
            score_spread=f"{score_spread:.3f}" if scored else "—")))
    rows.sort(key=lambda r: (-r[0], -r[1], r[2]))
    return [r[3] for r in rows[:limit]]


def drawn_scenarios(wide: pd.DataFrame, grading: Graded, shown: Sequence[Disagreement]) -> list[str]:
    """The scenarios whose maps the report draws for a campaign by difficulty: those of the worlds in
    ``shown``, in its order, then those of each bin's hardest world, easiest bin first."""
    combined = grading.measures[COMBINED]
    hardest = [max(worlds, key=combined.__getitem__) for worlds in grading.worlds().values()]
    worlds = list(dict.fromkeys([d.world for d in shown] + hardest))
    scenario = wide["cell"].str.split("|").str[0]
    return list(dict.fromkeys(s for w in worlds for s in scenario[wide["world"] == w]))
