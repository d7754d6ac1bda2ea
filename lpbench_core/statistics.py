"""Statistics of a campaign: per cell summaries with bootstrap intervals, and paired planner comparisons.

A cell is (scenario, planner configuration). Metric statistics use the successful trials of the cell;
the number of successes out of all trials is always reported beside them, so failures are visible and
never silently averaged in. Paired tests match trials by index, i.e. by seed: both planners met the same
noise and obstacles in trial k.

``scipy.stats`` is imported by the functions that use it: it takes about half a second, and every
``lpbench`` command imports this module, ``lpbench trial`` included, which computes no statistics.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .outcome import Outcome

CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 20230101


@dataclass(frozen=True)
class CellStats:
    """One metric in one cell: count of values, mean, standard deviation, median, 95 % bootstrap CI."""

    n: int
    mean: float
    std: float
    median: float
    ci_low: float
    ci_high: float


def cell_stats(values: np.ndarray) -> CellStats:
    """Summary of the finite ``values``; the CI is a percentile bootstrap of the mean (seeded, so the same
    data always give the same interval), NaN with fewer than two values."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return CellStats(0, math.nan, math.nan, math.nan, math.nan, math.nan)
    low = high = math.nan
    if len(v) >= 2 and not np.allclose(v, v[0], rtol=1e-9, atol=1e-12):
        from scipy import stats

        ci = stats.bootstrap((v,), np.mean, confidence_level=CONFIDENCE, n_resamples=BOOTSTRAP_RESAMPLES,
                             method="percentile", rng=np.random.default_rng(BOOTSTRAP_SEED)).confidence_interval
        low, high = float(ci.low), float(ci.high)
    elif len(v) >= 2:
        low = high = float(v[0])
    return CellStats(len(v), float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else math.nan,
                     float(np.median(v)), low, high)


@dataclass(frozen=True)
class PairedTest:
    """Wilcoxon signed-rank test of planner ``a`` vs ``b`` on trials both completed successfully.

    ``effect`` is the matched-pairs rank-biserial correlation in [-1, 1]: positive when ``a``'s values
    are larger. ``median_difference`` is the median of a - b.
    """

    n_pairs: int
    statistic: float
    p_value: float
    effect: float
    median_difference: float


def paired_test(a: np.ndarray, b: np.ndarray) -> PairedTest:
    """The test on pairs (a[k], b[k]) where both are finite."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    both = np.isfinite(a) & np.isfinite(b)
    d = a[both] - b[both]
    nonzero = d[~np.isclose(a[both], b[both], rtol=1e-9, atol=1e-12)]  # ties within rounding are ties
    if len(nonzero) == 0:
        return PairedTest(int(both.sum()), math.nan, math.nan, 0.0 if len(d) else math.nan,
                          float(np.median(d)) if len(d) else math.nan)
    from scipy import stats

    result = stats.wilcoxon(nonzero)
    ranks = stats.rankdata(np.abs(nonzero))
    effect = float((ranks[nonzero > 0].sum() - ranks[nonzero < 0].sum()) / ranks.sum())
    return PairedTest(int(both.sum()), float(result.statistic), float(result.pvalue), effect, float(np.median(d)))


def fewest_pairs(significance: float) -> int:
    """The fewest pairs with which :func:`paired_test` can give p < ``significance`` (6 for 0.05).

    With n nonzero differences (up to 50) scipy's two-sided Wilcoxon test is exact: by the exact null
    distribution, or with ties by a permutation test over all 2^n sign flips. Its smallest p-value, all
    differences of one sign, is 2 / 2^n, below ``significance`` once n > log2(2 / significance)."""
    return math.floor(math.log2(2.0 / significance)) + 1


def _with_scenario(wide: pd.DataFrame) -> pd.DataFrame:
    out = wide.copy()
    out["scenario"] = out["cell"].str.split("|").str[0]
    out["ok"] = out["outcome"] == Outcome.SUCCEEDED.value
    return out


def cell_table(wide: pd.DataFrame, metrics: list[str]) -> pd.DataFrame:
    """Long table: scenario, planner, metric, trials, succeeded and the :class:`CellStats` fields."""
    data = _with_scenario(wide)
    rows = []
    for (scenario, planner), group in data.groupby(["scenario", "planner"], sort=False):
        ok = group[group["ok"]]
        for metric in metrics:
            if metric not in group:
                continue
            s = cell_stats(ok[metric].to_numpy())
            rows.append({"scenario": scenario, "planner": planner, "metric": metric, "trials": len(group),
                         "succeeded": len(ok), **s.__dict__})
    return pd.DataFrame(rows)


def paired_table(wide: pd.DataFrame, metrics: list[str]) -> pd.DataFrame:
    """Long table: scenario, planners a and b, metric and the :class:`PairedTest` fields, for every pair
    of planners on every scenario (pairs matched by trial index; failed trials left out of the pair)."""
    data = _with_scenario(wide)
    rows = []
    for scenario, group in data.groupby("scenario", sort=False):
        planners = list(dict.fromkeys(group["planner"]))
        for a, b in itertools.combinations(planners, 2):
            ga = group[group["planner"] == a].set_index("trial_index")
            gb = group[group["planner"] == b].set_index("trial_index")
            common = ga.index.intersection(gb.index)
            for metric in metrics:
                if metric not in group:
                    continue
                va = ga.loc[common, metric].where(ga.loc[common, "ok"]).to_numpy(dtype=float)
                vb = gb.loc[common, metric].where(gb.loc[common, "ok"]).to_numpy(dtype=float)
                t = paired_test(va, vb)
                rows.append({"scenario": scenario, "a": a, "b": b, "metric": metric, **t.__dict__})
    return pd.DataFrame(rows)
