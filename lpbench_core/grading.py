"""Grouping a campaign's generated worlds by difficulty: each world's measures (kept in the ``meta`` of every
trial run in it), a combined difficulty, and equal-count difficulty bins that Table I's rows can be, in the
printed summary and in the report.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .world_measures import NAMES, combined_difficulty

COMBINED = "difficulty"
"""The combined difficulty's name: the mean of BARN's five measures as signed z-scores over the campaign's
worlds (:func:`~lpbench_core.world_measures.combined_difficulty`), dimensionless, larger is harder."""
MIN_WORLDS = 6
"""A campaign that ran in at least this many worlds carrying difficulty measures is reported by difficulty."""
MAX_BINS = 4
WORLDS_PER_BIN = 2
"""Worlds are split into as many equal-count bins as give each at least this many, up to :data:`MAX_BINS`."""


def bin_count(worlds: int) -> int:
    return max(1, min(MAX_BINS, worlds // WORLDS_PER_BIN))


def equal_count_bins(values: pd.Series, harder: str, count: int) -> pd.Series:
    """Each value's bin, 0 the easiest to ``count - 1`` the hardest, with as equal counts as can be; equal
    values are ordered by index. ``harder`` is ``"larger"`` or ``"smaller"``: which way is harder."""
    ranks = values.rank(method="first", ascending=harder == "larger").to_numpy() - 1.0
    return pd.Series(np.floor(ranks * count / len(values)).astype(int), index=values.index)


@dataclass(frozen=True)
class Graded:
    """The campaign's worlds that carry difficulty measures, and the difficulty bin of each."""

    measures: pd.DataFrame
    """Index: world name; a column per measure present in every world (:data:`NAMES` order), then
    :data:`COMBINED`."""
    bins: pd.Series
    """World -> bin of its combined difficulty, 0 the easiest."""

    @property
    def count(self) -> int:
        return bin_count(len(self.measures))

    @property
    def labels(self) -> list[str]:
        """Each bin's name as Table I's row, easiest first."""
        return [f"difficulty {k + 1} of {self.count}" for k in range(self.count)]

    def label_of(self, world: str) -> str | None:
        return self.labels[int(self.bins[world])] if world in self.bins.index else None

    def worlds(self) -> dict[str, list[str]]:
        """Per bin label, its worlds by name."""
        return {label: sorted(self.bins.index[self.bins == k]) for k, label in enumerate(self.labels)}

    def where(self, listing: bool = False) -> dict[str, str]:
        """Per bin label, what it holds: how many worlds, their combined difficulty and, with ``listing``,
        which."""
        out = {}
        for k, (label, worlds) in enumerate(self.worlds().items()):
            values = self.measures.loc[worlds, COMBINED]
            ends = " (easiest)" if k == 0 else " (hardest)" if k == self.count - 1 else ""
            out[label] = (f"{len(worlds)} worlds{ends}, difficulty {values.min():+.2f} to {values.max():+.2f}"
                          + (f": {', '.join(worlds)}" if listing else ""))
        return out

    @property
    def names(self) -> list[str]:
        """The measures to draw against: the combined difficulty, then each measure."""
        return [COMBINED] + [n for n in self.measures.columns if n != COMBINED]


def graded(wide: pd.DataFrame) -> Graded | None:
    """The difficulty of the worlds of ``wide`` (a trial per row, with ``world`` and ``meta``); ``None``
    when fewer than :data:`MIN_WORLDS` of them carry BARN's five measures."""
    carried: dict[str, dict[str, float]] = {}
    for world, meta in zip(wide["world"], wide["meta"]):
        if world not in carried and (difficulty := json.loads(meta).get("difficulty")):
            carried[world] = difficulty
    carried = {w: d for w, d in carried.items() if set(NAMES[:5]) <= set(d)}
    if len(carried) < MIN_WORLDS:
        return None
    worlds = sorted(carried)
    names = [n for n in NAMES if all(n in carried[w] for w in worlds)]
    measures = pd.DataFrame([{n: float(carried[w][n]) for n in names} for w in worlds], index=worlds)
    measures[COMBINED] = combined_difficulty([carried[w] for w in worlds])
    return Graded(measures, equal_count_bins(measures[COMBINED], "larger", bin_count(len(worlds))))


def by_bin(wide: pd.DataFrame, grading: Graded) -> pd.DataFrame:
    """``wide`` with the worlds of ``grading`` grouped by bin: its ``cell`` and ``scenario`` name the bin
    (other scenarios keep their own), ``trial_index`` pairs each trial with the same scenario's trial of
    the same index, and the rows are in bin order, easiest first, then the other scenarios."""
    scenario = wide["cell"].str.split("|").str[0]
    label = wide["world"].map(grading.label_of)
    row = label.where(label.notna(), scenario)
    order = wide["world"].map(lambda w: float(grading.bins.get(w, math.inf)))
    out = wide.assign(cell=row + "|" + wide["planner"], scenario=row,
                      trial_index=scenario + "#" + wide["trial_index"].astype(str), order_=order)
    return out.sort_values("order_", kind="stable").drop(columns="order_")
