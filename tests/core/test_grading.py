"""How the report groups generated worlds by difficulty, on trial rows made by hand: equal-count bins, the
threshold of worlds, and the pairing of trials within a bin."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from lpbench_core.summary import summarise_wide
from lpbench_core.grading import MIN_WORLDS, by_bin, equal_count_bins, graded


def measures(hardness: float) -> dict[str, float]:
    """Measures that all grow harder with ``hardness``."""
    return {"distance_to_closest_obstacle": 1.0 - 0.1 * hardness, "average_visibility": 5.0 - hardness,
            "dispersion": 2.0 + hardness, "characteristic_dimension": 3.0 - 0.2 * hardness,
            "tortuosity": 1.0 + 0.05 * hardness, "route_length": 15.0}


def trial_rows(worlds: int, trials: int = 2) -> pd.DataFrame:
    """Two planners' trials in ``worlds`` generated worlds, world k harder than world k - 1; planner ``a``
    fails in the hardest half, and its time is the world's index plus the trial's."""
    rows = []
    for k in range(worlds):
        world = f"gen_{k:02d}"
        meta = json.dumps({"difficulty": measures(float(k))})
        for planner in ("a", "b"):
            for t in range(trials):
                failed = planner == "a" and k >= worlds // 2
                rows.append({"key": f"{world}/static|{planner}#{t}", "cell": f"{world}/static|{planner}",
                             "world": world, "planner": planner, "trial_index": t, "meta": meta,
                             "outcome": "collision" if failed else "succeeded",
                             "time_taken": float(k + t) + (0.5 if planner == "b" else 0.0)})
    return pd.DataFrame(rows)


def test_equal_count_bins_order_by_which_way_is_harder():
    values = pd.Series([0.1, 0.4, 0.2, 0.3], index=list("wxyz"))
    assert equal_count_bins(values, "larger", 2).to_dict() == {"w": 0, "x": 1, "y": 0, "z": 1}
    assert equal_count_bins(values, "smaller", 2).to_dict() == {"w": 1, "x": 0, "y": 1, "z": 0}
    # equal values split by order, so the bins stay equal in count
    assert equal_count_bins(pd.Series([1.0] * 4, index=list("abcd")), "larger", 2).tolist() == [0, 0, 1, 1]


def test_too_few_worlds_with_measures_are_reported_as_scenarios():
    assert graded(trial_rows(MIN_WORLDS - 1)) is None
    assert graded(trial_rows(MIN_WORLDS)) is not None
    assert graded(trial_rows(MIN_WORLDS).assign(meta="{}")) is None


def test_worlds_are_grouped_in_bins_easiest_first_and_paired_within_them():
    wide = trial_rows(8)
    grading = graded(wide)
    assert grading.count == 4 and grading.labels[0] == "difficulty 1 of 4"
    assert grading.bins.to_dict() == {f"gen_{k:02d}": k // 2 for k in range(8)}
    summary = summarise_wide(by_bin(wide, grading), ("time_taken",))
    assert summary.scenarios == grading.labels
    outcomes = summary.outcomes.set_index(["scenario", "planner"])
    assert outcomes.loc[("difficulty 4 of 4", "a"), "collision"] == 4  # two worlds x two trials
    assert outcomes.loc[("difficulty 1 of 4", "b"), "trials"] == 4
    # every trial of a bin is paired with the other planner's in the same world and of the same index
    pair = summary.pairs.set_index("scenario").loc["difficulty 1 of 4"]
    assert pair["n_pairs"] == 4 and pair["median_difference"] == pytest.approx(-0.5)
    assert grading.worlds()["difficulty 1 of 4"] == ["gen_00", "gen_01"]
    assert grading.where(listing=True)["difficulty 1 of 4"].endswith(": gen_00, gen_01")
    assert grading.where()["difficulty 1 of 4"].startswith("2 worlds (easiest), difficulty ")
